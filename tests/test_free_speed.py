"""A free rotor speed (mbrotor.rotor.description.FreeSpeed): the shaft on a revolute joint to
the ground, its inertia, torque and governor, and the pitch laws following the hub."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from rotors import small_rotor

from aero.inflow import PittPeters
from aero.sections import AirData
from mbrotor.rotor.autorotation import polar_inertia
from mbrotor.rotor.builder import build_rotor
from mbrotor.rotor.description import FreeSpeed, Governor

SPEED = 40.0
STIFF = {"EA": 1e9, "GA2": 3e8, "GA3": 3e8, "GJ": 1e6, "EI2": 1e7, "EI3": 1e7, "m": 1.0}
STIFF |= {"i22": 2e-5, "i33": 6e-4}


def free_rotor(shaft: FreeSpeed, air_density: float = 1e-6, inflow=None):
    base = small_rotor(2, 3, STIFF, 1e5, SPEED, PittPeters(), air=AirData(air_density, 340.0))
    design = dataclasses.replace(base.design, shaft=shaft)
    return build_rotor(design, base.flight, inflow or PittPeters())


def test_a_shaft_torque_spins_the_rotor_up_as_newton_says():
    """In near vacuum a torque Q on the free shaft gives dOmega/dt = Q / I (Euler's law about
    a fixed axis), I the drive train's plus the blades' polar inertia. The integrator's
    rotation update makes the rate second order in the step: measured -2.5 % at 10 deg,
    -0.16 % at 2.5 deg steps (the family of the (Omega dt)^2 / 12 speed error of
    docs/case-format.md); checked at 2.5 deg, fitted after the start transient."""
    torque, inertia = 50.0, 2.0
    rotor = free_rotor(FreeSpeed(SPEED, inertia, torque))
    total = polar_inertia(rotor)  # includes the drive train's body at the hub node
    plant = rotor.plant(144)
    speeds, times = [], []
    plant.step_observer = lambda p, step, loads, air: (
        speeds.append(p.rotor_speed(step)),
        times.append(step.time),
    )
    plant.revolution()
    plant.revolution()
    slope = np.polyfit(times[72:], speeds[72:], 1)[0]
    assert slope == pytest.approx(torque / total, rel=3e-3)
    assert plant.rotor_speed() > SPEED * 1.001  # it did spin up


def test_the_pitch_laws_follow_the_hub_azimuth():
    """The clock records the shaft's azimuth per step; the pitch law reads it, so a rotor
    that turns faster than nominal sees its cyclic at the hub's azimuth, not at Omega t."""
    rotor = free_rotor(FreeSpeed(SPEED, 0.5, 200.0))
    plant = rotor.plant(36)
    plant.revolution()
    plant.revolution()
    t = plant.state.time
    psi = rotor.clock(t)
    assert psi > SPEED * t * 1.002  # ahead of the nominal azimuth
    angles = rotor.model.joint_angles(plant.state.state)
    assert angles[0] == pytest.approx(psi, abs=1e-9)  # the shaft joint comes first


def test_a_governor_holds_the_speed_against_a_torque_step():
    """A PI governor: after a torque of 100 N m is applied, the integral term brings the speed
    back toward the reference (the proportional term alone would leave Q / k_p)."""
    shaft = FreeSpeed(SPEED, 1.0, 100.0, Governor(proportional=40.0, integral=400.0))
    plant = free_rotor(shaft).plant(36)
    speeds = []
    for _ in range(8):
        plant.revolution()
        speeds.append(plant.rotor_speed())
    offset = 100.0 / 40.0  # the proportional governor's steady error
    assert max(speeds) - SPEED > 0.2 * offset  # it was pushed up
    assert abs(speeds[-1] - SPEED) < 0.5 * abs(max(speeds) - SPEED)  # and pulled back


def test_the_shaft_bearing_is_not_a_rotor_load():
    """The hub loads are what the blades carry: with no air and a torque on the shaft, the
    rotor's torque is the blades' inertial reaction I_blades dOmega/dt, less than Q."""
    rotor = free_rotor(FreeSpeed(SPEED, 2.0, 50.0))
    plant = rotor.plant(144)
    plant.revolution()
    loads = []
    plant.step_observer = lambda p, step, hub, airloads: loads.append(hub.torque)
    plant.revolution()
    blades = polar_inertia(rotor) - 2.0
    assert np.mean(loads) == pytest.approx(50.0 * blades / (blades + 2.0), rel=0.02)


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda: FreeSpeed(SPEED, 0.0), "inertia"),
        (lambda: FreeSpeed(SPEED, -1.0), "inertia"),
        (lambda: Governor(0.0, 1.0), "proportional"),
        (lambda: FreeSpeed(-1.0, 1.0), "positive"),
    ],
)
def test_bad_free_shafts_are_refused(make, words):
    with pytest.raises(ValueError, match=words):
        make()


def test_a_wake_is_refused_with_a_free_speed():
    from wake.rotor_wake import RotorWakeSettings

    settings = RotorWakeSettings(n_blades=2, omega=SPEED, dzeta=math.radians(10.0), revolutions=1.0)
    with pytest.raises(ValueError, match="finite-state"):
        free_rotor(FreeSpeed(SPEED, 1.0), inflow=settings)


def test_the_inflow_sees_the_same_free_stream_at_the_new_speed():
    """When the speed changes, the advance ratio is the free stream over the new Omega R."""
    base = small_rotor(2, 3, STIFF, 1e5, SPEED, PittPeters(), wind_speed=20.0)
    design = dataclasses.replace(base.design, shaft=FreeSpeed(SPEED, 0.5, 300.0))
    rotor = build_rotor(design, base.flight, PittPeters())
    plant = rotor.plant(36)
    plant.revolution()
    flight = plant.inflow.flight
    assert flight.omega == pytest.approx(plant.rotor_speed()) and flight.omega > SPEED
    assert flight.mu * flight.omega * flight.radius == pytest.approx(20.0)


def test_the_recorded_revolution_follows_the_shaft():
    """A spinning-up rotor's recorded revolution: the rotor speed of each step is the hub's,
    and the azimuth (and the tip deflections' rotating frame) follow the shaft's angle, not
    the nominal Omega t (which falls behind)."""
    from mbrotor.rotor.record import azimuth, record_revolution

    rotor = free_rotor(FreeSpeed(SPEED, 0.5, 200.0))
    plant = rotor.plant(36)
    plant.revolution()
    record = record_revolution(plant, rotor)
    a = record.arrays()
    assert a["rotor_speed"][-1] == pytest.approx(plant.rotor_speed(), rel=1e-12)
    assert a["rotor_speed"][-1] > a["rotor_speed"][0] + 1.0  # spinning up
    shaft = rotor.model.joint_angles(plant.state.state)[0]
    assert a["hub_azimuth"][-1] == pytest.approx(shaft, abs=1e-9)
    assert a["hub_azimuth"][-1] > SPEED * a["time"][-1] * 1.002
    psi = azimuth(rotor, a["time"], a["hub_azimuth"])
    assert np.all((psi >= 0.0) & (psi < 2.0 * math.pi))
    assert record.mean_rotor_speed() == pytest.approx(np.mean(a["rotor_speed"]), rel=1e-12)
