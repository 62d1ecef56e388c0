"""The ``[analysis]`` table of a rotor case: the azimuth step and scheme settings, the
settling, the recorded revolution's step, the periodic extrapolation and the linear map
(docs/case-format.md)."""

from __future__ import annotations

import math

from mbrotor.io.case_keys import Table, join
from mbrotor.rotor.description import RotorDesign
from mbrotor.rotor.linear_map import FRAMES
from mbrotor.rotor.trim_run import ROTOR_RESIDUAL_TOL, RotorAnalysis
from mbrotor.solvers.integrate import DynamicOptions, GeneralizedAlpha


def rotor_analysis(top: Table) -> RotorAnalysis:
    """The case's ``[analysis]`` table, every value checked."""
    t = top.table(
        "analysis",
        ("type", "azimuth_step_deg", "rho_inf", "residual_tol", "increment_tol", "max_iterations")
        + ("settle_revolutions", "record_azimuth_step_deg", "periodic_modes", "linear_map"),
        ("type", "azimuth_step_deg"),
    )
    t.string("type", choices=("trim",))
    step = whole_step(t, "azimuth_step_deg")
    options = DynamicOptions(
        scheme=GeneralizedAlpha(t.number("rho_inf", 0.6, minimum=0.0, maximum=1.0)),
        residual_tol=t.number("residual_tol", ROTOR_RESIDUAL_TOL, sign="positive"),
        increment_tol=t.number("increment_tol", 1e-6, sign="positive"),
        max_iterations=t.integer("max_iterations", 12, minimum=2, maximum=1000),
    )
    settle = t.integer("settle_revolutions", 2, minimum=0, maximum=1000)
    record = whole_step(t, "record_azimuth_step_deg") if t.has("record_azimuth_step_deg") else None
    modes = t.integer("periodic_modes", 0, minimum=0, maximum=8)
    if modes and settle < modes + 1:
        raise t.error(
            f"periodic_modes = {modes} needs settle_revolutions >= {modes + 1} (the "
            f"extrapolation takes {modes + 2} revolution-start states), got {settle}",
            t.key("periodic_modes"),
        )
    linear = t.string("linear_map", None, choices=FRAMES)
    return RotorAnalysis(step, options, settle, record, modes, linear)


def check_linear_map(top: Table, design: RotorDesign, flight) -> None:
    """``[analysis] linear_map`` needs the hinge-coordinate plant (mbrotor.rotor.linear_map);
    the rotating frame a rotor without gusts (the free stream is checked at the start)."""
    key = join(top.key("analysis"), "linear_map")
    if getattr(design.blade, "formulation", None) != "hinge-coordinates":
        raise top.error(
            "a linear map needs rigid blades in hinge coordinates ([blade] model = 'rigid', "
            "formulation = 'hinge-coordinates')",
            key,
        )
    if top.raw("analysis")["linear_map"] == "rotating" and flight.gusts:
        raise top.error(
            "a rotating-frame linear map needs a steady free stream: the case has gusts (use "
            "'blade-passage', or no gusts)",
            key,
        )


def whole_step(t: Table, key: str) -> float:
    """An azimuth step (deg in the file, rad returned) that divides the revolution."""
    step = t.number(key, sign="positive", maximum=30.0)
    steps = 360.0 / step
    if abs(steps - round(steps)) > 1e-9 * steps:
        raise t.error(f"360 / {key} must be a whole number of steps, got {steps:g}", t.key(key))
    return math.radians(step)
