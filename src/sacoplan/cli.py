"""Command-line entry point: ``sacoplan COMMAND ...``.

Each command lives in its own module and registers itself through ``register(subparsers)``; the
handler returns the exit code. Exit codes (docs/errors.md): 0 ok, 1 violations or no valid
plan, 2 bad input (one line naming the file and the place), 3 internal error (one line; the
traceback only with ``--debug``). Library warnings (pdfminer's log, libpng through OpenCV,
Python warnings) are held back and shown only with ``--verbose``.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import os
import sys
import traceback
import warnings
from collections.abc import Iterator

from sacoplan.errors import EXIT_BAD_INPUT, EXIT_INTERNAL, SacoplanError

# command name -> the module that provides register(subparsers) for it
COMMANDS = {
    "compile": "sacoplan.commands.compile_cmd",
    "inspect": "sacoplan.commands.inspect_cmd",
    "png2txt": "sacoplan.commands.png2txt_cmd",
    "replan": "sacoplan.commands.replan_cmd",
    "report": "sacoplan.commands.report_cmd",
    "solve": "sacoplan.commands.solve_cmd",
    "sweep": "sacoplan.commands.sweep_cmd",
    "validate": "sacoplan.commands.validate_cmd",
    "whatif": "sacoplan.commands.whatif_cmd",
    "energy": "sacoplan.energy.cli",
}
COMMAND_MODULES = list(COMMANDS.values())
MESSAGE_LIMIT = 400  # characters of one error line
# options of the top-level parser that take no value (``_named_command`` skips them)
_GLOBAL_FLAGS = ("--debug", "--verbose")


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The ``sacoplan`` parser, each command registered by its own module. With ``argv``
    naming a command, only that command's module is imported: importing them all (the
    planners, the energy domain, the reports) took 0.7 s of every run's start-up; the
    others are registered as bare names so that the usage line still lists them. Without
    one (``--help``, a typo), every module is imported, as the full help needs."""
    parser = argparse.ArgumentParser(
        prog="sacoplan",
        description="Plan ISS solar-array operations; energy-threshold onboard plans. "
        "Exit codes: 0 ok, 1 violations / no valid plan, 2 bad input, 3 internal error.",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    parser.add_argument("--verbose", action="store_true",
                        help="show library warnings and cache repairs")
    sub = parser.add_subparsers(dest="command", required=True)
    named = _named_command(argv)
    for command, name in COMMANDS.items():
        if named is not None and command != named:
            sub.add_parser(command)  # parsed only when named, and then registered in full
            continue
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:  # a command not built yet
            if exc.name and name.startswith(exc.name):
                continue
            raise
        module.register(sub)
    return parser


def _named_command(argv: list[str] | None) -> str | None:
    """The command ``argv`` names (its first word after the global flags), or None."""
    for word in argv or ():
        if word in _GLOBAL_FLAGS:
            continue
        return word if word in COMMANDS else None
    return None


def one_line(text: str, limit: int = MESSAGE_LIMIT) -> str:
    """An error message on one line, cut at ``limit``: a bad input never floods the terminal."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit - 1] + "…"


def _once() -> logging.Filter:
    """Let each distinct message through once (pdfminer repeats itself per page)."""
    seen: set[str] = set()

    class Once(logging.Filter):
        def filter(self, record: logging.LogRecord) -> bool:
            key = f"{record.name}:{record.getMessage()}"
            if key in seen:
                return False
            seen.add(key)
            return True

    return Once()


@contextlib.contextmanager
def library_chatter(verbose: bool) -> Iterator[None]:
    """Route the logging and warnings of the libraries we call to stderr under ``--verbose``
    (one line each, prefixed), and to nowhere otherwise."""
    root = logging.getLogger()
    handler: logging.Handler
    if verbose:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("sacoplan: note: %(name)s: %(message)s"))
        handler.addFilter(_once())
    else:
        handler = logging.NullHandler()
    saved_level, saved_handlers = root.level, root.handlers[:]
    os.environ["OPENCV_LOG_LEVEL"] = "WARNING" if verbose else "SILENT"  # read at cv2 import
    cv2 = sys.modules.get("cv2")
    saved_cv2 = cv2.getLogLevel() if cv2 is not None and hasattr(cv2, "getLogLevel") else None
    root.handlers = [handler]
    root.setLevel(logging.INFO if verbose else logging.WARNING)
    logging.captureWarnings(True)
    if cv2 is not None and saved_cv2 is not None:
        cv2.setLogLevel(3 if verbose else 0)  # 3 warnings, 0 silent
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default" if verbose else "ignore")
            yield
    finally:
        logging.captureWarnings(False)
        root.handlers = saved_handlers
        root.setLevel(saved_level)
        if cv2 is not None and saved_cv2 is not None:
            cv2.setLogLevel(saved_cv2)


def main(argv: list[str] | None = None) -> int:
    """Run one command and map every error to its exit code (docs/errors.md)."""
    if argv is None:
        argv = sys.argv[1:]
    parser = build_parser(argv)
    args = parser.parse_args(argv)
    try:
        with library_chatter(args.verbose):
            return int(args.func(args) or 0)
    except SacoplanError as exc:
        if args.debug:
            traceback.print_exc()
        print(f"sacoplan: error: {one_line(str(exc))}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("sacoplan: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:  # the machine refused: permissions, a full disk, a folder in the way
        if args.debug:
            traceback.print_exc()
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"sacoplan: error: {one_line(where + (exc.strerror or str(exc)))}",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # a bug: say so in one line, keep the traceback for --debug
        if args.debug:
            traceback.print_exc()
        print(f"sacoplan: internal error, please report: {exc.__class__.__name__}: "
              f"{one_line(str(exc), 200)}"
              " (run with --debug for the traceback)", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
