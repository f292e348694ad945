"""Exceptions shared by every isolab package."""

__all__ = ["IsolabError", "ModelError", "UnstableLayoutError", "Cancelled", "IsolabWarning"]


class IsolabError(Exception):
    """Base class of every error isolab raises on purpose."""


class ModelError(IsolabError, ValueError):
    """A model value is missing, out of range or inconsistent.

    The message names the field (``isolators[2].stiffness_n_per_m``) and says what
    was expected.
    """


class UnstableLayoutError(ModelError):
    """The stiffness matrix is singular: a rigid-body mode / unstable mount layout."""


class Cancelled(IsolabError):
    """A long computation was cancelled through its cancel token.

    ``partial`` holds whatever was completed before the cancel, or None.
    """

    def __init__(self, message="cancelled", partial=None):
        super().__init__(message)
        self.partial = partial


class IsolabWarning(UserWarning):
    """A value is valid but implausible, or a result is less certain than usual.

    The test suite turns these into errors (pyproject.toml), so that no test passes
    while isolab is warning about its input.
    """
