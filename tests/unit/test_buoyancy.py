"""The cavity's buoyancy (issue 31, model/cavity.py): Logvinovich's impulse estimate of the
rise of a section against the double integral computed here with SciPy, the rise at the
transom at 85 m/s against the number worked out by hand, and the model's transom immersion,
fin immersions and delayed cavity with the risen sections."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from supercav_cli.config.physics import build_model
from supercav_cli.config.schema import ModelConfig
from supercav_cli.model import cavity
from supercav_cli.model.states import STATE

G = 9.81


def area(u):
    """The Munzer-Reichardt section's area over its largest: [1 - (2u - 1)^2]^(2 / 2.4)."""
    return (1 - (2 * u - 1) ** 2) ** (2 / 2.4)


def rise_factor(u):
    """R(u) = G(u) / (u^2 / 2), G(u) = int_0^u (int_0^v area) / area(v) dv, by quadrature."""
    inner = lambda v: quad(area, 0, v)[0] / area(v)  # noqa: E731
    return quad(inner, 0, u, limit=200)[0] / (u * u / 2)


@pytest.mark.parametrize("u", [0.02, 0.2, 0.45, 0.6318, 0.8, 0.9])
def test_the_rise_factor_against_the_double_integral(u):
    assert float(cavity.rise_factor(u)) == pytest.approx(rise_factor(u), abs=1e-3)


def test_a_young_section_rises_at_six_elevenths_of_a_free_body():
    # near the cavitator area ~ (4u)^(5/6): int area / area = 6 u / 11, G = 3 u^2 / 11
    assert float(cavity.rise_factor(1e-6)) == pytest.approx(6 / 11, abs=2e-3)
    assert float(cavity.rise_factor(0.5)) < 1.0  # below the free rise g tau^2 / 2


def transom_rise(speed=85.0, sigma=0.02, cd0=0.82, d_n=0.07, length=4.0):
    """The rise at the transom worked out here: tau = L / V, l_c of Garabedian's size."""
    cd = cd0 * (1 + sigma)
    l_c = d_n * math.sqrt(cd * math.log(1 / sigma)) / sigma
    tau = length / speed
    return G * tau**2 / 2 * rise_factor(speed * tau / l_c)


def test_the_rise_at_the_transom_at_85_m_s():
    rise = transom_rise()
    assert rise == pytest.approx(7.33e-3, abs=0.01e-3)  # 7.3 mm; a free body: 10.9 mm
    l_c = 0.07 * math.sqrt(0.82 * 1.02 * math.log(50)) / 0.02
    assert float(cavity.buoyant_rise(4.0 / 85, 85.0, l_c, G)) == pytest.approx(rise, rel=1e-3)


def with_buoyancy(cfg, memory="quasi_steady"):
    data = cfg.model_dump()
    data["environment"]["cavitation"]["buoyancy"] = "impulse"
    data["environment"]["cavitation"]["memory"] = memory
    return ModelConfig.model_validate(data)


@pytest.fixture(scope="module")
def buoyant_model(model_config):
    return build_model(with_buoyancy(model_config))


def test_the_risen_cavity_moves_the_transom_wall_by_the_rise(model, buoyant_model, trim85):
    """Level flight pitched nose down: the transom sits above the horizontal cavity axis, so
    the wall that rises by the rise brings the immersion h_p down by exactly that much."""
    assert trim85.pitch > 0
    speed = float(np.linalg.norm(trim85.state[STATE.slices("velocity")]))
    without = float(model.evaluate(trim85.state, trim85.controls)["h_p"])
    risen = float(buoyant_model.evaluate(trim85.state, trim85.controls)["h_p"])
    assert risen - without == pytest.approx(-transom_rise(speed), rel=2e-3)


def test_the_risen_cavity_wets_the_lower_fin_more_and_the_upper_less_by_the_rise(model, buoyant_model,
                                                                    trim85):
    names = [f.name for f in model.fins]
    before = model.evaluate(trim85.state, trim85.controls)["immersion"]
    after = buoyant_model.evaluate(trim85.state, trim85.controls)["immersion"]
    up, down = names.index("fin_2"), names.index("fin_4")  # roll 90 deg: b3, 270: -b3
    # a vertical fin crosses the risen wall higher by the rise of the section at the fins,
    # 3.5 m behind the cavitator: the wetted length of the 0.25 m span changes by it (2e-3:
    # the model's fit of R against the quadrature here)
    speed = float(np.linalg.norm(trim85.state[STATE.slices("velocity")]))
    rise = transom_rise(speed, length=3.5)
    assert rise == pytest.approx(5.37e-3, abs=0.01e-3)
    assert (after[down] - before[down]) * 0.25 == pytest.approx(rise, rel=2e-3)
    assert (after[up] - before[up]) * 0.25 == pytest.approx(-rise, rel=2e-3)


def test_the_delayed_cavity_with_buoyancy_is_the_quasi_steady_one_in_straight_flight(
        model_config, buoyant_model, trim85):
    from supercav_cli.model.memory import straight_history

    m = build_model(with_buoyancy(model_config, "delayed"))
    history = straight_history(trim85.state, trim85.controls)
    y, u = trim85.state, trim85.controls
    ages = np.array(m.memory.delays(y).full()).ravel()
    args = [y, u]
    for age in ages:
        y_d, u_d = (a[0] for a in history(np.array([-age])))
        args.append(m.memory.quantities(y_d, u_d))
    _, h = (float(v) for v in m.memory.contact(*args))
    assert h == pytest.approx(float(buoyant_model.evaluate(y, u)["h_p"]), abs=1e-10)
    np.testing.assert_allclose(np.array(m.memory.immersion(*args).full()).ravel(),
                               buoyant_model.evaluate(y, u)["immersion"], atol=1e-10)


def test_the_exact_delayed_check_sees_the_risen_section(buoyant_model, trim85):
    """model/memory.delayed_cavity (the closest-point evaluation that checks a plan's
    clearance) with buoyancy: in the straight trimmed flight, the quasi-steady risen cavity.
    Its section's age is when the cavitator passed the transom's plane, which the pitched
    body puts 3e-5 of the model's L / |v_N| away: 2 um of rise (1e-5 allowed)."""
    from supercav_cli.model.memory import delayed_cavity, straight_history

    history = straight_history(trim85.state, trim85.controls)
    res = delayed_cavity(buoyant_model, np.linspace(0.0, 0.1, 3), history)
    risen = float(buoyant_model.evaluate(trim85.state, trim85.controls)["h_p"])
    np.testing.assert_allclose(res.h_p, risen, atol=1e-5)
    np.testing.assert_allclose(res.quasi_steady_h_p, risen, atol=1e-12)
    unrisen = float(buoyant_model.evaluate(trim85.state, trim85.controls)["h_p"]) + 7.33e-3
    assert np.all(np.abs(res.h_p - unrisen) > 7e-3)  # the check does see the rise
