"""The hinge-coordinate plant of rigid articulated blades (mbrotor.rotor.hinged_rotor).

Reference: the same rotor with its rigid blades as stiff beams in the multibody model (the
independent formulation of mbrotor.rotor.builder: Wiener-Milenkovic beam nodes, revolute joints
with Lagrange multipliers, generalized-alpha), marched from the same start with the same
Pitt-Peters inflow at the same controls. Both solve the hinged rigid-blade equations, the beam
model to second order in the step: at 5 deg its thrust lies 93 N (0.19 %) above the hinge
coordinates', at 2.5 deg 31 N (measured; the hinge coordinates change by 0.1 N from 10 deg to
2.5 deg), so the comparison holds to a few tenths of a per cent.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from aero.airfoil import LinearAirfoil
from elements.joints import DamperTable
from mbrotor.aeroelastic.gusts import FreeStream, Gust
from mbrotor.rotor.builder import build_rotor
from mbrotor.rotor.description import FreeSpeed, LeishmanBeddoes
from mbrotor.rotor.hinged_rotor import HingedRotor
from mbrotor.rotor.hubs import HingelessHub
from mbrotor.rotor.trim import trim
from validation.uh60.rotor import Condition, case_for

CONTROLS_DEG = (6.0, 1.0, -2.0)


def uh60(speed: float, formulation: str = "hinge-coordinates"):
    condition = Condition(
        theta0_deg=6.0, trim=False, model="pitt_peters", speed=speed, formulation=formulation
    )
    case = case_for(condition)
    rotor = build_rotor(case.design, case.flight, case.inflow, case.controls)
    rotor.controls.controls = rotor.controls.controls.with_vector(np.radians(CONTROLS_DEG))
    return case, rotor


def last_revolution(plant, flap, lag, revolutions: int = 8):
    """Mean hub loads (T, roll, pitch, torque) and blade 1's flap harmonics (deg) and mean
    lag (deg) over the last of ``revolutions``."""
    rows = []

    def observe(p, step, loads, airloads):
        rows.append(
            (
                step.time,
                loads.thrust,
                loads.roll_moment,
                loads.pitch_moment,
                loads.torque,
                flap(p, step),
                lag(p, step),
            )
        )

    for k in range(revolutions):
        plant.step_observer = observe if k == revolutions - 1 else None
        plant.revolution()
    a = np.array(rows)
    psi = plant.speed * a[:, 0]
    beta = a[:, 5]
    harmonics = np.degrees(
        [beta.mean(), 2 * np.mean(beta * np.cos(psi)), 2 * np.mean(beta * np.sin(psi))]
    )
    return a[:, 1:5].mean(axis=0), harmonics, math.degrees(a[:, 6].mean())


@pytest.mark.parametrize("speed", [0.0, 30.0])
def test_hinge_coordinates_agree_with_the_stiff_beam_blades(speed):
    case, rotor = uh60(speed)
    hinged = rotor.plant(36)
    assert isinstance(hinged, HingedRotor)  # the case's formulation
    got = last_revolution(
        hinged, lambda p, s: p.hinge_angles("flap")[0], lambda p, s: p.hinge_angles("lag")[0]
    )
    case, rotor = uh60(speed, "stiff-beam")
    beam = rotor.plant(72, case.analysis.options)
    flap, lag = rotor.joints_of("flap")[0], rotor.joints_of("lag")[0]
    want = last_revolution(
        beam,
        lambda p, s: rotor.model.joint_angles(s.state)[flap],
        lambda p, s: rotor.model.joint_angles(s.state)[lag],
    )
    (t, roll, pitch, torque), beta, zeta = got
    (t_ref, roll_ref, pitch_ref, torque_ref), beta_ref, zeta_ref = want
    assert t == pytest.approx(t_ref, rel=0.005)
    assert torque == pytest.approx(torque_ref, rel=0.01)
    assert abs(roll - roll_ref) < 100.0 and abs(pitch - pitch_ref) < 100.0  # N m, of ~5e3-1e4
    assert np.allclose(beta, beta_ref, atol=0.02)
    assert zeta == pytest.approx(zeta_ref, abs=0.03)
    assert hinged.real_time.median < beam.real_time.median  # the point of the plant


def test_a_gust_reaches_the_blades_as_in_the_beam_model():
    """A vertical 1 - cos gust through the disk (air moving down: less thrust) starting after
    one revolution; the thrust histories of the two formulations over the next revolution."""
    histories = []
    for formulation, steps in (("hinge-coordinates", 36), ("stiff-beam", 72)):
        case, rotor = uh60(0.0, formulation)
        plant = rotor.plant(steps, case.analysis.options)
        plant.revolution()
        gust = Gust("one-minus-cosine", plant.state.time, 0.2, (0.0, 0.0, -3.0))
        plant.free_stream = FreeStream(tuple(rotor.free_stream), (gust,))
        rows = []
        plant.step_observer = lambda p, step, loads, airloads, rows=rows: rows.append(
            (step.time, loads.thrust)
        )
        plant.revolution()
        histories.append(np.array(rows))
    hinged, beam = histories
    assert len(hinged) == 36 and len(beam) == 72  # the two formulations, not one twice
    thrust_beam = np.interp(hinged[:, 0], beam[:, 0], beam[:, 1])
    drop = thrust_beam[0] - thrust_beam.min()
    assert drop > 0.1 * thrust_beam[0]  # the gust matters
    assert np.max(np.abs(hinged[:, 1] - thrust_beam)) < 0.05 * drop


def test_the_moment_trim_keeps_the_tip_path_plane_at_the_shaft():
    """The flight-mechanics trim (thrust, zero hub moments) runs on the plant. With no flap
    spring the hub moment of an articulated rotor is the hinge offset's centrifugal couple,
    proportional to the first flap harmonics (Johnson 1980, ch. 5, hub moments:
    M = (N/2) e S_beta Omega^2 beta_1) plus the offset's moment of the 1/rev hinge shear, so
    zero moments put the tip-path plane near the shaft on a revolution after the trim (the
    trim measures loads, never flapping); and the controls are the stiff-beam formulation's."""
    case = case_for(Condition(speed=20.0, model="pitt_peters"))
    rotor = build_rotor(case.design, case.flight, case.inflow, case.controls)
    plant = rotor.hinged_plant(36)
    result = trim(plant, case.targets, case.trim_options)
    _, beta, _ = last_revolution(
        plant,
        lambda p, s: p.hinge_angles("flap")[0],
        lambda p, s: p.hinge_angles("lag")[0],
        revolutions=2,
    )
    assert 1.0 < beta[0] < 5.0  # coning
    # 0.1 deg of beta_1 is a 470 N m couple, of the order of the moment tolerance (500 N m)
    # and of the offset's moment of the 1/rev hinge shear
    assert abs(beta[1]) < 0.4 and abs(beta[2]) < 0.4
    # the stiff-beam formulation trimmed the same case to 5.04, 1.74, -0.88 deg (5 deg steps;
    # `python -m validation run uh60-trim-sweep`, docs/theory/hinged_blade.md)
    assert np.degrees(result.controls.vector()) == pytest.approx([5.04, 1.74, -0.88], abs=0.05)


@pytest.mark.parametrize(
    "change, words",
    [
        (lambda d: {"hub": HingelessHub(0.37, 1e5)}, "articulated hub"),
        (lambda d: {"hub": dataclasses.replace(d.hub, pitch_stiffness=1e5)}, "pitch_stiffness"),
        (lambda d: {"shaft": FreeSpeed(d.speed, 1000.0)}, "prescribed rotor speed"),
        (
            lambda d: {"aero": dataclasses.replace(d.aero, unsteady=LeishmanBeddoes())},
            "quasi-steady",
        ),
        (
            lambda d: {"aero": dataclasses.replace(d.aero, airfoils=((1.0, LinearAirfoil()),))},
            "C-81",
        ),
    ],
)
def test_what_hinge_coordinates_cannot_do_is_refused(change, words):
    case, rotor = uh60(0.0)
    design = dataclasses.replace(case.design, **change(case.design))
    rotor = build_rotor(design, case.flight, case.inflow, case.controls)
    with pytest.raises(ValueError, match=words):
        rotor.hinged_plant(36)


def test_a_restored_plant_marches_as_before():
    """A snapshot taken and restored gives the same loads at once and the same revolution
    after (the trim's perturbed runs all start from one), bit for bit."""
    case, rotor = uh60(20.0)
    plant = rotor.plant(36)
    plant.revolution()
    snap, now = plant.snapshot(), plant.hub_loads()
    first = plant.revolution()
    plant.restore(snap)
    assert plant.hub_loads().thrust == now.thrust
    assert np.array_equal(plant.revolution(), first)


@pytest.mark.parametrize(
    "hub_change",
    [
        {"order": "lag-flap"},
        {"order": "lag-flap", "precone": math.radians(2.0)},
        {"lag_damper": 0.0, "lag_damper_table": DamperTable(
            np.array([-1.0, -0.05, 0.0, 0.05, 1.0]),
            np.array([-2.0e4, -3.0e3, 0.0, 3.0e3, 2.0e4]))},
    ],
    ids=["lag-flap", "lag-flap-precone", "nonlinear-damper"],
)  # fmt: skip
def test_hinge_order_precone_and_a_damper_table_agree_with_the_beam(hub_change):
    """The chain the other way round (lag hinge inboard), on a coned hub, and a nonlinear lag
    damper (a dissipative table), at 20 m/s against the stiff-beam blades (module text)."""
    results = []
    for formulation, steps in (("hinge-coordinates", 36), ("stiff-beam", 72)):
        case, rotor = uh60(20.0, formulation)
        design = dataclasses.replace(
            case.design, hub=dataclasses.replace(case.design.hub, **hub_change)
        )
        rotor = build_rotor(design, case.flight, case.inflow, case.controls)
        rotor.controls.controls = rotor.controls.controls.with_vector(np.radians(CONTROLS_DEG))
        plant = rotor.plant(steps, case.analysis.options)
        flap, lag = rotor.joints_of("flap")[0], rotor.joints_of("lag")[0]
        results.append(
            last_revolution(
                plant,
                lambda p, s, flap=flap: p.joint_angles(s)[flap],
                lambda p, s, lag=lag: p.joint_angles(s)[lag],
            )
        )
    (loads, beta, zeta), (loads_ref, beta_ref, zeta_ref) = results
    assert loads[0] == pytest.approx(loads_ref[0], rel=0.005)
    assert np.allclose(beta, beta_ref, atol=0.02)
    assert zeta == pytest.approx(zeta_ref, abs=0.05)


def test_precone_without_a_flap_spring_changes_only_the_hinge_angle():
    """With no flap spring a precone only moves the flap hinge's zero: the blade cones to the
    same absolute angle and carries the same loads (to the precone's second order: the hinge
    point sits e (1 - cos beta_p) inboard)."""
    results = []
    for precone in (0.0, math.radians(2.0)):
        case, rotor = uh60(20.0)
        design = dataclasses.replace(
            case.design, hub=dataclasses.replace(case.design.hub, precone=precone)
        )
        rotor = build_rotor(design, case.flight, case.inflow, case.controls)
        rotor.controls.controls = rotor.controls.controls.with_vector(np.radians(CONTROLS_DEG))
        plant = rotor.plant(36)
        loads, beta, _ = last_revolution(
            plant, lambda p, s: p.hinge_angles("flap")[0], lambda p, s: p.hinge_angles("lag")[0]
        )
        results.append((loads, beta + np.array([math.degrees(precone), 0.0, 0.0])))
    (loads, beta), (loads_coned, beta_coned) = results
    assert loads_coned[0] == pytest.approx(loads[0], rel=5e-4)
    assert np.allclose(beta_coned, beta, atol=0.005)
