"""A rotor of rigid articulated blades in hinge coordinates: the fast flight-mechanics plant.

:class:`HingedRotor` marches the exact hinged rigid-blade equations
(:mod:`elements.hinged_blade`, two hinge angles per blade) with strip aerodynamics in one
compiled RK4 step (:mod:`mbrotor.aeroelastic.hinged_strip`), coupled once per step to the
same inflow object the beam model uses (a finite-state model, or a wake adapter). It is made
from a :class:`mbrotor.rotor.builder.Rotor` (the one builder's rotor, whose multibody model it
leaves untouched) by :meth:`Rotor.hinged_plant`, for a rotor whose hub is articulated with a
rigid (driven) pitch bearing and whose blades are rigid (:class:`RigidBlade`): the same
design as the stiff-beam rigid blade, a few hundred times fewer unknowns.

It offers what :func:`mbrotor.rotor.trim.trim` and a fixed-control march ask of a plant
(:class:`mbrotor.rotor.trim.CoupledRotor`'s ``revolution``, ``controls``, ``change_controls``,
``snapshot``, ``restore``, ``free_stream`` (gusts), ``step_observer``, ``real_time``), and the
hinge angles of every step (``state.y``), and what the command shell's trim run and its
recorded revolution read (``checkpoint_state``, ``resume_state``, ``airloads``,
``joint_angles``, ``tip_deflections``): a case selects it with ``[blade] formulation =
"hinge-coordinates"``. Not offered: unsteady sections, a free rotor speed, a control-system
pitch spring, several airfoils along the blade (each a clear error at construction), the
periodic start (settling is cheap here).

Pitch (docs/theory/hinged_blade.md (HB-10)): theta(psi_k) of the controls at each stage
time, its rate Omega dtheta/dpsi plus the change of the controls over the step (a ramp), its
acceleration Omega^2 d^2theta/dpsi^2.
"""

from __future__ import annotations

import copy
import math
import time as _time
from dataclasses import dataclass, replace

import numpy as np
from numpy.polynomial.legendre import leggauss

from aero.c81 import C81Table
from aero.sections import kernel_loads
from elements.hinged_blade import HingedBlade, body_mass
from mbrotor.aeroelastic.controls import Controls
from mbrotor.aeroelastic.gusts import FreeStream
from mbrotor.aeroelastic.hinged_strip import (
    evaluate,
    predicted_positions,
    rk4_step,
    stage_pitch,
)
from mbrotor.aeroelastic.hub_loads import HubLoads, resolved_hub_loads
from mbrotor.aeroelastic.marching_state import HINGE_GROUP, MapGroup, by_name
from mbrotor.aeroelastic.stations import StationKinematics
from mbrotor.aeroelastic.strip import BladeAirloads
from mbrotor.model.section_table import section_from_values
from mbrotor.rotor.description import FreeSpeed, RigidBlade
from mbrotor.rotor.hubs import ArticulatedHub, blade_axes
from mbrotor.rotor.trim import PlantState, Revolution, RotorPlant, apply_free_stream
from mbrotor.solvers.integrate import DynamicsError

#: Gauss points per interval of the section table in the blade's mass integral (HB-8)
MASS_GAUSS_POINTS = 6


@dataclass
class HingedState:
    """The plant between two steps: time, y (N_b, 4) = (q_1, q_2, qdot_1, qdot_2) per blade
    (hinge order of the hub), its rate, the air velocity at the stations now and their
    positions predicted a ``step`` on (N_b n_s, 3)."""

    time: float
    y: np.ndarray
    rate: np.ndarray
    air: np.ndarray
    predicted: np.ndarray
    step: float = 0.0  # the step the positions were predicted for

    def copy(self) -> HingedState:
        return HingedState(
            self.time,
            self.y.copy(),
            self.rate.copy(),
            self.air.copy(),
            self.predicted.copy(),
            self.step,
        )


class HingedRotor(RotorPlant):
    """Rigid articulated blades in hinge coordinates with strip aerodynamics and an inflow
    (module text); marched per revolution like :class:`mbrotor.rotor.trim.CoupledRotor`."""

    def __init__(self, rotor, steps_per_revolution: int):
        d = rotor.design
        _check_design(d)
        self.design, self.inflow, self.input = d, rotor.inflow, rotor.controls
        self.speed, self.steps = d.speed, int(steps_per_revolution)
        self.hinges = [kind for kind, _ in d.hub._hinges()]  # hinge order, e.g. flap, lag
        self.blades = [hinged_blade(d, k) for k in range(d.n_blades)]
        self.offsets = 2.0 * math.pi * np.arange(d.n_blades) / d.n_blades
        self._stations(rotor)
        table = d.hub.lag_damper_table
        damped = self.hinges.index("lag") if table is not None else -1
        rates = np.zeros(0) if table is None else np.ascontiguousarray(table.rate, float)
        torques = np.zeros(0) if table is None else np.ascontiguousarray(table.torque, float)
        self._blade_data = (
            np.stack([b.points for b in self.blades]),
            np.stack([b.axes for b in self.blades]),
            np.stack([b.mass for b in self.blades]),
            np.stack([b.spring for b in self.blades]),
            np.stack([b.damping for b in self.blades]),
            damped,
            rates,
            torques,
        )
        air = rotor.flight.air
        self.air = air
        aero = d.aero
        self._air_data = (
            air.density,
            air.speed_of_sound,
            bool(aero.yawed_drag),
            bool(aero.noncirculatory_pitch_rate),
        )
        table = aero.airfoils[0][1]  # (alpha in rad, Mach, values) of cl, cd, cm for the kernel
        self._c81 = tuple(
            a
            for name in ("cl", "cd", "cm")
            for mach, alpha, values in (table.grid(name),)
            for a in (np.ascontiguousarray(np.radians(alpha)), mach, values)
        )
        self._rotor = (self._blade_data, self._station_data, self._air_data, self._c81)
        n = d.n_blades * self.n_stations
        self._out = (
            np.empty((n, 3)),
            np.empty((n, 3, 3)),
            np.empty((n, 3)),
            np.empty((n, 3)),
            np.empty((n, 6)),
            np.empty((3, n)),
            np.empty((n, 6)),
            np.empty((n, 2, 3)),
        )
        self._hub = np.zeros(6)
        self.free_stream: FreeStream | None = None
        self.last: Revolution | None = None
        self.revolutions = 0
        self.observer = None
        self.step_observer = None  # step_observer(plant, state, hub loads, blade airloads)
        self.step_wall: list[float] = []
        self.step_simulated: list[float] = []
        self.clock = None  # the prescribed speed: no free shaft's clock
        self.state = self._start()

    # -- geometry -------------------------------------------------------------------------
    def _stations(self, rotor) -> None:
        """The stations of the beam model's strips (the same arclengths, widths, chord and
        offset), with their reference positions and section frames at t = 0."""
        d = self.design
        strips = [blade.stations for blade in rotor.blades]
        self.n_stations = len(strips[0])
        radius = d.blade_start + strips[0].arclength
        ref_x, ref_e = [], []
        for k in range(d.n_blades):
            span = _span(d, k)
            ref_x.append(radius[:, None] * span)
            ref_e.append(_section_frames(d, span, radius))
        geometry = rotor.blades[0].geometry
        stack = d.n_blades
        self._station_data = (
            np.ascontiguousarray(ref_x),
            np.ascontiguousarray(ref_e),
            np.tile(strips[0].width, stack),
            np.tile(np.asarray(geometry.chord, float), stack),
            np.tile(np.asarray(geometry.offset, float), stack),
        )
        self.strips = rotor.blades  # their stations, geometry and air, as the adapters read

    # -- the trim's interface (controls, change_controls, real_time: RotorPlant) ------------
    def rotor_speed(self, step=None) -> float:
        return self.speed

    def checkpoint_state(self) -> PlantState:
        """Everything the plant carries from one revolution to the next (as
        :meth:`CoupledRotor.checkpoint_state`; ``state`` a :class:`HingedState`)."""
        return PlantState(
            self.snapshot()[0],
            self.inflow.snapshot(),
            self.inflow.flight,
            np.array(self.inflow.free_stream, float),
            None,
            copy.deepcopy(vars(self.input)),
            None,
            self.revolutions,
            list(self.step_wall),
            list(self.step_simulated),
        )

    def resume_state(self, saved: PlantState) -> None:
        """Take up a :meth:`checkpoint_state` of this plant or of one built alike."""
        self.restore((saved.state, saved.inflow, self.controls))
        self.inflow.flight, self.inflow.free_stream = saved.flight, saved.free_stream
        vars(self.input).update(copy.deepcopy(saved.controls))
        self.revolutions = saved.revolutions
        self.step_wall, self.step_simulated = list(saved.step_wall), list(saved.step_simulated)

    def snapshot(self):
        return self.state.copy(), self.inflow.snapshot(), self.controls

    def restore(self, snap) -> None:
        """Back to a :meth:`snapshot`; the loads are evaluated there again, so that
        :meth:`airloads` and :meth:`hub_loads` describe the restored state."""
        state, inflow, self.controls = snap
        self.inflow.restore(inflow)
        self.state = state.copy()
        self._evaluate(state.time, self.state.y, self.state.air)  # the loads there

    # -- marching -------------------------------------------------------------------------
    def _pitch(self, times, h: float) -> np.ndarray:
        """(len(times), N_b, 3): theta, thetadot, thetaddot of every blade (module text; the
        controls' change from the first time to the last over ``h`` is their rate)."""
        controls = [self.input.at(t) for t in times]
        orders = sorted({1} | {n for c in controls for n in c.harmonics})
        coefficients = np.array([_coefficients(c, orders) for c in controls])
        change = (coefficients[-1] - coefficients[0]) / h if h > 0.0 else 0.0 * coefficients[0]
        out = np.empty((len(times), self.design.n_blades, 3))
        stage_pitch(
            np.array(times, float),
            self.speed,
            self.offsets,
            np.array(orders, float),
            coefficients,
            change,
            out,
        )
        return out

    def _evaluate(self, t: float, y: np.ndarray, air: np.ndarray) -> np.ndarray:
        rate = np.empty_like(y)
        pitch = self._pitch([t], 0.0)[0]
        evaluate(self.speed * t, self.speed, y, pitch, air, self._rotor, self._out, rate, self._hub)
        return rate

    def _positions(self, time: float, y, rate, h: float, reference, out=None) -> np.ndarray:
        """Positions (N_b n, 3) of points on the pitch axes (``reference`` (N_b, n, 3) at
        t = 0) at ``time`` + ``h``, the hinge angles predicted a step ``h`` on from ``y`` and
        ``rate`` (h = 0: where they are); into ``out`` if given."""
        out = np.empty((reference.shape[0] * reference.shape[1], 3)) if out is None else out
        hub_angle = self.speed * (time + h)
        predicted_positions(hub_angle, self.speed, y, rate, h, self._blade_data, reference, out)
        return out

    def _predict(self, h: float) -> None:
        """Station positions one step ``h`` on (for the air velocity at the step's end); the
        compiled step predicts them for a next step of its own length."""
        s = self.state
        self._positions(s.time, s.y, s.rate, h, self._station_data[0], s.predicted)

    def _start(self) -> HingedState:
        """Hinges at rest at zero (the blade's centrifugal equilibrium without flap spring
        preload), the inflow settled under the blades' loads there."""
        y = np.zeros((self.design.n_blades, 4))
        positions = self._positions(0.0, y, y, 0.0, self._station_data[0])
        air = self.inflow.air_velocity(positions, 0.0)
        self._evaluate(0.0, y, air)
        self.inflow.settle(self.airloads())  # every inflow object settles on the airloads
        air = self.inflow.air_velocity(positions, 0.0)
        rate = self._evaluate(0.0, y, air)
        h = 2.0 * math.pi / self.speed / self.steps
        self.state = HingedState(0.0, y, rate, air, np.empty_like(air), h)
        self._predict(h)
        return self.state

    def airloads(self) -> list[BladeAirloads]:
        """The blades' section loads at the last evaluation (the state now)."""
        position, frame, velocity, omega, flow, coefficients, scalars, vectors = self._out
        ns = self.n_stations
        chord = self._station_data[3]
        loads = kernel_loads(flow, coefficients, scalars, vectors, chord, self.air)
        out = []
        for b, strip in enumerate(self.strips):
            rows = slice(b * ns, (b + 1) * ns)
            kin = StationKinematics(position[rows], frame[rows], velocity[rows], omega[rows])
            fields = {k: v[rows] for k, v in vars(loads).items()}
            out.append(BladeAirloads(strip, kin, replace(loads, **fields)))
        return out

    def _loading(self):
        """The disk loading of the last evaluation (:meth:`RotorInflow.stacked_loading`)."""
        nb, ns = self.design.n_blades, self.n_stations
        position, vectors = self._out[0], self._out[7]
        return self.inflow.stacked_loading(
            position.reshape(nb, ns, 3),
            vectors[:, 0].reshape(nb, ns, 3),
            self._station_data[2].reshape(nb, ns),
        )

    def hub_loads(self) -> HubLoads:
        """The loads on the hub at the last evaluation (HART II signs, as
        :func:`mbrotor.aeroelastic.hub_loads.hub_loads` gives them for the beam model)."""
        return resolved_hub_loads(self._hub[:3], self._hub[3:], np.eye(3), self.speed)

    def step(self, h: float) -> None:
        """One RK4 step of length ``h`` with the inflow advanced after it (module text)."""
        s = self.state
        if s.step != h:  # a changed step (the record step of a trim run): predict anew
            s.step = h
            self._predict(h)
        t_end = s.time + h
        apply_free_stream(self.inflow, self.free_stream, t_end)
        air_end = self.inflow.air_velocity(s.predicted, t_end)
        predicted = np.empty_like(s.predicted)
        pitch = self._pitch([s.time, s.time + 0.5 * h, t_end], h)
        rate = s.rate.copy()
        work = (self._out, self._hub, predicted)
        y = rk4_step(s.time, h, self.speed, s.y, rate, pitch, (s.air, air_end), self._rotor, work)
        if not np.all(np.isfinite(y)):
            raise DynamicsError(
                f"the hinged rotor diverged in the step to t = {t_end:.6g} s (hinge angles "
                "not finite)"
            )
        self.state = HingedState(t_end, y, rate, air_end, predicted, h)

    def march_step(self, h: float) -> list[BladeAirloads] | None:
        """:meth:`step`, then the inflow advanced over it; the blades' airloads where a wake
        read them (None for a finite-state model, which reads the disk loading)."""
        self.step(h)
        if hasattr(self.inflow, "advance_loading"):
            self.inflow.advance_loading(self._loading(), h)
            return None
        airloads = self.airloads()
        self.inflow.advance(airloads, h)
        return airloads

    # -- the marching scheme's memory (mbrotor.aeroelastic.marching_state) ----------------
    def map_groups(self) -> list[MapGroup]:
        """The hinge angles and rates (N_b, 4), the air velocity sampled at the stations for
        the next step (N_b, n_s, 3), and the inflow's groups."""
        nb, s = self.design.n_blades, self.state
        if not hasattr(self.inflow, "map_groups"):
            raise TypeError(f"the inflow {type(self.inflow).__name__} offers no map groups")
        return [
            MapGroup(HINGE_GROUP, s.y, per_blade=True),
            MapGroup("air at the stations", s.air.reshape(nb, -1, 3), True, "vector"),
            *self.inflow.map_groups(),
        ]

    def set_map_groups(self, groups) -> None:
        """Take up :meth:`map_groups`' arrays at the state's time: the rate, the predicted
        positions, the loads and the inflow's derived data follow from them."""
        values, s = by_name(groups), self.state
        s.y = values[HINGE_GROUP].copy()
        s.air = values["air at the stations"].reshape(s.air.shape).copy()
        s.rate = self._evaluate(s.time, s.y, s.air)
        self._predict(s.step)
        if hasattr(self.inflow, "advance_loading"):
            self.inflow.set_map_groups(groups, self._loading())
        else:
            self.inflow.set_map_groups(groups, self.airloads())

    def revolution(self) -> np.ndarray:
        """March one revolution; the mean (thrust, rolling, pitching moment) over it."""
        h = 2.0 * math.pi / self.speed / self.steps
        record = Revolution()
        tick = _time.perf_counter()
        for _ in range(self.steps):
            airloads = self.march_step(h)
            loads = self.hub_loads()
            record.time.append(self.state.time)
            record.steps.append(h)
            record.loads.append((loads.thrust, loads.roll_moment, loads.pitch_moment))
            if self.step_observer is not None:
                airloads = self.airloads() if airloads is None else airloads
                self.step_observer(self, self.state, loads, airloads)
            now = _time.perf_counter()
            self.step_wall.append(now - tick)
            self.step_simulated.append(h)
            tick = now
        return self._revolution_marched(record)

    def joint_angles(self, step: HingedState | None = None) -> np.ndarray:
        """The angles (rad) of every blade's hinges (the hub's order) and pitch bearing, blade
        by blade: the order of the beam model's revolute joints (the builder's
        ``joint_kinds``), at a step (default: now)."""
        s = self.state if step is None else step
        pitch = self._pitch([s.time], 0.0)[0, :, 0]
        return np.column_stack([s.y[:, :2], pitch]).ravel()

    def tip_deflections(self, psi: float) -> np.ndarray:
        """(N_b, 3): flap, lag (m) and elastic torsion (rad, 0: rigid) of each tip now, as
        :func:`mbrotor.rotor.record.tip_deflections` defines them for the beam model (the tip
        brought back to its t = 0 place by R_z(-psi), against its reference position)."""
        d = self.design
        nb, s = d.n_blades, self.state
        tips = np.stack([d.radius * _span(d, k) for k in range(nb)])
        out = self._positions(s.time, s.y, s.y, 0.0, tips[:, None, :].copy())
        c, sn = math.cos(psi), math.sin(psi)
        back = np.array([[c, sn, 0.0], [-sn, c, 0.0], [0.0, 0.0, 1.0]])  # R_z(-psi)
        result = np.zeros((nb, 3))
        for k in range(nb):
            lead, normal = blade_axes(_span(d, k))
            delta = back @ out[k] - tips[k]
            result[k, :2] = delta @ normal, delta @ lead
        return result

    def hinge_angles(self, kind: str) -> np.ndarray:
        """(N_b,) the hinge angles of ``kind`` ("flap", "lag") now (rad)."""
        return self.state.y[:, self.hinges.index(kind)].copy()


def hinge_coordinate_problem(d) -> tuple[str, str] | None:
    """Why a design cannot be marched in hinge coordinates, as (case-file key, message), or
    None when it can."""
    hub = d.hub
    if not isinstance(hub, ArticulatedHub):
        return "rotor.hub", "hinge coordinates need an articulated hub"
    if hub.pitch_stiffness is not None:
        return "hub.pitch_stiffness", "hinge coordinates drive the pitch rigidly: leave it out"
    if not isinstance(d.blade, RigidBlade):
        return "blade.model", "hinge coordinates need rigid blades (model = 'rigid')"
    if isinstance(d.shaft, FreeSpeed):
        return "rotor.shaft", "hinge coordinates need a prescribed rotor speed"
    if d.aero.unsteady is not None:
        return "aero.unsteady", "hinge coordinates take quasi-steady sections"
    if len(d.aero.airfoils) != 1 or not isinstance(d.aero.airfoils[0][1], C81Table):
        return "aero.airfoil", "hinge coordinates take one C-81 airfoil table for the whole blade"
    return None


def _check_design(d) -> None:
    problem = hinge_coordinate_problem(d)
    if problem is not None:
        raise ValueError(f"{problem[1]} ([{problem[0].replace('.', '] ', 1)})")


def _span(d, k: int) -> np.ndarray:
    psi = 2.0 * math.pi * k / d.n_blades
    cb, sb = math.cos(d.hub.precone), math.sin(d.hub.precone)
    return np.array([cb * math.cos(psi), cb * math.sin(psi), sb])


def _twist(d, radius: np.ndarray) -> np.ndarray:
    """The blade's built-in twist at radii (rad): its table's column plus the linear twist,
    as the builder sets the beam's reference frames."""
    blade = d.blade
    table = blade.sections
    return table.at(radius - d.blade_start)["twist"] + blade.twist * (
        radius / d.radius - blade.twist_zero
    )


def _section_frames(d, span: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """(n, 3, 3) reference section frames (columns e1 e2 e3) at radii on a span (the
    builder's: e2 toward the leading edge, twist turning 2 toward 3)."""
    lead, normal = blade_axes(span)
    out = np.empty((radius.size, 3, 3))
    for i, tw in enumerate(_twist(d, radius)):
        e2 = math.cos(tw) * lead + math.sin(tw) * normal
        out[i] = np.column_stack([span, e2, np.cross(span, e2)])
    return out


def hinged_blade(d, k: int) -> HingedBlade:
    """Blade ``k``'s chain and mass (docs/theory/hinged_blade.md (HB-8)): the hinges of the
    hub in its order, at their radii on the span, axes of
    :meth:`ArticulatedHub.hinge_axes`; the pitch bearing at the blade root about the span; the
    mass of the blade's section table from its root to the tip by Gauss quadrature."""
    hub = d.hub
    span = _span(d, k)
    axes = hub.hinge_axes(span)
    chain = hub._hinges()
    points = [radius * span for _, radius in chain] + [d.blade_start * span]
    spring = [hub._hinge_law(kind)[0] for kind, _ in chain]
    damping = [hub._hinge_law(kind)[1] for kind, _ in chain]
    length = d.radius - d.blade_start
    table = d.blade.sections_for(length, d.speed)  # full columns: a Section needs them
    edges = np.unique(np.concatenate([[0.0, length], table.s[(table.s > 0) & (table.s < length)]]))
    x, w = leggauss(MASS_GAUSS_POINTS)
    cells = list(zip(edges[:-1], edges[1:], strict=True))
    s = np.concatenate([0.5 * (b - a) * x + 0.5 * (a + b) for a, b in cells])
    weights = np.concatenate([0.5 * (b - a) * w for a, b in cells])
    props = table.at(s)
    sections = np.stack(
        [
            section_from_values({c: float(v[i]) for c, v in props.items()}).mass
            for i in range(s.size)
        ]
    )
    radius = d.blade_start + s
    mass = body_mass(
        radius[:, None] * span, _section_frames(d, span, radius), sections, weights, points[-1]
    )
    return HingedBlade(
        np.array(points),
        np.array([axes[kind] for kind, _ in chain] + [span]),
        mass,
        np.array(spring),
        np.array(damping),
    )


def _coefficients(c: Controls, orders) -> np.ndarray:
    """[theta0, theta_nc, theta_ns for n in orders] of controls ``c``."""
    out = [c.theta0]
    for n in orders:
        out += [c.theta1c, c.theta1s] if n == 1 else list(c.harmonics.get(n, (0.0, 0.0)))
    return np.array(out, float)
