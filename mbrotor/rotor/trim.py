"""A coupled rotor marched revolution by revolution, and its trim to hub-load targets.

:class:`CoupledRotor` is the plant: a model whose blades carry strip aerodynamics
(:class:`mbrotor.aeroelastic.strip.StripAeroGroup`) in the air velocity of an inflow model or
free wake, fed after each converged step with the blades' loads at that step, its
pitch bearings reading a shared :class:`mbrotor.aeroelastic.controls.ControlInput`. One call of
:meth:`CoupledRotor.revolution` marches one revolution with the structure (the inflow states
advanced once per step) and returns the revolution-mean hub loads (thrust, rolling and
pitching moment, HART II signs).

:func:`trim` is a wind-tunnel trim of (theta0, theta1c, theta1s) to targets of thrust, rolling and
pitching moment, updating the controls while the solution marches (the auto-pilot idea of Peters et
al.): the sensitivity J = d(loads)/d(controls) by forward differences, three perturbed runs and the
base run all marched from one snapshot (so a transient still decaying cancels out of the
differences), then after every update interval (``revolutions_per_update``; the last revolution is
measured) u <- u - g J^-1 (y - y*) (docs/theory/coupling.md (CP-9)), each change capped at
``max_change`` and ramped in smoothly over ``ramp_revolutions`` (a step in pitch would excite the
lightly damped lag mode). J stays fixed (Broyden's rank-one update on request: it follows the
rev-to-rev noise of lightly damped modes). Trimmed when the loads are within their tolerances and
changed by less than ``periodic_tol`` (times the thrust) from the last measurement,
``revolutions_per_update`` revolutions earlier. That is weaker than a revolution-to-revolution
periodicity test: on a rotor whose lag transients are lightly damped the two revolutions of an
interval can still differ by more (about 10 N m in the test rotor) when the measurements already
agree. A trim that has not converged after ``max_revolutions`` raises :class:`TrimError` with the
last loads.
"""

from __future__ import annotations

import copy
import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from aero.inflow import CrosswindFlight
from mbrotor.aeroelastic.controls import ControlInput, Controls, RotorClock
from mbrotor.aeroelastic.gusts import FreeStream
from mbrotor.aeroelastic.hub_loads import hub_loads
from mbrotor.aeroelastic.inflow import RotorInflow
from mbrotor.aeroelastic.strip import StripAeroGroup
from mbrotor.aeroelastic.wake_inflow import WakeInflow
from mbrotor.model.system import Model
from mbrotor.solvers.integrate import DynamicOptions, DynamicState, integrate


@dataclass
class Revolution:
    """Per-step records of one revolution: time, hub loads (T, roll, pitch), step sizes."""

    time: list = field(default_factory=list)
    loads: list = field(default_factory=list)
    steps: list = field(default_factory=list)  # the step that ended at each time

    def mean(self) -> np.ndarray:
        """Time-weighted mean over the revolution (:func:`revolution_mean`)."""
        return revolution_mean(self.loads, self.steps)


def revolution_mean(values, steps) -> np.ndarray:
    """Time-weighted mean over a revolution of per-step values (rows), each weighted by the
    step that ended at it (equal steps: the plain mean)."""
    return np.average(np.asarray(values, float), axis=0, weights=np.asarray(steps, float))


def apply_free_stream(inflow, free_stream: FreeStream | None, time: float) -> None:
    """The free stream (None: the inflow's own, steady) of the step ending at ``time`` handed
    to the inflow: its air velocity and the flight condition of its mass-flow parameters
    (gusts.py)."""
    if free_stream is None:
        return
    v = free_stream.at(time)
    f = inflow.flight
    inflow.free_stream = v
    inflow.flight = CrosswindFlight.from_free_stream(f.omega, f.radius, f.rho, v)


@dataclass(frozen=True)
class RealTime:
    """Real-time ratio of a march: wall time of a step over the simulated time of the step,
    its median over the steps and that of the whole march (sum over sum)."""

    median: float
    whole: float
    steps: int

    @classmethod
    def of(cls, wall_s, simulated_s) -> RealTime | None:
        wall, simulated = np.asarray(wall_s, float), np.asarray(simulated_s, float)
        if wall.size == 0:
            return None
        ratio = wall / simulated
        return cls(float(np.median(ratio)), float(wall.sum() / simulated.sum()), int(wall.size))


@dataclass
class PlantState:
    """The state of a :class:`CoupledRotor` between two revolutions: the integrator's
    (:class:`DynamicState`; each revolution is one :func:`integrate` call, so nothing else of
    the integrator lives on), the inflow's or wake's snapshot with its flight condition and
    free stream (a gust or a free shaft changes them), the unsteady sections' committed state,
    the control input with its ramp, the free shaft's clock, the revolution counter and the
    wall and simulated time of every step (the real-time ratio)."""

    state: DynamicState
    inflow: object
    flight: object
    free_stream: np.ndarray
    aero: object
    controls: dict
    clock: dict | None
    revolutions: int
    step_wall: list
    step_simulated: list


class RotorPlant:
    """What every plant the trim drives shares: the control input ``input`` its blades read,
    the nominal speed ``speed``, the state now (``state.time``), and the wall and simulated
    time of every step (``step_wall``, ``step_simulated``) for :attr:`real_time`."""

    @property
    def controls(self) -> Controls:
        return self.input.controls

    @controls.setter
    def controls(self, value: Controls) -> None:
        self.input.controls = value

    def change_controls(self, value: Controls, revolutions: float = 0.0) -> None:
        """New controls, ramped in over ``revolutions`` from now (0: at once)."""
        period = 2.0 * math.pi / self.speed
        self.input.ramp_to(value, self.state.time, revolutions * period)

    @property
    def real_time(self) -> RealTime | None:
        """The real-time ratio of every step marched so far (None before the first)."""
        return RealTime.of(self.step_wall, self.step_simulated)

    def _revolution_marched(self, record: Revolution) -> np.ndarray:
        """Keep a marched revolution's record, count it, tell the observer its mean (T, roll,
        pitch), and return that."""
        self.last = record
        self.revolutions += 1
        mean = record.mean()
        if self.observer is not None:
            self.observer(self, mean)
        return mean


class CoupledRotor(RotorPlant):
    """Structure, strip aerodynamics and inflow of one rotor, marched per revolution; the wall
    and simulated time of every step are kept for :attr:`real_time`."""

    def __init__(
        self,
        model: Model,
        aero: StripAeroGroup,
        inflow: RotorInflow | WakeInflow,
        controls: ControlInput,
        initial: DynamicState,
        speed: float,
        steps_per_revolution: int,
        hub: int = 0,
        options: DynamicOptions | None = None,
        ground: int | None = None,
        clock: RotorClock | None = None,
    ):
        self.model, self.aero, self.inflow = model, aero, inflow
        self.input, self.state, self.speed, self.hub = controls, initial, speed, hub
        self.steps = int(steps_per_revolution)
        self.ground, self.clock = ground, clock  # a free rotor speed (builder._free_shaft)
        self.options = options or DynamicOptions()
        self.last: Revolution | None = None
        self.revolutions = 0  # marched so far
        self.observer = None  # called as observer(plant, mean loads) after each revolution
        self.step_wall: list[float] = []  # s, each step with its inflow and hub loads
        self.step_simulated: list[float] = []  # s
        self.free_stream: FreeStream | None = None  # None: the inflow's own, steady
        # step_observer(plant, step, hub loads, blade airloads) after each step
        self.step_observer = None

    def rotor_speed(self, step: DynamicState | None = None) -> float:
        """The hub's speed about the shaft (rad/s): the prescribed one, or the free one."""
        if self.ground is None:
            return self.speed
        step = self.state if step is None else step
        return float(step.motion.velocity[self.hub, 5])

    def _follow_shaft(self, step: DynamicState) -> float:
        """A free shaft's azimuth and speed after a step: the pitch laws' clock and the inflow's
        flight condition (Omega, and the advance and climb ratios of the same free stream)
        follow them; the inflow states keep their values."""
        speed = self.rotor_speed(step)
        if self.ground is not None:
            angle = float(self.model.joint_angles(step.state)[0])  # the shaft joint comes first
            self.clock.update(step.time, angle, speed)
            f, v = self.inflow.flight, self.inflow.free_stream
            self.inflow.flight = CrosswindFlight.from_free_stream(speed, f.radius, f.rho, v)
        return speed

    def _apply_free_stream(self, time: float) -> None:
        apply_free_stream(self.inflow, self.free_stream, time)

    def snapshot(self):
        return self.state, self.inflow.snapshot(), self.controls, self.aero.snapshot()

    def checkpoint_state(self) -> PlantState:
        """Everything the plant carries from one revolution to the next (:class:`PlantState`):
        a plant built afresh from the same case and given it marches on bit for bit."""
        return PlantState(
            self.state,
            self.inflow.snapshot(),
            self.inflow.flight,
            np.array(self.inflow.free_stream, float),
            self.aero.snapshot(),
            copy.deepcopy(vars(self.input)),
            None if self.clock is None else copy.deepcopy(vars(self.clock)),
            self.revolutions,
            list(self.step_wall),
            list(self.step_simulated),
        )

    def resume_state(self, saved: PlantState) -> None:
        """Take up a :meth:`checkpoint_state` (of this plant or of one built alike). The
        control input and the clock are updated in place: the blades' pitch laws hold them."""
        self.state = saved.state
        self.inflow.restore(saved.inflow)
        self.inflow.flight, self.inflow.free_stream = saved.flight, saved.free_stream
        self.aero.restore(saved.aero)
        vars(self.input).update(copy.deepcopy(saved.controls))
        if saved.clock is not None:
            vars(self.clock).update(copy.deepcopy(saved.clock))
        self.revolutions = saved.revolutions
        self.step_wall, self.step_simulated = list(saved.step_wall), list(saved.step_simulated)

    def restore(self, snap) -> None:
        self.state, inflow, self.controls, aero = snap
        self.inflow.restore(inflow)
        self.aero.restore(aero)

    def airloads(self, step: DynamicState | None = None):
        """The blades' section loads at a step (default: the state now)."""
        s = self.state if step is None else step
        return self.aero.airloads(self.model, s.state, s.motion, s.time)

    def joint_angles(self, step: DynamicState | None = None) -> np.ndarray:
        """The angles (rad) of the model's revolute joints at a step (default: now), in the
        order of the builder's ``joint_kinds``."""
        s = self.state if step is None else step
        return self.model.joint_angles(s.state)

    def revolution(self) -> np.ndarray:
        """March one revolution; the mean (thrust, rolling, pitching moment) over it."""
        period = 2.0 * math.pi / self.speed
        dt = period / self.steps
        record = Revolution()
        previous = [self.state.time, _time.perf_counter()]
        self._apply_free_stream(self.state.time + dt)

        def on_step(step: DynamicState):
            h = step.time - previous[0]  # the step taken (a failed step is retried shorter)
            previous[0] = step.time
            airloads = self.aero.airloads(self.model, step.state, step.motion, step.time)
            self.aero.commit(airloads, step.time)  # unsteady sections, if any
            speed = self._follow_shaft(step)
            self.inflow.advance(airloads, h)
            loads = hub_loads(
                self.model,
                step.state,
                self.hub,
                step.motion,
                step.time,
                speed=speed,
                ground=self.ground,
            )
            record.time.append(step.time)
            record.steps.append(h)
            record.loads.append((loads.thrust, loads.roll_moment, loads.pitch_moment))
            if self.step_observer is not None:
                self.step_observer(self, step, loads, airloads)
            self._apply_free_stream(step.time + dt)
            now = _time.perf_counter()
            self.step_wall.append(now - previous[1])
            self.step_simulated.append(h)
            previous[1] = now

        t_end = self.state.time + period
        self.state = integrate(self.model, t_end, dt, self.options, self.state, on_step)
        return self._revolution_marched(record)


@dataclass(frozen=True)
class TrimTargets:
    """Thrust (N), rolling moment (N m, advancing side down +), pitching moment (N m, nose up +)."""

    thrust: float
    roll_moment: float = 0.0
    pitch_moment: float = 0.0

    def vector(self) -> np.ndarray:
        return np.array([self.thrust, self.roll_moment, self.pitch_moment])


@dataclass(frozen=True)
class TrimOptions:
    """Tolerances and limits of :func:`trim`."""

    thrust_tol: float = 0.005  # relative
    moment_tol: float = 2.0  # N m
    periodic_tol: float = 0.002  # change of the loads between measurements, over the thrust
    max_revolutions: int = 60
    fd_step: float = math.radians(0.25)  # control perturbation for the sensitivity (rad)
    gain: float = 0.6  # below 1: the response lags the controls by the inflow and flap dynamics
    max_change: float = math.radians(2.0)  # largest control change per update (rad)
    revolutions_per_update: int = 2  # the last one is measured; the first lets transients pass
    broyden: bool = False  # update the sensitivity from the trim's own steps (noise-prone)
    ramp_revolutions: float = 0.5  # each control change ramps in over this many revolutions


class TrimError(RuntimeError):
    """The trim did not converge; ``history`` holds its (controls, loads) per update."""

    def __init__(self, message: str, history: list | None = None):
        super().__init__(message)
        self.history = list(history or [])


@dataclass
class TrimResult:
    controls: Controls
    loads: np.ndarray
    revolutions: int
    sensitivity: np.ndarray
    history: list = field(default_factory=list)  # (controls vector, loads) per revolution


def within_tolerance(loads, targets: TrimTargets, opts: TrimOptions) -> bool:
    """Whether mean (thrust, roll, pitch) loads meet the targets within the tolerances."""
    error = loads - targets.vector()
    return abs(error[0]) <= opts.thrust_tol * abs(targets.thrust) and bool(
        np.all(np.abs(error[1:]) <= opts.moment_tol)
    )


@dataclass
class TrimProgress:
    """Where a :func:`trim` stands between two revolutions: its phase, the revolutions marched
    in the measurement under way, and what it has found so far. Plain data: a checkpoint
    stores it, and :func:`trim_revolution` takes the trim on from it.

    Phases: ``perturb`` (measuring the response to control ``index`` raised by ``fd_step``,
    all three from ``snapshot``), ``base`` (measuring at the trim's first controls) and
    ``update`` (measuring after a control change ``step`` from ``controls``)."""

    phase: str
    base: np.ndarray  # the controls at the trim's start
    snapshot: object = None  # the plant's snapshot the sensitivity runs start from
    index: int = 0
    marched: int = 0  # revolutions of the measurement under way
    responses: list = field(default_factory=list)
    sensitivity: np.ndarray | None = None
    loads: np.ndarray | None = None  # the last measurement
    controls: np.ndarray | None = None  # before the last change
    step: np.ndarray | None = None  # the last change
    revolutions: int = 0  # as the stopping rule counts them


def start_trim(
    plant: CoupledRotor, opts: TrimOptions, sensitivity: np.ndarray | None = None
) -> TrimProgress:
    """The trim's first phase, the plant set up for its first revolution (module text)."""
    base = np.array(plant.controls.vector())
    if sensitivity is not None:
        jac = np.array(sensitivity, float).reshape(3, 3)
        return TrimProgress("base", base, sensitivity=jac, revolutions=opts.revolutions_per_update)
    progress = TrimProgress("perturb", base, snapshot=plant.snapshot())
    _perturb(plant, progress, opts)
    return progress


def _perturb(plant: CoupledRotor, progress: TrimProgress, opts: TrimOptions) -> None:
    """Back to the snapshot with control ``index`` raised (the base controls after the last)."""
    plant.restore(progress.snapshot)
    if progress.index < 3:
        u = progress.base.copy()
        u[progress.index] += opts.fd_step
        plant.controls = plant.controls.with_vector(u)


def trim_revolution(
    plant: CoupledRotor,
    progress: TrimProgress,
    mean: np.ndarray,
    targets: TrimTargets,
    opts: TrimOptions,
    history: list,
) -> TrimResult | None:
    """Take the trim on by one marched revolution of revolution-mean loads ``mean``: the
    result once trimmed, else None with the plant set up for the next revolution. Raises
    :class:`TrimError` (singular sensitivity, not converged)."""
    progress.marched += 1
    if progress.marched < opts.revolutions_per_update:
        return None  # the first revolutions of a measurement let transients pass
    progress.marched = 0
    if progress.phase == "perturb":
        progress.responses.append(mean)
        progress.index += 1
        _perturb(plant, progress, opts)
        if progress.index == 3:  # the base run last: the trim goes on from its end
            progress.phase = "base"
        return None
    if progress.phase == "base":
        progress.loads = y = mean
        if progress.responses:
            progress.sensitivity = np.column_stack(
                [(r - y) / opts.fd_step for r in progress.responses]
            )
            progress.revolutions = 4 * opts.revolutions_per_update
            progress.snapshot = None
        history.append((progress.base.copy(), y))
        jac = progress.sensitivity
        singular = abs(np.linalg.det(jac)) < 1e-12 * np.abs(jac).max() ** 3
        if not np.all(np.isfinite(jac)) or singular:
            raise TrimError(f"trim sensitivity is singular:\n{jac}", history)
    else:
        jac, y, step = progress.sensitivity, mean, progress.step
        previous, progress.revolutions = (
            progress.loads,
            progress.revolutions + (opts.revolutions_per_update),
        )
        dy = y - previous
        if opts.broyden and np.dot(step, step) > 0:  # Broyden: J += (dy - J du) du^T / du^T du
            jac += np.outer(dy - jac @ step, step) / np.dot(step, step)
        progress.loads = y
        history.append((progress.controls + step, y))
        settled = np.all(np.abs(y - previous) <= opts.periodic_tol * max(abs(y[0]), 1.0))
        if settled and within_tolerance(y, targets, opts):
            return TrimResult(plant.controls, y, progress.revolutions, jac, history)
    if progress.revolutions >= opts.max_revolutions:
        raise TrimError(
            f"trim not converged after {progress.revolutions} revolutions: loads (T, roll, "
            f"pitch) = {np.array2string(y, precision=4)} against "
            f"{np.array2string(targets.vector())}, controls (deg) "
            f"{np.degrees(np.array(plant.controls.vector())).round(3).tolist()}",
            history,
        )
    u = np.array(plant.controls.vector())
    step = -opts.gain * np.linalg.solve(jac, y - targets.vector())
    step *= min(1.0, opts.max_change / max(float(np.max(np.abs(step))), 1e-300))
    plant.change_controls(plant.controls.with_vector(u + step), opts.ramp_revolutions)
    progress.phase, progress.controls, progress.step = "update", u, step
    return None


def trim(
    plant: CoupledRotor,
    targets: TrimTargets,
    options: TrimOptions | None = None,
    sensitivity: np.ndarray | None = None,
    history: list | None = None,
):
    """Trim the plant's (theta0, theta1c, theta1s) to the targets (module text); a given
    ``sensitivity`` (from an earlier trim of the same rotor) skips the perturbed runs. The
    (controls, loads) of each update are appended to ``history`` (a new list unless given:
    a caller may read it while the trim runs). One revolution at a time through
    :func:`start_trim` and :func:`trim_revolution`."""
    opts = options or TrimOptions()
    history = [] if history is None else history
    progress = start_trim(plant, opts, sensitivity)
    while True:
        result = trim_revolution(plant, progress, plant.revolution(), targets, opts, history)
        if result is not None:
            return result
