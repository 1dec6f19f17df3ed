"""Property-based test of config validation (issue 7): random mutations of the shipped configs
are either loaded or refused with a clean ConfigError, never anything else.

Each example takes a shipped config (model config with the vehicle and environment inline, the
fin table, the dive maneuver, a sweep file), applies one to three mutations (delete a key or an
item, replace a value by a random scalar, string, list, mapping, None, a huge, negative or
non-finite number, rename a key with a typo, duplicate a section, cut the file short), writes
it to a temporary folder and runs the loader (load_model_config, load_maneuver_config with the
checks against the vehicle, load_sweep + check_sweep), plus, for a few of the maneuvers that
load, the problem construction (api.build_maneuver) on the pre-solved default trim, which
raises ConfigError for the checks that need the trim. A ConfigError must be one line naming the
mutated file. No solver runs; derandomized, so every run draws the same examples.
"""

import copy
import math
import re
from collections import Counter

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from supercav_cli.config.loader import (ConfigError, load_maneuver_config, load_model_config,
                                        package_config)
from supercav_cli.config.physics import build_model
from supercav_cli import api
from supercav_cli.sweep import check_sweep, load_sweep

FUZZ = settings(max_examples=120, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def shipped(name):
    return yaml.safe_load(package_config(name).read_text())


def model_data():
    """default.yaml with the vehicle and environment inline, the table left a file name."""
    data = shipped("default.yaml")
    data["vehicle"] = shipped("torpedo.yaml")
    data["environment"] = shipped("environment.yaml")
    return data


def small_table():
    """The shipped table on a 6 x 5 sub-grid (every second angle): mutations reach all of it."""
    t = shipped("fin_table.yaml")
    rows = list(range(0, len(t["alpha_deg"]), 5))
    cols = [0, 2, 5, 8, 10]
    out = {"origin": t["origin"], "alpha_deg": [t["alpha_deg"][i] for i in rows],
           "immersion": [t["immersion"][j] for j in cols]}
    for name in ("axial", "normal", "side"):
        out[name] = [[t[name][i][j] for j in cols] for i in rows]
    return out


TABLE = small_table()
MODEL = model_data()
MODEL["vehicle"]["fins"]["coefficients"]["table"] = small_table()  # inline: mutations reach it
DIVE = shipped("maneuvers/dive.yaml")
SWEEPS = {name: shipped(f"sweeps/{name}.yaml") for name in ("dives", "dives-fixed-thrust",
                                                                "turns")}


# ----------------------------------------------------------------------------- mutations
def paths(node, prefix=()):
    """Every key path and list index path in a nested structure."""
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out.append(prefix + (k,))
            out += paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out.append(prefix + (i,))
            out += paths(v, prefix + (i,))
    return out


def parent_of(data, path):
    node = data
    for part in path[:-1]:
        node = node[part]
    return node


def typo(word):
    """Strategy: a one-edit misspelling of a key (drop, double or swap a character)."""
    word = str(word)
    n = len(word)
    edits = [word[:i] + word[i + 1:] for i in range(n)] + \
            [word[:i] + word[i] + word[i:] for i in range(n)] + \
            [word[:i] + word[i + 1] + word[i] + word[i + 2:] for i in range(n - 1)]
    edits = [e for e in edits if e and e != word]
    return st.sampled_from(edits) if edits else st.just(word + "x")


SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, -1, 1e300, -1e300, 10**400, 1e-300, float("nan"), float("inf"), "",
                     "1e-6", "150", "yes", "~", "[1, 2]", "dive", "depth", "thrust"]),
    st.text(max_size=12))
VALUES = st.one_of(SCALARS, st.lists(SCALARS, max_size=4),
                   st.dictionaries(st.text(max_size=6), SCALARS, max_size=3))


def mutate(data, draw):
    """Apply one random structural mutation to ``data`` in place; returns a description."""
    all_paths = paths(data)
    if not all_paths:
        return "nothing to mutate"
    path = draw(st.sampled_from(all_paths))
    parent = parent_of(data, path)
    key = path[-1]
    # nudge: a number moved by 0.1 %, which mostly loads (so that both outcomes occur)
    op = draw(st.sampled_from(["delete", "replace", "replace", "negate", "rename", "wrap",
                               "nudge"]))
    if op == "delete":
        del parent[key]
    elif op == "replace":
        old, parent[key] = parent[key], draw(VALUES)
        if (isinstance(old, (int, float)) and not isinstance(old, bool)
                and isinstance(parent[key], str)):
            return f"text for the number {'.'.join(map(str, path))}"  # must be refused
    elif op == "negate":
        value = parent[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            parent[key] = draw(SCALARS)
        else:
            parent[key] = draw(st.sampled_from([-value, value * 1e12, value + 0.5, 0]))
    elif op == "nudge" and isinstance(parent[key], float):
        parent[key] *= 1.001
    elif op == "rename" and isinstance(parent, dict):
        new = draw(typo(key))
        parent[new] = parent.pop(key)
    else:  # wrap a value into a list (or a list into a mapping)
        value = parent[key]
        parent[key] = {"value": value} if isinstance(value, list) else [value]
    return f"{op} {'.'.join(map(str, path))}"


def text_mutation(text, draw):
    """Text-level mutations that no data structure can express."""
    op = draw(st.sampled_from(["none", "none", "none", "duplicate", "truncate"]))
    lines = text.splitlines(keepends=True)
    top = [i for i, line in enumerate(lines) if line[:1] not in (" ", "-", "#", "\n", "")]
    if op == "duplicate" and top:
        i = draw(st.sampled_from(top))
        j = next((k for k in top if k > i), len(lines))
        lines += lines[i:j]  # the same top-level section again (YAML would keep the last)
    elif op == "truncate" and len(text) > 1:
        return text[:draw(st.integers(1, len(text) - 1))], "truncate"
    return "".join(lines), op


def write_mutated(base, path, draw):
    data = copy.deepcopy(base)
    what = [mutate(data, draw) for _ in range(draw(st.integers(1, 3)))]
    text, op = text_mutation(yaml.safe_dump(data, sort_keys=False, width=100), draw)
    path.write_text(text)
    return what + [op]


def must_refuse(what):
    """A single mutation that puts text where a number was, left as it is by the text step:
    every number of every config is typed strictly, so that file must be refused."""
    return len(what) == 2 and what[0].startswith("text for the number") and what[1] == "none"


def loaded(what):
    """A mutated file that loaded: fine, unless it had to be refused."""
    assert not must_refuse(what), f"a bad value was accepted: {what}"
    return "ok"


def assert_clean(exc, path, what):
    msg = str(exc)
    assert "\n" not in msg, (what, msg)
    assert str(path) in msg, (what, msg)
    assert re.match(rf"{re.escape(str(path))}(:\d+)?: ", msg), (what, msg)


# ----------------------------------------------------------------------------- the tests
@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


def test_shipped_configs_load(model_config):
    """The starting points are valid (also the YAML 1.2 exponent floats the loader adds)."""
    for family in ("dive", "turn", "track"):
        load_maneuver_config(package_config(f"maneuvers/{family}.yaml"), family=family,
                             model_config=model_config)
    shipped = sorted(package_config("sweeps").glob("*.yaml"))
    assert len(shipped) >= 14
    checked = {path.stem: check_sweep(*load_sweep(path)) for path in shipped}
    # the (c) intercept's file: the delayed, ventilated cavity with the ph refinement's p part
    cfg, mcfg = checked["ventilated-delayed-tracking"]
    assert cfg.environment.cavitation.memory == "delayed"
    assert cfg.environment.cavitation.model == "ambient"
    assert cfg.environment.cavitation.cavity_pressure == "ventilated"
    assert (mcfg.mesh.min_degree, mcfg.mesh.max_degree) == (3, 6)
    assert checked["tracking"][1].mesh.max_degree == 3


def test_exponent_floats_are_numbers(tmp_path):
    text = package_config("environment.yaml").read_text().replace("1.19e-6", "1.19e-6 ") \
        .replace("gravity: 9.81", "gravity: 981e-2")
    (tmp_path / "water.yaml").write_text(text)
    (tmp_path / "top.yaml").write_text("vehicle: torpedo.yaml\nenvironment: water.yaml\n"
                                       "trim: {speed: 85.0, solver: {tol: 1e-10}}\n")
    cfg = load_model_config(tmp_path / "top.yaml")
    assert cfg.environment.gravity == pytest.approx(9.81)
    assert cfg.trim.solver.tol == 1e-10


def fuzz(check):
    """Run ``check(draw)`` (returns "ok" or "error") on FUZZ examples; both must occur, so the
    mutations neither all break the file nor all miss."""
    outcomes = Counter()

    @FUZZ
    @given(data=st.data())
    def run(data):
        outcomes[check(data.draw)] += 1

    run()
    assert outcomes["ok"] > 0 and outcomes["error"] > 0, outcomes
    return outcomes


def test_mutated_model_config(work):
    builds = [3]  # build the CasADi model for the first few valid configs: they must build

    def check(draw):
        path = work / "model.yaml"
        what = write_mutated(MODEL, path, draw)
        try:
            cfg = load_model_config(path)
        except ConfigError as exc:
            assert_clean(exc, path, what)
            return "error"
        assert math.isfinite(cfg.vehicle.mass)
        if builds[0] > 0:
            builds[0] -= 1
            build_model(cfg)
        return loaded(what)

    fuzz(check)


def test_mutated_fin_table(work):
    table, top = work / "table.yaml", work / "table_model.yaml"
    vehicle = shipped("torpedo.yaml")
    vehicle["fins"]["coefficients"]["table"] = str(table)
    top.write_text(yaml.safe_dump({"vehicle": vehicle, "environment": "environment.yaml"}))

    def check(draw):
        what = write_mutated(TABLE, table, draw)
        try:
            load_model_config(top)
        except ConfigError as exc:
            assert_clean(exc, table, what)
            return "error"
        return loaded(what)

    fuzz(check)


def test_mutated_maneuver(work, model_config, model, trim85):
    builds = [8]  # problems built (CasADi constraint functions, ~50 ms each) on the trim

    def check(draw):
        path = work / "dive.yaml"
        what = write_mutated(DIVE, path, draw)
        try:
            mcfg, source = load_maneuver_config(path, family="dive", model_config=model_config)
            if builds[0] > 0:
                builds[0] -= 1
                api.build_maneuver(model, trim85, mcfg, source)
        except ConfigError as exc:
            assert_clean(exc, path, what)
            return "error"
        return loaded(what)

    fuzz(check)


def test_mutated_sweep(work):
    def check(draw):
        name = draw(st.sampled_from(sorted(SWEEPS)))
        path = work / f"{name}.yaml"
        what = write_mutated(SWEEPS[name], path, draw)
        try:
            check_sweep(*load_sweep(path))
        except ConfigError as exc:
            assert_clean(exc, path, what)
            return "error"
        return loaded(what)

    fuzz(check)


@pytest.mark.parametrize("name", ["model", "dive"])
def test_every_number_refuses_text(work, model_config, name):
    """The fuzz above may load a mutated file; here every number of the shipped model config
    (vehicle, environment, the fin table) and of the dive file is replaced by the text "12",
    one at a time, and each such file must be refused in one line naming the file and the
    key (strict numbers: YAML text is never read as a number)."""
    base = MODEL if name == "model" else DIVE
    path = work / f"text_{name}.yaml"
    checked = 0
    for key_path in paths(base):
        data = copy.deepcopy(base)
        parent, key = parent_of(data, key_path), key_path[-1]
        value = parent[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            continue
        if name == "model" and any(isinstance(p, int) for p in key_path[:-1]) and checked > 80:
            continue  # table rows: the first of them are enough
        parent[key] = "12"
        path.write_text(yaml.safe_dump(data, sort_keys=False, width=100))
        with pytest.raises(ConfigError) as err:
            if name == "model":
                load_model_config(path)
            else:
                load_maneuver_config(path, family="dive", model_config=model_config)
        assert_clean(err.value, path, key_path)
        named = str(key_path[-1] if not isinstance(key_path[-1], int) else key_path[-2])
        assert named.removesuffix("_deg") in str(err.value) or named in str(err.value), \
            (key_path, str(err.value))
        checked += 1
    assert checked >= (100 if name == "model" else 20), checked
