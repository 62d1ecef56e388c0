"""``uh60-linear``: the UH-60-like rotor's linear model with its inflow or wake states
(:mod:`mbrotor.rotor.linear_map`, docs/theory/linear_map.md), at 10 deg steps.

Checks (tests/test_linear_map.py holds them too):

- ``vacuum_flap_error``, ``vacuum_lag_error``: with no air the blades' exponents against
  +-i nu Omega, nu_beta^2 = 1 + 3e/(2(1-e)), nu_zeta^2 = 3e/(2(1-e)) (Johnson, Helicopter
  Theory, 1980, Sec. 9.3-9.4), relative;
- ``lock_damping_error``: a blade's flap damping under frozen air in the trimmed hover
  (Pitt-Peters) against the quasi-steady Lock damping with the hinge offset, Re lambda = -c/2,
  c = (rho Omega / (2 I_beta)) sum a_i c_i r_i (r_i - e)^2 dr_i (Johnson 1980, Sec. 5.2),
  relative; the closed form leaves out the inflow angle, the drag and the Mach change with the
  flap velocity (each below about 1 %);
- ``reactionless_error``: the differential flap mode of the four blades with Pitt-Peters
  against the blade's own exponent (harmonic-0/1 inflow does not see it; Johnson 1980,
  Sec. 8.4), relative;
- ``steady_gain_error_hover``, ``steady_gain_error_35``: the steady gain of the hub loads to
  the controls, C (I - A)^-1 B + D (LM-7), against the nonlinear march's (a 0.05 deg step held
  12 revolutions; Pitt-Peters, hover rotating frame and 35 m/s blade passage), the largest
  difference over its column's largest entry.

Linear maps, each at the end of a run of ``mbrotor trim``'s pipeline (``[analysis] linear_map``):
hover trimmed with Pitt-Peters and hover with the state-space wake at the same collective
(fixed controls: its hover trim does not converge), in the rotating frame; 35 m/s trimmed with
Pitt-Peters and with the state-space wake, over a blade passage (Floquet). Keys per LABEL
(``hover_pitt_peters``, ``hover_state_space_wake``, ``35_pitt_peters``,
``35_state_space_wake``): ``states_``, ``wall_s_``, ``exponents_real_``, ``exponents_imag_``
(per rev, least damped first), ``participation_GROUP_``, ``blade_exponents_real_``,
``blade_exponents_imag_`` (the hinge block), ``residual_`` (the largest |G(X) - X| of any
state group), ``unstable_modes_`` (exponents with a positive real part), ``flap_mode_``,
``lag_mode_`` (decay and frequency per rev and the hinge's participation of the mode in
which that hinge takes the largest share), ``steady_gain_LABEL`` (outputs by inputs, N/rad
and N m/rad: thrust and torque to collective in hover; thrust, roll, pitch and torque to
the three controls at 35 m/s), ``trim_sensitivity_LABEL`` for the trimmed maps (the trim's
own d(thrust, roll, pitch)/d(controls), marched over two revolutions per control at the
trim's start: a rough counterpart). Figure ``uh60-linear.png``.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from mbrotor.aeroelastic.marching_state import HINGE_GROUP
from mbrotor.io.rotor_case import parse_rotor_case
from mbrotor.rotor.builder import build_rotor
from mbrotor.rotor.linear_map import OUTPUTS, linear_map
from mbrotor.rotor.trim_run import run_trim
from validation import case
from validation.uh60.cases import HOVER_THETA0
from validation.uh60.rotor import HOVER, Condition, case_for

STEPS = 36  # 10 deg, the state-space wake's marker spacing
BLADE_MASS = 128.0  # kg, uniform from the hinge to the tip (hover.toml, the study's table)
SETTLE = 8  # revolutions of a fixed-control plant before it is linearized
GAIN_STEP = math.radians(0.05)  # the control step of the marched gain (rad)
MAPS = (
    ("hover_pitt_peters", Condition(model="pitt_peters"), "rotating"),
    (
        "hover_state_space_wake",
        Condition(model="state_space_wake", theta0_deg=HOVER_THETA0, trim=False),
        "rotating",
    ),
    ("35_pitt_peters", Condition(model="pitt_peters", speed=35.0), "blade-passage"),
    ("35_state_space_wake", Condition(model="state_space_wake", speed=35.0), "blade-passage"),
)


def fixed_plant(
    theta0=HOVER_THETA0, model="pitt_peters", density=None, wake_age=None, revolutions=SETTLE
):
    """The hover case at ``theta0`` (deg), no trim, ``revolutions`` marched at 10 deg;
    ``density`` (kg/m^3) and the state-space wake's ``wake_age`` (s) changed if given."""
    loaded = case_for(Condition(model=model, theta0_deg=theta0, trim=False))
    if density is not None:
        text = HOVER.read_text().replace("density = 1.225", f"density = {density!r}")
        loaded = parse_rotor_case(
            text.replace("theta0_deg = 8.0", f"theta0_deg = {theta0!r}"), HOVER
        )
    inflow = loaded.inflow
    if wake_age is not None:
        inflow = dataclasses.replace(inflow, wake_age=wake_age)
    rotor = build_rotor(loaded.design, loaded.flight, inflow, loaded.controls)
    plant = rotor.plant(STEPS)
    for _ in range(revolutions):
        plant.revolution()
    return loaded, plant


def own_blade(lm) -> np.ndarray:
    """The hinge block's differential part (four blades): a blade's own dynamics under the
    air and inflow held, free of what the inflow's extrapolated rate couples (harmonics 0,
    1; that rate follows the loads of all blades)."""
    block = lm.block([HINGE_GROUP]).reshape(4, 4, 4, 4)
    return sum((-1) ** k * block[0, :, k, :] for k in range(4))


def lock_damping(loaded, plant) -> float:
    """-c/2 (1/s) of the module text at the plant's state: each station's lift-curve slope
    from the C-81 table at its alpha and Mach."""
    d = loaded.design
    e = d.hub.flap_hinge
    blade = plant.airloads()[0]
    r = blade.blade.stations.arclength + d.blade_start
    width, chord = blade.blade.stations.width, np.asarray(blade.blade.geometry.chord)
    table = d.aero.airfoils[0][1]
    _, slopes, _ = table.coefficients_and_slopes(blade.loads.alpha, blade.loads.mach)
    inertia = BLADE_MASS * (d.radius - e) ** 2 / 3.0
    rho = loaded.flight.air.density
    c = rho * plant.speed / (2.0 * inertia) * np.sum(slopes[0] * chord * r * (r - e) ** 2 * width)
    return -0.5 * c


def flap_exponent(matrix: np.ndarray, period: float) -> complex:
    """The upper member of the flap pair of a block (the largest frequency)."""
    lam = np.log(np.linalg.eigvals(matrix).astype(complex)) / period
    return complex(lam[np.argmax(lam.imag)])


def pattern_mode(lm, lam, right, left, pattern) -> int:
    """The mode (index) whose flap motion best follows the blade ``pattern``."""
    flap = right[lm.where()[HINGE_GROUP]].reshape(4, 4, -1)[:, 0]
    fit = np.abs(np.asarray(pattern) @ flap) / np.linalg.norm(flap, axis=0)
    share = lm.participation(right, left)["flap"]
    return int(np.argmax(np.where(lam.imag > 0, fit * share, 0.0)))


def marched_gain(plant, frame: str, k: int, step=GAIN_STEP, revolutions=12):
    """d(hub loads)/d(control k) by marching: the loads of ``OUTPUTS[frame]`` after
    ``revolutions`` with control k raised by ``step`` (rad), less those without (the
    nonlinear counterpart of the steady gain (LM-7); the lag mode decays by 1e-6 in 12
    revolutions)."""
    snap, h = plant.snapshot(), 2.0 * math.pi / plant.speed / plant.steps
    loads = []
    for change in (0.0, step):
        plant.restore(snap)
        u = np.array(plant.controls.vector())
        u[k] += change
        plant.controls = plant.controls.with_vector(u)
        for _ in range(revolutions * plant.steps):
            plant.march_step(h)
        end = plant.hub_loads()
        loads.append(np.array([getattr(end, name) for name in OUTPUTS[frame]]))
    plant.restore(snap)
    return (loads[1] - loads[0]) / step


def gain_error(lm, plant) -> float:
    """The largest difference of the steady gain from :func:`marched_gain`, over the largest
    entry of its column, over the inputs."""
    gain = lm.steady_gain()
    errors = []
    for k in range(len(lm.inputs)):
        marched = marched_gain(plant, lm.frame, k)
        errors.append(np.max(np.abs(gain[:, k] - marched)) / np.max(np.abs(marched)))
    return float(max(errors))


def forward_plant(speed=35.0):
    """The Pitt-Peters rotor at ``speed`` (m/s), hover trim collective, no cyclic, marched
    ``SETTLE`` + 2 revolutions at 10 deg (a periodic state)."""
    loaded = case_for(Condition(speed=speed, theta0_deg=HOVER_THETA0, trim=False))
    plant = build_rotor(loaded.design, loaded.flight, loaded.inflow, loaded.controls).plant(STEPS)
    for _ in range(SETTLE + 2):
        plant.revolution()
    return plant


def _checks() -> dict:
    keys = {}
    loaded, plant = fixed_plant(density=1e-9)
    lam = linear_map(plant).blade_exponents() / plant.speed
    e = loaded.design.hub.flap_hinge / loaded.design.radius
    keys["vacuum_flap_error"] = float(
        np.max(np.abs(lam.imag)) / math.sqrt(1 + 1.5 * e / (1 - e)) - 1
    )
    keys["vacuum_lag_error"] = float(np.min(np.abs(lam)) / math.sqrt(1.5 * e / (1 - e)) - 1)
    loaded, plant = fixed_plant()
    lm = linear_map(plant)
    own = own_blade(lm)
    damping = flap_exponent(own[np.ix_([0, 2], [0, 2])], lm.period).real
    keys["lock_damping_map"] = damping / plant.speed
    keys["lock_damping_closed_form"] = lock_damping(loaded, plant) / plant.speed
    keys["lock_damping_error"] = damping / lock_damping(loaded, plant) - 1.0
    lam, right, left = lm.exponents()
    reactionless = lam[pattern_mode(lm, lam, right, left, [1, -1, 1, -1])]
    blade = flap_exponent(own, lm.period)
    keys["reactionless_error"] = float(abs(reactionless - blade) / abs(blade))
    keys["steady_gain_error_hover"] = gain_error(lm, plant)
    forward = forward_plant()
    keys["steady_gain_error_35"] = gain_error(linear_map(forward, "blade-passage"), forward)
    collective = lam[pattern_mode(lm, lam, right, left, [1, 1, 1, 1])]
    keys["collective_flap_per_rev"] = [collective.real / plant.speed, collective.imag / plant.speed]
    keys["blade_flap_per_rev"] = [blade.real / plant.speed, blade.imag / plant.speed]
    return keys


def _map_keys(label: str, condition: Condition, frame: str) -> dict:
    loaded = case_for(condition)
    analysis = dataclasses.replace(
        loaded.analysis, azimuth_step=2.0 * math.pi / STEPS, linear_map=frame
    )
    if not condition.trim:
        analysis = dataclasses.replace(analysis, settle_revolutions=SETTLE)
    rotor = build_rotor(loaded.design, loaded.flight, loaded.inflow, loaded.controls)
    targets = loaded.targets if condition.trim else None
    outcome = run_trim(rotor, analysis, targets, loaded.trim_options, name=label)
    modes = outcome.linear
    if modes is None:
        return {f"status_{label}": outcome.status, f"message_{label}": outcome.message}
    omega = rotor.design.speed
    lam, own = modes.exponents / omega, modes.blade_exponents / omega
    out = {
        f"states_{label}": modes.n_states,
        f"wall_s_{label}": modes.wall_s,
        f"exponents_real_{label}": lam.real.tolist(),
        f"exponents_imag_{label}": lam.imag.tolist(),
        f"blade_exponents_real_{label}": own.real.tolist(),
        f"blade_exponents_imag_{label}": own.imag.tolist(),
        f"residual_{label}": max(modes.residual.values()),
        f"unstable_modes_{label}": int(np.sum(lam.real > 0.0)),
        f"controls_deg_{label}": np.degrees(rotor.controls.controls.vector()).tolist(),
        f"steady_gain_{label}": modes.steady_gain.tolist(),
    }
    if outcome.result is not None:  # the trim's own, marched at its start (T, roll, pitch)
        out[f"trim_sensitivity_{label}"] = np.asarray(outcome.result.sensitivity).tolist()
    for hinge in ("flap", "lag"):  # the mode the hinge takes the largest share of
        i = int(np.argmax(np.where(lam.imag >= 0, modes.participation[hinge], -1.0)))
        share = float(modes.participation[hinge][i])
        out[f"{hinge}_mode_{label}"] = [float(lam[i].real), float(lam[i].imag), share]
    for name, share in modes.participation.items():
        out[f"participation_{name.replace(' ', '_')}_{label}"] = share.tolist()
    return out


@case("uh60-linear", "UH-60-like rotor: linear model with the inflow or wake states")
def run_linear(out_dir: Path | None = None):
    keys = _checks()
    for label, condition, frame in MAPS:
        keys |= _map_keys(label, condition, frame)
    if out_dir is not None:
        from validation.uh60.figures import plot_linear

        plot_linear(keys, [label for label, _, _ in MAPS], Path(out_dir) / "uh60-linear.png")
    return keys
