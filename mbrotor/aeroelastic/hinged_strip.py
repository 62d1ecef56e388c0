"""Hinged rigid blades with strip aerodynamics, one compiled time step (RK4).

The state of a rotor of N_b hinged rigid blades (:mod:`elements.hinged_blade`) is
y = (q_1, q_2, qdot_1, qdot_2) per blade. Its rate at a time is the hinge accelerations under
the section loads of :func:`aero.sections.section_loads` (the same two kernels, run here
inside one compiled function), the hinge springs and dampers, with the air velocity at the
stations given. One step of length h is the classical fourth-order Runge-Kutta rule
(docs/theory/hinged_blade.md (HB-9)); the air velocity (free stream plus induced) is sampled
at the stations at t and at t + h (there at positions predicted from the last rate,
q + h qdot + h^2 qddot / 2) and taken linear in time between, so the inflow couples once per
step as it does with the beam model (docs/theory/coupling.md); the section loads themselves,
with their aerodynamic damping, are evaluated at every stage.

Stations: reference positions X_s and section frames E_s (columns e1 e2 e3) of every blade
at t = 0; on the moving body x_s = O + R (X_s - p_3), frame R E_s, velocity
v_O + omega x (x_s - O), angular velocity omega. The airfoil is one C-81 table for all
stations (its grids as :func:`aero.c81.bilinear_lookup` takes them).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from aero.c81 import bilinear_lookup
from aero.sections import flow_kernel, resolve_kernel
from elements.hinged_blade import (
    chain_kinematics,
    cross_into,
    hinge_accelerations,
    inertial_load,
    matmul_into,
    matvec_into,
)

#: number of columns of the per-station outputs of an evaluation (see :func:`evaluate`)
FLOW_COLUMNS, SCALAR_COLUMNS = 6, 6


@njit(cache=True)
def _damper_torque(rate, rates, torques):  # pragma: no cover (numba)
    """Q(rate) of a damper table, linear between rows, end slopes continued
    (elements.joints.DamperTable)."""
    n = rates.size
    if n < 2:
        return 0.0
    i = np.searchsorted(rates, rate) - 1
    i = min(max(i, 0), n - 2)
    t = (rate - rates[i]) / (rates[i + 1] - rates[i])
    return torques[i] + t * (torques[i + 1] - torques[i])


@njit(cache=True)
def evaluate(hub_angle, speed, y, pitch, air, rotor, out, rate, hub):  # pragma: no cover
    """Rate ``rate`` (N_b, 4) of the state ``y`` (N_b, 4) at hub azimuth ``hub_angle`` with
    ``pitch`` (N_b, 3) = (theta, thetadot, thetaddot) per blade and the air velocity ``air``
    (N_b n_s, 3) at the stations; fills the station outputs ``out`` = (position, frame,
    velocity, angular velocity, flow, coefficients, scalars, vectors) of all blades stacked,
    and ``hub`` (6,) = the force and moment (about the hub centre) the blades put on the hub
    (HB-7). ``rotor`` = (blades, stations, air data, table): blades = (points, axes, mass,
    spring, damping, damped hinge, damper rates, damper torques), stations = (X_s
    (N_b, n_s, 3), E_s (N_b, n_s, 3, 3), width, chord, offset), air data = (rho, speed of
    sound, yawed drag, noncirculatory pitch rate), table the nine arrays of the C-81 table."""
    blades, stations, air_data, c81 = rotor
    points, axes, mass, spring, damping, damped, rates, torques = blades
    ref_x, ref_e, width, chord, offset = stations
    rho, sound, yawed, noncirc = air_data
    position, frame, velocity, omega_s, flow, coefficients, scalars, vectors = out
    nb, ns = ref_x.shape[0], ref_x.shape[1]
    chains = []
    d, arm = np.empty(3), np.empty(3)
    for b in range(nb):
        chain = chain_kinematics(hub_angle, speed, y[b, :2], y[b, 2:], pitch[b], points[b], axes[b])
        chains.append(chain)
        rot, origin, w, v_o = chain[0], chain[1], chain[2], chain[3]
        for s in range(ns):
            k = b * ns + s
            for i in range(3):
                d[i] = ref_x[b, s, i] - points[b, 2, i]
            matvec_into(rot, d, arm)
            matmul_into(rot, ref_e[b, s], frame[k])
            for i in range(3):
                position[k, i] = origin[i] + arm[i]
                omega_s[k, i] = w[i]
            velocity[k, 0] = v_o[0] + w[1] * arm[2] - w[2] * arm[1]
            velocity[k, 1] = v_o[1] + w[2] * arm[0] - w[0] * arm[2]
            velocity[k, 2] = v_o[2] + w[0] * arm[1] - w[1] * arm[0]
    flow_kernel(frame, velocity, omega_s, air, chord, offset, flow)
    n = nb * ns
    mach, alpha = np.empty(n), np.empty(n)
    for k in range(n):
        mach[k], alpha[k] = flow[k, 5] / sound, flow[k, 4]
    row = np.empty((1, n))  # tuple items need constant indices: one call each
    bilinear_lookup(c81[0], c81[1], c81[2], alpha, mach, row)
    coefficients[0] = row[0]
    bilinear_lookup(c81[3], c81[4], c81[5], alpha, mach, row)
    coefficients[1] = row[0]
    bilinear_lookup(c81[6], c81[7], c81[8], alpha, mach, row)
    coefficients[2] = row[0]
    none = np.zeros((0, 3, 3)), np.zeros((2, 3, 0)), np.zeros((0, 6, 12))  # no Jacobian
    resolve_kernel(frame, omega_s, none[0], chord, offset, flow, coefficients, none[1], rho,
                   sound, yawed, noncirc, scalars, vectors, none[2])  # fmt: skip
    hub[:] = 0.0
    force, moment = np.empty(3), np.empty(3)
    f_in, m_in, acc, ang = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    generalized, qdd = np.empty(2), np.empty(2)
    for b in range(nb):
        rot, origin, omega, v_o, jv, jw, a0, alpha0 = chains[b]
        force[:] = 0.0
        moment[:] = 0.0
        for s in range(ns):  # the section loads per span, about O
            k = b * ns + s
            w = width[k]
            for i in range(3):
                arm[i] = position[k, i] - origin[i]
            f = vectors[k, 0]
            moment[0] += w * (vectors[k, 1, 0] + arm[1] * f[2] - arm[2] * f[1])
            moment[1] += w * (vectors[k, 1, 1] + arm[2] * f[0] - arm[0] * f[2])
            moment[2] += w * (vectors[k, 1, 2] + arm[0] * f[1] - arm[1] * f[0])
            for i in range(3):
                force[i] += w * f[i]
        for j in range(2):
            generalized[j] = -spring[b, j] * y[b, j] - damping[b, j] * y[b, 2 + j]
        if damped >= 0:
            generalized[damped] -= _damper_torque(y[b, 2 + damped], rates, torques)
        hinge_accelerations(mass[b], rot, omega, jv, jw, a0, alpha0, force, moment,
                            generalized, qdd)  # fmt: skip
        rate[b, 0], rate[b, 1] = y[b, 2], y[b, 3]
        rate[b, 2], rate[b, 3] = qdd[0], qdd[1]
        # the load on the hub (HB-7): applied minus inertial, moments about the hub centre
        for i in range(3):
            acc[i] = a0[i] + jv[i, 0] * qdd[0] + jv[i, 1] * qdd[1]
            ang[i] = alpha0[i] + jw[i, 0] * qdd[0] + jw[i, 1] * qdd[1]
        inertial_load(mass[b], rot, omega, acc, ang, f_in, m_in)
        for i in range(3):
            d[i] = force[i] - f_in[i]
            hub[i] += d[i]
        cross_into(origin, d, arm)
        for i in range(3):
            hub[3 + i] += moment[i] - m_in[i] + arm[i]


@njit(cache=True)
def predicted_positions(
    hub_angle, speed, y, rate, h, blades, reference, position
):  # pragma: no cover
    """Positions (N_b n, 3) of points on the pitch axes, ``reference`` (N_b, n, 3) at t = 0,
    at hub azimuth ``hub_angle`` with the hinge angles predicted a step ``h`` on,
    q + h qdot + h^2 qddot / 2 (module text; the pitch does not move them)."""
    points, axes = blades[0], blades[1]
    nb, ns = reference.shape[0], reference.shape[1]
    q, d, arm, pitch = np.empty(2), np.empty(3), np.empty(3), np.zeros(3)
    for b in range(nb):
        for j in range(2):
            q[j] = y[b, j] + h * y[b, 2 + j] + 0.5 * h * h * rate[b, 2 + j]
        chain = chain_kinematics(hub_angle, speed, q, y[b, 2:], pitch, points[b], axes[b])
        rot, origin = chain[0], chain[1]
        for s in range(ns):
            for i in range(3):
                d[i] = reference[b, s, i] - points[b, 2, i]
            matvec_into(rot, d, arm)
            for i in range(3):
                position[b * ns + s, i] = origin[i] + arm[i]


@njit(cache=True)
def rk4_step(time, h, speed, y, rate, pitch, air, rotor, work):  # pragma: no cover (numba)
    """One RK4 step (HB-9) from ``y`` at ``time`` with its ``rate`` (the last evaluation's):
    ``pitch`` (3, N_b, 3) at t, t + h/2, t + h; ``air`` = the air velocity at the stations at
    t and at t + h; ``rotor`` as :func:`evaluate` takes it. Returns the new state; of
    ``work`` = (out, hub, predicted), ``out`` and ``hub`` (and ``rate``) then hold the
    evaluation at its end, ``predicted`` the station positions one more step on."""
    out, hub, predicted = work
    air_start, air_end = air
    nb = y.shape[0]
    k2, k3, k4 = np.empty((nb, 4)), np.empty((nb, 4)), np.empty((nb, 4))
    air_mid = 0.5 * (air_start + air_end)
    half, end = speed * (time + 0.5 * h), speed * (time + h)
    evaluate(half, speed, y + 0.5 * h * rate, pitch[1], air_mid, rotor, out, k2, hub)
    evaluate(half, speed, y + 0.5 * h * k2, pitch[1], air_mid, rotor, out, k3, hub)
    evaluate(end, speed, y + h * k3, pitch[2], air_end, rotor, out, k4, hub)
    y_new = y + (h / 6.0) * (rate + 2.0 * k2 + 2.0 * k3 + k4)
    evaluate(end, speed, y_new, pitch[2], air_end, rotor, out, rate, hub)
    later = speed * (time + 2.0 * h)
    predicted_positions(later, speed, y_new, rate, h, rotor[0], rotor[1][0], predicted)
    return y_new


@njit(cache=True)
def stage_pitch(times, speed, offsets, orders, coefficients, change, out):  # pragma: no cover
    """Pitch of every blade at stage times (HB-10): ``out`` (len(times), N_b, 3) = theta,
    Omega dtheta/dpsi plus the controls' rate ``change``, Omega^2 d^2theta/dpsi^2, from the
    control coefficients (len(times), 1 + 2 len(orders)) = theta0, then (theta_nc, theta_ns)
    for each harmonic order n, at psi_k = Omega t + offset_k."""
    for i in range(times.size):
        for b in range(offsets.size):
            psi = speed * times[i] + offsets[b]
            theta = coefficients[i, 0]
            slope, curve, ramp = 0.0, 0.0, change[0]
            for j in range(orders.size):
                n = orders[j]
                c, s = math.cos(n * psi), math.sin(n * psi)
                cc, cs = coefficients[i, 1 + 2 * j], coefficients[i, 2 + 2 * j]
                theta += cc * c + cs * s
                slope += n * (cs * c - cc * s)
                curve -= n * n * (cc * c + cs * s)
                ramp += change[1 + 2 * j] * c + change[2 + 2 * j] * s
            out[i, b, 0] = theta
            out[i, b, 1] = speed * slope + ramp
            out[i, b, 2] = speed * speed * curve
