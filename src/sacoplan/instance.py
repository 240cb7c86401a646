"""An instance folder read into one model: timeline, configurations, headers and tables.

This is the one entry point later stages use (optimizer, compiler, solver, validator), so the
checks on input happen here, once, in the data-flow order parse → model → reduce. It sits
above the layers it assembles (``parse``, ``reduce``, ``rules``), so that ``model`` below them
imports none of them (docs/architecture.md).
"""

from __future__ import annotations

import os
import stat
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path, PurePosixPath

from sacoplan.errors import InputError, excerpt
from sacoplan.model.configurations import (
    Configuration,
    Unresolved,
    build_configurations,
    resolve_tables,
)
from sacoplan.model.headers import HeaderRow
from sacoplan.model.joints import JointState
from sacoplan.model.restrictions import FailedJoint
from sacoplan.model.timeline import Timeline
from sacoplan.model.vocabulary import TABLE_TYPES
from sacoplan.model.windows import scheduled
from sacoplan.parse.headers_xlsx import read_headers
from sacoplan.parse.initial_state import read_initial_state
from sacoplan.parse.timeline_cache import timeline_rows
from sacoplan.parse.timeline_pdf import read_timeline
from sacoplan.reduce.cache import TableCache
from sacoplan.reduce.loader import load_tables
from sacoplan.reduce.tables import ReducedTable
from sacoplan.rules.colours import ArrayTables

TIMELINE_FILE = "timeline.pdf"
HEADERS_FILE = "headers.xlsx"
TABLES_DIR = "tables"
INITIAL_STATE_FILE = "initial-state.toml"


@dataclass(frozen=True)
class Instance:
    """Everything later stages read of one instance folder; a changed instance (what-if,
    re-plan) is a new one (``dataclasses.replace``)."""

    path: Path
    timeline: Timeline
    headers: tuple[HeaderRow, ...]
    configurations: tuple[Configuration, ...]
    tables: dict[str, ReducedTable]  # by file name as the header file gives it
    initial_state: dict[str, JointState]
    unresolved: tuple[Unresolved, ...] = ()
    restrictions: tuple[FailedJoint, ...] = ()  # failed joints (what-if, re-plan)
    load_seconds: float = 0.0
    cache_hits: int = 0
    cache_misses: int = 0

    def __post_init__(self) -> None:
        for name in ("headers", "configurations", "unresolved"):  # read-only, whatever passed
            object.__setattr__(self, name, tuple(getattr(self, name)))

    @property
    def name(self) -> str:
        """The instance folder's name, as messages and reports title it."""
        return self.path.name

    @property
    def horizon_start(self) -> int:
        """Absolute minute of the horizon start (the first event's start)."""
        return self.timeline.horizon_start

    @property
    def horizon_end(self) -> int:
        """Absolute minute of the horizon end, the command line's override if any."""
        return self.timeline.horizon_end

    def table(self, cfg: Configuration, array: str, ttype: str) -> ReducedTable:
        """The reduced table of one type that applies to ``array`` in ``cfg``."""
        return self.tables[cfg.table(array, ttype).file]

    def array_tables(self, cfg: Configuration, array: str) -> ArrayTables:
        """The P, L, S, E tables that apply to ``array`` in ``cfg``."""
        return ArrayTables(*(self.table(cfg, array, t) for t in TABLE_TYPES))


def table_path(instance: Path, h: HeaderRow, tables: Path | None = None) -> Path:
    """The PNG a header row names, which must be a file inside ``tables/``: no ``..``, no
    absolute path, no symlink leading out (a header file cannot make us read other files).
    ``tables``: ``instance/tables`` resolved, when the caller has it (a load checks thousands
    of rows against one folder)."""
    if tables is not None and _plain_name(h.file):
        # the common case in one lstat: a plain name right in the folder, not a symlink
        try:
            mode = os.lstat(os.path.join(tables, h.file)).st_mode
        except FileNotFoundError:
            return instance.joinpath(TABLES_DIR, h.file)  # the loader says "not found"
        except OSError:
            mode = None
        if mode is not None and stat.S_ISREG(mode):
            return instance.joinpath(TABLES_DIR, h.file)
    return _checked_path(instance, h, tables)


def _plain_name(file: str) -> bool:
    """A single path component that ``PurePosixPath`` keeps as it is."""
    return bool(file) and "/" not in file and "\0" not in file and file not in (".", "..")


def _checked_path(instance: Path, h: HeaderRow, tables: Path | None) -> Path:
    where = f"row {h.row}, column 'file'"
    src = str(instance / HEADERS_FILE)
    name = PurePosixPath(h.file)
    if "\0" in h.file or name.is_absolute() or ".." in name.parts or not name.parts:
        raise InputError(f"File {excerpt(h.file)} must name a PNG inside {TABLES_DIR}/ "
                         "(a relative path without '..')", file=src, where=where)
    try:
        tables = tables or (instance / TABLES_DIR).resolve()
        target = _inside(tables, name)
    except (OSError, RuntimeError) as exc:  # a symlink loop
        raise InputError(f"File {excerpt(h.file)} cannot be resolved ({exc})", file=src,
                         where=where) from None
    if not target.is_relative_to(tables):
        raise InputError(f"File {excerpt(h.file)} leads outside {TABLES_DIR}/ (a symlink to "
                         f"{excerpt(str(target))})", file=src, where=where)
    if target.exists() and not target.is_file():
        raise InputError(f"File {excerpt(h.file)} is not a regular file", file=src, where=where)
    return instance / TABLES_DIR / name


def _inside(tables: Path, name: PurePosixPath) -> Path:
    """``(tables / name).resolve()`` for a resolved ``tables``: a plain file (or none) right
    in the folder is itself, without resolving every component of its path again."""
    direct = tables / name
    if len(name.parts) == 1:
        try:
            if not stat.S_ISLNK(os.lstat(direct).st_mode):
                return direct
        except FileNotFoundError:
            return direct
        except OSError:
            pass  # as resolve() would have it
    return direct.resolve()


def configure(timeline: Timeline, headers: list[HeaderRow], headers_file: str, *,
              strict: bool = True
              ) -> tuple[Timeline, list[Configuration], list[Unresolved]]:
    """Check the timeline, cut it into configurations and attach their tables: what loading
    derives from the events, and what a changed timeline (``sacoplan whatif``) derives again.

    Returns the timeline complete with its windows. ``strict``: an unresolved applicability
    is an error.
    """
    timeline = scheduled(timeline)
    configs = build_configurations(timeline)
    configs, unresolved = resolve_tables(configs, headers)
    if strict and unresolved:
        raise InputError(unresolved[0].message(headers_file)
                         + (f" (and {len(unresolved) - 1} more)" if len(unresolved) > 1 else ""))
    return timeline, configs, unresolved


def load_instance(
    path: str | Path,
    *,
    cache: TableCache | None = None,
    strict: bool = True,
    horizon_end: int | None = None,
    progress: Callable[[int, int], Callable[[int], None]] | None = None,
) -> Instance:
    """Read an instance folder.

    ``strict``: an unresolved applicability is an error; otherwise it is listed in
    ``Instance.unresolved`` (``inspect`` reports them all). ``progress(total, done)`` is
    given the table count and returns a per-table callback.
    """
    t0 = time.perf_counter()
    path = Path(path)
    if not path.is_dir():
        raise InputError("instance folder not found", file=str(path))
    cache = cache or TableCache()
    pdf = path / TIMELINE_FILE  # its rows come from the cache when the PDF is unchanged
    cached = cache.directory if cache.enabled else None
    rows = timeline_rows(pdf, cached)
    timeline = replace(read_timeline(pdf, rows), horizon_end_override=horizon_end)
    headers = read_headers(path / HEADERS_FILE, cached)
    initial = read_initial_state(path / INITIAL_STATE_FILE)
    timeline, configs, unresolved = configure(timeline, headers, str(path / HEADERS_FILE),
                                              strict=strict)
    files: dict[str, tuple[str, Path, str]] = {}
    try:
        tables_dir: Path | None = (path / TABLES_DIR).resolve()
    except (OSError, RuntimeError):
        tables_dir = None  # table_path says why, for the first row
    for h in headers:
        if h.file not in files:
            files[h.file] = (h.file, table_path(path, h, tables_dir),
                             f"{HEADERS_FILE} row {h.row}")
    tick = progress(len(files), 0) if progress else None
    tables = load_tables(files.values(), cache, tick)
    return Instance(path=path, timeline=timeline, headers=tuple(headers),
                    configurations=tuple(configs), tables=tables, initial_state=initial,
                    unresolved=tuple(unresolved),
                    load_seconds=time.perf_counter() - t0, cache_hits=cache.hits,
                    cache_misses=cache.misses)
