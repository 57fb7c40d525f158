"""Output directories: atomic writes, an exclusive lock, leftover temporaries, a writability probe.

Every file a command writes goes through :func:`write_atomic`: a temporary
``.STEM.PID.tmp.EXT`` beside the target, flushed, fsynced and renamed, so a reader
(or a crash) sees the old file or the new one, never half of one; when the
write fails the temporary is removed. :func:`remove_temporaries` deletes the
temporaries a killed process left behind.

:class:`DirLock` is the one lock of a run directory (``evolve``; ``sweep`` and
``train`` call it too): ``fcntl.flock`` on the directory itself, so taking it
writes nothing, and the kernel drops it when the process dies (even by
``kill -9``). A second process asking for it gets a :class:`UserError`.
"""

from __future__ import annotations

import errno
import json
import math
import os
import re
import tempfile
from pathlib import Path
from typing import Any

from .errors import UserError

_TMP = re.compile(r"\..+\.(\d+)\.tmp(\.\w+)?")  # .NAME.PID.tmp[.EXT]
_LEGACY_TMP = re.compile(r"\.[^.].*\.tmp")  # .NAME.tmp: what earlier versions left, e.g. .trajectory.csv.tmp (nothing writes it now)


def _tmp_path(path: Path) -> Path:
    """``.STEM.PID.tmp.EXT`` beside ``path`` (the extension kept for writers that read it, e.g. matplotlib)."""
    return path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")


def write_atomic(path: str | Path, data: bytes | str) -> None:
    """Write ``data`` to ``path`` through a temporary file + fsync + rename (the temporary never stays)."""
    path = Path(path)
    tmp = _tmp_path(path)
    raw = data.encode() if isinstance(data, str) else data
    try:
        with open(tmp, "wb") as fh:
            fh.write(raw)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError) and not exc.filename:  # a full disk: name the file being written
            exc.filename = str(path)
        raise


def write_with(path: str | Path, writer) -> None:
    """Atomic write through ``writer(tmp_path)`` (for writers that want a file name, e.g. CSV of a recording)."""
    path = Path(path)
    tmp = _tmp_path(path)
    try:
        writer(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError) and not exc.filename:  # a full disk: name the file being written
            exc.filename = str(path)
        raise


def finite_or_null(obj: Any, where: str = "", found: list[str] | None = None) -> Any:
    """``obj`` with every NaN / infinity replaced by None (JSON null); their paths appended to ``found``."""
    import numpy as np
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, np.ndarray):
        obj = obj.tolist()
    if isinstance(obj, float):
        if math.isfinite(obj):
            return obj
        if found is not None:
            found.append(where or "(top)")
        return None
    if isinstance(obj, dict):
        return {k: finite_or_null(v, f"{where}.{k}" if where else str(k), found) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, set)):
        return [finite_or_null(v, f"{where}[{i}]", found) for i, v in enumerate(obj)]
    return obj


def to_json(obj: Any) -> str:
    """Strict JSON text (no NaN / Infinity tokens: they become null)."""
    return json.dumps(finite_or_null(obj), indent=2, default=str, allow_nan=False) + "\n"


def write_json_atomic(path: str | Path, obj: Any) -> None:
    """Write strict JSON atomically (NaN / infinity written as null)."""
    write_atomic(path, to_json(obj))


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return False  # our own leftovers: a write of ours that is not running now
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_temporaries(directory: str | Path, recursive: bool = True) -> list[Path]:
    """Delete ``.STEM.PID.tmp.EXT`` files of processes no longer running (and older ``.NAME.tmp``); returns them."""
    d = Path(directory)
    if not d.is_dir():
        return []
    removed = []
    dirs = [d] + ([p for p in d.iterdir() if p.is_dir() and not p.is_symlink()] if recursive else [])
    for sub in dirs:
        for p in sub.iterdir():
            m = _TMP.fullmatch(p.name)
            stale = (not _alive(int(m.group(1)))) if m else bool(_LEGACY_TMP.fullmatch(p.name))
            if stale and p.is_file():
                p.unlink(missing_ok=True)
                removed.append(p)
    return removed


# directories of the operating system: results written straight into them would mix with its own files
# (/proc and /sys are left to the write probe: nothing can be written there, and it says so)
SYSTEM_DIRS = frozenset(Path(d) for d in ("/", "/bin", "/boot", "/dev", "/etc", "/home", "/lib", "/lib32", "/lib64",
                                          "/opt", "/run", "/sbin", "/srv", "/usr", "/usr/bin", "/usr/lib",
                                          "/usr/local", "/var"))
# file names other commands write into their directories (evolve, train, sweep, pareto, simulate, replay,
# compare, model): an output FILE never takes one of these names over
OTHER_COMMANDS_FILES = frozenset((
    "best.json", "best.pkl", "run.json", "config.ini", "stats.csv", "fitness.png", "learning.csv", "sweep.csv",
    "sweep.png", "table.md", "pareto.csv", "pareto.png", "report.md", "trajectory.csv", "summary.json",
    "angle.png", "energy.png", "animation.gif", "pump_phase.png", "pump_events.csv", "action_map.png",
    "amplitude.png", "pump_phase_amplitude.png", "compare.csv", "compare.json", "angle_velocity.png",
    "drive_overlay.png", "power.png"))
# the files that make a directory another command's results or run directory
RESULTS_DIR_MARKERS = ("run.json", "summary.json", "stats.csv", "learning.csv", "sweep.csv", "pareto.csv",
                       "report.md", "compare.csv")


def _api_name(path: Path, api: str | None, value: str | Path | None) -> str | None:
    """How the Python API names ``path`` in a message: ``out='DIR'`` (``api``: its keyword argument), or
    ``video='DIR/x.gif': DIR`` when ``path`` is the directory of ``value``, the file given; None without ``api``."""
    if api is None:
        return None
    return f"{api}={str(value)!r}: {path}" if value is not None else f"{api}={str(path)!r}"


def _refusal(cli: str, name: str | None, rest: str, api_rest: str | None = None) -> UserError:
    """UserError ``cli + rest``; in the Python API's words ``name + api_rest`` (or ``+ rest``) when it has a name."""
    return UserError(cli + rest, api=None if name is None else name + (rest if api_rest is None else api_rest))


def check_not_system_dir(path: str | Path, flag: str = "--out", api: str | None = None,
                         value: str | Path | None = None) -> None:
    """Refuse (UserError) a directory of the operating system (``/``, ``/usr``, ``/etc`` ...) as an output place.

    ``api``, ``value``: the Python API's keyword argument and value that gave ``path`` (see :func:`check_writable`)."""
    try:
        real = Path(path).resolve()
    except (OSError, RuntimeError):
        return
    if real in SYSTEM_DIRS:
        mine = f"results/{Path(value).name}" if value is not None else "results/"
        said = f" is a system directory ({real}): give a directory of your own, e.g. "
        raise _refusal(f"{flag} {path}", _api_name(Path(path), api, value), f"{said}{flag} results/",
                       f"{said}{api}={mine!r}")


def check_inside_checkpoints(path: str | Path, flag: str = "--out", api: str | None = None,
                             value: str | Path | None = None) -> None:
    """Refuse (UserError) ``path`` inside an evolve run's ``checkpoints/`` directory (resume reads every file there).

    ``api``, ``value``: as for :func:`check_writable`."""
    try:
        real = Path(path).resolve()
    except (OSError, RuntimeError):
        return
    for d in (real, *real.parents):
        if d.name == "checkpoints" and (d.parent / "run.json").exists():
            raise _refusal(f"{flag} {path}", _api_name(Path(path), api, value),
                           f" is inside the checkpoints of the run {d.parent}: give a directory outside the run, "
                           f"e.g. {d.parent}-replay")


def check_writable(path: str | Path, flag: str = "--out", api: str | None = None,
                   value: str | Path | None = None) -> None:
    """Refuse (UserError) unless ``path`` (a directory, existing or not) can be created and written.

    Refused too: a dangling symbolic link, a system directory (:data:`SYSTEM_DIRS`) and a place inside an
    evolve run's checkpoints. Probes with a real temporary file in the directory, or in its nearest
    existing ancestor when it does not exist yet, and removes it again. Messages name the place as the
    command line's ``flag`` does (``--out DIR``) and, for the Python API, by its keyword argument ``api``
    (``out='DIR'``; None: the command line's words only); ``value``: the file given there when ``path`` is
    its directory (the API's ``video='DIR/x.gif'``).
    """
    p = Path(path)
    check_not_system_dir(p, flag, api, value)
    check_inside_checkpoints(p, flag, api, value)
    cli, named = f"{flag} {p}", _api_name(p, api, value)
    if p.is_symlink() and not p.exists():
        raise _refusal(cli, named, f" is a symbolic link to {os.readlink(p)}, which does not exist: give an "
                                   f"existing directory or a new name, or remove the link")
    if p.exists() and not p.is_dir():
        raise _refusal(cli, named, " is a file, not a directory: give a directory")
    probe_dir = p
    while not probe_dir.exists():
        if probe_dir.parent == probe_dir:
            break
        probe_dir = probe_dir.parent
    if not probe_dir.is_dir():
        given = None if api is None else f"{api}={str(value if value is not None else p)!r}"
        raise _refusal(cli, given, f": {probe_dir} is a file, so {p} cannot be created")
    try:
        fd, name = tempfile.mkstemp(prefix=".swingbullet-probe.", suffix=f".{os.getpid()}.tmp", dir=probe_dir)
        os.close(fd)
        os.unlink(name)
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise _refusal(cli, named, f" is not writable ({reason} in {probe_dir}): choose a directory you can "
                                   f"write") from None


def check_file_writable(path: str | Path, flag: str = "--out", overwrite: bool = False,
                        api: str | None = None) -> None:
    """The one rule for every output FILE a user names: refuse a symbolic link (live or dangling: writing
    would either replace the link or go through it), a directory, another command's file (a name of
    :data:`OTHER_COMMANDS_FILES` in a results directory, even with ``overwrite``), an existing file (unless ``overwrite``),
    or a place that cannot be written. ``api``: the Python API's keyword argument that gave ``path``
    (``video``), for its wording (see :func:`check_writable`)."""
    p = Path(path)
    cli, named = f"{flag} {p}", _api_name(p, api, None)
    if p.is_symlink():
        target = os.readlink(p)
        state = "" if p.exists() else ", which does not exist"
        raise _refusal(cli, named, f" is a symbolic link to {target}{state}: give the file's own path or a new "
                                   f"name, or remove the link")
    if p.is_dir():
        raise _refusal(cli, named, " is a directory: give a file name")
    if p.name in OTHER_COMMANDS_FILES and p.exists() and any((p.parent / m).exists() for m in RESULTS_DIR_MARKERS):
        said = f" is a file another command wrote ({p.name} of the results in {p.parent}): give another name"
        raise _refusal(cli, named, f"{said} (--overwrite replaces only this command's own files)",
                       f"{said} ({api}= never replaces another command's files)")
    if p.exists() and not overwrite:
        raise UserError(f"{cli} already exists: add --overwrite to replace it, or choose another name")
    check_writable(p.parent if str(p.parent) else Path("."), flag, api, None if api is None else p)


_HELD: dict[int, Path] = {}  # fd -> directory, of the locks this process holds


def _close_in_child() -> None:
    """A forked worker must not keep the parent's lock alive after the parent dies."""
    for fd in list(_HELD):
        try:
            os.close(fd)
        except OSError:
            pass
    _HELD.clear()


os.register_at_fork(after_in_child=_close_in_child)


class DirLock:
    """Exclusive, non-blocking lock on a directory (``with DirLock(out): ...``).

    The directory must exist. A second holder, in this or another process,
    gets UserError("... is in use by another swingbullet process ...").
    """

    def __init__(self, directory: str | Path, what: str = "--out", api: str | None = None) -> None:
        self.directory = Path(directory)
        self.what = what
        self.api = api  # the Python API's keyword argument that gave the directory (out), for its wording
        self.fd: int | None = None

    def acquire(self) -> "DirLock":
        import fcntl
        fd = os.open(self.directory, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise _refusal(f"{self.what} {self.directory}", _api_name(self.directory, self.api, None),
                               " is in use by another swingbullet process: wait for it to finish, or choose "
                               "another directory") from None
            raise
        self.fd = fd
        _HELD[fd] = self.directory
        return self

    def release(self) -> None:
        if self.fd is not None:
            _HELD.pop(self.fd, None)
            os.close(self.fd)  # closing the last descriptor releases the flock
            self.fd = None

    def __enter__(self) -> "DirLock":
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


__all__ = ["DirLock", "OTHER_COMMANDS_FILES", "SYSTEM_DIRS", "check_file_writable", "check_inside_checkpoints",
           "check_not_system_dir", "check_writable", "finite_or_null", "remove_temporaries",
           "to_json", "write_atomic", "write_json_atomic", "write_with"]
