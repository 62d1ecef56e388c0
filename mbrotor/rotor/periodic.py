"""The periodic state of a rotor marched at fixed controls, by vector extrapolation of its
revolution-start states (docs/theory/coupling.md, "Periodic start").

At fixed controls a rotor's state at the start of revolution j, x_j, follows a map
x_(j+1) = F(x_j) whose fixed point x* is the periodic response. Near it
x_(j+1) - x* = M (x_j - x*), and the slowest modes of M (HART II: the lag mode, |lambda|
about 0.85 per revolution) decay for many revolutions. Minimal polynomial extrapolation
(MPE; Cabay & Jackson, SIAM J. Numer. Anal. 13, 1976; Sidi, *Vector Extrapolation Methods*,
2017, Ch. 1; for periodic steady states Skelboe, IEEE Trans. Circuits Syst. 27(3), 1980)
removes k of them at once: with the differences u_j = x_(j+1) - x_j, j = 0..k, the
coefficients c_0..c_(k-1), c_k = 1 minimize

    || W sum_j c_j u_j ||                                                          (P1)

(W: each block of the vector scaled by its largest magnitude over the iterates), and

    x* = sum_j c_j x_(j+1) / sum_j c_j                                             (P2)

is exact when the polynomial sum_j c_j lambda^j annihilates the start error (k modes
left). Its roots are the estimated eigenvalues of M; an extrapolation whose roots do not all
lie inside the unit circle (a mode that does not decay) or whose sum c_j vanishes is
refused.

The vector holds the structure's state (displacements, WM parameters, joint multipliers,
velocities, true and algorithmic accelerations) and a finite-state inflow's (states, rate,
the loading of the last step). Only such plants are extrapolated: a prescribed rotor speed,
a steady free stream, quasi-steady sections and a finite-state inflow; a wake, unsteady
sections, gusts or a free shaft carry state the vector does not (:func:`extrapolable`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from mbrotor.aeroelastic.inflow import RotorInflow
from mbrotor.rotor.trim import CoupledRotor


@dataclass(frozen=True)
class Extrapolation:
    """What (P1)-(P2) gave: the periodic state (blocks of :func:`plant_vector`), the
    estimated eigenvalues of the revolution map (per revolution) and, when refused, why."""

    blocks: list | None  # of plant_vector, None when refused
    eigenvalues: np.ndarray
    reason: str = ""


def extrapolable(plant: CoupledRotor) -> str:
    """'' when the plant's state is all in :func:`plant_vector`, else why not."""
    if not isinstance(plant, CoupledRotor):
        return "the blades are in hinge coordinates (their settling is cheap)"
    if not isinstance(plant.inflow, RotorInflow):
        return "the inflow is a wake"
    if plant.aero.snapshot() is not None:
        return "the sections are unsteady"
    if plant.ground is not None:
        return "the rotor speed is free"
    if plant.free_stream is not None:
        return "the free stream has gusts"
    return ""


def _blocks(plant: CoupledRotor) -> list[np.ndarray]:
    s = plant.state
    states, loading, _, rate = plant.inflow.snapshot()
    return [
        s.state.u,
        s.state.c,
        s.state.multipliers,
        s.motion.velocity,
        s.motion.acceleration,
        s.pseudo,
        states,
        np.zeros_like(states) if rate is None else rate,
        loading.normal_force,
    ]


def plant_vector(plant: CoupledRotor) -> list[np.ndarray]:
    """The plant's state at the start of a revolution, as blocks of :func:`set_plant_vector`
    (copies)."""
    return [np.array(b, float, copy=True) for b in _blocks(plant)]


def set_plant_vector(plant: CoupledRotor, blocks: list[np.ndarray]) -> None:
    """Put blocks of :func:`plant_vector` into the plant; the predictor starts afresh (no
    earlier steps), the time and the joints' unwrapped angles stay the plant's."""
    u, c, lam, v, a, pseudo, states, rate, normal = blocks
    s = plant.state
    state = dataclasses.replace(s.state, u=u.copy(), c=c.copy(), multipliers=lam.copy())
    motion = dataclasses.replace(s.motion, velocity=v.copy(), acceleration=a.copy())
    plant.state = dataclasses.replace(
        s, state=state, motion=motion, pseudo=pseudo.copy(), past=(), extrapolate=True
    )
    _, loading, time, _ = plant.inflow.snapshot()
    loading = dataclasses.replace(loading, normal_force=normal.copy())
    plant.inflow.restore((states.copy(), loading, time, rate.copy()))


#: the block of :func:`plant_vector` that holds WM parameters, and the largest change of
#: one between revolution starts that is still motion: a rescaled parameter (a rotation
#: passing pi, c -> c (1 - 16 / |c|^2) ...) jumps by about 8, and a combination of two
#: representations would be no rotation at all
ROTATION_BLOCK, ROTATION_JUMP = 1, 1.0


def extrapolate(
    iterates: list[list[np.ndarray]], rotation_block: int | None = None
) -> Extrapolation:
    """MPE (P1)-(P2) of k + 2 successive revolution-start states (lists of blocks, as
    :func:`plant_vector` gives them), k = len(iterates) - 2 >= 1; ``rotation_block``: the
    block of WM parameters, checked for a change of representation (:data:`ROTATION_JUMP`)."""
    k = len(iterates) - 2
    if k < 1:
        raise ValueError(f"extrapolate: needs at least 3 iterates, got {len(iterates)}")
    n_blocks = len(iterates[0])
    if rotation_block is not None:
        rotations = np.array([it[rotation_block] for it in iterates])
        if float(np.max(np.ptp(rotations, axis=0), initial=0.0)) > ROTATION_JUMP:
            why = "rotation parameters changed representation between revolutions"
            return Extrapolation(None, np.zeros(0), why)
    scales = [
        max(float(np.max(np.abs(it[b]), initial=0.0)) for it in iterates) for b in range(n_blocks)
    ]
    flat = np.array(
        [
            np.concatenate([it[b].ravel() / (scales[b] or 1.0) for b in range(n_blocks)])
            for it in iterates
        ]
    )
    u = np.diff(flat, axis=0)  # u_0..u_k
    c, *_ = np.linalg.lstsq(u[:k].T, -u[k], rcond=None)  # (P1)
    c = np.append(c, 1.0)
    roots = np.roots(c[::-1])
    total = float(np.sum(c))
    if not np.all(np.isfinite(roots)) or np.any(np.abs(roots) >= 1.0):
        return Extrapolation(None, roots, "a mode of the revolution map does not decay")
    if abs(total) < 1e-12 * float(np.max(np.abs(c))):
        return Extrapolation(None, roots, "the extrapolation is singular")
    blocks = [
        sum(cj * it[b] for cj, it in zip(c, iterates[1:], strict=True)) / total  # (P2)
        for b in range(n_blocks)
    ]
    return Extrapolation(blocks, roots)
