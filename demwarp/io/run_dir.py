"""A run's output folder, owned by one run at a time.

A run takes the folder's lock (``.demwarp.lock``: created exclusively, holding the owner's PID) before it writes
anything, and gives it back when it ends. A second run on a folder in use is refused and touches nothing; a lock
left by a run that died (its PID no longer runs) is taken over. A new run refuses a folder that holds another run's
files unless asked to replace them (``--overwrite``: the old files, ``vtk/`` included, are removed first). A run
replaces its files, never writes through a symbolic link. Each run has an id, written into its result file and its
checkpoints, so that ``--resume`` can tell a foreign checkpoint.
"""

from __future__ import annotations

import errno
import os
import shutil
import uuid
from pathlib import Path

from ..errors import ConfigError

#: the files a run writes in its folder (and ``vtk/``)
RUN_FILES = ("result.h5", "checkpoint.h5", "checkpoint.h5.tmp", "scene.yaml", "result.xdmf", "result.xdmf2")
LOCK = ".demwarp.lock"


def new_run_id() -> str:
    """A fresh run id (32 hex digits)."""
    return uuid.uuid4().hex


def _alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # (it runs, as another user)
        return True
    return True


class RunDirectory:
    """The output folder ``path`` of one run: ``mode`` ``new`` (refuse another run's files), ``overwrite`` (remove
    them) or ``resume`` (continue the run there). ``option`` names where the folder was given, for messages, and
    ``taken`` says what a user can do about a folder that holds another run (the caller's wording: a command line's
    options, an API's arguments)."""

    def __init__(self, path, *, mode: str = "new", option: str = "out", taken: str = "choose another folder"):
        self.path = Path(path)
        self.option = option
        self.taken = taken
        self._locked = False
        self._make()
        self._lock()
        try:
            if mode == "new":
                self._refuse_existing_run()
            elif mode == "overwrite":
                self._clear()
            self._unlink_symlinks()
        except BaseException:
            self.release()
            raise

    def _fail(self, message):
        raise ConfigError([(self.option, f"{self.path}: {message}")])

    def _make(self):
        p = self.path
        if p.exists() and not p.is_dir():
            self._fail("is a file, not a folder")
        try:
            p.mkdir(parents=True, exist_ok=True)
        except (FileExistsError, NotADirectoryError):
            self._fail("cannot be made: a part of the path is a file")
        except OSError as exc:
            self._fail(f"cannot be made ({exc.strerror or exc})")
        if not os.access(p, os.W_OK | os.X_OK):
            self._fail("is not writable")

    def _lock(self):
        lock = self.path / LOCK
        for _ in range(2):
            try:
                fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                try:
                    pid = int(lock.read_text().strip() or 0)
                except (OSError, ValueError):
                    pid = 0
                if _alive(pid) and pid != os.getpid():
                    self._fail(f"is in use by another run (process {pid}); wait for it to end or choose another "
                               f"folder")
                lock.unlink(missing_ok=True)  # a lock left by a run that died: taken over
                continue
            except OSError as exc:
                self._fail(f"cannot be locked ({exc.strerror or exc})")
            with os.fdopen(fd, "w") as fh:
                fh.write(str(os.getpid()))
            self._locked = True
            return
        self._fail("cannot be locked")

    def _existing(self) -> list:
        found = [name for name in RUN_FILES if (self.path / name).exists() or (self.path / name).is_symlink()]
        if (self.path / "vtk").exists():
            found.append("vtk/")
        return found

    def _refuse_existing_run(self):
        found = self._existing()
        if found:
            self._fail(f"holds a run already ({', '.join(found)}); {self.taken}")

    def _clear(self):
        for name in RUN_FILES:
            target = self.path / name
            if target.is_symlink() or target.exists():
                target.unlink()
        vtk = self.path / "vtk"
        if vtk.is_symlink():
            vtk.unlink()
        elif vtk.exists():
            shutil.rmtree(vtk)

    def _unlink_symlinks(self):
        """A file of the run that is a symbolic link is removed (the run writes a new file in its place)."""
        for name in RUN_FILES:
            if (self.path / name).is_symlink():
                (self.path / name).unlink()
        vtk = self.path / "vtk"
        if vtk.is_symlink():
            vtk.unlink()

    def release(self):
        """Give the folder back (remove the lock)."""
        if self._locked:
            try:
                (self.path / LOCK).unlink(missing_ok=True)
            except OSError:
                pass
            self._locked = False

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.release()
        return False


def room_left(folder, file=None) -> float:
    """Bytes ``file`` (in ``folder``; None: a new file) may still grow by: the disk's free space, and the
    process's file-size limit less the file's size."""
    import resource

    free = float(shutil.disk_usage(folder).free)
    soft, _ = resource.getrlimit(resource.RLIMIT_FSIZE)
    if soft == resource.RLIM_INFINITY:
        return free
    size = float(os.path.getsize(file)) if file is not None and os.path.exists(file) else 0.0
    return min(free, float(soft) - size)


def ensure_room(folder, nbytes: float, what: str, file=None):
    """Raise :class:`~demwarp.errors.OutputError` before writing ``what`` (about ``nbytes``, into ``file``, or a
    new file) in ``folder`` when the disk or the file-size limit has no room for it: the HDF5 library may crash on
    a write that fails."""
    from ..errors import OutputError

    left = room_left(folder, file)
    if nbytes * 1.2 + 65536 > left:  # (with room for HDF5's own metadata)
        raise OutputError(f"no room to write {what} in {folder} ({nbytes / 1e6:.1f} MB needed, {left / 1e6:.1f} MB "
                          f"left on the disk or under the file-size limit): free some space; the last complete "
                          f"checkpoint is kept")


def no_space(exc: OSError) -> bool:
    """Whether an OSError is a full disk or a file-size limit."""
    return getattr(exc, "errno", None) in (errno.ENOSPC, errno.EFBIG, errno.EDQUOT)
