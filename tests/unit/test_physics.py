"""Unit physics against hand numbers (spec /work/shared/spec/model.md, sections 1-6).

Every expected number is derived here from the spec formulas with plain ``math``; the code
under test is only called to produce the value being checked.

Default vehicle (configs/torpedo.yaml) used in the hand numbers:
  L = 4.0 m, hull radius R = 0.1 m, CG 2.0 m aft of the nose, cavitator at the nose (d_N = 0.07 m)
  -> r_PN = (2, 0, 0) relative to the CG; transom r_PI = (-2, 0, 0); cavitator-to-transom 4.0 m;
  fin roots 3.5 m aft of the nose on the hull: r_PF = (-1.5, R cos(roll), R sin(roll)),
  span L_fin = 0.25 m; m = 150 kg; environment rho = 1025, g = 9.81, sigma = 0.02, C_D0 = 0.82.
"""

import math

import casadi as ca
import numpy as np
import pytest

from supercav_cli.model import cavity, fins, planing, smooth
from supercav_cli.model.states import STATE
from supercav_cli.model.cavitator import cavitator_force, cavitator_incidence
from supercav_cli.model.rotation import (euler_321, quaternion_from_euler_321, quaternion_rate,
                                         rotate, rotation_matrices, rotation_matrix)

# ------------------------------------------------------------------ hand constants
SIGMA, D_N, CD0 = 0.02, 0.07, 0.82
CD = CD0 * (1 + SIGMA)  # 0.82 * 1.02 = 0.8364
# d_max = d_N sqrt(C_D(0)/sigma) = 0.07 * sqrt(0.8364 / 0.02) = 0.07 * sqrt(41.82)
#       = 0.07 * 6.466838 = 0.452679 m
D_MAX = D_N * math.sqrt(CD / SIGMA)
# l_c = d_N sqrt(C_D(0) ln(1/sigma)) / sigma; ln 50 = 3.912023, 0.8364 * 3.912023 = 3.272016,
# sqrt = 1.808872, * 0.07 = 0.126621, / 0.02 = 6.331052 m
L_C = D_N * math.sqrt(CD * math.log(1 / SIGMA)) / SIGMA
RHO, G, MASS = 1025.0, 9.81, 150.0
R_HULL, SPAN = 0.1, 0.25
A_N = math.pi * D_N**2 / 4  # 0.0038484510 m^2


def r_c_hand(xi):
    """Cavity radius from the spec formula d_c = d_max [1 - ((xi - l_c/2)/(l_c/2))^2]^(1/2.4)."""
    half = L_C / 2
    return 0.5 * D_MAX * (1 - ((xi - half) / half) ** 2) ** (1 / 2.4)


def num(x):
    """A CasADi DM (or float) as a float numpy array."""
    return np.array(ca.DM(x).full()).squeeze()


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def state(v=(85.0, 0.0, 0.0), omega=(0.0, 0.0, 0.0), pos=(0.0, 0.0, 0.0), euler=(0.0, 0.0, 0.0)):
    q = num(quaternion_from_euler_321(*euler))
    return np.concatenate([v, omega, pos, q])


def row(model, ev, key, name):
    return ev[key][model.component_names.index(name)]


# ================================================================== cavity (spec 3)
def test_cavity_size_hand_numbers():
    assert float(cavity.cavitator_drag_coefficient(0.02, 0.82)) == pytest.approx(0.8364, rel=1e-12)
    d_max = float(cavity.cavity_max_diameter(0.07, 0.02, 0.82))
    l_c = float(cavity.cavity_length(0.07, 0.02, 0.82))
    assert d_max == pytest.approx(0.452679, abs=1e-6)
    assert l_c == pytest.approx(6.331052, abs=1e-5)
    # spec section 9: "about 0.45 m wide and 6.3 m long"
    assert 0.45 < d_max < 0.455 and 6.3 < l_c < 6.35


def test_cavity_shape():
    d = lambda xi: float(cavity.cavity_diameter(xi, D_MAX, L_C))  # noqa: E731
    assert d(L_C / 2) == pytest.approx(D_MAX, rel=1e-12)  # widest at mid-length
    assert abs(d(0.0)) < 1e-4 * D_MAX  # closes at the cavitator (within the 1e-12 floor)
    assert abs(d(L_C)) < 1e-4 * D_MAX  # and at the closure point
    # xi = l_c/4: bracket = 1 - (1/2)^2 = 0.75, 0.75^(1/2.4) = exp(-0.2876821/2.4) = exp(-0.1198675) = 0.887038
    assert d(L_C / 4) == pytest.approx(0.887038 * D_MAX, rel=1e-6)
    # symmetric about mid-length
    assert d(1.3) == pytest.approx(d(L_C - 1.3), rel=1e-12)


def test_model_uses_the_cavity_formulas(model):
    assert model.cavitator_cd == pytest.approx(CD, rel=1e-12)
    assert model.cavity_max_diameter == pytest.approx(D_MAX, rel=1e-12)
    assert model.cavity_length == pytest.approx(L_C, rel=1e-12)


# ================================================================== cavitator (spec 4)
def test_cavitator_drag_at_zero_incidence():
    # 1/2 rho A C_D V^2 = 0.5 * 1025 * 0.00384845 * 0.8364 * 85^2
    #                   = 512.5 * 0.00384845 = 1.972331; * 0.8364 = 1.649658; * 7225 = 11918.8 N
    expected = 0.5 * RHO * A_N * CD * 85.0**2
    assert expected == pytest.approx(11918.8, abs=0.5)
    f = num(cavitator_force(ca.DM([85.0, 0, 0]), 0.0, RHO, A_N, CD))
    np.testing.assert_allclose(f, [-expected, 0, 0], atol=1e-9)


@pytest.mark.parametrize("delta_deg, v_dir", [
    (0.0, (1.0, 0.0, 0.0)),            # head on
    (5.0, (1.0, 0.0, 0.0)),            # tilted disk, axial flow: alpha = 5 deg
    (0.0, (1.0, 0.0, math.tan(math.radians(3)))),   # pure incidence, alpha = 3 deg
    (-4.0, (1.0, 0.02, 0.05)),         # general 3-D case
    (3.0, (1.0, -0.01, -0.04)),
])
def test_cavitator_force_normal_to_disk(delta_deg, v_dir):
    dn = math.radians(delta_deg)
    n1 = np.array([math.cos(dn), 0.0, -math.sin(dn)])  # disk normal (spec 4)
    v = 85.0 * unit(v_dir)
    speed = np.linalg.norm(v)
    cos_a = float(np.dot(v, n1)) / speed  # alpha = angle between v_N and n1
    alpha = math.acos(min(cos_a, 1.0))
    f = num(cavitator_force(ca.DM(v), dn, RHO, A_N, CD))
    q_acd = 0.5 * RHO * A_N * CD * speed**2
    # parallel to n1 (cross product vanishes), opposing the flow through the disk
    assert np.linalg.norm(np.cross(f, n1)) < 1e-9 * q_acd
    assert np.dot(f, n1) == pytest.approx(-q_acd * cos_a, rel=1e-9)
    assert np.linalg.norm(f) == pytest.approx(q_acd * math.cos(alpha), rel=1e-9)
    # the paper's lift/drag split (eq. 17-18): D = q A C_D cos^2 a, L = q A C_D sin a cos a
    vhat = v / speed
    drag = -np.dot(f, vhat)
    lift = np.linalg.norm(f + drag * vhat)
    assert drag == pytest.approx(q_acd * math.cos(alpha) ** 2, rel=1e-9)
    assert lift == pytest.approx(q_acd * math.sin(alpha) * math.cos(alpha), abs=1e-9 * q_acd)
    assert float(cavitator_incidence(ca.DM(v), dn)) == pytest.approx(alpha, abs=1e-9)


def test_cavitator_force_in_model_uses_cavitator_velocity(model):
    # v_N = v_P + omega x r_PN with r_PN = (2, 0, 0): q = 0.1 rad/s about b2 gives
    # omega x r = (0, 0.1, 0) x (2, 0, 0) = (0.1*0 - 0*0, 0*2 - 0*0, 0*0 - 0.1*2) = (0, 0, -0.2)
    y = state(v=(85.0, 0.0, 0.0), omega=(0.0, 0.1, 0.0))
    u = np.array([0.0, 0.0, 0.0, 0.0, 0.0])
    ev = model.evaluate(y, u)
    v_n = np.array([85.0, 0.0, -0.2])
    f = row(model, ev, "forces", "cavitator")
    # n1 = (1, 0, 0): s_N = -1/2 rho A C_D |v_N| (v_N . n1) n1
    np.testing.assert_allclose(f, [-0.5 * RHO * A_N * CD * np.linalg.norm(v_n) * 85.0, 0, 0],
                               rtol=1e-9, atol=1e-9)
    # moment r_PN x s_N = (2,0,0) x (Fx,0,0) = 0
    np.testing.assert_allclose(row(model, ev, "moments", "cavitator"), 0, atol=1e-9)


# ================================================================== gravity, thrust (spec 2)
MG = MASS * G  # 150 * 9.81 = 1471.5 N
POS, ATT = STATE.slices("position", "attitude")


@pytest.mark.parametrize("euler, expected", [
    # pure pitch theta: q = (cos th/2, 0, sin th/2, 0); R = (q0^2 - |q|^2) I + 2 q q^T
    # + 2 q0 [q x] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]; b1 = (cos th, 0, -sin th): nose down.
    # gravity body = R^T (0, 0, -mg) = -mg (row 3 of R) = (mg sin th, 0, -mg cos th);
    # th = 0.3: (1471.5 * 0.295520, 0, -1471.5 * 0.955336) = (434.858, 0, -1405.778)
    ((0.0, 0.3, 0.0), (434.858, 0.0, -1405.778)),
    # pure roll phi: R = [[1, 0, 0], [0, c, -s], [0, s, c]]; row 3 = (0, sin ph, cos ph)
    # -> gravity body = (0, -mg sin ph, -mg cos ph); ph = 0.4: sin = 0.3894183, cos = 0.9210610
    # -> (0, -573.029, -1355.341)
    ((0.0, 0.0, 0.4), (0.0, -573.029, -1355.341)),
    # 3-2-1 with yaw: row 3 of Rz(psi) Ry(th) Rx(ph) = (-sin th, cos th sin ph, cos th cos ph),
    # independent of yaw. psi = 1, th = -0.2, ph = -0.5:
    # sin th = -0.1986693, cos th = 0.9800666, sin ph = -0.4794255, cos ph = 0.8775826:
    # mg (sin th, -cos th sin ph, -cos th cos ph) = 1471.5 (-0.1986693, 0.4698690, -0.8600891)
    # = (-292.342, 691.412, -1265.621)
    ((1.0, -0.2, -0.5), (-292.342, 691.412, -1265.621)),
])
def test_gravity_in_body_axes(model, euler, expected):
    y = state(euler=euler)
    ev = model.evaluate(y, np.zeros(model.n_controls))
    np.testing.assert_allclose(row(model, ev, "forces", "gravity"), expected, atol=2e-3)
    assert np.linalg.norm(row(model, ev, "forces", "gravity")) == pytest.approx(MG, rel=1e-12)
    np.testing.assert_allclose(row(model, ev, "moments", "gravity"), 0, atol=1e-12)


def test_thrust_along_b1_without_moment(model):
    y = state(v=(84.0, 1.0, -2.0), omega=(0.3, -0.1, 0.05), euler=(0.4, 0.1, -0.2))
    u = np.array([12345.0, 0.02, -0.03, 0.01, 0.04])
    ev = model.evaluate(y, u)
    np.testing.assert_allclose(row(model, ev, "forces", "thrust"), [12345.0, 0, 0], atol=1e-9)
    # on the axis at the transom: r_PT x (T, 0, 0) = (-2, 0, 0) x (T, 0, 0) = 0
    np.testing.assert_allclose(row(model, ev, "moments", "thrust"), 0, atol=1e-9)


def test_component_order(model):
    assert model.component_names == ("thrust", "cavitator", "fin_1", "fin_2", "fin_3", "fin_4",
                                     "planing", "gravity")


def test_kinematics_in_dynamics(model):
    # r' = R(q) v: pitch th = 0.1 nose down with v = (85, 0, 0): r' = 85 (cos th, 0, -sin th)
    # = (84.575, 0, -8.486): the vehicle descends. q' = E(q) omega.
    th = 0.1
    omega = np.array([0.2, -0.1, 0.3])
    y = state(v=(85.0, 0.0, 0.0), omega=omega, euler=(0.0, th, 0.0))
    ydot = num(model.dynamics(y, np.zeros(model.n_controls)))
    np.testing.assert_allclose(ydot[POS], [85 * math.cos(th), 0.0, -85 * math.sin(th)],
                               atol=1e-12)
    q0, q = y[STATE.index("q0")], y[STATE.slices("quaternion_vector")]
    qdot = 0.5 * np.concatenate([[-q @ omega], q0 * omega + np.cross(q, omega)])
    np.testing.assert_allclose(ydot[ATT], qdot, atol=1e-14)


# ================================================================== fin immersion (spec 5)
def test_fin_immersion_centred(model):
    # cavity axis t = (-1, 0, 0) along the body axis through the cavitator C at r_PN = (2, 0, 0).
    # root F = (-1.5, R cos, R sin): r_CF = (-3.5, 0.1 cos, 0.1 sin), xi_F = r_CF . t = 3.5.
    # (xi - l_c/2)/(l_c/2) = (3.5 - 3.165526)/3.165526 = 0.105661, squared 0.011164,
    # bracket 0.988836, ^(1/2.4) = 0.995333, r_c = 0.226340 * 0.995333 = 0.225283 m.
    # the fin runs radially, so the pierce point is at radius r_c: lambda = r_c - R = 0.125283,
    # dbar = 1 - 0.125283 / 0.25 = 0.498867
    r_c = r_c_hand(3.5)
    assert r_c == pytest.approx(0.225283, abs=2e-6)
    expected_lambda = r_c - R_HULL
    expected = 1 - expected_lambda / SPAN
    assert expected == pytest.approx(0.4989, abs=2e-4)
    t = ca.DM([-1.0, 0.0, 0.0])
    r_pn = ca.DM(model.geometry.r_cavitator)
    np.testing.assert_allclose(model.geometry.r_cavitator, [2, 0, 0])
    for fin in model.fins:
        np.testing.assert_allclose(fin.root, [-1.5, R_HULL * math.cos(fin.roll),
                                              R_HULL * math.sin(fin.roll)], atol=1e-15)
        dbar = float(fins.fin_immersion(fin, r_pn, t, D_MAX, L_C))
        assert dbar == pytest.approx(expected, abs=1e-9), fin.name
        _, f2, _ = fins.fin_axes(fin.roll, 0.0)
        lam = float(fins.pierce_distance(ca.DM(fin.root) - r_pn, f2, t, r_c))
        assert lam == pytest.approx(expected_lambda, abs=1e-12)


def test_immersion_in_model_at_aligned_flight(model):
    y = state(v=(85.0, 0.0, 0.0))
    ev = model.evaluate(y, np.zeros(model.n_controls))
    np.testing.assert_allclose(ev["immersion"], 1 - (r_c_hand(3.5) - R_HULL) / SPAN, atol=1e-9)


@pytest.mark.parametrize("beta_deg", [1.0, -1.5, 0.5])
@pytest.mark.parametrize("fin_name, plane", [("fin_1", "xy"), ("fin_3", "xy"),
                                             ("fin_2", "xz"), ("fin_4", "xz")])
def test_fin_immersion_tilted_axis(model, fin_name, plane, beta_deg):
    """Tilt the cavity axis by beta in the plane of the fin so the quadratic becomes 2-D.

    With t = (-cos b, -sin b) in the (x, s) plane (s = y for fins 1/3, z for fins 2/4), the
    in-plane unit normal to t is n = (-sin b, cos b) and (I - t t^T) p = (n . p) n for any p in
    that plane, so the pierce condition |P (r_CF + lambda f2)| = r_c reads
    |n . r_CF + lambda n . f2| = r_c, and the outward crossing is
        lambda = (sign(n . f2) r_c - n . r_CF) / (n . f2),   r_c = r_c(xi_F), xi_F = r_CF . t.
    Example fin_1, b = 1 deg: r_CF = (-3.5, 0.1), xi_F = 3.5 cos b - 0.1 sin b = 3.497722,
    n . r_CF = 3.5 sin b + 0.1 cos b = 0.161068, n . f2 = cos b = 0.999848, r_c = 0.225296,
    lambda = (0.225296 - 0.161068) / 0.999848 = 0.064238, dbar = 1 - 0.064238/0.25 = 0.743.
    The fin root sits closer to the wall than when centred (0.499).
    """
    fin = next(f for f in model.fins if f.name == fin_name)
    b = math.radians(beta_deg)
    side = 1 if plane == "xy" else 2
    t = np.zeros(3)
    t[0], t[side] = -math.cos(b), -math.sin(b)
    n = np.zeros(3)
    n[0], n[side] = -math.sin(b), math.cos(b)
    r_cf = np.asarray(fin.root) - np.array([2.0, 0.0, 0.0])
    f2 = np.array([0.0, math.cos(fin.roll), math.sin(fin.roll)])
    assert abs(f2[3 - side]) < 1e-12  # the fin lies in the tilt plane
    xi_f = float(r_cf @ t)
    r_c = r_c_hand(xi_f)
    nf = float(n @ f2)
    lam = (math.copysign(r_c, nf) - float(n @ r_cf)) / nf
    expected = 1 - lam / SPAN
    if fin_name == "fin_1" and beta_deg == 1.0:
        assert expected == pytest.approx(0.743, abs=1e-3)
    assert 0.02 < expected < 0.98  # inside the clamp's linear part: dbar is the raw value
    got_lam = float(fins.pierce_distance(ca.DM(r_cf), ca.DM(f2), ca.DM(t), r_c))
    assert got_lam == pytest.approx(lam, abs=1e-10)
    dbar = float(fins.fin_immersion(fin, ca.DM([2.0, 0.0, 0.0]), ca.DM(t), D_MAX, L_C))
    assert dbar == pytest.approx(expected, abs=1e-9)


def test_fin_immersion_limits(model):
    # a fin whose line misses the cavity (root outside it) is fully wetted; a fin deep inside a
    # huge cavity is dry. Root outside: cavity axis offset sideways so the root is 0.3 m > r_c off.
    fin = model.fins[0]  # span along +b2
    t = ca.DM([-1.0, 0.0, 0.0])
    # C at (2, -0.2, 0): r_CF = (-3.5, 0.3, 0), radius 0.3 > r_c = 0.225 -> dbar = 1
    assert float(fins.fin_immersion(fin, ca.DM([2.0, -0.2, 0.0]), t, D_MAX, L_C)) == 1.0
    # d_max = 2 m: r_c(3.5) = 1.0 * 0.995333 ~ 0.995 m, lambda = 0.895 > span -> dbar = 0
    assert float(fins.fin_immersion(fin, ca.DM([2.0, 0.0, 0.0]), t, 2.0, L_C)) == 0.0


def test_fin_force_signs_and_magnitude(model):
    """Linear coefficients, fin_1 (f1 = b1, f2 = b2, f3 = b3), no deflection, dbar = 0.5.

    v = (85, 0, 1): V^2 = 7226, alpha = atan(1/85) = 0.0117642 rad; q S = 0.5 * 1025 * 7226 *
    0.0625 = 231458.6 N; C_normal = 0.5 * 1.5708 * 0.0117642 = 0.00923964, C_axial = 0.0025.
    force = q S (-C_axial f1 - C_normal f3) = (-578.65, 0, -2138.6); spec sign sanity: velocity
    along +f3 -> force along -f3, drag along -f1.
    F* = root + span (1 - dbar/2) f2 = (-1.5, 0.1, 0) + 0.1875 (0, 1, 0) = (-1.5, 0.2875, 0).
    """
    fin = model.fins[0]
    coeffs = fins.LinearFinCoefficients(1.5708, 0.005)
    force, point, alpha = fins.fin_force(fin, 0.0, ca.DM([85.0, 0, 1.0]), ca.DM.zeros(3), 0.5,
                                         RHO, coeffs)
    qs = 0.5 * RHO * (85.0**2 + 1.0) * SPAN**2
    a = math.atan(1 / 85)
    np.testing.assert_allclose(num(force), [-qs * 0.0025, 0.0, -qs * 0.5 * 1.5708 * a],
                               rtol=1e-12, atol=1e-9)
    assert num(force)[2] == pytest.approx(-2138.6, abs=0.1)
    np.testing.assert_allclose(num(point), [-1.5, 0.2875, 0.0], atol=1e-15)
    assert float(alpha) == pytest.approx(a, rel=1e-12)


def test_linear_fin_coefficients_at_zero_incidence():
    # aligned flow: no side or normal force, the axial coefficient scaled by the immersion
    axial, side, normal = fins.LinearFinCoefficients(1.5708, 0.005)(0.0, 0.5)
    assert (float(axial), float(side), float(normal)) == (0.0025, 0.0, 0.0)
    axial, side, normal = fins.LinearFinCoefficients(1.5708, 0.005)(ca.DM(0.0), ca.DM(1.0))
    assert np.isfinite(float(side)) and float(side) == 0.0 and float(axial) == 0.005


def test_fin_deflection_sign(model):
    # positive deflection delta turns f3 to (sin d, 0, cos d) for fin_1; with axial flow
    # v = (85, 0, 0): v3 = 85 sin d > 0, alpha = d, so the fin is pushed along -f3 (down).
    fin = model.fins[0]
    force, _, alpha = fins.fin_force(fin, math.radians(2), ca.DM([85.0, 0, 0]), ca.DM.zeros(3),
                                     1.0, RHO, model.fin_coefficients)
    assert float(alpha) == pytest.approx(math.radians(2), rel=1e-12)
    assert num(force)[2] < 0


def test_default_table_coefficients(model):
    # flat-plate table (configs/fin_table.yaml): C_normal = dbar (k2 a + (k1 - k2) a_b tanh(a/a_b)),
    # k1 = pi, k2 = pi/2, a_b = 3 deg = 0.0523599 rad, C_axial = 0.0099 dbar.
    # a = 2 deg (a grid point) = 0.0349066 rad, dbar = 1: a/a_b = 2/3, tanh = 0.582783;
    # (pi/2) 0.0349066 + (pi/2) 0.0523599 * 0.582783 = 0.0548311 + 0.0479326 = 0.1027637
    # a = 2.5 deg (between grid points) dbar = 0.55: a/a_b = 5/6, tanh = 0.682247;
    # 0.55 ((pi/2) 0.0436332 + (pi/2) 0.0523599 0.682247) = 0.55 (0.0685389 + 0.0561117)
    # = 0.0685578
    coeffs = model.fin_coefficients
    c_axial, c_side, c_normal = (float(c) for c in coeffs(math.radians(2.0), 1.0))
    assert c_normal == pytest.approx(0.1027637, abs=2e-6)
    assert c_axial == pytest.approx(0.0099, abs=1e-6)
    assert abs(c_side) < 1e-9
    c_axial, _, c_normal = (float(c) for c in coeffs(math.radians(2.5), 0.55))
    assert c_normal == pytest.approx(0.0685578, rel=1e-3)
    assert c_axial == pytest.approx(0.0099 * 0.55, rel=1e-3)
    # odd in alpha
    assert float(coeffs(math.radians(-2.5), 0.55)[2]) == pytest.approx(-c_normal, rel=1e-9)


# ================================================================== planing (spec 6)
def planing_args(model, v, omega=(0.0, 0.0, 0.0)):
    v = ca.DM(v)
    omega = ca.DM(omega)
    r_pn = ca.DM(model.geometry.r_cavitator)
    v_n = v + ca.cross(omega, r_pn)
    t = -v_n / ca.norm_2(v_n)
    return v, omega, t


def call_planing(model, v, omega=(0.0, 0.0, 0.0)):
    pl = model.planing
    v, omega, t = planing_args(model, v, omega)
    out = planing.planing_force(v, omega, t, ca.DM(model.geometry.r_transom),
                                ca.DM(model.geometry.r_cavitator), R_HULL, D_MAX, L_C, RHO,
                                model.nu, pl.activation_width, pl.max_wetted_length,
                                viscous=pl.viscous)
    return [num(o) for o in out], num(t)


def test_critical_contact_angle():
    """Body pivoting about the cavitator at angle a to the cavity axis: transom centre at
    xi = 4 cos a, offset b = 4 sin a; contact when R = (r_c(xi) - b) cos a.
    At a = 0: xi = 4, (4 - 3.165526)/3.165526 = 0.263614, bracket 0.930508, ^(1/2.4) = 0.970435,
    r_c = 0.219648; first guess sin a = (0.219648 - 0.1)/4 = 0.029912 -> a = 1.714 deg.
    """
    a_c = planing.critical_contact_angle(4.0, R_HULL, D_MAX, L_C)
    assert math.degrees(a_c) == pytest.approx(1.714, abs=0.01)
    # the defining equation, evaluated by hand
    resid = R_HULL - (r_c_hand(4 * math.cos(a_c)) - 4 * math.sin(a_c)) * math.cos(a_c)
    assert abs(resid) < 1e-12
    # and contact_geometry agrees: h_p = 0 at a_c, < 0 below, > 0 above
    r_pi, r_pn = ca.DM([-2.0, 0, 0]), ca.DM([2.0, 0, 0])
    for da, sign in ((0.0, 0), (-0.01, -1), (0.01, 1)):
        a = a_c + math.radians(da)
        t = ca.DM([-math.cos(a), 0.0, -math.sin(a)])
        alpha_p, h_p, _ = (float(x) for x in planing.contact_geometry(r_pi, r_pn, t, R_HULL,
                                                                       D_MAX, L_C))
        assert alpha_p == pytest.approx(a, abs=1e-9)
        if sign == 0:
            assert abs(h_p) < 1e-9
        else:
            assert np.sign(h_p) == sign


def test_the_offset_smoothing_option_moves_h_p_by_its_stated_amount():
    """planing.offset_smoothing = eps: the offset is sqrt(b^2 + eps^2) and cos(alpha_p) is
    -b1 . t: at the critical angle (b = 4 sin a, h_p = 0 unsmoothed) h_p is exactly
    (sqrt(b^2 + eps^2) - b) cos a, and alpha_p is the spec's."""
    a_c = planing.critical_contact_angle(4.0, R_HULL, D_MAX, L_C)
    r_pi, r_pn = ca.DM([-2.0, 0, 0]), ca.DM([2.0, 0, 0])
    t = ca.DM([-math.cos(a_c), 0.0, -math.sin(a_c)])
    b = 4 * math.sin(a_c)
    for eps in (1e-6, 1e-4):
        alpha_p, h_p, _ = (float(x) for x in planing.contact_geometry(
            r_pi, r_pn, t, R_HULL, D_MAX, L_C, offset_smoothing=eps))
        assert alpha_p == pytest.approx(a_c, abs=1e-12)
        assert h_p == pytest.approx((math.hypot(b, eps) - b) * math.cos(a_c), abs=1e-12)


def test_the_offset_smoothing_removes_the_cone_where_the_transom_is_centred():
    """Body aligned with its cavity, transom on the axis (xi = 4): the transom's offset per
    axis is lateral + 4 tilt (4 m behind the cavitator), a cone at zero. Smoothed over eps it
    is sqrt(offset^2 + eps^2): h_p = R - (r_c(4) - eps) and the Hessian in (lateral, tilt) of
    each axis is (1 / eps) [[1, 4], [4, 16]] (r_c(xi) and cos(alpha_p) add terms of order 1).
    The spec's form, unsmoothed but for its 1e-7 m floor, has ~1e7 /m there: the curvature
    that stalled the delayed 10 deg intercept (docs/cavity-physics.md 3.1)."""
    lateral, tilt = ca.SX.sym("lateral", 2), ca.SX.sym("tilt", 2)
    z = ca.vertcat(lateral, tilt)
    r_pn = ca.vertcat(2.0, lateral)
    t = ca.vertcat(-1.0, tilt) / ca.sqrt(1 + ca.sumsqr(tilt))

    def value_and_hessian(eps):
        _, h_p, _ = planing.contact_geometry(ca.DM([-2.0, 0, 0]), r_pn, t, R_HULL, D_MAX, L_C,
                                             offset_smoothing=eps)
        fn = ca.Function("h", [z], [h_p, ca.hessian(h_p, z)[0]])
        return (np.array(v.full()) for v in fn(np.zeros(4)))

    for eps in (1e-6, 1e-4):
        value, h = value_and_hessian(eps)
        assert value.item() == pytest.approx(R_HULL - (r_c_hand(4.0) - eps), abs=1e-12)
        cone = np.zeros((4, 4))
        for k in (0, 1):
            cone[np.ix_([k, k + 2], [k, k + 2])] = np.array([[1.0, 4.0], [4.0, 16.0]]) / eps
        np.testing.assert_allclose(h, cone, rtol=0, atol=1.0)
    value, h = value_and_hessian(None)
    assert value.item() == pytest.approx(R_HULL - (r_c_hand(4.0) - 1e-7), abs=1e-12)
    assert h[0, 0] > 1e6  # 1 / 1e-7, halved here by fmax's derivative at its kink (0.5)


def test_model_critical_angle(model):
    assert model.alpha_p_critical == pytest.approx(
        planing.critical_contact_angle(4.0, R_HULL, D_MAX, L_C), abs=1e-12)
    assert model.geometry.cavitator_to_transom == 4.0


@pytest.mark.parametrize("v", [(85.0, 0.0, 0.0),
                               (85.0, 0.0, 85.0 * math.tan(math.radians(1.0))),
                               (85.0, -85.0 * math.tan(math.radians(1.2)), 0.0)])
def test_planing_zero_without_contact(model, v):
    # alpha_p <= 1.2 deg < 1.714 deg: the transom clears the wall by far more than the 1 mm
    # activation width, so force and moment are exactly zero (spec 6).
    (force, moment, alpha_p, h_p), _ = call_planing(model, v)
    assert h_p < -model.planing.activation_width
    assert np.all(force == 0.0) and np.all(moment == 0.0)
    ev = model.evaluate(state(v=v), np.zeros(model.n_controls))
    assert np.all(row(model, ev, "forces", "planing") == 0.0)
    assert np.all(row(model, ev, "moments", "planing") == 0.0)


@pytest.mark.parametrize("case", ["incidence", "sideslip"])
def test_planing_force_with_contact(model, case):
    """3 deg > 1.714 deg between body and cavity axis: the transom pierces the wall.

    incidence, v = 85 (cos 3, 0, sin 3): t = -v/|v| goes aft and down, the transom pokes out
    of the upper wall; the force must push it down (towards the cavity axis) and pitch the nose
    up, i.e. a negative moment about b2 (positive theta is nose down): r_PI x s = (-2, 0, 0) x
    (0, 0, -F) = (0, -2F, 0) dominates m_p (ratio ~ u h / (4 w) = h / (4 tan 3 deg) << 1).
    sideslip, v = 85 (cos 3, sin 3, 0): transom pokes out at +b2, force along -b2, moment about
    b3 (-2, 0, 0) x (0, -F, 0) = (0, 0, 2F) > 0.
    """
    a = math.radians(3.0)
    if case == "incidence":
        v, lateral, axis = (85 * math.cos(a), 0.0, 85 * math.sin(a)), 2, 1
    else:
        v, lateral, axis = (85 * math.cos(a), 85 * math.sin(a), 0.0), 1, 2
    (force, moment, alpha_p, h_p), t = call_planing(model, v)
    assert alpha_p == pytest.approx(a, abs=1e-9)
    assert h_p > 0.0
    assert np.linalg.norm(force) > 10.0
    # push the transom back towards the cavity axis: d = -(I - t t^T) r_CI
    r_ci = np.array([-4.0, 0.0, 0.0])
    d = -(r_ci - t * (t @ r_ci))
    assert force @ d > 0
    assert force[lateral] < 0  # down (incidence) / towards -b2 (sideslip)
    assert force[0] < 0  # the viscous part is a drag along -b1
    expected_sign = -1 if case == "incidence" else 1
    assert np.sign(moment[axis]) == expected_sign
    # the same through the full model
    ev = model.evaluate(state(v=v), np.zeros(model.n_controls))
    np.testing.assert_allclose(row(model, ev, "forces", "planing"), force, rtol=1e-12)
    assert float(ev["alpha_p"]) == pytest.approx(a, abs=1e-9)
    assert float(ev["h_p"]) == pytest.approx(h_p, rel=1e-12)


# ================================================================== rotation (spec 1-2)
def random_quaternions(n=20, seed=1):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_rotation_matrix_orthonormal():
    for q in random_quaternions():
        rot = num(rotation_matrix(ca.DM(q)))
        np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(rot) == pytest.approx(1.0, abs=1e-14)


def test_rotation_matrix_is_321_sequence():
    # R = Rz(psi) Ry(theta) Rx(phi), standard right-handed elementary rotations (e3 up)
    psi, th, ph = 0.7, -0.3, 1.1
    rz = np.array([[math.cos(psi), -math.sin(psi), 0], [math.sin(psi), math.cos(psi), 0],
                   [0, 0, 1]])
    ry = np.array([[math.cos(th), 0, math.sin(th)], [0, 1, 0],
                   [-math.sin(th), 0, math.cos(th)]])
    rx = np.array([[1, 0, 0], [0, math.cos(ph), -math.sin(ph)],
                   [0, math.sin(ph), math.cos(ph)]])
    rot = num(rotation_matrix(quaternion_from_euler_321(psi, th, ph)))
    np.testing.assert_allclose(rot, rz @ ry @ rx, atol=1e-14)


def test_numpy_rotation_rows_are_the_321_sequence_of_scaled_quaternions():
    """model.rotation.rotation_matrices (stored plans, numpy) against the elementary
    rotations, for quaternions of any length (it normalizes them)."""
    angles = [(0.7, -0.3, 1.1), (-2.0, 0.4, -0.2), (0.0, 0.0, 0.0)]
    quats, expected = [], []
    for scale, (psi, th, ph) in zip((1.0, 3.0, 0.5), angles):
        quats.append(scale * num(quaternion_from_euler_321(psi, th, ph)).ravel())
        cz, sz, cy, sy, cx, sx = (math.cos(psi), math.sin(psi), math.cos(th), math.sin(th),
                                  math.cos(ph), math.sin(ph))
        expected.append(np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
                        @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
                        @ np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]]))
    np.testing.assert_allclose(rotation_matrices(np.array(quats)), np.array(expected),
                               atol=1e-14)
    unit = np.array(quats) / np.linalg.norm(quats, axis=1, keepdims=True)
    v = np.array([85.0, -2.0, 3.5])  # the vector formula of the first guesses
    np.testing.assert_allclose(rotate(unit, v), np.array(expected) @ v, atol=1e-12)


def test_quaternion_rate_preserves_norm_and_matches_rotation():
    rng = np.random.default_rng(2)
    for q in random_quaternions(10, seed=3):
        omega = rng.normal(size=3)
        qdot = num(quaternion_rate(ca.DM(q), ca.DM(omega)))
        assert abs(q @ qdot) < 1e-15  # d|q|^2/dt = 2 q . q' = 0
        # R' = R [omega x] for body-frame omega: check against a central difference of R(q(t))
        h = 1e-6
        r_plus = num(rotation_matrix(ca.DM(q + h * qdot)))
        r_minus = num(rotation_matrix(ca.DM(q - h * qdot)))
        rot = num(rotation_matrix(ca.DM(q)))
        skew = np.array([[0, -omega[2], omega[1]], [omega[2], 0, -omega[0]],
                         [-omega[1], omega[0], 0]])
        np.testing.assert_allclose((r_plus - r_minus) / (2 * h), rot @ skew, atol=1e-8)


@pytest.mark.parametrize("angles", [(0.0, 0.0, 0.0), (0.3, -0.2, 0.1), (-2.5, 1.2, 3.0),
                                    (3.0, -1.4, -2.9), (1.0, 0.5, -1.0)])
def test_euler_321_inverts_quaternion_from_euler(angles):
    q = quaternion_from_euler_321(*angles)
    assert float(ca.norm_2(q)) == pytest.approx(1.0, abs=1e-15)
    got = [float(a) for a in euler_321(q)]
    np.testing.assert_allclose(got, angles, atol=1e-12)


def test_euler_321_pitch_sign():
    # positive theta = nose down (b1 has a negative e3 component)
    q = quaternion_from_euler_321(0.0, 0.2, 0.0)
    b1 = num(rotation_matrix(q))[:, 0]
    assert b1[2] == pytest.approx(-math.sin(0.2), abs=1e-15)


# ================================================================== smooth switches
WIDTH = 0.1


def ramp_functions(width=WIDTH):
    x = ca.SX.sym("x")
    r = smooth.smooth_ramp(x, width)
    dr = ca.jacobian(r, x)
    d2r = ca.jacobian(dr, x)
    return (ca.Function("r", [x], [r]), ca.Function("dr", [x], [dr]),
            ca.Function("d2r", [x], [d2r]))


def test_smooth_ramp_values():
    r, _, _ = ramp_functions()
    for x in (-1.0, -0.2, -WIDTH, -0.1000001):
        assert float(r(x)) == 0.0  # exactly zero at and below -width
    for x in (WIDTH, 0.1000001, 0.25, 3.0):
        assert float(r(x)) == x  # exactly the identity at and above width
    # centre: (0 + w)^3 (3w - 0) / (16 w^3) = 3 w / 16 = 0.01875
    assert float(r(0.0)) == pytest.approx(3 * WIDTH / 16, rel=1e-14)
    # C0 at the joins: inner(-w) = 0, inner(w) = (2w)^3 (2w) / (16 w^3) = w
    eps = 1e-9
    assert abs(float(r(-WIDTH + eps))) < 1e-12
    assert float(r(WIDTH - eps)) == pytest.approx(WIDTH, abs=1e-8)


def test_smooth_ramp_c2_at_joins():
    """First and second derivative continuous at x = -w and x = +w (checked one ulp-ish apart).

    inner' = [3 (x+w)^2 (3w-x) - (x+w)^3] / (16 w^3): 0 at -w, (24 - 8) w^3 / 16 w^3 = 1 at +w.
    inner'' = [6 (x+w)(3w-x) - 6 (x+w)^2] / (16 w^3): 0 at -w, (24 - 24) w^2 / ... = 0 at +w.
    """
    _, dr, d2r = ramp_functions()
    eps = 1e-7
    for x0, slope in ((-WIDTH, 0.0), (WIDTH, 1.0)):
        left, right = x0 - eps, x0 + eps
        assert float(dr(left)) == pytest.approx(slope, abs=1e-6)
        assert float(dr(right)) == pytest.approx(slope, abs=1e-6)
        assert abs(float(d2r(left))) < 1e-4
        assert abs(float(d2r(right))) < 1e-4
    # inside the band the curvature is positive (convex, like max(x, 0)): inner''(0) =
    # [6 w 3w - 6 w^2] / (16 w^3) = 12 w^2 / 16 w^3 = 0.75 / w = 7.5
    assert float(d2r(0.0)) == pytest.approx(0.75 / WIDTH, rel=1e-12)


def test_smooth_clamp():
    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [smooth.smooth_clamp(x, 0.0, 1.0, 0.01)])
    for v in (-0.5, -0.01, 0.0 - 0.02):
        assert float(f(v)) == 0.0
    for v in (0.01, 0.3, 0.99):
        assert float(f(v)) == pytest.approx(v, abs=1e-15)
    for v in (1.01, 1.5):
        assert float(f(v)) == 1.0


def test_safe_norm():
    assert float(smooth.safe_norm(ca.DM([3.0, 4.0, 0.0]))) == pytest.approx(5.0, rel=1e-15)
    x = ca.SX.sym("x", 3)
    grad = ca.Function("g", [x], [ca.gradient(smooth.safe_norm(x), x)])
    assert np.all(np.isfinite(num(grad(ca.DM.zeros(3)))))


def test_numpy_bicubic_spline_matches_fitpack():
    """The fin table's own not-a-knot bicubic interpolant (numpy only) against scipy's
    RectBivariateSpline (FITPACK) on a random table: same knots, coefficients and values."""
    from scipy.interpolate import RectBivariateSpline

    from supercav_cli.model.fins import TableFinCoefficients, interpolating_bicubic

    rng = np.random.default_rng(1)
    a, d = np.sort(rng.uniform(-0.5, 0.5, 9)), np.sort(rng.uniform(0, 1, 6))
    values = rng.normal(size=(9, 6))
    ref = RectBivariateSpline(a, d, values, kx=3, ky=3, s=0)
    tx, ty, c = interpolating_bicubic(a, d, values)
    assert np.array_equal(tx, ref.tck[0]) and np.array_equal(ty, ref.tck[1])
    assert np.allclose(c.ravel(), ref.tck[2], atol=1e-11)
    table = TableFinCoefficients(a, d, 0 * values, 0 * values, values)
    pa, pd = rng.uniform(a[0], a[-1], 40), rng.uniform(d[0], d[-1], 40)
    ours = [float(table(x, y)[2]) for x, y in zip(pa, pd)]
    assert np.allclose(ours, ref.ev(pa, pd), atol=1e-11)


def test_fin_table_on_sx_is_the_expression_built_directly():
    """On SX the table's coefficients come from its expression built once and inlined: the
    same numbers (value and derivatives) as building the expression on the arguments."""
    rng = np.random.default_rng(2)
    a, d = np.linspace(-0.4, 0.4, 9), np.linspace(0.0, 1.0, 5)
    table = fins.TableFinCoefficients(a, d, rng.normal(size=(9, 5)), 0 * rng.normal(size=(9, 5)),
                                      rng.normal(size=(9, 5)))
    x = ca.SX.sym("x", 2)
    alpha, dbar = ca.sin(x[0]) * 0.5, x[1] ** 2  # expressions, not the symbols
    fast = ca.vertcat(*table(alpha, dbar))
    direct = ca.vertcat(*table._expression(alpha, dbar))
    f = ca.Function("f", [x], [fast, ca.jacobian(fast, x)])
    g = ca.Function("g", [x], [direct, ca.jacobian(direct, x)])
    for point in rng.uniform(-1, 1, (20, 2)):
        for got, want in zip(f(point), g(point)):
            assert np.array_equal(np.array(got), np.array(want))
    assert table._function is not None  # built once, on the first SX call


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_euler_angles_stay_finite_at_the_vertical(sign):
    # nose straight down/up: sin(theta) = 2 (q0 q2 - q3 q1) = +-1; a quaternion whose norm
    # has drifted by 1e-9 (as an integrated one does) puts it just beyond, which asin must not see
    c = math.sqrt(0.5) * (1 + 1e-9)
    psi, theta, phi = (float(a) for a in euler_321(ca.DM([c, 0.0, sign * c, 0.0])))
    assert theta == sign * math.pi / 2 and math.isfinite(psi) and math.isfinite(phi)


def test_flat_plate_table_is_the_shipped_table():
    """configs/fin_table.yaml is what scripts/make_fin_table.py writes: the flat-plate formula
    with the generator parameters stored in the file, checked here against the formula too."""
    import yaml

    from supercav_cli.config.loader import package_config

    doc = yaml.safe_load(package_config("fin_table.yaml").read_text())
    gen = doc["generator"]
    assert gen == {"slope_small": round(math.pi, 6), "slope_large": round(math.pi / 2, 6),
                   "break_deg": 3.0, "axial": 0.0099}
    tab = fins.flat_plate_table(doc["alpha_deg"], doc["immersion"], math.pi, math.pi / 2, 3.0,
                                0.0099)
    for key in ("axial", "side", "normal"):
        np.testing.assert_allclose(tab[key], doc[key], rtol=0, atol=1e-12, err_msg=key)
        assert tab[key].shape == (len(doc["alpha_deg"]), len(doc["immersion"]))
    # by hand at a = 10 deg, dbar = 0.5: 0.5 (pi/2 a + pi/2 a_b tanh(a / a_b))
    a, ab = math.radians(10.0), math.radians(3.0)
    one = fins.flat_plate_table([10.0], [0.5], math.pi, math.pi / 2, 3.0, 0.0099)
    assert one["normal"][0, 0] == pytest.approx(0.5 * (math.pi / 2 * a + math.pi / 2 * ab
                                                       * math.tanh(a / ab)), rel=1e-14)
    assert (one["axial"][0, 0], one["side"][0, 0]) == (0.5 * 0.0099, 0.0)


def test_control_units():
    from supercav_cli.model.states import control_unit

    assert [control_unit(n) for n in ("thrust", "cavitator", "elevator", "rudder_2")] == \
        ["N", "rad", "rad", "rad"]


def test_trajectory_outputs_are_the_pointwise_breakdown(model):
    """Forces, moments and outputs along a trajectory against the model's breakdown at each
    point and the Euler angles, depth and |q| computed here."""
    from supercav_cli.model.vehicle import trajectory_outputs

    rng = np.random.default_rng(5)
    n = 3
    euler = [(0.2, -0.1, 0.3), (0.25, -0.05, 0.1), (0.3, 0.02, -0.2)]
    states = np.zeros((n, 13))
    for i, e in enumerate(euler):
        states[i, 0:3] = [85.0 + i, 0.5 * i, -1.0 + i]
        states[i, 3:6] = rng.normal(0, 0.2, 3)
        states[i, 6:9] = [10.0 * i, -2.0 * i, -3.0 - i]
        scale = 1.0 if i < 2 else 1 + 2e-4  # the last one drifted off |q| = 1
        states[i, 9:13] = np.array(quaternion_from_euler_321(*e).full()).ravel() * scale
    controls = np.array([[17000.0, 0.01, 0.02, -0.01, 0.005]] * n) + rng.normal(0, 1e-3, (n, 5))
    out = trajectory_outputs(model, states, controls)
    for i in range(n):
        ev = model.evaluate(states[i], controls[i])
        for k, name in enumerate(model.component_names):
            np.testing.assert_allclose(out["forces"][name][i], ev["forces"][k], rtol=1e-12,
                                       atol=1e-9)
            np.testing.assert_allclose(out["moments"][name][i], ev["moments"][k], rtol=1e-12,
                                       atol=1e-9)
        o = out["outputs"]
        assert o["depth"][i] == 3.0 + i
        if i < 2:
            assert (o["psi"][i], o["theta"][i], o["phi"][i]) == pytest.approx(euler[i],
                                                                               abs=1e-9)
        assert o["quaternion_norm"][i] == pytest.approx(1.0 if i < 2 else 1 + 2e-4, rel=1e-12)
        assert o["alpha_p"][i] == pytest.approx(float(ev["alpha_p"]), rel=1e-12)
        assert o["h_p"][i] == pytest.approx(float(ev["h_p"]), rel=1e-12)
        assert o["alpha_p_critical"][i] == model.alpha_p_critical
        for k, fin in enumerate(model.fins):
            assert o[f"immersion_{fin.name}"][i] == pytest.approx(float(ev["immersion"][k]),
                                                                  rel=1e-12)


@pytest.mark.parametrize("roll_deg", [0.0, 90.0, 180.0, 270.0, 30.0])
@pytest.mark.parametrize("delta", [0.0, 0.1, -0.05])
def test_fin_triad_is_the_span_axis_and_a_turn_about_it(roll_deg, delta):
    """f2 = (0, cos roll, sin roll) (the span, whatever the deflection); undeflected
    f1 = b1, f3 = b1 x f2; a deflection turns f1 and f3 about +f2 by delta (right hand)."""
    roll = math.radians(roll_deg)
    f1, f2, f3 = (num(f) for f in fins.fin_axes(roll, delta))
    span = np.array([0.0, math.cos(roll), math.sin(roll)])
    b1 = np.array([1.0, 0.0, 0.0])
    f3u = np.cross(b1, span)
    np.testing.assert_allclose(f2, span, atol=1e-15)
    np.testing.assert_allclose(f1, math.cos(delta) * b1 - math.sin(delta) * f3u, atol=1e-15)
    np.testing.assert_allclose(f3, math.sin(delta) * b1 + math.cos(delta) * f3u, atol=1e-15)
    np.testing.assert_allclose(np.cross(f1, f2), f3, atol=1e-15)  # right-handed


def test_fin_force_with_a_side_coefficient():
    """force = q S (-C_axial f1 + C_side f2 - C_normal f3), here with a side coefficient (the
    shipped table has none) on fin_2 (span along b3), deflected by 0.05 rad."""
    fin = fins.FinGeometry("fin_2", math.pi / 2, np.array([-1.5, 0.0, 0.1]), 0.25, {})

    def coefficients(alpha, dbar):
        return 0.01 * dbar, 0.2 * dbar, 0.3 * dbar

    v = np.array([85.0, 2.0, -1.0])
    force, _, alpha = fins.fin_force(fin, 0.05, ca.DM(v), ca.DM.zeros(3), 0.6, RHO,
                                     coefficients)
    f1, f2, f3 = (num(f) for f in fins.fin_axes(math.pi / 2, 0.05))
    q = 0.5 * RHO * (v @ v)
    expected = q * 0.25**2 * (-0.006 * f1 + 0.12 * f2 - 0.18 * f3)
    np.testing.assert_allclose(num(force), expected, rtol=1e-12)
    assert float(alpha) == pytest.approx(math.atan2(v @ f3, v @ f1), rel=1e-12)


def test_planing_force_against_the_spec_formulas():
    """Hassan / Logvinovich planing at the transom (spec section 6), written here in numpy, at
    a contact well beyond the smoothing band (h = h_p): s_p along i3, m_p along i2, the viscous
    drag along -i1 with this project's wetted length and area, and the moment about the CG."""
    from supercav_cli.model import planing

    a = math.radians(3.0)
    t = -np.array([math.cos(a), 0.0, math.sin(a)])  # cavity axis, towards the tail
    r_pn, r_pi = np.array([2.0, 0.0, 0.0]), np.array([-2.0, 0.0, 0.0])
    v, w = np.array([85.0, 0.5, 4.45]), np.array([0.1, 0.3, -0.2])
    R, rho, nu, width, l_max = 0.1, RHO, 1.0e-6, 1e-3, 1.0
    force, moment, alpha_p, h_p = planing.planing_force(
        ca.DM(v), ca.DM(w), ca.DM(t), ca.DM(r_pi), ca.DM(r_pn), R, D_MAX, L_C, rho, nu, width,
        l_max, viscous=True)
    r_ci = r_pi - r_pn
    xi = r_ci @ t
    r_c = D_MAX / 2 * (1 - (2 * xi / L_C - 1) ** 2) ** (1 / 2.4)
    b = math.sqrt(r_ci @ r_ci - xi**2)
    b1 = np.array([1.0, 0.0, 0.0])
    alpha = math.acos(-b1 @ t)
    h = R - (r_c - b) * math.cos(alpha)
    assert float(alpha_p) == pytest.approx(alpha, rel=1e-12) and h > 10 * width
    assert float(h_p) == pytest.approx(h, rel=1e-9)
    delta = r_c - R
    i2 = np.cross(b1, t) / np.linalg.norm(np.cross(b1, t))
    i3 = np.cross(b1, i2)
    v_i = v + np.cross(w, r_pi)
    u_i, w_i = v_i @ b1, v_i @ i3
    k = rho * math.pi * r_c**2 * (R + h) / (R + 2 * h)
    s_p = -k * u_i * w_i * (1 - (delta / (delta + h)) ** 2) * i3
    m_p = k * u_i**2 * h**2 / (delta + h) * i2
    l_p = h / math.sqrt(math.sin(alpha) ** 2 + (h / l_max) ** 2)
    area = l_p * math.sqrt(2 * R * h)
    c_dp = 0.031 / (abs(u_i) * (l_p + 1e-3) / nu) ** (1 / 7)
    drag = -0.5 * rho * u_i**2 * c_dp * area * b1
    m_drag = -0.5 * rho * u_i**2 * c_dp * area * l_p / 3 * i2
    np.testing.assert_allclose(num(force), s_p + drag, rtol=1e-9)
    np.testing.assert_allclose(num(moment), m_p + m_drag + np.cross(r_pi, s_p + drag),
                               rtol=1e-9)
    # without the viscous part: the pressure force alone
    f_inviscid, _, _, _ = planing.planing_force(
        ca.DM(v), ca.DM(w), ca.DM(t), ca.DM(r_pi), ca.DM(r_pn), R, D_MAX, L_C, rho, nu, width,
        l_max, viscous=False)
    np.testing.assert_allclose(num(f_inviscid), s_p, rtol=1e-9)
    default, _, _, _ = planing.planing_force(
        ca.DM(v), ca.DM(w), ca.DM(t), ca.DM(r_pi), ca.DM(r_pn), R, D_MAX, L_C, rho, nu, width,
        l_max)
    np.testing.assert_allclose(num(default), num(force), rtol=1e-15)  # viscous by default


def test_a_body_too_wide_for_its_cavity_touches_at_zero_angle():
    from supercav_cli.model import planing

    assert planing.critical_contact_angle(4.0, 1.0, D_MAX, L_C) == 0.0  # R = 1 m > r_c
    crit = planing.critical_contact_angle(4.0, 0.1, D_MAX, L_C)
    assert 0.0 < crit < math.pi / 8


def test_smooth_switches_by_hand():
    from supercav_cli.model.smooth import safe_norm, smooth_clamp, smooth_ramp

    w = 0.01
    assert float(smooth_ramp(-w, w)) == 0.0 and float(smooth_ramp(w, w)) == w
    assert float(smooth_ramp(0.0, w)) == pytest.approx(w**3 * 3 * w / (16 * w**3))  # 3w/16
    # a clamp to [0.2, 1.0]: the identity well inside, the bounds well outside
    assert float(smooth_clamp(0.5, 0.2, 1.0, w)) == pytest.approx(0.5, abs=1e-15)
    assert float(smooth_clamp(-3.0, 0.2, 1.0, w)) == pytest.approx(0.2, abs=1e-15)
    assert float(smooth_clamp(3.0, 0.2, 1.0, w)) == pytest.approx(1.0, abs=1e-15)
    assert float(safe_norm(ca.DM.zeros(3))) == pytest.approx(1e-12, rel=1e-9)
    assert float(safe_norm(ca.DM([3.0, 4.0, 0.0]))) == pytest.approx(5.0, rel=1e-15)
