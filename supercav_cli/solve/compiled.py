"""Optional compiled block functions: CasADi C code generation with a cache on disk.

The transcription's derivatives are a few small functions (one interval's defect, its
Jacobian, its Hessian) mapped over the grid (see assembly.py). Compiled with gcc they evaluate
about 5-10x faster than CasADi's SX virtual machine (measured on the dive defect Hessian, 80
intervals: 11-18 ms interpreted, 2 ms compiled at -O0). They do not depend on the grid, only on
the model and the kind of block, so the cache key is the function itself (its serialized
graph), the CasADi version and the compiler flags: a new grid or a new depth reuses the library.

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
from pathlib import Path

import casadi as ca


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

    def key(self, function):
        digest = hashlib.sha256()
        # the machine too: a cache in a home folder shared by a cluster's different nodes
        for part in (function.serialize(), ca.__version__, self.cc, " ".join(self.flags),
                     platform.platform()):
            digest.update(part.encode())
        return digest.hexdigest()[:20]

    def __call__(self, function):
        """The compiled function, or ``function`` itself when it is small or the build fails
        (a missing header, a full disk: the interpreted function gives the same numbers)."""
        if function.n_instructions() < self.min_instructions:
            return function
        name = function.name()
        library = self.directory / f"{name}_{self.key(function)}.so"
        try:
            if library.exists():
                self.reused += 1
            else:
                self._build(function, library)
                self.compiled += 1
            return ca.external(name, str(library))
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
