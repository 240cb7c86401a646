"""Crash-safe outputs: one file replaced atomically, or a folder of files replaced as a set.

A set is written into a temporary folder beside OUT (files and folders fsynced), then swapped
with OUT in one ``renameat2(RENAME_EXCHANGE)`` where the kernel has it (Linux), else by two
renames with the old set kept until the new one is in place; a later run restores or removes
what a killed run left (docs/decisions.md, "Outputs as a set"). Files get mode 0666 minus the
umask, like any file a program creates.

One writer at a time: a writer holds ``.OUT.lock`` beside OUT (``flock``, the holder's pid
and kind inside) while it writes. A set write waits for another set write (they take
milliseconds to seconds); a writer that holds OUT for its whole run (a sweep appending its
rows) makes every other writer stop with ``OutputBusy`` naming its pid ("Two writers, one
folder" in docs/decisions.md).
"""

from __future__ import annotations

import ctypes
import errno
import fcntl
import os
import secrets
import shutil
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path, PurePosixPath

MANIFEST = ".sacoplan-set"  # the names of the files of the set, one a line
_TMP, _OLD = "tmp", "old"
SET, RUN = "set", "run"  # a lock held for one set write, or for a whole run
_POLL_SECONDS = 0.05


class OutputBusy(OSError):
    """Another sacoplan process is writing OUT for its whole run (exit 2: bad input)."""


# --- one writer of a folder at a time ------------------------------------------------------

_held: dict[Path, int] = {}  # this process's locks: OUT -> depth (a run's own set writes)


def lock_path(out: str | os.PathLike[str]) -> Path:
    """The lock file of ``out``: beside it, so it is not part of the set."""
    out = Path(out).absolute()
    return out.parent / f".{out.name}.lock"


@contextmanager
def holding(out: str | os.PathLike[str], kind: str = SET) -> Iterator[None]:
    """Hold ``out`` for writing. ``kind`` SET waits while another process writes a set there
    and raises ``OutputBusy`` if one holds it for a run; RUN never waits. Re-entrant in one
    process. The lock file is removed on release (a waiter checks it still locks the file
    the path names, so a removed file is never held by two)."""
    out = Path(out).absolute()
    if out in _held:
        _held[out] += 1
        try:
            yield
        finally:
            _held[out] -= 1
        return
    out.parent.mkdir(parents=True, exist_ok=True)
    path = lock_path(out)
    fd = _acquire(out, path, kind)
    _held[out] = 1
    try:
        yield
    finally:
        del _held[out]
        try:
            path.unlink(missing_ok=True)
        finally:
            os.close(fd)  # releases the flock


def _acquire(out: Path, path: Path, kind: str) -> int:
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            if kind == RUN or holder[1] != SET:
                raise OutputBusy(errno.EBUSY, f"{out} is being written by another sacoplan "
                                 f"(pid {holder[0] or '?'})") from None
            time.sleep(_POLL_SECONDS)
            continue
        except BaseException:
            os.close(fd)
            raise
        try:
            same = os.fstat(fd).st_ino == os.stat(path).st_ino
        except FileNotFoundError:
            same = False
        if not same:  # the holder removed it as we opened it: take the one the path names
            os.close(fd)
            continue
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()} {kind}\n".encode())
        return fd


def _holder(fd: int) -> tuple[str, str]:
    """(pid, kind) written by the lock's holder; the kind SET while it has not written yet
    (it is about to: wait for it)."""
    try:
        text = os.pread(fd, 64, 0).decode("ascii", "replace").split()
    except OSError:
        text = []
    return (text[0], text[1]) if len(text) == 2 else ("", SET)


# --- one file ------------------------------------------------------------------------------

def write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Replace ``path`` with ``data`` in one rename (fsynced first)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    _clean_stale(path.parent, f".{path.name}.")
    tmp = path.parent / f".{path.name}.{os.getpid()}-{secrets.token_hex(4)}.tmp"
    try:
        _write_synced(tmp, data)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)


def write_text(path: str | os.PathLike[str], text: str) -> None:
    """``write_bytes`` for text: UTF-8, replaced atomically."""
    write_bytes(path, text.encode("utf-8"))


# --- a set of files ------------------------------------------------------------------------

def write_output_set(out: str | os.PathLike[str], files: Mapping[str, bytes | str]) -> list[Path]:
    """Make ``out`` hold ``files`` (relative POSIX names -> content, str written as UTF-8).

    Readers see the previous set or the new one, never a mix. Entries of ``out`` that no
    sacoplan run wrote (not in the previous set's manifest) are kept: they are hard-linked
    (copied where links are not possible) into the new set before the swap. Returns the paths
    written, in ``files`` order. An ``out`` that is a symlink to a folder stays one.
    """
    out = Path(out).absolute()
    if out.is_symlink():
        out = out.resolve()  # replace the folder it points to, keep the link
    names = [_check_name(n) for n in files]
    out.parent.mkdir(parents=True, exist_ok=True)
    with holding(out, SET):
        try:
            return _write_set(out, files, names)
        except OSError as exc:
            if isinstance(exc, OutputBusy) or not _names_ours(exc, out):
                raise
            # the machine refused inside a temporary folder: say it of OUT, not of that
            raise OSError(exc.errno, exc.strerror or str(exc), str(out)) from exc


def _names_ours(exc: OSError, out: Path) -> bool:
    prefix = f".{out.name}."
    return any(isinstance(f, str | bytes) and prefix in os.fsdecode(f)
               for f in (exc.filename, exc.filename2))


def _write_set(out: Path, files: Mapping[str, bytes | str], names: list[str]) -> list[Path]:
    recover(out)
    tmp = _fresh_dir(out, _TMP)
    try:
        for name, content in files.items():
            data = content.encode("utf-8") if isinstance(content, str) else bytes(content)
            target = tmp / name
            _mkdirs(tmp, target.parent)
            _write_synced(target, data)
        _write_synced(tmp / MANIFEST, "".join(f"{n}\n" for n in names).encode("utf-8"))
        if out.is_dir():
            _carry_over(out, tmp, set(names))
        for d in sorted({(tmp / n).parent for n in names} | {tmp}, key=lambda p: -len(p.parts)):
            _fsync_dir(d)
        _swap_into_place(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return [out / n for n in files]


def recover(out: str | os.PathLike[str]) -> None:
    """Undo what a killed ``write_output_set`` left beside ``out``: a half-written new set is
    removed; an old set whose new one never arrived is put back."""
    out = Path(out).absolute()
    if out not in _held:
        _clear_stale_lock(out)
    try:
        leftovers = sorted(out.parent.glob(f".{out.name}.*-*"))
    except OSError:
        return
    for p in leftovers:
        kind, _, rest = p.name[len(out.name) + 2:].partition("-")
        if kind not in (_TMP, _OLD) or _alive(rest.split("-", 1)[0]):
            continue
        if kind == _OLD and not out.exists():
            os.rename(p, out)
        else:
            shutil.rmtree(p, ignore_errors=True)


def _clear_stale_lock(out: Path) -> None:
    """Remove the lock file a killed writer left (no process holds it)."""
    path = lock_path(out)
    try:
        fd = os.open(path, os.O_RDWR)
    except OSError:
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        if os.fstat(fd).st_ino == os.stat(path).st_ino:
            path.unlink()
    except OSError:
        pass  # held by a live writer, or gone already
    finally:
        os.close(fd)


def _check_name(name: str) -> str:
    p = PurePosixPath(name)
    if p.is_absolute() or not p.parts or ".." in p.parts or name == MANIFEST:
        raise ValueError(f"output file name {name!r} must be relative, inside the folder")
    return str(p)


def _fresh_dir(out: Path, kind: str) -> Path:
    while True:
        d = out.parent / f".{out.name}.{kind}-{os.getpid()}-{secrets.token_hex(4)}"
        try:
            d.mkdir(mode=0o777)  # minus the umask
            return d
        except FileExistsError:
            continue


def _mkdirs(root: Path, d: Path) -> None:
    if d != root and not d.is_dir():
        _mkdirs(root, d.parent)
        d.mkdir(mode=0o777)


def _carry_over(old: Path, new: Path, written: set[str]) -> None:
    """Link the previous folder's foreign entries (not sacoplan's, not overwritten) into new."""
    try:
        ours = set((old / MANIFEST).read_text(encoding="utf-8").split())
    except (OSError, UnicodeDecodeError):
        ours = set()
    ours.add(MANIFEST)
    for root, dirs, filenames in os.walk(old):
        rel = Path(root).relative_to(old)
        for f in filenames + [d for d in dirs if (Path(root) / d).is_symlink()]:
            name = (rel / f).as_posix()
            if name in ours or name in written or (new / name).exists():
                continue
            src, dst = Path(root) / f, new / name
            _mkdirs(new, dst.parent)
            if src.is_symlink():
                os.symlink(os.readlink(src), dst)
                continue
            try:
                os.link(src, dst)
            except OSError:
                shutil.copy2(src, dst)
        for d in dirs:
            if not (Path(root) / d).is_symlink():
                _mkdirs(new, new / rel / d)


def _swap_into_place(new: Path, out: Path) -> None:
    if not out.exists():
        os.rename(new, out)
    elif out.is_dir() and _exchange(new, out):
        shutil.rmtree(new, ignore_errors=True)  # holds the old set now
    elif out.is_dir():
        old = _fresh_dir(out, _OLD)
        old.rmdir()
        os.rename(out, old)  # a crash here: recover() puts ``old`` back
        os.rename(new, out)
        shutil.rmtree(old, ignore_errors=True)
    else:
        raise NotADirectoryError(errno.ENOTDIR, "output path exists and is not a folder",
                                 str(out))
    _fsync_dir(out.parent)


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap two paths (Linux renameat2); False where the system cannot."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    rc = fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    return rc == 0


# --- helpers -------------------------------------------------------------------------------

def _write_synced(path: Path, data: bytes) -> None:
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # minus the umask
    try:
        view = memoryview(data)
        while view:
            view = view[os.write(fd, view):]
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(d: Path) -> None:
    try:
        fd = os.open(d, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass  # some filesystems cannot sync a folder
    finally:
        os.close(fd)


def _alive(pid_text: str) -> bool:
    """Whether the run that made a temporary file is still running (then leave it alone)."""
    try:
        pid = int(pid_text)
    except ValueError:
        return False
    if pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _clean_stale(folder: Path, prefix: str) -> None:
    try:
        stale = list(folder.glob(f"{prefix}*.tmp"))
    except OSError:
        return
    for p in stale:
        pid = p.name[len(prefix):].split("-", 1)[0]
        if not _alive(pid):
            p.unlink(missing_ok=True)
