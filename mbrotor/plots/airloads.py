"""Figures of a trimmed rotor: the plots of a HART II correlation study (PNG, matplotlib Agg).

Written next to the results file ``NAME.h5``:

- ``NAME_m2cn.png``: M^2 Cn at the chosen r/R (default 0.87) against blade 1 azimuth, with
  the measured M^2 Cn series at that radius overlaid (:mod:`mbrotor.io.measured`);
- ``NAME_measured_LABEL.png`` per measured airload series: measured and computed, whole and
  high-passed above 10/rev with the advancing and retreating windows of the metrics shaded;
- ``NAME_vortex_LABEL.png`` per vortex-location file: the measured centres and the nearest
  computed tip-vortex points, side (x-z) and top (x-y) views in H;
- ``NAME_dm2cn.png``: its azimuth derivative dM^2Cn/dpsi (per degree), by periodic central
  differences;
- ``NAME_disk.png``: M^2 Cn over the rotor disk (all blades' stations, top view, x aft, y
  to the advancing side, the wind from the left);
- ``NAME_tip.png``: tip flap, lead-lag (positive lead) and elastic torsion of blade 1;
- ``NAME_trim.txt``: the trim table.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mbrotor.plots.figures import save_figure


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def periodic_derivative(psi_deg: np.ndarray, value: np.ndarray) -> np.ndarray:
    """d value / d psi (per degree) of one revolution sampled at equal steps, by central
    differences with periodic wrap-around (second order)."""
    step = 360.0 / psi_deg.size
    return (np.roll(value, -1) - np.roll(value, 1)) / (2.0 * step)


def write_figures(path, case, outcome, rotor, table: str, comparisons=()) -> list[Path]:
    """Write the figures and trim table of a trimmed case (module text); their paths.
    ``comparisons``: those of :func:`mbrotor.io.measured.compare`."""
    from mbrotor.io.measured import AirloadComparison, comparison_labels
    from mbrotor.rotor.record import azimuth, m2cn_at

    plt = _pyplot()
    path = Path(path)
    stem = path.with_suffix("")
    a = outcome.record.arrays()
    psi = np.degrees(azimuth(rotor, a["time"], a["hub_azimuth"]))
    order = np.argsort(psi)
    psi = psi[order]
    r_bar = case.output.m2cn_radius
    m2cn = m2cn_at(rotor, a["m2cn"][order, 0], r_bar)
    title = f"{case.name} ({case.inflow_name} inflow)"
    written = []

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(psi, m2cn, label="mbrotor")
    for item in comparisons:
        if isinstance(item, AirloadComparison) and item.quantity == "m2cn":
            if abs(item.r_bar - r_bar) < 1e-9:
                series = item.series
                ax.plot(series.psi_deg, series.value, "k.", markersize=3, label=series.name)
    ax.set(
        xlabel="azimuth psi (deg)", ylabel=f"M²Cn at r/R = {r_bar:g}", xlim=(0, 360), title=title
    )
    ax.set_xticks(range(0, 361, 45))
    ax.grid(alpha=0.3)
    ax.legend()
    written.append(save_figure(fig, f"{stem}_m2cn.png"))

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(psi, periodic_derivative(psi, m2cn))
    ax.set(xlabel="azimuth psi (deg)", ylabel="dM²Cn/dψ (1/deg)", xlim=(0, 360), title=title)
    ax.set_xticks(range(0, 361, 45))
    ax.grid(alpha=0.3)
    written.append(save_figure(fig, f"{stem}_dm2cn.png"))

    written.append(_disk_map(plt, f"{stem}_disk.png", psi, a["m2cn"][order], rotor, title))

    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    tip = a["tip"][order, 0]
    rows = ((tip[:, 0] * 1e3, "flap (mm, up)"), (tip[:, 1] * 1e3, "lag (mm, lead +)"))
    rows += ((np.degrees(tip[:, 2]), "elastic torsion (deg)"),)
    for ax, (values, label) in zip(axes, rows, strict=True):
        ax.plot(psi, values)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_title(f"{title}: blade 1 tip")
    axes[-1].set(xlabel="azimuth psi (deg)", xlim=(0, 360))
    axes[-1].set_xticks(range(0, 361, 45))
    written.append(save_figure(fig, f"{stem}_tip.png"))

    if a["wake"].size:  # free wake: the tip vortices at the end of the revolution
        written.append(_wake_views(plt, f"{stem}_wake.png", a["wake"][-1], rotor, title))
        written.append(_miss_distance(plt, f"{stem}_miss.png", psi, a["miss"][order], title))

    for item, label in zip(comparisons, comparison_labels(comparisons), strict=True):
        if isinstance(item, AirloadComparison):
            written.append(_measured_airload(plt, f"{stem}_measured_{label}.png", item, title))
        else:
            shots = np.degrees(azimuth(rotor, a["wake_time"]))
            name = f"{stem}_vortex_{label}.png"
            written.append(_measured_vortices(plt, name, item, (shots, a["wake"]), rotor, title))

    text = Path(f"{stem}_trim.txt")
    text.write_text(table + "\n", encoding="utf-8")
    written.append(text)
    return written


def _disk_map(plt, name, psi_deg, m2cn, rotor, title) -> Path:
    """M^2 Cn of all blades over the disk: blade k at psi + 360 (k - 1) / Nb."""
    from mbrotor.rotor.record import station_radius

    r = station_radius(rotor)
    nb = m2cn.shape[1]
    psi_all = np.concatenate([psi_deg + 360.0 * k / nb for k in range(nb)]) % 360.0
    values = np.concatenate([m2cn[:, k] for k in range(nb)])
    order = np.argsort(psi_all)
    psi_all, values = psi_all[order], values[order]
    psi_closed = np.append(psi_all, psi_all[0] + 360.0)
    values = np.vstack([values, values[:1]])
    rr, pp = np.meshgrid(r, np.radians(psi_closed))
    x, y = rr * np.cos(pp), rr * np.sin(pp)
    fig, ax = plt.subplots(figsize=(6, 5.5))
    mesh = ax.pcolormesh(x, y, values, shading="gouraud", cmap="RdBu_r")
    fig.colorbar(mesh, ax=ax, label="M²Cn")
    ax.add_patch(plt.Circle((0, 0), 1.0, fill=False, lw=0.8))
    ax.set_aspect("equal")
    ax.set(xlabel="x/R (aft, psi = 0)", ylabel="y/R (advancing side, psi = 90°)", title=title)
    ax.annotate("wind", xy=(-0.75, 1.12), xytext=(-1.1, 1.12), arrowprops={"arrowstyle": "->"})
    return save_figure(fig, name)


def _wake_views(plt, name, markers, rotor, title) -> Path:
    """Top (x-y) and side (x-z) views of the tip-vortex markers (blades, ages, 3), over R."""
    radius = rotor.design.radius
    m = np.asarray(markers) / radius
    fig, (top, side) = plt.subplots(2, 1, figsize=(8, 7.5), height_ratios=(3, 1.3))
    for b in range(m.shape[0]):
        line = top.plot(m[b, :, 0], m[b, :, 1], lw=0.8, label=f"blade {b + 1}")[0]
        side.plot(m[b, :, 0], m[b, :, 2], lw=0.8, color=line.get_color())
        top.plot(m[b, 0, 0], m[b, 0, 1], "o", color=line.get_color(), ms=3)
    top.add_patch(plt.Circle((0, 0), 1.0, fill=False, lw=0.8, ls="--"))
    top.set_aspect("equal")
    top.set(ylabel="y/R (advancing side +)", title=f"{title}: tip vortices, top view")
    top.legend(fontsize=7, loc="upper right")
    side.axvspan(-1.0, 1.0, color="0.9")
    side.set(xlabel="x/R (downstream, aft +)", ylabel="z/R (up)", title="side view")
    for ax in (top, side):
        ax.grid(alpha=0.3)
    return save_figure(fig, name)


def _miss_distance(plt, name, psi_deg, miss, title) -> Path:
    """Each blade's distance to the nearest far-wake tip vortex over the revolution."""
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.semilogy(psi_deg, np.maximum(miss[:, 0], 1e-4), label="blade 1")
    ax.set(xlabel="azimuth psi (deg)", ylabel="miss distance (m)", xlim=(0, 360), title=title)
    ax.set_xticks(range(0, 361, 45))
    ax.grid(alpha=0.3, which="both")
    return save_figure(fig, name)


def _measured_airload(plt, name, item, title) -> Path:
    """A measured airload series against the computed one: whole, and above the cutoff."""
    from mbrotor.rotor.correlation import ADVANCING_DEG, RETREATING_DEG, uniform_revolution
    from mbrotor.rotor.metrics import high_pass

    m, series = item.metrics, item.series
    fig, (whole, high) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    whole.plot(item.psi_computed, item.computed, label="mbrotor")
    whole.plot(series.psi_deg, series.value, "k.", markersize=2, label=series.name)
    whole.set(
        ylabel=f"{series.quantity} at r/R = {item.r_bar:g}",
        title=f"{title}: r {m.pearson_r:.3f}, RMS {m.rms_difference:.4f} to {m.cutoff_per_rev}/rev",
    )
    whole.legend(fontsize=8)
    for psi, values, style, label in (
        (item.psi_computed, item.computed, "-", "mbrotor"),
        (series.psi_deg, series.value, "k-", series.name),
    ):
        psi, values = uniform_revolution(psi, values, m.cutoff_per_rev)
        high.plot(psi, high_pass(values, m.cutoff_per_rev), style, lw=0.8, label=label)
    for window in (ADVANCING_DEG, RETREATING_DEG):
        high.axvspan(*window, color="0.92")
    high.set(
        xlabel="azimuth psi (deg)",
        ylabel=f"above {m.cutoff_per_rev}/rev",
        xlim=(0, 360),
    )
    high.set_xticks(range(0, 361, 45))
    for ax in (whole, high):
        ax.grid(alpha=0.3)
    return save_figure(fig, name)


def _measured_vortices(plt, name, item, snapshots, rotor, title) -> Path:
    """Measured vortex centres (tip: dots, inboard: crosses) and the nearest computed
    tip-vortex points (circles), joined, over the computed tip vortices at the first
    centre's azimuth (thin lines); side and top views over R."""
    from mbrotor.rotor.correlation import wake_at_azimuth

    radius = rotor.design.radius
    loc, miss = item.locations, item.miss
    measured, nearest, tip = loc.points / radius, miss.nearest / radius, ~loc.inboard
    psi = loc.psi_deg[tip][0] if tip.any() else loc.psi_deg[0]
    wake = wake_at_azimuth(psi, *snapshots, rotor.design.n_blades) / radius
    fig, (side, top) = plt.subplots(2, 1, figsize=(8, 7), height_ratios=(1.3, 2))
    for ax, (i, j) in ((side, (0, 2)), (top, (0, 1))):
        for b, line in enumerate(wake):
            label = f"mbrotor tip vortices, psi = {psi:g} deg" if b == 0 else None
            ax.plot(line[:, i], line[:, j], lw=0.7, color="tab:green", alpha=0.6, label=label)
        ax.plot(measured[tip, i], measured[tip, j], "k.", ms=4, label="measured (tip)")
        ax.plot(measured[~tip, i], measured[~tip, j], "kx", ms=4, label="measured (inboard)")
        ax.plot(nearest[tip, i], nearest[tip, j], "o", mfc="none", ms=4, label="mbrotor nearest")
        for a, b in zip(measured[tip], nearest[tip], strict=True):
            ax.plot([a[i], b[i]], [a[j], b[j]], "r-", lw=0.6)
        ax.grid(alpha=0.3)
    d = miss.distance[tip]
    summary = f"mean {d.mean() * 1e3:.0f} mm, max {d.max() * 1e3:.0f} mm" if d.size else ""
    side.set(ylabel="z/R (up the shaft)", title=f"{title}: {loc.path.stem} {summary}")
    side.legend(fontsize=7)
    top.add_patch(plt.Circle((0, 0), 1.0, fill=False, lw=0.8, ls="--"))
    top.set_aspect("equal")
    top.set(xlabel="x/R (aft +)", ylabel="y/R (advancing side +)")
    return save_figure(fig, name)
