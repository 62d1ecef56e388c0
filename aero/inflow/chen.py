"""Chen's wind-axes form of the Peters-HaQuang 3-state inflow, through wake skew 180 deg.

Chen (NASA TM 102219, 1989; Vertica 14(2), 1990) writes the Peters-HaQuang model (Peters &
HaQuang, JAHS 33(4), 1988; Gaonkar & Peters 1988) in wind axes, dimensionally:

    [tau] d/dt (v0, v1s, v1c) + (v0, v1s, v1c) = [L] (T, L_aero, M_aero)             (D1)

with v(r_bar, psi_w) = v0 + r_bar (v1s sin psi_w + v1c cos psi_w) [m/s, positive down] and
psi_w = psi - beta the azimuth from the in-plane wind (beta its direction in H, from +x toward
+y: crosswind gusts turn it). Equations, limits and sources: docs/theory/inflow_descent.md;
the labels (D1)... are that page's.

Here [L] = L_hat V^-1 / (rho pi R^3) and [tau] = [L] [M] (D2)-(D4), in the moment signs of
docs/conventions.md (roll advancing side down, pitch nose up), so that
M = diag(8 / (3 pi C0), -16/(45 pi), -16/(45 pi)): Chen's moment forcing carries the sign
that Peters-HaQuang put on the states. The cos chi form of L_hat is rewritten in
X = tan(chi / 2) (1 + cos chi = 2 / (1 + X^2)), and X is the mirrored half-angle tangent

    X = sin chi / (1 + |cos chi|) = mu / (V_T + |lambda|)                            (D5)

equal to tan(chi / 2) up to 90 deg and to tan((pi - chi) / 2) beyond: the literal X and
1 / (1 + cos chi) grow like 1 / mu and 1 / mu^2 toward 180 deg and the literal L makes tau
singular at chi = 111.8 deg (an unstable mode beyond), while (D5) keeps every term finite,
continuous at 90 deg (X = 1 from both sides) and at 180 deg equal to the axial one (X = 0).
V_T is floored (aero.inflow.base.mass_flow_parameters), which also makes X continuous at the
origin mu = lambda = 0 (axial ideal autorotation).

Descent (D6)-(D8): the thrust mode's mass flow V_T is blended, with the weight w of
aero.inflow.momentum.descent_weight, into the V_e for which the empirical vortex-ring curve
(aero.inflow.momentum.axial_induced_ratio) is the steady solution, so in axial descent the
steady v0 follows momentum theory outside the vortex-ring and turbulent-wake states and the
empirical curve inside them.

Five states (D10): v2s, v2c, the coefficients of r_bar^2 {sin, cos} 2 psi_w, driven by the
second load moments, with the apparent mass of the Peters-He (m, n) = (2, 3) mode and the
2/rev rows and columns of the Peters-He (1, 1, 1) gain at the same skew X (Peters & He 1995,
(I19)): the 2/rev self-terms Gamma (1 +- X^4) and the couplings with harmonics 0 and 1, which
keep [tau] regular at 90 deg; harmonics 0 and 1 among themselves stay Chen's (D3).

States are the hub-axis components (v0, v1s, v1c[, v2s, v2c]) in m/s: the wind-axis
equations are rotated to H at every evaluation, so a turning wind needs no extra term, and the
states stay continuous when the rotor speed changes (autorotation). ``state_derivative``
returns m/s^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from aero.inflow.base import (
    MIN_MASS_FLOW,
    Flight,
    RotorLoading,
    mass_flow_parameters,
    solve_mean_inflow,
)
from aero.inflow.momentum import (
    axial_induced_ratio,
    descent_weight,
    flow_state,
    mean_induced_inflow,
)
from aero.inflow.peters_he import PetersHe, h_coefficient, radial_shapes
from aero.inflow.pitt_peters import APPARENT_MASS, SKEW_COUPLING

#: phi_3^2 = c r_bar^2 of Peters & He (1995): c^2 = 105 / 8.
_SHAPE_2 = float(radial_shapes(2, 3, 1.0)[3])
#: Apparent mass of the (2, 3) mode, (2 / pi) H_3^2 = 16 / (15 pi).
_MASS_2 = 2.0 / math.pi * h_coefficient(3, 2)
#: The Peters-He model whose 2/rev rows and columns the 5 states take (D10); its states
#: (cosine (0,1), (1,2), (2,3), sine (1,2), (2,3)) in the order (0, 1s, 1c, 2s, 2c) here
_PETERS_HE_5 = PetersHe((1, 1, 1), mass_flow_side="pressure")  # V scales the forcing, as (D3)
_HE_ORDER = [0, 3, 1, 4, 2]
#: lambda = S_v alpha (phi_1^0 = sqrt 3, phi_2^1 = sqrt(15/2) r_bar, phi_3^2 = c r_bar^2) and
#: tau = S_f (C_T, C_L, C_M, C_2s, C_2c) (Peters-He (I20); C_L, C_M minus the sine and cosine
#: moments, (I3))
_STATE_SHAPE = np.array([math.sqrt(3.0), math.sqrt(7.5), math.sqrt(7.5), _SHAPE_2, _SHAPE_2])
_FORCING_SHAPE = np.array(
    [0.5 * math.sqrt(3.0), -math.sqrt(7.5), -math.sqrt(7.5), _SHAPE_2, _SHAPE_2]
)


@dataclass(frozen=True)
class CrosswindFlight(Flight):
    """A Flight whose in-plane wind blows toward ``wind_azimuth`` [rad] in H (0: along +x).

    ``mu`` is the in-plane speed ratio (its magnitude). Models other than :class:`Chen`
    read only mu and mu_z, i.e. they take the wind along +x.
    """

    wind_azimuth: float = 0.0

    def __post_init__(self) -> None:
        super().__post_init__()
        value = float(self.wind_azimuth)
        if not math.isfinite(value):
            raise ValueError(f"CrosswindFlight.wind_azimuth must be finite, got {value!r}")
        object.__setattr__(self, "wind_azimuth", value)

    @classmethod
    def from_free_stream(cls, omega, radius, rho, air_velocity) -> CrosswindFlight:
        """From the air velocity relative to the hub in H [m/s], in any in-plane direction."""
        vx, vy, vz = (float(v) for v in air_velocity)
        tip_speed = float(omega) * float(radius)
        beta = math.atan2(vy, vx) if (vx or vy) else 0.0
        return cls(
            omega,
            radius,
            rho,
            mu=math.hypot(vx, vy) / tip_speed,
            mu_z=-vz / tip_speed,
            wind_azimuth=beta,
        )


def wind_azimuth(flight: Flight) -> float:
    """beta of the flight: CrosswindFlight.wind_azimuth, 0 for a plain Flight."""
    return float(getattr(flight, "wind_azimuth", 0.0))


def rotate_harmonics(values: ArrayLike, angle: float) -> np.ndarray:
    """(a0, s1, c1[, s2, c2]) into axes turned by ``angle``: harmonic m by m angle (D9).

    s' = s cos(m angle) - c sin(m angle), c' = c cos(m angle) + s sin(m angle): hub to wind
    axes with angle = beta, back with -beta. Inflow states and the load moments (C_L, C_M are
    minus the sine and cosine moments) turn alike.
    """
    out = np.array(values, dtype=float)
    for m, at in ((1, 1), (2, 3)):
        if out.size > at:
            c, s = math.cos(m * angle), math.sin(m * angle)
            sine, cosine = out[at], out[at + 1]
            out[at], out[at + 1] = sine * c - cosine * s, cosine * c + sine * s
    return out


def skew_tangent(mu: float, inflow_ratio: float, total_velocity: float) -> float:
    """X = mu / (V_T + |lambda|), the mirrored tan(chi / 2) in [0, 1] (D5)."""
    denominator = total_velocity + abs(inflow_ratio)
    return min(mu / denominator, 1.0) if denominator > 0.0 else 0.0


def empirical_mass_flow(mu_z: float, lambda_m: float) -> float:
    """V_e with C_T = 2 lambda_m V_e on the axial empirical curve, positive thrust (D8).

    For mu_z < 0 < lambda_m: x solves E(x) / x = lambda_m / mu_z (E(x) / x decreases
    monotonically on x < 0, from 0 at -inf to -inf at 0), lambda_h = lambda_m / E(x) and
    V_e = lambda_h^2 / lambda_m = lambda_m / E(x)^2. Where the induced flow opposes the
    thrust (lambda_m <= 0) it is the total flow |mu_z + lambda_m|, its limit at lambda_m = 0.
    """
    if mu_z >= 0.0:
        raise ValueError(f"empirical_mass_flow: needs descent (mu_z < 0), got mu_z = {mu_z!r}")
    if lambda_m <= 0.0:
        return max(abs(mu_z + lambda_m), MIN_MASS_FLOW)
    ratio = lambda_m / mu_z

    def residual(x):
        return axial_induced_ratio(x) - ratio * x  # +1 at x = 0, -> -inf as x -> -inf

    lower = -2.0
    while residual(lower) > 0.0:
        lower *= 2.0
    x = brentq(residual, lower, 0.0, xtol=1e-15, rtol=1e-14, maxiter=200)
    return max(lambda_m / axial_induced_ratio(x) ** 2, MIN_MASS_FLOW)  # lambda_h = lambda_m / E


def mass_flows(flight: Flight, lambda_m: float, thrust_coefficient: float) -> tuple[float, float]:
    """(V*, V): thrust-mode and moment-mode mass flows over Omega R (D6)-(D8).

    V_T, V of (I1) with the floor (I2); in low-speed descent V* = (1 - w) V_T + w V_e with w
    of (I7) (aero.inflow.momentum.descent_weight) and V_e of :func:`empirical_mass_flow`.
    Negative thrust mirrors the signs of mu_z and lambda_m.
    """
    v_t, v = mass_flow_parameters(flight, lambda_m, thrust_coefficient)
    if thrust_coefficient == 0.0:
        return v_t, v
    sign = math.copysign(1.0, thrust_coefficient)
    lambda_h = math.sqrt(abs(thrust_coefficient) / 2.0)
    weight = descent_weight(sign * flight.mu_z / lambda_h, flight.mu / lambda_h)
    if weight > 0.0:
        v_e = empirical_mass_flow(sign * flight.mu_z, sign * lambda_m)
        v_t = (1.0 - weight) * v_t + weight * v_e
    return v_t, v


def gain_matrix(x_skew: float, v_thrust: float, v_mass: float, n_states: int = 3) -> np.ndarray:
    """Chen's L over Omega R, wind axes, forcing (C_T, C_L, C_M[, C_2s, C_2c]) (D3), (D10)."""
    k = SKEW_COUPLING * x_skew
    gain = np.zeros((n_states, n_states))
    if n_states == 5:  # the 2/rev rows and columns of Peters-He (1, 1, 1)   (D10)
        flows = np.array([v_thrust] + [v_mass] * 4)
        lc, ls = _PETERS_HE_5.skewed_gains(x_skew)
        he = np.zeros((5, 5))
        he[:3, :3], he[3:, 3:] = lc, ls
        he = he[np.ix_(_HE_ORDER, _HE_ORDER)]  # to (0, 1s, 1c, 2s, 2c)
        gain[:] = _STATE_SHAPE[:, None] * he / flows[None, :] * _FORCING_SHAPE[None, :] / 2.0
    gain[:3, :3] = 0.0  # harmonics 0 and 1: Chen's own (D3)
    gain[0, 0] = 0.5 / v_thrust  # R / (2 v_T)
    gain[0, 2] = k / v_mass  # 15 pi tan(chi/2) / (64 v_m)
    gain[1, 1] = -2.0 * (1.0 + x_skew**2) / v_mass  # -4 / (v_m (1 + cos chi))
    gain[2, 0] = k / v_thrust  # 15 pi tan(chi/2) / (64 v_T)
    gain[2, 2] = -2.0 * (1.0 - x_skew**2) / v_mass  # -4 cos chi / (v_m (1 + cos chi))
    return gain


def apparent_mass(n_states: int = 3, apparent_mass_factor: float = 1.0) -> np.ndarray:
    """M of [tau] = [L] [M] in Chen's moment signs (D4), (D10)."""
    diagonal = [
        APPARENT_MASS[0, 0] / apparent_mass_factor,
        -APPARENT_MASS[1, 1],
        -APPARENT_MASS[2, 2],
    ]
    if n_states == 5:
        diagonal += [2.0 * _MASS_2 / _SHAPE_2**2] * 2  # tau_2 = M_23 Gamma / V
    return np.diag(diagonal)


@dataclass(frozen=True)
class Chen:
    """Chen's 3-state (or 5-state) inflow, skew 0 to 180 deg; states in m/s, hub axes.

    ``apparent_mass_factor`` is C0 of tau_11 = 4 R / (3 pi v_T C0); 1 gives the
    Peters-HaQuang M_11 = 8 / (3 pi).
    """

    n_states: int = 3
    #: how the states turn with the rotor (mbrotor.aeroelastic.marching_state)
    state_layout: ClassVar[str] = "harmonics"
    apparent_mass_factor: float = 1.0

    def __post_init__(self) -> None:
        if self.n_states not in (3, 5):
            raise ValueError(f"Chen.n_states must be 3 or 5, got {self.n_states!r}")
        c0 = float(self.apparent_mass_factor)
        if not (math.isfinite(c0) and c0 > 0.0):
            raise ValueError(f"Chen.apparent_mass_factor must be positive and finite, got {c0!r}")
        object.__setattr__(self, "apparent_mass_factor", c0)

    # -- wind-axis pieces, nondimensional ----------------------------------------------
    def forcing(self, loading: RotorLoading, flight: Flight) -> np.ndarray:
        """(C_T, C_L, C_M[, C_2s, C_2c]) in wind axes (D10): C_T, C_L, C_M of (I3), and
        C_2 = (1/pi) sum_q int L_q r_bar^2 {sin, cos}(2 psi_q) dr_bar."""
        c_t, c_l, c_m = loading.coefficients(flight)
        hub = [c_t, c_l, c_m]
        if self.n_states == 5:
            load = loading.normalized(flight) * loading.dr_bar * loading.r_bar**2
            two_psi = 2.0 * loading.psi[:, None]
            hub += [
                float(np.sum(load * np.sin(two_psi))) / math.pi,
                float(np.sum(load * np.cos(two_psi))) / math.pi,
            ]
        return rotate_harmonics(hub, wind_azimuth(flight))

    def matrices(
        self, flight: Flight, lambda_m: float, thrust_coefficient: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """(tau, L) over 1/Omega and Omega R at the mean inflow lambda_m, wind axes (D2)-(D5)."""
        v_thrust, v_mass = mass_flows(flight, lambda_m, thrust_coefficient)
        v_total, _ = mass_flow_parameters(flight, lambda_m, thrust_coefficient)
        x_skew = skew_tangent(flight.mu, flight.inflow_ratio(lambda_m), v_total)
        gain = gain_matrix(x_skew, v_thrust, v_mass, self.n_states)
        return gain @ apparent_mass(self.n_states, self.apparent_mass_factor), gain

    def _forcing_scales(self, flight: Flight) -> np.ndarray:
        """(T, L, M, Q_2s, Q_2c) per coefficient: rho pi R^(2, 3, 3, 4, 4) (Omega R)^2."""
        powers = np.array([2, 3, 3, 4, 4][: self.n_states])
        return math.pi * flight.rho * flight.radius**powers * flight.tip_speed**2

    def time_constants(
        self, states: ArrayLike, loading: RotorLoading, flight: Flight
    ) -> np.ndarray:
        """Chen's [tau] [s], wind axes, at the given states (D2)."""
        s = self._states(states)
        tau, _ = self.matrices(flight, s[0] / flight.tip_speed, loading.coefficients(flight)[0])
        return tau / flight.omega

    def dimensional_gain_matrix(
        self, states: ArrayLike, loading: RotorLoading, flight: Flight
    ) -> np.ndarray:
        """Chen's [L] [m/s per N, N m, N m^2] from (T, L_aero, M_aero[, Q_2s, Q_2c]) (D3)."""
        s = self._states(states)
        _, gain = self.matrices(flight, s[0] / flight.tip_speed, loading.coefficients(flight)[0])
        return gain * flight.tip_speed / self._forcing_scales(flight)[None, :]

    # -- the InflowModel protocol --------------------------------------------------------
    def _states(self, states: ArrayLike) -> np.ndarray:
        s = np.asarray(states, dtype=float).reshape(-1)
        if s.size != self.n_states:
            raise ValueError(f"Chen: expected {self.n_states} states, got {s.size}")
        return s

    def initial_states(
        self, loading: RotorLoading | None = None, flight: Flight | None = None
    ) -> np.ndarray:
        if loading is None or flight is None:
            return np.zeros(self.n_states)
        return self.steady_states(loading, flight)

    def state_derivative(
        self, states: ArrayLike, loading: RotorLoading, flight: Flight
    ) -> np.ndarray:
        beta = wind_azimuth(flight)
        lam = rotate_harmonics(self._states(states) / flight.tip_speed, beta)  # wind axes
        f = self.forcing(loading, flight)
        tau, gain = self.matrices(flight, lam[0], f[0])
        rate = np.linalg.solve(tau, gain @ f - lam)  # [tau] v' = [L] F - v   (D1)
        return flight.omega * flight.tip_speed * rotate_harmonics(rate, -beta)

    def steady_states(self, loading: RotorLoading, flight: Flight) -> np.ndarray:
        f = self.forcing(loading, flight)

        def states(lambda_m):
            return self.matrices(flight, lambda_m, f[0])[1] @ f  # v = [L] F

        lambda_h = math.sqrt(abs(f[0]) / 2.0)
        guess = mean_induced_inflow(f[0], flight.mu, flight.mu_z)
        lambda_0 = solve_mean_inflow(lambda lm: states(lm)[0], guess, max(lambda_h, 1e-6))
        return flight.tip_speed * rotate_harmonics(states(lambda_0), -wind_azimuth(flight))

    def induced_velocity(
        self, states: ArrayLike, r_bar: ArrayLike, psi: ArrayLike, flight: Flight
    ) -> np.ndarray:
        s = self._states(states) / flight.tip_speed
        r_bar, psi = np.broadcast_arrays(np.asarray(r_bar, float), np.asarray(psi, float))
        out = s[0] + r_bar * (s[1] * np.sin(psi) + s[2] * np.cos(psi))
        if self.n_states == 5:
            out = out + r_bar**2 * (s[3] * np.sin(2.0 * psi) + s[4] * np.cos(2.0 * psi))
        return out

    def flow_state(self, states: ArrayLike, loading: RotorLoading, flight: Flight) -> str:
        """The working state (aero.inflow.momentum.flow_state) at the uniform state v0."""
        c_t = loading.coefficients(flight)[0]
        return flow_state(c_t, flight.mu, flight.mu_z, self._states(states)[0] / flight.tip_speed)
