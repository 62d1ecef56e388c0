"""Three-state dynamic inflow: Pitt-Peters, and the Peters-HaQuang/Chen form for descent.

Inflow (positive down, over Omega R): lambda_i = lambda_0 + lambda_s r_bar sin(psi)
+ lambda_c r_bar cos(psi), states (lambda_0, lambda_s, lambda_c), psi = 0 aft.

Equations in the nondimensional time Omega t (Pitt & Peters, Vertica 5(1), 1981; Peters &
HaQuang, JAHS 33(4), 1988; Chen, NASA TM 102219, 1989; docs/theory/inflow.md (I9)-(I13)):

    M dlambda/d(Omega t) + V L^-1 lambda = {C_T, -C_L, -C_M}                         (I10)

    M = diag(8/(3 pi), 16/(45 pi), 16/(45 pi))        (Pitt & Peters 1981: 128/(75 pi) for M_11)
    L = [[1/2, 0, -15 pi X / 64], [0, 2 (1 + X^2), 0], [15 pi X / 64, 0, 2 (1 - X^2)]]
    V = diag(V_T, V, V),  X = tan(chi / 2)

with V_T, V and chi from the current lambda_m = lambda_0 (aero.inflow.base.Flight, with
the vortex-ring floor of mass_flow_parameters). The forcing is (1/pi) sum_q int L_q
{1, r_bar sin psi_q, r_bar cos psi_q} dr_bar, so -C_L and -C_M are the first moments of the
load (C_L roll positive advancing side down, C_M pitch positive nose up: docs/conventions.md,
(I3)); a load behind the hub drives lambda_c > 0. Signs of the 15 pi / 64 terms differ
between papers; here they are fixed by the physics: the steady gradient is k_x = lambda_c /
lambda_0 = (15 pi / 32) tan(chi / 2) with more inflow at the rear (psi = 0) under thrust
alone (I12).
``state_derivative`` returns d/dt = Omega d/d(Omega t) [1/s].

Skew beyond 90 deg. chi = atan2(mu, lambda) passes 90 deg when the air rises through the
disk (steep descent, autorotation, windmill). Read literally, X = tan(chi/2) > 1 there:
L_33 = 2 (1 - X^2) turns negative and the determinant of the (lambda_0, lambda_c) block,
1 - (1 - (15 pi / 64)^2) X^2, vanishes at X = 1.48 (chi = 112 deg), so L^-1 blows up.

- :class:`PittPeters` keeps the original domain, chi in [0, 90 deg]: beyond it X = 1.
- :class:`PetersHaQuang` uses the Peters-HaQuang/Chen X-form for all chi in [0, 180 deg]
  with the rule X = tan(min(chi, pi - chi) / 2). Rationale: in linear actuator-disk theory
  the acceleration potential is odd in z, so its z-gradient is even, and the normal
  velocity induced on the disk by a wake convected upward at chi equals that of the
  mirror-image wake convected downward at pi - chi; L(chi) = L(pi - chi). X is therefore
  continuous at 90 deg (X = 1 from both sides, L too; only its slope changes sign), the
  gradient keeps more inflow downstream, and at chi = 180 deg (vertical descent) L returns
  to its axial form while V_T, V carry the reversed flow. In the vortex-ring state the mass
  flows are floored (base.mass_flow_parameters), not modelled.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike

from aero.inflow.base import Flight, RotorLoading, mass_flow_parameters, solve_mean_inflow
from aero.inflow.momentum import glauert_inflow

#: M of Peters & HaQuang (1988).
APPARENT_MASS = np.diag([8.0 / (3.0 * math.pi), 16.0 / (45.0 * math.pi), 16.0 / (45.0 * math.pi)])
#: Skew coupling coefficient of Pitt & Peters (1981).
SKEW_COUPLING = 15.0 * math.pi / 64.0


def gain_matrix(x_skew: float) -> np.ndarray:
    """L(X) of the module docstring (Peters & HaQuang 1988, in X = tan(chi / 2)), (I11)."""
    a = SKEW_COUPLING * x_skew
    return np.array(
        [
            [0.5, 0.0, -a],
            [0.0, 2.0 * (1.0 + x_skew**2), 0.0],
            [a, 0.0, 2.0 * (1.0 - x_skew**2)],
        ]
    )


_APPARENT_MASS_DIAGONAL = np.diag(APPARENT_MASS).copy()


def solve_gain(x_skew: float, lam: np.ndarray) -> np.ndarray:
    """L(X)^-1 lambda in closed form: L couples (0, c) only, and its (s, s) entry stands
    alone (the 3 x 3 solve, a hundred times a revolution, cost more than the model)."""
    a = SKEW_COUPLING * x_skew
    d = 2.0 * (1.0 - x_skew**2)
    det = 0.5 * d + a * a  # of [[1/2, -a], [a, d]]
    return np.array(
        [
            (d * lam[0] + a * lam[2]) / det,
            lam[1] / (2.0 * (1.0 + x_skew**2)),
            (0.5 * lam[2] - a * lam[0]) / det,
        ]
    )


@dataclass(frozen=True)
class PittPeters:
    """Pitt-Peters 3-state inflow, skew chi limited to [0, 90 deg] (X <= 1)."""

    n_states: ClassVar[int] = 3
    #: how the states turn with the rotor (mbrotor.aeroelastic.marching_state)
    state_layout: ClassVar[str] = "harmonics"

    def skew_parameter(self, chi: float) -> float:
        """X = tan(chi / 2) with chi clipped to 90 deg (I13)."""
        return math.tan(0.5 * min(chi, 0.5 * math.pi))

    def forcing(self, loading: RotorLoading, flight: Flight) -> np.ndarray:
        """(C_T, -C_L, -C_M) of the loading, the right-hand side of (I10)."""
        c_t, c_l, c_m = loading.coefficients(flight)
        return np.array([c_t, -c_l, -c_m])

    def apparent_mass(self) -> np.ndarray:
        return APPARENT_MASS.copy()

    def gain_matrix(self, flight: Flight, lambda_m: float) -> np.ndarray:
        """L at the skew of the mean inflow lambda_m."""
        return gain_matrix(self.skew_parameter(flight.wake_skew_angle(lambda_m)))

    def mass_flow_matrix(
        self, flight: Flight, lambda_m: float, thrust_coefficient: float
    ) -> np.ndarray:
        """V = diag(V_T, V, V) at the mean inflow lambda_m."""
        v_t, v = mass_flow_parameters(flight, lambda_m, thrust_coefficient)
        return np.diag([v_t, v, v])

    def initial_states(
        self, loading: RotorLoading | None = None, flight: Flight | None = None
    ) -> np.ndarray:
        if loading is None or flight is None:
            return np.zeros(3)
        return self.steady_states(loading, flight)

    def state_derivative(
        self, states: ArrayLike, loading: RotorLoading, flight: Flight
    ) -> np.ndarray:
        lam = np.asarray(states, dtype=float).reshape(3)
        f = self.forcing(loading, flight)
        x_skew = self.skew_parameter(flight.wake_skew_angle(lam[0]))
        v_t, v = mass_flow_parameters(flight, lam[0], f[0])
        # M dlambda/d(Omega t) = f - V L^-1 lambda  (Peters & HaQuang 1988; (I10))
        rate = (f - np.array([v_t, v, v]) * solve_gain(x_skew, lam)) / _APPARENT_MASS_DIAGONAL
        return flight.omega * rate

    def steady_states(self, loading: RotorLoading, flight: Flight) -> np.ndarray:
        f = self.forcing(loading, flight)

        def states(lambda_m):
            gain = self.gain_matrix(flight, lambda_m)
            mass_flow = self.mass_flow_matrix(flight, lambda_m, f[0])
            return gain @ (f / np.diag(mass_flow))  # lambda = L V^-1 f

        lambda_h = math.sqrt(abs(f[0]) / 2.0)
        guess = glauert_inflow(f[0], flight.mu, flight.mu_z)
        lambda_0 = solve_mean_inflow(lambda lm: states(lm)[0], guess, max(lambda_h, 1e-6))
        return states(lambda_0)

    def induced_velocity(
        self, states: ArrayLike, r_bar: ArrayLike, psi: ArrayLike, flight: Flight
    ) -> np.ndarray:
        lam = np.asarray(states, dtype=float).reshape(3)
        r_bar, psi = np.broadcast_arrays(np.asarray(r_bar, float), np.asarray(psi, float))
        return lam[0] + r_bar * (lam[1] * np.sin(psi) + lam[2] * np.cos(psi))


@dataclass(frozen=True)
class PetersHaQuang(PittPeters):
    """The same 3 states with skew up to 180 deg: X = tan(min(chi, pi - chi) / 2)."""

    def skew_parameter(self, chi: float) -> float:
        return math.tan(0.5 * min(chi, math.pi - chi))  # mirror rule (module docstring; (I13))
