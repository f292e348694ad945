"""Hypothesis without its example database, and its caches outside the work tree: the tests leave the
work tree as they found it."""

import tempfile
from pathlib import Path

from hypothesis import settings
from hypothesis.configuration import set_hypothesis_home_dir

set_hypothesis_home_dir(Path(tempfile.gettempdir()) / "isolab-hypothesis")
settings.register_profile("isolab", database=None)
settings.load_profile("isolab")
