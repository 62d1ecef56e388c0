"""Uniform momentum inflow: Glauert's forward-flight relation and the vortex-ring state.

Glauert (1926, ARC R&M 1111; Johnson, *Helicopter Theory*, 1980, Sec. 4.1.2;
docs/theory/inflow.md (I4)-(I8)):

    lambda_i = C_T / (2 sqrt(mu^2 + (mu_z + lambda_i)^2)),   hover: lambda_h = sqrt(C_T / 2)

With x = mu_z / lambda_h, y = mu / lambda_h and v = lambda_i / lambda_h it reads
v^2 (y^2 + (x + v)^2) = 1. Its root is unique in climb, hover and forward flight
(x >= 0, or y >= y_c = (2 / 3^1.5)^0.5 = 0.620, the cusp of the root set), but at low
speed in descent it has up to three roots, and in axial descent with -2 < x < 0 (the
vortex-ring state) its premise -- one slipstream with a definite direction -- fails.

Descent treatment (stated here, used by :func:`mean_induced_inflow` and
:class:`UniformMomentum`):

- axial flight, E(x) = lambda_i / lambda_h: the normal working state
  -x/2 + sqrt(x^2/4 + 1) for x >= 0; the windmill state -x/2 - sqrt(x^2/4 - 1) for x <= -2;
  in between the empirical vortex-ring curve of Johnson (1980, Sec. 4.1.4; quoted by
  Leishman, *Principles of Helicopter Aerodynamics*, 2nd ed., 2006, Ch. 2)
  P(x) = k - 1.125 x - 1.372 x^2 - 1.718 x^3 - 0.655 x^4 with k = 1 (the ideal rotor,
  continuous with hover), plus the linear term (P(-2) - 1) x / 2 that removes the fit's
  2.6 % mismatch with the windmill branch at x = -2; E is continuous;
- forward flight: lambda_i / lambda_h = w E(x) + (1 - w) G(x, y), G Glauert's root,
  w = S((y_b - y) / (y_b - y_c)) S(-x / x_t), S the clamped smoothstep, y_b = 1, x_t = 1/4.
  Glauert is used alone for mu >= lambda_h or in climb; the empirical curve alone in descent
  (x <= -x_t) below the cusp speed y_c, exactly where Glauert may have several roots. The
  blend is continuous in (mu, mu_z) and G is only evaluated where its root is unique.

Working states (:func:`flow_state`, Johnson 1980, Sec. 4.1): normal working, vortex ring,
turbulent wake, windmill brake, told apart by the signs of the flow through the disk and in
the far wake (docs/theory/inflow_descent.md).

The dynamic model (:class:`UniformMomentum`) relaxes lambda_0 toward that steady value with
the time constant of the Pitt-Peters lambda_0 equation linearized about the current state,
tau = M_11 / (2 V) in 1/Omega (M_11 = 8 / (3 pi), V the mass-flow parameter; Peters &
HaQuang 1988), i.e. tau_0 = 2 / (3 pi lambda_0) in hover.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from aero.inflow.base import Flight, RotorLoading, mass_flow_parameters

#: Johnson's (1980) vortex-ring fit, coefficients of x, x^2, x^3, x^4 (k = 1 here).
VORTEX_RING_COEFFICIENTS = (-1.125, -1.372, -1.718, -0.655)
#: Speed ratio mu / lambda_h of the cusp of Glauert's equation: sqrt(2 / 3^1.5).
CUSP_SPEED_RATIO = math.sqrt(2.0 / 3.0**1.5)
#: Speed ratio above which Glauert's relation is used unchanged.
BLEND_SPEED_RATIO = 1.0
#: Descent ratio -mu_z / lambda_h over which the blend fades in from hover.
BLEND_DESCENT_RATIO = 0.25
#: Apparent mass of the uniform inflow state (Peters & HaQuang 1988, M_11 = 8 / (3 pi)).
APPARENT_MASS = 8.0 / (3.0 * math.pi)


def _smoothstep(t: float) -> float:
    t = min(max(t, 0.0), 1.0)
    return t * t * (3.0 - 2.0 * t)


def _vortex_ring_polynomial(x: float) -> float:
    k1, k2, k3, k4 = VORTEX_RING_COEFFICIENTS
    return 1.0 + x * (k1 + x * (k2 + x * (k3 + x * k4)))


_WINDMILL_MISMATCH = _vortex_ring_polynomial(-2.0) - 1.0


def axial_induced_ratio(x: float) -> float:
    """E(x) = lambda_i / lambda_h in axial flight at x = mu_z / lambda_h, (I5)-(I6)."""
    if x >= 0.0:
        return -0.5 * x + math.sqrt(0.25 * x * x + 1.0)  # normal working state
    if x <= -2.0:
        # windmill brake state, -x/2 - sqrt(x^2/4 - 1) as 1 / (its conjugate root): no cancellation
        return 1.0 / (-0.5 * x + math.sqrt(max(0.25 * x * x - 1.0, 0.0)))
    return _vortex_ring_polynomial(x) + 0.5 * _WINDMILL_MISMATCH * x  # Johnson (1980) fit


def _glauert_ratio(x: float, y: float) -> float:
    """v solving v^2 (y^2 + (x + v)^2) = 1 (I4): normal-working root, else the windmill root."""
    from scipy.optimize import brentq

    def f(v):
        return v * v * (y * y + (x + v) ** 2) - 1.0

    upper = max(1.0, 1.0 - x)  # f(upper) >= 0
    lower = max(0.0, -x)  # f increases on [lower, inf)
    if f(lower) < 0.0:
        return brentq(f, lower, upper, xtol=1e-15, rtol=1e-15)
    grid = np.linspace(0.0, lower, 129)
    values = np.array([f(v) for v in grid])
    k = int(np.argmax(values >= 0.0))  # first sign change: the smallest (windmill) root
    return brentq(f, grid[k - 1], grid[k], xtol=1e-15, rtol=1e-15)


def glauert_inflow(thrust_coefficient: float, mu: float, mu_z: float = 0.0) -> float:
    """Glauert's lambda_i (positive down, over Omega R), eq. (I4); odd in (C_T, mu_z).

    Returns the normal-working-state root where it exists (climb, hover, forward flight),
    else the windmill root; see :func:`mean_induced_inflow` for the vortex-ring state.
    """
    c_t = float(thrust_coefficient)
    if c_t == 0.0:
        return 0.0
    sign = math.copysign(1.0, c_t)
    lambda_h = math.sqrt(abs(c_t) / 2.0)
    return sign * lambda_h * _glauert_ratio(sign * mu_z / lambda_h, mu / lambda_h)


def descent_weight(x: float, y: float) -> float:
    """w of (I7) at x = mu_z / lambda_h, y = mu / lambda_h: 1 on the empirical curve, 0 on
    Glauert's relation."""
    weight = _smoothstep((BLEND_SPEED_RATIO - y) / (BLEND_SPEED_RATIO - CUSP_SPEED_RATIO))
    return weight * _smoothstep(-x / BLEND_DESCENT_RATIO)


def mean_induced_inflow(thrust_coefficient: float, mu: float, mu_z: float = 0.0) -> float:
    """Mean induced inflow with the descent treatment of the module docstring, (I5)-(I7)."""
    c_t = float(thrust_coefficient)
    if c_t == 0.0:
        return 0.0
    sign = math.copysign(1.0, c_t)
    lambda_h = math.sqrt(abs(c_t) / 2.0)
    x, y = sign * mu_z / lambda_h, mu / lambda_h
    weight = descent_weight(x, y)
    ratio = weight * axial_induced_ratio(x) if weight > 0.0 else 0.0
    if weight < 1.0:
        ratio += (1.0 - weight) * _glauert_ratio(x, y)
    return sign * lambda_h * ratio


#: The four working states of a rotor in axial flight (Johnson 1980, Sec. 4.1), in the
#: order of increasing descent rate.
FLOW_STATES = ("normal working", "vortex ring", "turbulent wake", "windmill brake")


def flow_state(
    thrust_coefficient: float, mu: float, mu_z: float, lambda_i: float | None = None
) -> str:
    """The working state of a condition, one of FLOW_STATES (docs/theory/inflow_descent.md).

    Zero thrust is normal working (no slipstream). ``lambda_i`` (default:
    :func:`mean_induced_inflow`) is the mean induced inflow; with
    lambda = mu_z + lambda_i the flow down through the disk and mu_z + 2 lambda_i that of the
    far wake (both over Omega R, for thrust along +z; negative thrust mirrors the signs).
    Where momentum theory holds (climb, hover, or Glauert alone: descent_weight = 0): normal
    working if the flow passes down (lambda >= 0), else windmill brake (Glauert's two roots).
    In low-speed descent: windmill brake where the far wake flows up (mu_z + 2 lambda_i <= 0),
    vortex ring while the flow still passes down (lambda > 0), turbulent wake once it passes
    up (lambda <= 0, beyond ideal autorotation).
    """
    c_t = float(thrust_coefficient)
    if not all(math.isfinite(v) for v in (c_t, mu, mu_z)):
        raise ValueError("flow_state: thrust_coefficient, mu and mu_z must be finite")
    if c_t == 0.0:
        return "normal working"  # no slipstream: nothing for momentum theory to fail on
    if lambda_i is None:
        lambda_i = mean_induced_inflow(c_t, mu, mu_z)
    sign = math.copysign(1.0, c_t)
    lambda_h = math.sqrt(abs(c_t) / 2.0)
    down, wake = sign * (mu_z + lambda_i), sign * (mu_z + 2.0 * lambda_i)
    if descent_weight(sign * mu_z / lambda_h, mu / lambda_h) == 0.0:  # momentum holds
        return "normal working" if down >= 0.0 else "windmill brake"
    if wake <= 0.0:
        return "windmill brake"
    return "vortex ring" if down > 0.0 else "turbulent wake"


@dataclass(frozen=True)
class UniformMomentum:
    """One state, the uniform induced inflow lambda_0; steady value from momentum theory."""

    n_states: ClassVar[int] = 1
    #: how the states turn with the rotor (mbrotor.aeroelastic.marching_state)
    state_layout: ClassVar[str] = "scalar"

    def initial_states(
        self, loading: RotorLoading | None = None, flight: Flight | None = None
    ) -> np.ndarray:
        if loading is None or flight is None:
            return np.zeros(1)
        return self.steady_states(loading, flight)

    def steady_states(self, loading: RotorLoading, flight: Flight) -> np.ndarray:
        c_t = loading.coefficients(flight)[0]
        return np.array([mean_induced_inflow(c_t, flight.mu, flight.mu_z)])

    def state_derivative(
        self, states: ArrayLike, loading: RotorLoading, flight: Flight
    ) -> np.ndarray:
        lambda_0 = float(np.asarray(states, dtype=float).reshape(-1)[0])
        c_t = loading.coefficients(flight)[0]
        target = mean_induced_inflow(c_t, flight.mu, flight.mu_z)
        _, mass_flow = mass_flow_parameters(flight, lambda_0, c_t)
        # d lambda_0 / d(Omega t) = (target - lambda_0) / tau, tau = M_11 / (2 V)   (I8)
        return np.array([flight.omega * 2.0 * mass_flow / APPARENT_MASS * (target - lambda_0)])

    def induced_velocity(
        self, states: ArrayLike, r_bar: ArrayLike, psi: ArrayLike, flight: Flight
    ) -> np.ndarray:
        lambda_0 = float(np.asarray(states, dtype=float).reshape(-1)[0])
        shape = np.broadcast_shapes(np.shape(r_bar), np.shape(psi))
        return np.full(shape, lambda_0)


@dataclass(frozen=True)
class Glauert(UniformMomentum):
    """Glauert's inflow: the uniform momentum lambda_0 of :class:`UniformMomentum` with his
    linear fore-to-aft gradient, lambda_i = lambda_0 (1 + kappa_x r_bar cos psi),
    kappa_x = tan(chi / 2) (Glauert 1926; Johnson, *Helicopter Theory*, 1980, Sec. 4.2.1,
    Coleman, Feingold & Stempin's value of kappa_x; docs/theory/inflow.md (I23)). psi = 0 is
    aft, so the rear of the disk sees more inflow. Past chi = 90 deg (air rising through the
    disk) the mirror rule of :class:`aero.inflow.PetersHaQuang` keeps kappa_x <= 1."""

    def induced_velocity(
        self, states: ArrayLike, r_bar: ArrayLike, psi: ArrayLike, flight: Flight
    ) -> np.ndarray:
        lambda_0 = float(np.asarray(states, dtype=float).reshape(-1)[0])
        chi = flight.wake_skew_angle(lambda_0)
        kappa = math.tan(0.5 * min(chi, math.pi - chi))
        return lambda_0 * (1.0 + kappa * np.asarray(r_bar, float) * np.cos(psi))
