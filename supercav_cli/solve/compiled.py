"""Optional compiled block functions: CasADi C code generation with a cache on disk.

The transcription's derivatives are a few small functions (one interval's defect, its
Jacobian, its Hessian) mapped over the grid (see assembly.py). Compiled with gcc they evaluate
about 5-10x faster than CasADi's SX virtual machine (measured on the dive defect Hessian, 80
intervals: 11-18 ms interpreted, 2 ms compiled at -O0). They do not depend on the grid, only on
the model and the kind of block, so the cache key is the function itself (its serialized
graph), the CasADi version and the compiler flags: a new grid or a new depth reuses the library.

The cache also keeps each block's derivatives (``derivatives``): keyed by the block function
itself, a second build of the same block loads its compiled Jacobian and Hessian and their
sparsity instead of deriving them again (the symbolic derivation and its common-subexpression
pass were 0.4 of the 0.53 s build of the 80-interval Radau dive, measured).

Compilation is skipped, with the interpreted function used instead, when no C compiler is
found or the cache folder cannot be written; ``SUPERCAV_COMPILE=0`` turns it off and
``SUPERCAV_CACHE`` moves the cache (default: ``$XDG_CACHE_HOME/supercav`` or
``~/.cache/supercav``).
"""

import hashlib
import os
import platform
import shutil
import subprocess
import tempfile
from contextlib import contextmanager
from pathlib import Path

import casadi as ca
import numpy as np

# part of every derivative cache key: change it when assembly.derive changes what it returns
DERIVATIVES_VERSION = "1"


def cache_dir():
    if os.environ.get("SUPERCAV_CACHE"):
        return Path(os.environ["SUPERCAV_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "supercav"


def compiler_available():
    return shutil.which(os.environ.get("CC", "gcc")) is not None


class Compiler:
    """Turns a CasADi Function into a compiled external one, cached on disk by content."""

    # below this many instructions the interpreter is fast enough and a compile (~0.4 s even
    # at -O0) would not pay off within one run
    min_instructions = 500

    def __init__(self, flags=("-O0",), directory=None):
        self.flags = list(flags)
        self.directory = Path(directory) if directory is not None else cache_dir()
        self.cc = os.environ.get("CC", "gcc")
        self.compiled, self.reused, self.failed = 0, 0, 0  # libraries built / cached / failed

    def key(self, function, extra=""):
        digest = hashlib.sha256()
        # the machine too: a cache in a home folder shared by a cluster's different nodes
        for part in (function.serialize(), ca.__version__, self.cc, " ".join(self.flags),
                     platform.platform(), extra):
            digest.update(part.encode())
        return digest.hexdigest()[:20]

    def derivatives(self, function, derive, prefix):
        """``derive()``'s ((jac, rows, cols), (hess, rows, cols) or None) for a block
        function, compiled; from the cache when this block was derived before."""
        key = self.key(function, f"{prefix} {DERIVATIVES_VERSION}")
        meta = self.directory / f"{prefix}_{key}.npz"
        return made_once(meta.with_suffix(".lock"), lambda: self._cached(meta),
                         lambda: self._derive(meta, derive))

    def _cached(self, meta):
        if meta.exists():
            try:
                out = self._load(meta)
                self.reused += 1
                return out
            except (OSError, RuntimeError, ValueError, KeyError):
                pass  # a damaged or foreign entry: derive again and replace it
        return None

    def _derive(self, meta, derive):
        parts = derive()
        record, out = {}, []
        for tag, part in zip(("jac", "hess"), parts):
            if part is None:
                out.append(None)
                continue
            f, rows, cols = part
            g = self(f)
            record[f"{tag}_rows"], record[f"{tag}_cols"] = rows, cols
            record[f"{tag}_name"] = np.array(f.name())
            if g is f:  # small or not compilable: keep the interpreted function
                record[f"{tag}_serialized"] = np.array(f.serialize())
            else:
                record[f"{tag}_library"] = np.array(self.library(f).name)
            out.append((g, np.asarray(rows), np.asarray(cols)))
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            with tempfile.NamedTemporaryFile(dir=self.directory, suffix=".npz",
                                             delete=False) as tmp:
                np.savez(tmp, **record)
            os.replace(tmp.name, meta)
        except OSError:
            pass  # no cache this time: the derivatives are still right
        return tuple(out)

    def _load(self, meta):
        with np.load(meta, allow_pickle=False) as data:
            out = []
            for tag in ("jac", "hess"):
                if f"{tag}_rows" not in data:
                    out.append(None)
                    continue
                name = str(data[f"{tag}_name"])
                if f"{tag}_library" in data:
                    library = self.directory / str(data[f"{tag}_library"])
                    if not library.exists():
                        raise OSError(f"{library} is missing")
                    f = ca.external(name, str(library))
                else:
                    f = ca.Function.deserialize(str(data[f"{tag}_serialized"]))
                out.append((f, data[f"{tag}_rows"].copy(), data[f"{tag}_cols"].copy()))
        return tuple(out)

    def library(self, function):
        return self.directory / f"{function.name()}_{self.key(function)}.so"

    def __call__(self, function):
        """The compiled function, or ``function`` itself when it is small or the build fails
        (a missing header, a full disk: the interpreted function gives the same numbers)."""
        if function.n_instructions() < self.min_instructions:
            return function
        name = function.name()
        library = self.library(function)

        def found():
            if library.exists():
                self.reused += 1
                return library
            return None

        def build():
            self._build(function, library)
            self.compiled += 1
            return library

        try:
            return ca.external(name, str(made_once(library.with_suffix(".lock"), found, build)))
        except (OSError, subprocess.CalledProcessError, RuntimeError):
            self.failed += 1
            return function

    def _build(self, function, library):
        self.directory.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=self.directory) as work:
            source = f"{library.stem}.c"
            gen = ca.CodeGenerator(source)
            gen.add(function)
            gen.generate(work + os.sep)
            built = Path(work) / library.name
            subprocess.run([self.cc, "-shared", "-fPIC", *self.flags, source, "-o", built.name],
                           cwd=work, check=True, capture_output=True)
            # rename into place: concurrent processes building the same key never see half
            # a library, and the last one to finish simply replaces an identical file
            os.replace(built, library)


def made_once(lock_path, find, make):
    """``find()`` (None: not there), else ``make()`` under an exclusive lock on ``lock_path``
    after looking again: processes that want the same cache entry at once make it once."""
    out = find()
    if out is None:
        with locked(lock_path):
            out = find()  # another process may have made it meanwhile
            if out is None:
                out = make()
    return out


@contextmanager
def locked(path):
    """Hold an exclusive lock on the file ``path`` (POSIX flock; released by the OS if the
    process dies). The processes of a sweep start together on a cold cache and each built
    every library (measured: a 2-worker turn sweep ran gcc twice per library, 22 s of CPU
    for 12 s of wall time); under the lock the first builds and the others then load it.
    Where no lock can be taken (no fcntl, a read-only folder) the build goes on unlocked."""
    try:
        import fcntl

        fd = os.open(path, os.O_CREAT | os.O_RDWR, 0o666)
    except (ImportError, OSError):
        fd = None
    try:
        if fd is not None:
            fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        if fd is not None:
            os.close(fd)


def default_compiler(enabled=True, flags=("-O0",)):
    """A Compiler, or None when compiled code is off or cannot be built here."""
    if not enabled or os.environ.get("SUPERCAV_COMPILE", "1") == "0":
        return None
    if not compiler_available():
        return None
    try:
        directory = cache_dir()
        directory.mkdir(parents=True, exist_ok=True)
        if not os.access(directory, os.W_OK):
            return None
    except OSError:
        return None
    return Compiler(flags, directory)
