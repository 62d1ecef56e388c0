"""Wiener–Milenkovic (WM) rotation parameters.

c = 4 tan(phi/4) n for a rotation by phi about the unit axis n; c0 = 2 - c.c/8.
Sources: Bauchau, Epple & Heo (2008), "Interpolation of finite rotations in flexible
multibody dynamics simulations", Proc. IMechE K 222 (BEH08); Bauchau, *Flexible Multibody
Dynamics*, Springer 2011, ch. 13 (FMD). Theory notes: docs/theory/rotations.md, whose
labels (WM-1)... the docstrings cite (the paper equation numbers quoted here are unconfirmed,
see that page).

Every ``wm_*`` function here is a numba kernel on single vectors: ``c`` has shape (3,).
They are callable from Python and from other numba code. The same operations broadcast
over arrays of shape (..., 3) through the generalized ufuncs in :data:`vectorized`
(``vectorized.wm_rotation_tensor(c)`` for c of shape (n, 3) gives (n, 3, 3)).

Conventions: R(c) rotates vectors actively (v' = R v); composition
``wm_compose(p, q)`` returns r with R(r) = R(p) R(q) (q first, then p); the tangent
operator H gives the spatial angular velocity omega = axial(dR/dt R^T) = H(c) dc/dt.
"""

from __future__ import annotations

import types

import numpy as np
from numba import guvectorize, njit

_JIT = {"cache": True, "fastmath": False}


@njit(**_JIT)
def skew(a):
    """Skew matrix a~ with a~ b = a x b."""
    out = np.empty((3, 3))
    skew_into(a, out)
    return out


@njit(**_JIT)
def skew_into(a, out):
    """out = a~ (3, 3); no allocation."""
    out[0, 0] = out[1, 1] = out[2, 2] = 0.0
    out[0, 1] = -a[2]
    out[0, 2] = a[1]
    out[1, 0] = a[2]
    out[1, 2] = -a[0]
    out[2, 0] = -a[1]
    out[2, 1] = a[0]


@njit(**_JIT)
def axial(m):
    """Axial vector of the skew part of a 3x3 matrix: axial(a~) = a."""
    out = np.empty(3)
    out[0] = 0.5 * (m[2, 1] - m[1, 2])
    out[1] = 0.5 * (m[0, 2] - m[2, 0])
    out[2] = 0.5 * (m[1, 0] - m[0, 1])
    return out


@njit(**_JIT)
def wm_scalar(c):
    """c0 = 2 - c.c/8 (BEH08 eq. 9; WM-1); c0 >= 0 exactly when |phi| <= pi."""
    return 2.0 - (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]) / 8.0


@njit(**_JIT)
def wm_rotation_tensor(c):
    """R(c) = I + 2/(4-c0)^2 (c0 c~ + c~ c~)  (BEH08 eq. 10; FMD eq. 13.37; WM-2)."""
    out = np.empty((3, 3))
    rotation_tensor_into(c, out)
    return out


@njit(**_JIT)
def rotation_tensor_into(c, out):
    """out = R(c) (BEH08 eq. 10; WM-2), with c~ c~ = c c^T - (c.c) I; no allocation."""
    cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
    c0 = 2.0 - cc / 8.0
    s = 2.0 / (4.0 - c0) ** 2
    for i in range(3):
        for j in range(3):
            out[i, j] = s * c[i] * c[j]
        out[i, i] += 1.0 - s * cc
    out[0, 1] -= s * c0 * c[2]
    out[0, 2] += s * c0 * c[1]
    out[1, 0] += s * c0 * c[2]
    out[1, 2] -= s * c0 * c[0]
    out[2, 0] -= s * c0 * c[1]
    out[2, 1] += s * c0 * c[0]


@njit(**_JIT)
def wm_rescale(c):
    """Same rotation with |c| <= 4: c* = -16 c / (c.c) when c.c > 16 (FMD sec. 13.6; WM-4)."""
    cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
    if cc > 16.0:
        return -16.0 / cc * c
    return c.copy()


@njit(**_JIT)
def wm_inverse(c):
    """Parameters of R(c)^T, which are -c."""
    return -c


@njit(**_JIT)
def wm_compose(p, q):
    """r with R(r) = R(p) R(q), rescaled so |r| <= 4 (BEH08 eqs. 17-18; WM-3).

    Delta1 = (4-p0)(4-q0), Delta2 = p0 q0 - p.q; the branch on the sign of Delta2 is
    the built-in rescaling.
    """
    out = np.empty(3)
    compose_into(p, q, out)
    return out


@njit(**_JIT)
def compose_into(p, q, out):
    """out = p (+) q (BEH08 eqs. 17-18; WM-3; see :func:`wm_compose`); no allocation."""
    p0 = wm_scalar(p)
    q0 = wm_scalar(q)
    d1 = (4.0 - p0) * (4.0 - q0)
    d2 = p0 * q0 - (p[0] * q[0] + p[1] * q[1] + p[2] * q[2])
    f = 4.0 / (d1 + d2) if d2 >= 0.0 else -4.0 / (d1 - d2)
    out[0] = f * (q0 * p[0] + p0 * q[0] + p[1] * q[2] - p[2] * q[1])
    out[1] = f * (q0 * p[1] + p0 * q[1] + p[2] * q[0] - p[0] * q[2])
    out[2] = f * (q0 * p[2] + p0 * q[2] + p[0] * q[1] - p[1] * q[0])


@njit(**_JIT)
def wm_tangent(c):
    """H(c) = 2/(4-c0)^2 (c0 I + c~ + c c^T / 4), omega = H dc/dt (FMD eq. 13.40; WM-5, WM-7)."""
    out = np.empty((3, 3))
    tangent_into(c, out)
    return out


@njit(**_JIT)
def tangent_into(c, out):
    """out = H(c) (FMD eq. 13.40; WM-5); no allocation."""
    c0 = wm_scalar(c)
    s = 2.0 / (4.0 - c0) ** 2
    for i in range(3):
        for j in range(3):
            out[i, j] = 0.25 * s * c[i] * c[j]
        out[i, i] += s * c0
    out[0, 1] -= s * c[2]
    out[0, 2] += s * c[1]
    out[1, 0] += s * c[2]
    out[1, 2] -= s * c[0]
    out[2, 0] -= s * c[1]
    out[2, 1] += s * c[0]


@njit(**_JIT)
def wm_tangent_inverse(c):
    """H(c)^-1 = (c0/2) I - c~/2 + c c^T / 8 (closed form; FMD eq. 13.41; WM-6)."""
    out = np.empty((3, 3))
    tangent_inverse_into(c, out)
    return out


@njit(**_JIT)
def tangent_inverse_into(c, out):
    """out = H(c)^-1 (FMD eq. 13.41; WM-6); no allocation."""
    c0 = wm_scalar(c)
    for i in range(3):
        for j in range(3):
            out[i, j] = c[i] * c[j] / 8.0
        out[i, i] += 0.5 * c0
    out[0, 1] += 0.5 * c[2]
    out[0, 2] -= 0.5 * c[1]
    out[1, 0] -= 0.5 * c[2]
    out[1, 2] += 0.5 * c[0]
    out[2, 0] += 0.5 * c[1]
    out[2, 1] -= 0.5 * c[0]


@njit(**_JIT)
def wm_tangent_derivative(c, a):
    """d(H(c) a)/dc, a 3x3 matrix, for a fixed vector a (WM-8).

    With s = 2/(4-c0)^2 and v = c0 a + c x a + c (c.a)/4 (so H a = s v):
    d(Ha)/dc = -v c^T/(4-c0)^3 + s (-a c^T/4 - a~ + ((c.a) I + c a^T)/4),
    using dc0/dc = -c^T/4.
    """
    out = np.empty((3, 3))
    tangent_derivative_into(c, a, out)
    return out


@njit(**_JIT)
def tangent_derivative_into(c, a, out):
    """out = d(H(c) a)/dc (WM-8; see :func:`wm_tangent_derivative`); no allocation."""
    c0 = wm_scalar(c)
    g = 4.0 - c0
    s = 2.0 / (g * g)
    ca = c[0] * a[0] + c[1] * a[1] + c[2] * a[2]
    cxa0 = c[1] * a[2] - c[2] * a[1]
    cxa1 = c[2] * a[0] - c[0] * a[2]
    cxa2 = c[0] * a[1] - c[1] * a[0]
    v0 = c0 * a[0] + cxa0 + c[0] * (ca / 4.0)
    v1 = c0 * a[1] + cxa1 + c[1] * (ca / 4.0)
    v2 = c0 * a[2] + cxa2 + c[2] * (ca / 4.0)
    g3 = g * g * g
    for j in range(3):
        out[0, j] = s * (c[0] * a[j] - a[0] * c[j]) / 4.0 - v0 * c[j] / g3
        out[1, j] = s * (c[1] * a[j] - a[1] * c[j]) / 4.0 - v1 * c[j] / g3
        out[2, j] = s * (c[2] * a[j] - a[2] * c[j]) / 4.0 - v2 * c[j] / g3
    for i in range(3):
        out[i, i] += s * ca / 4.0
    # - s a~
    out[0, 1] += s * a[2]
    out[0, 2] -= s * a[1]
    out[1, 0] -= s * a[2]
    out[1, 2] += s * a[0]
    out[2, 0] += s * a[1]
    out[2, 1] -= s * a[0]


@njit(**_JIT)
def wm_to_quaternion(c):
    """Unit quaternion (e0, e1, e2, e3) with e0 >= 0: e0 = c0/(4-c0), e = c/(4-c0) (WM-11)."""
    cr = wm_rescale(c)
    c0 = wm_scalar(cr)
    out = np.empty(4)
    out[0] = c0 / (4.0 - c0)
    for i in range(3):  # entry by entry: a slice assignment compiles numba's shape checks
        out[1 + i] = cr[i] / (4.0 - c0)
    return out


@njit(**_JIT)
def wm_from_quaternion(e):
    """c = 4 e / (1 + e0) with the quaternion's sign chosen so e0 >= 0 (WM-11)."""
    n = np.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3])
    sign = 1.0 if e[0] >= 0.0 else -1.0
    e0 = sign * e[0] / n
    return 4.0 * sign * e[1:] / n / (1.0 + e0)


@njit(**_JIT)
def wm_from_rotation_tensor(r):
    """c from an orthogonal R, robust at every angle (Shepperd 1978 pivoting; WM-12).

    The quaternion is extracted from the largest of trace, R11, R22, R33, then
    converted with :func:`wm_from_quaternion` (e0 >= 0, so |c| <= 4).
    """
    tr = r[0, 0] + r[1, 1] + r[2, 2]
    e = np.empty(4)
    k = 0
    big = tr
    for i in range(3):
        if r[i, i] > big:
            big = r[i, i]
            k = i + 1
    if k == 0:
        e[0] = 0.5 * np.sqrt(1.0 + tr)
        f = 0.25 / e[0]
        e[1] = (r[2, 1] - r[1, 2]) * f
        e[2] = (r[0, 2] - r[2, 0]) * f
        e[3] = (r[1, 0] - r[0, 1]) * f
    else:
        i = k - 1
        j = (i + 1) % 3
        m = (i + 2) % 3
        ei = 0.5 * np.sqrt(1.0 + 2.0 * r[i, i] - tr)
        f = 0.25 / ei
        e[k] = ei
        e[0] = (r[m, j] - r[j, m]) * f
        e[j + 1] = (r[j, i] + r[i, j]) * f
        e[m + 1] = (r[m, i] + r[i, m]) * f
    return wm_from_quaternion(e)


@njit(**_JIT)
def wm_from_rotation_vector(theta):
    """Exact c = 4 tan(|theta|/4) theta/|theta| for a rotation vector theta, rescaled (WM-9)."""
    phi = np.sqrt(theta[0] ** 2 + theta[1] ** 2 + theta[2] ** 2)
    # reduce the angle to (-pi, pi] about the same axis
    if phi > np.pi:
        n_turns = np.floor((phi + np.pi) / (2.0 * np.pi))
        reduced = phi - 2.0 * np.pi * n_turns
        return 4.0 * np.tan(reduced / 4.0) * theta / phi
    if phi < 1e-4:
        # tan(x)/x series: 4 tan(phi/4)/phi = 1 + phi^2/48 + phi^4/1920
        return theta * (1.0 + phi * phi / 48.0 + phi**4 / 1920.0)
    return 4.0 * np.tan(phi / 4.0) / phi * theta


@njit(**_JIT)
def wm_to_rotation_vector(c):
    """Rotation vector phi n, |phi| <= pi: phi = 4 atan(|c|/4) after rescaling (WM-10)."""
    cr = wm_rescale(c)
    m = np.sqrt(cr[0] ** 2 + cr[1] ** 2 + cr[2] ** 2)
    if m < 4e-4:
        # 4 atan(m/4)/m series
        return cr * (1.0 - m * m / 48.0 + m**4 / 1280.0)
    return 4.0 * np.arctan(m / 4.0) / m * cr


@njit(**_JIT)
def rotation_vector_tangent_inverse(theta):
    """Inverse left Jacobian of the exponential map, dtheta = J^-1(theta) dpsi (WM-13).

    For R = exp(theta~), a spatial increment R <- exp(dpsi~) R changes theta by
    J^-1 dpsi with J^-1 = I - theta~/2 + (1/phi^2 - (1 + cos phi)/(2 phi sin phi)) theta~^2
    (Bauchau, Flexible Multibody Dynamics, 2011, sec. 13.3; valid for |phi| < 2 pi).
    """
    phi2 = theta[0] ** 2 + theta[1] ** 2 + theta[2] ** 2
    if phi2 < 1e-8:
        coefficient = 1.0 / 12.0 + phi2 / 720.0  # series of the bracket
    else:
        phi = np.sqrt(phi2)
        coefficient = 1.0 / phi2 - (1.0 + np.cos(phi)) / (2.0 * phi * np.sin(phi))
    out = np.empty((3, 3))
    skew_into(theta, out)
    for i in range(3):  # loops, not np.outer/np.eye: the same arithmetic, a faster compile
        for j in range(3):
            square = theta[i] * theta[j] - (phi2 if i == j else 0.0)
            out[i, j] = -0.5 * out[i, j] + coefficient * square
        out[i, i] += 1.0
    return out


# ---------------------------------------------------------------------------
# Broadcasting forms over arrays of shape (..., 3): one thin gufunc per kernel, built (and
# compiled or loaded from numba's cache) on its first call, not at import: a process pays
# only for the forms it uses.

_F = "float64"


class _LazyGufunc:
    """A ``guvectorize(signatures, layout, cache=True)`` gufunc of ``kernel`` made on first call."""

    def __init__(self, signatures, layout, kernel):
        self._args, self._kernel, self._ufunc = (signatures, layout), kernel, None
        self.__name__ = self.__qualname__ = kernel.__name__
        self.__doc__ = kernel.__doc__

    @property
    def ufunc(self):
        """The compiled gufunc."""
        if self._ufunc is None:
            self._ufunc = guvectorize(*self._args, cache=True)(self._kernel)
        return self._ufunc

    def __call__(self, *args, **kwargs):
        return self.ufunc(*args, **kwargs)


@njit(**_JIT)
def _copy_vector(value, out):
    """out[:] = value entry by entry (a slice assignment compiles numba's shape checks and
    their error messages, slowly)."""
    for i in range(out.shape[0]):
        out[i] = value[i]


def _lazy(signatures, layout):
    return lambda kernel: _LazyGufunc(signatures, layout, kernel)


@_lazy([f"void({_F}[:], {_F}[:, :])"], "(n)->(n,n)")
def _g_rotation_tensor(c, out):
    rotation_tensor_into(c, out)


@_lazy([f"void({_F}[:], {_F}[:, :])"], "(n)->(n,n)")
def _g_tangent(c, out):
    tangent_into(c, out)


@_lazy([f"void({_F}[:], {_F}[:, :])"], "(n)->(n,n)")
def _g_tangent_inverse(c, out):
    tangent_inverse_into(c, out)


@_lazy([f"void({_F}[:], {_F}[:], {_F}[:, :])"], "(n),(n)->(n,n)")
def _g_tangent_derivative(c, a, out):
    tangent_derivative_into(c, a, out)


@_lazy([f"void({_F}[:], {_F}[:], {_F}[:])"], "(n),(n)->(n)")
def _g_compose(p, q, out):
    compose_into(p, q, out)


@_lazy([f"void({_F}[:], {_F}[:])"], "(n)->(n)")
def _g_rescale(c, out):
    _copy_vector(wm_rescale(c), out)


@_lazy([f"void({_F}[:, :], {_F}[:])"], "(n,n)->(n)")
def _g_from_rotation_tensor(r, out):
    _copy_vector(wm_from_rotation_tensor(r), out)


@_lazy([f"void({_F}[:], {_F}[:])"], "(n)->(n)")
def _g_from_rotation_vector(t, out):
    _copy_vector(wm_from_rotation_vector(t), out)


@_lazy([f"void({_F}[:], {_F}[:])"], "(n)->(n)")
def _g_to_rotation_vector(c, out):
    _copy_vector(wm_to_rotation_vector(c), out)


@_lazy([f"void({_F}[:], {_F}[:, :])"], "(n)->(n,n)")
def _g_rotation_vector_tangent_inverse(t, out):
    value = rotation_vector_tangent_inverse(t)
    for i in range(3):
        _copy_vector(value[i], out[i])


@_lazy([f"void({_F}[:], {_F}[:], {_F}[:])"], "(n),(m)->(m)")
def _g_to_quaternion(c, like, out):
    _copy_vector(wm_to_quaternion(c), out)


@_lazy([f"void({_F}[:], {_F}[:], {_F}[:])"], "(m),(n)->(n)")
def _g_from_quaternion(e, like, out):
    _copy_vector(wm_from_quaternion(e), out)


def _to_quaternion(c):
    return _g_to_quaternion(np.asarray(c, float), np.empty(4))


def _from_quaternion(e):
    return _g_from_quaternion(np.asarray(e, float), np.empty(3))


vectorized = types.SimpleNamespace(
    wm_rotation_tensor=_g_rotation_tensor,
    wm_tangent=_g_tangent,
    wm_tangent_inverse=_g_tangent_inverse,
    wm_tangent_derivative=_g_tangent_derivative,
    wm_compose=_g_compose,
    wm_inverse=np.negative,
    wm_rescale=_g_rescale,
    wm_from_rotation_tensor=_g_from_rotation_tensor,
    wm_from_rotation_vector=_g_from_rotation_vector,
    wm_to_rotation_vector=_g_to_rotation_vector,
    rotation_vector_tangent_inverse=_g_rotation_vector_tangent_inverse,
    wm_to_quaternion=_to_quaternion,
    wm_from_quaternion=_from_quaternion,
)
"""Broadcasting forms of the ``wm_*`` kernels over arrays of shape (..., 3)."""
