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

# module path -> provides register(subparsers)
COMMAND_MODULES = [
    "sacoplan.commands.compile_cmd",
    "sacoplan.commands.inspect_cmd",
    "sacoplan.commands.png2txt_cmd",
    "sacoplan.commands.replan_cmd",
    "sacoplan.commands.report_cmd",
    "sacoplan.commands.solve_cmd",
    "sacoplan.commands.sweep_cmd",
    "sacoplan.commands.validate_cmd",
    "sacoplan.commands.whatif_cmd",
    "sacoplan.energy.cli",
]
MESSAGE_LIMIT = 400  # characters of one error line


def build_parser() -> argparse.ArgumentParser:
    """The ``sacoplan`` parser, each command registered by its own module."""
    parser = argparse.ArgumentParser(
        prog="sacoplan",
        description="Plan ISS solar-array operations; energy-threshold onboard plans. "
        "Exit codes: 0 ok, 1 violations / no valid plan, 2 bad input, 3 internal error.",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    parser.add_argument("--verbose", action="store_true",
                        help="show library warnings and cache repairs")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:  # a command not built yet
            if exc.name and name.startswith(exc.name):
                continue
            raise
        module.register(sub)
    return parser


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
    if saved_cv2 is not None:
        cv2.setLogLevel(3 if verbose else 0)  # 3 warnings, 0 silent
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("default" if verbose else "ignore")
            yield
    finally:
        logging.captureWarnings(False)
        root.handlers = saved_handlers
        root.setLevel(saved_level)
        if saved_cv2 is not None:
            cv2.setLogLevel(saved_cv2)


def main(argv: list[str] | None = None) -> int:
    """Run one command and map every error to its exit code (docs/errors.md)."""
    parser = build_parser()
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
