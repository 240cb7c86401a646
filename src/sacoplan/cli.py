"""Command-line entry point: ``sacoplan COMMAND ...``.

Each command lives in its own module and registers itself through ``register(subparsers)``; the
handler returns the exit code. User-input errors print one line and exit 2 (``--debug`` shows the
traceback).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback

from sacoplan.errors import SacoplanError

# module path -> provides register(subparsers)
COMMAND_MODULES = [
    "sacoplan.commands.compile_cmd",
    "sacoplan.commands.inspect_cmd",
    "sacoplan.commands.png2txt_cmd",
    "sacoplan.commands.replan_cmd",
    "sacoplan.commands.report_cmd",
    "sacoplan.commands.solve_cmd",
    "sacoplan.commands.validate_cmd",
    "sacoplan.commands.whatif_cmd",
    "sacoplan.energy.cli",
]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sacoplan",
        description="Plan ISS solar-array operations; energy-threshold onboard plans.",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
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


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except SacoplanError as exc:
        if args.debug:
            traceback.print_exc()
        print(f"sacoplan: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("sacoplan: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
