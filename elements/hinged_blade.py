"""A rigid blade on two hinges and a driven pitch bearing, in hinge coordinates.

The exact equations of motion of a hinged rigid blade (docs/theory/hinged_blade.md): the
blade is one rigid body, tied to a hub that turns about +z at the constant speed Omega by a
chain of three revolute joints, two free hinges (coordinates q_1, q_2: flap then lag, or lag
then flap) and the pitch bearing, whose angle theta(t) is prescribed. Reference data (t = 0,
hub azimuth 0): the joint points p_1, p_2, p_3 and axes a_1, a_2, a_3, each axis fixed to the
body inboard of its joint, and the body's 6x6 mass matrix about p_3
(:mod:`elements.body` convention: [[m I, -m eta~], [m eta~, J]]).

Kinematics (HB-1)-(HB-4), with R_z the hub turn Omega t and R_k = rot(a_k, q_k):

    R = R_z R_1 R_2 R_3,   A_1 = R_z a_1,  A_2 = R_z R_1 a_2,  A_3 = R_z R_1 R_2 a_3,
    P_1 = R_z p_1,  P_2 = P_1 + R_z R_1 (p_2 - p_1),  O = P_2 + R_z R_1 R_2 (p_3 - p_2),
    omega = Omega z + qdot_1 A_1 + qdot_2 A_2 + thetadot A_3,
    v_O = Omega z x P_1 + omega_1 x (P_2 - P_1) + omega_2 x (O - P_2),

omega_k the angular velocity of the body outboard of joint k. The accelerations are linear
in qddot: a_O = J_v qddot + a_O^0 and alpha = J_w qddot + alpha^0, J_v = [A_1 x (O - P_1),
A_2 x (O - P_2)], J_w = [A_1, A_2], the bias terms a_O^0, alpha^0 built joint by joint
(HB-3). Newton-Euler about O with eta = R eta_0 and J_O = R J_0 R^T (HB-5),

    F_in = m (a_O + alpha x eta + omega x (omega x eta)),
    M_in = J_O alpha + omega x J_O omega + m eta x a_O,

projected on the hinge motions (Kane's equations, the virtual power of qdot_k) give the
2 x 2 system (HB-6)

    M qddot = J_v^T (F - F_in^0) + J_w^T (M - M_in^0) - K q - C qdot - Q_d(qdot),

F, M the applied load about O, F_in^0, M_in^0 the inertial load at qddot = 0. The load the
blade puts on the hub is F - F_in and (M + O x F) - (M_in + O x F_in) about the hub centre
(HB-7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from elements.rotation import skew


@dataclass(frozen=True)
class HingedBlade:
    """One blade's chain and mass (module text): ``points`` and ``axes`` (3, 3), rows hinge 1,
    hinge 2, pitch bearing, in the reference configuration (m; unit vectors); ``mass`` the
    6x6 mass matrix about the pitch point; ``spring`` (N m/rad) and ``damping``
    (N m s/rad) of the two hinges."""

    points: np.ndarray
    axes: np.ndarray
    mass: np.ndarray
    spring: np.ndarray
    damping: np.ndarray

    def __post_init__(self):
        for name, shape in (("points", (3, 3)), ("axes", (3, 3)), ("mass", (6, 6))):
            value = np.ascontiguousarray(getattr(self, name), dtype=float)
            if value.shape != shape or not np.all(np.isfinite(value)):
                raise ValueError(f"HingedBlade.{name} must be a finite {shape} array")
            object.__setattr__(self, name, value)
        if not np.allclose(np.linalg.norm(self.axes, axis=1), 1.0, atol=1e-12):
            raise ValueError("HingedBlade.axes must be unit vectors")
        if not self.mass[0, 0] > 0.0:
            raise ValueError("HingedBlade.mass must have a positive mass")
        for name in ("spring", "damping"):
            value = np.ascontiguousarray(getattr(self, name), dtype=float)
            if value.shape != (2,) or not np.all(np.isfinite(value)) or np.any(value < 0.0):
                raise ValueError(f"HingedBlade.{name} must be two finite numbers >= 0")
            object.__setattr__(self, name, value)


def body_mass(
    positions: np.ndarray,
    frames: np.ndarray,
    section_mass: np.ndarray,
    weights: np.ndarray,
    about: np.ndarray,
) -> np.ndarray:
    """6x6 mass matrix about the point ``about`` (reference axes) of a rigid blade given at
    quadrature points: positions (n, 3), section frames (n, 3, 3) whose columns are e1 e2 e3,
    section mass matrices (n, 6, 6) in the section frame about the reference line, and
    weights (n,) (m). A section's velocity [v; omega] is A [v_p; omega] with A = [[I, -d~],
    [0, I]], d its offset from ``about``: M_p = sum_s w_s A^T T M_s T^T A, T = diag(E, E)
    (docs/theory/hinged_blade.md (HB-8))."""
    out = np.zeros((6, 6))
    for x, e, m_s, w in zip(positions, frames, section_mass, weights, strict=True):
        t = np.zeros((6, 6))
        t[:3, :3] = t[3:, 3:] = e
        a = np.eye(6)
        a[:3, 3:] = -skew(np.asarray(x, float) - about)
        out += w * a.T @ (t @ m_s @ t.T) @ a
    return 0.5 * (out + out.T)


@njit(cache=True)
def rotation_about(axis, angle, out):  # pragma: no cover (numba)
    """out = rot(axis, angle) (Rodrigues; ``axis`` a unit vector)."""
    c, s = math.cos(angle), math.sin(angle)
    x, y, z = axis[0], axis[1], axis[2]
    k = 1.0 - c
    out[0, 0], out[0, 1], out[0, 2] = c + x * x * k, x * y * k - z * s, x * z * k + y * s
    out[1, 0], out[1, 1], out[1, 2] = y * x * k + z * s, c + y * y * k, y * z * k - x * s
    out[2, 0], out[2, 1], out[2, 2] = z * x * k - y * s, z * y * k + x * s, c + z * z * k


@njit(cache=True)
def cross_into(a, b, out):  # pragma: no cover (numba)
    """out = a x b (3-vectors)."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True)
def matvec_into(a, x, out):  # pragma: no cover (numba)
    """out = a x for a 3x3 matrix (loops: BLAS calls cost more than 3x3 products)."""
    for i in range(3):
        out[i] = a[i, 0] * x[0] + a[i, 1] * x[1] + a[i, 2] * x[2]


@njit(cache=True)
def matmul_into(a, b, out):  # pragma: no cover (numba)
    """out = a b for 3x3 matrices."""
    for i in range(3):
        for j in range(3):
            out[i, j] = a[i, 0] * b[0, j] + a[i, 1] * b[1, j] + a[i, 2] * b[2, j]


@njit(cache=True)
def chain_kinematics(hub_angle, speed, q, qd, pitch, points, axes):  # pragma: no cover
    """(HB-1)-(HB-4) of one blade at hub azimuth ``hub_angle`` with hinge angles ``q``, rates
    ``qd`` and ``pitch`` = (theta, thetadot, thetaddot): (rot (3, 3) the body rotation,
    origin the pitch point O, omega, v_O, the qddot Jacobians jv, jw (3, 2), the bias
    accelerations a0, alpha0 at qddot = 0)."""
    rot, origin, omega, v_o = np.empty((3, 3)), np.empty(3), np.empty(3), np.empty(3)
    jv, jw, a0, alpha0 = np.empty((3, 2)), np.empty((3, 2)), np.empty(3), np.empty(3)
    hub, r, c1, c2 = np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3)), np.empty((3, 3))
    z = np.zeros(3)
    z[2] = 1.0
    rotation_about(z, hub_angle, hub)
    rotation_about(axes[0], q[0], r)
    matmul_into(hub, r, c1)
    rotation_about(axes[1], q[1], r)
    matmul_into(c1, r, c2)
    rotation_about(axes[2], pitch[0], r)
    matmul_into(c2, r, rot)
    a1, a2, a3 = np.empty(3), np.empty(3), np.empty(3)
    matvec_into(hub, axes[0], a1)
    matvec_into(c1, axes[1], a2)
    matvec_into(c2, axes[2], a3)
    p1, d12, d2o, t = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    matvec_into(hub, points[0], p1)
    for i in range(3):
        t[i] = points[1, i] - points[0, i]
    matvec_into(c1, t, d12)
    for i in range(3):
        t[i] = points[2, i] - points[1, i]
    matvec_into(c2, t, d2o)
    w0, w1, w2 = speed * z, np.empty(3), np.empty(3)
    for i in range(3):
        w1[i] = w0[i] + qd[0] * a1[i]
        w2[i] = w1[i] + qd[1] * a2[i]
        omega[i] = w2[i] + pitch[1] * a3[i]
        origin[i] = p1[i] + d12[i] + d2o[i]
    t1, t2, t3 = np.empty(3), np.empty(3), np.empty(3)
    cross_into(w0, p1, t1)
    cross_into(w1, d12, t2)
    cross_into(w2, d2o, t3)
    for i in range(3):
        v_o[i] = t1[i] + t2[i] + t3[i]
        t[i] = origin[i] - p1[i]
    # qddot columns (HB-3)
    cross_into(a1, t, t1)
    cross_into(a2, d2o, t2)
    for i in range(3):
        jv[i, 0], jv[i, 1] = t1[i], t2[i]
        jw[i, 0], jw[i, 1] = a1[i], a2[i]
    # bias: alpha_k^0 = alpha_(k-1)^0 + omega_(k-1) x qdot_k A_k; a^0 joint by joint
    al1, al2 = np.empty(3), np.empty(3)
    cross_into(w0, a1, al1)
    cross_into(w1, a2, t1)
    cross_into(w2, a3, t2)
    for i in range(3):
        al1[i] *= qd[0]
        al2[i] = al1[i] + qd[1] * t1[i]
        alpha0[i] = al2[i] + pitch[2] * a3[i] + pitch[1] * t2[i]
    acc = np.empty(3)
    cross_into(w0, p1, t1)
    cross_into(w0, t1, acc)  # a_P1 = w0 x (w0 x P1)
    cross_into(al1, d12, t1)
    cross_into(w1, d12, t2)
    cross_into(w1, t2, t3)
    for i in range(3):
        acc[i] += t1[i] + t3[i]
    cross_into(al2, d2o, t1)
    cross_into(w2, d2o, t2)
    cross_into(w2, t2, t3)
    for i in range(3):
        a0[i] = acc[i] + t1[i] + t3[i]
    return rot, origin, omega, v_o, jv, jw, a0, alpha0


@njit(cache=True)
def inertial_load(mass0, rot, omega, acc, alpha, force, moment):  # pragma: no cover (numba)
    """(HB-5): the inertial force and moment about O of the body with the reference mass
    matrix ``mass0`` (about p_3) turned by ``rot``, at acceleration ``acc`` of O and angular
    acceleration ``alpha``."""
    m = mass0[0, 0]
    eta0, eta = np.empty(3), np.empty(3)
    eta0[0], eta0[1], eta0[2] = mass0[5, 1] / m, mass0[3, 2] / m, mass0[4, 0] / m  # m eta~
    matvec_into(rot, eta0, eta)
    t1, t2, wwe = np.empty(3), np.empty(3), np.empty(3)
    cross_into(alpha, eta, t1)
    cross_into(omega, eta, t2)
    cross_into(omega, t2, wwe)
    for i in range(3):
        force[i] = m * (acc[i] + t1[i] + wwe[i])
    # J_O = R J_0 R^T applied as R (J_0 (R^T x))
    local, jl, jo_w, jo_a = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    for i in range(3):
        local[i] = rot[0, i] * omega[0] + rot[1, i] * omega[1] + rot[2, i] * omega[2]
    for i in range(3):
        jl[i] = mass0[3 + i, 3] * local[0] + mass0[3 + i, 4] * local[1] + mass0[3 + i, 5] * local[2]
    matvec_into(rot, jl, jo_w)
    for i in range(3):
        local[i] = rot[0, i] * alpha[0] + rot[1, i] * alpha[1] + rot[2, i] * alpha[2]
    for i in range(3):
        jl[i] = mass0[3 + i, 3] * local[0] + mass0[3 + i, 4] * local[1] + mass0[3 + i, 5] * local[2]
    matvec_into(rot, jl, jo_a)
    cross_into(omega, jo_w, t1)
    cross_into(eta, acc, t2)
    for i in range(3):
        moment[i] = jo_a[i] + t1[i] + m * t2[i]


@njit(cache=True)
def hinge_accelerations(
    mass0, rot, omega, jv, jw, a0, alpha0, force, moment, generalized, qdd
):  # pragma: no cover (numba)
    """(HB-6): qddot of one blade under the applied load ``force``, ``moment`` (about O) and
    the hinges' own generalized forces ``generalized`` (2,) (springs, dampers)."""
    f0, m0 = np.empty(3), np.empty(3)
    inertial_load(mass0, rot, omega, a0, alpha0, f0, m0)
    rhs, mat = np.empty(2), np.empty((2, 2))
    fk, mk, zero, col_v, col_w = np.empty(3), np.empty(3), np.zeros(3), np.empty(3), np.empty(3)
    for k in range(2):
        rhs[k] = generalized[k]
        for i in range(3):
            rhs[k] += jv[i, k] * (force[i] - f0[i]) + jw[i, k] * (moment[i] - m0[i])
            col_v[i], col_w[i] = jv[i, k], jw[i, k]
        # column k of the mass matrix: the inertial load of qddot = e_k without bias
        inertial_load(mass0, rot, zero, col_v, col_w, fk, mk)
        for r in range(2):
            mat[r, k] = 0.0
            for i in range(3):
                mat[r, k] += jv[i, r] * fk[i] + jw[i, r] * mk[i]
    det = mat[0, 0] * mat[1, 1] - mat[0, 1] * mat[1, 0]
    qdd[0] = (mat[1, 1] * rhs[0] - mat[0, 1] * rhs[1]) / det
    qdd[1] = (mat[0, 0] * rhs[1] - mat[1, 0] * rhs[0]) / det
