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
``--repeats`` times (the machine is noisy). It prints the median wall and CPU time per call
(CPU time is the steadier figure on a loaded machine), the analytic/forward ratios, the cost
of one step's aerodynamics (1 tangent + 3 residual + 1 airloads calls, the BL step before
the predictor of D12a; with it about 1 + 1 + 1), where the analytic path's CPU time goes
(station kinematics, air velocity, section loads and Jacobian, assembly), and how far the
two Jacobians' matrices differ. With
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


def timed(call, snapshots) -> tuple[float, float]:
    """Mean (wall, CPU) seconds of ``call(state, motion, time)`` over the snapshots."""
    start, cpu = time.perf_counter(), time.process_time()
    for state, motion, t in snapshots:
        call(state, motion, t)
    count = len(snapshots)
    return (time.perf_counter() - start) / count, (time.process_time() - cpu) / count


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
    """Mean CPU seconds per tangent call of the analytic path's pieces, as
    StripAeroGroup.beam_terms and strip_loads_and_jacobian chain them."""
    from aero.sections import section_loads_and_jacobian
    from mbrotor.aeroelastic.stations import element_loads, stacked_kinematics

    blade, g = group.blades[0], group.geometry
    stations = [b.stations for b in group.blades]
    n_elements = [model.beams[b].n_elements for b in group.beams]
    parts = dict.fromkeys(("kinematics", "air velocity", "loads and Jacobian", "assembly"), 0.0)
    for _ in range(repeats):
        for state, motion, t in snapshots:
            t0 = time.process_time()
            kin = stacked_kinematics(model, stations, state, motion)
            t1 = time.process_time()
            n, h = len(kin.position), 1e-6 * max(float(np.abs(kin.position).max()), 1.0)
            shifted = [kin.position] + [kin.position + h * axis for axis in np.eye(3)]
            air = blade.air_velocity(np.concatenate(shifted), t)
            gradient = np.transpose((air[n:].reshape(3, n, 3) - air[:n]) / h, (1, 2, 0))
            t2 = time.process_time()
            sl, jac = section_loads_and_jacobian(
                kin.frame, kin.velocity, kin.angular_velocity, air[:n], gradient, g.chord,
                g.offset, g.airfoils[0], blade.air, validate=False, **blade.options,
            )  # fmt: skip
            t3 = time.process_time()
            per_span = np.concatenate([sl.force, sl.moment_vector], axis=1)
            element_loads(stations, n_elements, per_span, jac)
            t4 = time.process_time()
            for key, dt in zip(parts, (t1 - t0, t2 - t1, t3 - t2, t4 - t3), strict=True):
                parts[key] += dt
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
    cpus = {(k, c): [] for k in kinds for c in calls}
    for kind in kinds:  # warm both paths (compiles)
        set_jacobian(group, kind)
        for call in calls.values():
            timed(call, snapshots)
    for _ in range(args.repeats):
        for kind in kinds:
            set_jacobian(group, kind)
            for name, call in calls.items():
                wall, cpu = timed(call, snapshots)
                walls[kind, name].append(wall)
                cpus[kind, name].append(cpu)
    n = sum(len(b.stations) for b in group.blades)
    print(f"HART II BL, Peters-He, 2 deg steps: {len(group.blades)} blades, {n} stations")
    print(f"load average {os.getloadavg()[0]:.2f}, {args.repeats} alternating repeats")
    for label, times in (("wall", walls), ("CPU", cpus)):
        median = {key: statistics.median(v) for key, v in times.items()}
        step = {  # one step of the BL march: 1 matrix, 3 residuals, 1 airloads
            k: median[k, "tangent"] + 3 * median[k, "residual"] + median[k, "airloads"]
            for k in kinds
        }
        print(f"median {label} per call (ms):")
        for kind in kinds:
            row = ", ".join(f"{c} {1e3 * median[kind, c]:.3f}" for c in calls)
            print(f"  {kind or 'this tree (one path)'}: {row}; per step {1e3 * step[kind]:.3f}")
        if switch:
            ratios = ", ".join(
                f"{c} {median['forward', c] / median['analytic', c]:.2f}x" for c in calls
            )
            ratio = step["forward"] / step["analytic"]
            print(f"  forward / analytic: {ratios}; per step {ratio:.2f}x")
    if switch:
        split = analytic_split(group, model, snapshots, max(args.repeats // 3, 1))
        total = sum(split.values())
        print(
            "analytic tangent call, CPU split: "
            + ", ".join(f"{k} {1e3 * v:.3f} ms ({100 * v / total:.0f} %)" for k, v in split.items())
        )
        dq, dv = matrix_difference(group, model, snapshots)
        print(
            f"analytic vs forward matrices, max difference / max entry: df/dq {dq:.1e}, "
            f"df/dv {dv:.1e}"
        )
    counts = {True: 0, False: 0}
    beam_terms = group.beam_terms

    def counted(model, state, motion, t, tangent):
        counts[bool(tangent)] += 1
        return beam_terms(model, state, motion, t, tangent)

    group.beam_terms = counted
    for _ in range(args.revolutions):
        for kind in kinds:
            set_jacobian(group, kind)
            counts[True] = counts[False] = 0
            start, cpu = time.perf_counter(), time.process_time()
            plant.revolution()
            wall, cpu = time.perf_counter() - start, time.process_time() - cpu
            steps = len(plant.last.time)
            print(
                f"revolution, {kind or 'this tree'}: {wall:.2f} s wall, {cpu:.2f} s CPU; per "
                f"step {counts[True] / steps:.2f} tangent and {counts[False] / steps:.2f} "
                "residual calls"
            )
    group.beam_terms = beam_terms


if __name__ == "__main__":
    main()
