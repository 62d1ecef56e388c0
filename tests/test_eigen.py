"""Modes of linearized rotating systems (mbrotor.solvers.eigen): parts, copies, paths, labels,
MAC."""

from __future__ import annotations

import numpy as np
import pytest

from elements.beam import chain_connectivity
from elements.section import Section
from mbrotor.model.system import Drive, Model
from mbrotor.solvers import eigen
from mbrotor.solvers.eigen import labels, mac, modes, track
from mbrotor.solvers.linearize import RotatingFrame, linearize, steady_state

AXIS = np.array([0.0, 0.0, 1.0])


def section(ei_lag=5.0):
    return Section.from_properties(
        EA=1e6,
        GA2=1e6,
        GA3=1e6,
        GJ=0.5,
        EI2=1.0,
        EI3=ei_lag,
        mass_per_length=1.0,
        i22=1e-4,
        i33=2e-4,
    )


def rotor(azimuths_deg, sections, n_elements=4):
    """Blades of unit length from a driven hub node at the origin, one per azimuth."""
    n = 3 * n_elements + 1
    x, frames = [np.zeros(3)], [np.eye(3)]
    blades = []
    for psi in np.radians(azimuths_deg):
        span = np.array([np.cos(psi), np.sin(psi), 0.0])
        frame = np.column_stack([span, np.cross(AXIS, span), AXIS])
        start = len(x)
        for s in np.linspace(0.0, 1.0, n)[1:]:
            x.append(s * span)
            frames.append(frame)
        blades.append((start, frame))
    model = Model(np.array(x))
    frames = np.array(frames)
    for (start, frame), sec in zip(blades, sections, strict=True):
        conn = chain_connectivity(n_elements, 3) + start - 1
        conn[0, 0] = 0
        f = frames.copy()
        f[0] = frame
        model.add_beam(conn, f, sec, 3)
    model.drive(0, Drive(AXIS, lambda t: 0.0, lambda t: 0.0, lambda t: 0.0))
    return model


def solved(model, speed):
    frame = RotatingFrame(AXIS, speed, np.zeros(3))
    state = steady_state(model, frame)
    return linearize(model, state, frame)


def test_rotated_copies_are_solved_once_with_their_multiplicity():
    model = rotor([0.0, 120.0, 240.0], [section()] * 3)
    lin = solved(model, 4.0)
    found = modes(lin, model, 5)
    assert len(eigen._parts(lin)) == 3
    assert np.all(found.multiplicity == 3) and len(found) == 5
    single = rotor([0.0], [section()])
    alone = modes(solved(single, 4.0), single, 5)
    assert np.allclose(found.eigenvalues, alone.eigenvalues, rtol=1e-8)
    assert labels(found) == labels(alone)
    assert {"1F", "1L", "2F"} <= set(labels(found))


def test_different_blades_are_solved_separately():
    model = rotor([0.0, 180.0], [section(5.0), section(6.0)])
    found = modes(solved(model, 4.0), model, 3)
    assert len(found) == 6 and np.all(found.multiplicity == 1)
    lag = found.eigenvalues.imag[[i for i, n in enumerate(labels(found)) if n == "1L"]]
    assert lag.size == 2 and lag[1] / lag[0] == pytest.approx(1.0, abs=0.2)
    assert abs(lag[1] - lag[0]) > 1e-3 * lag[0]


def test_classification_uses_rotor_directions_at_any_azimuth():
    """A blade at 90 deg azimuth has the same labelled modes as one at 0 deg."""
    a, b = rotor([0.0], [section()]), rotor([90.0], [section()])
    ma, mb = modes(solved(a, 3.0), a, 6), modes(solved(b, 3.0), b, 6)
    assert labels(ma) == labels(mb)
    assert np.allclose(ma.fractions, mb.fractions, atol=1e-9)
    assert np.allclose(ma.eigenvalues, mb.eigenvalues, rtol=5e-9)  # round-off of the assembly
    flap = labels(ma).index("1F")
    assert ma.fractions[flap, 2] > 0.99  # flap share of the first flap mode


def test_shift_invert_and_dense_paths_agree():
    model = rotor([0.0], [section()], n_elements=6)
    lin = solved(model, 5.0)
    part = eigen._part_matrices(lin, eigen._parts(lin)[0])

    basis = part.basis
    k, c, m = (basis.T @ x @ basis for x in (part.k, part.c, part.m))
    fast, _ = eigen._shift_invert(k, c, m, 12)
    full, _ = eigen._dense(k, c, m)
    low = np.sort(fast[fast.imag > 0].imag)[:5]
    ref = np.sort(full[full.imag > 0].imag)[:5]
    assert np.allclose(low, ref, rtol=1e-7)


def test_mac_and_tracking_follow_shapes_not_frequency_order():
    rng = np.random.default_rng(0)
    shapes = rng.standard_normal((4, 5, 6)) + 1j * rng.standard_normal((4, 5, 6))
    assert np.allclose(np.diag(mac(shapes, 2j * shapes)), 1.0)
    m0 = eigen.Modes(
        np.arange(1, 5) * 1j, shapes, np.ones(4, int), np.zeros(4, int), np.zeros((4, 4))
    )
    m1 = m0.subset([2, 0, 3, 1])
    assert list(track(m0, m1)) == [1, 3, 0, 2]


def test_a_hub_tied_to_the_drive_does_not_join_the_blades():
    """Drive on node 0, hub node 1 rigidly connected to it, blades on the hub node."""
    from elements.joints import RigidConnection

    plain = rotor([0.0, 120.0, 240.0], [section()] * 3)
    x = np.vstack([np.zeros(3), plain.positions])
    model = Model(x)
    for beam in plain.beams:
        model.add_beam(
            beam.connectivity + 1, np.vstack([np.eye(3)[None], beam.frames]), section(), 3
        )
    model.drive(0, Drive(AXIS, lambda t: 0.0, lambda t: 0.0, lambda t: 0.0))
    model.add_joint(RigidConnection(0, 1))
    found = modes(solved(model, 4.0), model, 4)
    reference = modes(solved(plain, 4.0), plain, 4)
    assert np.all(found.multiplicity == 3)
    assert labels(found) == labels(reference)
    assert np.allclose(found.eigenvalues, reference.eigenvalues, rtol=1e-8)


def test_blades_differing_only_in_a_soft_stiffness_are_not_copies():
    """GJ 0.5 against 0.6 beside EA = 1e7: the scaled comparison sees it."""
    soft = [section(), section()]
    soft[1] = Section.from_properties(
        EA=1e7, GA2=1e7, GA3=1e7, GJ=0.6, EI2=1.0, EI3=5.0, mass_per_length=1.0, i22=1e-4, i33=2e-4
    )
    soft[0] = Section.from_properties(
        EA=1e7, GA2=1e7, GA3=1e7, GJ=0.5, EI2=1.0, EI3=5.0, mass_per_length=1.0, i22=1e-4, i33=2e-4
    )
    model = rotor([0.0, 180.0], soft)
    found = modes(solved(model, 4.0), model, 6)
    assert np.all(found.multiplicity == 1)
    torsion = [found.eigenvalues.imag[k] for k, n in enumerate(labels(found)) if n == "1T"]
    assert len(torsion) == 2
    assert torsion[1] / torsion[0] == pytest.approx(np.sqrt(0.6 / 0.5), rel=2e-2)


def test_articulated_rigid_blade_flaps_at_the_hinge_offset_frequency():
    """Rigid blade on a flap hinge at offset e: omega = Omega sqrt(1 + e S / I_hinge)
    (e.g. Johnson, Helicopter Theory, 1980, section 9-2); a point mass m at r from the hinge:
    S = m r, I = m r^2. The free hinge also has a singular K at rest."""
    from elements.body import RigidBody
    from elements.joints import RevoluteJoint

    e, r, mass = 0.1, 0.5, 2.0
    model = Model(np.array([[0.0, 0.0, 0.0], [e, 0.0, 0.0]]))
    model.drive(0, Drive(AXIS, lambda t: 0.0, lambda t: 0.0, lambda t: 0.0))
    model.add_joint(RevoluteJoint(0, 1, np.array([0.0, 1.0, 0.0])))  # flap hinge
    model.add_rigid_body(1, RigidBody.from_properties(mass, np.diag([1e-9] * 3), (r, 0.0, 0.0)))
    rest = steady_state(model, RotatingFrame(AXIS, 0.0, np.zeros(3)))  # singular K: no solve
    assert np.allclose(rest.u, 0.0)
    speed = 20.0
    found = modes(solved(model, speed), model, 1)
    assert labels(found) == ["1F"]
    assert found.eigenvalues.imag[0] == pytest.approx(speed * np.sqrt(1.0 + e / r), rel=1e-6)
