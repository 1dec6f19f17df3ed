"""No import cycle among the modules of supercav_cli, at import time or later.

import-linter (test_architecture.py) checks the layers on the imports as written; it does not
see that importing ``a.b.c`` first runs the package ``__init__``s ``a`` and ``a.b``, so a
package ``__init__`` that imports one of its modules, together with an import inside a
function, can close a cycle that it reports as kept (issue 30: config/__init__ imported the
loader, the loader imported the families inside functions, the families import config's
schemas). Two checks: every module imports alone in a fresh interpreter, and the import graph
with those ``__init__`` runs and the imports inside functions has no cycle.
"""

import ast
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "supercav_cli"


def module_files(package=PACKAGE):
    """{dotted module name: file} of every module of the package folder ``package``
    (packages by their ``__init__``)."""
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = path.relative_to(package.parent).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


# Imports each named module after removing every supercav_cli module from sys.modules, so each
# starts from nothing of the package (third-party modules stay loaded: one interpreter for all
# modules keeps this to a few seconds); prints {module: error} of those that failed.
IMPORT_EACH = """
import importlib, json, sys
failed = {}
for name in sys.argv[1:]:
    for loaded in [m for m in sys.modules if m.split(".")[0] == "supercav_cli"]:
        del sys.modules[loaded]
    try:
        importlib.import_module(name)
    except Exception as exc:
        failed[name] = f"{type(exc).__name__}: {exc}"
print(json.dumps(failed))
"""


def test_every_module_imports_alone():
    names = sorted(module_files())
    res = subprocess.run([sys.executable, "-c", IMPORT_EACH, *names], cwd=ROOT,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    failed = json.loads(res.stdout.strip().splitlines()[-1])
    assert not failed, "\n".join(f"{name}: {error}" for name, error in failed.items())


def _ancestors(name):
    """The packages an import of ``name`` runs first, then ``name``: a, a.b, a.b.c."""
    parts = name.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts) + 1)]


def import_graph(package=PACKAGE):
    """{module: modules its import runs}: the imports anywhere in its file (inside functions
    too) with the packages each runs first (not the module's own packages, already running),
    and, for a package that discovers its plugins (registry.discover), all its modules."""
    files = module_files(package)
    graph = {}
    for name, path in files.items():
        text = path.read_text(encoding="utf-8")
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        targets = set()
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.Import):
                targets.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[:len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                targets.add(base)
                targets.update(f"{base}.{alias.name}" for alias in node.names)
        own = set(_ancestors(name))
        runs = {m for t in targets if t in files for m in _ancestors(t)} - own
        if path.name == "__init__.py" and "discover(" in text:
            runs |= {m for m in files if m.rpartition(".")[0] == name}
        graph[name] = runs & set(files)
    return graph


def find_cycle(graph):
    """One import cycle of ``graph`` as a list of modules (first = last), or None."""
    state = {}  # module -> "open" while on the path, "done" after

    def visit(name, path):
        state[name] = "open"
        for nxt in sorted(graph[name]):
            if state.get(nxt) == "open":
                return path[path.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt, path + [nxt])
                if found:
                    return found
        state[name] = "done"
        return None

    for start in sorted(graph):
        if start not in state:
            found = visit(start, [start])
            if found:
                return found
    return None


def test_the_import_graph_has_no_cycle():
    cycle = find_cycle(import_graph())
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_a_cycle_through_a_package_init_and_a_function_import_is_found(tmp_path):
    """The check itself, on the shape of the cycle that issue 30 removed: config/__init__
    imports the loader, the loader imports the families inside a function, a family imports
    config's schema (which runs config/__init__)."""
    files = {"__init__.py": "", "config/__init__.py": "from p.config.loader import load\n",
             "config/schema.py": "", "families/__init__.py": "",
             "config/loader.py": "def load():\n    from p.families import dive\n",
             "families/dive.py": "from p.config.schema import Base\n"}
    for name, text in files.items():
        (tmp_path / "p" / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / "p" / name).write_text(text)
    cycle = find_cycle(import_graph(tmp_path / "p"))
    assert cycle is not None and {"p.config", "p.config.loader", "p.families.dive"} <= set(cycle)
    (tmp_path / "p" / "config" / "__init__.py").write_text("")
    assert find_cycle(import_graph(tmp_path / "p")) is None
