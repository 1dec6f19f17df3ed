"""Mutation score of the physics (``model/``) and the transcription (``solve/transcription.py``,
``solve/schemes/``) under the unit tests (issue 15).

Run:  pip install '.[test,bench]'
      python benchmarks/mutation.py            # both phases, then the figures (~40 min, 2 cores)
      python benchmarks/mutation.py --report   # the figures of the last run only

The tool is mutmut 3 (shared settings in pyproject.toml, ``[tool.mutmut]``), chosen over
cosmic-ray because it records which tests call each function and runs only those for a mutant,
forking from a process that has already collected them: about 1-5 mutants per second here,
where cosmic-ray starts a fresh test process per mutant (~3 s each just to import CasADi).

Two phases, each in its own copy of the repository under ``outputs/mutation/`` (mutmut keeps its
state in ``mutants/`` beside the pyproject.toml it reads):

- ``model``: the mutants of ``model/``, judged by the tests that compare the physics with
  numbers computed independently (``PHASES``). The transcription's tests evaluate the same
  model on both sides of their comparisons, so they cannot see a wrong force; leaving them out
  makes each survivor cheap and can only lower the score.
- ``transcription``: the mutants of the transcription and the schemes, judged by their tests.
- ``cavity``: issue 14's modules (the leakage law and sigma, the exact delayed cavity, the
  transcription's memory links), judged by their tests.

mutmut's verdicts: ``killed`` (a test failed), ``survived`` (every covering test passed),
``timeout``, ``no tests`` (no test calls the function) and ``suspicious``. The score is killed
(and timed out) over every mutant judged, after taking out

- the mutants listed as equivalent in ``benchmarks/mutation_equivalent.txt`` (one name per line,
  then ``#`` and why the mutant cannot change a result), and
- the mutants of the two functions that only run while a module is imported (``IMPORT_TIME``:
  the state table of ``model/states.py`` and the scheme registry): mutmut 3 attributes a
  function to the tests that call it, and import-time calls happen before any test. Every test
  that names a state or a scheme uses them, so they are reported on their own line. Any other
  mutant that mutmut finds no test for counts as not killed.

The target of the issue: at least 90 % of the non-equivalent mutants killed.
"""

import argparse
import os
import re
import shutil
import subprocess
import sys
from collections import Counter, defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
WORK = ROOT / "outputs" / "mutation"
EQUIVALENT = Path(__file__).with_name("mutation_equivalent.txt")
KILLED = {"killed", "timeout"}
# the scheme registry's discovery (13 mutants in the measured run) now lives in
# supercav_cli/registry.py, which is not mutated
IMPORT_TIME = ("supercav_cli.model.states.xǁStateVectorǁ__init__",
               "supercav_cli.solve.schemes.x__discover")
PHASES = {
    # model/ without issue 14's modules, which the cavity phase judges with their own tests
    "model": (sorted(f"supercav_cli/model/{p.name}" for p in (ROOT / "supercav_cli" / "model")
                     .glob("*.py") if p.name not in ("cavitation.py", "memory.py")),
              ["tests/unit/test_physics.py", "tests/unit/test_newton_euler.py",
               "tests/unit/test_trim.py", "tests/unit/test_derivatives.py"]),
    "transcription": (["supercav_cli/solve/transcription.py", "supercav_cli/solve/schemes/*"],
                      ["tests/unit/test_transcription.py", "tests/unit/test_rate_rows.py",
                       "tests/unit/test_schemes.py", "tests/unit/test_mesh.py"]),
    # issue 14's code: sigma from depth and speed, the delayed cavity's exact evaluation, its
    # links in the transcription and its flight, against their hand-number tests
    "cavity": (["supercav_cli/model/cavitation.py", "supercav_cli/model/memory.py",
                "supercav_cli/solve/memory.py"],
               ["tests/unit/test_cavitation.py", "tests/unit/test_memory.py",
                "tests/unit/test_memory_links.py", "tests/unit/test_flight_memory.py",
                "tests/unit/test_transcription.py"]),
}


def toml_list(items):
    return "[" + ", ".join(f'"{i}"' for i in items) + "]"


def prepare(phase):
    """A copy of the sources, tests and pyproject.toml whose [tool.mutmut] names this phase's
    modules and tests."""
    modules, tests = PHASES[phase]
    where = WORK / phase
    if where.exists():
        shutil.rmtree(where)
    where.mkdir(parents=True)
    skip = shutil.ignore_patterns("__pycache__")
    for name in ("supercav_cli", "tests"):
        shutil.copytree(ROOT / name, where / name, ignore=skip)
    # the configs where an installed package has them (supercav_cli.configs)
    shutil.copytree(ROOT / "configs", where / "supercav_cli" / "configs", ignore=skip)
    text = (ROOT / "pyproject.toml").read_text()
    text = re.sub(r"only_mutate = \[[^\]]*\]", f"only_mutate = {toml_list(modules)}", text)
    text = re.sub(r"pytest_add_cli_args_test_selection = \[[^\]]*\]",
                  f"pytest_add_cli_args_test_selection = {toml_list(tests)}", text)
    (where / "pyproject.toml").write_text(text)
    return where


def run_phase(phase):
    where = prepare(phase)
    env = dict(os.environ, SUPERCAV_COMPILE="0")  # never a compiled block from the disk cache
    subprocess.run([sys.executable, "-m", "mutmut", "run", "--max-children", "2"], cwd=where,
                   env=env, check=False)


def verdicts():
    found = {}
    for phase in PHASES:
        where = WORK / phase
        if not (where / "mutants").exists():
            continue
        out = subprocess.run([sys.executable, "-m", "mutmut", "results", "--all", "true"],
                             cwd=where, capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            m = re.match(r"\s*(\S+): (.+)$", line)
            if m:
                found[m.group(1)] = m.group(2).strip()
    return found


def equivalent():
    names = {}
    if EQUIVALENT.exists():
        for line in EQUIVALENT.read_text().splitlines():
            name, _, why = line.partition("#")
            if name.strip():
                names[name.strip()] = why.strip()
    return names


def module_of(name):
    """supercav_cli.model.fins.x_fin_force__mutmut_3 -> model/fins.py"""
    dotted = name.split(".x")[0] if ".x" in name else name.rsplit(".", 1)[0]
    return dotted.removeprefix("supercav_cli.").replace(".", "/") + ".py"


def report(found, equiv):
    import_time = {n for n, v in found.items()
                   if v == "no tests" and n.split("__mutmut_")[0] in IMPORT_TIME}
    unchecked = {n for n, v in found.items() if v == "not checked"}  # an unfinished run
    judged = {n: v for n, v in found.items()
              if n not in equiv and n not in import_time and n not in unchecked}
    by_module = defaultdict(Counter)
    for name, verdict in judged.items():
        by_module[module_of(name)][verdict in KILLED] += 1
    print(f"{'module':32s} {'mutants':>8s} {'killed':>7s} {'score':>7s}")
    for mod in sorted(by_module):
        c = by_module[mod]
        total = c[True] + c[False]
        print(f"{mod:32s} {total:8d} {c[True]:7d} {100 * c[True] / total:6.1f}%")
    killed = sum(v in KILLED for v in judged.values())
    print(f"\n{len(found)} mutants: {len(equiv.keys() & found.keys())} listed as equivalent, "
          f"{len(import_time)} in import-time code, {len(unchecked)} not checked, "
          f"{len(judged)} judged")
    for part in ("model/", "solve/"):
        sub = {n: v for n, v in judged.items() if module_of(n).startswith(part)}
        if sub:
            k = sum(v in KILLED for v in sub.values())
            print(f"  {part:8s} killed {k} of {len(sub)}: {100 * k / len(sub):.1f} %")
    print(f"killed {killed} of {len(judged)}: mutation score {100 * killed / len(judged):.1f} % "
          f"(target >= 90 %)")
    survivors = sorted(n for n, v in judged.items() if v not in KILLED)
    if survivors:
        print("\nsurvivors (mutmut show NAME, in outputs/mutation/<phase>):")
        for n in survivors:
            print(f"  {n}: {judged[n]}")
    return killed / len(judged)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--report", action="store_true", help="only the figures of the last run")
    parser.add_argument("--phase", choices=sorted(PHASES), help="run one phase only")
    args = parser.parse_args()
    if not args.report:
        for phase in [args.phase] if args.phase else PHASES:
            run_phase(phase)
    found = verdicts()
    if not found:
        sys.exit("no mutmut results: run without --report first")
    report(found, equivalent())


if __name__ == "__main__":
    main()
