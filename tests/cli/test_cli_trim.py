"""`supercav trim` end to end, in a subprocess (python -m supercav_cli), cwd = a pytest tmp dir.

Contract checked: exit codes (0 ok, 2 input error, 3 no trim, 4 output refused), the printed
table, the HDF5 layout (docs/hdf5.md), one-line 'supercav: error:' messages naming the file and
field, no traceback and no output file on failure, no silent overwrite.
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

import supercav_cli
from supercav_cli.config.loader import package_config

STATES = ("u", "v", "w", "p", "q", "r", "x", "y", "z", "q0", "q1", "q2", "q3")
CONTROLS = ("thrust", "cavitator", "elevator", "rudder_2", "rudder_4")
FORCES = ("thrust", "cavitator", "fin_1", "fin_2", "fin_3", "fin_4", "planing", "gravity")
OUTPUTS = ("depth", "psi", "theta", "phi", "alpha_p", "alpha_p_critical", "immersion_fin_1",
           "immersion_fin_2", "immersion_fin_3", "immersion_fin_4")


def supercav(cwd, *args, env_extra=None):
    env = dict(os.environ)
    env.update(env_extra or {})
    return subprocess.run([sys.executable, "-m", "supercav_cli", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=120, env=env)


def files_under(root):
    return sorted(str(p.relative_to(root)) for p in Path(root).rglob("*") if p.is_file())


def assert_input_error(proc, code, *needles):
    """A clean failure: exit code, one 'supercav: error:' line naming ``needles``."""
    assert proc.returncode == code, (proc.returncode, proc.stdout, proc.stderr)
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("supercav: error: "), lines[0]
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    return lines[0]


def shipped(name):
    return package_config(name).read_text()


def line_of(text, prefix):
    """1-based number of the first line of ``text`` starting with ``prefix``."""
    return next(i for i, line in enumerate(text.splitlines(), 1) if line.startswith(prefix))


# ----------------------------------------------------------------------------- success
@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    cwd = tmp_path_factory.mktemp("cli_default")
    proc = supercav(cwd, "trim")  # no -o: the default outputs/trim.h5 relative to cwd
    return cwd, proc


def test_trim_prints_table(default_run):
    cwd, proc = default_run
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    out = proc.stdout
    assert re.search(r"^\s+thrust\s+\S+ N$", out, re.M), out
    assert "equilibrium residual" in out
    force_res = float(re.search(r"equilibrium residual, force\s+(\S+) N$", out, re.M).group(1))
    moment_res = float(re.search(r"equilibrium residual, moment\s+(\S+) N m$", out, re.M).group(1))
    assert force_res < 1e-6 and moment_res < 1e-6
    thrust = float(re.search(r"^\s+thrust\s+(\S+) N$", out, re.M).group(1))
    assert 1.2e4 < thrust < 1.7e4
    assert "outputs/trim.h5" in out  # says where it wrote


def test_default_output_location(default_run):
    cwd, proc = default_run
    assert proc.returncode == 0, proc.stderr
    assert files_under(cwd) == ["outputs/trim.h5"]  # nothing else, no temporary file left


def test_hdf5_contract(default_run, trim85, model):
    cwd, proc = default_run
    assert proc.returncode == 0, proc.stderr
    with h5py.File(cwd / "outputs" / "trim.h5", "r") as h5:
        attrs = h5.attrs
        assert attrs["supercav_version"] == supercav_cli.__version__
        assert attrs["command_line"].startswith("supercav trim")
        cfg = yaml.safe_load(attrs["config"])
        assert isinstance(cfg, dict) and {"vehicle", "environment", "trim"} <= set(cfg)
        assert cfg["vehicle"]["mass"] == 150.0
        assert cfg["environment"]["cavitation_number"] == 0.02
        assert cfg["trim"]["speed"] == 85.0
        assert attrs["solver_status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")

        assert h5["time"].shape == (1,)
        for name in STATES:
            assert h5[f"states/{name}"].shape == (1,), name
        for name in CONTROLS:
            assert h5[f"controls/{name}"].shape == (1,), name
        for name in FORCES:
            assert h5[f"forces/{name}"].shape == (1, 3), name
        for name in OUTPUTS:
            assert h5[f"outputs/{name}"].shape == (1,), name

        missing_units = []

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and "units" not in obj.attrs:
                missing_units.append(name)
        h5.visititems(visit)
        assert not missing_units, missing_units
        assert h5["controls/thrust"].attrs["units"] == "N"
        assert h5["states/u"].attrs["units"] == "m/s"
        assert h5["forces/gravity"].attrs["units"] == "N"

        # the numbers are the in-process trim's (same config, same deterministic NLP)
        states = np.array([h5[f"states/{n}"][0] for n in STATES])
        controls = np.array([h5[f"controls/{n}"][0] for n in CONTROLS])
        np.testing.assert_allclose(states, trim85.state, rtol=1e-7, atol=1e-10)
        np.testing.assert_allclose(controls, trim85.controls, rtol=1e-7, atol=1e-10)
        net = sum(h5[f"forces/{n}"][0] for n in FORCES)
        assert np.abs(net).max() < 1e-6  # the stored breakdown balances
        assert h5["forces/gravity"][0] == pytest.approx(
            [150 * 9.81 * np.sin(trim85.pitch), 0, -150 * 9.81 * np.cos(trim85.pitch)], abs=1e-6)
        assert h5["outputs/theta"][0] == pytest.approx(trim85.pitch, abs=1e-10)
        assert h5["outputs/depth"][0] == pytest.approx(0.0, abs=1e-12)
        assert h5["outputs/alpha_p_critical"][0] == pytest.approx(model.alpha_p_critical)
        assert 0 <= h5["outputs/alpha_p"][0] < h5["outputs/alpha_p_critical"][0]
        for k in range(1, 5):
            assert 0 < h5[f"outputs/immersion_fin_{k}"][0] < 1


def test_version(tmp_path):
    proc = supercav(tmp_path, "--version")
    assert proc.returncode == 0
    assert proc.stdout.strip() == f"supercav {supercav_cli.__version__}"


def test_include_resolves_relative_to_including_file(tmp_path):
    """A vehicle file next to the top-level config (not in cwd) is used: mass 160 kg."""
    conf = tmp_path / "conf"
    conf.mkdir()
    text = shipped("torpedo.yaml")
    assert re.search(r"^mass: 150\.0", text, re.M)
    (conf / "heavy.yaml").write_text(re.sub(r"^mass: 150\.0", "mass: 160.0", text, flags=re.M))
    (conf / "top.yaml").write_text("vehicle: heavy.yaml\nenvironment: environment.yaml\n")
    proc = supercav(tmp_path, "trim", "-q", "-c", "conf/top.yaml", "-o", "heavy.h5")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == ""  # --quiet
    with h5py.File(tmp_path / "heavy.h5", "r") as h5:
        assert yaml.safe_load(h5.attrs["config"])["vehicle"]["mass"] == 160.0
        # heavier: more lift needed, body z lift = m g cos(theta) with m = 160
        lift = h5["forces/cavitator"][0, 2] + sum(h5[f"forces/fin_{k}"][0, 2] for k in range(1, 5))
        assert lift == pytest.approx(160 * 9.81 * np.cos(h5["outputs/theta"][0]), abs=1e-6)


# ----------------------------------------------------------------------------- bad input
def test_missing_config_file(tmp_path):
    proc = supercav(tmp_path, "trim", "-c", "nowhere.yaml")
    msg = assert_input_error(proc, 2, "nowhere.yaml")
    assert "not found" in msg
    assert files_under(tmp_path) == []


def test_yaml_syntax_error(tmp_path):
    # line 2 is indented under a scalar value: "mapping values are not allowed here"
    (tmp_path / "broken.yaml").write_text("vehicle: torpedo.yaml\n  environment: env.yaml\n")
    proc = supercav(tmp_path, "trim", "-c", "broken.yaml")
    msg = assert_input_error(proc, 2, "broken.yaml:2", "YAML syntax error")
    assert msg
    assert files_under(tmp_path) == ["broken.yaml"]


def write_vehicle_case(tmp_path, transform, vehicle_name="vehicle.yaml"):
    """conf/<vehicle_name> = transformed shipped torpedo.yaml; conf/top.yaml includes it."""
    conf = tmp_path / "conf"
    conf.mkdir()
    text = transform(shipped("torpedo.yaml"))
    (conf / vehicle_name).write_text(text)
    (conf / "top.yaml").write_text(f"vehicle: {vehicle_name}\nenvironment: environment.yaml\n")
    return text


def test_unknown_key_in_vehicle_file(tmp_path):
    text = write_vehicle_case(
        tmp_path, lambda t: re.sub(r"^(mass: .*)$", r"\1\ncolour: red", t, count=1, flags=re.M),
        vehicle_name="odd_torpedo.yaml")
    line = line_of(text, "colour:")
    before = files_under(tmp_path)
    proc = supercav(tmp_path, "trim", "-c", "conf/top.yaml")
    msg = assert_input_error(proc, 2, f"odd_torpedo.yaml:{line}:", "colour")
    assert "unknown key" in msg
    assert files_under(tmp_path) == before


def test_negative_mass(tmp_path):
    text = write_vehicle_case(
        tmp_path, lambda t: re.sub(r"^mass: 150\.0", "mass: -150.0", t, count=1, flags=re.M))
    line = line_of(text, "mass:")
    before = files_under(tmp_path)
    proc = supercav(tmp_path, "trim", "-c", "conf/top.yaml")
    msg = assert_input_error(proc, 2, f"vehicle.yaml:{line}:", "mass")
    assert "greater than 0" in msg
    assert files_under(tmp_path) == before


def test_sigma_zero_on_command_line(tmp_path):
    proc = supercav(tmp_path, "trim", "--sigma", "0")
    msg = assert_input_error(proc, 2, "--sigma", "cavitation_number")
    assert msg
    assert files_under(tmp_path) == []


@pytest.mark.parametrize("value", ["0.0", "-0.01"])
def test_sigma_not_positive_in_environment_file(tmp_path, value):
    env = shipped("environment.yaml")
    assert re.search(r"^cavitation_number: 0\.02", env, re.M)
    env = re.sub(r"^cavitation_number: 0\.02", f"cavitation_number: {value}", env, flags=re.M)
    (tmp_path / "water.yaml").write_text(env)
    (tmp_path / "top.yaml").write_text("vehicle: torpedo.yaml\nenvironment: water.yaml\n")
    proc = supercav(tmp_path, "trim", "-c", "top.yaml")
    assert_input_error(proc, 2, f"water.yaml:{line_of(env, 'cavitation_number:')}:",
                       "cavitation_number")
    assert files_under(tmp_path) == ["top.yaml", "water.yaml"]


def test_speed_too_low_for_trim(tmp_path):
    # inside the supercavitating range, but too slow for the cavitator and fins to carry
    # the weight: no solution (exit 3), nothing written
    proc = supercav(tmp_path, "trim", "--speed", "40")
    msg = assert_input_error(proc, 3, "40 m/s")
    assert "trim" in msg and "carry the weight" in msg
    assert files_under(tmp_path) == []
    assert not (tmp_path / "outputs").exists()
    # below that range: refused at once as input (exit 2), naming the range
    proc = supercav(tmp_path, "trim", "--speed", "20")
    assert_input_error(proc, 2, "--speed", "trim.speed", "greater than or equal to 40")
    assert files_under(tmp_path) == []


def test_existing_output_not_overwritten(tmp_path):
    out = tmp_path / "outputs" / "trim.h5"
    out.parent.mkdir()
    out.write_bytes(b"precious results")
    proc = supercav(tmp_path, "trim")
    assert_input_error(proc, 4, "outputs/trim.h5", "--overwrite")
    assert out.read_bytes() == b"precious results"
    assert files_under(tmp_path) == ["outputs/trim.h5"]
    # with --overwrite it is replaced by a valid result file
    proc = supercav(tmp_path, "trim", "-q", "--overwrite")
    assert proc.returncode == 0, proc.stderr
    with h5py.File(out, "r") as h5:
        assert h5.attrs["solver_status"] == "Solve_Succeeded"
    assert files_under(tmp_path) == ["outputs/trim.h5"]
