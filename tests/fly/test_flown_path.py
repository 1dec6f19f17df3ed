"""The flight check keeps the plan's path constraints on the flight (issue 27): a flight
whose transom enters the cavity wall is not verified, however close it stays to its plan.
Boundary: the flown body velocity turned until the transom just touches the wall; a hair
less passes, a hair more fails."""

import numpy as np
import pytest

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


def test_the_maneuver_s_own_constraints_on_the_flight_at_their_boundary(plan):
    """A path, an event, an integral and a terminal constraint of the maneuver file checked
    on the flight (config/physics.declared_bounds): each passes with its limit a hair inside
    the flown value's reach (limit + slack) and fails a hair outside it. The flown values
    are computed here from the states and controls; the slack is the flight's error in that
    kind of quantity: the position tolerance for the depth, the velocity one for u, 1e-6 of
    the limit for a control (flown exactly as stored), per second for an integral."""
    from supercav_cli.config.physics import declared_bounds
    from supercav_cli.config.schema import EventBound, QuantityBound

    tr, mcfg = plan.trajectory, plan.mcfg
    v = mcfg.verification
    z, u = tr.states[:, STATE.index("z")], tr.states[:, STATE.index("u")]
    thrust = tr.controls_at(tr.s)[:, plan.model.control_index("thrust")]
    t = np.asarray(tr.time)
    flown_values = {"path": float(np.max(-z)), "events": float(np.interp(0.5 * t[-1], t, z)),
                    "integrals": float(np.sum(np.diff(t) * (thrust[1:] + thrust[:-1]) / 2)),
                    "terminal": float(u[-1])}
    expected_slack = {"path": v.position, "events": v.position, "terminal": v.velocity,
                      "integrals": 0.0}
    for eps, ok in ((1e-3, True), (-1e-3, False)):
        for section, make in (("path", lambda x: QuantityBound(quantity="depth", max=x)),
                              ("events", lambda x: EventBound(quantity="z", min=x, s=0.5)),
                              ("integrals", lambda x: QuantityBound(quantity="thrust", max=x)),
                              ("terminal", lambda x: QuantityBound(quantity="u", max=x))):
            value = flown_values[section]
            (probe,) = declared_bounds(plan.model, mcfg.model_copy(
                update={section: [make(value)]}))
            slack = probe.slack * (t[-1] if section == "integrals" else 1.0)
            assert probe.slack == pytest.approx(expected_slack[section]
                                                + 1e-6 * max(1.0, abs(value)), rel=1e-9)
            # the limit a hair inside (ok) or outside the reach of the flown value
            limit = value + (1 - eps) * slack if section == "events" else \
                value - (1 - eps) * slack
            (bound,) = declared_bounds(plan.model, mcfg.model_copy(
                update={section: [make(limit)]}))
            checks = PathLimits(declared=(bound,)).checks(plan.model, tr, tr.states)
            assert len(checks) == 1 and checks[0].ok is ok, (section, eps, checks[0].text())
            assert checks[0].value == pytest.approx(value, rel=1e-12, abs=1e-12)


def test_every_constraint_quantity_evaluates_even_named_like_an_input(model, trim85):
    """A maneuver may bound any state, control or derived quantity, u and y included (the
    names of the functions' inputs): each evaluates at the trim to the value read directly."""
    from supercav_cli.problem.quantities import quantity_function, quantity_names

    for name in quantity_names(model):
        value = float(quantity_function(model, name)(trim85.state, trim85.controls))
        if name in model.state_names:
            assert value == trim85.state[model.state_names.index(name)], name
        elif name in model.control_names:
            assert value == trim85.controls[model.control_index(name)], name
        else:
            assert np.isfinite(value), name
    assert float(quantity_function(model, "depth")(trim85.state, trim85.controls)) == \
        -trim85.state[STATE.index("z")]
