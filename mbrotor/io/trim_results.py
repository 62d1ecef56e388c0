"""The HDF5 of a trim (format ``mbrotor-trim``, docs/hdf5-schema.md) and its plain-text trim
table. The file holds the trim result and history, the recorded revolution, the provenance
and the case text; it is written as ``NAME.h5.partial`` and renamed when complete, or when
the run stopped on request after a whole revolution (``status = "interrupted"``); a failed
run, or one stopped inside a revolution, keeps the ``.partial`` name. A live run rewrites its
``.partial`` after every revolution (``status = "running"``, the trim history so far), so a
killed run leaves it behind; every file but a complete one carries the checkpoint of its last
whole revolution (the group ``checkpoint``, :mod:`mbrotor.io.checkpoint`), which
``mbrotor trim --resume`` takes on. Measured data compared with the revolution go into the group
``correlation`` (one subgroup per series or vortex file, docs/measured-data.md) and into
the trim table."""

from __future__ import annotations

import math
import os
from pathlib import Path

import h5py
import numpy as np

from mbrotor.io.checkpoint import write_trim_checkpoint
from mbrotor.io.digest import stamp_digest
from mbrotor.io.hdf5_files import partial_path, write_provenance
from mbrotor.io.measured import AirloadComparison, VortexComparison, comparison_labels
from mbrotor.io.rotor_case import RotorCase
from mbrotor.rotor.builder import Rotor
from mbrotor.rotor.correlation import ADVANCING_DEG, CUTOFF_PER_REV, RETREATING_DEG
from mbrotor.rotor.metrics import autorotation_keys, summary, working_state
from mbrotor.rotor.record import HUB_LOADS, azimuth, station_radius
from mbrotor.rotor.trim_run import TrimOutcome

FORMAT = "mbrotor-trim"
SCHEMA_VERSION = "1.0"


#: wake settings written as attributes of ``wake`` when the wake has them (name, attribute)
_WAKE_ATTRIBUTES = (
    ("scheme", "scheme"),
    ("near_wake_steps", "near_steps"),
    ("tip_core_radius", "tip_core_radius"),
    ("tip_core_radius", "core_radius"),
    ("near_core_radius", "near_core_radius"),
    ("wake_age", "wake_age"),
    ("integrator", "integrator"),
    ("shed", "shed"),
)


def _put(group, name, data, units, description):
    ds = group.create_dataset(name, data=np.asarray(data))
    ds.attrs["units"] = units
    ds.attrs["description"] = description


def write_trim(path, case: RotorCase, outcome: TrimOutcome, rotor: Rotor, comparisons=()) -> Path:
    """The HDF5 of a trim (module text); returns the file written (final or .partial). The
    ``.partial`` is replaced whole (written beside it, then renamed onto it), so a run killed
    while writing a checkpoint keeps the previous one. ``comparisons``: those of
    :func:`mbrotor.io.measured.compare`, written by :func:`write_correlation`."""
    path = Path(path)
    partial = partial_path(path)
    partial.parent.mkdir(parents=True, exist_ok=True)
    fresh = partial.with_name(partial.name + ".new")
    with h5py.File(fresh, "w", track_order=True) as f:
        write_provenance(f, FORMAT, SCHEMA_VERSION, case.text, case.name)
        f.attrs["status"] = outcome.status
        f.attrs["message"] = outcome.message
        f.attrs["revolutions"] = outcome.revolutions
        f.attrs["wall_s"] = outcome.wall_s
        if outcome.real_time is not None:  # wall over simulated time: whole run, step median
            f.attrs["real_time_ratio"] = outcome.real_time.whole
            f.attrs["real_time_ratio_median"] = outcome.real_time.median
        f.attrs["rotor_speed"] = rotor.design.speed
        f.attrs["radius"] = rotor.design.radius
        f.attrs["blades"] = rotor.design.n_blades
        f.attrs["inflow_model"] = case.inflow_name
        f.attrs["blade_formulation"] = getattr(rotor.design.blade, "formulation", "elastic")

        g = f.create_group("trim")
        c = rotor.controls.controls
        _put(g, "controls_deg", np.degrees(c.vector()), "deg", "theta0, theta1c, theta1s")
        hhc = sorted(c.harmonics.items())
        _put(g, "hhc_harmonic", [n for n, _ in hhc], "1", "higher-harmonic orders n")
        _put(
            g,
            "hhc_deg",
            np.degrees([v for _, v in hhc]).reshape(-1, 2),
            "deg",
            "(theta_nc, theta_ns)",
        )
        if case.targets is not None:
            _put(
                g,
                "targets",
                case.targets.vector(),
                "N, N m, N m",
                "thrust, rolling, pitching moment",
            )
        if outcome.result is not None:
            _put(
                g,
                "loads",
                outcome.result.loads,
                "N, N m, N m",
                "trimmed revolution-mean T, roll, pitch",
            )
            _put(
                g,
                "sensitivity",
                outcome.result.sensitivity,
                "N/rad, N m/rad",
                "d(loads)/d(controls)",
            )
        if outcome.history:
            controls = np.array([np.degrees(u) for u, _ in outcome.history])
            loads = np.array([y for _, y in outcome.history])
            _put(g, "history_controls_deg", controls, "deg", "controls per trim update")
            _put(g, "history_loads", loads, "N, N m, N m", "measured loads per trim update")
        result = outcome.autorotation
        if result is not None and result.point is not None:
            write_autorotation(f.create_group("autorotation"), result)
        if outcome.record is not None:
            a = outcome.record.arrays()
            r = f.create_group("revolution")
            _put(r, "time", a["time"], "s", "time of each step of the recorded revolution")
            rec = outcome.record
            f.attrs["flow_state"] = working_state(
                rotor, rec.mean_loads()[0], rec.mean_rotor_speed()
            )
            psi = azimuth(rotor, a["time"], a["hub_azimuth"])
            _put(r, "azimuth_deg", np.degrees(psi), "deg", "blade 1 azimuth")
            _put(r, "rotor_speed", a["rotor_speed"], "rad/s", "hub speed about the shaft")
            for i, name in enumerate(HUB_LOADS):
                units = {"torque": "N m", "power": "W"}.get(
                    name, "N m" if "moment" in name else "N"
                )
                _put(
                    r, name, a["hub"][:, i], units, f"hub {name.replace('_', ' ')} (HART II signs)"
                )
            _put(r, "station_r", station_radius(rotor), "1", "station radius over R")
            _put(r, "m2cn", a["m2cn"], "1", "M^2 Cn [step, blade, station]")
            _put(r, "m2cm", a["m2cm"], "1", "M^2 Cm about the quarter chord [step, blade, station]")
            _put(r, "alpha_deg", np.degrees(a["alpha"]), "deg", "angle of attack at 3/4 chord")
            _put(r, "mach", a["mach"], "1", "in-plane Mach number [step, blade, station]")
            _put(r, "tip_flap", a["tip"][..., 0], "m", "tip flap deflection, up [step, blade]")
            _put(r, "tip_lag", a["tip"][..., 1], "m", "tip lag deflection, positive lead")
            _put(
                r,
                "tip_torsion_deg",
                np.degrees(a["tip"][..., 2]),
                "deg",
                "tip elastic torsion, nose up",
            )
            angles = np.degrees(a["pitch"])  # every revolute joint of the model
            _put(
                r,
                "pitch_bearing_deg",
                angles[:, rotor.joints_of("pitch")],
                "deg",
                "pitch-bearing angle",
            )
            for kind, meaning in (
                ("flap", "flap hinge angle, up"),
                ("lag", "lag hinge angle, aft"),
            ):
                if rotor.joints_of(kind):
                    _put(r, f"{kind}_hinge_deg", angles[:, rotor.joints_of(kind)], "deg", meaning)
            _put(r, "inflow_states", a["inflow"], "1", "inflow model states per step")
            if a["miss"].size:
                _put(r, "miss_distance", a["miss"], "m", "blade to nearest far-wake tip vortex")
                w = f.create_group("wake")
                settings = rotor.inflow.settings
                w.attrs["model"] = case.inflow_name
                w.attrs["revolutions"] = settings.revolutions
                w.attrs["dzeta_deg"] = math.degrees(settings.dzeta)
                w.attrs["eddy_viscosity_a1"] = settings.a1
                for name, attribute in _WAKE_ATTRIBUTES:
                    if hasattr(settings, attribute):
                        w.attrs[name] = getattr(settings, attribute)
                _put(w, "time", a["wake_time"], "s", "time of each snapshot")
                ds = w.create_dataset(
                    "tip_markers", data=a["wake"], chunks=True, compression="gzip"
                )
                ds.attrs["units"] = "m"
                ds.attrs["description"] = "tip-vortex markers [snapshot, blade, wake age, xyz]"
        if outcome.linear is not None:
            _write_linear(f.create_group("linear"), outcome.linear)
        if comparisons:
            write_correlation(f.create_group("correlation"), comparisons)
        if outcome.checkpoint is not None and outcome.status != "complete":
            write_trim_checkpoint(f, outcome.checkpoint, outcome.revolutions)
    stamp_digest(fresh)
    os.replace(fresh, partial)
    if outcome.status == "complete" or (
        outcome.status == "interrupted" and outcome.whole_revolutions
    ):  # a stop on request after a whole revolution is a complete file, marked interrupted
        partial.replace(path)
        return path
    return partial


def write_autorotation(group, result) -> None:
    """The group ``autorotation`` (docs/hdf5-schema.md): the trimmed (or closest) point of an
    :class:`mbrotor.rotor.autorotation_run.AutorotationResult`, its force balance and the
    iteration's history."""
    point = result.point
    group.attrs["reason"] = result.reason
    bare = ("airspeed", "descent_rate", "omega")  # written with their units below
    group.attrs.update({k: v for k, v in point.keys().items() if k not in bare})
    group.attrs.update(autorotation_keys(point))
    b = point.balance
    group.attrs.update(
        omega_rad_s=point.omega,
        path_angle_deg=math.degrees(b.path_angle),
        drag_N=b.drag,
        revolutions=point.revolutions,
        rebuilds=point.rebuilds,
    )
    _put(group, "inflow_states", point.inflow_states, "m/s", "revolution-mean inflow states, H")
    names = "torque / (T* R), thrust / T* - 1, roll / (T* R), pitch / (T* R)"
    _put(group, "residual", point.residual, "1", names)
    if point.history:
        z = np.array([u for u, _ in point.history])
        what = "mu, mu_d or theta0, theta1c, theta1s per measurement"
        _put(group, "history_unknowns", z, "1, 1 or rad, rad, rad", what)
        _put(group, "history_residual", np.array([r for _, r in point.history]), "1", names)


def write_correlation(group, comparisons) -> None:
    """The group ``correlation`` (docs/measured-data.md): per airload series its metrics as
    attributes and both curves, per vortex file the centres, the nearest computed points and
    their distances."""
    group.attrs["cutoff_per_rev"] = CUTOFF_PER_REV
    group.attrs["advancing_deg"] = ADVANCING_DEG
    group.attrs["retreating_deg"] = RETREATING_DEG
    for item, label in zip(comparisons, comparison_labels(comparisons), strict=True):
        if isinstance(item, AirloadComparison):
            g = group.create_group(label)
            g.attrs.update(kind="airload", source=item.series.source)
            g.attrs.update(quantity=item.series.quantity, computed=item.quantity)
            g.attrs.update(r_bar=item.r_bar, radius_source=item.radius_source)
            g.attrs.update(_airload_scalars(item))
            _put(g, "measured_psi_deg", item.series.psi_deg, "deg", "blade 1 azimuth, measured")
            _put(g, "measured", item.series.value, "1", f"measured {item.series.quantity}")
            _put(g, "computed_psi_deg", item.psi_computed, "deg", "blade 1 azimuth, computed")
            _put(g, "computed", item.computed, "1", f"computed {item.quantity} at r_bar")
            continue
        loc, miss = item.locations, item.miss
        g = group.create_group(label)
        tip = ~loc.inboard
        g.attrs.update(kind="vortex", source=str(loc.path), title=loc.title)
        g.attrs.update(zone_names=list(loc.zone_names) or [""], dzeta_deg=item.dzeta_deg)
        g.attrs["tip_points"] = int(tip.sum())
        g.attrs["mean_distance"] = float(np.mean(miss.distance[tip])) if tip.any() else np.nan
        g.attrs["max_distance"] = float(np.max(miss.distance[tip])) if tip.any() else np.nan
        _put(g, "zone", loc.zone, "1", "zone index into the zone_names attribute")
        _put(g, "psi_deg", loc.psi_deg, "deg", "blade 1 azimuth of each centre")
        _put(g, "measured", loc.points, "m", "measured vortex centre in H [point, xyz]")
        _put(g, "inboard", loc.inboard, "1", "centre of an inboard (not tip) vortex zone")
        _put(g, "nearest", miss.nearest, "m", "nearest point of the computed tip vortices")
        _put(g, "distance", miss.distance, "m", "measured centre to nearest; NaN inboard")
        _put(g, "blade", miss.blade + 1, "1", "blade (1..Nb) of the nearest tip vortex")
        _put(g, "wake_age_deg", miss.age_index * item.dzeta_deg, "deg", "its wake age")


def _airload_scalars(item: AirloadComparison) -> dict:
    m = item.metrics
    keys = {
        "mean_measured": m.mean_measured,
        "mean_computed": m.mean_computed,
        "pearson_r": m.pearson_r,
        "rms_difference": m.rms_difference,
    }
    for side in ("advancing", "retreating"):
        for who in ("measured", "computed"):
            events = getattr(m, f"{side}_{who}")
            keys[f"{side}_{who}_psi_max_deg"] = events.psi_max_deg
            keys[f"{side}_{who}_psi_min_deg"] = events.psi_min_deg
            keys[f"{side}_{who}_peak_to_peak"] = events.peak_to_peak
    return keys


def correlation_lines(comparisons) -> list[str]:
    """The trim table's lines of the measured-data comparisons: mbrotor's value first, the
    measured one in parentheses."""
    lines = []
    for item in comparisons:
        if isinstance(item, VortexComparison):
            tip = ~item.locations.inboard
            d = item.miss.distance[tip]
            text = f"{d.mean():.4f} m mean, {d.max():.4f} m max" if d.size else "no tip vortex"
            lines.append(
                f"  measured {item.locations.path.stem}: {tip.sum()} tip-vortex centres "
                f"({(~tip).sum()} inboard left out), distance to the computed tip vortices {text}"
            )
            continue
        m = item.metrics
        lines.append(
            f"  measured {item.series.name} ({item.series.quantity} at r/R {item.r_bar:g}, "
            f"radius from the {item.radius_source}), to {m.cutoff_per_rev}/rev: mean "
            f"{m.mean_computed:.4g} (measured {m.mean_measured:.4g}), r {m.pearson_r:.3f}, "
            f"RMS difference {m.rms_difference:.3g}"
        )
        for side in ("advancing", "retreating"):
            c, e = getattr(m, f"{side}_computed"), getattr(m, f"{side}_measured")
            lines.append(
                f"    above {m.cutoff_per_rev}/rev, {side}: peak-to-peak {c.peak_to_peak:.3g} "
                f"({e.peak_to_peak:.3g}), max at {c.psi_max_deg:.1f} ({e.psi_max_deg:.1f}) deg, "
                f"min at {c.psi_min_deg:.1f} ({e.psi_min_deg:.1f}) deg"
            )
    return lines


def _write_linear(g, modes) -> None:
    """The linear map's modes (mbrotor.rotor.linear_map.LinearModes; docs/hdf5-schema.md)."""
    g.attrs["frame"] = modes.frame
    g.attrs["period_s"] = modes.period
    g.attrs["states"] = modes.n_states
    g.attrs["wall_s"] = modes.wall_s
    lam, own = modes.exponents, modes.blade_exponents
    _put(g, "exponent_real", lam.real, "1/s", "decay rate of each mode, least damped first")
    _put(g, "exponent_imag", lam.imag, "rad/s", "frequency of each mode (modulo the frame's)")
    names = list(modes.participation)
    share = np.array([modes.participation[n] for n in names]).T.reshape(lam.size, len(names))
    _put(g, "participation", share, "1", "each state group's share of each mode")
    g["participation"].attrs["groups"] = names
    _put(g, "blade_exponent_real", own.real, "1/s", "the blades alone (hinge block)")
    _put(g, "blade_exponent_imag", own.imag, "rad/s", "the blades alone (hinge block)")
    _put(g, "fixed_point_residual", list(modes.residual.values()), "state units", "max |G(X)-X|")
    g["fixed_point_residual"].attrs["groups"] = list(modes.residual)
    _put(g, "steady_gain", modes.steady_gain, "N/rad, N m/rad", "d(hub loads)/d(controls)")
    g["steady_gain"].attrs["outputs"] = list(modes.outputs)
    g["steady_gain"].attrs["inputs"] = list(modes.inputs)


def trim_table(case: RotorCase, outcome: TrimOutcome, rotor: Rotor, comparisons=()) -> str:
    """A plain-text table of the trim: controls, targets and achieved loads, and the
    measured-data comparisons (computed vs measured, :func:`correlation_lines`)."""
    keys = summary(outcome, rotor, case.output.m2cn_radius)
    lines = [
        f"trim of {case.name} ({case.inflow_name} inflow, {outcome.revolutions} revolutions, "
        f"{outcome.wall_s:.0f} s)"
    ]
    lines.append(f"  theta0  {keys['theta0_deg']:8.3f} deg")
    lines.append(f"  theta1c {keys['theta1c_deg']:8.3f} deg")
    lines.append(f"  theta1s {keys['theta1s_deg']:8.3f} deg")
    for n, (cos_n, sin_n) in sorted(rotor.controls.controls.harmonics.items()):
        lines.append(
            f"  theta{n}c {math.degrees(cos_n):7.3f} deg, "
            f"theta{n}s {math.degrees(sin_n):7.3f} deg (given)"
        )
    target = case.targets.vector() if case.targets is not None else [None] * 3
    if "thrust_needed_N" in keys:  # an autorotation trim: the force balance's thrust
        target = [keys["thrust_needed_N"], 0.0, 0.0]
    names = (
        ("thrust_N", "thrust", "N"),
        ("roll_moment_Nm", "roll moment", "N m"),
        ("pitch_moment_Nm", "pitch moment", "N m"),
    )
    for (key, label, units), goal in zip(names, target, strict=True):
        aim = "(no trim)" if goal is None else f"(target {goal:.2f})"
        lines.append(f"  {label:<13}{keys[key]:10.2f} {units:<4} {aim}")
    if "flow_state" in keys:
        speed = keys["rotor_speed_rad_s"]
        lines.append(f"  rotor speed  {speed:10.3f} rad/s, flow state: {keys['flow_state']}")
    if "torque_Nm" in keys:
        aim = " (target 0)" if "descent_rate_m_s" in keys else ""
        lines.append(f"  torque       {keys['torque_Nm']:10.2f} N m{aim}")
    if "descent_rate_m_s" in keys:
        lines.append(
            f"  autorotation at {keys['airspeed_m_s']:.2f} m/s ({keys['airspeed_kn']:.1f} kn): "
            f"descent {keys['descent_rate_m_s']:.3f} m/s ({keys['descent_rate_ft_min']:.0f} "
            f"ft/min), wake skew {keys['chi_deg']:.1f} deg, shaft tilt "
            f"{keys['shaft_tilt_deg']:.2f} deg aft"
        )
    if outcome.linear is not None:
        lines.append(linear_line(outcome.linear, rotor.design.speed))
    return "\n".join(lines + correlation_lines(comparisons))


def linear_line(modes, speed: float) -> str:
    """The linear map in one line: its states and the least damped mode, per rev."""
    lam = modes.exponents[0] / speed
    group = max(modes.participation, key=lambda n: modes.participation[n][0])
    return (
        f"  linear map   {modes.n_states} states ({modes.frame}), least damped "
        f"{lam.real:+.4f} ± {abs(lam.imag):.4f}i per rev ({group}), {modes.wall_s:.0f} s"
    )
