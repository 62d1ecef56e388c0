"""The UH-60-like articulated rotor (``hover.toml``; :mod:`validation.uh60.rotor`): frequency,
hover and flapping checks, trim and steady sweeps with three inflow models, real-time ratios.

``uh60-frequencies``: the rotating flap and lag frequencies of the rigid blade (no damper)
against nu_beta^2 = 1 + 3e / (2 (1 - e)), nu_zeta^2 = 3e / (2 (1 - e)) (uniform blade hinged at
e = 0.37 / 8.2; Johnson, *Helicopter Theory*, 1980, Sec. 9.3-9.4), and the damping ratio of the
lag mode with the 27 116 N m s/rad damper. Keys: ``flap_per_rev``, ``flap_expected``,
``lag_per_rev``, ``lag_expected``, ``flap_error``, ``lag_error`` (relative), ``lag_damping_ratio``.

``uh60-hover``: (1) with the hinges held (the geometry blade-element momentum theory assumes)
the hover thrust at the trimmed collective against BEMT (:mod:`validation.uh60.bemt`),
``bemt_thrust_error``; with the hinges free the thrust differs by the coning pitch-rate term
of the 3/4-chord collocation and the flap-lag pitch coupling (docs/theory/coupling.md), shown as
``free_hinge_thrust_N``; (2) the classical flapping response to cyclic with the flap hinge at
the centre, no spring, uniform (Glauert) inflow: beta_1c = -theta_1s and beta_1s = theta_1c
(Johnson 1980, Sec. 5.4; ``flap_response_error``, the larger relative error of the two);
(3) the state-space wake against the free-vortex wake of ``wake/`` at the same collective,
tip-vortex core and wake length (``state_space_vs_free_wake_thrust_error``).

``uh60-trim-sweep``: trims to 60 710 N and zero hub moments at forward speeds 0-50 m/s every
5 m/s with Glauert, Pitt-Peters and the state-space wake; keys ``speed_m_s`` and per model
``theta0_deg_MODEL``, ``theta1c_deg_MODEL``, ``theta1s_deg_MODEL``, ``beta1c_deg_MODEL``; the
climb/descent sweep at 35 m/s with vertical wind +5..-5 m/s (positive: climb, air down
through the disk): ``climb_m_s`` and ``theta0_deg_climb_MODEL``. Figure ``uh60-trim-sweep.png``.

``uh60-steady-sweep``: collective 8 deg, zero cyclic, head wind 0-50 m/s, no trim: keys
``speed_m_s`` and per model ``beta0_deg_``, ``beta1c_deg_``, ``beta1s_deg_``, ``thrust_N_``,
``torque_Nm_``, ``roll_moment_Nm_``, ``pitch_moment_Nm_MODEL``. Figure ``uh60-steady-sweep.png``.

``uh60-gust``: from the trimmed rotor in hover and at 35 m/s (a trim that does not converge,
as the state-space wake's in hover, whose wake wanders by several per cent from revolution to
revolution, goes on from its last controls: ``trim_status_LABEL_MODEL``), one sine gust
(``GUST_PERIOD`` s) arriving from psi = 45 deg with ``GUST_HORIZONTAL`` m/s in the disk plane
and ``GUST_VERTICAL`` m/s up through it: per model and condition (LABEL ``hover`` or ``35``)
``time_s_``, ``thrust_N_``, ``torque_Nm_``, ``roll_Nm_``, ``pitch_Nm_LABEL_MODEL`` per step,
time from the gust's start; ``gust_amplitude_m_s`` (hub frame), ``gust_period_s``. Figure
``uh60-gust.png``.

``uh60-rtr``: the real-time ratio (wall time of a step over its simulated time: the median
over the steps, and the whole run) of a march at the hover trim controls for ``RTR_SECONDS``
of simulated time with each model, the blades in hinge coordinates at the case's 5 deg step;
keys ``rtr_glauert``, ``rtr_pitt_peters``, ``rtr_state_space_wake`` (medians) and
``rtr_whole_MODEL``; ``rtr_10deg_MODEL`` at 10 deg steps (the hinge coordinates' results
move by less than 0.01 % in thrust from 2.5 to 10 deg; the state-space wake's markers are
10 deg apart); and
``rtr_stiff_beam_pitt_peters``, the same march with the blades as stiff beams.

``uh60-hinge-coordinates``: the rigid blades in hinge coordinates
(:mod:`mbrotor.rotor.hinged_rotor`) against the same blades as stiff beams in the multibody
model, at fixed controls ``COMPARISON_CONTROLS`` in hover and at 30 m/s, Pitt-Peters, after
``COMPARISON_REVOLUTIONS`` revolutions: hinge coordinates at 5 and 10 deg, the beam at 5 and
2.5 deg (its second-order error shrinks toward the hinge coordinates'). Keys per condition
LABEL (``hover``, ``30``) and run (``hinge_coordinates_5deg``, ``hinge_coordinates_10deg``,
``stiff_beam_5deg``, ``stiff_beam_2p5deg``): ``thrust_N_``, ``torque_Nm_``,
``roll_moment_Nm_``, ``pitch_moment_Nm_``, ``beta0_deg_``, ``beta1c_deg_``, ``beta1s_deg_``,
``zeta0_deg_``, ``wall_s_``, ``azimuth_deg_``, ``beta_deg_LABEL_RUN``; and
``thrust_difference_LABEL``, ``torque_difference_LABEL`` (relative),
``flap_difference_deg_LABEL`` (the largest of the three flap harmonics), hinge coordinates at
5 deg against the beam at 2.5 deg. Figure ``uh60-hinge-coordinates.png``.
"""

from __future__ import annotations

import dataclasses
import math
import time as _time
from pathlib import Path

import numpy as np

from mbrotor.rotor.builder import build_rotor
from mbrotor.rotor.trim_run import run_trim
from mbrotor.solvers.eigen import modes
from mbrotor.solvers.linearize import linearize, steady_state
from validation import case
from validation.uh60.bemt import hover_bemt
from validation.uh60.rotor import MODELS, Condition, case_for, solve
from wake.rotor_wake import RotorWakeSettings

SPEEDS = np.arange(0.0, 50.1, 5.0)
CLIMBS = np.array([5.0, 2.5, 0.0, -2.5, -5.0])
RTR_SECONDS = 20.0
RTR_BEAM_SECONDS = 5.0  # the stiff-beam comparison (about 1 s of wall time per second)
HOVER_THETA0 = 6.82  # deg, the hover trim of hover.toml (Pitt-Peters), the checks' collective
CYCLIC = 2.0  # deg, the flapping-response input
WAKE_SETTLE = 8  # revolutions before the wakes' hover thrust is read (2 of wake age)


def _frequencies(out_dir=None):
    loaded = case_for(Condition())
    hub = dataclasses.replace(loaded.design.hub, lag_damper=0.0)
    results = {}
    for name, h in (("free", hub), ("damped", loaded.design.hub)):
        design = dataclasses.replace(loaded.design, hub=h)
        rotor = build_rotor(design, loaded.flight, loaded.inflow, loaded.controls)
        with rotor.model.without_beam_loads():
            state = steady_state(rotor.model, rotor.frame)
            found = modes(linearize(rotor.model, state, rotor.frame), rotor.model, 4)
        results[name] = found
    omega, e = loaded.design.speed, loaded.design.hub.flap_hinge / loaded.design.radius
    free = results["free"]
    flap = float(free.eigenvalues.imag[np.argmax(free.fractions[:, 2])] / omega)
    lag = float(free.eigenvalues.imag[np.argmax(free.fractions[:, 1])] / omega)
    damped = results["damped"]
    lag_mode = damped.eigenvalues[np.argmax(damped.fractions[:, 1])]
    flap_expected = math.sqrt(1.0 + 1.5 * e / (1.0 - e))  # Johnson 1980, Sec. 9.3
    lag_expected = math.sqrt(1.5 * e / (1.0 - e))  # Johnson 1980, Sec. 9.4
    return {
        "flap_per_rev": flap,
        "flap_expected": flap_expected,
        "flap_error": flap / flap_expected - 1.0,
        "lag_per_rev": lag,
        "lag_expected": lag_expected,
        "lag_error": lag / lag_expected - 1.0,
        "lag_damping_ratio": float(-lag_mode.real / abs(lag_mode)),
    }


@case(
    "uh60-frequencies", "UH-60-like rigid articulated blade: flap and lag frequencies, lag damper"
)
def run_frequencies(out_dir: Path | None = None):
    return _frequencies(out_dir)


def _held_hinges(condition: Condition):
    """The condition's rotor with its flap and lag hinges held by stiff springs."""
    loaded = case_for(condition)
    hub = dataclasses.replace(loaded.design.hub, flap_spring=1e9, lag_spring=1e9)
    design = dataclasses.replace(loaded.design, hub=hub)
    rotor = build_rotor(design, loaded.flight, loaded.inflow, loaded.controls)
    return loaded, rotor


@case(
    "uh60-hover",
    "UH-60-like rotor in hover: BEMT thrust, flapping to cyclic, state-space vs free wake",
)
def run_hover(out_dir: Path | None = None):
    keys = {}
    held = Condition(theta0_deg=HOVER_THETA0, trim=False, model="glauert")
    # springs of 1e9 N m/rad: a stiff problem for the explicit hinge coordinates
    loaded, rotor = _held_hinges(dataclasses.replace(held, formulation="stiff-beam"))
    outcome = run_trim(rotor, loaded.analysis, None, loaded.trim_options)
    thrust = float(outcome.record.mean_hub_loads()[0])
    reference = hover_bemt(loaded, math.radians(HOVER_THETA0))
    keys |= {"held_hinge_thrust_N": thrust, "bemt_thrust_N": reference.thrust}
    keys["bemt_thrust_error"] = thrust / reference.thrust - 1.0
    free = solve(held).keys()
    keys |= {"free_hinge_thrust_N": free["thrust_N"], "free_hinge_beta0_deg": free["beta0_deg"]}
    # classical flapping: e = 0, no spring, uniform inflow (Johnson 1980, Sec. 5.4)
    base = dataclasses.replace(held, flap_hinge=0.0)
    sine = solve(dataclasses.replace(base, theta1s_deg=CYCLIC)).keys()
    cosine = solve(dataclasses.replace(base, theta1c_deg=CYCLIC)).keys()
    keys["beta1c_for_theta1s_deg"] = sine["beta1c_deg"]
    keys["beta1s_for_theta1c_deg"] = cosine["beta1s_deg"]
    keys["cross_coupling_deg"] = [sine["beta1s_deg"], cosine["beta1c_deg"]]
    keys["flap_response_error"] = max(
        abs(-sine["beta1c_deg"] / CYCLIC - 1.0), abs(cosine["beta1s_deg"] / CYCLIC - 1.0)
    )
    keys |= _wakes_in_hover()
    return keys


def _wakes_in_hover() -> dict:
    """Hover thrust at the same collective with the state-space wake and with the free wake
    of ``wake/`` (tip vortex alone, 5 % R core, the same wake length; markers at the case's
    5 deg azimuth step, the free wake's own step), after ``WAKE_SETTLE`` revolutions."""
    ss = case_for(Condition(theta0_deg=HOVER_THETA0, trim=False, model="state_space_wake"))
    step = ss.analysis.azimuth_step
    w = dataclasses.replace(ss.inflow, dzeta=step, dt=None)
    free_wake = RotorWakeSettings(
        n_blades=w.n_blades,
        omega=w.omega,
        dzeta=step,
        revolutions=w.n_markers * step / (2.0 * math.pi),
        tip_core_radius=w.core_radius,
        inboard_lines=(),
    )
    analysis = dataclasses.replace(ss.analysis, settle_revolutions=WAKE_SETTLE)
    thrust = {}
    for name, model in (("state_space", w), ("free", free_wake)):
        rotor = build_rotor(ss.design, ss.flight, model, ss.controls)
        outcome = run_trim(rotor, analysis, None, ss.trim_options)
        if outcome.record is None:
            raise RuntimeError(f"the {name} wake in hover failed: {outcome.message}")
        thrust[name] = float(outcome.record.mean_hub_loads()[0])
    return {
        "state_space_wake_thrust_N": thrust["state_space"],
        "free_wake_thrust_N": thrust["free"],
        "state_space_vs_free_wake_thrust_error": thrust["state_space"] / thrust["free"] - 1.0,
    }


def _sweep(conditions, models, report_keys):
    """Solve each condition with each model, continuing the controls from point to point."""
    out = {}
    for model in models:
        previous = None
        for condition in conditions:
            c = dataclasses.replace(condition, model=model)
            if previous is not None and c.trim:
                c = dataclasses.replace(c, **previous)
            k = solve(c).keys()
            if k["status"] == "complete" and c.trim:
                previous = {n: k[n] for n in ("theta0_deg", "theta1c_deg", "theta1s_deg")}
            for name in report_keys:
                out.setdefault(f"{name}_{model}", []).append(k.get(name, math.nan))
    return out


@case(
    "uh60-trim-sweep",
    "UH-60-like rotor: moment trims 0-50 m/s and climb/descent, three inflow models",
)
def run_trim_sweep(out_dir: Path | None = None):
    start = _time.perf_counter()
    names = ("theta0_deg", "theta1c_deg", "theta1s_deg", "beta1c_deg", "revolutions")
    keys = {"speed_m_s": SPEEDS.tolist(), "climb_m_s": CLIMBS.tolist()}
    keys |= _sweep([Condition(speed=v) for v in SPEEDS], MODELS, names)
    climb = _sweep([Condition(speed=35.0, climb=w) for w in CLIMBS], MODELS, ("theta0_deg",))
    keys |= {k.replace("theta0_deg_", "theta0_deg_climb_"): v for k, v in climb.items()}
    keys["wall_s"] = _time.perf_counter() - start
    if out_dir is not None:
        from validation.uh60.figures import plot_trim_sweep

        plot_trim_sweep(keys, Path(out_dir) / "uh60-trim-sweep.png")
    return keys


@case(
    "uh60-steady-sweep",
    "UH-60-like rotor: collective 8 deg, no trim, head wind 0-50 m/s, three models",
)
def run_steady_sweep(out_dir: Path | None = None):
    names = ("beta0_deg", "beta1c_deg", "beta1s_deg", "thrust_N", "torque_Nm")
    names += ("roll_moment_Nm", "pitch_moment_Nm")
    conditions = [Condition(speed=v, theta0_deg=8.0, trim=False) for v in SPEEDS]
    keys = {"speed_m_s": SPEEDS.tolist()} | _sweep(conditions, MODELS, names)
    if out_dir is not None:
        from validation.uh60.figures import plot_steady_sweep

        plot_steady_sweep(keys, Path(out_dir) / "uh60-steady-sweep.png")
    return keys


def _real_time(condition: Condition, seconds: float, steps: int | None = None):
    """The real-time ratio of a march of ``seconds`` at the condition's fixed controls (the
    case's azimuth step, or ``steps`` per revolution)."""
    loaded = case_for(condition)
    rotor = build_rotor(loaded.design, loaded.flight, loaded.inflow, loaded.controls)
    steps = loaded.analysis.steps_per_revolution if steps is None else steps
    plant = rotor.plant(steps, loaded.analysis.options)
    for _ in range(math.ceil(seconds * loaded.design.speed / (2.0 * math.pi))):
        plant.revolution()
    return plant.real_time


@case("uh60-rtr", "UH-60-like rotor: real-time ratio of a march with each inflow model")
def run_rtr(out_dir: Path | None = None):
    keys = {}
    for model in MODELS:
        ratio = _real_time(Condition(theta0_deg=HOVER_THETA0, trim=False, model=model), RTR_SECONDS)
        keys[f"rtr_{model}"] = ratio.median
        keys[f"rtr_whole_{model}"] = ratio.whole
        keys[f"steps_{model}"] = ratio.steps
    for model in MODELS:  # the step the hinge coordinates allow
        c = Condition(theta0_deg=HOVER_THETA0, trim=False, model=model)
        keys[f"rtr_10deg_{model}"] = _real_time(c, RTR_SECONDS, steps=36).median
    stiff = Condition(theta0_deg=HOVER_THETA0, trim=False, formulation="stiff-beam")
    keys["rtr_stiff_beam_pitt_peters"] = _real_time(stiff, RTR_BEAM_SECONDS).median
    return keys


#: the fixed controls (deg) of ``uh60-hinge-coordinates``
COMPARISON_CONTROLS = (6.0, 1.0, -2.0)
COMPARISON_REVOLUTIONS = 16


def _last_revolution(condition: Condition, steps: int) -> dict:
    """Mean hub loads, blade 1's flap harmonics and mean lag over the last of
    COMPARISON_REVOLUTIONS at COMPARISON_CONTROLS, and its flap angle per step."""
    loaded = case_for(condition)
    rotor = build_rotor(loaded.design, loaded.flight, loaded.inflow, loaded.controls)
    rotor.controls.controls = rotor.controls.controls.with_vector(np.radians(COMPARISON_CONTROLS))
    plant = rotor.plant(steps, loaded.analysis.options)
    flap, lag = rotor.joints_of("flap")[0], rotor.joints_of("lag")[0]
    rows = []

    def observe(p, step, loads, airloads):
        angles = p.joint_angles(step)
        rows.append((step.time, loads.thrust, loads.roll_moment, loads.pitch_moment,
                     loads.torque, angles[flap], angles[lag]))  # fmt: skip

    start = _time.perf_counter()
    for k in range(COMPARISON_REVOLUTIONS):
        plant.step_observer = observe if k == COMPARISON_REVOLUTIONS - 1 else None
        plant.revolution()
    a = np.array(rows)
    psi = rotor.design.speed * a[:, 0]
    beta = a[:, 5]
    harmonics = np.degrees(
        [beta.mean(), 2 * np.mean(beta * np.cos(psi)), 2 * np.mean(beta * np.sin(psi))]
    )
    out = dict(zip(("thrust_N", "roll_moment_Nm", "pitch_moment_Nm", "torque_Nm"),
                   a[:, 1:5].mean(axis=0).tolist(), strict=True))  # fmt: skip
    out |= dict(zip(("beta0_deg", "beta1c_deg", "beta1s_deg"), harmonics.tolist(), strict=True))
    out["zeta0_deg"] = math.degrees(float(a[:, 6].mean()))
    out["azimuth_deg"] = np.degrees(np.mod(psi, 2 * math.pi)).tolist()
    out["beta_deg"] = np.degrees(beta).tolist()
    out["wall_s"] = _time.perf_counter() - start
    return out


@case(
    "uh60-hinge-coordinates",
    "UH-60-like rotor: rigid blades in hinge coordinates against the stiff-beam blades",
)
def run_hinge_coordinates(out_dir: Path | None = None):
    keys = {"controls_deg": list(COMPARISON_CONTROLS)}
    runs = (("hinge_coordinates_5deg", "hinge-coordinates", 72),
            ("hinge_coordinates_10deg", "hinge-coordinates", 36),
            ("stiff_beam_5deg", "stiff-beam", 72),
            ("stiff_beam_2p5deg", "stiff-beam", 144))  # fmt: skip
    for label, speed in (("hover", 0.0), ("30", 30.0)):
        results = {}
        for name, formulation, steps in runs:
            c = Condition(speed=speed, trim=False, theta0_deg=COMPARISON_CONTROLS[0],
                          formulation=formulation)  # fmt: skip
            results[name] = _last_revolution(c, steps)
            for key, value in results[name].items():
                keys[f"{key}_{label}_{name}"] = value
        ref, got = results["stiff_beam_2p5deg"], results["hinge_coordinates_5deg"]
        keys[f"thrust_difference_{label}"] = got["thrust_N"] / ref["thrust_N"] - 1.0
        keys[f"torque_difference_{label}"] = got["torque_Nm"] / ref["torque_Nm"] - 1.0
        keys[f"flap_difference_deg_{label}"] = max(
            abs(got[k] - ref[k]) for k in ("beta0_deg", "beta1c_deg", "beta1s_deg")
        )
    if out_dir is not None:
        from validation.uh60.figures import plot_hinge_coordinates

        plot_hinge_coordinates(keys, Path(out_dir) / "uh60-hinge-coordinates.png")
    return keys


#: the gust of ``uh60-gust``: one sine period of GUST_PERIOD s, arriving from psi = 45 deg
#: (the aft-advancing quadrant: blowing toward psi = 225 deg) with GUST_HORIZONTAL m/s in the
#: disk plane and GUST_VERTICAL m/s up through the disk, starting GUST_DELAY s after the trim
GUST_PERIOD, GUST_HORIZONTAL, GUST_VERTICAL, GUST_DELAY = 1.0, 3.0, 1.5, 0.1
GUST_REVOLUTIONS = 10  # marched after the gust starts (2.3 s)


def gust_velocity() -> tuple[float, float, float]:
    """The gust amplitude (3,) in the hub frame (module text of the constants)."""
    c = math.cos(math.radians(45.0))
    return (-GUST_HORIZONTAL * c, -GUST_HORIZONTAL * c, GUST_VERTICAL)


def _gust_response(speed: float, model: str) -> dict:
    """Trim, settle at the trimmed controls, then march through the gust recording the hub
    loads per step (time from the gust's start)."""
    from mbrotor.aeroelastic.gusts import FreeStream, Gust

    trimmed = solve(Condition(speed=speed, model=model))  # a failed trim: its last controls
    loaded, rotor = trimmed.case, trimmed.rotor
    plant = rotor.plant(loaded.analysis.steps_per_revolution, loaded.analysis.options)
    for _ in range(3):
        plant.revolution()
    start = plant.state.time + GUST_DELAY
    gust = Gust("sine", start, GUST_PERIOD, gust_velocity())
    plant.free_stream = FreeStream(tuple(rotor.free_stream), (gust,))
    rows = []
    plant.step_observer = lambda p, step, loads, airloads: rows.append(
        (step.time - start, loads.thrust, loads.torque, loads.roll_moment, loads.pitch_moment)
    )
    for _ in range(GUST_REVOLUTIONS):
        plant.revolution()
    t, thrust, torque, roll, pitch = (list(c) for c in zip(*rows, strict=True))
    return {
        "time_s": t,
        "thrust_N": thrust,
        "torque_Nm": torque,
        "roll_Nm": roll,
        "pitch_Nm": pitch,
        "trim_status": trimmed.outcome.status,
    }


@case(
    "uh60-gust", "UH-60-like rotor: sine gust from psi 45 deg in hover and at 35 m/s, three models"
)
def run_gust(out_dir: Path | None = None):
    keys = {"gust_amplitude_m_s": list(gust_velocity()), "gust_period_s": GUST_PERIOD}
    for label, speed in (("hover", 0.0), ("35", 35.0)):
        for model in MODELS:
            for name, values in _gust_response(speed, model).items():
                keys[f"{name}_{label}_{model}"] = values
    if out_dir is not None:
        from validation.uh60.figures import plot_gust

        plot_gust(keys, Path(out_dir) / "uh60-gust.png")
    return keys
