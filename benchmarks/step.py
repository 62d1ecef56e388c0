"""Wall time per time step of a HART II-sized structural model.

Four blades of 10 cubic elements each (2 m radius, pitch bearing at 0.075 m, 2.5 deg
precone), each joined to a hub arm by a revolute pitch bearing with a torsional spring, the
arms rigidly connected to a hub node driven at 109 rad/s. Uniform representative sections
(not the HART II properties). Steps of 1 deg azimuth with generalized-alpha (rho_inf 0.8)
after a warm-up revolution; prints the median time per step, Newton iterations per step
and the split of one evaluation: residual + matrix, residual alone, their beam kernels and
joints, one LU and one solve. ``--compare`` alternates the fused assembly (issue 19) with
the element-block path it replaced (``Model.reference_assembly``) in rounds of a quarter of
the run each and prints the ratio of the median step times.

``--rotor-tolerances``: Newton's tolerances of rotor marches (residual 3e-6 of the largest
element force, ``mbrotor.rotor.trim_run.ROTOR_RESIDUAL_TOL``, increments 1e-6) instead of the
generalized-alpha defaults (1e-8, 1e-8).

Usage: python benchmarks/step.py [--revolutions N] [--compare] [--rotor-tolerances]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from aero.airfoil import LinearAirfoil
from aero.inflow import UniformMomentum
from aero.sections import AirData
from mbrotor.aeroelastic.controls import Controls
from mbrotor.model.section_table import SectionTable
from mbrotor.model.system import Model
from mbrotor.rotor.builder import build_rotor
from mbrotor.rotor.description import (
    BladeAero,
    ElasticBlade,
    FlightCondition,
    PrescribedSpeed,
    RotorDesign,
)
from mbrotor.rotor.hubs import HingelessHub
from mbrotor.rotor.trim_run import ROTOR_RESIDUAL_TOL
from mbrotor.solvers.integrate import (
    DynamicOptions,
    GeneralizedAlpha,
    initial_conditions,
    integrate,
)

OMEGA = 109.0
RADIUS, BEARING, PRECONE = 2.0, 0.075, np.radians(2.5)
N_BLADES, N_ELEMENTS = 4, 10
SECTION = {
    "EA": 1.1e7,
    "GA2": 3e6,
    "GA3": 3e6,
    "GJ": 150.0,
    "EI2": 200.0,
    "EI3": 4000.0,
    "m": 0.6,
    "i22": 1e-5,
    "i33": 7e-4,
}


def hart2_sized_model() -> Model:
    """The structure of a rotor from the one rotor builder (its strip aerodynamics left
    out of the timed model)."""
    design = RotorDesign(
        n_blades=N_BLADES,
        radius=RADIUS,
        hub=HingelessHub(BEARING, 500.0, 0.1, PRECONE),
        blade=ElasticBlade(SectionTable.from_constant_values(SECTION), N_ELEMENTS, 3),
        aero=BladeAero(0.44, 0.121, ((0.44, LinearAirfoil()),), 2),
        shaft=PrescribedSpeed(OMEGA),
    )
    flight = FlightCondition(0.0, AirData(1.2, 340.0))
    model = build_rotor(design, flight, UniformMomentum(), Controls(np.radians(4.0))).model
    model.beam_loads, model.load_groups = [], []  # structure only
    return model


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--revolutions", type=float, default=1.0)
    parser.add_argument(
        "--compare",
        action="store_true",
        help="alternate the fused assembly with the element-block path it replaced "
        "(Model.reference_assembly) in one sitting and print the ratios",
    )
    parser.add_argument("--rotor-tolerances", action="store_true")
    args = parser.parse_args()
    model = hart2_sized_model()
    dt = np.radians(1.0) / OMEGA
    opts = DynamicOptions(scheme=GeneralizedAlpha(0.8))
    if args.rotor_tolerances:
        opts = DynamicOptions(opts.scheme, residual_tol=ROTOR_RESIDUAL_TOL, increment_tol=1e-6)
    # start in rigid rotation at OMEGA; the first revolution is the warm-up (JIT, transient)
    spin = np.array([0.0, 0.0, OMEGA])
    velocity = np.zeros((model.n_nodes, 6))
    velocity[:, :3] = np.cross(spin, model.positions)
    velocity[:, 3:] = spin
    start = initial_conditions(model, velocity=velocity)
    state = integrate(model, 2 * np.pi / OMEGA, dt, opts, initial=start)
    paths = (False, True) if args.compare else (False,)
    rounds = 4 if args.compare else 1  # alternate paths in short rounds (a noisy machine)
    span = args.revolutions * 2 * np.pi / OMEGA / rounds
    runs = {flag: {"steps": [], "cpu": [], "iterations": [], "factorizations": 0} for flag in paths}
    ends = {}
    for _ in range(rounds):
        for flag in paths:
            model.reference_assembly = flag
            ends[flag] = _timed_march(model, state, state.time + span, dt, opts, runs[flag])
    model.reference_assembly = False
    print(
        f"HART II-sized model: {model.n_nodes} nodes, {model.n_dof} unknowns "
        f"({model.n_multipliers} multipliers), 1 deg steps at {OMEGA} rad/s"
    )
    medians = {}
    for flag in paths:
        run = runs[flag]
        steps, cpu = np.array(run["steps"]), np.array(run["cpu"])
        medians[flag] = float(np.median(cpu))
        split = _split(model, state, flag)
        name = "element-block path (reference)" if flag else "fused path"
        print(f"{name}:")
        print(
            f"  time per step  median {np.median(steps) * 1e3:7.2f} ms wall "
            f"(min {steps.min() * 1e3:.2f}), {medians[flag] * 1e3:.2f} ms CPU "
            f"(min {cpu.min() * 1e3:.2f}) over {steps.size} steps"
        )
        print(
            f"  Newton iterations per step  median {np.median(run['iterations']):.0f}, "
            f"mean {np.mean(run['iterations']):.2f}; LU factorizations per step "
            f"{run['factorizations'] / len(run['iterations']):.2f}"
        )
        print(
            f"  one residual + matrix {split['terms'] * 1e3:.3f} ms (beam kernels "
            f"{split['beam_terms'] * 1e3:.3f}, joints {split['joint_terms'] * 1e3:.3f}); "
            f"one residual alone {split['residual'] * 1e3:.3f} ms (beam kernels "
            f"{split['beam_residual'] * 1e3:.3f}, joints {split['joint_residual'] * 1e3:.3f})"
        )
        print(
            f"  one LU {split['lu'] * 1e3:.3f} ms, one solve {split['solve'] * 1e3:.3f} ms "
            "(the same in both paths)"
        )
    if args.compare:
        state_new, state_ref = ends[False].state, ends[True].state
        drift = float(np.max(np.abs(state_new.u - state_ref.u)) / np.max(np.abs(state_ref.u)))
        print(
            f"fused / reference CPU time per step: {medians[False] / medians[True]:.2f}; "
            f"last round's end states differ by {drift:.1e} (max |du| / max |u|)"
        )


def _timed_march(model, state, t_end, dt, opts, run):
    """March from ``state`` to ``t_end`` recording step times, Newton iterations and LU
    factorizations into ``run``; returns the end state."""
    import mbrotor.solvers.integrate as integ

    original = integ._try_step
    assembler = model.assembler
    factorize = assembler.factorize
    last = [0.0, 0.0]

    def counting(*a, **k):
        out = original(*a, **k)
        run["iterations"].append(out[1])
        return out

    def counting_factorize(*a, **k):
        run["factorizations"] += 1
        return factorize(*a, **k)

    def timer(step):
        now, cpu = time.perf_counter(), time.thread_time()
        run["steps"].append(now - last[0])
        run["cpu"].append(cpu - last[1])
        last[0], last[1] = now, cpu

    integ._try_step = counting
    assembler.factorize = counting_factorize
    try:
        last[0], last[1] = time.perf_counter(), time.thread_time()
        return integrate(model, t_end, dt, opts, initial=state, on_step=timer)
    finally:
        integ._try_step = original
        del assembler.factorize


def _split(model, state, reference, repeat=40):
    """Median CPU times (this thread's, robust on a shared machine) of the parts of one
    step's evaluations on one path."""

    def median(func):
        func()
        out = []
        for _ in range(repeat):
            t0 = time.thread_time()
            for _ in range(5):
                func()
            out.append((time.thread_time() - t0) / 5)
        return float(np.median(out))

    s, m, t = state.state, state.motion, state.time
    model.reference_assembly = reference
    transform = np.tile(np.eye(3), (model.n_nodes, 1, 1))
    factors = (2e3, 4e7, 1.0, transform)
    omega = np.ascontiguousarray(m.velocity[:, 3:])
    acc, alpha = (
        np.ascontiguousarray(m.acceleration[:, :3]),
        np.ascontiguousarray(m.acceleration[:, 3:]),
    )
    batches = model._beam_batches()

    def beams(tangent):
        for batch in batches:
            if reference:
                batch.elastic_forces(s.u, s.c, tangent)
                batch.inertial_forces(s.c, omega, acc, alpha, tangent)
            else:
                batch.dynamic_forces(
                    s.u, s.c, m.velocity, m.acceleration, (1.0, 2e3, 4e7), transform, tangent
                )

    def joints(tangent):
        model._joint_blocks(s, omega, t, 2e3, transform, None, 1.0, 1.0, tangent)

    terms = model.dynamic_terms(s, m, *factors, time=t)
    lu = model.assembler.factorize(terms.matrix)
    out = {
        "terms": median(lambda: model.dynamic_terms(s, m, *factors, time=t)),
        "residual": median(lambda: model.dynamic_residual(s, m, t, terms.constraint_scale)),
        "beam_terms": median(lambda: beams(True)),
        "beam_residual": median(lambda: beams(False)),
        "joint_terms": median(lambda: joints(True)),
        "joint_residual": median(lambda: joints(False)),
        "lu": median(lambda: model.assembler.factorize(terms.matrix)),
        "solve": median(lambda: lu.solve(terms.residual)),
    }
    model.reference_assembly = False
    return out


if __name__ == "__main__":
    main()
