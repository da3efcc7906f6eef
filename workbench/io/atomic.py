"""Atomic output directories: a command's ``--out`` is at every moment either the previous complete directory or
the new complete one, never a mixture, never half written.

::

    out = check_output_dir(args.out)            # first, before any work: refuse a path that cannot be written
    ...                                          # the long computation
    with atomic_output(out, command="validate", inputs={"events": input_record(events)}) as tmp:
        write_csv(table, tmp / "events.csv")     # write everything into tmp
    # here out holds the new files and manifest.json; on an exception out is unchanged and tmp is gone

How: the files are written into a temporary directory next to the target (same file system); a manifest
(``manifest.json``: every file with its sha256 and size, the run's command and inputs, the package version, the
time) is written last; then the temporary directory is moved into place.  An existing target is swapped with the
new directory in one step by ``renameat2(RENAME_EXCHANGE)`` (Linux) and then removed; where that call does not
exist the swap is a pair of renames with SIGTERM, SIGINT and SIGHUP blocked in between (a signal arriving then is
delivered after the second rename).  A run killed while writing leaves the target untouched and a stale temporary
directory, removed by the next run into the same target.

A command that writes one FILE (``workbench wheel-modes --out modes.csv``) checks it with
:func:`check_output_file` first and writes it with :func:`atomic_file`: into a temporary file next to it, renamed
over the target when complete (``os.replace``), so the file is the previous one or the new one, never a part.

Concurrent runs into one target are refused: a run holds an ``fcntl`` lock on ``.<name>.lock`` next to the target
for the whole write.  An existing target is replaced only if it is empty or an output directory of the workbench
(it has ``manifest.json``): ``--out ~`` never deletes a home directory.
"""
from __future__ import annotations

import contextlib
import ctypes
import fcntl
import json
import os
import shutil
import signal
import tempfile
import time
from pathlib import Path
from typing import Iterator

from ..datasets import sha256
from ..errors import OutputError

__all__ = ["MANIFEST", "check_output_dir", "atomic_output", "write_manifest", "verify_manifest", "input_record",
           "package_version", "check_output_file", "atomic_file"]

MANIFEST = "manifest.json"
_FORMAT = "squeal-workbench output directory"
_AT_FDCWD = -100
_RENAME_EXCHANGE = 2
_BLOCKED = (signal.SIGTERM, signal.SIGINT, signal.SIGHUP)
_RANDOM = "?" * 8        # the random part of tempfile.mkdtemp's names


def package_version() -> str:
    """The installed version of the workbench (``"unknown"`` when run from a source tree without metadata).

    Returns
    -------
    str
    """
    from importlib import metadata
    try:
        return metadata.version("squeal-workbench")
    except metadata.PackageNotFoundError:
        return "unknown"


def input_record(path) -> dict:
    """An input file as the manifest records it.

    Parameters
    ----------
    path : str or pathlib.Path
        An input file of the run.

    Returns
    -------
    dict
        ``{"path": absolute path, "sha256": its hash}``.
    """
    path = Path(path)
    return {"path": str(path.resolve()), "sha256": sha256(path)}


def _is_ours(path: Path) -> bool:
    try:
        doc = json.loads((path / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(doc, dict) and doc.get("format") == _FORMAT


def _lock_path(target: Path) -> Path:
    return target.parent / f".{target.name}.lock"


def _holder(target: Path) -> str | None:
    """The pid (as text) of another run holding the target's lock, or None."""
    try:
        fd = os.open(_lock_path(target), os.O_RDONLY)
    except OSError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
    finally:
        os.close(fd)
    return None


def check_output_dir(path) -> Path:
    """Refuse, before any work, an output path that cannot become a complete output directory.

    Call it first in every command that writes ``--out`` (a wrong path is then reported at once, not after the
    computation), then write with :func:`atomic_output`.

    Parameters
    ----------
    path : str or pathlib.Path
        The ``--out`` of a command.

    Returns
    -------
    pathlib.Path
        The absolute target directory (symbolic links resolved).  An existing file, a device such as
        ``/dev/null``, a path under a file, a path whose directory is not writable, an existing non-empty
        directory without ``manifest.json`` (not an output of the workbench) and a target another run is
        writing into are an :class:`~workbench.errors.OutputError` naming the path and the rule.
    """
    return _checked(path, probe_lock=True)


def _checked(path, probe_lock: bool) -> Path:
    raw = Path(path).expanduser()
    if str(path) == "" or raw == Path("/"):
        raise OutputError(path, "an output directory needs a name (not '' or /)")
    target = raw.resolve()
    if target.exists() and not target.is_dir():
        kind = "an existing file" if target.is_file() else "not a directory (a device or a pipe)"
        raise OutputError(path, f"is {kind}: --out must be a directory, new or an earlier output of the workbench")
    if target.is_dir():
        if any(target.iterdir()) and not _is_ours(target):
            raise OutputError(path, f"exists and is not an output directory of the workbench (no {MANIFEST}): "
                                    "refusing to replace it; give a new or empty directory")
        if not os.access(target, os.W_OK | os.X_OK):
            raise OutputError(path, "is not writable")
    ancestor = _writable_ancestor(path, target)
    _probe(path, ancestor)
    holder = _holder(target) if probe_lock else None
    if holder is not None:
        raise OutputError(path, f"another run (pid {holder}) is writing into it: wait for it or choose another "
                                "--out")
    return target


def _writable_ancestor(path, target: Path) -> Path:
    """The nearest existing ancestor of ``target``, refused unless it is a directory this process may write into."""
    ancestor = target.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputError(path, f"lies under {ancestor}, which is a file, not a directory")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        raise OutputError(path, f"cannot be written: {ancestor} is not writable")
    return ancestor


def _probe(path, directory: Path) -> None:
    """Create and remove a file in ``directory``: a read-only file system or a virtual one such as /proc passes
    ``os.access`` (for root always) but cannot be written."""
    try:
        with tempfile.TemporaryFile(dir=directory, prefix=".workbench-probe-"):
            pass
    except OSError as exc:
        raise OutputError(path, f"cannot be written: creating a file in {directory} fails "
                                f"({exc.strerror or type(exc).__name__})") from None


class _Lock:
    """An exclusive, non-blocking ``flock`` on ``.<name>.lock`` next to the target (removed on release)."""

    def __init__(self, target: Path):
        self.path = _lock_path(target)
        self.target = target
        while True:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
                os.close(fd)
                raise OutputError(target, f"another run (pid {holder}) is writing into it: wait for it or choose "
                                          "another --out") from None
            try:
                same = os.path.samestat(os.fstat(fd), os.stat(self.path))
            except FileNotFoundError:
                same = False
            if same:           # not a lock file that its holder removed between our open and flock
                os.ftruncate(fd, 0)
                os.pwrite(fd, str(os.getpid()).encode(), 0)
                self.fd = fd
                return
            os.close(fd)

    def release(self) -> None:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path)
        os.close(self.fd)


def _files(directory: Path) -> list[Path]:
    return sorted(p for p in directory.rglob("*") if p.is_file() and p.relative_to(directory).as_posix() != MANIFEST)


def write_manifest(directory, *, command: str | None = None, inputs: dict | None = None) -> Path:
    """Write ``manifest.json`` into ``directory``: every other file with its sha256 and size, and the run.

    Parameters
    ----------
    directory : str or pathlib.Path
        The (temporary) output directory, complete.
    command : str, optional
        The command that wrote it.
    inputs : dict, optional
        The run's inputs and options (JSON-serialisable; other values are written as text).  Use
        :func:`input_record` for input files.

    Returns
    -------
    pathlib.Path
        The manifest.
    """
    directory = Path(directory)
    files = {p.relative_to(directory).as_posix(): {"sha256": sha256(p), "bytes": p.stat().st_size}
             for p in _files(directory)}
    doc = {"format": _FORMAT, "version": 1, "package": "squeal-workbench", "package_version": package_version(),
           "command": command, "inputs": inputs or {},
           "created_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "files": files}
    path = directory / MANIFEST
    path.write_text(json.dumps(doc, indent=2, sort_keys=True, default=str) + "\n", encoding="utf-8")
    return path


def verify_manifest(directory) -> list[str]:
    """Check an output directory against its manifest.

    Parameters
    ----------
    directory : str or pathlib.Path
        An output directory written by :func:`atomic_output`.

    Returns
    -------
    list of str
        The problems (empty if the directory holds exactly the files of its manifest with their hashes).
    """
    directory = Path(directory)
    try:
        doc = json.loads((directory / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        return [f"{directory}: no readable {MANIFEST} ({type(exc).__name__})"]
    listed = doc.get("files", {}) if isinstance(doc, dict) else {}
    found = {p.relative_to(directory).as_posix(): p for p in _files(directory)}
    problems = [f"{name}: listed in the manifest but missing" for name in sorted(set(listed) - set(found))]
    problems += [f"{name}: not listed in the manifest" for name in sorted(set(found) - set(listed))]
    problems += [f"{name}: sha256 differs from the manifest" for name in sorted(set(listed) & set(found))
                 if sha256(found[name]) != listed[name].get("sha256")]
    return problems


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically with ``renameat2(RENAME_EXCHANGE)``; False where the call is not available."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (38, 22, 95):              # ENOSYS, EINVAL (file system without exchange), EOPNOTSUPP
        return False
    raise OSError(err, os.strerror(err), str(b))


@contextlib.contextmanager
def _signals_blocked():
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _BLOCKED)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _swap_into_place(new: Path, target: Path, exchange: bool = True) -> None:
    if not os.path.lexists(target) or (target.is_dir() and not any(target.iterdir())):
        os.rename(new, target)           # onto nothing or an empty directory: one atomic rename
        return
    if exchange and _exchange(new, target):
        shutil.rmtree(new)               # new now holds the previous directory
        return
    old = Path(tempfile.mkdtemp(prefix=f".{target.name}.old-", dir=target.parent))
    os.rmdir(old)
    with _signals_blocked():
        os.rename(target, old)
        os.rename(new, target)
    shutil.rmtree(old)


def _clean_stale(target: Path) -> None:
    """Remove what a killed run left next to the target (we hold its lock: nothing else is writing)."""
    parent = target.parent
    olds = sorted(parent.glob(f".{target.name}.old-{_RANDOM}"), key=lambda p: p.stat().st_mtime)
    if olds and not os.path.lexists(target):
        os.rename(olds.pop(), target)     # killed (SIGKILL) between the two renames: the previous one is back
    for stale in olds + list(parent.glob(f".{target.name}.tmp-{_RANDOM}")):
        shutil.rmtree(stale, ignore_errors=True)


#: whether the swap may use renameat2 (tests set it False to exercise the rename pair)
USE_EXCHANGE = True


@contextlib.contextmanager
def atomic_output(path, *, command: str | None = None, inputs: dict | None = None) -> Iterator[Path]:
    """Write an output directory atomically (module docstring): yields a temporary directory to write into.

    Parameters
    ----------
    path : str or pathlib.Path
        The target directory (checked by :func:`check_output_dir`; created with its parents).
    command : str, optional
        Recorded in the manifest.
    inputs : dict, optional
        Recorded in the manifest (:func:`write_manifest`).

    Yields
    ------
    pathlib.Path
        The temporary directory; when the block ends without an exception the manifest is written and the
        directory replaces the target; on an exception it is removed and the target is unchanged.
    """
    target = check_output_dir(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        lock = _Lock(target)
    except OSError as exc:
        raise OutputError(path, f"cannot be written ({exc.strerror or type(exc).__name__})") from None
    try:
        _clean_stale(target)
        _checked(target, probe_lock=False)   # again under the lock: the target may have changed meanwhile
        try:
            tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.tmp-", dir=target.parent))
        except OSError as exc:
            raise OutputError(path, f"cannot be written ({exc.strerror or type(exc).__name__})") from None
        try:
            yield tmp
            write_manifest(tmp, command=command, inputs=inputs)
            _swap_into_place(tmp, target, exchange=USE_EXCHANGE)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
    finally:
        lock.release()


def check_output_file(path) -> Path:
    """Refuse, before any work, an output file path that cannot be written.

    Parameters
    ----------
    path : str or pathlib.Path
        The ``--out`` of a command that writes one file.

    Returns
    -------
    pathlib.Path
        The absolute path (symbolic links resolved).  A directory, a device such as ``/dev/null`` or a pipe, a
        path under a file and a path whose directory is not writable are an :class:`~workbench.errors.OutputError`
        naming the path and the rule; an existing regular file is replaced (by :func:`atomic_file`).
    """
    raw = Path(path).expanduser()
    if str(path) == "" or raw == Path("/"):
        raise OutputError(path, "an output file needs a name (not '' or /)")
    target = raw.resolve()
    if target.is_dir():
        raise OutputError(path, "is a directory: --out names the file to write")
    if target.exists() and not target.is_file():
        raise OutputError(path, "is not a regular file (a device or a pipe): --out names the file to write")
    ancestor = _writable_ancestor(path, target)
    if target.exists() and not os.access(target, os.W_OK):
        raise OutputError(path, "is not writable")
    _probe(path, ancestor)
    return target


@contextlib.contextmanager
def atomic_file(path) -> Iterator[Path]:
    """Write one output file atomically: yields a temporary path next to it, renamed over ``path`` when complete.

    Parameters
    ----------
    path : str or pathlib.Path
        The target file (checked by :func:`check_output_file`; its directory is created with its parents).

    Yields
    ------
    pathlib.Path
        The temporary file to write; when the block ends without an exception it replaces the target
        (``os.replace``); on an exception it is removed and the target is unchanged.
    """
    target = check_output_file(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=f".{target.name}.tmp-", suffix=target.suffix, dir=target.parent)
    except OSError as exc:
        raise OutputError(path, f"cannot be written ({exc.strerror or type(exc).__name__})") from None
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
