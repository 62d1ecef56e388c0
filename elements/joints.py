"""Kinematic joints between two nodes, enforced by Lagrange multipliers at position level.

Each joint evaluates, for the current configuration of its nodes A and B, its constraint
Phi (m,), the Jacobian B = dPhi/d[du_A, dpsi_A, du_B, dpsi_B] (m, 12) with respect to the
nodal increments used everywhere in mbrotor (u <- u + du, c <- dpsi (+) c), and the
derivative of the constraint forces B^T lambda (12, 12) for given multipliers
(Bauchau, Flexible Multibody Dynamics, 2011, ch. 10 and 14, for these joints).

Notation: x = x0 + u, R = R(c); A's reference offset d0 = x_B0 - x_A0; a~ b = a x b.
Equations: docs/theory/dynamics.md (D4)-(D8).

The terms are numba kernels on one joint; :func:`rigid_connection_blocks` and
:func:`revolute_blocks` evaluate a batch of joints of one kind into the residual and matrix
blocks a model assembles.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from elements.linalg import small_matmul as _mm
from elements.linalg import small_matvec as _mv
from elements.rotation import skew, wm_compose, wm_rotation_tensor, wm_tangent_inverse

_JIT = {"cache": True}


@njit(**_JIT)
def _cross(a, b):
    """a x b of 3-vectors."""
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@njit(**_JIT)
def _tangent_inverse_transpose_derivative(c, a):
    """d(H(c)^-T a)/dc with H^-T = (c0/2) I + c~/2 + c c^T/8 (from FMD eq. 13.41)."""
    ca = c[0] * a[0] + c[1] * a[1] + c[2] * a[2]
    out = skew(a)
    for i in range(3):  # loops, not np.outer: the same arithmetic, a faster compile
        for j in range(3):
            out[i, j] = (c[i] * a[j] - a[i] * c[j]) / 8.0 - out[i, j] / 2.0
        out[i, i] += ca / 8.0
    return out


@njit(**_JIT)
def _offset_terms(x_a, x_b, r_a, d0, lam_p, tangent=True):
    """Position constraint x_B - x_A - R_A d0 = 0 (D4): value, Jacobian (3, 12), force derivative
    (``tangent=False`` skips it: an empty (0, 0) array).

    The joint kernels write entries in loops rather than assign array slices: a slice
    assignment compiles numba's shape checks and their error messages, slowly."""
    d = _mv(r_a, d0)
    phi = np.empty(3)
    for i in range(3):
        phi[i] = x_b[i] - x_a[i] - d[i]
    jac = np.zeros((3, 12))
    sk_d = skew(d)  # d(R_A d0) = dpsi_A x d = -d~ dpsi_A
    for i in range(3):
        for j in range(3):
            jac[i, 3 + j] = sk_d[i, j]
        jac[i, i] = -1.0
        jac[i, 6 + i] = 1.0
    if not tangent:
        return phi, jac, np.zeros((0, 0))
    k = np.zeros((12, 12))
    # psi_A row of B^T lam_p is d~^T lam_p = lam_p x d; its derivative: -lam_p~ d~ dpsi_A
    product = _mm(skew(lam_p), sk_d)
    for i in range(3):
        for j in range(3):
            k[3 + i, 3 + j] = -product[i, j]
    return phi, jac, k


@njit(**_JIT)
def _positions(x0_a, x0_b, u_a, u_b):
    """x_A = x0_A + u_A, x_B = x0_B + u_B and the reference offset d0 = x0_B - x0_A."""
    x_a, x_b, d0 = np.empty(3), np.empty(3), np.empty(3)
    for i in range(3):
        x_a[i] = x0_a[i] + u_a[i]
        x_b[i] = x0_b[i] + u_b[i]
        d0[i] = x0_b[i] - x0_a[i]
    return x_a, x_b, d0


@njit(**_JIT)
def rigid_connection_terms(x0_a, x0_b, u_a, u_b, c_a, c_b, lam, tangent=True):
    """Phi (6), B (6, 12) and d(B^T lambda)/dq of a rigid connection (FMD ch. 10; D4, D5);
    ``tangent=False`` skips d(B^T lambda)/dq (an empty (0, 0) array)."""
    r_a = wm_rotation_tensor(c_a)
    x_a, x_b, d0 = _positions(x0_a, x0_b, u_a, u_b)
    phi_p, jac_p, k = _offset_terms(x_a, x_b, r_a, d0, lam[:3], tangent)
    neg = np.empty(3)
    for i in range(3):
        neg[i] = -c_a[i]
    r = wm_compose(c_b, neg)
    rr = wm_rotation_tensor(r)
    hinv = wm_tangent_inverse(r)
    hinv_rr = _mm(hinv, rr)
    jac = np.zeros((6, 12))
    for i in range(3):
        for j in range(12):
            jac[i, j] = jac_p[i, j]
        for j in range(3):  # dr = H^-1 (dpsi_B - R dpsi_A)
            jac[3 + i, 3 + j] = -hinv_rr[i, j]
            jac[3 + i, 9 + j] = hinv[i, j]
    if tangent:
        # forces: psi_B: g = H^-T lam_r; psi_A: -R^T g (R^T products summed as _mm/_mv do)
        lam_r = lam[3:]
        g, rtg = np.empty(3), np.empty(3)
        for i in range(3):
            g[i] = 0.0 + hinv[0, i] * lam_r[0] + hinv[1, i] * lam_r[1] + hinv[2, i] * lam_r[2]
        for i in range(3):
            rtg[i] = 0.0 + rr[0, i] * g[0] + rr[1, i] * g[1] + rr[2, i] * g[2]
        derivative = _tangent_inverse_transpose_derivative(r, lam_r)
        dg = np.empty((3, 12))
        for i in range(3):
            for j in range(12):
                acc = 0.0
                for m in range(3):
                    acc += derivative[i, m] * jac[3 + m, j]
                dg[i, j] = acc
        for i in range(3):
            for j in range(12):
                k[9 + i, j] += dg[i, j]
                acc = 0.0
                for m in range(3):
                    acc += rr[m, i] * dg[m, j]
                k[3 + i, j] -= acc
        sk_g, sk_rtg = skew(g), skew(rtg)
        for i in range(3):
            for j in range(3):
                # -d(R^T) g, dpsi_B part; then the dpsi_A part
                k[3 + i, 9 + j] -= (
                    0.0 + rr[0, i] * sk_g[0, j] + rr[1, i] * sk_g[1, j] + rr[2, i] * sk_g[2, j]
                )
                k[3 + i, 3 + j] += sk_rtg[i, j]
    phi = np.empty(6)
    for i in range(3):
        phi[i] = phi_p[i]
        phi[3 + i] = r[i]
    return phi, jac, k


@njit(**_JIT)
def revolute_angle(c_a, c_b, a1, a2):
    """Joint angle in (-pi, pi]: atan2((R_A a_2).(R_B a_1), (R_A a_1).(R_B a_1)) (D7)."""
    r_a = wm_rotation_tensor(c_a)
    q1 = _mv(wm_rotation_tensor(c_b), a1)
    return np.arctan2(np.dot(_mv(r_a, a2), q1), np.dot(_mv(r_a, a1), q1))


@njit(**_JIT)
def revolute_angles(c_a, c_b, joint):
    """:func:`revolute_angle` of a batch: c_a, c_b (nj, 3), joint (nj, 11) as
    :func:`revolute_blocks` (a_1, a_2 at 3:6, 6:9); returns (nj,)."""
    out = np.empty(c_a.shape[0])
    for j in range(c_a.shape[0]):
        out[j] = revolute_angle(c_a[j], c_b[j], joint[j, 3:6], joint[j, 6:9])
    return out


@njit(**_JIT)
def revolute_terms(x0_a, x0_b, u_a, u_b, c_a, c_b, lam, axis, a1, a2, theta, theta_p, tangent=True):
    """Phi, B and d(B^T lambda)/dq of a revolute joint (FMD ch. 10; D4, D6); with 6 multipliers
    the driver row theta - theta_p uses dtheta = n_s.(dpsi_B - dpsi_A). ``tangent=False``
    skips d(B^T lambda)/dq (an empty (0, 0) array)."""
    m = lam.shape[0]
    r_a, r_b = wm_rotation_tensor(c_a), wm_rotation_tensor(c_b)
    x_a, x_b, d0 = _positions(x0_a, x0_b, u_a, u_b)
    phi_p, jac_p, k = _offset_terms(x_a, x_b, r_a, d0, lam[:3], tangent)
    b = _mv(r_b, axis)
    phi = np.empty(m)
    jac = np.zeros((m, 12))
    for i in range(3):
        phi[i] = phi_p[i]
        for j in range(12):
            jac[i, j] = jac_p[i, j]
    sk_b = skew(b)
    for i in range(2):
        p = _mv(r_a, a1 if i == 0 else a2)
        phi[3 + i] = np.dot(p, b)
        pxb = _cross(p, b)  # d(p.b) = (p x b).(dpsi_A - dpsi_B)
        for j in range(3):
            jac[3 + i, 3 + j] = pxb[j]
            jac[3 + i, 9 + j] = -pxb[j]
        if not tangent:
            continue
        # d(p x b) = b~ p~ dpsi_A - p~ b~ dpsi_B
        sk_p = skew(p)
        lam_i = lam[3 + i]
        bp, pb = _mm(sk_b, sk_p), _mm(sk_p, sk_b)
        for r in range(3):
            for c in range(3):
                dpxb_a = lam_i * bp[r, c]
                dpxb_b = -lam_i * pb[r, c]
                k[3 + r, 3 + c] += dpxb_a
                k[3 + r, 9 + c] += dpxb_b
                k[9 + r, 3 + c] -= dpxb_a
                k[9 + r, 9 + c] -= dpxb_b
    if m == 6:
        n_s = _mv(r_a, axis)
        phi[5] = theta - theta_p
        for j in range(3):
            jac[5, 3 + j] = -n_s[j]
            jac[5, 9 + j] = n_s[j]
        if tangent:
            # the driving torque lam_5 turns with n_s: dn_s = -n_s~ dpsi_A
            sk_n = skew(n_s)
            for r in range(3):
                for c in range(3):
                    v = lam[5] * sk_n[r, c]
                    k[3 + r, 3 + c] += v
                    k[9 + r, 3 + c] -= v
    return phi, jac, k


@njit(**_JIT)
def revolute_spring(
    c_a, omega_a, omega_b, axis, stiffness, damping, theta, rest, bias=0.0, tangent=True
):
    """Generalized force (12,), stiffness and damping (12, 12) of the spring-damper
    -(k (theta - rest) + c theta_dot + b) about n_s = R_A n (D8; see :class:`RevoluteJoint`);
    b is a torque held fixed over the evaluation (a nonlinear damper's Q(rate) - c rate, c its
    slope at the rate: :class:`DamperTable`); ``tangent=False`` gives the force alone (the
    matrices empty, (0, 0))."""
    force = np.zeros(12)
    size = 12 if tangent else 0
    stiff = np.zeros((size, size))
    damp = np.zeros((size, size))
    if stiffness == 0.0 and damping == 0.0 and bias == 0.0:
        return force, stiff, damp
    n_s = _mv(wm_rotation_tensor(c_a), axis)
    w_rel = omega_b - omega_a
    torque = stiffness * (theta - rest) + damping * np.dot(n_s, w_rel) + bias
    g = np.zeros(12)  # dtheta/dq
    for i in range(3):
        g[3 + i] = -n_s[i]
        g[9 + i] = n_s[i]
    force = torque * g
    if not tangent:
        return force, stiff, damp
    turn = _cross(n_s, w_rel)
    for i in range(12):  # stiffness g g^T and damping g g^T (loops, not np.outer)
        for j in range(12):
            gg = g[i] * g[j]
            stiff[i, j] = stiffness * gg
            damp[i, j] = damping * gg
    # direction change: dn_s = dpsi_A x n_s = -n_s~ dpsi_A
    sk_n = torque * skew(n_s)
    for i in range(3):
        for j in range(3):
            stiff[3 + i, 3 + j] += sk_n[i, j]
            stiff[9 + i, 3 + j] -= sk_n[i, j]
    # damping rate also turns with n_s: d(rate) = (omega_B - omega_A).(dpsi_A x n_s)
    for i in range(12):
        for j in range(3):
            stiff[i, 3 + j] += damping * (g[i] * turn[j])
    return force, stiff, damp


@njit(**_JIT)
def _fill_block(phi, jac, k, lam, stiffness_factor, res, mat):
    """res = [B^T lam; Phi], mat = [[s K, B^T], [B, 0]] of one joint (constraint rows unscaled)."""
    m = phi.shape[0]
    for i in range(12):
        acc = 0.0
        for e in range(m):
            acc += jac[e, i] * lam[e]
        res[i] = acc
        for j in range(12):
            mat[i, j] = stiffness_factor * k[i, j]
        for e in range(m):
            mat[i, 12 + e] = jac[e, i]
            mat[12 + e, i] = jac[e, i]
    for e in range(m):
        res[12 + e] = phi[e]
        for f in range(m):
            mat[12 + e, 12 + f] = 0.0


@njit(**_JIT)
def _fill_residual(phi, jac, lam, res):
    """res = [B^T lam; Phi] of one joint, as :func:`_fill_block` without the matrix."""
    m = phi.shape[0]
    for i in range(12):
        acc = 0.0
        for e in range(m):
            acc += jac[e, i] * lam[e]
        res[i] = acc
    for e in range(m):
        res[12 + e] = phi[e]


@njit(**_JIT)
def rigid_connection_blocks(x0_a, x0_b, u_a, u_b, c_a, c_b, lam, stiffness_factor, tangent=True):
    """Residual (nj, 18) and matrix (nj, 18, 18) blocks of a batch of rigid connections
    (``tangent=False``: the residual alone, the matrix blocks empty, (nj, 0, 0))."""
    nj = x0_a.shape[0]
    res = np.empty((nj, 18))
    size = 18 if tangent else 0
    mat = np.empty((nj, size, size))
    for j in range(nj):
        phi, jac, k = rigid_connection_terms(
            x0_a[j], x0_b[j], u_a[j], u_b[j], c_a[j], c_b[j], lam[j], tangent
        )
        if tangent:
            _fill_block(phi, jac, k, lam[j], stiffness_factor, res[j], mat[j])
        else:
            _fill_residual(phi, jac, lam[j], res[j])
    return res, mat


@njit(**_JIT)
def revolute_blocks(
    x0_a,
    x0_b,
    u_a,
    u_b,
    c_a,
    c_b,
    lam,
    omega_a,
    omega_b,
    transform_a,
    transform_b,
    joint,
    theta,
    time_laws,
    factors,
    tangent=True,
):
    """Residual (nj, 12+m) and matrix (nj, 12+m, 12+m) blocks of a batch of revolute joints.

    Per joint: joint (nj, 11) = [axis, a_1, a_2, stiffness, damping], the unwrapped angle
    theta, time_laws (nj, 3) = [theta_rest(t), theta_p(t), bias torque] (the bias of a
    nonlinear damper, its slope in the damping column); transform_a/b (nj, 3, 3) multiply
    the rotation columns of the damping; factors = (stiffness, damping) factors of the matrix.
    Adds the spring-damper to the constraint terms: force f, matrix s (K + K_s) + d C_s T.
    ``tangent=False`` gives the residual alone (the matrix blocks empty, (nj, 0, 0)).
    """
    nj, m = lam.shape
    res = np.empty((nj, 12 + m))
    size = 12 + m if tangent else 0
    mat = np.empty((nj, size, size))
    for j in range(nj):
        axis, a1, a2 = joint[j, 0:3], joint[j, 3:6], joint[j, 6:9]
        phi, jac, k = revolute_terms(
            x0_a[j],
            x0_b[j],
            u_a[j],
            u_b[j],
            c_a[j],
            c_b[j],
            lam[j],
            axis,
            a1,
            a2,
            theta[j],
            time_laws[j, 1],
            tangent,
        )
        f, ks, cs = revolute_spring(
            c_a[j],
            omega_a[j],
            omega_b[j],
            axis,
            joint[j, 9],
            joint[j, 10],
            theta[j],
            time_laws[j, 0],
            time_laws[j, 2],
            tangent,
        )
        if not tangent:
            _fill_residual(phi, jac, lam[j], res[j])
            for i in range(12):
                res[j, i] += f[i]
            continue
        for i in range(12):
            for c in range(12):
                ks[i, c] += k[i, c]  # k + ks
        _fill_block(phi, jac, ks, lam[j], factors[0], res[j], mat[j])
        ta, tb = transform_a[j], transform_b[j]
        for i in range(12):
            res[j, i] += f[i]
            row = mat[j, i]
            for c in range(12):
                cs[i, c] *= factors[1]
            for q in range(3):  # rotation columns of the damping times T_A, T_B
                acc_a, acc_b = 0.0, 0.0
                for e in range(3):
                    acc_a += cs[i, 3 + e] * ta[e, q]
                    acc_b += cs[i, 9 + e] * tb[e, q]
                row[3 + q] += acc_a
                row[9 + q] += acc_b
            for q in range(3):
                row[q] += cs[i, q]
                row[6 + q] += cs[i, 6 + q]
    return res, mat


@dataclass(frozen=True)
class RigidConnection:
    """Node B moves rigidly with node A (offset and relative orientation kept): 6 equations.

    Rotation equations: the WM parameters r of R_B R_A^T vanish;
    dr = H(r)^-1 (dpsi_B - R(r) dpsi_A).
    """

    node_a: int
    node_b: int
    n_equations: int = field(default=6, init=False)

    def evaluate(self, x0_a, x0_b, u_a, u_b, c_a, c_b, lam):
        args = (x0_a, x0_b, u_a, u_b, c_a, c_b, lam)
        # writable contiguous copies and an explicit tangent: the signature the batch kernel
        # compiles (a read-only argument or an omitted default would compile it again)
        return rigid_connection_terms(*(np.array(a, float) for a in args), True)


@dataclass(frozen=True, eq=False)
class DamperTable:
    """A nonlinear rotary damper: torque Q(rate) (N m) against the joint rate (rad/s), linear
    between the rows of a table, its end slopes continued beyond it. The table must rise
    strictly in rate and dissipate (Q rate >= 0 on every row, so Q(0) = 0 between rows of
    both signs). In the joint it acts as the linear damper of its slope c = dQ/drate at the
    current rate plus the torque Q - c rate held over the evaluation (:func:`revolute_spring`):
    the Newton tangent of Q."""

    rate: np.ndarray
    torque: np.ndarray

    def __post_init__(self):
        r, q = np.asarray(self.rate, float), np.asarray(self.torque, float)
        if r.ndim != 1 or r.size < 2 or q.shape != r.shape:
            raise ValueError("a damper table needs at least two rows of (rate, torque)")
        if not (np.all(np.isfinite(r)) and np.all(np.isfinite(q))):
            raise ValueError("a damper table must hold finite numbers")
        if np.any(np.diff(r) <= 0.0):
            raise ValueError(
                f"damper rates must rise; row {int(np.argmax(np.diff(r) <= 0)) + 2} does not"
            )
        if np.any(q * r < 0.0):
            raise ValueError(
                f"a damper must dissipate (torque and rate of one sign); row "
                f"{int(np.argmax(q * r < 0)) + 1} does not"
            )
        object.__setattr__(self, "rate", r)
        object.__setattr__(self, "torque", q)

    def slope_and_bias(self, rate: float) -> tuple[float, float]:
        """(dQ/drate, Q - rate dQ/drate) at ``rate``."""
        r, q = self.rate, self.torque
        k = int(np.clip(np.searchsorted(r, rate) - 1, 0, r.size - 2))
        slope = (q[k + 1] - q[k]) / (r[k + 1] - r[k])
        value = q[k] + slope * (rate - r[k])
        return float(slope), float(value - slope * rate)

    def __call__(self, rate: float) -> float:
        slope, bias = self.slope_and_bias(rate)
        return slope * rate + bias


@dataclass(frozen=True)
class RevoluteJoint:
    """Hinge about a unit ``axis`` fixed to node A (given in the reference configuration).

    Equations: x_B - x_A - R_A d0 = 0 and (R_A a_i) . (R_B n) = 0 for the two reference unit
    vectors a_1, a_2 normal to n = axis: 5 equations. The joint angle theta is the rotation
    of B relative to A about the axis, atan2((R_A a_2).(R_B a_1), (R_A a_1).(R_B a_1)),
    unwrapped across +-pi by the caller with a revolution count.

    Optional torsional spring and damper about the axis: moment -(k (theta - theta_rest(t))
    + c theta_dot + Q(theta_dot)) on B (and its reaction on A), Q a nonlinear ``damper``
    (:class:`DamperTable`). A rotor's pitch input is theta_rest.
    Optional ``driver``: a callable t -> rad prescribing theta itself (a sixth equation
    theta - theta_p(t) = 0, whose multiplier is the driving torque).
    """

    node_a: int
    node_b: int
    axis: np.ndarray
    stiffness: float = 0.0
    damping: float = 0.0
    rest_angle: object = None  # callable t -> rad, or None for 0
    driver: object = None  # callable t -> rad, or None
    damper: DamperTable | None = None  # nonlinear damper, besides the linear ``damping``
    n_equations: int = field(default=5, init=False)
    _normals: tuple = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self):
        n = np.asarray(self.axis, float)
        if n.shape != (3,) or not np.isclose(np.linalg.norm(n), 1.0):
            raise ValueError(f"revolute joint axis must be a unit 3-vector, got {self.axis!r}")
        if self.stiffness < 0.0 or self.damping < 0.0:
            raise ValueError("revolute joint stiffness and damping must be non-negative")
        object.__setattr__(self, "axis", n)
        object.__setattr__(self, "n_equations", 6 if self.driver is not None else 5)
        trial = np.eye(3)[int(np.argmin(np.abs(n)))]
        a1 = _cross(n, trial)
        a1 /= np.linalg.norm(a1)
        object.__setattr__(self, "_normals", (a1, _cross(n, a1)))

    def normals(self):
        """Reference unit vectors a_1, a_2 with a_1 x a_2 = n."""
        return self._normals

    def parameters(self) -> np.ndarray:
        """[axis, a_1, a_2, stiffness, damping] (11,), the per-joint data of
        :func:`revolute_blocks`."""
        return np.concatenate([self.axis, *self._normals, [self.stiffness, self.damping]])

    def time_laws(self, time: float) -> tuple[float, float]:
        """Rest angle and driven angle (0 where not given) at ``time``."""
        rest = 0.0 if self.rest_angle is None else float(self.rest_angle(time))
        driven = 0.0 if self.driver is None else float(self.driver(time))
        return rest, driven

    def angle(self, c_a, c_b) -> float:
        """Joint angle in (-pi, pi]."""
        a1, a2 = self.normals()
        return float(revolute_angle(np.asarray(c_a, float), np.asarray(c_b, float), a1, a2))

    def evaluate(self, x0_a, x0_b, u_a, u_b, c_a, c_b, lam, theta=None, time=0.0):
        """Phi, B and d(B^T lambda)/dq; ``theta`` (unwrapped angle) and ``time`` feed the
        driver equation theta - theta_p(t), whose row uses dtheta = n_s.(dpsi_B - dpsi_A)
        (exact on the constraint manifold)."""
        args = [np.array(a, float) for a in (x0_a, x0_b, u_a, u_b, c_a, c_b, lam)]
        driven = 0.0
        if self.driver is not None:
            theta = self.angle(c_a, c_b) if theta is None else theta
            driven = float(self.driver(time))
        a1, a2 = self.normals()
        theta = 0.0 if theta is None else float(theta)
        return revolute_terms(*args, self.axis, a1, a2, theta, driven, True)

    def damper_terms(self, c_a, omega_a, omega_b) -> tuple[float, float]:
        """(slope, bias) of the nonlinear damper at the joint's rate (0, 0 without one)."""
        if self.damper is None:
            return 0.0, 0.0
        n_s = wm_rotation_tensor(np.asarray(c_a, float)) @ self.axis
        rate = float(n_s @ (np.asarray(omega_b, float) - np.asarray(omega_a, float)))
        return self.damper.slope_and_bias(rate)

    def spring(self, c_a, c_b, omega_a, omega_b, theta, time):
        """Generalized force (12,) of the spring-damper, its stiffness and damping (12, 12).

        theta is the unwrapped joint angle; the rate is n_s.(omega_B - omega_A) with
        n_s = R_A n, and dtheta = n_s.(dpsi_B - dpsi_A) on the constraint manifold.
        """
        rest = self.time_laws(time)[0]
        c_a, w_a, w_b = (np.asarray(a, float) for a in (c_a, omega_a, omega_b))
        slope, bias = self.damper_terms(c_a, w_a, w_b)
        damping = float(self.damping) + slope
        args = (self.axis, float(self.stiffness), damping, float(theta), rest, bias)
        return revolute_spring(c_a, w_a, w_b, *args)
