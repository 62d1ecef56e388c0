"""A trim run of a built rotor: settle, trim to the targets and record one revolution of the trimmed
rotor (:class:`TrimOutcome`).

Sequence: march ``settle_revolutions`` at the case's controls (with ``periodic_modes``, the
last ones extrapolated to the periodic state, :mod:`mbrotor.rotor.periodic`), trim to the targets
(:func:`mbrotor.rotor.trim.trim_revolution`; without targets the controls stay as given), then
march one more revolution recording every step (:class:`mbrotor.rotor.record.TrimRecord`); a
recorded revolution that leaves the tolerances is trimmed on (at most ``MAX_RETRIMS`` recorded
revolutions). With a record step of its own (``RotorAnalysis.record_step``) the plant switches
to it before the first recorded revolution (a free wake re-meshed in age) and marches one
transition revolution at it; a retrim then goes on at that step. With ``linear_map`` the
recorded state is linearized at the end (:mod:`mbrotor.rotor.linear_map`, the modes in
``TrimOutcome.linear``).

Checkpoint and restart: the run advances one revolution at a time from an explicit state,
:class:`TrimRunState` (its stage, counters, the trim's :class:`mbrotor.rotor.trim.TrimProgress`
and history) beside the plant's :class:`mbrotor.rotor.trim.PlantState`. After every
revolution both are pickled (:func:`encode_checkpoint`), handed to the ``checkpoint``
callback, and the run goes on from the DECODED copy: an uninterrupted run and one resumed
from any of its checkpoints (``resume=``) continue from the same objects, bit for bit.
"""

from __future__ import annotations

import math
import pickle
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from mbrotor.aeroelastic.marching_state import flatten
from mbrotor.rotor.builder import Rotor
from mbrotor.rotor.linear_map import LinearModes, linear_map, linear_map_problem, modes_of
from mbrotor.rotor.periodic import (
    ROTATION_BLOCK,
    extrapolable,
    extrapolate,
    plant_vector,
    set_plant_vector,
)
from mbrotor.rotor.record import TrimRecord, record_revolution
from mbrotor.rotor.step_refinement import refine_plant, steps_per_revolution
from mbrotor.rotor.trim import (
    CoupledRotor,
    PlantState,
    RealTime,
    TrimError,
    TrimOptions,
    TrimProgress,
    TrimResult,
    TrimTargets,
    start_trim,
    trim_revolution,
    within_tolerance,
)
from mbrotor.solvers.integrate import DynamicOptions, DynamicsError
from mbrotor.solvers.interrupt import is_interrupt
from mbrotor.solvers.linearize import SteadyStateError

MAX_RETRIMS = 3  # recorded revolutions tried: one that leaves the tolerances is trimmed on
PICKLE_PROTOCOL = 5


# Newton's residual tolerance of rotor marches, relative to the largest element force (the
# centrifugal force at a blade root): 3e-6 of it moves the BL hub loads by 1e-8 of the thrust,
# and with the predictor (D12a) a 2 deg step converges in two iterations instead of five
ROTOR_RESIDUAL_TOL = 3e-6


@dataclass(frozen=True)
class RotorAnalysis:
    """Azimuth step (rad), scheme settings, how many revolutions to march before trim, the
    step of the recorded revolution (None: the trim's step), and how many slow modes the end
    of the settling removes by extrapolating to the periodic state (0: none; needs
    ``settle_revolutions`` >= ``periodic_modes`` + 1)."""

    azimuth_step: float
    options: DynamicOptions
    settle_revolutions: int
    record_step: float | None = None
    periodic_modes: int = 0  # modes the settling extrapolates away (mbrotor.rotor.periodic)
    linear_map: str | None = None  # at the end, the linear map in this frame (None: none)

    @property
    def steps_per_revolution(self) -> int:
        return round(2.0 * math.pi / self.azimuth_step)

    @property
    def record_steps_per_revolution(self) -> int:
        return steps_per_revolution(self.record_step or self.azimuth_step)

    @property
    def refines(self) -> bool:
        """Whether the recorded revolution marches at a step of its own."""
        return self.record_steps_per_revolution != self.steps_per_revolution


@dataclass
class TrimOutcome:
    """How a trim run ended: ``status`` complete, failed or interrupted, with what it has."""

    status: str  # complete | failed | interrupted (| running: a checkpoint of a live run)
    message: str
    result: TrimResult | None
    record: TrimRecord | None
    history: list
    revolutions: int
    wall_s: float
    whole_revolutions: bool = True  # False: stopped inside a revolution (a second Ctrl-C)
    real_time: RealTime | None = None  # of the steps marched
    checkpoint: bytes | None = None  # the last whole revolution's (encode_checkpoint)
    autorotation: object | None = None  # an autorotation trim's AutorotationResult
    linear: LinearModes | None = None  # the recorded state's linear map, when asked for


@dataclass
class TrimRunState:
    """Where a trim run stands between two revolutions (module text): ``stage`` settle, trim
    or record; ``settled`` revolutions marched at the case's controls; the trim under way
    (``trim``, None outside one) and the last one's ``result``; ``records`` recorded
    revolutions so far; the trim ``history`` (controls, loads) of every update; ``wall_s`` the
    wall time of earlier sessions of a resumed run."""

    stage: str = "settle"  # settle, trim, transition (to the record step) or record
    settled: int = 0
    trim: TrimProgress | None = None
    result: TrimResult | None = None
    records: int = 0
    history: list = field(default_factory=list)
    wall_s: float = 0.0
    refined: bool = False  # the plant marches at the record step (its wake re-meshed to it)
    iterates: list = field(default_factory=list)  # settling: revolution-start states


@dataclass
class TrimCheckpoint:
    """What a checkpoint holds: the plant's state and the run's."""

    plant: PlantState
    run: TrimRunState


def encode_checkpoint(checkpoint: TrimCheckpoint) -> bytes:
    """The checkpoint as bytes (pickle: a restart file of this mbrotor version, for this
    machine's own runs; never load one from an untrusted source)."""
    return pickle.dumps(checkpoint, protocol=PICKLE_PROTOCOL)


def decode_checkpoint(data: bytes) -> TrimCheckpoint:
    """The :class:`TrimCheckpoint` of :func:`encode_checkpoint`'s bytes; ValueError if they
    hold something else."""
    try:
        checkpoint = pickle.loads(bytes(data))
    except Exception as exc:  # noqa: BLE001 - any unpickling failure is a damaged checkpoint
        raise ValueError(
            f"the checkpoint cannot be decoded ({type(exc).__name__}: {exc})"
        ) from None
    if not isinstance(checkpoint, TrimCheckpoint):
        raise ValueError(f"the checkpoint holds a {type(checkpoint).__name__}, not a trim's")
    return checkpoint


def run_trim(
    rotor: Rotor,
    analysis: RotorAnalysis,
    targets: TrimTargets | None,
    options: TrimOptions,
    report: Callable[[str], None] | None = None,
    stop_requested: Callable[[], bool] | None = None,
    name: str = "rotor",
    checkpoint: Callable[[TrimOutcome], None] | None = None,
    resume: TrimCheckpoint | None = None,
) -> TrimOutcome:
    """Settle, trim and record (module text). ``report`` receives a progress line per
    revolution; ``checkpoint`` a provisional outcome after every revolution (status
    "running", the trim history so far, the encoded checkpoint), for a file that a killed
    run leaves behind; when ``stop_requested()`` turns true the run stops after the
    revolution in hand (status "interrupted", the history so far). A KeyboardInterrupt stops
    at once (status "interrupted" as well). ``resume``: a decoded checkpoint of a run of the
    same rotor, analysis, targets and options, taken on from there."""
    start = _time.perf_counter()
    say = report or (lambda text: None)
    plant = None
    run = resume.run if resume is not None else TrimRunState()
    earlier = run.wall_s  # wall time of the sessions before this one
    last = None  # the encoded checkpoint of the last whole revolution

    def outcome(status, message, result=None, record=None, whole=True, linear=None):
        wall = earlier + _time.perf_counter() - start
        real_time = None if plant is None else plant.real_time
        marched = 0 if plant is None else plant.revolutions
        return TrimOutcome(
            status,
            message,
            result,
            record,
            list(run.history),
            marched,
            wall,
            whole,
            real_time,
            last,
            linear=linear,
        )

    say(f"{name}: steady rotating start, {analysis.steps_per_revolution} steps/rev")
    try:
        plant = rotor.plant(analysis.steps_per_revolution, analysis.options)
    except SteadyStateError as exc:
        return outcome("failed", f"steady rotating start: {exc}")
    problem = analysis.linear_map and linear_map_problem(plant, analysis.linear_map, False)
    if problem:  # before marching; the controls are known when trimmed
        return outcome("failed", f"linear map: {problem}")
    limit = options.max_revolutions + analysis.settle_revolutions + 1 + analysis.refines
    if resume is not None:
        plant.resume_state(resume.plant)
        if run.refined:  # the checkpointed wake is re-meshed already; the step is not in it
            plant.steps = analysis.record_steps_per_revolution
        say(f"{name}: resumed after revolution {plant.revolutions}")
    elif analysis.settle_revolutions == 0:
        _next_stage(run, plant, targets, options, analysis, say)
    elif analysis.periodic_modes:
        why = extrapolable(plant)
        if why:
            say(f"{name}: no periodic extrapolation: {why}")
        else:
            run.iterates = [plant_vector(plant)]
    try:
        while True:
            record = None
            if run.stage == "record":
                record = record_revolution(plant, rotor)
            else:
                plant.revolution()
            mean, controls = plant.last.mean(), np.degrees(plant.controls.vector())
            if _advance(run, plant, rotor, mean, record, analysis, targets, options, say):
                if not analysis.linear_map:
                    return outcome("complete", "", run.result, record)
                problem = linear_map_problem(plant, analysis.linear_map)
                if problem:
                    message = f"trimmed, but no linear map: {problem}"
                    return outcome("failed", message, run.result, record)
                return outcome(
                    "complete", "", run.result, record, linear=_linear(plant, analysis, say)
                )
            run.wall_s = earlier + _time.perf_counter() - start
            last = encode_checkpoint(TrimCheckpoint(plant.checkpoint_state(), run))
            saved = decode_checkpoint(last)  # go on from what was written (module text)
            run = saved.run
            plant.resume_state(saved.plant)
            if checkpoint is not None:
                done = f"{plant.revolutions} revolutions marched"
                checkpoint(outcome("running", done))
            say(
                f"rev {plant.revolutions}/{limit} (at most): T {mean[0]:.1f} N, roll "
                f"{mean[1]:.1f}, pitch {mean[2]:.1f} N m; theta0 {controls[0]:.3f}, theta1c "
                f"{controls[1]:.3f}, theta1s {controls[2]:.3f} deg; "
                f"{earlier + _time.perf_counter() - start:.0f} s"
            )
            if stop_requested is not None and stop_requested():
                message = f"stopped on request after {plant.revolutions} revolutions"
                return outcome("interrupted", message)
    except TrimError as exc:
        return outcome("failed", str(exc))
    except DynamicsError as exc:  # a diverging solution: the diagnosis, what was written
        return outcome(
            "failed", f"the solution failed after {plant.revolutions} revolutions: {exc}"
        )
    except (KeyboardInterrupt, SystemError) as exc:
        if not is_interrupt(exc):
            raise
        return outcome(
            "interrupted", f"interrupted inside revolution {plant.revolutions + 1}", whole=False
        )


def _linear(plant, analysis: RotorAnalysis, say) -> LinearModes:
    """The linear map of the recorded state (:mod:`mbrotor.rotor.linear_map`) and its modes."""
    tick = _time.perf_counter()
    size = flatten(plant.map_groups()).size
    say(f"linear map ({analysis.linear_map}) of {size} states")
    found = linear_map(plant, analysis.linear_map, report=say)
    return modes_of(found, wall_s=_time.perf_counter() - tick)


def _to_periodic_state(run: TrimRunState, plant: CoupledRotor, say) -> None:
    """The end of the settling: the plant put at the periodic state extrapolated from the
    settling's revolution-start states (:func:`mbrotor.rotor.periodic.extrapolate`)."""
    result = extrapolate(run.iterates, ROTATION_BLOCK)
    run.iterates = []
    rates = ", ".join(
        f"{abs(z):.3f} at {abs(np.angle(z)) / (2.0 * math.pi):.3f}/rev"
        for z in result.eigenvalues
        if z.imag >= 0.0
    )
    if result.blocks is None:
        say(f"periodic extrapolation refused ({result.reason}); modes per revolution: {rates}")
        return
    set_plant_vector(plant, result.blocks)
    say(f"periodic extrapolation: removed modes (per revolution) {rates}")


def _next_stage(run: TrimRunState, plant: CoupledRotor, targets, options, analysis, say) -> None:
    """From settling (or a recorded revolution off the tolerances) to the trim, or without
    targets to the recorded revolution."""
    if targets is None:
        run.stage = "record"
        _to_record_step(run, plant, analysis, say)
        return
    sensitivity = None if run.result is None else run.result.sensitivity
    run.stage, run.trim = "trim", start_trim(plant, options, sensitivity)


def _to_record_step(run: TrimRunState, plant: CoupledRotor, analysis, say) -> None:
    """Before the first recorded revolution: the plant switched to the record step (its free
    wake re-meshed in age, :func:`mbrotor.rotor.step_refinement.refine_plant`) and one
    transition revolution marched at it before recording."""
    if run.refined or not analysis.refines:
        return
    refine_plant(plant, analysis.record_step, transition=0)
    run.refined, run.stage = True, "transition"
    say(f"recording at {math.degrees(analysis.record_step):g} deg: one transition revolution")


def _advance(run, plant, rotor, mean, record, analysis, targets, options, say) -> bool:
    """Take the run on by the revolution just marched (``record`` when it was recorded);
    True when the run is complete."""
    if run.stage == "settle":
        run.settled += 1
        if run.iterates:
            run.iterates = (run.iterates + [plant_vector(plant)])[-(analysis.periodic_modes + 2) :]
        if run.settled >= analysis.settle_revolutions:
            if run.iterates:
                _to_periodic_state(run, plant, say)
            _next_stage(run, plant, targets, options, analysis, say)
        return False
    if run.stage == "trim":
        result = trim_revolution(plant, run.trim, mean, targets, options, run.history)
        if result is not None:
            run.stage, run.trim, run.result = "record", None, result
            _to_record_step(run, plant, analysis, say)
        return False
    if run.stage == "transition":
        run.stage = "record"
        return False
    run.records += 1
    if targets is None or within_tolerance(record.mean_loads(), targets, options):
        return True
    if run.records >= MAX_RETRIMS:
        raise TrimError("the trimmed rotor does not stay within the tolerances", run.history)
    say("the recorded revolution left the tolerances: trimming on")
    _next_stage(run, plant, targets, options, analysis, say)
    return False
