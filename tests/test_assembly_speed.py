"""The fused residual and iteration matrix (issue 19) equal the element-block path.

Model._dynamic evaluates every beam batch with one kernel (elements.beam.beam_dynamic) and
scatters straight into the residual and the CSR data; Model._dynamic_reference assembles the
separate blocks of beam_elastic, beam_inertial (with elements.inertia.rigid_inertial_into),
the joints and the nodes as before. The same algorithm in another order of operations: the
two agree to round-off (1e-12 of the largest entry), on a rotor model with every kind of term
(joints with springs, structural damping, distributed, follower and state-dependent beam
loads, a rigid body) at deformed, moving states.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from aero.airfoil import LinearAirfoil
from aero.inflow import UniformMomentum
from aero.sections import AirData
from elements.beam import _inertial_load
from elements.body import RigidBody
from elements.inertia import rigid_inertial
from elements.rotation import vectorized
from mbrotor.aeroelastic.controls import Controls
from mbrotor.model.assembly import BlockAssembler
from mbrotor.model.section_table import SectionTable
from mbrotor.model.system import Model, Motion, State
from mbrotor.rotor.builder import build_rotor
from mbrotor.rotor.description import (
    BladeAero,
    ElasticBlade,
    FlightCondition,
    PrescribedSpeed,
    RotorDesign,
)
from mbrotor.rotor.hubs import HingelessHub

SECTION = {  # with the centre of mass off the reference line (every inertial coupling)
    "EA": 6e6,
    "GA2": 2e6,
    "GA3": 2.5e6,
    "GJ": 90.0,
    "EI2": 150.0,
    "EI3": 3000.0,
    "m": 0.45,
    "i22": 2e-5,
    "i33": 5e-4,
    "x2_cm": 0.004,
    "x3_cm": -0.001,
}


class RandomBeamLoad:
    """A state-dependent beam load with fixed random blocks (f, df/dq, df/dv)."""

    def __init__(self, beam, shape, rng):
        ne, nd = shape
        self.beam = beam
        self.blocks = (
            rng.standard_normal((ne, nd)),
            rng.standard_normal((ne, nd, nd)),
            rng.standard_normal((ne, nd, nd)),
        )

    def element_terms(self, model, state, motion, time, tangent):
        f, dq, dv = self.blocks
        return (f, dq, dv) if tangent else (f, None, None)


def rotor_model(extras: bool) -> Model:
    """A three-bladed hingeless rotor (pitch bearings with springs) from the rotor builder;
    with ``extras``, damping, loads and a body besides."""
    design = RotorDesign(
        n_blades=3,
        radius=2.0,
        hub=HingelessHub(0.075, 500.0, 0.1, np.radians(2.5)),
        blade=ElasticBlade(SectionTable.from_constant_values(SECTION), 3, 3),
        aero=BladeAero(0.44, 0.121, ((0.44, LinearAirfoil()),), 2),
        shaft=PrescribedSpeed(109.0),
    )
    flight = FlightCondition(0.0, AirData(1.2, 340.0))
    model = build_rotor(design, flight, UniformMomentum(), Controls(np.radians(4.0))).model
    model.beam_loads, model.load_groups = [], []
    if extras:
        rng = np.random.default_rng(7)
        model.beams[0].damping = 2e-3
        model.beams[1].add_distributed_load((0.0, 3.0, -20.0), (0.5, 0.0, 0.0), follower=True)
        model.beams[2].add_distributed_load((1.0, 0.0, -9.0))
        tip = int(model.beams[1].connectivity[-1, -1])
        model.add_nodal_load(tip, (1.0, -2.0, 30.0), (0.1, 0.2, 0.3), follower=True)
        mass = np.diag([0.3, 0.3, 0.3, 1e-3, 2e-3, 3e-3])
        model.add_rigid_body(int(model.beams[2].connectivity[-1, -1]), RigidBody(mass))
        beam = model.beams[2]
        model.add_beam_load(2, RandomBeamLoad(2, (beam.n_elements, 6 * (beam.order + 1)), rng))
    return model


def moving_state(model: Model, rng) -> tuple[State, Motion, np.ndarray]:
    n = model.n_nodes
    base = model.reference_state()
    u = 0.01 * rng.standard_normal((n, 3))
    c = vectorized.wm_from_rotation_vector(0.2 * rng.standard_normal((n, 3)))
    lam = 50.0 * rng.standard_normal(model.n_multipliers)
    state = State(u, c, lam, base.joint_angles)
    motion = Motion(30.0 * rng.standard_normal((n, 6)), 3e3 * rng.standard_normal((n, 6)))
    drot = np.ascontiguousarray(0.05 * rng.standard_normal((n, 3)))
    return state, motion, vectorized.rotation_vector_tangent_inverse(drot)


def both_paths(model, evaluate, *args):
    """evaluate(*args) on the element-block path, then on the fused one."""
    model.reference_assembly = True
    try:
        reference = evaluate(*args)
    finally:
        model.reference_assembly = False
    return reference, evaluate(*args)


def relative(a, b):
    a, b = (x.toarray() if sp.issparse(x) else np.asarray(x) for x in (a, b))
    return float(np.max(np.abs(a - b)) / np.max(np.abs(a)))


@pytest.mark.parametrize("extras", [False, True])
def test_fused_terms_equal_the_element_block_path(extras):
    model = rotor_model(extras)
    rng = np.random.default_rng(11)
    for transform_given in (True, False):
        state, motion, transform = moving_state(model, rng)
        transform = transform if transform_given else None
        args = (state, motion, 91.0, 8.3e3, 0.7, transform, 0.01)
        ref, new = both_paths(model, model.dynamic_terms, *args)
        assert relative(ref.residual, new.residual) < 1e-12
        assert relative(ref.matrix, new.matrix) < 1e-12
        assert new.force_scale == pytest.approx(ref.force_scale, rel=1e-12)
        assert new.constraint_scale == pytest.approx(ref.constraint_scale, rel=1e-12)
        assert np.array_equal(ref.matrix.indptr, new.matrix.indptr)
        assert np.array_equal(ref.matrix.indices, new.matrix.indices)


@pytest.mark.parametrize("extras", [False, True])
def test_fused_residual_equals_the_element_block_path(extras):
    model = rotor_model(extras)
    rng = np.random.default_rng(12)
    for _ in range(2):
        state, motion, _ = moving_state(model, rng)
        ref, new = both_paths(model, model.dynamic_residual, state, motion, 0.02, 3.7)
        assert relative(ref[0], new[0]) < 1e-12
        assert new[1] == pytest.approx(ref[1], rel=1e-12)
        terms = model.dynamic_terms(state, motion, 91.0, 8.3e3, 1.0, None, 0.02)
        alone = model.dynamic_residual(state, motion, 0.02, terms.constraint_scale)[0]
        assert relative(terms.residual, alone) < 1e-12  # the residual of the full evaluation


def test_inertial_tangent_equals_rigid_inertial():
    """The scalar load, gyroscopic and orientation-stiffness loops of the fused kernel against
    elements.inertia (D3 differentiated) for random sections and motions."""
    rng = np.random.default_rng(5)
    for _ in range(20):
        q = np.linalg.qr(rng.standard_normal((3, 3)))[0]
        eta = rng.standard_normal(3)
        rho = rng.standard_normal((3, 3))
        rho = rho @ rho.T
        m = 1.7
        skew = np.array([[0.0, -eta[2], eta[1]], [eta[2], 0.0, -eta[0]], [-eta[1], eta[0], 0.0]])
        mass = np.block([[m * np.eye(3), -m * skew], [m * skew, rho]])
        big_q = np.kron(np.eye(2), q)
        ms = np.ascontiguousarray(big_q @ mass @ big_q.T)
        point = rng.standard_normal((3, 3))
        force, moment, gyro, stiff = rigid_inertial(ms, point[0], point[1], point[2])
        load, g, k = np.empty(6), np.empty((6, 6)), np.empty((6, 3))
        _inertial_load(ms, point, load, g, k, np.empty((8, 3, 3)))
        assert np.allclose(load, np.concatenate([force, moment]), rtol=0.0, atol=1e-13 * 50)
        assert np.max(np.abs(g - gyro)) < 1e-13 * np.max(np.abs(gyro))
        assert np.max(np.abs(k - stiff)) < 1e-13 * np.max(np.abs(stiff))


def test_scatter_assembly_and_band_factors_against_dense():
    """BlockAssembler.vector/matrix (slot-map scatter) against dense sums, and its LU (band
    form for the chain alone, SuperLU with the long-range pair) against a dense solve."""
    rng = np.random.default_rng(9)
    n = 40
    chain = np.stack([np.arange(0, n - 5, 3) + k for k in range(6)], axis=1)  # overlapping
    for families in ([chain], [chain, np.array([[0, n - 1], [5, 17]])]):
        fixed = np.array([2, 3])
        asm = BlockAssembler(n, families, fixed)
        blocks = [
            rng.standard_normal((m.shape[0], m.shape[1], m.shape[1])) + 8.0 * np.eye(m.shape[1])
            for m in families
        ]
        vectors = [rng.standard_normal(m.shape) for m in families]
        dense, rhs = np.zeros((n, n)), np.zeros(n)
        for m, b, v in zip(families, blocks, vectors, strict=True):
            for e in range(m.shape[0]):
                dense[np.ix_(m[e], m[e])] += b[e]
                rhs[m[e]] += v[e]
        dense[fixed, :] = 0.0
        dense[:, fixed] = 0.0
        dense[fixed, fixed] = 1.0
        rhs[fixed] = 0.0
        dense[n - 1, n - 1] += 0.0 if len(families) > 1 else 1.0  # the chain leaves it empty
        assert np.allclose(asm.vector(vectors), rhs, rtol=0.0, atol=1e-13)
        matrix = asm.matrix(blocks)
        if len(families) == 1:
            matrix = matrix + sp.csr_matrix(([1.0], ([n - 1], [n - 1])), shape=(n, n))
            matrix = asm.csr(np.asarray(matrix[asm._rows, asm._cols]).ravel())
        assert np.allclose(matrix.toarray(), dense, rtol=0.0, atol=1e-13)
        b = rng.standard_normal(n)
        assert np.allclose(asm.factorize(matrix).solve(b), np.linalg.solve(dense, b), atol=1e-12)


def test_trajectory_of_the_fused_path_equals_the_reference():
    """A few generalized-alpha steps of the spinning rotor give the same states either way."""
    from mbrotor.solvers.integrate import (
        DynamicOptions,
        GeneralizedAlpha,
        initial_conditions,
        integrate,
    )

    model = rotor_model(extras=False)
    spin = np.array([0.0, 0.0, 109.0])
    velocity = np.zeros((model.n_nodes, 6))
    velocity[:, :3] = np.cross(spin, model.positions)
    velocity[:, 3:] = spin
    opts = DynamicOptions(scheme=GeneralizedAlpha(0.8))
    dt = np.radians(2.0) / 109.0

    def run():
        start = initial_conditions(model, velocity=velocity)
        return integrate(model, 8 * dt, dt, opts, initial=start)

    ref, new = both_paths(model, run)
    assert relative(ref.state.u, new.state.u) < 1e-9
    assert relative(ref.state.c, new.state.c) < 1e-9
    assert relative(ref.state.multipliers, new.state.multipliers) < 1e-9
