"""Real-time ratio of the UH-60-like articulated rotor (validation/uh60/hover.toml, rigid blades,
5 deg steps) marched at its hover trim controls with each inflow model: wall time of a step over
the simulated time of the step (the median over the steps, and the whole run's ratio), and a
profile of where a step's time goes. The blades in hinge coordinates (the case's formulation)
and, for comparison in the same run, as stiff beams in the multibody model; ``--steps`` sets
the steps per revolution (the hinge coordinates' results move by < 0.01 % from 72 to 36).

Goals of issue 15 (2-core machine): real-time ratio <= 0.05 with Pitt-Peters and <= 1.0 with the
state-space wake; the published MATLAB/Simulink simulation reports 0.14 (Glauert), 0.15
(Pitt-Peters) and 8.65 (its state-space free wake).

Usage: python benchmarks/uh60_rtr.py [--seconds 5] [--models glauert pitt_peters state_space_wake]
       [--formulations hinge-coordinates stiff-beam] [--steps 72] [--profile]
"""

from __future__ import annotations

import argparse
import cProfile
import math
import os
import pstats
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # multithreaded BLAS thrashes on 2 cores

from mbrotor.rotor.builder import build_rotor  # noqa: E402
from mbrotor.rotor.description import RIGID_FORMULATIONS  # noqa: E402
from validation.uh60.cases import HOVER_THETA0  # noqa: E402
from validation.uh60.rotor import MODELS, Condition, case_for  # noqa: E402


def march(model: str, formulation: str, seconds: float, steps: int | None, profile: bool = False):
    condition = Condition(theta0_deg=HOVER_THETA0, trim=False, model=model, formulation=formulation)
    loaded = case_for(condition)
    rotor = build_rotor(loaded.design, loaded.flight, loaded.inflow, loaded.controls)
    steps = steps or loaded.analysis.steps_per_revolution
    plant = rotor.plant(steps, loaded.analysis.options)
    plant.revolution()  # warm-up (compiles, settles)
    plant.step_wall.clear()
    plant.step_simulated.clear()
    revolutions = max(1, math.ceil(seconds * loaded.design.speed / (2.0 * math.pi)))
    profiler = cProfile.Profile() if profile else None
    start = time.perf_counter()
    if profiler:
        profiler.enable()
    for _ in range(revolutions):
        plant.revolution()
    if profiler:
        profiler.disable()
        pstats.Stats(profiler).sort_stats("tottime").print_stats(12)
    wall = time.perf_counter() - start
    unknowns = (
        4 * loaded.design.n_blades if formulation == "hinge-coordinates" else rotor.model.n_dof
    )
    return plant.real_time, wall, unknowns, steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="simulated seconds per model")
    parser.add_argument("--models", nargs="+", default=list(MODELS), choices=list(MODELS))
    parser.add_argument("--formulations", nargs="+", default=list(RIGID_FORMULATIONS[::-1]),
                        choices=list(RIGID_FORMULATIONS))  # fmt: skip
    parser.add_argument("--steps", type=int, default=None, help="steps per revolution")
    parser.add_argument("--profile", action="store_true")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    medians = {}
    for formulation in args.formulations:
        for model in args.models:
            ratio, wall, dofs, steps = march(
                model, formulation, args.seconds, args.steps, args.profile
            )
            medians[formulation, model] = ratio.median
            print(
                f"{formulation:17s} {model:18s} real-time ratio: median {ratio.median:.3f}, "
                f"whole {ratio.whole:.3f} ({ratio.steps} steps at {360 / steps:g} deg, "
                f"{wall:.1f} s wall, {dofs} unknowns)"
            )
    for model in args.models:
        if all((f, model) in medians for f in RIGID_FORMULATIONS):
            gain = medians["stiff-beam", model] / medians["hinge-coordinates", model]
            print(f"{model}: the hinge coordinates march {gain:.1f} x faster (median ratio)")


if __name__ == "__main__":
    main()
