"""The UH-60-like articulated rotor of ``hover.toml`` in other flight conditions, inflow models
and controls, trimmed or marched at fixed controls (the helpers of the ``uh60-*`` cases).

Conditions: ``speed`` (m/s) is the forward speed (the air blows along +x of the flight frame,
nose to tail) and ``climb`` (m/s) a vertical wind, positive down through the disk as in a
climb (negative: descent, the air rising through the disk); together they are the free stream
of speed hypot(speed, climb) at the shaft tilt atan2(-climb, speed) of the placement (no
fuselage: the shaft stays vertical, so the hub's x axis stays along the flight path).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mbrotor.io.rotor_case import RotorCase, parse_rotor_case
from mbrotor.rotor.builder import Rotor, build_rotor
from mbrotor.rotor.record import azimuth
from mbrotor.rotor.trim_run import TrimOutcome, run_trim

HERE = Path(__file__).parent
HOVER = HERE / "hover.toml"
#: the three inflow models of the flight-mechanics comparison, as case-file names
MODELS = {
    "glauert": "glauert",
    "pitt_peters": "pitt-peters",
    "state_space_wake": "state-space-wake",
}
#: state-space wake settings of the study (0.5 s of wake age, 5 % R core) at 10 deg markers
STATE_SPACE = 'model = "state-space-wake"\nwake_age = 0.5\nmarker_spacing_deg = 10.0\n'


@dataclass(frozen=True)
class Condition:
    speed: float = 0.0  # m/s forward
    climb: float = 0.0  # m/s, air down through the disk positive
    model: str = "pitt_peters"  # a key of MODELS
    theta0_deg: float | None = None  # None: the case's
    theta1c_deg: float = 0.0
    theta1s_deg: float = 0.0
    trim: bool = True
    flap_hinge: float | None = None  # m; None: the case's (0.37)
    formulation: str = "hinge-coordinates"  # the rigid blades': or "stiff-beam" (the beam model)


def case_for(condition: Condition) -> RotorCase:
    """The rotor case of ``hover.toml`` edited to ``condition`` (module text)."""
    c = condition
    text = HOVER.read_text()
    wind = math.hypot(c.speed, c.climb)
    tilt = math.degrees(math.atan2(-c.climb, c.speed)) if wind > 0.0 else 0.0
    edits = {
        "wind_speed = 0.0": f"wind_speed = {wind!r}\nshaft_tilt_deg = {tilt!r}",
        'model = "pitt-peters"': (
            STATE_SPACE if c.model == "state_space_wake" else f'model = "{MODELS[c.model]}"'
        ),
        "theta1c_deg = 0.0": f"theta1c_deg = {c.theta1c_deg!r}",
        "theta1s_deg = 0.0": f"theta1s_deg = {c.theta1s_deg!r}",
    }
    if c.theta0_deg is not None:
        edits["theta0_deg = 8.0"] = f"theta0_deg = {c.theta0_deg!r}"
    if not c.trim:
        start = text.index("[trim]")
        text = text[:start] + text[text.index("[analysis]") :]
    if c.formulation != "hinge-coordinates":
        edits['formulation = "hinge-coordinates"'] = f'formulation = "{c.formulation}"'
    if c.flap_hinge is not None:
        edits["flap_hinge = 0.37"] = f"flap_hinge = {c.flap_hinge!r}"
    for old, new in edits.items():
        if old not in text:
            raise RuntimeError(f"{HOVER} no longer holds {old!r}")
        text = text.replace(old, new)
    return parse_rotor_case(text, HOVER)


@dataclass
class Point:
    """One solved condition: its case, rotor and outcome."""

    condition: Condition
    case: RotorCase
    rotor: Rotor
    outcome: TrimOutcome

    def keys(self) -> dict:
        """Controls, mean hub loads and flapping of the recorded revolution (deg, N, N m)."""
        controls = np.degrees(self.rotor.controls.controls.vector())
        out = dict(
            zip(("theta0_deg", "theta1c_deg", "theta1s_deg"), controls.tolist(), strict=True)
        )
        out["status"] = self.outcome.status
        if self.outcome.record is None:
            return out
        mean = self.outcome.record.mean_hub_loads()
        out |= {
            "thrust_N": float(mean[0]),
            "torque_Nm": float(mean[5]),
            "roll_moment_Nm": float(mean[3]),
            "pitch_moment_Nm": float(mean[4]),
        }
        out |= dict(zip(("beta0_deg", "beta1c_deg", "beta1s_deg"), self.flapping(), strict=True))
        if self.outcome.real_time is not None:
            out["real_time_ratio"] = self.outcome.real_time.whole
        out["revolutions"] = self.outcome.revolutions
        return out

    def flapping(self) -> list[float]:
        """beta0, beta1c, beta1s (deg) of blade 1 over the recorded revolution: the flap hinge
        angle (up positive) against the blade's azimuth."""
        a = self.outcome.record.arrays()
        index = flap_joint(self.rotor, 0)
        beta = a["pitch"][:, index]
        psi = azimuth(self.rotor, a["time"])
        w = a["step"] / a["step"].sum()
        harmonics = [np.sum(w * beta), 2 * np.sum(w * beta * np.cos(psi))]
        harmonics.append(2 * np.sum(w * beta * np.sin(psi)))
        return np.degrees(harmonics).tolist()


def flap_joint(rotor: Rotor, blade: int) -> int:
    """The index (in the model's revolute joints) of a blade's flap hinge."""
    return rotor.joints_of("flap")[blade]


def solve(condition: Condition, report=None) -> Point:
    """Build, settle, trim (or march at the controls) and record one condition."""
    case = case_for(condition)
    rotor = build_rotor(case.design, case.flight, case.inflow, case.controls)
    targets = case.targets if condition.trim else None
    outcome = run_trim(rotor, case.analysis, targets, case.trim_options, report, name=case.name)
    return Point(condition, case, rotor, outcome)
