"""The linearized marching scheme of a rotor (mbrotor.rotor.linear_map,
docs/theory/linear_map.md), on the UH-60-like rotor of validation/uh60 in hinge coordinates.

References: the rotating flap and lag frequencies of a hinged blade (Johnson, Helicopter
Theory, 1980, Sec. 9.3-9.4); the quasi-steady flap damping of a hinged blade (Johnson 1980,
Sec. 5.2, the Lock number written out with the hinge offset); the reactionless mode of
multiblade coordinates (Johnson 1980, Sec. 8.4), which finite-state inflow of harmonics 0 and
1 does not see; the nonlinear march itself for the symmetries (fixed points, a disturbance marched).
"""

from __future__ import annotations

import dataclasses
import math

import h5py
import numpy as np
import pytest
import scipy.linalg

from aero.inflow import Flight, PetersHe, PittPeters
from mbrotor.aeroelastic.marching_state import (
    HINGE_GROUP,
    MapGroup,
    flatten,
    relabelled,
    turned_groups,
    with_values,
)
from mbrotor.commands.trim import trim_file
from mbrotor.io.case_keys import CaseError
from mbrotor.io.rotor_case import parse_rotor_case
from mbrotor.rotor.builder import build_rotor
from mbrotor.rotor.linear_map import LinearMap, linear_map
from mbrotor.rotor.trim_run import run_trim
from validation.uh60.linear import (
    STEPS,
    fixed_plant,
    flap_exponent,
    forward_plant,
    gain_error,
    lock_damping,
    own_blade,
    pattern_mode,
)
from validation.uh60.rotor import HOVER, Condition, case_for


def test_groups_taken_back_march_as_the_plant_does():
    """set_map_groups(map_groups()) leaves the next step as it was (blades and wake)."""
    _, plant = fixed_plant(model="state_space_wake", wake_age=0.12, revolutions=2)
    h = 2.0 * math.pi / plant.speed / STEPS
    snap = plant.snapshot()
    plant.march_step(h)
    plain = flatten(plant.map_groups())
    plant.restore(snap)
    plant.set_map_groups(plant.map_groups())
    plant.march_step(h)
    again = flatten(plant.map_groups())
    assert np.max(np.abs(again - plain)) <= 1e-9 * np.max(np.abs(plain))


def test_turning_moves_disk_harmonics_with_the_points():
    """A Pitt-Peters field turned with the rotor: lambda'(turned point) = lambda(point)."""
    states = np.array([0.05, 0.012, -0.007])
    angle = 0.7
    (group,) = turned_groups([MapGroup("s", states, kind="harmonics")], angle)
    model, r, psi = PittPeters(), np.array([0.3, 0.8]), np.array([0.4, 2.5])
    flight = Flight(27.0, 8.2, 1.225)
    before = model.induced_velocity(states, r, psi, flight)
    after = model.induced_velocity(group.values, r, psi + angle, flight)
    np.testing.assert_allclose(after, before, rtol=1e-12)
    vec = turned_groups([MapGroup("v", [[1.0, 0.0, 2.0]], kind="vector")], math.pi / 2)[0]
    np.testing.assert_allclose(vec.values, [[0.0, 1.0, 2.0]], atol=1e-15)
    with pytest.raises(ValueError, match="no stated azimuthal layout"):
        turned_groups([MapGroup("peters-he", states, kind=None)], angle)


def test_relabelling_moves_blade_k_to_k_plus_1():
    groups = [MapGroup("b", np.arange(8.0).reshape(4, 2), per_blade=True), MapGroup("d", [5.0])]
    moved = relabelled(groups)
    np.testing.assert_array_equal(moved[0].values[1], [0.0, 1.0])
    np.testing.assert_array_equal(moved[0].values[0], [6.0, 7.0])
    np.testing.assert_array_equal(moved[1].values, [5.0])
    back = with_values(groups, flatten(moved))
    assert [g.name for g in back] == ["b", "d"]


def test_blades_in_vacuum_have_the_rotating_hinge_frequencies():
    """No air: the hinge block's exponents are +-i nu Omega, nu_beta^2 = 1 + 3e/(2(1-e)),
    nu_zeta^2 = 3e/(2(1-e)) (Johnson 1980, Sec. 9.3-9.4), the lag damper's decay beside."""
    case, plant = fixed_plant(density=1e-9, revolutions=1)
    lm = linear_map(plant)
    e = case.design.hub.flap_hinge / case.design.radius
    lam = lm.blade_exponents() / plant.speed
    flap = lam[np.argmax(np.abs(lam))]
    assert abs(flap.real) < 1e-5  # RK4 at 10 deg damps by about (nu Omega h)^6 / 144 a step
    assert abs(abs(flap.imag) / math.sqrt(1.0 + 1.5 * e / (1.0 - e)) - 1.0) < 1e-4
    lag = lam[np.argmin(np.abs(lam))]
    assert abs(abs(lag) / math.sqrt(1.5 * e / (1.0 - e)) - 1.0) < 1e-4  # |lambda| = nu_zeta


def test_flap_damping_is_the_lock_damping():
    """One blade's flap angle and rate under frozen air: Re lambda = -c/2,
    c = (rho Omega / (2 I_beta)) sum a_i c_i r_i (r_i - e)^2 dr_i (Johnson 1980, Sec. 5.2),
    a_i the table's lift-curve slope at each station's alpha and Mach; the terms the closed
    form leaves out (inflow angle, drag, Mach change with U_P) are each below about 1 %."""
    case, plant = fixed_plant()
    lm = linear_map(plant)
    damping = flap_exponent(own_blade(lm)[np.ix_([0, 2], [0, 2])], lm.period).real  # beta, rate
    assert abs(damping / lock_damping(case, plant) - 1.0) < 0.02  # -0.8 % measured


def test_pitt_peters_does_not_see_the_reactionless_flap_mode():
    """The differential flap mode b1 - b2 + b3 - b4 puts no thrust or 1/rev moment on the
    hub (Johnson 1980, Sec. 8.4): with Pitt-Peters its coupled exponent is the blade's own
    (the hinge block's differential part, the inflow held), while the collective mode is
    changed by the inflow."""
    _, plant = fixed_plant()
    lm = linear_map(plant)
    lam, right, left = lm.exponents()
    own = flap_exponent(own_blade(lm), lm.period)
    differential = lam[pattern_mode(lm, lam, right, left, [1, -1, 1, -1])]
    collective = lam[pattern_mode(lm, lam, right, left, [1, 1, 1, 1])]
    assert abs(differential - own) < 1e-3 * abs(own)
    assert abs(collective - own) > 0.05 * abs(own)


def test_steady_gain_is_the_marched_response_to_the_controls():
    """C (I - A)^-1 B + D (LM-7) against the nonlinear march with each control raised by
    0.05 deg for 12 revolutions: hover in the rotating frame (collective), 35 m/s over a blade
    passage (collective and cyclic)."""
    _, plant = fixed_plant()
    assert gain_error(linear_map(plant), plant) < 0.01  # measured 0.25 %
    forward = forward_plant()
    assert gain_error(linear_map(forward, "blade-passage"), forward) < 0.01  # measured 0.08 %


def test_the_maps_are_taken_about_fixed_points():
    """A settled hover is a fixed point of the rotating-frame map, a periodic forward flight
    of the blade-passage map (the turning and the relabelling go the right way round); the
    state-space wake's young markers too (its old ones wander in hover)."""
    _, plant = fixed_plant()
    assert np.max(np.abs(linear_map(plant).residual)) < 1e-4
    case = case_for(Condition(model="pitt_peters", speed=35.0, theta0_deg=6.82, trim=False))
    forward = build_rotor(case.design, case.flight, case.inflow, case.controls).plant(STEPS)
    for _ in range(10):
        forward.revolution()
    assert np.max(np.abs(linear_map(forward, "blade-passage").residual)) < 1e-4
    _, wake = fixed_plant(model="state_space_wake", wake_age=0.12, revolutions=3)
    lm = linear_map(wake)
    young = lm.residual[lm.where()["wake markers"]].reshape(4, -1, 3)[:, :3]
    assert np.max(np.abs(young)) < 0.01  # m; turned the wrong way: metres


def test_the_rotating_map_predicts_the_march():
    """Marched 18 steps from a small flap disturbance of blade 1, the hovering rotor departs
    from its fixed point as A^18 says: the rotating-frame map is the same at every azimuth."""
    _, plant = fixed_plant()
    lm = linear_map(plant)
    h = lm.period
    base = plant.map_groups()
    x0 = flatten(base)
    delta = np.zeros_like(x0)
    delta[0] = 1e-4  # rad of flap, blade 1
    snap = plant.snapshot()

    def march(x):
        plant.restore(snap)
        plant.set_map_groups(with_values(base, x))
        for _ in range(18):
            plant.march_step(h)
        return flatten(turned_groups(plant.map_groups(), -18 * plant.speed * h))

    marched = march(x0 + delta) - march(x0)
    predicted = np.linalg.matrix_power(lm.matrix, 18) @ delta
    rows = lm.where()[HINGE_GROUP]
    gap = np.max(np.abs(marched[rows] - predicted[rows]))
    assert gap < 0.01 * np.max(np.abs(predicted[rows]))


def test_bad_requests():
    case, plant = fixed_plant(revolutions=0)
    with pytest.raises(ValueError, match="frame must be one of"):
        linear_map(plant, "inertial")
    plant.input.controls = dataclasses.replace(plant.input.controls, theta1c=0.01)
    with pytest.raises(ValueError, match="collective pitch only"):
        linear_map(plant)
    with pytest.raises(TypeError, match="hinge coordinates"):
        linear_map(object())
    odd = build_rotor(case.design, case.flight, case.inflow, case.controls).plant(30)
    with pytest.raises(ValueError, match="divisible by the 4 blades"):
        linear_map(odd, "blade-passage")


def _case_text(analysis_line: str, extra: str = "") -> str:
    text = HOVER.read_text().replace("[analysis]", f"[analysis]\n{analysis_line}")
    return text.replace("azimuth_step_deg = 5.0", "azimuth_step_deg = 10.0") + extra


def test_case_file_errors_name_the_key():
    with pytest.raises(CaseError, match="expected one of 'rotating', 'blade-passage'") as info:
        parse_rotor_case(_case_text('linear_map = "inertial"'), HOVER)
    assert "analysis.linear_map" in str(info.value)
    stiff = _case_text('linear_map = "rotating"').replace(
        'formulation = "hinge-coordinates"', 'formulation = "stiff-beam"'
    )
    with pytest.raises(CaseError, match="hinge coordinates") as info:
        parse_rotor_case(stiff, HOVER)
    assert "analysis.linear_map" in str(info.value)
    gust = '\n[[flight.gusts]]\nshape = "step"\nstart = 0.1\nw = 1.0\n'
    with pytest.raises(CaseError, match="steady free stream"):
        parse_rotor_case(_case_text('linear_map = "rotating"', gust), HOVER)


def test_a_trim_writes_its_linear_map(tmp_path):
    """``[analysis] linear_map`` through mbrotor trim: the modes in the file's ``linear``
    group, the trimmed hover a fixed point of the map."""
    case_file = tmp_path / "hover.toml"
    case_file.write_text(_case_text('linear_map = "rotating"'))
    out = tmp_path / "hover.h5"
    assert trim_file(case_file, out, progress=None, figures=False) == 0
    with h5py.File(out) as f:
        g = f["linear"]
        assert g.attrs["frame"] == "rotating"
        lam = g["exponent_real"][:] + 1j * g["exponent_imag"][:]
        share = g["participation"][:]
        assert share.shape == (lam.size, len(g["participation"].attrs["groups"]))
        np.testing.assert_allclose(share.sum(axis=1), 1.0, atol=1e-9)
        assert np.all(np.diff(lam.real) <= 1e-9)  # least damped first
        assert np.all(lam.real < 0.0)  # the hovering rotor is stable
        assert np.max(g["fixed_point_residual"][:]) < 1e-4
        assert list(g["steady_gain"].attrs["outputs"]) == ["thrust", "torque"]
        assert g["steady_gain"][0, 0] > 0.0  # more collective, more thrust


def test_the_sparse_eigen_path_agrees_with_the_dense_one():
    """Above DENSE_LIMIT the modes come from ARPACK on A and A^T with the left vectors matched
    by multiplier: the least damped ones and their participation as the dense path gives."""
    rng = np.random.default_rng(7)
    n = 120
    z = np.concatenate(
        [
            np.linspace(0.99, 0.8, 10) * np.exp(1j * rng.uniform(0.1, 1.0, 10)),
            rng.uniform(-0.5, 0.5, 10),
        ]
    )
    blocks = [np.array([[v.real, -v.imag], [v.imag, v.real]]) for v in z[:10]]
    diagonal = scipy.linalg.block_diag(*blocks, np.diag(z[10:].real), 0.3 * np.eye(n - 30))
    basis = rng.normal(size=(n, n)) + 3.0 * np.eye(n)
    matrix = basis @ diagonal @ np.linalg.inv(basis)
    groups = (
        MapGroup(HINGE_GROUP, np.zeros((2, 4)), per_blade=True),
        MapGroup("w", np.zeros(n - 8)),
    )
    lm = LinearMap(
        matrix,
        0.01,
        "rotating",
        groups,
        np.zeros(n),
        ("flap", "lag"),
        27.0,
        np.zeros((n, 1)),
        np.zeros((2, n)),
        np.zeros((2, 1)),
    )
    dense, right, left = lm.exponents()
    sparse, s_right, s_left = lm.exponents(count=12)
    top = dense[:12]
    for value in sparse:
        assert np.min(np.abs(top - value)) < 1e-8 * abs(value)
    shares, s_shares = lm.participation(right, left), lm.participation(s_right, s_left)
    for i, value in enumerate(sparse):
        k = int(np.argmin(np.abs(dense - value)))
        for name in shares:
            assert abs(s_shares[name][i] - shares[name][k]) < 1e-6


def test_a_map_that_cannot_be_taken_is_refused_before_the_run_marches():
    """Peters-He states have no stated azimuthal layout: a rotating-frame map of them is
    refused before the first revolution (the blade-passage one is offered)."""
    case = case_for(Condition(theta0_deg=6.82, trim=False))
    rotor = build_rotor(case.design, case.flight, PetersHe(), case.controls)
    analysis = dataclasses.replace(case.analysis, linear_map="rotating")
    outcome = run_trim(rotor, analysis, None, case.trim_options)
    assert outcome.status == "failed" and outcome.revolutions == 0
    assert "blade-passage" in outcome.message
