"""The flight check keeps the plan's path constraints on the flight (issue 27): a flight
whose transom enters the cavity wall is not verified, however close it stays to its plan.
Boundary: the flown body velocity turned until the transom just touches the wall; a hair
less passes, a hair more fails."""

import numpy as np

from supercav_cli.model.states import STATE
from supercav_cli.solve.verify import PathLimits, compare



def pitched(states, dw):
    """The states with the body velocity w raised by ``dw`` (m/s): the body's angle to its
    cavity's axis grows by about dw / u, and the transom moves into the cavity wall."""
    out = np.array(states, float)
    out[:, STATE.index("w")] += dw
    return out


def test_a_flight_into_the_wall_is_not_verified_at_the_boundary(plan):
    tr, limits = plan.trajectory, PathLimits("clearance")

    def immersion(dw):
        return limits.checks(plan.model, tr, pitched(tr.states, dw))[0].value

    assert immersion(0.0) < 0  # the plan itself keeps its margin
    lo, hi = 0.0, 2.0
    assert immersion(hi) > 0
    for _ in range(60):  # the tilt at which the transom touches the wall
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if immersion(mid) < 0 else (lo, mid)
    for dw, ok in ((lo - 1e-6, True), (hi + 1e-6, False)):
        flown = pitched(tr.states, dw)
        check = compare(tr.states, flown)
        check.path = limits.checks(plan.model, tr, flown)
        assert check.verified is ok, check.failures()  # no other tolerance is set here
        if not ok:
            assert "transom immersion in the cavity wall" in check.failures()[0]


def test_no_check_when_the_maneuver_asks_for_no_contact_constraint(plan):
    tr = plan.trajectory
    flown = pitched(tr.states, 2.0)
    assert PathLimits(None).checks(plan.model, tr, flown) == []


def test_sigma_band_on_the_flight_at_its_boundary():
    """Where sigma follows depth and speed (the ventilated cavity at the trim's gas flow): the
    trim flown 30 m deeper has a sigma above the band's top (0.0297 > 0.025); the flight passes with a slack a hair above that excess and fails with one a
    hair below (verification.sigma)."""
    from supercav_cli import api
    from supercav_cli.config.loader import package_config
    from supercav_cli.problem.trajectory import Trajectory

    cfg, model = api.load_model(package_config("ventilated.yaml"))
    tr = api.trim(cfg, model)
    y = np.tile(np.asarray(tr.state, float), (5, 1))
    y[:, STATE.index("z")] -= 30.0  # 30 m deeper
    s = np.linspace(0, 1, 5)
    traj = Trajectory(1.0, s, y, "linear", s, np.tile(tr.controls, (5, 1)))
    sigma = PathLimits().checks(model, traj, y)[1].value
    excess = sigma - model.cavitation.sigma_max
    assert excess > 0.004
    for slack, ok in ((excess + 1e-9, True), (excess - 1e-9, False)):
        checks = PathLimits(sigma_slack=slack, z_slack=1.0).checks(model, traj, y)
        by_key = {c.key: c for c in checks}
        assert by_key["sigma_max"].ok is ok and by_key["sigma_min"].ok and by_key["z_max"].ok
