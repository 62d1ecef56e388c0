"""The hinged rigid blade in hinge coordinates (elements.hinged_blade), in vacuum.

References: a uniform rigid blade of mass m from the hinge offset e R to the tip has the first
moment m (R - e R) / 2 and the moment of inertia m (R - e R)^2 / 3 about the hinge; its rotating
flap and lag frequencies are nu_beta^2 = 1 + 3e / (2 (1 - e)) and nu_zeta^2 = 3e / (2 (1 - e))
without springs, and a flap spring K adds K / (I_beta Omega^2) to nu_beta^2 (Johnson, *Helicopter
Theory*, 1980, sec. 9.3 and 9.4; Bramwell, *Helicopter Dynamics*, 2001, sec. 8.2). At rest in the
rotating frame the blade pulls the hub outward with its centrifugal force m Omega^2 r_cg.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.polynomial.legendre import leggauss

from elements.hinged_blade import (
    HingedBlade,
    body_mass,
    chain_kinematics,
    hinge_accelerations,
    inertial_load,
)
from elements.section import Section

R, OMEGA, MASS = 8.2, 27.0, 128.0


def uniform_blade(offset: float, order=("flap", "lag"), flap_spring=0.0, i_polar=0.0):
    """A uniform blade on the span +x with coincident hinges at ``offset`` (the articulated
    hub's axes: flap about -lead = -y, lag about -normal = -z), the pitch bearing there."""
    length = R - offset
    section = Section.from_properties(
        EA=1.0,
        GA2=1.0,
        GA3=1.0,
        GJ=1.0,
        EI2=1.0,
        EI3=1.0,
        mass_per_length=MASS / length,
        i22=0.5 * i_polar,
        i33=0.5 * i_polar,
    )
    x, w = leggauss(6)
    s = offset + 0.5 * length * (x + 1.0)
    positions = s[:, None] * np.array([1.0, 0.0, 0.0])
    frames = np.repeat(np.eye(3)[None], s.size, axis=0)
    mass = body_mass(
        positions,
        frames,
        np.repeat(section.mass[None], s.size, 0),
        0.5 * length * w,
        np.array([offset, 0.0, 0.0]),
    )
    axes = {"flap": [0.0, -1.0, 0.0], "lag": [0.0, 0.0, -1.0]}
    point = [offset, 0.0, 0.0]
    spring = [flap_spring if kind == "flap" else 0.0 for kind in order]
    return HingedBlade(
        np.array([point, point, point]),
        np.array([axes[order[0]], axes[order[1]], [1.0, 0.0, 0.0]]),
        mass,
        np.array(spring),
        np.zeros(2),
    )


def accelerations(blade: HingedBlade, q, qd) -> np.ndarray:
    """qddot in vacuum at hub azimuth 0, pitch held at 0, springs included."""
    q, qd = np.asarray(q, float), np.asarray(qd, float)
    chain = chain_kinematics(0.0, OMEGA, q, qd, np.zeros(3), blade.points, blade.axes)
    rot, origin, omega, v_o, jv, jw, a0, alpha0 = chain
    generalized = -blade.spring * q - blade.damping * qd
    qdd = np.empty(2)
    hinge_accelerations(
        blade.mass, rot, omega, jv, jw, a0, alpha0, np.zeros(3), np.zeros(3), generalized, qdd
    )
    return qdd


def frequencies(blade: HingedBlade) -> np.ndarray:
    """The rotating frequencies (per rev) of the two hinge modes about q = 0, from the
    linearized equations (central differences of the accelerations)."""
    h = 1e-6
    a = np.zeros((4, 4))
    a[:2, 2:] = np.eye(2)
    for j in range(4):
        d = np.zeros(4)
        d[j] = h
        plus = accelerations(blade, d[:2], d[2:])
        minus = accelerations(blade, -d[:2], -d[2:])
        a[2:, j] = (plus - minus) / (2 * h)
    eig = np.linalg.eigvals(a)
    return np.sort(np.abs(eig.imag[eig.imag > 0])) / OMEGA


def test_the_mass_of_a_uniform_blade():
    offset = 0.37
    m = uniform_blade(offset).mass
    length = R - offset
    assert m[0, 0] == pytest.approx(MASS, rel=1e-12)
    # first moment about the hinge: the m eta~ block, eta = (L/2, 0, 0)
    assert m[5, 1] == pytest.approx(MASS * length / 2, rel=1e-12)
    assert m[4, 4] == pytest.approx(MASS * length**2 / 3, rel=1e-12)  # about the flap axis
    assert m[3, 3] == pytest.approx(0.0, abs=1e-9)  # no polar inertia of the sections


@pytest.mark.parametrize("offset", [0.37, 0.8])
@pytest.mark.parametrize("order", [("flap", "lag"), ("lag", "flap")])
def test_flap_and_lag_frequencies_of_a_uniform_blade(offset, order):
    e = offset / R
    lag, flap = frequencies(uniform_blade(offset, order))
    assert flap == pytest.approx(math.sqrt(1 + 1.5 * e / (1 - e)), rel=1e-6)
    assert lag == pytest.approx(math.sqrt(1.5 * e / (1 - e)), rel=1e-6)


def test_a_flap_spring_adds_its_stiffness():
    offset, k = 0.37, 2.0e5
    inertia = MASS * (R - offset) ** 2 / 3
    _, flap = frequencies(uniform_blade(offset, flap_spring=k))
    e = offset / R
    assert flap**2 == pytest.approx(1 + 1.5 * e / (1 - e) + k / (inertia * OMEGA**2), rel=1e-6)


def test_the_blade_at_rest_pulls_the_hub_with_its_centrifugal_force():
    offset = 0.37
    blade = uniform_blade(offset, i_polar=0.3)
    zero = np.zeros(2)
    chain = chain_kinematics(0.0, OMEGA, zero, zero, np.zeros(3), blade.points, blade.axes)
    rot, origin, omega, v_o, jv, jw, a0, alpha0 = chain
    assert np.allclose(accelerations(blade, [0.0, 0.0], [0.0, 0.0]), 0.0, atol=1e-12)
    force, moment = np.empty(3), np.empty(3)
    inertial_load(blade.mass, rot, omega, a0, alpha0, force, moment)
    r_cg = offset + 0.5 * (R - offset)
    # the inertial force m a_cg points inward; the blade's load on the hub is its negative
    assert -force == pytest.approx([MASS * OMEGA**2 * r_cg, 0.0, 0.0], rel=1e-12, abs=1e-6)


def test_bad_blades_are_refused():
    blade = uniform_blade(0.37)
    with pytest.raises(ValueError, match="unit vectors"):
        HingedBlade(blade.points, 2.0 * blade.axes, blade.mass, blade.spring, blade.damping)
    with pytest.raises(ValueError, match="damping"):
        HingedBlade(blade.points, blade.axes, blade.mass, blade.spring, -np.ones(2))
