"""One recorded revolution of a coupled rotor: hub loads, section airloads, tip deflections,
pitch-bearing angles, inflow states and (free wake) miss distances and wake snapshots, per step.

Tip deflections (docs/conventions.md, "Tip deflections") of blade k, in its undeformed rotating
frame (span s_k, lead l_k = z x s_k normalised, normal n_k = s_k x l_k, all turned by the hub
azimuth Omega t): with d the tip displacement brought back to the blade's position at t = 0
(R_z(-Omega t) x_tip - x_tip,ref), flap = d . n_k (up), lag = d . l_k (positive lead; HART II plots
often show lag positive aft, the opposite sign), elastic torsion = the rotation of the tip section
relative to the blade root section (after the pitch bearing) about s_k, nose up positive.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from elements.rotation import vectorized
from mbrotor.rotor.builder import Rotor
from mbrotor.rotor.hinged_rotor import HingedRotor
from mbrotor.rotor.trim import CoupledRotor, revolution_mean

WAKE_SNAPSHOTS = 24  # free-wake geometry snapshots per recorded revolution (at most)
HUB_LOADS = ("thrust", "h_force", "y_force", "roll_moment", "pitch_moment", "torque", "power")


@dataclass
class TrimRecord:
    """One revolution of the trimmed rotor, per step (rows) and blade, station."""

    time: list = field(default_factory=list)
    step: list = field(default_factory=list)  # the step that ended at each time
    hub_azimuth: list = field(default_factory=list)  # (rad) the hub's, unwrapped
    rotor_speed: list = field(default_factory=list)  # (rad/s) prescribed, or the free shaft's
    hub: list = field(default_factory=list)  # (7,) HUB_LOADS per step
    m2cn: list = field(default_factory=list)  # (blades, stations)
    m2cm: list = field(default_factory=list)
    alpha: list = field(default_factory=list)
    mach: list = field(default_factory=list)
    tip: list = field(default_factory=list)  # (blades, 3): flap, lag (m), torsion (rad)
    pitch: list = field(default_factory=list)  # (joints,) revolute-joint angles (rad)
    inflow: list = field(default_factory=list)  # inflow states
    miss: list = field(default_factory=list)  # free wake: (blades,) miss distance (m)
    wake_time: list = field(default_factory=list)  # free wake: time of each snapshot
    wake: list = field(default_factory=list)  # free wake: (blades, markers, 3) snapshots

    def arrays(self) -> dict:
        return {k: np.array(v) for k, v in self.__dict__.items()}

    def mean_hub_loads(self) -> np.ndarray:
        """Time-weighted revolution mean of the HUB_LOADS (:func:`revolution_mean`)."""
        return revolution_mean(self.hub, self.step)

    def mean_rotor_speed(self) -> float:
        """Time-weighted revolution mean of the rotor speed (rad/s)."""
        return float(revolution_mean(np.asarray(self.rotor_speed)[:, None], self.step)[0])

    def mean_loads(self) -> np.ndarray:
        """Time-weighted mean (thrust, rolling, pitching moment): the trim's measure."""
        return self.mean_hub_loads()[[0, 3, 4]]


def tip_deflections(rotor: Rotor, state, t: float, psi: float | None = None) -> np.ndarray:
    """(blades, 3): flap, lag (m) and elastic torsion (rad) of each tip (module text), at hub
    azimuth ``psi`` (default: the prescribed speed times t)."""
    model = rotor.model
    psi = rotor.design.speed * t if psi is None else psi
    c, s = math.cos(psi), math.sin(psi)
    back = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])  # R_z(-psi)
    out = np.empty((len(rotor.tips), 3))
    for k, (root, tip, span) in enumerate(zip(rotor.roots, rotor.tips, rotor.spans, strict=True)):
        lead = np.cross([0.0, 0.0, 1.0], span)
        lead /= np.linalg.norm(lead)
        normal = np.cross(span, lead)
        d = back @ (model.positions[tip] + state.u[tip]) - model.positions[tip]
        r = vectorized.wm_rotation_tensor(state.c[[root, tip]])
        relative = r[0].T @ r[1]
        phi = vectorized.wm_to_rotation_vector(vectorized.wm_from_rotation_tensor(relative))
        out[k] = (d @ normal, d @ lead, phi @ span)
    return out


def record_revolution(plant: CoupledRotor, rotor: Rotor) -> TrimRecord:
    """March one revolution recording every step (:class:`TrimRecord`)."""
    record = TrimRecord()

    def on_step(p: CoupledRotor, step, loads, airloads) -> None:
        record.step.append(step.time - (record.time[-1] if record.time else start))
        record.time.append(step.time)
        psi = p.rotor_speed() * step.time if p.clock is None else p.clock(step.time)
        record.hub_azimuth.append(psi)
        record.rotor_speed.append(p.rotor_speed(step))
        record.hub.append([getattr(loads, name) for name in HUB_LOADS])
        record.m2cn.append([a.loads.m2cn for a in airloads])
        record.m2cm.append([a.loads.m2cm for a in airloads])
        record.alpha.append([a.loads.alpha for a in airloads])
        record.mach.append([a.loads.mach for a in airloads])
        if isinstance(p, HingedRotor):
            record.tip.append(p.tip_deflections(psi))
        else:
            record.tip.append(tip_deflections(rotor, step.state, step.time, psi))
        record.pitch.append(p.joint_angles(step))  # hinges and pitch bearings
        record.inflow.append(np.array(p.inflow.states, float))
        if hasattr(p.inflow, "miss_distances") and hasattr(p.inflow, "geometry"):  # a wake
            record.miss.append(p.inflow.miss_distances(airloads))
            if (len(record.time) - 1) % stride == 0:  # every stride-th step from the first
                record.wake_time.append(step.time)
                record.wake.append(p.inflow.geometry().copy())

    stride = max(1, plant.steps // WAKE_SNAPSHOTS)
    start = plant.state.time  # the revolution's start (a plant may update its state per step)
    plant.step_observer = on_step
    try:
        plant.revolution()
    finally:
        plant.step_observer = None
    return record


def azimuth(rotor: Rotor, t, hub_azimuth=None) -> np.ndarray:
    """Blade 1 azimuth in [0, 2 pi) at times ``t`` (the prescribed speed times t) or of the hub
    angles ``hub_azimuth`` (rad; a free shaft's); an angle that lands on a whole revolution up
    to the round-off of the summed steps (within 1e-9 rad below 2 pi) is 0, not 360 deg."""
    angle = rotor.design.speed * np.asarray(t) if hub_azimuth is None else hub_azimuth
    psi = np.mod(np.asarray(angle, float), 2.0 * math.pi)
    return np.where(psi > 2.0 * math.pi - 1e-9, 0.0, psi)


def station_radius(rotor: Rotor) -> np.ndarray:
    """Reference radius of the stations over R (blade 1; every blade has the same)."""
    d = rotor.design
    return (d.blade_start + rotor.blades[0].stations.arclength) / d.radius


def m2cn_at(rotor: Rotor, m2cn, r_bar: float) -> np.ndarray:
    """M^2 Cn (steps, stations) linearly interpolated to r/R = ``r_bar``, per step."""
    r = station_radius(rotor)
    return np.array([np.interp(r_bar, r, row) for row in np.asarray(m2cn)])
