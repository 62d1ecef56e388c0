"""The flow state of a trimmed rotor (mbrotor.rotor.metrics.working_state), against the
momentum boundaries of axial flight (Leishman, Principles of Helicopter Aerodynamics, 2006,
ch. 2: normal working in climb and hover; the windmill brake once the descent rate exceeds
2 v_h, where the flow through the disk and the far wake both go up)."""

from __future__ import annotations

import dataclasses
import math

import pytest
from rotors import small_rotor

from aero.inflow import PittPeters
from mbrotor.rotor.builder import build_rotor
from mbrotor.rotor.metrics import working_state

SPEED, THRUST = 40.0, 200.0
STIFF = {"EA": 1e9, "GA2": 3e8, "GA3": 3e8, "GJ": 1e6, "EI2": 1e7, "EI3": 1e7, "m": 1.0}


def _rotor(climb_over_vh: float):
    base = small_rotor(2, 3, STIFF, 1e5, SPEED, PittPeters())
    d, rho = base.design, base.flight.air.density
    v_h = math.sqrt(THRUST / (2.0 * rho * math.pi * d.radius**2))  # hover induced velocity
    # axial flow: the free stream in H is V (cos a, 0, sin a), down through the disk (climb)
    # for a = -90 deg, up (descent) for a = +90 deg
    tilt = -math.copysign(math.pi / 2.0, climb_over_vh)
    design = dataclasses.replace(d, placement=dataclasses.replace(d.placement, shaft_tilt=tilt))
    flight = dataclasses.replace(base.flight, wind_speed=abs(climb_over_vh) * v_h)
    return build_rotor(design, flight, PittPeters())


@pytest.mark.parametrize(
    "climb, state",
    [(0.5, "normal working"), (-2.5, "windmill brake"), (-3.5, "windmill brake")],
)
def test_the_flow_state_follows_the_momentum_boundaries(climb, state):
    rotor = _rotor(climb)
    assert working_state(rotor, THRUST, SPEED) == state
