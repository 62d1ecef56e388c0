"""Figures of the UH-60 sweeps (the keys of :mod:`validation.uh60.cases`)."""

from __future__ import annotations

from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from validation.uh60.rotor import MODELS  # noqa: E402

LABELS = {
    "glauert": "Glauert",
    "pitt_peters": "Pitt-Peters",
    "state_space_wake": "state-space wake",
}


def _panels(keys: dict, x: str, names: tuple, ylabels: tuple, path: Path, title: str, xlabel: str):
    fig, axes = plt.subplots(
        1, len(names), figsize=(4.2 * len(names), 3.6), constrained_layout=True
    )
    for ax, name, ylabel in zip(axes, names, ylabels, strict=True):
        for model in MODELS:
            ax.plot(keys[x], keys[f"{name}_{model}"], "o-", ms=3, label=LABELS[model])
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle(title)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_trim_sweep(keys: dict, path: Path) -> None:
    """theta0, theta1c, theta1s and the blowback beta1c against forward speed."""
    names = ("theta0_deg", "theta1c_deg", "theta1s_deg", "beta1c_deg")
    labels = ("theta0 (deg)", "theta1c (deg)", "theta1s (deg)", "beta1c (deg)")
    title = "UH-60-like rotor: trim to 60 710 N, zero hub moments"
    _panels(keys, "speed_m_s", names, labels, path, title, "forward speed (m/s)")


def plot_steady_sweep(keys: dict, path: Path) -> None:
    """Flapping, thrust, torque and hub moments at 8 deg collective against head wind."""
    names = ("beta0_deg", "beta1c_deg", "beta1s_deg", "thrust_N", "torque_Nm", "roll_moment_Nm")
    names += ("pitch_moment_Nm",)
    labels = tuple(
        n.replace("_deg", " (deg)").replace("_Nm", " (N m)").replace("_N", " (N)") for n in names
    )
    title = "UH-60-like rotor: collective 8 deg, zero cyclic"
    _panels(keys, "speed_m_s", names, labels, path, title, "head wind (m/s)")


def plot_gust(keys: dict, path: Path) -> None:
    """Thrust, torque and hub moments against time through the gust, hover and 35 m/s."""
    names = ("thrust_N", "torque_Nm", "roll_Nm", "pitch_Nm")
    fig, axes = plt.subplots(2, 4, figsize=(16, 6.5), constrained_layout=True, sharex=True)
    for row, label in zip(axes, ("hover", "35"), strict=True):
        for ax, name in zip(row, names, strict=True):
            for model in MODELS:
                t = keys[f"time_s_{label}_{model}"]
                ax.plot(t, keys[f"{name}_{label}_{model}"], lw=1, label=LABELS[model])
            ax.set_title(f"{name.split('_')[0]} ({'hover' if label == 'hover' else '35 m/s'})")
            ax.grid(alpha=0.3)
        row[0].legend(fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("time from the gust's start (s)")
    fig.suptitle("UH-60-like rotor: one sine gust from psi = 45 deg")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_hinge_coordinates(keys: dict, path: Path) -> None:
    """Blade 1's flap angle over the last revolution, hinge coordinates against the stiff-beam
    blades, in hover and at 30 m/s."""
    runs = {
        "hinge_coordinates_5deg": "hinge coordinates, 5 deg",
        "hinge_coordinates_10deg": "hinge coordinates, 10 deg",
        "stiff_beam_5deg": "stiff beam, 5 deg",
        "stiff_beam_2p5deg": "stiff beam, 2.5 deg",
    }
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.6), constrained_layout=True)
    for ax, (label, title) in zip(axes, (("hover", "hover"), ("30", "30 m/s")), strict=True):
        for run, name in runs.items():
            psi = keys[f"azimuth_deg_{label}_{run}"]
            order = sorted(range(len(psi)), key=psi.__getitem__)
            ax.plot([psi[i] for i in order], [keys[f"beta_deg_{label}_{run}"][i] for i in order],
                    label=name)  # fmt: skip
        ax.set_xlabel("azimuth (deg)")
        ax.set_ylabel("flap angle (deg)")
        ax.set_title(f"{title}: thrust {keys[f'thrust_difference_{label}']:+.2%} against the "
                     "beam at 2.5 deg", fontsize=9)  # fmt: skip
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("UH-60-like rotor, controls "
                 + ", ".join(f"{c:g}" for c in keys["controls_deg"]) + " deg")  # fmt: skip
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_linear(keys: dict, labels: list, path: Path) -> None:
    """The linear maps' exponents per rev (decay against frequency), each mode coloured by
    the state group with the largest share; the blades' own (hinge block) as open circles."""
    fig, axes = plt.subplots(
        1, len(labels), figsize=(4.2 * len(labels), 4.0), constrained_layout=True
    )
    colours = {"flap": "C0", "lag": "C1", "inflow states": "C2", "wake markers": "C2"}
    colours |= {"wake circulation": "C3"}
    for ax, label in zip(axes, labels, strict=True):
        if f"exponents_real_{label}" not in keys:
            ax.set_title(f"{label}: {keys.get(f'status_{label}', 'no map')}")
            continue
        re, im = (
            np.array(keys[f"exponents_real_{label}"]),
            np.array(keys[f"exponents_imag_{label}"]),
        )
        groups = [
            k[len("participation_") : -len(label) - 1]
            for k in keys
            if k.startswith("participation_") and k.endswith(label)
        ]
        shares = np.array([keys[f"participation_{g}_{label}"] for g in groups])
        top = np.argmax(shares, axis=0)
        for k, g in enumerate(groups):
            name = g.replace("_", " ")
            pick = top == k
            if pick.any():
                ax.plot(re[pick], im[pick], "o", ms=3.5, color=colours.get(name, "0.6"), label=name)
        ax.plot(
            keys[f"blade_exponents_real_{label}"],
            keys[f"blade_exponents_imag_{label}"],
            "o",
            mfc="none",
            mec="k",
            ms=7,
            label="blades alone",
        )
        ax.set_xlim(-1.1, 0.15)
        ax.set_ylim(-2.2, 2.2)  # per rev; the scheme's fast memory modes lie beyond
        ax.axvline(0.0, color="0.5", lw=0.8)
        ax.set_xlabel("decay (per rev)")
        ax.set_ylabel("frequency (per rev)")
        ax.set_title(f"{label.replace('_', ' ')}: {keys[f'states_{label}']} states", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("UH-60-like rotor: linear maps with the inflow or wake states (10 deg steps)")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
