"""A structural model: nodes, beams, clamps and loads, with its residual and tangent.

Each node carries six unknowns, [u1, u2, u3, dpsi1, dpsi2, dpsi3]: displacement and an
incremental spatial rotation that is composed onto the node's Wiener–Milenkovic parameters
(c <- dpsi (+) c, never added). Residual rows are [force; moment] per node, in the inertial
frame; the residual is internal minus external forces. Orderings and signs:
docs/conventions.md; equations: docs/theory/dynamics.md (D1)-(D2), docs/theory/beam.md.

Longer than 600 lines because the model is one concept: what it holds (nodes, beams, bodies,
joints, loads) and the residual and tangent assembled over exactly that, which every solver
calls; the sparse assembly itself is in :mod:`mbrotor.model.assembly`.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import scipy.sparse as sp

from elements.beam import Beam, BeamBatch, beam_batches
from elements.body import RigidBody, body_inertial
from elements.joints import (
    RevoluteJoint,
    RigidConnection,
    revolute_angles,
    revolute_blocks,
    rigid_connection_blocks,
)
from elements.linalg import (
    diagonal_magnitude,
    scatter_matrix,
    scatter_vector,
    transform_rotation_columns,
)
from elements.rotation import vectorized, wm_from_rotation_vector
from mbrotor.model.assembly import BlockAssembler

DOF_NAMES = ("u1", "u2", "u3", "psi1", "psi2", "psi3")


_EMPTY = np.zeros(0)
_IDENTITY = np.zeros((0, 3, 3))  # an empty column transform: the identity (beam_dynamic)
_IDENTITY.setflags(write=False)
_NO_FACTORS = (0.0, 0.0, 1.0, None)


@dataclass(frozen=True)
class State:
    """Configuration: displacements u (n, 3), WM parameters c (n, 3), joint multipliers.

    ``multipliers`` are the Lagrange multipliers of the joints (constraint forces and
    moments, physical units); ``joint_angles`` the unwrapped angles of the revolute joints
    at the last accepted configuration (the reference for counting revolutions).
    """

    u: np.ndarray
    c: np.ndarray
    multipliers: np.ndarray = field(default_factory=lambda: np.zeros(0))
    joint_angles: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @classmethod
    def reference(cls, n_nodes: int, n_multipliers: int = 0, n_angles: int = 0) -> State:
        return cls(
            np.zeros((n_nodes, 3)),
            np.zeros((n_nodes, 3)),
            np.zeros(n_multipliers),
            np.zeros(n_angles),
        )

    def incremented(self, delta: np.ndarray) -> State:
        """u + du, c composed with the exact WM form of dpsi, multipliers + dlambda."""
        delta = np.asarray(delta, float)
        n6 = 6 * self.u.shape[0]
        d = delta[:n6].reshape(-1, 6)
        dc = vectorized.wm_from_rotation_vector(np.ascontiguousarray(d[:, 3:]))
        return State(
            self.u + d[:, :3],
            vectorized.wm_compose(dc, self.c),
            self.multipliers + delta[n6:],
            self.joint_angles,
        )

    def rotation_tensors(self) -> np.ndarray:
        """Rotation tensors R (n, 3, 3) from the reference to the current orientation."""
        return vectorized.wm_rotation_tensor(self.c)


@dataclass(frozen=True)
class Drive:
    """Prescribed rotation of a node about a fixed unit ``axis`` (its position held fixed).

    ``angle``, ``rate`` and ``acceleration`` are functions of time (s) giving the rotation
    angle (rad) from the reference orientation and its first two derivatives. A hub driven at
    constant speed Omega is ``Drive(axis, lambda t: Omega * t, lambda t: Omega, lambda t: 0)``.
    """

    axis: np.ndarray
    angle: Callable[[float], float]
    rate: Callable[[float], float]
    acceleration: Callable[[float], float]

    def motion(self, time: float):
        """WM parameters, angular velocity and angular acceleration at ``time``."""
        axis = np.asarray(self.axis, float)
        theta = float(self.angle(time))
        c = wm_from_rotation_vector(theta * axis)
        return c, float(self.rate(time)) * axis, float(self.acceleration(time)) * axis


class BeamLoad(Protocol):
    """A load on a beam's elements depending on state and motion (e.g. strip aerodynamics).

    ``element_terms`` returns the element load blocks f (ne, 6 nn) [force; moment per node,
    inertial frame] and, with ``tangent``, df/dq and df/dv (ne, 6 nn, 6 nn) with respect to
    [du, dpsi] and the nodal velocities [v, omega] (else None, None).
    """

    def element_terms(self, model, state, motion, time: float, tangent: bool): ...


@dataclass(frozen=True)
class Motion:
    """Nodal velocities and accelerations, (n, 6) each: [linear; angular], spatial."""

    velocity: np.ndarray
    acceleration: np.ndarray

    @classmethod
    def rest(cls, n_nodes: int) -> Motion:
        return cls(np.zeros((n_nodes, 6)), np.zeros((n_nodes, 6)))


@dataclass(frozen=True)
class DynamicTerms:
    """Assembled residual and iteration matrix of the equations of motion at one instant.

    ``matrix`` = s K + d C T + m M T (the stiffness, damping and mass factors of
    :meth:`Model.dynamic_terms`), with K, C, M the derivatives of
    the residual with respect to [du, dpsi], the velocities and the accelerations, and T a
    per-node column transform of the velocity and acceleration terms (the integrator's).
    ``force_scale`` is the largest element-level force before assembly (for tolerances);
    ``constraint_scale`` the factor applied to the joints' constraint rows.
    """

    residual: np.ndarray
    matrix: sp.csr_matrix
    force_scale: float
    constraint_scale: float = 1.0  # factor on the joints' constraint rows (see Model)


class Model:
    """Nodes with beams, rigid bodies, clamps, driven nodes and dead or follower loads."""

    def __init__(self, positions):
        positions = np.asarray(positions, float)
        if positions.ndim != 2 or positions.shape[1] != 3 or not np.all(np.isfinite(positions)):
            raise ValueError(f"node positions must be a finite (n, 3) array, got {positions.shape}")
        self.positions = positions.copy()
        self.positions.setflags(write=False)
        self.beams: list[Beam] = []
        self.clamped: set[int] = set()
        self.drives: dict[int, Drive] = {}
        self.bodies: list[tuple[int, RigidBody]] = []
        self.joints: list[RigidConnection | RevoluteJoint] = []
        self.dead_nodal = np.zeros((self.n_nodes, 6))
        self.follower_nodal = np.zeros((self.n_nodes, 6))
        self._assembler: BlockAssembler | None = None
        self._groups: list[JointGroup] = []  # rebuilt with the assembler
        self._batches: list[BeamBatch] = []  # beams evaluated together, rebuilt likewise
        self.beam_loads: list[tuple[int, BeamLoad]] = []  # state- and motion-dependent loads
        self.load_groups: list = []  # loads evaluated for several beams at once
        self._batch_maps: list = []  # per beam batch: its DOF and slot maps, with the assembler
        self.reference_assembly = False  # True: the element-block path (for comparison)

    @property
    def n_nodes(self) -> int:
        return self.positions.shape[0]

    @property
    def n_multipliers(self) -> int:
        return sum(j.n_equations for j in self.joints)

    @property
    def n_dof(self) -> int:
        """Nodal unknowns (6 per node) followed by the joints' multipliers."""
        return 6 * self.n_nodes + self.n_multipliers

    def describe_dof(self, index: int) -> str:
        """'node N DOF u1' for a nodal unknown, 'joint K (Type) equation E' for a multiplier."""
        index = int(index)
        if index < 6 * self.n_nodes:
            node, dof = divmod(index, 6)
            return f"node {node} DOF {DOF_NAMES[dof]}"
        offset = index - 6 * self.n_nodes
        for k, joint in enumerate(self.joints):
            if offset < joint.n_equations:
                return (
                    f"joint {k} ({type(joint).__name__} between nodes {joint.node_a} and "
                    f"{joint.node_b}) equation {offset}"
                )
            offset -= joint.n_equations
        return f"unknown {index}"

    @property
    def revolute_joints(self) -> list[RevoluteJoint]:
        return [j for j in self.joints if isinstance(j, RevoluteJoint)]

    def reference_state(self) -> State:
        return State.reference(self.n_nodes, self.n_multipliers, len(self.revolute_joints))

    def add_joint(self, joint) -> None:
        """Add a :class:`RigidConnection` or :class:`RevoluteJoint` between two nodes."""
        if not isinstance(joint, (RigidConnection, RevoluteJoint)):
            raise ValueError("add_joint expects an elements.joints joint")
        if self._node(joint.node_a) == self._node(joint.node_b):
            raise ValueError(f"a joint needs two different nodes, got {joint.node_a} twice")
        self.joints.append(joint)
        self._assembler = None

    def accepted(self, state: State) -> State:
        """State with the revolute joint angles unwrapped to the current configuration."""
        angles = self.joint_angles(state)
        return State(state.u, state.c, state.multipliers, angles)

    def joint_angles(self, state: State) -> np.ndarray:
        """Unwrapped revolute-joint angles: within pi of the state's stored angles."""
        stored = (
            state.joint_angles if state.joint_angles.size else np.zeros(len(self.revolute_joints))
        )
        out = np.empty(stored.size)
        for g in self.joint_groups():
            if g.revolute:
                raw = revolute_angles(state.c[g.node_a], state.c[g.node_b], g.parameters)
                before = stored[g.angles]
                out[g.angles] = before + (raw - before + np.pi) % (2.0 * np.pi) - np.pi
        return out

    def joint_groups(self) -> list[JointGroup]:
        """The joints grouped by kind and number of equations, one :class:`JointGroup` each.

        Built with the assembler (again after a joint, beam, clamp or drive is added); the
        groups' ``dofs`` are the column maps of the joint blocks in the assembled matrix, and
        ``multipliers`` index the joints' entries of :attr:`State.multipliers`. Solvers that
        evaluate the joints themselves (the energy-decaying scheme) iterate over these.
        """
        if self._assembler is None:
            self._assembler = self.assembler
        return self._groups

    def _beam_batches(self) -> list[BeamBatch]:
        """The beams grouped for one kernel call per batch (built with the assembler)."""
        if self._assembler is None:
            self._assembler = self.assembler
        return self._batches

    def _build_joint_groups(self) -> list[JointGroup]:
        offsets = np.cumsum([0] + [j.n_equations for j in self.joints])
        angle_index = {id(j): i for i, j in enumerate(self.revolute_joints)}
        members: dict[tuple, list[int]] = {}
        for k, joint in enumerate(self.joints):
            members.setdefault((type(joint), joint.n_equations), []).append(k)
        groups = []
        for (kind, m), index in members.items():
            joints = [self.joints[k] for k in index]
            a = np.array([j.node_a for j in joints])
            b = np.array([j.node_b for j in joints])
            lam = offsets[index][:, None] + np.arange(m)
            n6 = 6 * self.n_nodes
            dofs = np.concatenate(
                [6 * a[:, None] + np.arange(6), 6 * b[:, None] + np.arange(6), n6 + lam], axis=1
            )
            revolute = kind is RevoluteJoint
            groups.append(
                JointGroup(
                    joints,
                    a,
                    b,
                    lam,
                    dofs,
                    revolute,
                    np.array([j.parameters() for j in joints]) if revolute else None,
                    np.array([angle_index[id(j)] for j in joints]) if revolute else None,
                    revolute and any(j.damper is not None for j in joints),
                    self.positions[a],
                    self.positions[b],
                    np.tile(np.eye(3), (a.size, 1, 1)),
                )
            )
        return groups

    def _joint_terms(
        self,
        state: State,
        omega,
        time,
        damping_factor,
        transform,
        stiffness_factor=1.0,
        tangent=True,
    ):
        """Residual and matrix blocks of every joint group (constraints, springs, dampers).

        Constraint rows (after the first 12) are returned unscaled; ``tangent=False``
        leaves the matrix blocks empty ((nj, 0, 0)).
        """
        u, c = state.u, state.c
        angles = self.joint_angles(state) if self.revolute_joints else _EMPTY
        res_blocks, mat_blocks = [], []
        for g in self.joint_groups():
            a, b = g.node_a, g.node_b
            args = (g.x0_a, g.x0_b, u[a], u[b], c[a], c[b], state.multipliers[g.multipliers])
            if g.revolute:
                if transform is None:
                    t_a = t_b = g.identity
                else:
                    t_a, t_b = transform[a], transform[b]
                laws = np.array([(*j.time_laws(time), 0.0) for j in g.joints])
                parameters = g.parameters
                if g.has_dampers:  # nonlinear dampers: slope and bias at the current rates
                    parameters = parameters.copy()
                    for k, j in enumerate(g.joints):
                        slope, laws[k, 2] = j.damper_terms(c[a[k]], omega[a[k]], omega[b[k]])
                        parameters[k, 10] += slope
                factors = (float(stiffness_factor), float(damping_factor))
                spring = (omega[a], omega[b], t_a, t_b, parameters, angles[g.angles], laws)
                res, mat = revolute_blocks(*args, *spring, factors, tangent)
            else:
                res, mat = rigid_connection_blocks(*args, float(stiffness_factor), tangent)
            res_blocks.append(res)
            mat_blocks.append(mat)
        return res_blocks, mat_blocks

    def _node(self, node: int) -> int:
        if not 0 <= int(node) < self.n_nodes:
            raise ValueError(f"node {node} does not exist (model has {self.n_nodes} nodes)")
        return int(node)

    def add_beam(
        self, connectivity, frames, sections, order: int, elastic_points=None, damping=0.0
    ) -> Beam:
        """Beam elements over existing nodes; ``frames`` (n_nodes, 3, 3) section frames;
        ``damping`` the strain-rate damping coefficient mu (s) of :class:`Beam`."""
        beam = Beam(self.positions, frames, connectivity, sections, order, elastic_points, damping)
        self.beams.append(beam)
        self._assembler = None
        return beam

    def clamp(self, node: int) -> None:
        """Fix all six unknowns of a node."""
        self.clamped.add(self._node(node))
        self._assembler = None

    def drive(self, node: int, drive: Drive) -> None:
        """Prescribe a node's rotation about a fixed axis (all six unknowns leave the solve)."""
        axis = np.asarray(drive.axis, float)
        if axis.shape != (3,) or not np.isclose(np.linalg.norm(axis), 1.0):
            raise ValueError(f"drive axis must be a unit 3-vector, got {drive.axis!r}")
        self.drives[self._node(node)] = drive
        self._assembler = None

    @contextlib.contextmanager
    def without_structural_damping(self):
        """Within the block every beam's damping is zero; yields whether any was nonzero."""
        saved = [beam.damping for beam in self.beams]
        try:
            for beam in self.beams:
                beam.damping = 0.0
            yield any(saved)
        finally:
            for beam, value in zip(self.beams, saved, strict=True):
                beam.damping = value

    def add_load_group(self, group) -> None:
        """A load on several beams evaluated together (e.g.
        :class:`mbrotor.aeroelastic.strip.StripAeroGroup`): ``group.beams`` names them and
        ``group.beam_terms(model, state, motion, time, tangent)`` returns, per beam, what a
        :class:`BeamLoad`'s ``element_terms`` returns."""
        beams = tuple(int(b) for b in getattr(group, "beams", ()))
        if not beams or not callable(getattr(group, "beam_terms", None)):
            raise ValueError("a load group needs beams and beam_terms(model, state, motion, ...)")
        for b in beams:
            if not 0 <= b < len(self.beams):
                raise ValueError(f"beam {b} does not exist (model has {len(self.beams)})")
        self.load_groups.append(group)

    @property
    def has_beam_loads(self) -> bool:
        return bool(self.beam_loads or self.load_groups)

    @contextlib.contextmanager
    def without_beam_loads(self):
        """Within the block the model carries no beam loads or load groups."""
        saved = self.beam_loads, self.load_groups
        self.beam_loads, self.load_groups = [], []
        try:
            yield
        finally:
            self.beam_loads, self.load_groups = saved

    def add_beam_load(self, beam_index: int, load: BeamLoad) -> None:
        """A load on a beam's elements that depends on the state and the motion (aerodynamics);
        it enters the residual and, with its Jacobians, the iteration matrix."""
        if not 0 <= int(beam_index) < len(self.beams):
            raise ValueError(f"beam {beam_index} does not exist (model has {len(self.beams)})")
        if not callable(getattr(load, "element_terms", None)):
            raise ValueError("a beam load needs an element_terms(model, state, motion, time, ...)")
        if getattr(load, "beam", beam_index) != beam_index:
            raise ValueError(f"this load belongs to beam {load.beam}, not beam {beam_index}")
        self.beam_loads.append((int(beam_index), load))

    def add_rigid_body(self, node: int, body: RigidBody) -> None:
        """Attach a rigid body (or point mass) to a node."""
        if not isinstance(body, RigidBody):
            raise ValueError("add_rigid_body expects an elements.body.RigidBody")
        self.bodies.append((self._node(node), body))

    def prescribed(self, time: float, state: State, motion: Motion | None = None):
        """State (and motion) with every driven node set to its prescribed value at ``time``."""
        u, c = state.u.copy(), state.c.copy()
        vel = None if motion is None else motion.velocity.copy()
        acc = None if motion is None else motion.acceleration.copy()
        for node, drive in self.drives.items():
            c_node, w_node, a_node = drive.motion(time)
            u[node] = 0.0
            c[node] = c_node
            if motion is not None:
                vel[node] = np.concatenate([np.zeros(3), w_node])
                acc[node] = np.concatenate([np.zeros(3), a_node])
        new_state = State(u, c, state.multipliers, state.joint_angles)
        return new_state if motion is None else (new_state, Motion(vel, acc))

    def add_nodal_load(self, node, force=(0.0, 0.0, 0.0), moment=(0.0, 0.0, 0.0), follower=False):
        """Point force and moment at a node (at load factor 1).

        Dead loads keep their inertial direction; follower loads are given in the reference
        configuration and turn with the node: F = R(c) F0.
        """
        load = np.concatenate([np.asarray(force, float), np.asarray(moment, float)])
        if load.shape != (6,) or not np.all(np.isfinite(load)):
            raise ValueError("nodal force and moment must be finite 3-vectors")
        target = self.follower_nodal if follower else self.dead_nodal
        target[self._node(node)] += load

    @property
    def round_off_force(self) -> float:
        """Residual level that round-off alone produces: 100 eps max|C*| over all sections.

        Strains come from differences of O(1) quantities (x' - R t0), so a residual below
        this is numerically zero however small the applied loads.
        """
        scale = max((float(np.max(np.abs(b.elastic.stiffness))) for b in self.beams), default=0.0)
        return 100.0 * np.finfo(float).eps * scale

    @property
    def assembler(self) -> BlockAssembler:
        if self._assembler is None:
            held = sorted(self.clamped | set(self.drives))
            fixed = np.array([6 * n + i for n in held for i in range(6)], dtype=np.int64)
            maps = [b.dof_map() for b in self.beams]
            maps.append(6 * np.arange(self.n_nodes)[:, None] + np.arange(6))
            self._groups = self._build_joint_groups()
            self._batches = beam_batches(self.beams)
            maps += [g.dofs for g in self._groups]
            asm = BlockAssembler(self.n_dof, maps, fixed)
            self._batch_maps = [
                (
                    np.concatenate([maps[b] for b in batch.beams]),
                    np.concatenate([asm.slots(b) for b in batch.beams]),
                )
                for batch in self._batches
            ]
            self._assembler = asm
        return self._assembler

    def external_force(self, state: State, load_factor: float = 1.0) -> np.ndarray:
        """Nodal loads plus distributed-load equivalents (fixed DOFs kept; zero on multipliers)."""
        f = np.zeros(self.n_dof)
        f[: 6 * self.n_nodes] = load_factor * self._nodal_loads(state)[0].ravel()
        for beam in self.beams:
            load, _ = beam.distributed_forces(state.c, load_factor)
            f += np.bincount(beam.dof_map().ravel(), weights=load.ravel(), minlength=self.n_dof)
        return f

    def _nodal_loads(self, state: State):
        if not self.follower_nodal.any():
            return self.dead_nodal.copy(), np.zeros((self.n_nodes, 6, 6))
        rot = state.rotation_tensors()
        fol = np.concatenate(
            [
                np.einsum("nij,nj->ni", rot, self.follower_nodal[:, :3]),
                np.einsum("nij,nj->ni", rot, self.follower_nodal[:, 3:]),
            ],
            axis=1,
        )
        tangent = np.zeros((self.n_nodes, 6, 6))
        # d(R F0)/d(dpsi) = -(R F0)~
        tangent[:, 0:3, 3:6] = -_skew_many(fol[:, :3])
        tangent[:, 3:6, 3:6] = -_skew_many(fol[:, 3:])
        return self.dead_nodal + fol, tangent

    def residual(self, state: State, load_factor: float = 1.0) -> np.ndarray:
        """Internal minus external forces; entries of clamped DOFs are zero."""
        return self.residual_and_tangent(state, load_factor, tangent=False)[0]

    def residual_and_tangent(
        self, state: State, load_factor: float = 1.0, tangent: bool = True
    ) -> tuple[np.ndarray, sp.csr_matrix | None]:
        """Residual and its derivative with respect to [du, dpsi] at every node."""
        res_blocks, tan_blocks = [], []
        for beam in self.beams:
            r, k = beam.elastic_forces(state.u, state.c)
            load, dload = beam.distributed_forces(state.c, load_factor)
            res_blocks.append(r - load)
            tan_blocks.append(k - dload)
        nodal, dnodal = self._nodal_loads(state)
        res_blocks.append(-load_factor * nodal)
        tan_blocks.append(-load_factor * dnodal)
        zeros = np.zeros((self.n_nodes, 3))
        res_j, mat_j, _ = self._joint_blocks(state, zeros, 0.0, 0.0, None, tan_blocks)
        asm = self.assembler
        res = asm.vector(res_blocks + res_j)
        return res, (asm.matrix(tan_blocks + mat_j) if tangent else None)

    def _joint_blocks(
        self,
        state,
        omega,
        time,
        damping_factor,
        transform,
        scale_from,
        stiffness_factor=1.0,
        constraint_scale=1.0,
        tangent=True,
    ):
        """The joints' residual and matrix blocks, constraint rows scaled, and the scale.

        The scale is the mean magnitude of the structural diagonal of the blocks
        ``scale_from`` (``constraint_scale`` when None), docs/theory/dynamics.md (D2).
        Scaling the rows of Phi = 0 changes nothing in the solution and keeps the iteration
        matrix well conditioned (the idea of Bottasso, Dopico & Trainelli 2008).
        """
        if not self.joints:
            return [], [], constraint_scale
        scale = constraint_scale
        if scale_from is not None:
            diag = [np.abs(np.diagonal(b, axis1=-2, axis2=-1)).ravel() for b in scale_from]
            diag = np.concatenate([d for d in diag if d.size] or [np.ones(1)])
            scale = float(np.mean(diag[diag > 0])) if np.any(diag > 0) else 1.0
        res_j, mat_j = self._joint_terms(
            state, omega, time, damping_factor, transform, stiffness_factor, tangent
        )
        for res, mat in zip(res_j, mat_j, strict=True):
            res[:, 12:] *= scale
            mat[:, 12:] *= scale
        return res_j, mat_j, scale

    def dynamic_terms(
        self,
        state: State,
        motion: Motion,
        damping_factor: float = 0.0,
        mass_factor: float = 0.0,
        stiffness_factor: float = 1.0,
        column_transform: np.ndarray | None = None,
        time: float = 0.0,
    ) -> DynamicTerms:
        """Inertial plus internal minus external forces, and the iteration matrix (D1).

        ``column_transform`` (n, 3, 3) multiplies the rotation columns of C and M per node
        (identity when None). ``time`` is passed to the joints' prescribed rest angles.
        """
        factors = (damping_factor, mass_factor, stiffness_factor, column_transform)
        return self._dynamic(state, motion, time, factors, None)

    def dynamic_residual(
        self, state: State, motion: Motion, time: float = 0.0, constraint_scale: float = 1.0
    ) -> tuple[np.ndarray, float]:
        """Residual and force scale of :meth:`dynamic_terms`, without the matrix (cheaper).

        The joints' constraint rows are multiplied by ``constraint_scale`` (dynamic_terms
        derives it from its matrix; pass that DynamicTerms.constraint_scale to match).
        """
        terms = self._dynamic(state, motion, time, None, constraint_scale)
        return terms.residual, terms.force_scale

    def _dynamic(self, state, motion, time, factors, constraint_scale) -> DynamicTerms:
        """:meth:`dynamic_terms` (``factors`` = (d, m, s, T)) or, with factors None, its
        residual alone, the constraint rows scaled by ``constraint_scale``.

        One fused kernel call per beam batch (:func:`elements.beam.beam_dynamic`) gives the
        combined element blocks, scattered straight into the residual and the CSR data
        through the slot maps built with the assembler; ``reference_assembly`` selects the
        element-block path it replaced (:meth:`_dynamic_reference`), kept to compare them.
        """
        if self.reference_assembly:
            return self._dynamic_reference(state, motion, time, factors, constraint_scale)
        tangent = factors is not None
        damping_factor, mass_factor, stiffness_factor, column_transform = factors or _NO_FACTORS
        asm = self.assembler
        u, c = np.ascontiguousarray(state.u, float), np.ascontiguousarray(state.c, float)
        velocity = np.ascontiguousarray(motion.velocity, float)
        acceleration = np.ascontiguousarray(motion.acceleration, float)
        transform = _IDENTITY if column_transform is None else column_transform
        transform = np.ascontiguousarray(transform, float)
        kernel_factors = (float(stiffness_factor), float(damping_factor), float(mass_factor))
        extras = self._beam_extras(state, motion, time, tangent)
        residual = np.zeros(self.n_dof)
        data = np.zeros(asm.n_entries) if tangent else None
        scale, diagonal = 0.0, np.zeros(2)
        for batch, (dofs, slots) in zip(self._beam_batches(), self._batch_maps, strict=True):
            r, k, peak_elastic, peak_inertial = batch.dynamic_forces(
                u, c, velocity, acceleration, kernel_factors, transform, tangent
            )
            scale = max(scale, peak_elastic, peak_inertial)
            if any(extras[b] or self.beams[b].damping or self.beams[b].loaded for b in batch.beams):
                extra = self._beam_extra_terms(batch, extras, state, motion, r, k, factors)
                scale = max(scale, extra)
            scatter_vector(residual, dofs, r)
            if tangent:
                scatter_matrix(data, slots, k)
                diagonal += diagonal_magnitude(k)
        n6 = 6 * self.n_nodes
        nodal, node_res, node_mat, peak = self._node_terms(state, motion, factors)
        scale = max(scale, peak)
        if node_res is not None:
            residual[:n6] += node_res.ravel()
        else:
            residual[:n6] -= nodal.ravel()
        if tangent and node_mat is not None:
            scatter_matrix(data, asm.slots(len(self.beams)), node_mat)
            diagonal += diagonal_magnitude(node_mat)
        if self.joints and tangent:
            constraint_scale = diagonal[0] / diagonal[1] if diagonal[1] else 1.0
        res_j, mat_j, constraint_scale = self._joint_blocks(
            state,
            np.ascontiguousarray(velocity[:, 3:]),
            time,
            damping_factor,
            column_transform,
            None,
            stiffness_factor,
            constraint_scale,
            tangent,
        )
        first = len(self.beams) + 1
        for family, (res, mat) in enumerate(zip(res_j, mat_j, strict=True), start=first):
            scatter_vector(residual, asm.dof_maps[family], res)
            if tangent:
                scatter_matrix(data, asm.slots(family), mat)
        scale = max(scale, float(np.max(np.abs(nodal), initial=0.0)))
        residual[asm.fixed] = 0.0
        matrix = asm.csr(data) if tangent else None
        return DynamicTerms(residual, matrix, scale, constraint_scale)

    def _beam_extras(self, state, motion, time, tangent):
        """Per beam, the (f, df/dq, df/dv) of its beam loads and load groups."""
        extras = {b: [] for b in range(len(self.beams))}
        for b, extra in self.beam_loads:
            extras[b].append(extra.element_terms(self, state, motion, time, tangent))
        for group in self.load_groups:
            terms = group.beam_terms(self, state, motion, time, tangent)
            for b, blocks in zip(group.beams, terms, strict=True):
                extras[b].append(blocks)
        return extras

    def _beam_extra_terms(self, batch, extras, state, motion, r, k, factors) -> float:
        """In place on a batch's blocks r, k: structural damping, distributed loads and beam
        loads (residual -f, matrix -(s df/dq + d df/dv T)); returns the largest |f|."""
        tangent = factors is not None
        damping_factor, _, stiffness_factor, column_transform = factors or _NO_FACTORS
        dq = np.zeros_like(k) if tangent else None
        dv = np.zeros_like(k) if tangent else None
        omega = np.ascontiguousarray(motion.velocity[:, 3:])
        scale = 0.0
        for index, part in zip(batch.beams, batch.parts, strict=True):
            beam = self.beams[index]
            if beam.damping:  # structural damping: a velocity-dependent internal force
                rd, dd = beam.damping_forces(state.u, state.c, motion.velocity[:, :3], omega)
                r[part] += rd
                if tangent:
                    dv[part] += dd
            if beam.loaded:
                load, dload = beam.distributed_forces(state.c)
                r[part] -= load
                if tangent:
                    dq[part] -= dload
            for f, df_dq, df_dv in extras[index]:
                scale = max(scale, float(np.max(np.abs(f), initial=0.0)))
                r[part] -= f
                if tangent:
                    dq[part] -= df_dq
                    dv[part] -= df_dv
        if tangent:
            dv *= damping_factor
            if column_transform is not None:
                transform = np.ascontiguousarray(column_transform[batch.connectivity])
                transform_rotation_columns(dv, transform)
            dq *= stiffness_factor
            k += dq
            k += dv
        return scale

    def _node_terms(self, state, motion, factors):
        """Nodal loads (n, 6); where follower loads or rigid bodies make them more than minus
        the dead loads, the node family's residual and matrix blocks (else None, None); the
        largest |entry| of the bodies' inertial forces."""
        tangent = factors is not None
        damping_factor, mass_factor, stiffness_factor, column_transform = factors or _NO_FACTORS
        if not (self.bodies or self.follower_nodal.any()):
            return self.dead_nodal, None, None, 0.0
        nodal, dnodal = self._nodal_loads(state)
        node_res = -nodal
        node_mat = -stiffness_factor * dnodal
        peak = 0.0
        if self.bodies:
            omega = np.ascontiguousarray(motion.velocity[:, 3:])
            acc = np.ascontiguousarray(motion.acceleration[:, :3])
            alpha = np.ascontiguousarray(motion.acceleration[:, 3:])
            nodes = np.array([n for n, _ in self.bodies])
            m0 = np.stack([b.mass_matrix for _, b in self.bodies])
            rb, mb, gb, kb = body_inertial(
                np.ascontiguousarray(state.c[nodes]), omega[nodes], acc[nodes], alpha[nodes], m0
            )
            peak = float(np.max(np.abs(rb)))
            np.add.at(node_res, nodes, rb)
            if tangent:
                dyn = damping_factor * gb + mass_factor * mb
                if column_transform is not None:
                    transform_rotation_columns(dyn, column_transform[nodes][:, None].copy())
                np.add.at(node_mat, nodes, stiffness_factor * kb + dyn)
        return nodal, node_res, node_mat, peak

    def _dynamic_reference(self, state, motion, time, factors, constraint_scale) -> DynamicTerms:
        """:meth:`_dynamic` assembled from the separate element blocks (the path the fused
        kernel replaced; issue 19), for comparison."""
        tangent = factors is not None
        damping_factor, mass_factor, stiffness_factor, column_transform = factors or _NO_FACTORS
        omega = np.ascontiguousarray(motion.velocity[:, 3:])
        acc = np.ascontiguousarray(motion.acceleration[:, :3])
        alpha = np.ascontiguousarray(motion.acceleration[:, 3:])
        scale = 0.0
        extras = {b: [] for b in range(len(self.beams))}
        for b, extra in self.beam_loads:
            extras[b].append(extra.element_terms(self, state, motion, time, tangent))
        for group in self.load_groups:
            terms = group.beam_terms(self, state, motion, time, tangent)
            for b, blocks in zip(group.beams, terms, strict=True):
                extras[b].append(blocks)
        res_beam, mat_beam = [None] * len(self.beams), [None] * len(self.beams)
        for batch in self._beam_batches():
            r, k = batch.elastic_forces(state.u, state.c, tangent)
            ri, mass, gyro, kin = batch.inertial_forces(state.c, omega, acc, alpha, tangent)
            scale = max(scale, float(np.max(np.abs(r))), float(np.max(np.abs(ri))))
            r += ri
            for index, part in zip(batch.beams, batch.parts, strict=True):
                beam = self.beams[index]
                if beam.damping:  # structural damping: a velocity-dependent internal force
                    rd, dd = beam.damping_forces(state.u, state.c, motion.velocity[:, :3], omega)
                    r[part] += rd
                    if tangent:
                        gyro[part] += dd
                if beam.loaded:
                    load, dload = beam.distributed_forces(state.c)
                    r[part] -= load
                    if tangent:
                        k[part] -= dload
                for f, df_dq, df_dv in extras[index]:  # residual -f, matrix -(s df/dq + d df/dv T)
                    scale = max(scale, float(np.max(np.abs(f), initial=0.0)))
                    r[part] -= f
                    if tangent:
                        k[part] -= df_dq
                        gyro[part] -= df_dv
            if tangent:
                dyn = damping_factor * gyro + mass_factor * mass
                if column_transform is not None:
                    transform = np.ascontiguousarray(column_transform[batch.connectivity])
                    transform_rotation_columns(dyn, transform)
                k += kin
                k *= stiffness_factor
                k += dyn
            for index, part in zip(batch.beams, batch.parts, strict=True):
                res_beam[index], mat_beam[index] = r[part], k[part]
        res_blocks = res_beam
        mat_blocks = mat_beam if tangent else []
        nodal, dnodal = self._nodal_loads(state)
        node_res = -nodal
        node_mat = -stiffness_factor * dnodal
        if self.bodies:
            nodes = np.array([n for n, _ in self.bodies])
            m0 = np.stack([b.mass_matrix for _, b in self.bodies])
            rb, mb, gb, kb = body_inertial(
                np.ascontiguousarray(state.c[nodes]), omega[nodes], acc[nodes], alpha[nodes], m0
            )
            scale = max(scale, float(np.max(np.abs(rb))))
            np.add.at(node_res, nodes, rb)
            dyn = damping_factor * gb + mass_factor * mb
            if column_transform is not None:
                transform_rotation_columns(dyn, column_transform[nodes][:, None].copy())
            np.add.at(node_mat, nodes, stiffness_factor * kb + dyn)
        res_blocks.append(node_res)
        mat_blocks.append(node_mat)
        joints = self._joint_blocks(
            state,
            omega,
            time,
            damping_factor,
            column_transform,
            list(mat_blocks) if tangent else None,
            stiffness_factor,
            constraint_scale,
            tangent,
        )
        asm = self.assembler
        scale = max(scale, float(np.max(np.abs(nodal), initial=0.0)))
        residual = asm.vector(res_blocks + joints[0])
        if not tangent:
            return DynamicTerms(residual, None, scale, joints[2])
        return DynamicTerms(residual, asm.matrix(mat_blocks + joints[1]), scale, joints[2])

    def kinetic_energy(self, state: State, motion: Motion) -> float:
        """1/2 v^T M v with the consistent mass of beams and bodies (driven nodes included)."""
        zeros = np.zeros((self.n_nodes, 3))
        total = 0.0
        for beam in self.beams:
            _, mass, _, _ = beam.inertial_forces(state.c, zeros, zeros, zeros)
            v = motion.velocity[beam.connectivity].reshape(beam.n_elements, -1)
            total += 0.5 * float(np.einsum("ei,eij,ej->", v, mass, v))
        for node, body in self.bodies:
            r = vectorized.wm_rotation_tensor(state.c[node])
            rr = np.kron(np.eye(2), r)
            v = motion.velocity[node]
            total += 0.5 * float(v @ rr @ body.mass_matrix @ rr.T @ v)
        return total

    def strain_energy(self, state: State) -> float:
        """1/2 integral of strain . stress resultants over every beam (elastic Gauss points)."""
        total = 0.0
        for beam in self.beams:
            _, strain, force = beam.sectional(state.u, state.c)
            total += 0.5 * float(np.sum(beam.elastic.weight * np.sum(strain * force, axis=-1)))
        return total


def _skew_many(a: np.ndarray) -> np.ndarray:
    out = np.zeros(a.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -a[..., 2], a[..., 1]
    out[..., 1, 0], out[..., 1, 2] = a[..., 2], -a[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -a[..., 1], a[..., 0]
    return out


@dataclass(frozen=True)
class JointGroup:
    """Joints of one kind and number of equations m, evaluated as one batch.

    From :meth:`Model.joint_groups`. The ``dofs`` of joint i are the 6 unknowns of node A,
    the 6 of node B, then its m multipliers (global indices, multipliers after the 6n nodal
    unknowns): the row and column order of its residual and matrix blocks.
    """

    joints: list
    node_a: np.ndarray  # (nj,)
    node_b: np.ndarray  # (nj,)
    multipliers: np.ndarray  # (nj, m) indices into State.multipliers
    dofs: np.ndarray  # (nj, 12 + m) global DOF map of the blocks
    revolute: bool
    parameters: np.ndarray | None  # (nj, 11) RevoluteJoint.parameters()
    angles: np.ndarray | None  # (nj,) indices into Model.joint_angles
    has_dampers: bool = False  # a revolute joint of the group has a nonlinear damper
    x0_a: np.ndarray | None = None  # (nj, 3) reference positions of the nodes A
    x0_b: np.ndarray | None = None  # (nj, 3) and B
    identity: np.ndarray | None = None  # (nj, 3, 3) identity column transforms
