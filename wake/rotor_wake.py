"""Free-vortex wake of a rotor: a near-wake vortex lattice behind every blade's lifting line,
and a far wake of free Lagrangian marker lines per blade, its rolled-up tip vortex and a few
inboard trailers (:mod:`wake.free_wake`).

Sources. Bhagwat & Leishman (JAHS 46(1), 2001) and Leishman, *Principles of Helicopter
Aerodynamics*, 2nd ed., 2006, Sec. 10.7 (free tip vortex marched in wake age, a near wake of
about 30 deg behind the blade, the tip vortex rolled up to the peak bound circulation);
Bagai & Leishman (J. Aircraft 32(6), 1995) for that split; Katz & Plotkin, *Low-Speed
Aerodynamics*, 2001, ch. 12-13 (vortex-ring lattices, shed and trailed vorticity).

Bound circulation. Each blade is a lifting line of S stations on its quarter-chord line; the
caller gives the bound circulation Gamma_i of each station. The rotor coupling takes it from
the strip-theory lift of the C-81 table, Gamma = L' / (rho U) (Kutta-Joukowski, U the
in-plane speed), so the circulation released into the wake is the table's lift by
construction (the aim of the reconciliation of issue 7; the lifting-line form, with the
induced velocity taken on the quarter-chord line where the table's angle is defined).

Near wake of blade b (K steps of age, K dzeta ~ ``near_wake``): lines L_k, k = 0..K, of the
E = S + 1 station edges, L_0 the lifting line now. L_k is the lifting line as it was k steps
ago (``edges`` history) translated so that its tip point lies on the free tip-vortex marker
of age k: the sheet is carried with the tip vortex it rolls up into (this code's choice; the
tip trailer and the markers then coincide). Vortex rings (k, i), k = 0..K-1, carry the
circulation G_ki = Gamma_i at time t - k dzeta / Omega; their net segments are

    bound     L_0[i] -> L_0[i+1]            G_0i                                     (N1)
    shed      L_k[i] -> L_k[i+1], 0<k<K     G_ki - G_(k-1)i                         (N2)
    trailed   L_k[e] -> L_(k+1)[e]          G_k(e-1) - G_ke,  G_k(-1) = G_kS = 0    (N3)

(root to tip and downstream: positive Gamma lifts on a blade moving along z x span). The
last shed line at age K is left out: there the vorticity goes on into the far wake.

Far wake: per blade L lines of free markers, segments from marker j to j+1 for j >= K with
the strength each marker left the blade with, Squire's core r_c(zeta)
(:mod:`wake.vortex_core`, delta = 1 + a1 |Gamma| / nu; r_0 the tip vortex's, or the near
wake's for the inboard lines). The tip vortex (last line) leaves the tip; the inboard lines
leave the edges a_0 < ... < a_(L-2) (``inboard_lines``). Each line takes the trailed
vorticity of a range of edges, which telescopes to differences of bound circulation
(Gamma_-1 = Gamma_S = 0, p the station of the peak |Gamma| outboard of a_(L-2)):

    line m < L-2: Gamma_(a_m - 1) - Gamma_(a_(m+1) - 1);  line L-2: Gamma_(a_(L-2) - 1) - Gamma_p;
    tip: Gamma_p                                                                      (L1)

so with a_0 = 0 the far wake releases no net circulation, and the tip vortex alone (L = 1)
is the classic rolled-up wake with the root vortex neglected. Why the inboard lines: with
the tip vortex alone the inboard blade sits inside a vortex cylinder of strength Gamma_p
and sees its full downwash; hovering at 8 deg collective, the HART II blade then carried
negative lift inboard of 0.83 R and half the thrust of momentum theory.

Marching. The markers follow (F1) of :mod:`wake.free_wake` (PC2B or its BDF2 form) in the
velocity free stream + induced by all blades' near and far wakes at each time level (the
level's own markers, lines and circulations). The induced velocity at the blades for the
next structural step is taken from :func:`predicted`: the wake of one more step with the
lifting lines moved to where the blades will be and the last bound circulation held (one
step of lag in the bound and first shed line only).

Another step. :func:`remesh` puts a wake marched at dzeta on the grid of dzeta' at the same
time (:func:`wake.free_wake.remesh` for the far-wake lines; the lifting-line history cubic
and the bound circulations monotone cubic in age at k dzeta', k = 0..K'). The lines L_k are
carried to the tip markers of their own age (:func:`carried_lines`), and both sides are
interpolated at the same ages, so the lattice stays attached to the re-meshed tip vortex and
(N1)-(N3) keep telescoping; K' dzeta' differs from K dzeta by less than one old step, the
oldest line then extrapolated over that fraction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import NamedTuple

import numpy as np

from wake.biot_savart import induced_velocity, segment_influence
from wake.free_wake import (
    FreeWakeSettings,
    FreeWakeState,
    initial_state,
    march,
    resample_in_age,
)
from wake.free_wake import remesh as remesh_lines
from wake.vortex_core import ISA_KINEMATIC_VISCOSITY, LAMB_OSEEN_ALPHA, check_core_model


@dataclass(frozen=True)
class RotorWakeSettings:
    """Wake of ``n_blades`` blades turning at ``omega`` (rad/s) about +z of the hub frame.

    dzeta: wake-age step = time step as azimuth (rad); revolutions: wake length;
    near_wake: near-wake extent (rad, rounded to whole steps, at least one);
    tip_core_radius: r_0 of the tip vortex (m); near_core_radius: core of the near-wake
    lattice (m); a1: Squire's eddy-viscosity coefficient (delta = 1 + a1 |Gamma| / nu);
    scheme: "pc2b" or "bdf2" (:mod:`wake.free_wake`); far_end_markers: oldest markers
    moved with the last free one; method / theta: Biot-Savart path (direct or tree);
    inboard_lines: where the inboard far-wake lines leave the lifting line, as fractions of
    its edges from the root (0) toward the tip (module text, eq. (L1)); () for the tip
    vortex alone. shed: whether the near wake carries its shed lines (N2); False where the
    blade sections' indicial model carries the shed wake instead (its Wagner lag,
    docs/theory/unsteady_coupling.md), so that it is not counted twice.
    """

    n_blades: int
    omega: float
    dzeta: float
    revolutions: float = 3.0
    near_wake: float = math.radians(30.0)
    tip_core_radius: float = 0.01
    near_core_radius: float = 0.02
    a1: float = 1e-4
    kinematic_viscosity: float = ISA_KINEMATIC_VISCOSITY
    core: str = "vatistas"
    n_vatistas: float = 2.0
    scheme: str = "bdf2"
    far_end_markers: int = 0
    method: str = "direct"
    theta: float = 0.5
    inboard_lines: tuple[float, ...] = (0.0, 0.6)
    shed: bool = True

    def __post_init__(self):
        if int(self.n_blades) < 1:
            raise ValueError(f"n_blades must be >= 1, got {self.n_blades!r}")
        for name in ("tip_core_radius", "near_core_radius"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be a positive length (m), got {value!r}")
        if not (math.isfinite(self.a1) and self.a1 >= 0.0):
            raise ValueError(f"a1 must be >= 0, got {self.a1!r}")
        if not self.near_wake > 0.0:
            raise ValueError(f"near_wake must be a positive angle (rad), got {self.near_wake!r}")
        check_core_model(self.core, self.n_vatistas)
        lines = tuple(float(f) for f in self.inboard_lines)
        if any(not 0.0 <= f < 1.0 for f in lines) or list(lines) != sorted(set(lines)):
            raise ValueError(f"inboard_lines must rise within [0, 1), got {self.inboard_lines!r}")
        object.__setattr__(self, "inboard_lines", lines)
        if self.near_steps >= self.free_wake().n_ages:
            raise ValueError("the near wake must be shorter than the wake")

    def free_wake(self) -> FreeWakeSettings:
        return FreeWakeSettings(
            revolutions=self.revolutions,
            dzeta=self.dzeta,
            omega=self.omega,
            far_end_markers=self.far_end_markers,
            scheme=self.scheme,
        )

    @property
    def n_lines(self) -> int:
        """L, far-wake lines per blade: the inboard ones and the tip vortex (last)."""
        return len(self.inboard_lines) + 1

    def release_edges(self, n_stations: int) -> np.ndarray:
        """(L,) edge index where each far-wake line leaves the lifting line; S: the tip."""
        inboard = [min(round(f * n_stations), n_stations - 1) for f in self.inboard_lines]
        if len(set(inboard)) < len(inboard):
            raise ValueError(f"inboard_lines {self.inboard_lines}: too few strips ({n_stations})")
        return np.array(inboard + [n_stations])

    @property
    def near_steps(self) -> int:
        """K, the near wake's length in steps of age."""
        return max(1, round(self.near_wake / self.dzeta))

    @property
    def dt(self) -> float:
        return self.dzeta / self.omega

    def with_step(self, dzeta: float) -> RotorWakeSettings:
        """The same wake at the step ``dzeta`` (rad): the frozen far end keeps its share of
        the wake's length."""
        if not (math.isfinite(dzeta) and dzeta > 0.0):
            raise ValueError(f"dzeta must be a positive angle (rad), got {dzeta!r}")
        ages = self.revolutions * 2.0 * math.pi / dzeta
        if abs(ages - round(ages)) > 1e-6 * ages:
            raise ValueError(
                f"a step of {math.degrees(dzeta):.6g} deg does not divide the wake's "
                f"{self.revolutions:g} revolutions ({ages:.6g} steps)"
            )
        far_end = round(self.far_end_markers * self.dzeta / dzeta)
        return replace(self, dzeta=dzeta, far_end_markers=far_end)


@dataclass(frozen=True)
class RotorWakeState:
    """The wake at one time: tip-vortex markers, lifting-line history, bound circulations.

    tip: far-wake markers and their circulation (Nb L, J+1, ...), newest (at the blade)
    first, row b L + m line m of blade b (m = L - 1 the tip vortex);
    edges (Nb, K+1, S+1, 3): the lifting lines' edge points now and k steps ago;
    gamma (Nb, K+1, S): the bound circulations at those times (m^2/s).
    """

    tip: FreeWakeState
    edges: np.ndarray
    gamma: np.ndarray

    @property
    def time(self) -> float:
        return self.tip.time


def turned(points, angle, centre=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Points (..., 3) turned by ``angle`` (rad) about +z through ``centre``."""
    p = np.asarray(points, float)
    moved = any(centre)
    if moved:
        p = p - centre
    c, s = math.cos(angle), math.sin(angle)
    out = np.empty(p.shape)
    out[..., 0] = c * p[..., 0] - s * p[..., 1]
    out[..., 1] = s * p[..., 0] + c * p[..., 1]
    out[..., 2] = p[..., 2]
    return out + centre if moved else out


def strip_edges(points) -> np.ndarray:
    """(S+1, ...) edges of S equal strips from their centres (S, ...): half-way between
    stations, the end edges half a strip beyond the end stations."""
    p = np.asarray(points, float)
    if len(p) < 2:
        raise ValueError("a lifting line needs at least two stations")
    e = np.empty((len(p) + 1,) + p.shape[1:])
    e[1:-1] = 0.5 * (p[1:] + p[:-1])
    e[0] = 1.5 * p[0] - 0.5 * p[1]
    e[-1] = 1.5 * p[-1] - 0.5 * p[-2]
    return e


def tip_strength(gamma: np.ndarray) -> np.ndarray:
    """(Nb,): the signed peak of each blade's bound circulation (Nb, S), largest |Gamma|."""
    gamma = np.asarray(gamma, float)
    peak = np.argmax(np.abs(gamma), axis=1)
    return gamma[np.arange(gamma.shape[0]), peak]


def line_strengths(gamma, settings: RotorWakeSettings) -> np.ndarray:
    """(Nb L,): the circulation each far-wake line takes from the bound circulation (Nb, S),
    eq. (L1) of the module text."""
    gamma = np.asarray(gamma, float)
    nb, s = gamma.shape
    edges = settings.release_edges(s)
    padded = np.pad(gamma, ((0, 0), (1, 1)))  # padded[:, e] = Gamma_(e-1), zero outside
    out = np.empty((nb, settings.n_lines))
    for b in range(nb):
        first = edges[-2] if settings.n_lines > 1 else 0
        peak = first + int(np.argmax(np.abs(gamma[b, first:])))
        bounds = np.concatenate([edges[:-1], [peak + 1, s + 1]])
        out[b] = padded[b, bounds[:-1]] - padded[b, bounds[1:]]
    return out.ravel()


def release_points(edges, settings: RotorWakeSettings) -> np.ndarray:
    """(Nb L, 3): where the far-wake lines leave the lifting lines ``edges`` (Nb, S+1, 3)."""
    edges = np.asarray(edges, float)
    return edges[:, settings.release_edges(edges.shape[1] - 1)].reshape(-1, 3)


def tip_rows(settings: RotorWakeSettings, n_blades: int) -> np.ndarray:
    """Rows of the tip vortices in the far-wake arrays."""
    return np.arange(n_blades) * settings.n_lines + settings.n_lines - 1


def carried_lines(edges, tips) -> np.ndarray:
    """(Nb, K+1, S+1, 3): the lifting-line history ``edges`` (Nb, K+1, S+1, 3) translated so
    that each line's tip lies on the tip-vortex marker of its age, ``tips`` (Nb, >= K+1, 3):
    the lines L_k of the module text."""
    k1 = edges.shape[1]
    shift = tips[:, :k1] - edges[:, :, -1]
    return edges + shift[:, :, None, :]


def near_wake_lines(state: RotorWakeState) -> np.ndarray:
    """(Nb, K+1, S+1, 3): the lines L_k of the module text (history carried to the markers)."""
    per_blade = state.tip.n_blades // state.edges.shape[0]  # L far-wake lines per blade
    return carried_lines(state.edges, state.tip.markers[per_blade - 1 :: per_blade])


def lattice_segments(lines, rings, shed: bool = True):
    """The near-wake lattice of lines L_k (Nb, K+1, S+1, 3) and ring circulations G_ki
    (Nb, K, S), eqs. (N1)-(N3): (x1, x2 (M, 3), strength (M,), age1, age2 (M,) the age k of
    the line each end lies on, blade (M,)); the spanwise lines first, then the trailed.
    ``shed`` False: of the spanwise lines the bound one (N1) alone. The lattice's topology
    (which corners and rings each segment takes) depends on the shapes only and is kept
    (:func:`_lattice_topology`); the age and blade arrays returned are read-only."""
    nb, k1, e, _ = lines.shape
    t = _lattice_topology(nb, k1, e, bool(shed))
    corners = np.asarray(lines, float).reshape(-1, 3)
    rz = np.append(np.asarray(rings, float).ravel(), 0.0)  # the last entry: no ring
    return corners[t.start], corners[t.end], rz[t.plus] - rz[t.minus], t.age1, t.age2, t.blade


class _Topology(NamedTuple):
    start: np.ndarray
    end: np.ndarray
    plus: np.ndarray
    minus: np.ndarray
    age1: np.ndarray
    age2: np.ndarray
    blade: np.ndarray


@lru_cache(maxsize=32)
def _lattice_topology(nb: int, k1: int, e: int, shed: bool) -> _Topology:
    """Indices of (N1)-(N3) into the flattened lines (Nb, K+1, S+1) and rings (Nb, K, S)
    (index Nb K S: no ring): a spanwise line k between corners (k, i) and (k, i+1) carries
    G_ki - G_(k-1)i, a trailed line at edge i from age k to k+1 carries G_k(i-1) - G_ki."""
    k, s = k1 - 1, e - 1
    none = nb * k * s
    n_span = k if shed else min(k, 1)
    b, kk, i = np.meshgrid(np.arange(nb), np.arange(n_span), np.arange(s), indexing="ij")
    corner = (b * k1 + kk) * e + i
    ring = (b * k + kk) * s + i
    span = (corner, corner + 1, ring, np.where(kk > 0, ring - s, none), kk, kk, b)
    b, kk, i = np.meshgrid(np.arange(nb), np.arange(k), np.arange(e), indexing="ij")
    corner = (b * k1 + kk) * e + i
    ring = (b * k + kk) * s + i
    trail = (corner, corner + e, np.where(i > 0, ring - 1, none), np.where(i < s, ring, none))
    trail += (kk, kk + 1, b)
    parts = []
    for a, c in zip(span, trail, strict=True):
        joined = np.concatenate([a.ravel(), c.ravel()]).astype(np.int64)
        joined.setflags(write=False)
        parts.append(joined)
    return _Topology(*parts)


def segments(state: RotorWakeState, settings: RotorWakeSettings):
    """All vortex segments of the wake: (x1, x2, gamma, core radius), eqs. (N1)-(N3) and
    the far tip vortex."""
    k = state.edges.shape[1] - 1
    rings = state.gamma[:, :k]  # G_ki, k = 0..K-1
    x1, x2, strength = lattice_segments(near_wake_lines(state), rings, settings.shed)[:3]
    core = np.full(strength.size, settings.near_core_radius)
    # far wake: every line from age K on, Squire's core (wake.vortex_core) from the tip
    # vortex's r_0 or, for the inboard lines, the near wake's core
    markers, circulation = state.tip.markers, state.tip.circulation
    far_gamma = circulation[:, k:-1]
    age = settings.dzeta * (np.arange(k, markers.shape[1] - 1) + 0.5)
    delta = 1.0 + settings.a1 * np.abs(far_gamma) / settings.kinematic_viscosity
    growth = 4.0 * LAMB_OSEEN_ALPHA * delta * settings.kinematic_viscosity / settings.omega
    r0 = np.full(markers.shape[0], settings.near_core_radius)
    r0[tip_rows(settings, state.edges.shape[0])] = settings.tip_core_radius
    far_core = np.sqrt(r0[:, None] ** 2 + growth * age[None, :])
    x1 = np.concatenate([x1, markers[:, k:-1].reshape(-1, 3)])
    x2 = np.concatenate([x2, markers[:, k + 1 :].reshape(-1, 3)])
    strength = np.concatenate([strength, far_gamma.ravel()])
    core = np.concatenate([core, far_core.ravel()])
    return x1, x2, strength, core


def induced(state: RotorWakeState, settings: RotorWakeSettings, targets) -> np.ndarray:
    """Velocity (n, 3) induced by the whole wake at targets (..., 3)."""
    targets = np.asarray(targets, float)
    x1, x2, gamma, core = segments(state, settings)
    v = induced_velocity(
        targets.reshape(-1, 3),
        x1,
        x2,
        gamma,
        core,
        core=settings.core,
        n_vatistas=settings.n_vatistas,
        method=settings.method,
        theta=settings.theta,
    )
    return v.reshape(targets.shape)


def helical_start(
    settings: RotorWakeSettings,
    edges,
    gamma,
    convection,
    time: float,
    centre=(0.0, 0.0, 0.0),
) -> RotorWakeState:
    """A rigid skewed-helix wake to start from: the lifting lines ``edges`` (Nb, S+1, 3) and
    circulations ``gamma`` (Nb, S) of now, turned back about +z through ``centre`` by the
    wake age and carried by the uniform velocity ``convection`` (3,) (free stream plus a
    momentum-theory inflow) for as long."""
    edges = np.asarray(edges, float)
    gamma = np.asarray(gamma, float)
    fw = settings.free_wake()
    age = fw.wake_age()
    centre = np.asarray(centre, float)
    convection = np.asarray(convection, float)

    def back(points, zeta):  # points (..., 3) as they were zeta ago
        return turned(points, -zeta, centre) + convection * (zeta / settings.omega)

    start = release_points(edges, settings)  # (Nb L, 3)
    markers = np.stack([back(start, a) for a in age], axis=1)
    k = settings.near_steps
    history = np.stack([back(edges, age[j]) for j in range(k + 1)], axis=1)
    tip = initial_state(markers, line_strengths(gamma, settings), time, fw)
    gammas = np.repeat(gamma[:, None, :], k + 1, axis=1)
    return RotorWakeState(tip, history, gammas)


def _with_line(state: RotorWakeState, edges, gamma, tip: FreeWakeState) -> RotorWakeState:
    """The state with a new lifting line and circulation in front of the history."""
    e = np.concatenate([np.asarray(edges, float)[:, None], state.edges[:, :-1]], axis=1)
    g = np.concatenate([np.asarray(gamma, float)[:, None], state.gamma[:, :-1]], axis=1)
    return RotorWakeState(tip, e, g)


def advance(
    state: RotorWakeState, settings: RotorWakeSettings, edges, gamma, free_stream
) -> RotorWakeState:
    """One step dzeta: the markers marched by (F1) (:func:`wake.free_wake.march`) in the free
    stream (3,) plus the wake's own velocity at each level; the new lifting lines ``edges``
    (Nb, S+1, 3) and circulations ``gamma`` (Nb, S) at the end of the step."""
    fw = settings.free_wake()
    edges = np.asarray(edges, float)
    gamma = np.asarray(gamma, float)
    free = np.asarray(free_stream, float)

    def velocity(markers, time):
        if time <= state.time:
            level = replace(state, tip=replace(state.tip, markers=markers))
        else:
            ahead = FreeWakeState(markers, state.tip.circulation, state.tip.filament_length0, time)
            level = _with_line(state, edges, gamma, ahead)
        return free + induced(level, settings, markers)

    start, strength = release_points(edges, settings), line_strengths(gamma, settings)
    tip = march(state.tip, velocity, start, strength, fw)
    return _with_line(state, edges, gamma, tip)


def remesh(state: RotorWakeState, settings: RotorWakeSettings, dzeta: float):
    """(state, settings) of the wake ``state`` (marched with ``settings``) on the age grid of
    the step ``dzeta`` (rad) at the same time (module text, "Another step")."""
    new = settings.with_step(dzeta)
    tip = remesh_lines(state.tip, settings.free_wake(), new.free_wake())
    age = settings.dzeta * np.arange(state.edges.shape[1])
    new_age = new.dzeta * np.arange(new.near_steps + 1)
    edges = resample_in_age(state.edges, age, new_age)
    gamma = resample_in_age(state.gamma, age, new_age, smooth=False)
    return RotorWakeState(tip, edges, gamma), new


def predicted(state: RotorWakeState, settings: RotorWakeSettings, edges) -> RotorWakeState:
    """The wake one step ahead with the lifting lines moved to ``edges`` (Nb, S+1, 3) and the
    markers shifted one age unmoved (the new one at the tip), the last bound circulation
    held: what the blades see during the next step (module text)."""
    edges = np.asarray(edges, float)
    t = state.tip
    start = release_points(edges, settings)
    markers = np.concatenate([start[:, None], t.markers[:, :-1]], axis=1)
    circulation = np.concatenate([t.circulation[:, :1], t.circulation[:, :-1]], axis=1)
    ahead = FreeWakeState(markers, circulation, t.filament_length0, t.time + settings.dt, t.history)
    return _with_line(state, edges, state.gamma[:, 0], ahead)


def self_influence(state: RotorWakeState, settings: RotorWakeSettings, points, normals):
    """(Nb, S, S): normal velocity at blade b's points (Nb, S, 3) (along ``normals``) of a
    unit vortex ring j of its own near wake spanning ages 0 to 2 (the two youngest rings
    at equal strength, as :func:`predicted` holds them): the part of the induced velocity
    that follows the blade's own bound circulation within a step, eq. (C1) of
    :mod:`mbrotor.aeroelastic.wake_inflow`."""
    return ring_influence(
        near_wake_lines(state),
        points,
        normals,
        settings.near_core_radius,
        core=settings.core,
        n_vatistas=settings.n_vatistas,
        shed=settings.shed,
    )


def ring_influence(
    lines, points, normals, core_radius, *, core="vatistas", n_vatistas=2.0, shed=True
):
    """(Nb, S, S): :func:`self_influence` of the near-wake lines L_k (Nb, K+1, S+1, 3);
    ``shed`` False leaves out each ring's closing (shed) line, as the lattice does."""
    last = min(2, lines.shape[1] - 1)
    nb, s = lines.shape[0], lines.shape[2] - 1
    points = np.asarray(points, float).reshape(nb, s, 3)
    normals = np.asarray(normals, float).reshape(nb, s, 3)
    out = np.empty((nb, s, s))
    for b in range(nb):
        ring = lines[b, : last + 1]  # (ages, S+1, 3)
        path = np.concatenate([ring[:, 1:], ring[::-1, :-1]])  # per ring j: root-tip, aft, back
        loop = np.concatenate([path, path[:1]])  # (corners + 1, S, 3)
        ends = (loop[:-1], loop[1:])
        if not shed:  # corner `last` -> `last` + 1 is the closing line at age `last`
            ends = tuple(np.delete(x, last, axis=0) for x in ends)
        x1, x2 = ends[0].reshape(-1, 3), ends[1].reshape(-1, 3)
        u = segment_influence(
            points[b], x1, x2, core_radius, core=core, n_vatistas=n_vatistas
        ).reshape(s, -1, s, 3)  # (station, corner, ring, 3)
        out[b] = np.einsum("icjk,ik->ij", u, normals[b])
    return out


def miss_distance(state: RotorWakeState, settings: RotorWakeSettings, blade: int, edges):
    """Smallest distance (m) from the lifting line ``edges`` (S+1, 3) of ``blade`` to any
    far-wake tip-vortex segment, and the index of the blade whose vortex it is."""
    edges = np.asarray(edges, float)
    k = settings.near_steps
    best, owner = math.inf, -1
    rows = tip_rows(settings, state.edges.shape[0])
    for b, row in enumerate(rows):
        start = k + 1 if b == blade else k  # not its own vortex just behind the tip
        a = state.tip.markers[row, start:-1]
        c = state.tip.markers[row, start + 1 :]
        d = segment_distances(edges[:-1], edges[1:], a, c)
        if d < best:
            best, owner = d, b
    return best, owner


def segment_distances(p0, p1, q0, q1) -> float:
    """Smallest distance between any segment p0->p1 (n, 3) and any q0->q1 (m, 3): the
    closest points of each pair, clamped to the segments (Ericson, *Real-Time Collision
    Detection*, 2005, Sec. 5.1.9)."""
    d1 = (p1 - p0)[:, None]
    d2 = (q1 - q0)[None]
    r = p0[:, None] - q0[None]
    a = np.maximum(np.sum(d1 * d1, -1), 1e-30)
    e = np.maximum(np.sum(d2 * d2, -1), 1e-30)
    b, c, f = np.sum(d1 * d2, -1), np.sum(d1 * r, -1), np.sum(d2 * r, -1)
    denom = a * e - b * b
    parallel = denom <= 1e-12 * a * e
    s = np.where(parallel, 0.0, np.clip((b * f - c * e) / np.where(parallel, 1.0, denom), 0, 1))
    t = (b * s + f) / e
    s = np.where(t < 0.0, np.clip(-c / a, 0, 1), np.where(t > 1.0, np.clip((b - c) / a, 0, 1), s))
    t = np.clip(t, 0.0, 1.0)
    gap = r + s[..., None] * d1 - t[..., None] * d2
    return float(np.sqrt(np.min(np.sum(gap * gap, -1))))
