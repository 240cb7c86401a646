"""Errors a user can act on.

Every problem with user input is raised as an ``InputError`` whose message names the file and the
place (row, pixel, time) and what was expected; the CLI prints it on one line and exits with 2.
Anything else is a bug and keeps its traceback.
"""

from __future__ import annotations


class SacoplanError(Exception):
    """Base class of the errors the CLI reports without a traceback."""

    exit_code = 2


class InputError(SacoplanError):
    """Unreadable or inconsistent user input (exit code 2)."""

    def __init__(self, message: str, *, file: str | None = None, where: str | None = None):
        self.file = file
        self.where = where
        parts = [p for p in (file, where) if p]
        prefix = ": ".join(parts)
        super().__init__(f"{prefix}: {message}" if prefix else message)


class PlanningError(SacoplanError):
    """The instance is well formed but no plan satisfies the rules (exit code 1)."""

    exit_code = 1
