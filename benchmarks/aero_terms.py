"""The aerodynamic hot path of the coupled HART II BL step: analytic against finite-difference
section-load Jacobians, alternating in one run, as ratios.

validation/hart2/bl.toml at its trimmed controls, 2 deg steps, Peters-He inflow. One
revolution is marched first (numba compiles, the start transient settles) and a few of its
converged steps are kept; at each of them the strip aerodynamics of all blades
(:class:`mbrotor.aeroelastic.strip.StripAeroGroup`) is timed as the Newton iteration calls it:

- ``beam_terms`` with the tangent (loads and their Jacobian; once per step),
- ``beam_terms`` without it (the residual; about three times per step),
- ``airloads`` (the converged step's loads, once per step for the inflow and the records),

with ``jacobian="analytic"`` (the exact chain rule, docs/theory/section_jacobian.md) and
``jacobian="forward"`` (12 perturbed copies of every station, the old path) alternated
``--repeats`` times (the machine is noisy). It prints the median wall per call, the
analytic/forward ratios, the cost of one step's aerodynamics (1 tangent + 3 residual +
1 airloads calls), where the analytic path's time goes (station kinematics, air velocity,
section loads and Jacobian, assembly), and how far the two Jacobians' matrices differ. With
``--revolutions N`` it also marches N revolutions with each Jacobian, alternating.

Run on an older tree (no ``jacobian`` switch) it times the one path it has, so that
``PYTHONPATH=OLD python benchmarks/aero_terms.py`` gives the "before" figures.

Usage: python benchmarks/aero_terms.py [--repeats 30] [--snapshots 6] [--revolutions 0]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import statistics
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # multithreaded BLAS thrashes on 2 cores

import numpy as np  # noqa: E402

from mbrotor.aeroelastic.controls import Controls  # noqa: E402
from mbrotor.io.rotor_case import load_rotor_case  # noqa: E402
from mbrotor.rotor.builder import build_rotor  # noqa: E402

CASE = Path(__file__).resolve().parents[1] / "validation" / "hart2" / "bl.toml"
TRIMMED = (3.776, 2.032, -0.788)  # deg, as benchmarks/coupled.py


def plant_and_snapshots(count: int):
    """The BL plant at 2 deg after one revolution, and ``count`` (state, motion, time) of
    converged steps spread over that revolution."""
    case = load_rotor_case(CASE)
    analysis = dataclasses.replace(case.analysis, azimuth_step=math.radians(2.0))
    controls = Controls(*(math.radians(v) for v in TRIMMED))
    rotor = build_rotor(case.design, case.flight, case.inflow, controls)
    plant = rotor.plant(analysis.steps_per_revolution, analysis.options)
    kept = []
    every = max(analysis.steps_per_revolution // count, 1)

    def observer(_plant, step, _loads, _airloads):
        if len(kept) < count and plant_steps[0] % every == 0:
            kept.append((step.state, step.motion, step.time))
        plant_steps[0] += 1

    plant_steps = [0]
    plant.step_observer = observer
    plant.revolution()
    plant.step_observer = None
    return plant, kept


def set_jacobian(group, kind: str | None) -> None:
    if kind is not None:
        for blade in group.blades:
            blade.jacobian = kind


def timed(call, snapshots) -> float:
    """Mean wall seconds of ``call(state, motion, time)`` over the snapshots."""
    start = time.perf_counter()
    for state, motion, t in snapshots:
        call(state, motion, t)
    return (time.perf_counter() - start) / len(snapshots)


def matrix_difference(group, model, snapshots) -> tuple[float, float]:
    """max |analytic - forward| / max |forward| of df/dq and of df/dv over the snapshots."""
    worst = [0.0, 0.0]
    for state, motion, t in snapshots:
        set_jacobian(group, "analytic")
        exact = group.beam_terms(model, state, motion, t, True)
        set_jacobian(group, "forward")
        differenced = group.beam_terms(model, state, motion, t, True)
        for k in (1, 2):
            a = np.stack([e[k] for e in exact])
            f = np.stack([d[k] for d in differenced])
            worst[k - 1] = max(worst[k - 1], float(np.abs(a - f).max() / np.abs(f).max()))
    set_jacobian(group, "analytic")
    return worst[0], worst[1]


def analytic_split(group, model, snapshots, repeats: int) -> dict[str, float]:
    """Mean wall seconds per tangent call of the analytic path's pieces."""
    from mbrotor.aeroelastic.stations import element_loads, stacked_kinematics
    from mbrotor.aeroelastic.strip import strip_loads_and_jacobian

    blade = group.blades[0]
    stations = [b.stations for b in group.blades]
    n_elements = [model.beams[b].n_elements for b in group.beams]
    parts = {"kinematics": 0.0, "air velocity": 0.0, "loads and Jacobian": 0.0, "assembly": 0.0}
    air = blade.air_velocity
    for _ in range(repeats):
        for state, motion, t in snapshots:
            t0 = time.perf_counter()
            kin = stacked_kinematics(model, stations, state, motion)
            t1 = time.perf_counter()
            air(np.concatenate([kin.position] * 4), t)
            t2 = time.perf_counter()
            sl, jac = strip_loads_and_jacobian(blade, group.geometry, kin, t)
            t3 = time.perf_counter()
            per_span = np.concatenate([sl.force, sl.moment_vector], axis=1)
            element_loads(stations, n_elements, per_span, jac)
            t4 = time.perf_counter()
            parts["kinematics"] += t1 - t0
            parts["air velocity"] += t2 - t1
            parts["loads and Jacobian"] += t3 - t2 - (t2 - t1)  # the air velocity is inside
            parts["assembly"] += t4 - t3
    count = repeats * len(snapshots)
    return {k: v / count for k, v in parts.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--snapshots", type=int, default=6)
    parser.add_argument("--revolutions", type=int, default=0)
    args = parser.parse_args()
    plant, snapshots = plant_and_snapshots(args.snapshots)
    model, group = plant.model, plant.aero
    switch = hasattr(group.blades[0], "jacobian")
    kinds = ("analytic", "forward") if switch else (None,)
    calls = {
        "tangent": lambda s, m, t: group.beam_terms(model, s, m, t, True),
        "residual": lambda s, m, t: group.beam_terms(model, s, m, t, False),
        "airloads": lambda s, m, t: group.airloads(model, s, m, t),
    }
    walls = {(k, c): [] for k in kinds for c in calls}
    for kind in kinds:  # warm both paths (compiles)
        set_jacobian(group, kind)
        for call in calls.values():
            timed(call, snapshots)
    for _ in range(args.repeats):
        for kind in kinds:
            set_jacobian(group, kind)
            for name, call in calls.items():
                walls[kind, name].append(timed(call, snapshots))
    median = {key: statistics.median(v) for key, v in walls.items()}
    n = sum(len(b.stations) for b in group.blades)
    print(f"HART II BL, Peters-He, 2 deg steps: {len(group.blades)} blades, {n} stations")
    print(f"load average {os.getloadavg()[0]:.2f}, {args.repeats} alternating repeats")
    print("median wall per call (ms):")
    for kind in kinds:
        label = kind or "this tree (one path)"
        row = ", ".join(f"{c} {1e3 * median[kind, c]:.3f}" for c in calls)
        step = median[kind, "tangent"] + 3 * median[kind, "residual"] + median[kind, "airloads"]
        print(f"  {label}: {row}; per step (1 + 3 + 1) {1e3 * step:.3f}")
    if switch:
        ratios = ", ".join(
            f"{c} {median['forward', c] / median['analytic', c]:.2f}x" for c in calls
        )
        step = {
            k: median[k, "tangent"] + 3 * median[k, "residual"] + median[k, "airloads"]
            for k in kinds
        }
        print(f"forward / analytic: {ratios}; per step {step['forward'] / step['analytic']:.2f}x")
        split = analytic_split(group, model, snapshots, max(args.repeats // 3, 1))
        total = sum(split.values())
        print(
            "analytic tangent call split: "
            + ", ".join(f"{k} {1e3 * v:.3f} ms ({100 * v / total:.0f} %)" for k, v in split.items())
        )
        dq, dv = matrix_difference(group, model, snapshots)
        print(
            f"analytic vs forward matrices, max difference / max entry: df/dq {dq:.1e}, "
            f"df/dv {dv:.1e}"
        )
    for _ in range(args.revolutions):
        for kind in kinds:
            set_jacobian(group, kind)
            start = time.perf_counter()
            plant.revolution()
            print(f"revolution, {kind or 'this tree'}: {time.perf_counter() - start:.2f} s")


if __name__ == "__main__":
    main()
