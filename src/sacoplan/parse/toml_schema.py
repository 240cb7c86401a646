"""Read a TOML file and check it against a small schema: unknown keys and wrong types are errors
naming the file and the key, so a typo (``angel = 10``) is never silently ignored.

A schema is a ``Table`` of keys to schemas; leaves are Python types (``int`` never accepts a
bool), ``Choice`` of strings, ``Items`` for arrays and ``Table(values=...)`` for tables whose keys
are free (checked by the caller). Hand-written because the two schemas we need are this small.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from sacoplan.errors import InputError, excerpt

MAX_TOML_BYTES = 1 << 20


@dataclass(frozen=True)
class Table:
    """A TOML table in a schema: named keys with their schemas, or free keys whose values share
    one."""

    keys: dict[str, Any] = field(default_factory=dict)
    values: Any = None  # schema of every value when the keys are free


@dataclass(frozen=True)
class Items:
    """A TOML array in a schema: every item has the schema ``item``."""

    item: Any


@dataclass(frozen=True)
class AnyOf:
    """A value in a schema that may take any of several schemas."""

    options: tuple[Any, ...]


def load_toml(path: str | Path) -> dict[str, Any]:
    """The parsed file, or an ``InputError`` naming it (missing, a folder, not UTF-8, not TOML,
    nested too deeply to read)."""
    path = Path(path)
    src = str(path)
    try:
        if path.stat().st_size > MAX_TOML_BYTES:
            raise InputError(f"{path.stat().st_size} bytes, too large for a settings file",
                             file=src)
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file not found", file=src) from None
    except IsADirectoryError:
        raise InputError("is a folder, expected a TOML file", file=src) from None
    except UnicodeDecodeError as exc:
        raise InputError(f"not UTF-8 text (byte {exc.start})", file=src) from None
    except OSError as exc:
        raise InputError(f"cannot read ({exc.strerror})", file=src) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML ({excerpt(str(exc))[1:-1]})", file=src) from None
    except RecursionError:
        raise InputError("not readable TOML (nested too deeply)", file=src) from None


def check(value: Any, schema: Any, src: str, key: str = "") -> None:
    """Raise an ``InputError`` at the first key of ``value`` that ``schema`` does not allow."""
    where = f"key {key!r}" if key else None
    if isinstance(schema, Table):
        if not isinstance(value, dict):
            raise InputError(f"expected a table, got {_kind(value)}", file=src, where=where)
        for k, v in value.items():
            sub = f"{key}.{k}" if key else k
            if schema.values is not None:
                check(v, schema.values, src, sub)
            elif k in schema.keys:
                check(v, schema.keys[k], src, sub)
            else:
                known = ", ".join(schema.keys) or "none"
                raise InputError(f"unknown key (known here: {known})", file=src,
                                 where=f"key {excerpt(sub)}")
    elif isinstance(schema, Items):
        if not isinstance(value, list):
            raise InputError(f"expected an array, got {_kind(value)}", file=src, where=where)
        for i, v in enumerate(value):
            check(v, schema.item, src, f"{key}[{i}]")
    elif isinstance(schema, AnyOf):
        for option in schema.options:
            try:
                check(value, option, src, key)
                return
            except InputError:
                continue
        raise InputError(f"{excerpt(value)} is none of: "
                         f"{', '.join(_name(o) for o in schema.options)}", file=src, where=where)
    elif not _is(value, schema):
        raise InputError(f"expected {_name(schema)}, got {_kind(value)} {excerpt(value)}",
                         file=src, where=where)


def _is(value: Any, kind: type) -> bool:
    if kind in (int, float) and isinstance(value, bool):
        return False
    if kind is float:
        return isinstance(value, int | float)
    return isinstance(value, kind)


def _name(schema: Any) -> str:
    if isinstance(schema, Table):
        return "a table"
    if isinstance(schema, Items):
        return f"an array of {_name(schema.item)}"
    if isinstance(schema, AnyOf):
        return " or ".join(_name(o) for o in schema.options)
    return {int: "an integer", float: "a number", str: "a string", bool: "true or false"}.get(
        schema, schema.__name__)


def _kind(value: Any) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "an array", dict: "a table"}.get(type(value), type(value).__name__)
