"""The state-space tip-vortex wake (:mod:`wake.state_space`) as a rotor's inflow: the interface
of :class:`mbrotor.aeroelastic.wake_inflow.WakeInflow` (settle, advance, air_velocity,
snapshot/restore, states, geometry, miss_distances).

Coupled once per step, after the structure, with the free wake's near wake. The boundary of
the wake at a time is taken from the blades' strip loads: the lifting lines (quarter-chord
edges, :func:`mbrotor.aeroelastic.wake_inflow.lifting_lines`) with their bound circulation
Gamma = c U cl / 2 now
and at the K youngest wake ages (the near-wake lattice of :mod:`wake.rotor_wake`, eq. (S14) of
:mod:`wake.state_space`), and the tip vortex's circulation, the signed peak bound circulation
(:func:`wake.rotor_wake.tip_strength`), which the markers carry from age K on. The released
circulation is made consistent with the blade's own youngest near wake by eq. (C1) of
:mod:`mbrotor.aeroelastic.wake_inflow` (the same loop, the same cure).

A converged structural step t_n -> t_n + h advances the wake state by one fixed step of the
settings' integrator over exactly h (any h below the scheme's stability limit, so retried
shorter steps need no bookkeeping). The lifting lines of the converged steps are kept with
their times; the boundary at a time t, within a step or k dzeta / Omega of age back, is
interpolated between the two records around it in the frame turning with the rotor,

    L(t) = turned((1 - s) L_a + s turned(L_b, -Omega (t_b - t_a)), Omega s (t_b - t_a)),

s = (t - t_a) / (t_b - t_a) (exact for a rigidly turning line), the circulation linearly. At the
start the history is the lines turned back by their ages. During the next structural step
the blades see the wake extrapolated along its last rate, x(t) = x_n + (t - t_n) f(t_n, x_n)
with the boundary turned on by Omega (t - t_n) (as RotorInflow does with its states,
docs/theory/coupling.md (CP-7)); the air velocity is evaluated at the given points directly:
free stream plus the Biot-Savart velocity of every segment but the bound lines (a straight
lifting line induces nothing on itself, and a station that flaps off its own bound line
within a step must not see it; the other blades' bound lines are left out with it).

With ``near_wake = 0`` in the settings the boundary carries no lines: Celi's tip vortex alone,
released at the tip with the strip circulation as it is.

``states`` (what the trim records per step): the tip-vortex strength of each blade (m^2/s);
``state_vector`` the whole wake state x.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from aero.inflow import Flight
from aero.inflow.momentum import glauert_inflow
from mbrotor.aeroelastic.marching_state import MapGroup, by_name
from mbrotor.aeroelastic.strip import BladeAirloads
from mbrotor.aeroelastic.wake_inflow import WakeDivergence, consistent_circulation, lifting_lines
from wake.rotor_wake import carried_lines, ring_influence, segment_distances, tip_strength, turned
from wake.state_space import (
    StateSpaceWakeSettings,
    WakeBoundary,
    check_step,
    helical_start,
    induced,
    pack,
    state_derivative,
    step,
    unpack,
)


class StateSpaceWakeInflow:
    """A state-space tip-vortex wake's velocity at a rotor's blades (module text)."""

    def __init__(self, settings: StateSpaceWakeSettings, flight: Flight, free_stream):
        self.settings = settings
        self.flight = flight
        self.free_stream = np.asarray(free_stream, float).reshape(3)
        self.x: np.ndarray | None = None  # wake state at self.wake_time
        self.boundary: WakeBoundary | None = None
        self.rate: np.ndarray | None = None  # f(t_n, x_n, boundary_n)
        self.wake_time = 0.0
        self.records: tuple = ()  # (time, edges (Nb, S+1, 3), Gamma (Nb, S)), oldest first
        self.influence: np.ndarray | None = None  # A of (C1) per blade (Nb, S, S)

    # -- the RotorInflow interface -------------------------------------------------------
    @property
    def time(self) -> float:
        return self.wake_time

    @property
    def states(self) -> np.ndarray:
        """Tip-vortex strength of each blade (m^2/s); zeros before the wake starts."""
        if self.boundary is None:
            return np.zeros(self.settings.n_blades)
        return self.boundary.gamma.copy()

    @property
    def state_vector(self) -> np.ndarray:
        return self.x.copy()

    def snapshot(self):
        return (self.x, self.boundary, self.rate, self.wake_time, self.records, self.influence)

    def restore(self, snap) -> None:
        self.x, self.boundary, self.rate, self.wake_time, self.records, self.influence = snap

    def at(self, time: float) -> tuple[np.ndarray, WakeBoundary]:
        """The wake state and boundary extrapolated to ``time`` (module text)."""
        dt = time - self.wake_time
        b, angle = self.boundary, self.settings.omega * dt
        lines = None if b.lines is None else turned(b.lines, angle)
        moved = WakeBoundary(turned(b.tip, angle), b.gamma, b.free_stream, lines, b.rings)
        return self.x + dt * self.rate, moved

    def air_velocity(self, position: np.ndarray, time: float = 0.0) -> np.ndarray:
        """Free stream plus the wake's velocity (its bound lines left out) at points (n, 3)
        at ``time``."""
        position = np.asarray(position, float)
        if self.x is None:
            return np.broadcast_to(self.free_stream, position.shape).copy()
        x, boundary = self.at(time)
        return self.free_stream + induced(position, x, boundary, self.settings, bound=False)

    def settle(self, airloads: Sequence[BladeAirloads], time: float = 0.0) -> None:
        """Start the wake as a rigid helix in the free stream plus Glauert's momentum
        inflow of the blades' thrust, at ``time``, the lifting lines' history turned back
        by the ages; the circulation as (C1) makes it with no wake behind the loads."""
        edges, gamma, points, normals = lifting_lines(airloads)
        f = self.flight
        thrust = sum(float(np.sum(a.loads.force[:, 2] * a.blade.stations.width)) for a in airloads)
        ct = thrust / (f.rho * math.pi * f.radius**2 * f.tip_speed**2)
        convection = self.free_stream - np.array(
            [0.0, 0.0, glauert_inflow(ct, f.mu, f.mu_z) * f.tip_speed]
        )
        self.wake_time = float(time)
        s = self.settings
        for consistent in (False, True) if s.near_steps else (False,):
            if consistent:  # eq. (C1) with the wake as started
                self._influence(points, normals)
                gamma = consistent_circulation(
                    airloads, gamma, np.zeros_like(gamma), self.influence
                )
            ages = s.wake_ages()[: s.near_steps + 1][::-1]
            self.records = tuple((time - a / s.omega, turned(edges, -a), gamma) for a in ages)
            self.boundary = self._boundary(self.wake_time, self.records)
            self.x = helical_start(s, self.boundary, convection)
        self.rate = state_derivative(self.wake_time, self.x, self.boundary, s)
        if s.near_steps:
            self._influence(points, normals)

    def advance(self, airloads: Sequence[BladeAirloads], dt: float) -> None:
        """One fixed step of the wake over the structure's step ``dt`` (module text);
        ``airloads`` are the blades' loads at its end."""
        s = self.settings
        check_step(s, dt)
        edges, gamma, points, normals = lifting_lines(airloads)
        if s.near_steps:  # eq. (C1): the blades saw the youngest rings at the held circulation
            gamma = consistent_circulation(
                airloads, gamma, self.boundary.rings[:, 0], self.influence
            )
        t0 = self.wake_time
        records = self.records + ((t0 + dt, edges, gamma),)
        x = step(t0, self.x, lambda t: self._boundary(t, records), s, dt, rate=self.rate)
        self._check(x, t0 + dt)
        self.wake_time = t0 + dt
        oldest = self.wake_time - (s.near_steps + 1) * s.dzeta / s.omega
        times = [r[0] for r in records]
        self.records = records[max(0, int(np.searchsorted(times, oldest, side="right")) - 1) :]
        self.x, self.boundary = x, self._boundary(self.wake_time, self.records)
        self.rate = state_derivative(self.wake_time, x, self.boundary, s)
        if s.near_steps:
            self._influence(points, normals)

    def map_groups(self) -> list[MapGroup]:
        """The wake's memory between steps (:mod:`mbrotor.aeroelastic.marching_state`): the
        markers and their circulation, and the kept lifting lines and bound circulations."""
        markers, gamma = unpack(self.x, self.settings)
        return [
            MapGroup("wake markers", markers, per_blade=True, kind="vector"),
            MapGroup("wake circulation", gamma, per_blade=True),
            MapGroup("near-wake lines", np.stack([r[1] for r in self.records], 1), True, "vector"),
            MapGroup("near-wake circulation", np.stack([r[2] for r in self.records], 1), True),
        ]

    def set_map_groups(self, groups, airloads: Sequence[BladeAirloads]) -> None:
        """Take up :meth:`map_groups`' arrays at the same time; the boundary, its rate and the
        near wake's (C1) matrix follow from them and the blades' loads now (``airloads``)."""
        g = by_name(groups)
        self.x = pack(g["wake markers"], g["wake circulation"])
        lines, bound = g["near-wake lines"], g["near-wake circulation"]
        self.records = tuple((r[0], lines[:, k], bound[:, k]) for k, r in enumerate(self.records))
        self.boundary = self._boundary(self.wake_time, self.records)
        self.rate = state_derivative(self.wake_time, self.x, self.boundary, self.settings)
        if self.settings.near_steps:
            _, _, points, normals = lifting_lines(airloads)
            self._influence(points, normals)

    # -- wake-specific ----------------------------------------------------------------
    def _boundary(self, time: float, records) -> WakeBoundary:
        """The boundary at ``time`` from the lifting-line records (module text)."""
        s = self.settings
        ages = s.wake_ages()[: s.near_steps + 1]
        lines, rings = zip(
            *(_interpolated(records, time - a / s.omega, s.omega) for a in ages), strict=True
        )
        lines, rings = np.stack(lines, axis=1), np.stack(rings, axis=1)
        tip, peak = lines[:, 0, -1], tip_strength(rings[:, 0])
        if not s.near_steps:
            return WakeBoundary(tip, peak, self.free_stream)
        return WakeBoundary(tip, peak, self.free_stream, lines, rings[:, :-1])

    def _influence(self, points: np.ndarray, normals: np.ndarray) -> None:
        """A of (C1): the youngest rings of the blades' own near wake (Nb, S, S)."""
        s = self.settings
        lines = carried_lines(self.boundary.lines, self.geometry())
        self.influence = ring_influence(
            lines, points, normals, s.near_core_radius, n_vatistas=s.n_vatistas
        )

    def geometry(self) -> np.ndarray:
        """Tip-vortex markers (Nb, N+1, 3) now, the tip first."""
        markers, _ = unpack(self.x, self.settings)
        return np.concatenate([self.boundary.tip[:, None], markers], axis=1)

    def miss_distances(self, airloads: Sequence[BladeAirloads]) -> np.ndarray:
        """(Nb,): each blade's smallest distance to a rolled-up tip vortex (from marker K on,
        its own from K + 1; marker 1 and 2 without a near wake)."""
        edges = lifting_lines(airloads)[0]
        r = self.geometry()
        first = max(self.settings.near_steps, 1)
        out = np.empty(len(edges))
        for b, e in enumerate(edges):
            out[b] = min(
                segment_distances(
                    e[:-1], e[1:], r[k, first + (k == b) : -1], r[k, first + 1 + (k == b) :]
                )
                for k in range(r.shape[0])
            )
        return out

    def _check(self, x: np.ndarray, time: float) -> None:
        """:class:`WakeDivergence` at the youngest marker that is not finite or farther from
        the hub than the wake could have carried it (2 R plus twice its age times the free
        stream plus the tip speed)."""
        markers, _ = unpack(x, self.settings)
        s = self.settings
        seconds = s.wake_ages()[1:] / s.omega
        reach = 2.0 * self.flight.radius + 2.0 * seconds * (
            float(np.linalg.norm(self.free_stream)) + s.omega * self.flight.radius
        )
        distance = np.linalg.norm(markers, axis=-1)
        bad = ~np.all(np.isfinite(markers), axis=-1) | ~(distance <= reach[None, :])
        if np.any(bad):
            blades, ages = np.nonzero(bad)
            first = int(np.argmin(ages))
            b, j = int(blades[first]), int(ages[first])
            raise WakeDivergence(
                f"the state-space wake diverged at t = {time:.6g} s: blade {b + 1}, tip vortex "
                f"marker of age {math.degrees(s.dzeta * (j + 1)):.0f} deg is at "
                f"{distance[b, j]:.3g} m (at most {reach[j]:.3g} m expected)"
            )


def _interpolated(records, time: float, omega: float):
    """(edges, Gamma) at ``time`` between the two records around it, in the turning frame
    (module text); beyond the records the nearest one turned rigidly, its Gamma held."""
    times = [r[0] for r in records]
    i = int(np.searchsorted(times, time))
    if i == 0 or i == len(records):
        t, edges, gamma = records[0 if i == 0 else -1]
        return turned(edges, omega * (time - t)), gamma
    (ta, ea, ga), (tb, eb, gb) = records[i - 1], records[i]
    s = (time - ta) / (tb - ta)
    back = turned(eb, -omega * (tb - ta))
    return turned((1.0 - s) * ea + s * back, omega * s * (tb - ta)), (1.0 - s) * ga + s * gb
