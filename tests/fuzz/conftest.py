"""Hypothesis without its example database: the tests leave the work tree as they found it."""

from hypothesis import settings

settings.register_profile("isolab", database=None)
settings.load_profile("isolab")
