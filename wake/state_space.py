"""A state-space free-vortex wake: the tip vortices by the method of lines (Celi).

Longer than 600 lines because f(t, x, boundary) and its analytic Jacobian (the numba kernel)
must see the same segments, tip vortex and near wake alike: they share one segment table.

Each blade b trails one tip vortex, held as N markers at fixed wake ages zeta_j = j dzeta,
j = 1..N; marker 0 is the blade tip, a boundary condition given at every time. The wake
transport equation (Bhagwat & Leishman, JAHS 46(1), 2001; docs/theory/state_space_wake.md)

    dr/dpsi + dr/dzeta = V(r, t) / Omega,       psi = Omega t,                        (S1)

with the wake-age derivative replaced by a finite-difference operator D = [d0 | A] on the
markers (the method of lines, Celi, "State-space representation of vortex wakes by the method
of lines", JAHS 50(2), 2005) becomes the ODE system, in the hub frame H (markers move with the
local air velocity: free stream plus induced),

    dr/dt = -Omega (A r + d0 r_tip) + V_inf + V_ind(r, Gamma),                        (S2)
    dGamma/dt = -Omega (A Gamma + d0 Gamma_tip),                                      (S3)

(S3) carrying the tip vortex's circulation out from the blade's (Gamma_tip, the peak bound
circulation) the same way. The state x = [r (Nb, N, 3), Gamma (Nb, N)] flattened;
:func:`state_derivative` is f(t, x, boundary), pure; :func:`step` is one fixed step of RK4
or Heun with the boundary given as a function of time.

Segment j of a blade runs from marker j to j+1 (j = 0..N-1, young to old) with the mean
circulation of its ends, a Vatistas core (Vatistas, Kozel & Mih 1991) of radius
r_c = sqrt(r_c0^2 + 4 alpha delta nu t) at its age t = (j + 1/2) dzeta / Omega
(:class:`wake.vortex_core.CoreGrowth`; delta = 1 laminar, or Squire's 1 + a1 |Gamma| / nu).
Induced velocities are the Biot-Savart sum of :mod:`wake.biot_savart` over all segments.

Near wake (S14). A boundary that carries the blades' lifting lines (``WakeBoundary.lines``:
the quarter-chord edges now and at the K = near_wake / dzeta youngest ages, ``rings``: their
bound circulations) gets the near-wake vortex lattice of :mod:`wake.rotor_wake` behind each
blade, eqs. (N1)-(N3) there: bound, shed and trailed lines, line k carried so that its tip
lies on marker k (:func:`wake.rotor_wake.carried_lines`), core ``near_core_radius``; the tip
vortex's own segments then start at marker K, where the sheet has rolled up into it (the
free wake's split, Bagai & Leishman 1995). A boundary without lines is Celi's tip vortex
alone, released at the tip. The markers stay the states: the lattice is a function of the
markers and the boundary, so f(t, x, boundary) stays pure.

Operators (rows j = 1..N, h = dzeta), ``scheme``:

    backward1:  (r_j - r_{j-1}) / h                                          first order (S4)
    backward2:  (3 r_j - 4 r_{j-1} + r_{j-2}) / (2 h), row 1 backward1       second order (S5)
    biased3:    (2 r_{j+1} + 3 r_j - 6 r_{j-1} + r_{j-2}) / (6 h),           third order  (S6)
                row 1 central (r_2 - r_0) / (2 h), row N backward2

The first two are lower triangular, so the eigenvalues of -Omega A are -Omega/h (S4) and
-Omega/h, -3 Omega/(2h) (S5). Fixed-step stability (von Neumann, the operator's symbol
-nu s(theta), nu = Omega dt / dzeta, inside the integrator's region; :func:`stability_limit`):
RK4 nu <= 1.39 (S4), 0.69 (S5), 1.74 (S6); Heun 0.99, 0.49, 0.87.

Linearization (:func:`jacobian`): df/dx analytic (transport, circulation and the Biot-Savart
gradients of a numba kernel) or by central differences, checked against each other on request;
in a frame turning at ``frame_rate`` about +z (the blade-fixed frame of a hovering rotor, where
its wake is an equilibrium) the position rows gain -frame_rate e_z x.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numba import njit, prange

from wake.biot_savart import induced_velocity
from wake.rotor_wake import carried_lines, lattice_segments, turned
from wake.vortex_core import ISA_KINEMATIC_VISCOSITY, CoreGrowth, eddy_viscosity

SCHEMES = ("backward1", "backward2", "biased3")
INTEGRATORS = ("rk4", "heun")


@dataclass(frozen=True)
class StateSpaceWakeSettings:
    """Tip-vortex wake of ``n_blades`` blades turning at ``omega`` (rad/s) about +z of H.

    dzeta: marker spacing in wake age (rad); wake_age: how long markers are followed (s;
    0.5 s in Celi's study), rounded to whole dzeta; core_radius: r_c0 (m); a1: Squire's
    eddy-viscosity coefficient (0: laminar, delta = 1); n_vatistas: core exponent; scheme:
    the wake-age operator (module text); integrator: "rk4" or "heun"; dt: the fixed time step
    of :func:`march` (s), by default dzeta / omega divided by the fewest whole substeps that
    are stable (:func:`stability_limit`; one for biased3 and backward1 with RK4); near_wake:
    the near-wake lattice's extent (rad, rounded to whole dzeta, at least one; 0: none) used
    with boundaries that carry lifting lines (module text); near_core_radius: its core (m).
    """

    n_blades: int
    omega: float
    dzeta: float
    core_radius: float
    wake_age: float = 0.5
    a1: float = 0.0
    kinematic_viscosity: float = ISA_KINEMATIC_VISCOSITY
    n_vatistas: float = 2.0
    scheme: str = "biased3"
    integrator: str = "rk4"
    dt: float | None = None
    near_wake: float = math.radians(30.0)
    near_core_radius: float = 0.02

    def __post_init__(self):
        if int(self.n_blades) != self.n_blades or self.n_blades < 1:
            raise ValueError(f"n_blades must be a whole number >= 1, got {self.n_blades!r}")
        for name in (
            "omega",
            "dzeta",
            "core_radius",
            "wake_age",
            "kinematic_viscosity",
            "near_core_radius",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if not (math.isfinite(self.a1) and self.a1 >= 0.0):
            raise ValueError(f"a1 must be >= 0, got {self.a1!r}")
        if not (math.isfinite(self.n_vatistas) and self.n_vatistas > 0.0):
            raise ValueError(f"n_vatistas must be positive, got {self.n_vatistas!r}")
        if self.scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {SCHEMES}, got {self.scheme!r}")
        if self.integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {INTEGRATORS}, got {self.integrator!r}")
        if self.n_markers < 3:
            raise ValueError(
                f"wake_age {self.wake_age!r} s holds {self.n_markers} markers at dzeta "
                f"{self.dzeta!r} rad; need at least 3"
            )
        if not (math.isfinite(self.near_wake) and self.near_wake >= 0.0):
            raise ValueError(f"near_wake must be an angle >= 0 (rad), got {self.near_wake!r}")
        if self.n_markers < self.near_steps + 3:
            raise ValueError(
                f"wake_age {self.wake_age!r} s holds {self.n_markers} markers, too few for a "
                f"near wake of {self.near_steps} ages (near_wake {self.near_wake!r} rad)"
            )
        if self.dt is None:  # dzeta / Omega, or the largest whole fraction of it that is stable
            limit = stability_limit(self.scheme, self.integrator)
            object.__setattr__(self, "dt", self.dzeta / self.omega / math.ceil(1.0 / limit - 1e-9))
        elif not (math.isfinite(self.dt) and self.dt > 0.0):
            raise ValueError(f"dt must be a positive time step (s), got {self.dt!r}")
        check_step(self, self.dt)

    @property
    def n_markers(self) -> int:
        """N, markers per blade (the tip, marker 0, is not a state)."""
        return round(self.wake_age * self.omega / self.dzeta)

    @property
    def near_steps(self) -> int:
        """K, the near wake's ages (0: none)."""
        return max(1, round(self.near_wake / self.dzeta)) if self.near_wake > 0.0 else 0

    @property
    def revolutions(self) -> float:
        """Wake length followed, in rotor revolutions."""
        return self.n_markers * self.dzeta / (2.0 * math.pi)

    @property
    def n_states(self) -> int:
        return 4 * self.n_blades * self.n_markers

    def wake_ages(self) -> np.ndarray:
        """zeta_j = j dzeta (rad), j = 0..N (0: the tip)."""
        return self.dzeta * np.arange(self.n_markers + 1)


@dataclass(frozen=True)
class WakeBoundary:
    """What the wake takes from the rotor at one time: tip (Nb, 3) the blade tips (m),
    gamma (Nb,) the tip vortices' circulation at release (m^2/s), free_stream (3,) (m/s);
    for a near wake (module text) lines (Nb, K+1, S+1, 3) the lifting lines' edges now and
    k dzeta of age ago (newest first, lines[:, 0, -1] the tips) and rings (Nb, K, S) their
    bound circulations (m^2/s); None: the tip vortex alone."""

    tip: np.ndarray
    gamma: np.ndarray
    free_stream: np.ndarray = field(default_factory=lambda: np.zeros(3))
    lines: np.ndarray | None = None
    rings: np.ndarray | None = None

    def __post_init__(self):
        tip = np.asarray(self.tip, float)
        if tip.ndim != 2 or tip.shape[1] != 3:
            raise ValueError(f"tip must have shape (Nb, 3), got {tip.shape}")
        gamma = np.broadcast_to(np.asarray(self.gamma, float), (tip.shape[0],)).copy()
        free = np.asarray(self.free_stream, float).reshape(3)
        object.__setattr__(self, "tip", tip)
        object.__setattr__(self, "gamma", gamma)
        object.__setattr__(self, "free_stream", free)
        if (self.lines is None) != (self.rings is None):
            raise ValueError("lines and rings of a wake boundary go together (both or neither)")
        if self.lines is None:
            return
        lines, rings = np.asarray(self.lines, float), np.asarray(self.rings, float)
        nb = tip.shape[0]
        if lines.ndim != 4 or lines.shape[0] != nb or lines.shape[1] < 2 or lines.shape[3] != 3:
            raise ValueError(f"lines must have shape ({nb}, K+1, S+1, 3), got {lines.shape}")
        k, e = lines.shape[1] - 1, lines.shape[2]
        if rings.shape != (nb, k, e - 1):
            raise ValueError(f"rings must have shape {(nb, k, e - 1)}, got {rings.shape}")
        if not np.abs(lines[:, 0, -1] - tip).max() <= 1e-9 * (1.0 + np.abs(tip).max()):
            raise ValueError("the tips must be the lifting lines' tip edges, lines[:, 0, -1]")
        object.__setattr__(self, "lines", lines)
        object.__setattr__(self, "rings", rings)

    @property
    def near_steps(self) -> int:
        """K of the lines (0: no near wake)."""
        return 0 if self.lines is None else self.lines.shape[1] - 1


def lifting_line_boundary(edges, bound, settings: StateSpaceWakeSettings, free_stream=(0, 0, 0)):
    """The boundary of blades whose lifting lines ``edges`` (Nb, S+1, 3) turn rigidly about
    +z at Omega with the bound circulation ``bound`` (Nb, S) held: the history is the lines
    turned back by each age; the tip strength is the signed peak of ``bound``."""
    edges, bound = np.asarray(edges, float), np.asarray(bound, float)
    ages = settings.wake_ages()[: settings.near_steps + 1]
    lines = np.stack([turned(edges, -a) for a in ages], axis=1)
    rings = np.repeat(bound[:, None], settings.near_steps, axis=1)
    peak = bound[np.arange(len(bound)), np.argmax(np.abs(bound), axis=1)]
    return WakeBoundary(edges[:, -1], peak, free_stream, lines, rings)


Boundary = Callable[[float], WakeBoundary]


# ---------------------------------------------------------------------------- operator


@lru_cache(maxsize=32)
def _difference_matrix(n: int, dzeta: float, scheme: str) -> np.ndarray:
    """D (n, n+1): d/dzeta at markers 1..n from markers 0..n, (S4)-(S6)."""
    d = np.zeros((n, n + 1))
    for j in range(1, n + 1):
        row = d[j - 1]
        if scheme == "backward1" or (scheme == "backward2" and j == 1):
            row[j - 1 : j + 1] = (-1.0, 1.0)  # (S4)
        elif scheme == "backward2" or (scheme == "biased3" and j == n):
            row[j - 2 : j + 1] = (0.5, -2.0, 1.5)  # (S5)
        elif j == 1:
            row[0], row[2] = -0.5, 0.5  # central closure of (S6)
        else:
            row[j - 2 : j + 2] = (1.0 / 6.0, -1.0, 0.5, 1.0 / 3.0)  # (S6)
    d /= dzeta
    d.flags.writeable = False
    return d


def transport_operator(settings: StateSpaceWakeSettings) -> tuple[np.ndarray, np.ndarray]:
    """(A (N, N), d0 (N,)): dr/dzeta at the markers = A r + d0 r_tip (per rad), (S4)-(S6)."""
    d = _difference_matrix(settings.n_markers, float(settings.dzeta), settings.scheme)
    return d[:, 1:], d[:, 0]


def _amplification(integrator: str, z):
    """The integrator's stability polynomial R(z) for y' = lambda y, z = h lambda."""
    if integrator == "rk4":
        return 1.0 + z + z * z / 2.0 + z**3 / 6.0 + z**4 / 24.0
    return 1.0 + z + z * z / 2.0  # Heun (explicit trapezoid)


def _symbol(scheme: str, theta) -> np.ndarray:
    """Fourier symbol s(theta) of the interior stencil times h: A e^{ij theta} = s/h e^{ij theta}."""
    e = np.exp(-1j * np.asarray(theta))
    if scheme == "backward1":
        return 1.0 - e
    if scheme == "backward2":
        return 0.5 * (3.0 - 4.0 * e + e * e)
    return (2.0 / e + 3.0 - 6.0 * e + e * e) / 6.0


@lru_cache(maxsize=16)
def stability_limit(scheme: str, integrator: str) -> float:
    """Largest nu = Omega dt / dzeta with |R(-nu s(theta))| <= 1 for all theta (von Neumann),
    found by bisection on a fine theta grid."""
    theta = np.linspace(0.0, 2.0 * math.pi, 2001)
    s = _symbol(scheme, theta)
    lo, hi = 0.0, 4.0
    for _ in range(50):
        nu = 0.5 * (lo + hi)
        if np.max(np.abs(_amplification(integrator, -nu * s))) <= 1.0 + 1e-12:
            lo = nu
        else:
            hi = nu
    return lo


def check_step(settings: StateSpaceWakeSettings, dt: float) -> None:
    """ValueError when dt is beyond the fixed-step stability limit of the scheme."""
    nu = settings.omega * dt / settings.dzeta
    limit = stability_limit(settings.scheme, settings.integrator)
    if nu > limit * (1.0 + 1e-9):
        raise ValueError(
            f"time step {dt:.6g} s is Omega dt / dzeta = {nu:.3g}, beyond the stability limit "
            f"{limit:.3g} of scheme {settings.scheme!r} with {settings.integrator!r}: "
            f"take dt <= {limit * settings.dzeta / settings.omega:.6g} s"
        )


# ---------------------------------------------------------------------------- state


def pack(markers, gamma) -> np.ndarray:
    """The state vector x from markers (Nb, N, 3) and circulations (Nb, N)."""
    return np.concatenate([np.asarray(markers, float).ravel(), np.asarray(gamma, float).ravel()])


def unpack(x, settings: StateSpaceWakeSettings) -> tuple[np.ndarray, np.ndarray]:
    """(markers (Nb, N, 3), gamma (Nb, N)) views of the state vector x."""
    x = np.asarray(x, float)
    nb, n = settings.n_blades, settings.n_markers
    if x.shape != (4 * nb * n,):
        raise ValueError(f"the wake state must have shape ({4 * nb * n},), got {x.shape}")
    return x[: 3 * nb * n].reshape(nb, n, 3), x[3 * nb * n :].reshape(nb, n)


def _full(x, boundary: WakeBoundary, settings):
    """Markers (Nb, N+1, 3) and circulations (Nb, N+1) with the tip (marker 0) in front."""
    markers, gamma = unpack(x, settings)
    if boundary.tip.shape != (settings.n_blades, 3):
        raise ValueError(f"boundary tip must have shape ({settings.n_blades}, 3)")
    if boundary.near_steps not in (0, settings.near_steps):
        raise ValueError(
            f"boundary lines hold {boundary.near_steps} near-wake ages, the settings "
            f"{settings.near_steps} (near_wake {settings.near_wake!r} rad)"
        )
    r = np.concatenate([boundary.tip[:, None], markers], axis=1)
    g = np.concatenate([boundary.gamma[:, None], gamma], axis=1)
    return r, g


def segment_cores(gamma_seg, settings: StateSpaceWakeSettings):
    """(r_c^2, d r_c^2 / d Gamma) of segments (Nb, N) of circulation gamma_seg, at ages
    (j + 1/2) dzeta: Squire's growth, delta scaling the age (CoreGrowth, laminar rate)."""
    growth = CoreGrowth(settings.core_radius, settings.omega, 1.0, settings.kinematic_viscosity)
    age = settings.dzeta * (np.arange(settings.n_markers) + 0.5)
    delta = eddy_viscosity(
        gamma_seg, a1=settings.a1, kinematic_viscosity=growth.kinematic_viscosity
    )
    rc2 = growth.radius(delta * age) ** 2  # r_0^2 + 4 alpha delta nu zeta / Omega
    drc2 = (
        growth.growth_rate * age * settings.a1 * np.sign(gamma_seg) / settings.kinematic_viscosity
    )
    return rc2, drc2


def _segment_table(x, boundary: WakeBoundary, settings: StateSpaceWakeSettings, bound=True):
    """Every segment: x1, x2 (M, 3), gamma, r_c^2, d r_c^2 / d Gamma_seg (M,), the state
    index of the marker each end moves with (-1: the boundary) and of the two Gamma states
    its circulation averages (-1: none), (M,) each; the near-wake lattice first (without its
    bound lines when ``bound`` is False), then the tip vortex from marker K on."""
    r, g = _full(x, boundary, settings)
    nb, n = settings.n_blades, settings.n_markers
    k = boundary.near_steps
    gamma_seg = 0.5 * (g[:, 1:] + g[:, :-1])
    rc2, drc2 = segment_cores(gamma_seg, settings)
    index = np.full((nb, n + 1), -1, np.int64)  # state index of marker (b, j); -1 the tip
    index[:, 1:] = np.arange(nb * n).reshape(nb, n)
    tip = (
        r[:, k:-1].reshape(-1, 3),
        r[:, k + 1 :].reshape(-1, 3),
        gamma_seg[:, k:].ravel(),
        rc2[:, k:].ravel(),
        drc2[:, k:].ravel(),
        index[:, k:-1].ravel(),
        index[:, k + 1 :].ravel(),
    )
    if not k:
        return tip + tip[-2:]
    x1, x2, strength, age1, age2, blade = lattice_segments(
        carried_lines(boundary.lines, r), boundary.rings
    )  # (S14)
    keep = slice(None) if bound else ~((age1 == 0) & (age2 == 0))
    m = x1[keep].shape[0]
    none = np.full(m, -1, np.int64)
    near = (
        x1[keep],
        x2[keep],
        strength[keep],
        np.full(m, settings.near_core_radius**2),
        np.zeros(m),
        index[blade, age1][keep],
        index[blade, age2][keep],
    )
    table = tuple(np.concatenate([a, b]) for a, b in zip(near, tip, strict=True))
    return table + (np.concatenate([none, tip[5]]), np.concatenate([none, tip[6]]))


def segments(x, boundary: WakeBoundary, settings: StateSpaceWakeSettings, bound: bool = True):
    """All segments (x1, x2 (M, 3), gamma (M,), r_c (M,)): the tip vortices' Nb N, or with
    a near wake its lattice (without the bound lines if ``bound`` is False) and the tip
    vortices from marker K on (module text)."""
    x1, x2, gamma, rc2 = _segment_table(x, boundary, settings, bound)[:4]
    return x1, x2, gamma, np.sqrt(rc2)


def induced(
    points, x, boundary: WakeBoundary, settings: StateSpaceWakeSettings, bound: bool = True
) -> np.ndarray:
    """Velocity (..., 3) induced by the wake at points (..., 3) (``bound``: as
    :func:`segments`)."""
    points = np.asarray(points, float)
    x1, x2, gamma, rc = segments(x, boundary, settings, bound)
    v = induced_velocity(points.reshape(-1, 3), x1, x2, gamma, rc, n_vatistas=settings.n_vatistas)
    return v.reshape(points.shape)


def state_derivative(t: float, x, boundary: WakeBoundary, settings: StateSpaceWakeSettings):
    """f(t, x, boundary) = dx/dt of (S2), (S3) (1/s; t enters only through the boundary)."""
    markers, gamma = unpack(x, settings)
    a, d0 = transport_operator(settings)
    omega = settings.omega
    v = boundary.free_stream + induced(markers, x, boundary, settings)
    dr = v - omega * (a @ markers + d0[None, :, None] * boundary.tip[:, None])  # A per blade
    dg = -omega * (gamma @ a.T + boundary.gamma[:, None] * d0[None, :])
    return pack(dr, dg)


def step(t: float, x, boundary: Boundary, settings: StateSpaceWakeSettings, dt=None, rate=None):
    """x at t + dt from x at t: one fixed step of RK4 or Heun (``settings.integrator``) with the
    boundary given as a function of time; ``rate`` = f at (t, x) if known (saves one call)."""
    dt = settings.dt if dt is None else float(dt)
    check_step(settings, dt)
    x = np.asarray(x, float)
    k1 = state_derivative(t, x, boundary(t), settings) if rate is None else rate
    if settings.integrator == "heun":
        k2 = state_derivative(t + dt, x + dt * k1, boundary(t + dt), settings)
        return x + 0.5 * dt * (k1 + k2)
    half = boundary(t + 0.5 * dt)
    k2 = state_derivative(t + 0.5 * dt, x + 0.5 * dt * k1, half, settings)
    k3 = state_derivative(t + 0.5 * dt, x + 0.5 * dt * k2, half, settings)
    k4 = state_derivative(t + dt, x + dt * k3, boundary(t + dt), settings)
    return x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def march(t: float, x, boundary: Boundary, settings: StateSpaceWakeSettings, steps: int):
    """(t, x) after ``steps`` fixed steps of ``settings.dt``."""
    for _ in range(int(steps)):
        x = step(t, x, boundary, settings)
        t += settings.dt
    return t, x


def helical_start(settings: StateSpaceWakeSettings, boundary: WakeBoundary, convection):
    """A rigid helix: each tip turned back about +z by the wake age and carried by the
    uniform velocity ``convection`` (3,) for as long; the tip circulation at every marker."""
    zeta = settings.wake_ages()[1:]
    c, s = np.cos(-zeta), np.sin(-zeta)
    tip = boundary.tip
    markers = np.empty((settings.n_blades, settings.n_markers, 3))
    markers[..., 0] = c * tip[:, None, 0] - s * tip[:, None, 1]
    markers[..., 1] = s * tip[:, None, 0] + c * tip[:, None, 1]
    markers[..., 2] = tip[:, None, 2]
    markers += np.asarray(convection, float) * (zeta / settings.omega)[None, :, None]
    return pack(markers, np.repeat(boundary.gamma[:, None], settings.n_markers, axis=1))


# ---------------------------------------------------------------------------- linearization


def jacobian(
    x,
    boundary: WakeBoundary,
    settings: StateSpaceWakeSettings,
    *,
    method: str = "analytic",
    check: bool = False,
    frame_rate: float = 0.0,
    rtol: float = 1e-5,
) -> np.ndarray:
    """df/dx (n, n) of (S2), (S3) at (x, boundary): ``method`` "analytic" or "fd" (central
    differences); ``check`` computes both and raises if they differ by more than ``rtol`` of
    the largest entry; ``frame_rate`` (rad/s): the Jacobian in a frame turning about +z at that
    rate (module text)."""
    if method not in ("analytic", "fd"):
        raise ValueError(f"method must be 'analytic' or 'fd', got {method!r}")
    x = np.asarray(x, float)
    jac = _analytic_jacobian(x, boundary, settings) if method == "analytic" else None
    if method == "fd" or check:
        fd = _fd_jacobian(x, boundary, settings)
        if check:
            gap = float(np.max(np.abs(jac - fd)))
            scale = float(np.max(np.abs(fd)))
            if gap > rtol * scale:
                raise ValueError(
                    f"analytic and finite-difference Jacobians differ by {gap:.3g} "
                    f"(largest entry {scale:.3g}, rtol {rtol:g})"
                )
        jac = fd if jac is None else jac
    if frame_rate:
        m = settings.n_blades * settings.n_markers
        turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])  # e_z x
        jac = jac.copy()
        jac[: 3 * m, : 3 * m] -= frame_rate * np.kron(np.eye(m), turn)
    return jac


def eigenvalues(x, boundary: WakeBoundary, settings: StateSpaceWakeSettings, **options):
    """Eigenvalues (1/s) of :func:`jacobian` (same options)."""
    return np.linalg.eigvals(jacobian(x, boundary, settings, **options))


def _fd_jacobian(x, boundary, settings) -> np.ndarray:
    scale = max(float(np.max(np.abs(x))), 1.0)
    h = 1e-6 * scale
    cols = []
    for k in range(x.size):
        e = np.zeros_like(x)
        e[k] = h
        up = state_derivative(0.0, x + e, boundary, settings)
        down = state_derivative(0.0, x - e, boundary, settings)
        cols.append((up - down) / (2.0 * h))
    return np.column_stack(cols)


def _analytic_jacobian(x, boundary, settings) -> np.ndarray:
    nb, n = settings.n_blades, settings.n_markers
    m = nb * n
    a, _ = transport_operator(settings)
    transport = -settings.omega * np.kron(np.eye(nb), a)  # (m, m), blade-major like the state
    x1, x2, gamma, rc2, drc2, i1, i2, g1, g2 = _segment_table(x, boundary, settings)
    jrr = np.zeros((m, m, 3, 3))
    jrg = np.zeros((m, m, 3))
    _gradient_kernel(
        np.ascontiguousarray(unpack(x, settings)[0].reshape(-1, 3)),
        np.ascontiguousarray(x1),
        np.ascontiguousarray(x2),
        np.ascontiguousarray(gamma / (4.0 * math.pi), float),
        np.ascontiguousarray(rc2, float),
        np.ascontiguousarray(drc2, float),
        np.ascontiguousarray(i1, np.int64),
        np.ascontiguousarray(i2, np.int64),
        np.ascontiguousarray(g1, np.int64),
        np.ascontiguousarray(g2, np.int64),
        float(settings.n_vatistas),
        jrr,
        jrg,
    )
    jac = np.zeros((4 * m, 4 * m))
    jac[: 3 * m, : 3 * m] = jrr.transpose(0, 2, 1, 3).reshape(3 * m, 3 * m)
    jac[: 3 * m, : 3 * m] += np.kron(transport, np.eye(3))
    jac[: 3 * m, 3 * m :] = jrg.transpose(0, 2, 1).reshape(3 * m, m)
    jac[3 * m :, 3 * m :] = transport
    return jac


@njit(cache=True, inline="always")
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


# Compiled on first call (and cached), not at import: a run that never asks for the analytic
# Jacobian compiles nothing here. The caller passes contiguous float64/int64 arrays, one
# signature.
@njit(parallel=True, cache=True)
def _gradient_kernel(targets, x1, x2, g, rc2, drc2, i1, i2, g1, g2, n, jrr, jrg):
    """d u / d (target, x1, x2, Gamma) of eq. (BS) of wake.biot_savart with a Vatistas core,
    u = g K f(h^2, r_c^2) r1 x r2, summed into jrr[i, k] (3x3) and jrg[i, k] (3); i1, i2: the
    state index of the marker each segment's end moves with (-1: the boundary), g1, g2: the
    Gamma states whose mean is its circulation (-1: none; docs/theory/state_space_wake.md,
    (S9)-(S11))."""
    for i in prange(targets.shape[0]):
        px, py, pz = targets[i, 0], targets[i, 1], targets[i, 2]
        for s in range(x1.shape[0]):
            a0, a1, a2 = px - x1[s, 0], py - x1[s, 1], pz - x1[s, 2]  # r1
            b0, b1, b2 = px - x2[s, 0], py - x2[s, 1], pz - x2[s, 2]  # r2
            l0, l1, l2 = a0 - b0, a1 - b1, a2 - b2  # x2 - x1
            len2 = l0 * l0 + l1 * l1 + l2 * l2
            c0, c1, c2 = _cross(a0, a1, a2, b0, b1, b2)
            cc = c0 * c0 + c1 * c1 + c2 * c2
            n1 = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
            n2 = math.sqrt(b0 * b0 + b1 * b1 + b2 * b2)
            n12 = n1 * n2
            if len2 == 0.0 or cc <= (1e-12 * n12) ** 2:
                continue  # on the segment's line or at an end: no velocity (wake.biot_savart)
            dot = a0 * b0 + a1 * b1 + a2 * b2
            den = n12 + dot if dot >= 0.0 else cc / (n12 - dot)  # |r1||r2| + r1.r2
            k = (n1 + n2) / (n12 * den)
            h2 = cc / len2
            if rc2[s] > 0.0:
                q = (rc2[s] / h2) ** n  # s^n, s = r_c^2 / h^2
                f = (1.0 + q) ** (-1.0 / n)
                df_dh2 = f * q / ((1.0 + q) * h2)
                df_drc2 = -f * q / ((1.0 + q) * rc2[s])
            else:
                f, df_dh2, df_drc2 = 1.0, 0.0, 0.0
            # grad ln K (S10), grad h^2 (S11), per r1 and r2
            e1 = 1.0 / (n1 * (n1 + n2)) - 1.0 / (n1 * n1) - n2 / (n1 * den)
            e2 = 1.0 / (n2 * (n1 + n2)) - 1.0 / (n2 * n2) - n1 / (n2 * den)
            w = -1.0 / den
            gk1 = (e1 * a0 + w * b0, e1 * a1 + w * b1, e1 * a2 + w * b2)
            gk2 = (e2 * b0 + w * a0, e2 * b1 + w * a1, e2 * b2 + w * a2)
            p0, p1, p2 = _cross(b0, b1, b2, c0, c1, c2)  # r2 x c
            q0, q1, q2 = _cross(c0, c1, c2, a0, a1, a2)  # c x r1
            t = 2.0 * cc / (len2 * len2)
            gh1 = (2.0 * p0 / len2 - t * l0, 2.0 * p1 / len2 - t * l1, 2.0 * p2 / len2 - t * l2)
            gh2 = (2.0 * q0 / len2 + t * l0, 2.0 * q1 / len2 + t * l1, 2.0 * q2 / len2 + t * l2)
            gkf = g[s] * k * f
            cvec = (c0, c1, c2)
            # U1 = g K [ f (-[r2]x) + c (f grad1 lnK + f' grad1 h^2)^T ], U2 likewise with [r1]x
            u1 = np.empty((3, 3))
            u2 = np.empty((3, 3))
            for row in range(3):
                for col in range(3):
                    v1 = gkf * gk1[col] + g[s] * k * df_dh2 * gh1[col]
                    v2 = gkf * gk2[col] + g[s] * k * df_dh2 * gh2[col]
                    u1[row, col] = cvec[row] * v1
                    u2[row, col] = cvec[row] * v2
            # -[r2]x and [r1]x (skew matrices: [a]x b = a x b)
            u1[0, 1] += gkf * b2
            u1[0, 2] -= gkf * b1
            u1[1, 0] -= gkf * b2
            u1[1, 2] += gkf * b0
            u1[2, 0] += gkf * b1
            u1[2, 1] -= gkf * b0
            u2[0, 1] -= gkf * a2
            u2[0, 2] += gkf * a1
            u2[1, 0] += gkf * a2
            u2[1, 2] -= gkf * a0
            u2[2, 0] -= gkf * a1
            u2[2, 1] += gkf * a0
            for row in range(3):
                for col in range(3):
                    jrr[i, i, row, col] += u1[row, col] + u2[row, col]  # d/dp
                    if i1[s] >= 0:
                        jrr[i, i1[s], row, col] -= u1[row, col]  # d/dx1 = -d/dr1
                    if i2[s] >= 0:
                        jrr[i, i2[s], row, col] -= u2[row, col]
            # du/dGamma_seg = K f c / (4 pi) + g K c df/drc2 drc2/dGamma; Gamma_seg = mean of ends
            dg = 0.5 * k * (f / (4.0 * math.pi) + g[s] * df_drc2 * drc2[s])
            for row in range(3):
                if g1[s] >= 0:
                    jrg[i, g1[s], row] += dg * cvec[row]
                if g2[s] >= 0:
                    jrg[i, g2[s], row] += dg * cvec[row]
