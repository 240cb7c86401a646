"""Errors a user can act on, and the exit codes (docs/errors.md).

Every problem with user input is raised as an ``InputError`` whose message names the file and the
place (row, pixel, time) and what was expected; the CLI prints it on one line and exits with 2.
Anything else is a bug: the CLI says "internal error, please report" and exits with 3.
"""

from __future__ import annotations

EXIT_OK = 0
EXIT_VIOLATIONS = 1  # the plan breaks rules, or no valid plan was found
EXIT_BAD_INPUT = 2
EXIT_INTERNAL = 3

ECHO_LIMIT = 100  # characters of user input repeated in a message


class SacoplanError(Exception):
    """Base class of the errors the CLI reports without a traceback."""

    exit_code = EXIT_BAD_INPUT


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

    exit_code = EXIT_VIOLATIONS


def excerpt(value: object, limit: int = ECHO_LIMIT) -> str:
    """``repr(value)`` cut to about ``limit`` characters: a message may quote what it read but
    never echo a megabyte of it."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:limit]}… ({len(str(value))} characters)"
