"""A trimmed plant switched to a finer azimuth step for its recorded revolutions.

A free-wake trim marches at a coarse step (5 deg: the wake-age step is the time step), which
leaves two or three samples in a BVI pulse of M^2 Cn. :func:`refine_plant` switches a plant
between revolutions to another step without re-running the trim: the free wake is re-meshed
in age (:meth:`mbrotor.aeroelastic.wake_inflow.WakeInflow.refine`, docs/theory/free_wake.md
"Re-meshing in age"), the structure marches on at the new step from its state (the
generalized-alpha step size may change between steps), and ``transition`` revolutions let
the step change settle before the caller records. An inflow without a wake-age grid (the
finite-state models) takes the new step as it is; the others check it on their first step.
"""

from __future__ import annotations

import math

from mbrotor.rotor.trim import CoupledRotor


def steps_per_revolution(azimuth_step: float) -> int:
    """Whole steps in a revolution of ``azimuth_step`` (rad); a ValueError otherwise."""
    if not (math.isfinite(azimuth_step) and azimuth_step > 0.0):
        raise ValueError(f"the azimuth step must be a positive angle (rad), got {azimuth_step!r}")
    steps = 2.0 * math.pi / azimuth_step
    if abs(steps - round(steps)) > 1e-9 * steps:
        raise ValueError(
            f"360 deg / azimuth step must be a whole number of steps, got {steps:.6g} "
            f"({math.degrees(azimuth_step):.6g} deg)"
        )
    return round(steps)


def refine_plant(plant: CoupledRotor, azimuth_step: float, transition: int = 1) -> None:
    """March ``plant`` at ``azimuth_step`` (rad) from now on, its free wake (if any) re-meshed
    to it, then ``transition`` revolutions at the new step (module text). Between
    revolutions only; the plant's snapshots do not hold the step."""
    steps = steps_per_revolution(azimuth_step)
    if transition < 0:
        raise ValueError(f"transition revolutions must be >= 0, got {transition!r}")
    refine = getattr(plant.inflow, "refine", None)
    if refine is not None:
        refine(azimuth_step, plant.airloads())
    plant.steps = steps
    for _ in range(transition):
        plant.revolution()
