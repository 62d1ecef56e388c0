"""The one rotor builder: a :class:`mbrotor.rotor.description.RotorDesign` in a
:class:`mbrotor.rotor.description.FlightCondition`, with an inflow model or a free-vortex wake,
made into a model ready to march (docs/theory/rotor.md).

Geometry (docs/conventions.md, the hub frame H is the inertial frame; the placement turns the
free stream into H): the hub node at the origin turns about +z as the design's ``shaft``
says. Blade k (k = 0 .. Nb - 1) points at psi_k = 2 pi k / Nb at t = 0, along the coned span
s_k = (cos beta_p cos psi_k, cos beta_p sin psi_k, sin beta_p) (the hub's precone beta_p).
The hub kind (:mod:`mbrotor.rotor.hubs`) places its own nodes and joints between the hub
node and the blade root at ``blade_start`` s_k, with the blade's pitch law theta(psi_k(t))
of :class:`mbrotor.aeroelastic.controls.BladePitch`; the blade is a straight beam of
``n_elements`` Lagrange elements from its root to the tip at ``radius`` s_k.

Sections: the property table's arclength runs from the blade root; each element takes the
table at its mid-span, the reference frames take its ``twist`` column at the nodes (plus the
blade's linear twist); section axis 2 points to the leading edge (z x s_k before twist), axis
3 = 1 x 2; twist turns 2 toward 3 (nose up).

Aerodynamics: ``stations`` equal strips from the root cutout to the tip
(:func:`mbrotor.aeroelastic.stations.strip_stations`), the airfoil of each station the last
entry of ``airfoils`` whose start radius lies at or inboard of it; all blades in one
:class:`mbrotor.aeroelastic.strip.StripAeroGroup`. The air velocity is the free stream plus the
induced velocity of the inflow model (:class:`mbrotor.aeroelastic.inflow.RotorInflow`) or of
a free-vortex wake (:class:`mbrotor.aeroelastic.wake_inflow.WakeInflow`, given
:class:`wake.rotor_wake.RotorWakeSettings` in place of the inflow model), or of any other
adapter: an inflow model with a method ``coupled_inflow(design, flight, free_stream)`` returns
the object the rotor couples to (the interface of ``RotorInflow``: ``air_velocity``,
``settle``, ``advance``, ``snapshot``, ``restore``).
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from aero.airfoil import Airfoil
from aero.inflow import Flight, InflowModel
from elements.beam import chain_connectivity
from elements.body import RigidBody
from elements.joints import RevoluteJoint
from mbrotor.aeroelastic.controls import BladePitch, ControlInput, Controls, RotorClock
from mbrotor.aeroelastic.gusts import FreeStream
from mbrotor.aeroelastic.inflow import RotorInflow
from mbrotor.aeroelastic.state_space_wake_inflow import StateSpaceWakeInflow
from mbrotor.aeroelastic.stations import strip_stations
from mbrotor.aeroelastic.strip import SectionGeometry, StripAero, StripAeroGroup
from mbrotor.aeroelastic.unsteady_sections import UnsteadySettings
from mbrotor.aeroelastic.wake_inflow import WakeInflow
from mbrotor.model.section_table import section_from_values
from mbrotor.model.system import Model
from mbrotor.rotor.description import SHAFT_AXIS, FlightCondition, FreeSpeed, RotorDesign
from mbrotor.rotor.hinged_rotor import HingedRotor
from mbrotor.rotor.hubs import blade_axes
from mbrotor.rotor.trim import CoupledRotor
from mbrotor.solvers.integrate import DynamicOptions, DynamicState, initial_conditions
from mbrotor.solvers.linearize import RotatingFrame, rotating_motion, steady_state
from wake.rotor_wake import RotorWakeSettings
from wake.state_space import StateSpaceWakeSettings


@dataclass
class Rotor:
    """A built rotor: the model and what drives and reads it."""

    design: RotorDesign
    flight: FlightCondition
    model: Model
    aero: StripAeroGroup
    inflow: RotorInflow | WakeInflow | StateSpaceWakeInflow
    controls: ControlInput
    hub: int = 0
    roots: list[int] = field(default_factory=list)  # blade root node (B side of the bearing)
    tips: list[int] = field(default_factory=list)
    spans: list[np.ndarray] = field(default_factory=list)  # s_k
    joint_kinds: list[tuple[int, str]] = field(default_factory=list)  # (blade, kind) per
    # revolute joint of the model, in its order: kind "flap", "lag", "pitch" (or, blade -1,
    # "shaft": the free shaft's joint to the ground)
    ground: int | None = None  # free rotor speed: the clamped node under the shaft
    clock: RotorClock | None = None  # free rotor speed: the hub's azimuth history

    def joints_of(self, kind: str) -> list[int]:
        """Indices (into the model's revolute joints and joint angles) of every blade's
        hinge of ``kind`` ("flap", "lag", "pitch"), blade by blade."""
        return [i for i, (_, k) in enumerate(self.joint_kinds) if k == kind]

    @property
    def blades(self) -> list[StripAero]:
        return self.aero.blades

    @property
    def free_stream(self) -> np.ndarray:
        """The free stream in the hub frame (m/s)."""
        return self.design.placement.free_stream(self.flight.wind_speed)

    @property
    def frame(self) -> RotatingFrame:
        return RotatingFrame(SHAFT_AXIS, self.design.speed, np.zeros(3))

    def start(self) -> DynamicState:
        """Initial condition: the steady rotating state of the structure alone (the
        aerodynamic loads then act from the first step; an articulated hub's hinges held
        while the speed rises and let go at speed, :func:`_held_hinges`), the inflow states
        settled under the blades' loads at that state."""
        model, frame = self.model, self.frame
        hinges = self.joints_of("flap") + self.joints_of("lag")
        with model.without_beam_loads(), _held_shaft(model, self.ground):
            if hinges:  # held while the speed rises, then let go at speed (module text)
                with _held_hinges(model, hinges):
                    state = steady_state(model, frame)
                state = steady_state(model, frame, state, frame.speed)
            else:
                state = steady_state(model, frame)
        start = initial_conditions(model, state, rotating_motion(model, state, frame).velocity)
        airloads = self.aero.airloads(model, start.state, start.motion, 0.0)
        self.inflow.settle(airloads)
        self.aero.settle(airloads, 0.0)  # unsteady sections, if any
        return start

    def plant(
        self, steps_per_revolution: int, options: DynamicOptions | None = None, start=None
    ) -> CoupledRotor | HingedRotor:
        """The coupled rotor marched revolution by revolution (:class:`CoupledRotor`), with
        the flight condition's gusts on its free stream; rigid blades whose formulation is
        "hinge-coordinates" give :meth:`hinged_plant` (``options`` and ``start`` are the beam
        model's: not taken)."""
        if getattr(self.design.blade, "formulation", None) == "hinge-coordinates":
            if start is not None:
                raise ValueError("a hinge-coordinate plant starts from its own rest state")
            return self.hinged_plant(steps_per_revolution)
        start = self.start() if start is None else start
        plant = CoupledRotor(
            self.model,
            self.aero,
            self.inflow,
            self.controls,
            start,
            self.design.speed,
            steps_per_revolution,
            hub=self.hub,
            options=options,
            ground=self.ground,
            clock=self.clock,
        )
        if self.flight.gusts:
            plant.free_stream = FreeStream(tuple(self.free_stream), self.flight.gusts)
        return plant

    def hinged_plant(self, steps_per_revolution: int) -> HingedRotor:
        """The same rotor with its rigid blades in hinge coordinates
        (:class:`mbrotor.rotor.hinged_rotor.HingedRotor`: an articulated hub with rigid pitch
        and rigid blades), sharing this rotor's inflow and control input, with the flight
        condition's gusts; the inflow is settled anew."""
        plant = HingedRotor(self, steps_per_revolution)
        if self.flight.gusts:
            plant.free_stream = FreeStream(tuple(self.free_stream), self.flight.gusts)
        return plant


def build_rotor(
    design: RotorDesign,
    flight: FlightCondition,
    inflow_model: InflowModel | RotorWakeSettings | StateSpaceWakeSettings,
    controls: Controls | None = None,
) -> Rotor:
    """The model of ``design`` in ``flight`` with the inflow model or free wake (module
    text)."""
    d, hub, blade = design, design.hub, design.blade
    if not hub.blade_start < d.aero.root_cutout < d.radius:
        raise ValueError(
            "need blade root (pitch bearing) < root cutout < radius, got "
            f"{hub.blade_start:g}, {d.aero.root_cutout:g}, {d.radius:g} m"
        )
    source = ControlInput(controls or Controls())
    n = blade.n_elements * blade.order + 1
    s_nodes = np.linspace(0.0, d.radius - hub.blade_start, n)
    local = chain_connectivity(blade.n_elements, blade.order)
    s_mid = 0.5 * (s_nodes[local[:, 0]] + s_nodes[local[:, -1]])
    table = blade.sections_for(s_nodes[-1], d.speed)
    props = table.at(s_mid)
    sections = [
        section_from_values({k: float(v[e]) for k, v in props.items()}, f"blade:{e}")
        for e in range(blade.n_elements)
    ]
    r_nodes = hub.blade_start + s_nodes
    twist = table.at(s_nodes)["twist"] + blade.twist * (r_nodes / d.radius - blade.twist_zero)

    positions, frames, layout = [np.zeros(3)], [np.eye(3)], []
    cb, sb = math.cos(hub.precone), math.sin(hub.precone)
    for k in range(d.n_blades):
        psi = 2.0 * math.pi * k / d.n_blades
        span = np.array([cb * math.cos(psi), cb * math.sin(psi), sb])
        lead, normal = blade_axes(span)
        own = []
        for x in hub.nodes(span):
            own.append(len(positions))
            positions.append(np.asarray(x, float))
            frames.append(np.eye(3))
        root = len(positions)
        for r, tw in zip(r_nodes, twist, strict=True):
            e2 = math.cos(tw) * lead + math.sin(tw) * normal  # twist turns 2 toward 3
            positions.append(r * span)
            frames.append(np.column_stack([span, e2, np.cross(span, e2)]))
        layout.append((own, root, span, psi))

    free_speed = isinstance(d.shaft, FreeSpeed)
    if free_speed:
        positions.append(np.zeros(3))  # the ground under the shaft
        frames.append(np.eye(3))
    model = Model(np.array(positions))
    clock = None
    if free_speed:
        clock = RotorClock(d.speed)
        ground = len(positions) - 1
        _free_shaft(model, d.shaft, ground)
    else:
        model.drive(0, d.shaft.drive())
    free_stream = d.placement.free_stream(flight.wind_speed)
    rotor_flight = Flight.from_free_stream(d.speed, d.radius, flight.air.density, free_stream)
    if free_speed and not hasattr(inflow_model, "induced_velocity"):
        raise ValueError(
            "a free rotor speed needs a finite-state inflow model: the wakes are laid out for "
            "a constant speed"
        )
    if isinstance(inflow_model, RotorWakeSettings):
        _check_wake(inflow_model, d)
        inflow = WakeInflow(inflow_model, rotor_flight, free_stream)
    elif isinstance(inflow_model, StateSpaceWakeSettings):
        _check_wake(inflow_model, d)
        inflow = StateSpaceWakeInflow(inflow_model, rotor_flight, free_stream)
    elif hasattr(inflow_model, "coupled_inflow"):  # an adapter of the aeroelastic layer
        inflow = inflow_model.coupled_inflow(design, rotor_flight, free_stream)
    else:
        inflow = RotorInflow(inflow_model, rotor_flight, free_stream)
    airfoils = sorted(d.aero.airfoils, key=lambda item: item[0])
    station_airfoil, blades, roots, tips, spans, joint_kinds = None, [], [], [], [], []
    unsteady = None
    if d.aero.unsteady is not None:  # a wake's induced velocity enters as a gust (Kuessner)
        wake = isinstance(inflow, (WakeInflow, StateSpaceWakeInflow))
        stream = tuple(free_stream) if wake else None
        unsteady = UnsteadySettings(d.aero.unsteady, free_stream=stream)
    for index, (own, root, span, psi) in enumerate(layout):
        model.add_beam(
            local + root, np.array(frames), sections, blade.order, damping=blade.structural_damping
        )
        pitch_law = BladePitch(source, d.speed, psi, clock)
        kinds = hub.connect(model, 0, own, root, span, pitch_law)
        joint_kinds += [(index, kind) for kind in kinds]
        stations = strip_stations(
            model, index, d.aero.root_cutout - hub.blade_start, s_nodes[-1], d.aero.stations
        )
        if station_airfoil is None:
            station_airfoil = _airfoil_index(airfoils, hub.blade_start + stations.arclength)
        m = len(stations)
        geometry = SectionGeometry(
            np.full(m, d.aero.chord),
            np.full(m, d.aero.quarter_chord_offset),
            [a for _, a in airfoils],
            None if len(airfoils) == 1 else station_airfoil,
        )
        blades.append(
            StripAero(
                index,
                stations,
                geometry,
                flight.air,
                inflow.air_velocity,
                yawed_drag=d.aero.yawed_drag,
                noncirculatory_pitch_rate=d.aero.noncirculatory_pitch_rate,
                unsteady=unsteady,
            )
        )
        roots.append(root)
        tips.append(root + n - 1)
        spans.append(span)
    aero = StripAeroGroup(blades)
    model.add_load_group(aero)  # one evaluation for all blades
    if free_speed:
        joint_kinds.append((-1, "shaft"))  # the shaft joint, added first: index 0 of its kind
        joint_kinds.insert(0, joint_kinds.pop())
    rotor = Rotor(d, flight, model, aero, inflow, source, 0, roots, tips, spans, joint_kinds)
    if free_speed:
        rotor.ground, rotor.clock = ground, clock
    return rotor


@contextlib.contextmanager
def _held_shaft(model: Model, ground: int | None):
    """A free shaft held at its start angle by a spring, its torque off, while the steady
    rotating state is found (the rotor has no equilibrium in its own angle, and the shaft
    torque is not balanced without the airloads); with no torque the spring carries nothing."""
    if ground is None:
        yield
        return
    k = next(i for i, j in enumerate(model.joints) if j.node_a == ground)
    joint, torque = model.joints[k], model.dead_nodal[0].copy()
    held = dataclasses.replace(joint, stiffness=HELD_SHAFT_STIFFNESS, rest_angle=None)
    model.joints[k] = held
    model.dead_nodal[0] = 0.0
    model._assembler = None  # the joint groups carry the joint parameters
    try:
        yield
    finally:
        model.joints[k] = joint
        model.dead_nodal[0] = torque
        model._assembler = None


#: torsional stiffness (N m/rad) that holds a free shaft while the start is found
HELD_SHAFT_STIFFNESS = 1e6


@contextlib.contextmanager
def _held_hinges(model: Model, hinges: Sequence[int]):
    """The flap and lag hinges (indices into the model's revolute joints) held at their
    reference angle by stiff springs while the steady start raises the speed: a hinge without
    a spring has no equilibrium at rest, and on a coned hub the first Newton steps at speed
    would swing the blade past the vertical to the equilibrium standing up the shaft (flap
    92 deg, found with precone 2 deg)."""
    revolute = [i for i, j in enumerate(model.joints) if isinstance(j, RevoluteJoint)]
    saved = {revolute[h]: model.joints[revolute[h]] for h in hinges}
    for k, joint in saved.items():
        model.joints[k] = dataclasses.replace(
            joint, stiffness=HELD_HINGE_STIFFNESS, rest_angle=None
        )
    model._assembler = None  # the joint groups carry the joint parameters
    try:
        yield
    finally:
        for k, joint in saved.items():
            model.joints[k] = joint
        model._assembler = None


#: torsional stiffness (N m/rad) that holds the hinges while the start raises the speed
HELD_HINGE_STIFFNESS = 1e7


def _free_shaft(model: Model, shaft: FreeSpeed, ground: int) -> None:
    """The hub node on a revolute joint about +z to the clamped ground node, the drive
    train's inertia on it, and the shaft torque (docs/theory/rotor.md, "Free rotor speed"):
    a prescribed torque Q_0 is a moment Q_0 e_z on the hub; a PI governor is the joint's
    spring k_i (theta - Omega_ref t) and damper k_p theta_dot with k_p Omega_ref added to
    Q_0, so that Q = Q_0 - k_p (Omega - Omega_ref) - k_i (theta - Omega_ref t)."""
    model.clamp(ground)
    omega, gov = shaft.omega, shaft.governor
    if gov is None:
        model.add_joint(RevoluteJoint(ground, 0, SHAFT_AXIS))
        torque = shaft.torque
    else:
        law = (gov.integral, gov.proportional, lambda t: omega * t)
        model.add_joint(RevoluteJoint(ground, 0, SHAFT_AXIS, *law))
        torque = shaft.torque + gov.proportional * omega
    inertia = shaft.inertia * np.eye(3)  # only the part about z moves: x, y are held
    model.add_rigid_body(0, RigidBody.from_properties(1.0, inertia))
    if torque != 0.0:
        model.add_nodal_load(0, moment=(0.0, 0.0, torque))


def _check_wake(settings, design: RotorDesign) -> None:
    """A wake's blade count and speed are the rotor's."""
    w, d = settings, design
    if w.n_blades != d.n_blades or not math.isclose(w.omega, d.speed, rel_tol=1e-12):
        raise ValueError(
            f"the wake is set up for {w.n_blades} blades at {w.omega:g} rad/s, the rotor "
            f"has {d.n_blades} at {d.speed:g} rad/s"
        )


def _airfoil_index(airfoils: Sequence[tuple[float, Airfoil]], radius: np.ndarray):
    """Per station, the index of the last airfoil whose start radius is inboard of it."""
    starts = np.array([r for r, _ in airfoils])
    if radius.min() < starts[0]:
        raise ValueError(
            f"the first airfoil starts at r = {starts[0]:g} m, outboard of the first station "
            f"(r = {radius.min():g} m)"
        )
    return np.searchsorted(starts, radius, side="right") - 1
