"""Finite-state inflow of a rotor, fed by its blades' strip aerodynamics (the models:
docs/theory/inflow.md).

The air velocity at a point is the free stream plus the induced velocity of the inflow
model at the point's place on the disk: with H the hub frame (axes as columns, centre x0),
p = A^T (x - x0), r_bar = hypot(p_x, p_y) / R and psi = atan2(p_y, p_x) (psi = 0 aft),

    u_air = V_inf - lambda_i(r_bar, psi) Omega R z_H        (lambda_i positive down).

The states follow the blades' normal loads (the z_H component of the section force per
span) through :class:`aero.inflow.RotorLoading`: :meth:`RotorInflow.settle` sets them to
their steady values, :meth:`RotorInflow.advance` marches them over a converged time step
(coupled once per step, after the structure) by the trapezoidal rule in Heun's
predictor-corrector form, with the loads at both ends of the step:

    s* = s_n + h f(s_n, L_n),   s_{n+1} = s_n + (h / 2) [f(s_n, L_n) + f(s*, L_{n+1})],

second order. During the structural step to t the blades see the states extrapolated
along the last rate, s(t) = s_n + (t - t_n) f(s_n, L_n): without it the structure at
t_{n+1} would see the states of t_n, a lag of one step that made the trimmed controls
first order in the step (HART II BL theta0 3.603 deg at 5 deg steps against 3.775 deg at
1 deg). :meth:`settle` and :meth:`restore` set the time and rate of the states.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from aero.inflow import Flight, InflowModel, RotorLoading
from mbrotor.aeroelastic.marching_state import MapGroup, by_name
from mbrotor.aeroelastic.strip import BladeAirloads

_IDENTITY = np.eye(3)
_IDENTITY.setflags(write=False)


class RotorInflow:
    """An inflow model's states for one rotor, and the air velocity they induce."""

    def __init__(
        self,
        model: InflowModel,
        flight: Flight,
        free_stream,
        axes: np.ndarray | None = None,
        centre=(0.0, 0.0, 0.0),
    ):
        self.model = model
        self.flight = flight
        self.free_stream = np.asarray(free_stream, float).reshape(3)
        if axes is not None and np.array_equal(axes, _IDENTITY):
            axes = None
        self.axes = _IDENTITY if axes is None else np.asarray(axes, float)
        self.centre = np.asarray(centre, float).reshape(3)
        self.states = np.asarray(model.initial_states(), float)
        self.previous_loading: RotorLoading | None = None  # L_n of the next step
        self.time = 0.0  # t_n of the states
        self.rate: np.ndarray | None = None  # f(s_n, L_n), for the extrapolation

    def states_at(self, time: float) -> np.ndarray:
        """The states extrapolated to ``time`` along the last rate (module text;
        docs/theory/coupling.md (CP-7))."""
        if self.rate is None:
            return self.states
        return self.states + (time - self.time) * self.rate

    def snapshot(self):
        return (self.states.copy(), self.previous_loading, self.time, self.rate)

    def restore(self, snap) -> None:
        states, self.previous_loading, self.time, self.rate = snap
        self.states = states.copy()

    def map_groups(self) -> list[MapGroup]:
        """The states as the memory between steps (:mod:`mbrotor.aeroelastic.marching_state`),
        of the model's ``state_layout`` (None where it states none)."""
        if not self.states.size:
            return []
        kind = getattr(self.model, "state_layout", None)
        return [MapGroup("inflow states", self.states, kind=kind)]

    def set_map_groups(self, groups, loading: RotorLoading) -> None:
        """Take up :meth:`map_groups`' states at the same time, under the disk ``loading``
        of the blades now (the loading and rate of the next step)."""
        if not self.states.size:
            return
        self.states = by_name(groups)["inflow states"].copy()
        self.previous_loading = loading
        self.rate = np.asarray(self.model.state_derivative(self.states, loading, self.flight))

    def disk_coordinates(self, position: np.ndarray):
        """(r_bar, psi) of points (n, 3) on the rotor disk."""
        p = np.asarray(position, float)
        if self.axes is not _IDENTITY or self.centre.any():  # the hub frame is not inertial
            p = (p - self.centre) @ self.axes
        return np.hypot(p[:, 0], p[:, 1]) / self.flight.radius, np.arctan2(p[:, 1], p[:, 0])

    def air_velocity(self, position: np.ndarray, time: float = 0.0) -> np.ndarray:
        """Free stream plus induced velocity at points (n, 3), inertial frame
        (docs/theory/coupling.md (CP-5))."""
        r_bar, psi = self.disk_coordinates(position)
        states = self.states_at(time)
        lam = self.model.induced_velocity(states, np.clip(r_bar, 0.0, 1.0), psi, self.flight)
        down = -np.asarray(lam, float)[:, None] * self.flight.tip_speed * self.axes[:, 2]
        return self.free_stream + down

    def loading(self, airloads: Sequence[BladeAirloads]) -> RotorLoading:
        """The blades' normal loads (one :class:`BladeAirloads` per blade) as a disk loading."""
        return self.stacked_loading(
            np.stack([blade.kinematics.position for blade in airloads]),
            np.stack([blade.loads.force for blade in airloads]),
            np.stack([blade.blade.stations.width for blade in airloads]),
        )

    def stacked_loading(self, position, force, width) -> RotorLoading:
        """The disk loading of all blades' stations at once: positions and section forces
        per span (N_b, n_s, 3), strip widths (N_b, n_s); a blade's azimuth is the circular
        mean of its stations'."""
        nb, ns = width.shape
        r_bar, psi = self.disk_coordinates(position.reshape(nb * ns, 3))
        psi = psi.reshape(nb, ns)
        mean = np.arctan2(np.sin(psi).sum(axis=1), np.cos(psi).sum(axis=1))
        normal = force @ self.axes[:, 2]
        if not np.isfinite(normal).all():
            raise ValueError("RotorLoading.normal_force must be finite (the blades' loads)")
        dr_bar = np.ascontiguousarray(width / self.flight.radius, dtype=float)
        return RotorLoading.unchecked(normal, r_bar.reshape(nb, ns), dr_bar, mean)

    def settle(self, airloads: Sequence[BladeAirloads], time: float = 0.0) -> None:
        """States at their steady values under the blades' loads, at ``time``."""
        loading = self.loading(airloads)
        self.states = np.asarray(self.model.steady_states(loading, self.flight))
        self.previous_loading, self.time = loading, float(time)
        self.rate = np.asarray(self.model.state_derivative(self.states, loading, self.flight))

    def advance(self, airloads: Sequence[BladeAirloads], dt: float) -> None:
        """One trapezoidal (Heun) step of the inflow equations (module text;
        docs/theory/coupling.md (CP-6)); ``airloads``
        are the blades' loads at the end of the step (the converged structural step)."""
        self.advance_loading(self.loading(airloads), dt)

    def advance_loading(self, end: RotorLoading, dt: float) -> None:
        """:meth:`advance` with the disk loading at the end of the step given."""
        start = self.previous_loading or end
        f0 = self.rate
        if f0 is None or self.previous_loading is None:
            f0 = np.asarray(self.model.state_derivative(self.states, start, self.flight), float)
        predicted = self.states + dt * f0
        f1 = np.asarray(self.model.state_derivative(predicted, end, self.flight), float)
        self.states = self.states + 0.5 * dt * (f0 + f1)
        self.previous_loading, self.time = end, self.time + dt
        self.rate = np.asarray(self.model.state_derivative(self.states, end, self.flight), float)
