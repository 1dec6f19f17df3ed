"""Writing files safely: one helper for every file the tool writes (HDF5 results, figures,
report.md, wall_times.json), and the checks of an output path made before any work.

A file is written to a temporary file in the target's folder and linked into place only when
complete, so an interrupted run never leaves a half-written file, and an existing file is
never replaced unless the caller asks for it. On Linux the temporary file is anonymous
(O_TMPFILE): it has no name until it is complete, so not even a SIGKILL can leave it behind.
Elsewhere a named temporary file ``.NAME.PID.HEX.tmp`` is used (a stale one of a dead process
is removed by the next write to that folder). Files follow the process's umask.

Signals are held back while a file is written (see supercav_cli.interrupt); one that arrives
before the file is in place discards it.
"""

import os
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path

from supercav_cli import interrupt
from supercav_cli.errors import ConfigError, OutputError


def check_output(path, overwrite, what="--output", result_file=False):
    """Fail early, before any work, if writing ``path`` would be refused at the end: an empty
    name, a folder, something that is not a regular file (a device, a FIFO: never replaced,
    even with --overwrite), an existing file without ``overwrite``, a folder that cannot be
    created or written, or another run writing it (``lock_output``: taken here, before the
    existence check, and held until ``release_outputs``). ``result_file``: an HDF5 result
    named by the user, which must end in .h5 (ConfigError) and whose folder must exist unless
    it is the default outputs/ (_missing_result_folder)."""
    text = str(path)
    if not text.strip():
        raise OutputError(f"{what}: empty file name (allowed: a file name, e.g. "
                          f"outputs/result.h5)")
    if text.endswith(os.sep):
        raise OutputError(f"{path}: names a folder (ends with '{os.sep}'); give a file name "
                          f"in it, e.g. {Path(text) / 'result.h5'}")
    path = Path(path)
    lock_output(path)
    try:
        info = os.stat(path)
    except (FileNotFoundError, NotADirectoryError):  # the latter: check_folder names the file
        info = None
    except OSError as exc:
        raise OutputError(f"{path}: cannot be checked ({exc.strerror})") from None
    if info is not None:
        if stat.S_ISDIR(info.st_mode):
            raise OutputError(f"{path}: is a folder; give a file name in it, e.g. "
                              f"{path / 'result.h5'}")
        if not stat.S_ISREG(info.st_mode):
            raise OutputError(f"{path}: exists and is not a regular file (a device, FIFO or "
                              f"socket is never replaced, not even with --overwrite)")
    if result_file and path.suffix.lower() != ".h5":
        raise ConfigError(f"{what}: {path}: not an HDF5 file name (allowed: a name ending in "
                          f".h5, e.g. {path.name.rstrip('.') or 'result'}.h5)")
    if info is not None:
        if not overwrite:
            raise OutputError(f"{path}: file exists; pass --overwrite to replace it or choose "
                              f"another {what}")
    check_folder(path.parent)
    if result_file:
        _missing_result_folder(path, what)


DEFAULT_FOLDER = "outputs"  # the default results folder, relative to the current one


def _missing_result_folder(path, what):
    """A result file's folder must exist, but for the default ``outputs/`` of the current
    folder (made when the file is written): a misspelt path must not silently grow a tree of
    folders."""
    folder = path.parent
    if not folder.exists() and os.path.abspath(folder) != os.path.abspath(DEFAULT_FOLDER):
        raise OutputError(f"{path}: the folder {folder} does not exist (only {DEFAULT_FOLDER}/ "
                          f"is made when missing); create it first (mkdir -p {folder}) or "
                          f"choose another {what}")


# ----------------------------------------------------------------------------- output locks
# One run writes an output at a time. A run takes an exclusive lock (flock) on a lock file of
# its own for each output before it checks whether the output exists, and holds it until the
# command ends; a second run that asks for the same output is refused at once (exit code 4)
# with the first run's PID and command line. The OS releases a lock when its process dies, so a
# killed run never blocks the next one. The lock files live in one folder per user outside the
# output's folder (named by a hash of the output's absolute path), so they exist whether or not
# the output's folder does yet, cover everything written next to the output (a sweep's
# <output>.parts/, the .not-verified.h5 and .not-converged.h5 files) and leave nothing beside
# the results.
_HELD = {}  # lock file path -> open file descriptor holding its lock


def lock_folder():
    """The folder of this user's lock files (made on first use, private)."""
    folder = Path(os.environ.get("SUPERCAV_LOCKS") or
                  Path(tempfile.gettempdir()) / f"supercav-locks-{os.getuid()}")
    folder.mkdir(mode=0o700, parents=True, exist_ok=True)
    return folder


def lock_file(path):
    """The lock file of an output: the same for every spelling of its path."""
    import hashlib

    key = os.path.realpath(os.path.abspath(path)).encode("utf-8", "surrogateescape")
    return lock_folder() / f"{hashlib.sha256(key).hexdigest()[:32]}.lock"


def _holder(lock):
    try:
        text = lock.read_text(errors="replace").strip()
    except OSError:
        text = ""
    return f" ({text})" if text else ""


def lock_output(path):
    """Take this process's exclusive lock on the output ``path`` (nothing if it holds it
    already); raise OutputError naming the holder when another run has it."""
    import fcntl
    import sys

    lock = lock_file(path)
    if str(lock) in _HELD:
        return
    for _attempt in range(10):
        fd = os.open(lock, os.O_RDWR | os.O_CREAT, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise OutputError(f"{path}: another supercav run is writing this output"
                              f"{_holder(lock)}; wait for it to end or choose another "
                              f"output") from None
        try:  # the holder before may have removed the file between our open and our lock
            same = os.fstat(fd).st_ino == os.stat(lock).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    else:  # pragma: no cover - ten removals in a row
        raise OutputError(f"{path}: its lock file {lock} keeps being removed")
    os.ftruncate(fd, 0)
    os.write(fd, f"pid {os.getpid()}: {' '.join(sys.argv)}".encode("utf-8", "replace"))
    _HELD[str(lock)] = fd


def release_outputs():
    """Release every output lock this process holds (the end of a command)."""
    while _HELD:
        lock, fd = _HELD.popitem()
        try:
            os.unlink(lock)  # still locked: a run that opened it sees the removal and retries
        except OSError:
            pass
        os.close(fd)


def check_folder(folder):
    """The folder exists and is writable, or can be created."""
    folder = Path(folder) if str(folder) else Path(".")
    probe = folder
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise OutputError(f"{folder}: cannot be created ({probe} is not a folder)")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise OutputError(f"{folder}: folder is not writable" if probe == folder else
                          f"{folder}: cannot be created ({probe} is not writable)")
    try:  # access() can say yes where a write fails (root, read-only or special file systems)
        tempfile.TemporaryFile(dir=probe).close()
    except OSError as exc:
        raise OutputError(f"{folder}: folder is not writable ({exc.strerror})" if probe == folder
                          else f"{folder}: cannot be created in {probe} ({exc.strerror})") from None


_LIBC = None


def _linkat(fd, target):
    """Give the anonymous (O_TMPFILE) file open as ``fd`` the name ``target``; fails with
    FileExistsError if ``target`` exists. os.link cannot: it does not follow /proc links."""
    import ctypes

    global _LIBC
    if _LIBC is None:
        _LIBC = ctypes.CDLL(None, use_errno=True)
    at_fdcwd, at_symlink_follow = -100, 0x400
    if _LIBC.linkat(at_fdcwd, f"/proc/self/fd/{fd}".encode(), at_fdcwd,
                    os.fsencode(target), at_symlink_follow) != 0:
        err = ctypes.get_errno()
        raise OSError(err, os.strerror(err), str(target))


def _temp_name(path):
    return path.parent / f".{path.name}.{os.getpid()}.{os.urandom(4).hex()}.tmp"


def remove_stale_temps(folder):
    """Remove temp files of writers that no longer run (named ``.NAME.PID.HEX.tmp``); only a
    SIGKILL during the fallback (named) write can leave one."""
    for tmp in Path(folder).glob(".*.tmp"):
        parts = tmp.name.rsplit(".", 3)
        if len(parts) != 4 or not parts[1].isdigit() or len(parts[2]) != 8:
            continue
        try:
            os.kill(int(parts[1]), 0)
        except ProcessLookupError:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass


def _refused(path):
    return OutputError(f"{path}: file exists; pass --overwrite to replace it")


def _replaceable(path):
    """Only a regular file is ever replaced."""
    try:
        info = os.stat(path)
    except FileNotFoundError:
        return
    if not stat.S_ISREG(info.st_mode):
        raise OutputError(f"{path}: exists and is not a regular file (never replaced)")


def _publish_anonymous(fd, path, overwrite):
    if not overwrite:
        try:
            _linkat(fd, path)  # atomic and fails if path exists: no race between runs
        except FileExistsError:
            raise _refused(path) from None
        return
    _replaceable(path)
    tmp = _temp_name(path)
    _linkat(fd, tmp)
    try:
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _publish_named(tmp, path, overwrite):
    if overwrite:
        _replaceable(path)
        os.replace(tmp, path)
        return
    try:
        os.link(tmp, path)  # atomic and fails if path exists: no race between runs
    except FileExistsError:
        raise _refused(path) from None
    except OSError:  # no hard links on this file system: check, then rename
        if path.exists():
            raise _refused(path) from None
        os.replace(tmp, path)
    if os.path.exists(tmp):
        os.unlink(tmp)


@contextmanager
def atomic_output(path, overwrite=False):
    """A binary file object for ``path``, published only when the block ends normally
    (refusing to replace an existing file unless ``overwrite``, and never replacing anything
    but a regular file); on any failure, Ctrl-C and SIGTERM included, nothing is left."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write ({exc.strerror})") from None
    remove_stale_temps(path.parent)
    fobj, tmp = None, None
    try:
        fobj = os.fdopen(os.open(path.parent, os.O_TMPFILE | os.O_RDWR, 0o666), "w+b")
    except (AttributeError, OSError):  # no O_TMPFILE here, or not on this file system
        tmp = _temp_name(path)
        try:
            fobj = os.fdopen(os.open(tmp, os.O_CREAT | os.O_EXCL | os.O_RDWR, 0o666), "w+b")
        except OSError as exc:
            raise OutputError(f"{path}: cannot write ({exc.strerror})") from None
    published = False
    signals = interrupt.count()
    try:
        with interrupt.deferred():
            yield fobj
            fobj.flush()
            if interrupt.count() > signals and interrupt.is_main_thread():
                raise interrupt.Interrupted(interrupt.pending())  # discard: not published
            os.fsync(fobj.fileno())
            if tmp is None:
                try:
                    _publish_anonymous(fobj.fileno(), path, overwrite)
                except OutputError:
                    raise
                except OSError:  # no linkat through /proc here: copy to a named temp file
                    tmp = _temp_name(path)
                    with open(tmp, "xb") as out:
                        fobj.seek(0)
                        out.write(fobj.read())
                        out.flush()
                        os.fsync(out.fileno())
                    _publish_named(tmp, path, overwrite)
            else:
                _publish_named(tmp, path, overwrite)
            published = True
            interrupt.note_written(path)
    except OSError as exc:
        raise OutputError(f"{path}: cannot write ({exc.strerror or exc})") from None
    finally:
        fobj.close()
        if tmp is not None and not published and os.path.exists(tmp):
            os.unlink(tmp)


def write_text(path, text, overwrite=True):
    """A text file (UTF-8) written atomically."""
    with atomic_output(path, overwrite) as fh:
        fh.write(text.encode("utf-8"))
    return Path(path)
