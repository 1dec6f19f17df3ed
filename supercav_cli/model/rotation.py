"""Quaternion kinematics (spec section 1-2, paper eq. 6-9).

Convention: q4 = (q0, q1, q2, q3), scalar first, Hamilton product; R(q4) maps body components
to inertial components. The inertial triad has e3 pointing up.
"""

import casadi as ca
import numpy as np


def skew(a):
    """Matrix of the cross product: skew(a) @ b == a x b."""
    return ca.vertcat(
        ca.horzcat(0, -a[2], a[1]),
        ca.horzcat(a[2], 0, -a[0]),
        ca.horzcat(-a[1], a[0], 0),
    )


def rotation_matrix(q4):
    """Body-to-inertial rotation R(q4) for a unit quaternion."""
    q0, q = q4[0], q4[1:4]
    return (q0**2 - ca.dot(q, q)) * ca.DM.eye(3) + 2 * (q @ q.T) + 2 * q0 * skew(q)


def quaternion_rate(q4, omega):
    """q4' = E(q4) omega with E = 1/2 [[-q^T], [q0 I + q x]] (omega in body components)."""
    q0, q = q4[0], q4[1:4]
    return 0.5 * ca.vertcat(-ca.dot(q, omega), q0 * omega + ca.cross(q, omega))


def quaternion_from_euler_321(psi, theta, phi):
    """Quaternion of the 3-2-1 sequence: yaw psi about e3, pitch theta, roll phi (rad)."""
    cy, sy = ca.cos(psi / 2), ca.sin(psi / 2)
    cp, sp = ca.cos(theta / 2), ca.sin(theta / 2)
    cr, sr = ca.cos(phi / 2), ca.sin(phi / 2)
    return ca.vertcat(
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
    )


def euler_321(q4):
    """(psi, theta, phi) of the 3-2-1 sequence from a unit quaternion.

    With e3 up, a positive theta turns the nose *down* (rotation about b2 = e3 x e1), and a
    positive psi turns the nose counter-clockwise seen from above.
    """
    q0, q1, q2, q3 = q4[0], q4[1], q4[2], q4[3]
    psi = ca.atan2(2 * (q0 * q3 + q1 * q2), 1 - 2 * (q2**2 + q3**2))
    sin_theta = 2 * (q0 * q2 - q3 * q1)
    theta = ca.asin(ca.fmin(ca.fmax(sin_theta, -1), 1))
    phi = ca.atan2(2 * (q0 * q1 + q2 * q3), 1 - 2 * (q1**2 + q2**2))
    return psi, theta, phi


def rotation_matrices(q4):
    """The numpy twin of rotation_matrix for rows of quaternions (N, 4), normalized here:
    R (N, 3, 3), body to inertial (what numeric post-processing of stored plans reads)."""
    q = np.asarray(q4, float) / np.linalg.norm(q4, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def rotate(q4, v):
    """R(q) v for rows of unit quaternions (N, 4) and one body vector v, numpy:
    v + 2 q0 (w x v) + 2 w x (w x v) with w the vector part (no normalization: first guesses
    are built from it, and a change in the last bits moves IPOPT's path)."""
    q0, w = q4[:, :1], q4[:, 1:]
    wv = np.cross(w, v)
    return v + 2 * q0 * wv + 2 * np.cross(w, wv)
