"""Quasi-steady lifting-line strip theory: section loads of a batch of aerodynamic stations.

Section frame (the columns of ``frame``, unit vectors in the inertial frame): e1 spanwise
along the blade reference line, e2 along the chord toward the leading edge, e3 = e1 x e2
normal to the chord, on the suction side for positive lift. Rotation about +e1 is nose up.

Kinematics (rigid section, Leishman, *Principles of Helicopter Aerodynamics*, 2nd ed.,
Ch. 3 and 8). The quarter chord lies at r_qc = offset e2 from the reference point and the
3/4-chord collocation point c/2 aft of it, r_34 = (offset - c/2) e2. The air velocity
relative to the section there is

    w = u_air - (v + omega x r_34)        (u_air = free stream + induced velocity)

so the pitch rate acts through the 3/4-chord downwash (Pistolesi/Theodorsen collocation:
the quasi-steady circulatory lift of a thin airfoil is 2 pi times the 3/4-chord angle).
With w2 = w.e2, w3 = w.e3 (tangential/normal components),

    alpha = atan2(w3, -w2)          in [-pi, pi]; |alpha| > pi/2 is reverse flow
    V = hypot(w2, w3),  M = V / a,  q = rho V^2 / 2

Yawed flow: independence principle (Jones 1947, sweep theory) -- the spanwise component w1
changes neither alpha, M nor q. Optional ``yawed_drag``: the profile drag acts along the
total relative velocity with the total dynamic pressure, D = rho |w| c cd w / 2 (the radial
drag of Johnson, *Helicopter Theory*, 1980, blade-element yawed-flow treatment), cd still
taken at (alpha, M).

Loads per span: L = q c cl perpendicular to the in-plane flow, D = q c cd along it (drag is
always along the air's motion relative to the section), M_qc = q c^2 cm about the quarter
chord, positive nose up. With the in-plane flow direction u = -cos(alpha) e2 + sin(alpha) e3
and the lift direction l = u x e1 = sin(alpha) e2 + cos(alpha) e3:

    F_n = L cos(alpha) + D sin(alpha)     (along e3)
    F_c = L sin(alpha) - D cos(alpha)     (along e2, toward the leading edge)

Optional ``noncirculatory_pitch_rate``: Theodorsen's apparent-mass pitch-rate term
(Theodorsen, NACA Report 496, 1935; quasi-steady, accelerations not included): a normal
force dF_n = pi rho b^2 U p at the 3/4 chord, so dM_qc = -dF_n b, with b = c/2,
U = -w2 the signed chordwise speed and p = omega.e1 the section pitch rate.

At the reference point: force = F_n e3 + F_c e2 + F_1 e1 (F_1 nonzero only with yawed
drag) and moment = M_qc e1 + r_qc x force. HART II normalisation (docs/conventions.md):
M^2 Cn = F_n / (rho a^2 c / 2), M^2 Cm = M_qc / (rho a^2 c^2 / 2).

Zero relative in-plane velocity gives alpha = 0 and zero loads.

:func:`section_loads_and_jacobian` adds the exact derivative of the loads at the reference
point with respect to the section's position, frame rotation, velocity and angular velocity
by the chain rule through w, alpha, Mach and the airfoil's slopes
(docs/theory/section_jacobian.md); the structural coupling uses it for its iteration matrix.
Both run as two small numba kernels around the airfoil call (the flow, then the loads).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from aero.airfoil import Airfoil

_ORTHONORMAL_TOL = 1e-6


@dataclass(frozen=True)
class AirData:
    """Free-stream air properties: ``density`` [kg/m^3], ``speed_of_sound`` [m/s]."""

    density: float
    speed_of_sound: float

    def __post_init__(self) -> None:
        for name in ("density", "speed_of_sound"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"AirData.{name} must be positive and finite, got {value!r}")
            object.__setattr__(self, name, value)


@dataclass(frozen=True, eq=False)
class SectionLoads:
    """Section loads of n stations; every field has the leading station axis n.

    Scalars (n,): ``alpha`` [rad] at the 3/4 chord, in [-pi, pi]; ``mach`` [-] and
    ``dynamic_pressure`` [Pa] of the in-plane relative flow; ``cl``, ``cd``, ``cm`` [-] the
    airfoil coefficients at (alpha, mach); ``lift``, ``drag`` [N/m] the total in-plane force
    perpendicular to / along the in-plane relative flow; ``moment`` [N m/m] about the
    quarter chord, nose up positive; ``normal_force`` [N/m] along e3 and
    ``chordwise_force`` [N/m] along e2 (toward the leading edge); ``m2cn``, ``m2cm`` [-]
    the HART II M^2 Cn and M^2 Cm (quarter chord). Vectors (n, 3), inertial frame:
    ``force`` [N/m] and ``moment_vector`` [N m/m] per span at the reference point.
    Without the optional corrections, lift = q c cl, drag = q c cd, moment = q c^2 cm.
    """

    alpha: np.ndarray
    mach: np.ndarray
    dynamic_pressure: np.ndarray
    cl: np.ndarray
    cd: np.ndarray
    cm: np.ndarray
    lift: np.ndarray
    drag: np.ndarray
    moment: np.ndarray
    normal_force: np.ndarray
    chordwise_force: np.ndarray
    force: np.ndarray
    moment_vector: np.ndarray
    m2cn: np.ndarray
    m2cm: np.ndarray


def section_loads(
    frame: ArrayLike,
    velocity: ArrayLike,
    angular_velocity: ArrayLike,
    air_velocity: ArrayLike,
    chord: ArrayLike,
    offset: ArrayLike,
    airfoil: Airfoil | Sequence[Airfoil],
    air: AirData,
    *,
    airfoil_index: ArrayLike | None = None,
    yawed_drag: bool = False,
    noncirculatory_pitch_rate: bool = False,
    validate: bool = True,
) -> SectionLoads:
    """Quasi-steady section loads at n stations (see the module docstring for the model).

    Parameters
    ----------
    frame : (n, 3, 3)
        Section orientation; columns e1, e2, e3 in the inertial frame (proper orthogonal).
    velocity, angular_velocity : (n, 3)
        Inertial velocity [m/s] of the reference-line point, angular velocity [rad/s].
    air_velocity : (n, 3)
        Free stream plus induced velocity at the station [m/s], inertial frame.
    chord : (n,)
        Chord [m], positive.
    offset : (n,)
        Reference point to quarter chord along e2 [m], positive toward the leading edge.
    airfoil : Airfoil or sequence of Airfoil
        One airfoil for all stations, or several chosen per station by ``airfoil_index``.
    air : AirData
    airfoil_index : (n,) int, optional
        Index into ``airfoil`` for each station; required when it holds several airfoils.
    yawed_drag, noncirculatory_pitch_rate : bool
        The optional corrections of the module docstring (off by default).
    validate : bool
        Check shapes, finiteness, positive chords and proper orthogonal frames (default).
        False skips those checks, for callers whose arrays are correct by construction (the
        structural coupling calls this many times per time step).
    """
    kinematics = (frame, velocity, angular_velocity, air_velocity)
    options = (airfoil_index, yawed_drag, noncirculatory_pitch_rate, validate)
    return _section_evaluation(*kinematics, None, chord, offset, airfoil, air, *options)[0]


def section_loads_and_jacobian(
    frame: ArrayLike,
    velocity: ArrayLike,
    angular_velocity: ArrayLike,
    air_velocity: ArrayLike,
    air_velocity_gradient: ArrayLike,
    chord: ArrayLike,
    offset: ArrayLike,
    airfoil: Airfoil | Sequence[Airfoil],
    air: AirData,
    *,
    airfoil_index: ArrayLike | None = None,
    yawed_drag: bool = False,
    noncirculatory_pitch_rate: bool = False,
    validate: bool = True,
) -> tuple[SectionLoads, np.ndarray]:
    """:func:`section_loads` and, per station, the exact derivative (n, 6, 12) of the load
    per span at the reference point [force; moment_vector] with respect to the section's
    kinematics k = (x, theta, v, omega): position, a spatial rotation of the frame
    (e_i -> e_i + dtheta x e_i), velocity and angular velocity
    (docs/theory/section_jacobian.md (SJ-1)-(SJ-6)).

    ``air_velocity_gradient`` (n, 3, 3) is d u_air / d x at the stations (the position
    enters only through the air velocity). The airfoil slopes come from the airfoil's
    ``coefficients_and_slopes(alpha, mach)`` where it has one (the C-81 table's exact
    bilinear derivative, (SJ-7)) and from central differences of ``coefficients`` otherwise.
    Where the in-plane relative flow vanishes the derivatives through alpha are taken as 0.
    """
    kinematics = (frame, velocity, angular_velocity, air_velocity, air_velocity_gradient)
    options = (airfoil_index, yawed_drag, noncirculatory_pitch_rate, validate)
    return _section_evaluation(*kinematics, chord, offset, airfoil, air, *options)


def _section_evaluation(
    frame,
    velocity,
    angular_velocity,
    air_velocity,
    gradient,
    chord,
    offset,
    airfoil,
    air,
    airfoil_index,
    yawed_drag,
    noncirculatory_pitch_rate,
    validate,
):
    """(SectionLoads, Jacobian (n, 6, 12) or None without ``gradient``)."""
    if validate:
        frame, velocity, angular_velocity, air_velocity, chord, offset = _validated_kinematics(
            frame, velocity, angular_velocity, air_velocity, chord, offset
        )
        if gradient is not None:
            gradient = _array("air_velocity_gradient", gradient, (frame.shape[0], 3, 3))
    frame, velocity, angular_velocity, air_velocity, chord, offset = (
        np.ascontiguousarray(a, dtype=float)
        for a in (frame, velocity, angular_velocity, air_velocity, chord, offset)
    )
    n = frame.shape[0]
    rho, a = air.density, air.speed_of_sound
    flow = np.empty((n, 6))  # w1, w2, w3, pitch rate, alpha, speed
    _flow_kernel(frame, velocity, angular_velocity, air_velocity, chord, offset, flow)
    alpha, speed = flow[:, 4], flow[:, 5]
    mach = speed / a
    if gradient is None:
        coefficients = np.stack(_airfoil_coefficients(airfoil, airfoil_index, alpha, mach))
        slopes = np.zeros((2, 3, 0))
        jacobian = np.zeros((0, 6, 12))
    else:
        coefficients, slopes = _airfoil_slopes(airfoil, airfoil_index, alpha, mach)
        jacobian = np.empty((n, 6, 12))
    scalars = np.empty((n, 6))  # q, lift, drag, moment, normal, chordwise
    vectors = np.empty((n, 2, 3))  # force, moment_vector
    _resolve_kernel(
        frame,
        angular_velocity,
        np.zeros((0, 3, 3)) if gradient is None else np.ascontiguousarray(gradient, dtype=float),
        chord,
        offset,
        flow,
        coefficients,
        slopes,
        rho,
        a,
        bool(yawed_drag),
        bool(noncirculatory_pitch_rate),
        scalars,
        vectors,
        jacobian,
    )
    loads = kernel_loads(flow, coefficients, scalars, vectors, chord, air)
    return loads, (jacobian if gradient is not None else None)


def kernel_loads(flow, coefficients, scalars, vectors, chord, air: AirData) -> SectionLoads:
    """The :class:`SectionLoads` of the two kernels' outputs: ``flow`` (n, 6) of
    ``_flow_kernel``, ``coefficients`` (3, n), ``scalars`` (n, 6) and ``vectors`` (n, 2, 3)
    of ``_resolve_kernel`` (for callers that run the kernels inside their own compiled
    code)."""
    rho, a = air.density, air.speed_of_sound
    alpha, mach = flow[:, 4], flow[:, 5] / a
    q, lift, drag, moment, normal, chordwise = scalars.T
    half_rho_a2c = 0.5 * rho * a * a * chord
    return SectionLoads(
        alpha=alpha,
        mach=mach,
        dynamic_pressure=q,
        cl=coefficients[0],
        cd=coefficients[1],
        cm=coefficients[2],
        lift=lift,
        drag=drag,
        moment=moment,
        normal_force=normal,
        chordwise_force=chordwise,
        force=vectors[:, 0],
        moment_vector=vectors[:, 1],
        m2cn=normal / half_rho_a2c,  # M^2 Cn = F_n / (rho a^2 c / 2) (docs/conventions.md)
        m2cm=moment / (half_rho_a2c * chord),  # M^2 Cm = M_qc / (rho a^2 c^2 / 2)
    )


def relative_air_velocity(
    frame: np.ndarray,
    velocity: np.ndarray,
    angular_velocity: np.ndarray,
    air_velocity: np.ndarray,
    chord: np.ndarray,
    offset: np.ndarray,
) -> np.ndarray:
    """Air velocity relative to the section at the 3/4 chord, inertial frame, (n, 3).

    w = u_air - (v + omega x r_34), r_34 = (offset - c/2) e2 (rigid-section kinematics).
    """
    r34 = (offset - 0.5 * chord)[:, None] * frame[:, :, 1]
    return air_velocity - (velocity + _cross(angular_velocity, r34))


def angle_of_attack(w2: np.ndarray, w3: np.ndarray) -> np.ndarray:
    """alpha = atan2(w3, -w2) in [-pi, pi]; zero where the in-plane flow vanishes.

    Air arriving at the leading edge with an upward (e3) component gives alpha > 0.
    """
    still = (w2 == 0.0) & (w3 == 0.0)  # avoids atan2(+-0, -0) = +-pi
    return np.where(still, 0.0, np.arctan2(w3, -w2))


@njit(cache=True)
def _flow_kernel(frame, velocity, omega, air, chord, offset, out):  # pragma: no cover (numba)
    """Per station (w1, w2, w3, p, alpha, V): the 3/4-chord relative air velocity in the
    section frame, the pitch rate p = omega.e1, alpha = atan2(w3, -w2) (0 where the
    in-plane flow vanishes) and V = hypot(w2, w3) (module text; (SJ-1))."""
    w = np.empty(3)
    for s in range(frame.shape[0]):
        d = offset[s] - 0.5 * chord[s]  # r_34 = d e2
        r0, r1, r2 = d * frame[s, 0, 1], d * frame[s, 1, 1], d * frame[s, 2, 1]
        o0, o1, o2 = omega[s, 0], omega[s, 1], omega[s, 2]
        w[0] = air[s, 0] - (velocity[s, 0] + (o1 * r2 - o2 * r1))
        w[1] = air[s, 1] - (velocity[s, 1] + (o2 * r0 - o0 * r2))
        w[2] = air[s, 2] - (velocity[s, 2] + (o0 * r1 - o1 * r0))
        for i in range(3):
            out[s, i] = w[0] * frame[s, 0, i] + w[1] * frame[s, 1, i] + w[2] * frame[s, 2, i]
        out[s, 3] = o0 * frame[s, 0, 0] + o1 * frame[s, 1, 0] + o2 * frame[s, 2, 0]
        w2, w3 = out[s, 1], out[s, 2]
        out[s, 4] = 0.0 if (w2 == 0.0 and w3 == 0.0) else math.atan2(w3, -w2)
        out[s, 5] = math.hypot(w2, w3)


@njit(cache=True)
def _resolve_kernel(  # pragma: no cover (numba)
    frame,
    omega,
    gradient,
    chord,
    offset,
    flow,
    coefficients,
    slopes,
    rho,
    a,
    yawed,
    noncirculatory,
    scalars,
    vectors,
    jacobian,
):
    """Loads per span from the flow and the coefficients (module text) into ``scalars``
    (q, L, D, M_qc, F_n, F_c) and ``vectors`` (force, moment at the reference point); with
    a non-empty ``jacobian`` (n, 6, 12) also d[force; moment]/d(x, theta, v, omega) by the
    chain rule of docs/theory/section_jacobian.md (SJ-1)-(SJ-6)."""
    with_jacobian = jacobian.shape[0] > 0
    g = np.zeros((4, 12))  # d(w1, w2, w3, p)/dk
    dw = np.zeros((3, 12))  # dw/dk, inertial components
    r, w = np.empty(3), np.empty(3)
    for s in range(frame.shape[0]):
        w1, w2, w3, p = flow[s, 0], flow[s, 1], flow[s, 2], flow[s, 3]
        alpha, speed = flow[s, 4], flow[s, 5]
        c, off = chord[s], offset[s]
        cl, cd, cm = coefficients[0, s], coefficients[1, s], coefficients[2, s]
        q = 0.5 * rho * speed**2
        lift = q * c * cl
        moment = q * c**2 * cm
        drag = q * c * cd
        spanwise = 0.0
        if yawed:  # D = rho |w| c cd w / 2
            total = math.hypot(w1, speed)
            per_speed = 0.5 * rho * total * c * cd
            drag, spanwise = per_speed * speed, per_speed * w1
        cos_a, sin_a = math.cos(alpha), math.sin(alpha)
        b = 0.5 * c
        dfn = math.pi * rho * b * b * -w2 * p if noncirculatory else 0.0
        if noncirculatory:  # Theodorsen's pitch-rate normal force at the 3/4 chord
            lift = lift + dfn * cos_a
            drag = drag + dfn * sin_a
            moment = moment - dfn * 0.5 * c
        normal = lift * cos_a + drag * sin_a
        chordwise = lift * sin_a - drag * cos_a
        scalars[s, 0], scalars[s, 1], scalars[s, 2] = q, lift, drag
        scalars[s, 3], scalars[s, 4], scalars[s, 5] = moment, normal, chordwise
        for i in range(3):
            vectors[s, 0, i] = (
                spanwise * frame[s, i, 0] + chordwise * frame[s, i, 1] + normal * frame[s, i, 2]
            )
            vectors[s, 1, i] = (moment + off * normal) * frame[s, i, 0] - (off * spanwise) * frame[
                s, i, 2
            ]
        if not with_jacobian:
            continue
        # (SJ-2) dw/dk = [G, omega~ r~, -I, r~], r = d e2; w = u - v - omega x r
        d = off - 0.5 * c
        for i in range(3):
            r[i] = d * frame[s, i, 1]
        o = omega[s]
        dw[:] = 0.0
        for i in range(3):
            for j in range(3):
                dw[i, j] = gradient[s, i, j]
            dw[i, 6 + i] = -1.0
        # r~ (columns 9-11) and omega~ r~ (columns 3-5)
        dw[0, 10], dw[0, 11] = -r[2], r[1]
        dw[1, 9], dw[1, 11] = r[2], -r[0]
        dw[2, 9], dw[2, 10] = -r[1], r[0]
        for i in range(3):
            i1, i2 = (i + 1) % 3, (i + 2) % 3
            for j in range(3):
                dw[i, 3 + j] = o[i1] * dw[i2, 9 + j] - o[i2] * dw[i1, 9 + j]
        # (SJ-3) d(w.e_i) = e_i.dw + (e_i x w).dtheta; dp = e1.domega + (e1 x omega).dtheta
        for i in range(3):
            w[i] = w1 * frame[s, i, 0] + w2 * frame[s, i, 1] + w3 * frame[s, i, 2]
        for k in range(3):
            e = frame[s, :, k]
            for j in range(12):
                g[k, j] = e[0] * dw[0, j] + e[1] * dw[1, j] + e[2] * dw[2, j]
            g[k, 3] += e[1] * w[2] - e[2] * w[1]
            g[k, 4] += e[2] * w[0] - e[0] * w[2]
            g[k, 5] += e[0] * w[1] - e[1] * w[0]
        e = frame[s, :, 0]
        g[3, :] = 0.0
        g[3, 3] = e[1] * o[2] - e[2] * o[1]
        g[3, 4] = e[2] * o[0] - e[0] * o[2]
        g[3, 5] = e[0] * o[1] - e[1] * o[0]
        g[3, 9], g[3, 10], g[3, 11] = e[0], e[1], e[2]
        # (SJ-4) d alpha = (w3 dw2 - w2 dw3) / V^2, dV = (w2 dw2 + w3 dw3) / V
        still = speed == 0.0
        cl_a, cd_a, cm_a = slopes[0, 0, s], slopes[0, 1, s], slopes[0, 2, s]
        cl_m, cd_m, cm_m = slopes[1, 0, s], slopes[1, 1, s], slopes[1, 2, s]
        for j in range(12):
            da = 0.0 if still else (w3 * g[1, j] - w2 * g[2, j]) / speed**2
            dv = 0.0 if still else (w2 * g[1, j] + w3 * g[2, j]) / speed
            dq = rho * speed * dv  # (SJ-5): q, then L, D, M_qc through (cl, cd, cm)(alpha, M)
            dcl = cl_a * da + cl_m * dv / a
            dcd = cd_a * da + cd_m * dv / a
            dcm = cm_a * da + cm_m * dv / a
            dl = c * (cl * dq + q * dcl)
            dm = c * c * (cm * dq + q * dcm)
            dd = c * (cd * dq + q * dcd)
            ds = 0.0
            if yawed:  # D = P V, S = P w1, P = rho |w| c cd / 2
                total = math.hypot(w1, speed)
                dtotal = 0.0 if total == 0.0 else (w1 * g[0, j] + speed * dv) / total
                per_speed = 0.5 * rho * total * c * cd
                dper = 0.5 * rho * c * (cd * dtotal + total * dcd)
                dd = dper * speed + per_speed * dv
                ds = dper * w1 + per_speed * g[0, j]
            if noncirculatory:
                ddfn = math.pi * rho * b * b * -(p * g[1, j] + w2 * g[3, j])
                dl += ddfn * cos_a - dfn * sin_a * da
                dd += ddfn * sin_a + dfn * cos_a * da
                dm -= ddfn * 0.5 * c
            # (SJ-6) dF_n = dL cos a + dD sin a - F_c da, dF_c = dL sin a - dD cos a + F_n da
            dn = dl * cos_a + dd * sin_a - chordwise * da
            dc = dl * sin_a - dd * cos_a + normal * da
            for i in range(3):
                jacobian[s, i, j] = ds * frame[s, i, 0] + dc * frame[s, i, 1] + dn * frame[s, i, 2]
                jacobian[s, 3 + i, j] = (dm + off * dn) * frame[s, i, 0] - (off * ds) * frame[
                    s, i, 2
                ]
        # the frame's turn carries the loads along: d(force) += dtheta x force, same moment
        for row in range(2):
            f = vectors[s, row]
            jacobian[s, 3 * row + 0, 4] += f[2]
            jacobian[s, 3 * row + 0, 5] -= f[1]
            jacobian[s, 3 * row + 1, 3] -= f[2]
            jacobian[s, 3 * row + 1, 5] += f[0]
            jacobian[s, 3 * row + 2, 3] += f[1]
            jacobian[s, 3 * row + 2, 4] -= f[0]


#: the two compiled kernels, for callers that run them inside their own compiled code
#: (with :func:`kernel_loads` for the result)
flow_kernel = _flow_kernel
resolve_kernel = _resolve_kernel


def _airfoil_coefficients(airfoil, airfoil_index, alpha, mach):
    """(cl, cd, cm) per station, each airfoil evaluated once on its own stations."""
    n = alpha.shape[0]
    airfoils = (airfoil,) if _is_airfoil(airfoil) else tuple(airfoil)
    for k, item in enumerate(airfoils):
        if not _is_airfoil(item):
            raise TypeError(f"airfoil[{k}] has no coefficients(alpha, mach) method")
    index = _validated_index(airfoil_index, len(airfoils), n)
    if len(airfoils) == 1:
        return _evaluate(airfoils[0], alpha, mach)
    cl, cd, cm = np.empty(n), np.empty(n), np.empty(n)
    for k in np.unique(index):
        mask = index == k
        cl[mask], cd[mask], cm[mask] = _evaluate(airfoils[k], alpha[mask], mach[mask])
    return cl, cd, cm


def _airfoil_slopes(airfoil, airfoil_index, alpha, mach):
    """(coefficients (3, n), slopes (2, 3, n): d/d alpha, d/d Mach) per station (SJ-7)."""
    n = alpha.shape[0]
    airfoils = (airfoil,) if _is_airfoil(airfoil) else tuple(airfoil)
    index = _validated_index(airfoil_index, len(airfoils), n)
    values, slopes = np.empty((3, n)), np.empty((2, 3, n))
    for k in range(len(airfoils)):
        mask = slice(None) if len(airfoils) == 1 else index == k
        values[:, mask], slopes[:, :, mask] = _slopes_of(airfoils[k], alpha[mask], mach[mask])
    return values, slopes


def _slopes_of(airfoil, alpha, mach):
    """One airfoil's coefficients and slopes: its own exact ones where it has
    ``coefficients_and_slopes``, else central differences of ``coefficients`` (steps
    1e-6 rad and 1e-6 in Mach, the Mach step one-sided at M < 1e-6)."""
    exact = getattr(airfoil, "coefficients_and_slopes", None)
    if exact is not None:
        value, d_alpha, d_mach = exact(alpha, mach)
        return np.array(value), np.array([d_alpha, d_mach])
    n, h = alpha.shape[0], 1e-6
    low = np.maximum(mach - h, 0.0)
    stacked_alpha = np.concatenate([alpha, alpha + h, alpha - h, alpha, alpha])
    stacked_mach = np.concatenate([mach, mach, mach, mach + h, low])
    out = np.stack(_evaluate(airfoil, stacked_alpha, stacked_mach)).reshape(3, 5, n)
    d_alpha = (out[:, 1] - out[:, 2]) / (2.0 * h)
    d_mach = (out[:, 3] - out[:, 4]) / (mach + h - low)
    return out[:, 0], np.array([d_alpha, d_mach])


def _is_airfoil(candidate) -> bool:
    """Structural check for :class:`Airfoil` (cheaper than a runtime Protocol isinstance)."""
    return callable(getattr(candidate, "coefficients", None))


def _evaluate(airfoil, alpha, mach):
    result = airfoil.coefficients(alpha, mach)
    if len(result) != 3:
        raise ValueError("Airfoil.coefficients must return (cl, cd, cm)")
    return tuple(np.broadcast_to(np.asarray(c, dtype=float), alpha.shape) for c in result)


def _validated_index(airfoil_index, count, n):
    if count == 0:
        raise ValueError("airfoil must be an Airfoil or a non-empty sequence of them")
    if airfoil_index is None:
        if count > 1:
            raise ValueError(
                f"airfoil_index, shape (n,) = ({n},), is required with {count} airfoils"
            )
        return np.zeros(n, dtype=int)
    index = np.asarray(airfoil_index)
    if index.shape != (n,) or not np.issubdtype(index.dtype, np.integer):
        raise ValueError(
            f"airfoil_index must be integers of shape (n,) = ({n},), "
            f"got {index.dtype} of shape {index.shape}"
        )
    if n and (index.min() < 0 or index.max() >= count):
        raise ValueError(f"airfoil_index must lie in [0, {count - 1}]")
    return index


def _validated_kinematics(frame, velocity, angular_velocity, air_velocity, chord, offset):
    frame = _array("frame", frame, None)
    if frame.ndim != 3 or frame.shape[1:] != (3, 3):
        raise ValueError(f"frame must have shape (n, 3, 3), got {frame.shape}")
    n = frame.shape[0]
    e1, e2, e3 = frame[:, :, 0], frame[:, :, 1], frame[:, :, 2]
    # e1, e2 orthonormal and e3 = e1 x e2 <=> proper orthogonal
    residuals = (_dot(e1, e1) - 1.0, _dot(e2, e2) - 1.0, _dot(e1, e2), _cross(e1, e2) - e3)
    if n and max(np.abs(r).max() for r in residuals) > _ORTHONORMAL_TOL:
        raise ValueError("frame must be proper orthogonal (orthonormal, right-handed columns)")
    vectors = [
        _array(name, value, (n, 3))
        for name, value in (
            ("velocity", velocity),
            ("angular_velocity", angular_velocity),
            ("air_velocity", air_velocity),
        )
    ]
    chord = _array("chord", chord, (n,))
    if n and not chord.min() > 0.0:
        raise ValueError("chord must be positive")
    return (frame, *vectors, chord, _array("offset", offset, (n,)))


def _array(name, value, shape):
    array = np.asarray(value, dtype=float)
    if shape is not None and array.shape != shape:
        expected = "(n,)" if len(shape) == 1 else "(n, 3)"
        raise ValueError(f"{name} must have shape {expected} = {shape}, got {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite")
    return array


def _dot(a, b):
    return np.einsum("ni,ni->n", a, b)


def _cross(a, b):
    """Row-wise a x b of (n, 3) arrays (np.cross carries more overhead)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out
