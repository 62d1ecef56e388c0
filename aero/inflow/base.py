"""The one inflow interface: flight condition, rotor loading, and the model protocol.

Frames and signs (docs/conventions.md, hub frame H): z up the shaft, x aft; azimuth psi = 0
over the tail (downstream), the rotor turning counter-clockwise about +z. Every model
returns the induced inflow ``lambda_i`` positive *down* through the disk (opposite to the
thrust), normalized by Omega R, at r_bar = r / R. The in-plane free stream blows along +x
(nose to tail), so the wake skews toward psi = 0. Equations: docs/theory/inflow.md; the
labels (I1)... in this package are that page's.

Flight (Glauert's notation; Johnson, *Helicopter Theory*, 1980, Ch. 4): ``mu`` is the
in-plane advance ratio, ``mu_z`` the climb ratio: the hub climbs along +z at mu_z Omega R
relative to the air, i.e. the air crosses the disk downward at mu_z Omega R before any
induction. The total inflow is lambda = mu_z + lambda_m (lambda_m the mean induced inflow),
positive down. A wind-tunnel free stream V (cos alpha_s, 0, sin alpha_s) in H gives
mu = V cos(alpha_s) / (Omega R) and mu_z = -V sin(alpha_s) / (Omega R).

Time: the papers write their equations in the nondimensional time Omega t. Every
``state_derivative`` here returns d(states)/dt in 1/s, i.e. Omega d/d(Omega t), so the
inflow states integrate with the structure in seconds.

Loading: the normal force per span of each blade q at its stations (N/m, positive up
along +z, the thrust direction), normalized in the models by rho Omega^2 R^3 (Peters & He
1995). Rotor coefficients: C_T = T / (rho pi R^2 (Omega R)^2); C_L, C_M the roll and pitch
moments over rho pi R^3 (Omega R)^2 with the hub-load signs of docs/conventions.md (roll
positive advancing side down, pitch positive nose up), so that -C_L and -C_M are the first
moments (1/pi) sum_q int L_q r_bar {sin, cos}(psi_q) dr_bar that drive the 1/rev inflow
(docs/theory/inflow.md (I3)).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

#: Lower bound of the mass-flow parameters V_T and V, as a fraction of lambda_h.
VORTEX_RING_MASS_FLOW_FLOOR = 0.5
#: Absolute lower bound of V_T and V (zero thrust at zero speed).
MIN_MASS_FLOW = 1e-6


@dataclass(frozen=True)
class Flight:
    """Rotor and flight data: ``omega`` [rad/s], ``radius`` [m], ``rho`` [kg/m^3], ratios."""

    omega: float
    radius: float
    rho: float
    mu: float = 0.0
    mu_z: float = 0.0

    def __post_init__(self) -> None:
        for name in ("omega", "radius", "rho"):
            value = float(getattr(self, name))
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"Flight.{name} must be positive and finite, got {value!r}")
            object.__setattr__(self, name, value)
        for name in ("mu", "mu_z"):
            value = float(getattr(self, name))
            if not math.isfinite(value):
                raise ValueError(f"Flight.{name} must be finite, got {value!r}")
            object.__setattr__(self, name, value)
        if self.mu < 0.0:
            raise ValueError("Flight.mu must be >= 0 (the in-plane wind blows along +x)")

    @classmethod
    def from_free_stream(cls, omega, radius, rho, air_velocity) -> Flight:
        """From the air velocity relative to the hub, in H [m/s]; in-plane part along +x."""
        vx, vy, vz = (float(v) for v in air_velocity)
        tip_speed = float(omega) * float(radius)
        if vx < 0.0 or abs(vy) > 1e-9 * max(1.0, abs(vx)):
            raise ValueError("the in-plane free stream must blow along +x (nose to tail)")
        return cls(omega, radius, rho, mu=vx / tip_speed, mu_z=-vz / tip_speed)

    @property
    def tip_speed(self) -> float:
        """Omega R [m/s]."""
        return self.omega * self.radius

    @property
    def load_scale(self) -> float:
        """rho Omega^2 R^3 [N/m], the normalization of the load per span."""
        return self.rho * self.omega**2 * self.radius**3

    def inflow_ratio(self, lambda_m: float) -> float:
        """Total inflow lambda = mu_z + lambda_m, positive down through the disk."""
        return self.mu_z + lambda_m

    def total_velocity(self, lambda_m: float) -> float:
        """V_T = sqrt(mu^2 + lambda^2) (Peters & HaQuang 1988; Peters & He 1995; (I1))."""
        return math.hypot(self.mu, self.inflow_ratio(lambda_m))

    def mass_flow(self, lambda_m: float) -> float:
        """V = (mu^2 + lambda (lambda + lambda_m)) / V_T (Peters & HaQuang 1988; (I1))."""
        lam = self.inflow_ratio(lambda_m)
        v_t = math.hypot(self.mu, lam)
        if v_t == 0.0:
            return 0.0
        return (self.mu**2 + lam * (lam + lambda_m)) / v_t

    def wake_skew_angle(self, lambda_m: float) -> float:
        """chi = atan2(mu, lambda) in [0, pi] from the disk normal, > pi/2 when air rises (I1)."""
        return math.atan2(self.mu, self.inflow_ratio(lambda_m))


def mass_flow_parameters(
    flight: Flight, lambda_m: float, thrust_coefficient: float
) -> tuple[float, float]:
    """(V_T, V) of the finite-state models, bounded below in the vortex-ring state (I2).

    The reference formulas (Flight.total_velocity, Flight.mass_flow) make V vanish at the
    windmill boundary mu_z = -2 lambda_h and turn negative inside the vortex-ring state,
    where momentum theory has no solution. Both are bounded below by
    VORTEX_RING_MASS_FLOW_FLOOR * lambda_h (lambda_h = sqrt(|C_T| / 2)), which caps the mean
    inflow near 2 lambda_h, about the peak of the empirical vortex-ring curve (Johnson 1980,
    Sec. 4.1; see aero.inflow.momentum); the bound is inactive in hover, climb, forward
    flight and the windmill state away from its boundary. The bound is continuous in
    lambda_m, so the right-hand sides stay continuous.
    """
    floor = max(VORTEX_RING_MASS_FLOW_FLOOR * math.sqrt(abs(thrust_coefficient) / 2.0), 0.0)
    floor = max(floor, MIN_MASS_FLOW)
    v_t = max(flight.total_velocity(lambda_m), floor)
    v = max(flight.mass_flow(lambda_m), floor)
    return v_t, v


def _midpoint_widths(r_bar: np.ndarray) -> np.ndarray:
    """Widths of the cells around stations whose boundaries are the midpoints, in [0, 1]."""
    if r_bar.size == 1:
        return np.ones(1)
    edges = np.concatenate(
        [
            [r_bar[0] - 0.5 * (r_bar[1] - r_bar[0])],
            0.5 * (r_bar[1:] + r_bar[:-1]),
            [r_bar[-1] + 0.5 * (r_bar[-1] - r_bar[-2])],
        ]
    )
    edges = np.clip(edges, 0.0, 1.0)
    return np.diff(edges)


@dataclass(frozen=True, eq=False)
class RotorLoading:
    """Normal loads of all blades: arrays (n_blades, n_stations), ``psi`` (n_blades,).

    ``normal_force`` [N/m] is the force per span along +z (the thrust direction) of blade q
    at station i; ``r_bar`` the stations, ``dr_bar`` their quadrature weights (sum over a
    blade approximates int_0^1 dr_bar), ``psi`` the blades' azimuths [rad].
    """

    normal_force: np.ndarray
    r_bar: np.ndarray
    dr_bar: np.ndarray
    psi: np.ndarray

    def __post_init__(self) -> None:
        force = np.atleast_2d(np.asarray(self.normal_force, dtype=float))
        psi = np.atleast_1d(np.asarray(self.psi, dtype=float))
        if psi.ndim != 1 or force.shape[0] != psi.size:
            raise ValueError(
                f"RotorLoading: normal_force has {force.shape[0]} blades, psi has {psi.size}"
            )
        shaped = []
        for name in ("r_bar", "dr_bar"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != force.shape:
                try:
                    value = np.array(np.broadcast_to(value, force.shape))
                except ValueError as err:
                    raise ValueError(
                        f"RotorLoading: r_bar and dr_bar must broadcast to {force.shape}"
                    ) from err
            shaped.append(value)
        r_bar, dr_bar = shaped
        for name, value in (("normal_force", force), ("r_bar", r_bar), ("dr_bar", dr_bar)):
            if not np.isfinite(value).all():
                raise ValueError(f"RotorLoading.{name} must be finite")
        if r_bar.min() < 0.0 or r_bar.max() > 1.0 or dr_bar.min() < 0.0:
            raise ValueError("RotorLoading: r_bar must lie in [0, 1] and dr_bar be >= 0")
        object.__setattr__(self, "normal_force", force)
        object.__setattr__(self, "r_bar", r_bar)
        object.__setattr__(self, "dr_bar", dr_bar)
        object.__setattr__(self, "psi", psi)

    @classmethod
    def unchecked(cls, normal_force, r_bar, dr_bar, psi) -> RotorLoading:
        """From float arrays already of the right shapes and ranges, without the checks (for
        callers whose arrays are correct by construction: a rotor's stations once a step)."""
        loading = object.__new__(cls)
        names = ("normal_force", "r_bar", "dr_bar", "psi")
        for name, value in zip(names, (normal_force, r_bar, dr_bar, psi), strict=True):
            object.__setattr__(loading, name, value)
        return loading

    @classmethod
    def from_blades(cls, normal_force, r_bar, psi, dr_bar=None) -> RotorLoading:
        """From blade loads; ``dr_bar`` defaults to midpoint cells of the stations ``r_bar``."""
        if dr_bar is None:
            r = np.asarray(r_bar, dtype=float)
            if r.ndim != 1:
                raise ValueError("RotorLoading.from_blades: give dr_bar for per-blade stations")
            dr_bar = _midpoint_widths(r)
        return cls(normal_force, r_bar, dr_bar, psi)

    @classmethod
    def from_disk_pressure(
        cls,
        pressure: Callable[[np.ndarray, np.ndarray], ArrayLike],
        flight: Flight,
        n_radial: int = 48,
        n_azimuth: int = 32,
    ) -> RotorLoading:
        """An actuator disk: pressure jump ``pressure(r_bar, psi)`` [Pa], upward positive.

        The disk is sampled by n_azimuth equally spaced "blades", each carrying its sector,
        L_q = p r R (2 pi / n_azimuth), at Gauss points in theta with r_bar = sin(theta), which
        integrates the square-root edge behaviour of the finite-state pressure shapes well.
        """
        t, w = np.polynomial.legendre.leggauss(int(n_radial))
        theta = 0.25 * math.pi * (t + 1.0)
        r_bar = np.sin(theta)
        dr_bar = 0.25 * math.pi * w * np.cos(theta)
        psi = 2.0 * math.pi * np.arange(int(n_azimuth)) / int(n_azimuth)
        p = np.broadcast_to(
            np.asarray(pressure(r_bar[None, :], psi[:, None]), dtype=float),
            (psi.size, r_bar.size),
        )
        force = p * r_bar[None, :] * flight.radius * (2.0 * math.pi / psi.size)
        return cls(force, r_bar, dr_bar, psi)

    @classmethod
    def from_coefficients(
        cls,
        flight: Flight,
        thrust_coefficient: float,
        roll_coefficient: float = 0.0,
        pitch_coefficient: float = 0.0,
        n_radial: int = 24,
        n_azimuth: int = 16,
    ) -> RotorLoading:
        """A disk loading with exactly these C_T, C_L, C_M (for the 3-state models; (I22)).

        It uses the Pitt-Peters pressure shapes (Pitt & Peters 1981): Delta p / (rho (Omega
        R)^2) = nu (1.5 C_T - 7.5 C_L r_bar sin psi - 7.5 C_M r_bar cos psi), nu = sqrt(1 -
        r_bar^2), the first Legendre pressure modes, which a Peters-He model sees as the
        (0,1), (1,2) forcing only.
        """
        q = flight.rho * flight.tip_speed**2

        def pressure(r, psi):
            nu = np.sqrt(np.clip(1.0 - r * r, 0.0, None))
            shape = 1.5 * thrust_coefficient - 7.5 * r * (
                roll_coefficient * np.sin(psi) + pitch_coefficient * np.cos(psi)
            )
            return q * nu * shape

        return cls.from_disk_pressure(pressure, flight, n_radial, n_azimuth)

    def normalized(self, flight: Flight) -> np.ndarray:
        """Load per span over rho Omega^2 R^3 (Peters & He 1995), (n_blades, n_stations)."""
        return self.normal_force / flight.load_scale

    def thrust(self, flight: Flight) -> float:
        """Rotor thrust T [N] along +z."""
        return float(np.sum(self.normal_force * self.dr_bar) * flight.radius)

    def coefficients(self, flight: Flight) -> tuple[float, float, float]:
        """(C_T, C_L, C_M): thrust, roll (advancing side down +), pitch (nose up +) (I3);
        kept for the last flight asked (a model asks for them at every state derivative)."""
        memo = self.__dict__.get("_coefficients")
        if memo is not None and memo[0] is flight:
            return memo[1]
        value = self._coefficients_of(flight)
        object.__setattr__(self, "_coefficients", (flight, value))
        return value

    def _coefficients_of(self, flight: Flight) -> tuple[float, float, float]:
        load = self.normalized(flight) * self.dr_bar
        c_t = float(np.sum(load)) / math.pi  # C_T = (1/pi) sum_q int L_q dr_bar
        moment_arm = load * self.r_bar
        # M_x = +sum y F_z (advancing side up), M_y = -sum x F_z (nose up); y = r sin, x = r cos
        c_l = -float(np.sum(moment_arm * np.sin(self.psi)[:, None])) / math.pi
        c_m = -float(np.sum(moment_arm * np.cos(self.psi)[:, None])) / math.pi
        return c_t, c_l, c_m


@runtime_checkable
class InflowModel(Protocol):
    """What every inflow model provides; states are a 1-D float array of n_states."""

    n_states: int

    def initial_states(
        self, loading: RotorLoading | None = None, flight: Flight | None = None
    ) -> np.ndarray:
        """Zeros, or the steady states when loading and flight are given."""
        ...

    def state_derivative(
        self, states: ArrayLike, loading: RotorLoading, flight: Flight
    ) -> np.ndarray:
        """d(states)/dt [1/s] under the given loading."""
        ...

    def steady_states(self, loading: RotorLoading, flight: Flight) -> np.ndarray:
        """The states solving the steady equations directly."""
        ...

    def induced_velocity(
        self, states: ArrayLike, r_bar: ArrayLike, psi: ArrayLike, flight: Flight
    ) -> np.ndarray:
        """lambda_i (positive down, over Omega R) at (r_bar, psi), broadcast together."""
        ...


def solve_mean_inflow(
    update: Callable[[float], float], guess: float, scale: float, tol: float = 1e-12
) -> float:
    """Root of lambda_m = update(lambda_m): Newton with a secant slope, then bracketing.

    ``scale`` sets the step limit and the bracket search (a typical lambda, e.g. lambda_h).
    """
    from scipy.optimize import brentq

    scale = max(abs(scale), 1e-8)

    def residual(x):
        return x - update(x)

    x = float(guess)
    r = residual(x)
    for _ in range(60):
        dx = 1e-7 * max(abs(x), scale)
        slope = (residual(x + dx) - r) / dx
        if not math.isfinite(slope) or abs(slope) < 1e-12:
            break
        step = -r / slope
        step = max(-scale, min(scale, step))
        x += step
        r = residual(x)
        if abs(step) <= tol * max(abs(x), scale) and abs(r) <= 1e3 * tol * scale:
            return x
    # fall back: bracket a sign change around the guess and bisect
    lo, hi = float(guess) - scale, float(guess) + scale
    for _ in range(60):
        if residual(lo) * residual(hi) < 0.0:
            return brentq(residual, lo, hi, xtol=tol * scale, rtol=1e-15, maxiter=200)
        lo, hi = lo - scale, hi + scale
        scale *= 1.5
    raise RuntimeError("mean inflow: no solution found")
