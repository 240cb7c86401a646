"""``sacoplan png2txt TABLE.png [-o OUT.txt]``: the spec §4 converter (R/Y/G characters)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from sacoplan.atomic import write_text
from sacoplan.errors import InputError
from sacoplan.parse.table_png import classes_to_text, decode_table


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``sacoplan png2txt`` to the parser."""
    p = sub.add_parser("png2txt", help="convert a constraint table PNG to R/Y/G text")
    p.add_argument("table", help="360 × 360 PNG table")
    p.add_argument("-o", "--output", help="output .txt (default: standard output)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Convert one table PNG to the spec §4 text form."""
    path = Path(args.table)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read ({exc.strerror})", file=str(path)) from None
    text = classes_to_text(decode_table(data, str(path)))
    if args.output:
        write_text(args.output, text)
    else:
        sys.stdout.write(text)
    return 0
