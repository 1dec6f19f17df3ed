"""sigma from depth and speed with a ventilated cavity (issue 14, configs/ventilated.yaml):
the shipped dive solves, flies (helpers.checks) and keeps sigma and the gas flow within their
bounds; deeper needs more gas; the duration is pinned against the fixed-sigma dive."""

import numpy as np
import pytest

from supercav_cli import api
from supercav_cli.config.loader import package_config
from supercav_cli.model.vehicle import trajectory_outputs

from helpers.checks import check_run

pytestmark = pytest.mark.slow
DEPTHS = [10.0, 50.0]


@pytest.fixture(scope="module")
def dives():
    cfg, model = api.load_model(package_config("ventilated.yaml"))
    tr = api.trim(cfg, model)
    mcfg, src = api.load_maneuver("dive", cfg=cfg)
    return model, tr, api.run_family(cfg, model, mcfg, src, DEPTHS, trim_result=tr)


def test_ventilated_dives_fly_within_the_sigma_and_gas_bounds(dives):
    model, tr, runs = dives
    c = model.cavitation
    iv = model.control_index("ventilation")
    peaks = []
    for run in runs:
        check_run(run, model)  # bounds, rows, rates, no contact, end depth, the flight
        sol = run.solution
        out = trajectory_outputs(model, sol.states, sol.controls_at_points)["outputs"]
        assert out["sigma"].min() >= c.sigma_min - 1e-6
        assert out["sigma"].max() <= c.sigma_max + 1e-6
        q = sol.controls[:, iv]
        assert q[0] == pytest.approx(model.trim_ventilation, rel=1e-6)  # the trim (IPOPT relaxes bounds ~1e-8)
        assert np.all((q >= -1e-9) & (q <= model.control_upper[iv] + 1e-9))
        peaks.append(q.max())
        # at the end depth, with the flow the plan ends with, sigma is the computed one
        p_inf = c.atmospheric_pressure + 1025.0 * 9.81 * (c.depth + run.target)
        assert out["cavity_pressure"][-1] < p_inf
    # deeper means a higher ambient pressure: more gas to hold a supercavity
    assert peaks[1] > peaks[0] > model.trim_ventilation


def test_ventilated_dive_durations_are_pinned(dives):
    """Measured when the model was added (issue 14): the ventilated dives are a little faster
    than the fixed-sigma ones (1.5304 s and 2.5589 s), since sigma stays <= 0.025 while the
    flow holds the cavity. Tolerance 0.5 %: a changed law or constraint moves them more."""
    _, _, runs = dives
    pinned = {10.0: 1.5246, 50.0: 2.5126}
    for run in runs:
        assert run.solution.t_final == pytest.approx(pinned[run.target], rel=5e-3), run.target


def test_a_finite_gas_supply_is_kept_on_the_flight_and_costs_time(tmp_path):
    """A 5 m ventilated dive with its gas bounded (integrals: gas_mass_flow, kg: the supply)
    below what the free dive blows: the plan keeps the supply, its flight too (the flight
    check's integral), and it is slower than the free one."""
    import h5py
    from typer.testing import CliRunner

    from supercav_cli.cli import app

    def dive(name, supply):
        out = tmp_path / f"{name}.h5"
        res = CliRunner().invoke(app, ["dive", "--depth", "5", "-c", "ventilated.yaml",
                                       "--nodes", "12", "-o", str(out), "-q", "--set",
                                       f"integrals=[{{quantity: gas_mass_flow, max: {supply}}}]"])
        assert res.exit_code == 0, res.output
        with h5py.File(out) as h5:
            v = h5["verification"].attrs
            assert v["verified"]
            return (float(h5["solver"].attrs["final_time"]),
                    float(v["path_integrals_0_gas_mass_flow_max_value"]))

    t_free, used = dive("free", 100.0)
    assert 0.5 < used < 5.0  # kg: about 1 kg/s for about a second
    t_short, used_short = dive("short", round(0.85 * used, 4))
    assert used_short <= round(0.85 * used, 4) * (1 + 1e-4)
    assert t_short > t_free
