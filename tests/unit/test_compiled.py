"""Compiled block functions (solve/compiled.py): the same numbers as the interpreted ones, a
cache hit on the second build, and a clean fallback when compilation is impossible."""

import casadi as ca
import numpy as np

from supercav_cli.solve.compiled import Compiler, default_compiler


def _function():
    x = ca.SX.sym("x", 6)
    y = ca.sin(x) * ca.exp(-x**2)
    for _ in range(60):  # enough instructions to be worth compiling
        y = ca.cos(y) + x * y
    return ca.Function("blk", [x], [ca.jacobian(y, x)])


def test_compiled_function_matches_and_is_cached(tmp_path):
    f = _function()
    comp = Compiler(directory=tmp_path)
    g = comp(f)
    assert comp.compiled == 1 and g.is_a("External")
    x = np.linspace(-1, 1, 6)
    assert np.allclose(np.array(g(x)), np.array(f(x)), rtol=1e-12, atol=1e-14)
    again = Compiler(directory=tmp_path)
    again(f)
    assert again.reused == 1 and again.compiled == 0
    assert len(list(tmp_path.glob("*.so"))) == 1
    assert not [p for p in tmp_path.iterdir() if p.is_dir()]  # no build folder left behind


def test_failed_build_falls_back_to_the_interpreted_function(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", "no-such-compiler-here")
    comp = Compiler(directory=tmp_path)
    f = _function()
    assert comp(f) is f and comp.failed == 1


def test_compilation_can_be_switched_off(monkeypatch):
    monkeypatch.setenv("SUPERCAV_COMPILE", "0")
    assert default_compiler() is None
    monkeypatch.delenv("SUPERCAV_COMPILE")
    assert default_compiler(enabled=False) is None


def test_concurrent_builds_of_one_library_compile_it_once(tmp_path, monkeypatch):
    """Two processes of a sweep start together on a cold cache: the second waits for the
    first one's library instead of compiling its own (threads here: flock locks are per open
    file, so they exclude each other within one process too)."""
    import threading
    import time

    builds, build = [], Compiler._build

    def slow_build(self, function, library):
        builds.append(library.name)
        time.sleep(0.3)  # the other thread asks for the library meanwhile
        build(self, function, library)

    monkeypatch.setattr(Compiler, "_build", slow_build)
    f = _function()
    compilers = [Compiler(directory=tmp_path) for _ in range(2)]
    out = [None, None]

    def use(k):
        out[k] = compilers[k](f)

    threads = [threading.Thread(target=use, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
        time.sleep(0.05)
    for t in threads:
        t.join()
    assert len(builds) == 1, builds
    assert sorted((c.compiled, c.reused) for c in compilers) == [(0, 1), (1, 0)]
    x = np.linspace(-1, 1, 6)
    for g in out:
        assert g.is_a("External")
        assert np.allclose(np.array(g(x)), np.array(f(x)), rtol=1e-12, atol=1e-14)
