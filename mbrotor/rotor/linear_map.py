"""The linearized marching scheme of a rotor: the map from one step's state to a later one,
blades and inflow or wake together, by finite differences; its multipliers and exponents.

The state X is the scheme's whole memory between steps (:mod:`mbrotor.aeroelastic.marching_
state`): hinge angles and rates, the air velocity sampled for the next step, the inflow states
or the wake's markers, circulations and near-wake lines. With Phi the marching of one step h
(docs/theory/linear_map.md, whose labels (LM-1)... are cited here):

- ``frame = "rotating"`` (hover or axial flight at collective pitch only, no gusts: the rotor
  looks the same after every step but turned by Omega h): G(X) = T(-Omega h) Phi(X), with T
  the turning of :func:`~mbrotor.aeroelastic.marching_state.turned_groups`. G does not depend
  on time; a steady rotor in hover is a fixed point of it (LM-1), and the exponents
  lambda = ln(z) / h of the multipliers z of A = dG/dX are the eigenvalues of the coupled
  rotor in the blade-fixed frame (LM-2), frequencies modulo 2 pi / h.
- ``frame = "blade passage"`` (any steady flight): G(X) = P Phi^(N/N_b)(X), the steps of 1/N_b
  of a revolution followed by the relabelling P of the blades; a periodic trimmed rotor is a
  fixed point, and ln(z) / (T / N_b) are its Floquet exponents (LM-3), frequencies modulo
  N_b Omega.

A = dG/dX by one-sided differences, column j = (G(X + d_j e_j) - G(X)) / d_j with
d_j = epsilon max(1, |X_j|) (LM-4); the scheme is explicit (RK4 blades, a fixed step of the
wake), so G is smooth and the error is of order epsilon. ``residual`` = G(X) - X says how far
the state linearized about is from a fixed point (a wandering free wake in hover is not one:
the map is then the linearization about that state, not about an equilibrium).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg as spla

from mbrotor.aeroelastic.marching_state import (
    MapGroup,
    flatten,
    relabelled,
    slices,
    turned_groups,
    with_values,
)

FRAMES = ("rotating", "blade passage")
#: multipliers smaller than this are the scheme's pure delays (kept records): no exponent
DELAY_MULTIPLIER = 1e-8


@dataclass(frozen=True)
class LinearMap:
    """A = dG/dX of a rotor's marching scheme about X (module text); ``period`` (s) the time
    G spans, ``groups`` the state's named groups at X, ``hinges`` the hinge order per
    blade, ``speed`` Omega (rad/s)."""

    matrix: np.ndarray
    period: float
    frame: str
    groups: tuple[MapGroup, ...]
    residual: np.ndarray
    hinges: tuple[str, ...]
    speed: float

    @property
    def size(self) -> int:
        return self.matrix.shape[0]

    def where(self) -> dict[str, slice]:
        """Each group's rows and columns in A."""
        return slices(self.groups)

    def block(self, names) -> np.ndarray:
        """The part of A that maps the named groups onto themselves (the others held: e.g.
        the hinge block alone is the blades under the air they sampled)."""
        at = self.where()
        index = np.concatenate([np.arange(at[n].start, at[n].stop) for n in names])
        return self.matrix[np.ix_(index, index)]

    def multipliers(self, count: int | None = None, near: complex | None = None):
        """(z, vectors): all of A's eigenvalues (``count`` None), or the ``count`` of largest
        modulus, or those nearest the exponent ``near`` (1/s; shift and invert about
        exp(near period)); the pure delays (|z| < DELAY_MULTIPLIER) left out."""
        if count is None or count >= self.size - 1:
            z, v = np.linalg.eig(self.matrix)
        elif near is None:
            z, v = spla.eigs(self.matrix, k=count, which="LM")
        else:
            z, v = spla.eigs(self.matrix, k=count, sigma=np.exp(complex(near) * self.period))
        keep = np.abs(z) >= DELAY_MULTIPLIER
        z, v = z[keep], v[:, keep]
        order = np.argsort(-np.abs(z))
        return z[order], v[:, order]

    def exponents(self, count: int | None = None, near: complex | None = None):
        """(lambda = ln(z) / period (1/s), vectors) of :meth:`multipliers` (LM-2, LM-3)."""
        z, v = self.multipliers(count, near)
        return np.log(z.astype(complex)) / self.period, v

    def participation(self, vectors: np.ndarray) -> dict[str, np.ndarray]:
        """Each group's share of the modes ``vectors`` (columns), the states scaled by their
        group's size at X (rms, at least 1e-6), so that metres and radians weigh alike;
        the hinge group split into its hinges ("flap", "lag": angle and rate)."""
        scaled = np.abs(vectors) ** 2
        at, out = self.where(), {}
        for g in self.groups:
            scale = max(float(np.sqrt(np.mean(g.values**2))), 1e-6)
            scaled[at[g.name]] /= scale**2
        total = scaled.sum(axis=0)
        for g in self.groups:
            rows = scaled[at[g.name]]
            if g.name == "hinge angles and rates":
                per = rows.reshape(g.values.shape + (-1,))  # (N_b, 4, modes): q1, q2, rates
                for k, kind in enumerate(self.hinges):
                    out[kind] = (per[:, k].sum(axis=0) + per[:, k + 2].sum(axis=0)) / total
            else:
                out[g.name] = rows.sum(axis=0) / total
        return out

    def blade_exponents(self) -> np.ndarray:
        """Exponents (1/s) of the hinge block alone (:meth:`block`): the blades under frozen
        air, each blade's flap and lag pairs."""
        z = np.linalg.eigvals(self.block(["hinge angles and rates"]))
        return np.log(z.astype(complex)) / self.period


def linear_map(plant, frame: str = "rotating", epsilon: float = 1e-7, report=None) -> LinearMap:
    """A of ``plant`` (a plant with ``map_groups``: :class:`mbrotor.rotor.hinged_rotor.
    HingedRotor`) about its state now (module text); the plant is left as it was. ``report``
    receives a progress line now and then."""
    if frame not in FRAMES:
        raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")
    if not hasattr(plant, "map_groups"):
        raise TypeError(
            f"{type(plant).__name__} offers no map groups: linearize a rotor of rigid blades in "
            'hinge coordinates ([blade] formulation = "hinge-coordinates")'
        )
    n_blades, h = plant.design.n_blades, 2.0 * math.pi / plant.speed / plant.steps
    if frame == "rotating":
        _check_axisymmetric(plant)
        steps = 1
    else:
        if plant.steps % n_blades:
            raise ValueError(
                f"a blade passage is {plant.steps}/{n_blades} steps: choose steps per revolution "
                f"divisible by the {n_blades} blades"
            )
        steps = plant.steps // n_blades
    snap = plant.snapshot()
    base = plant.map_groups()
    x0 = flatten(base)

    def advance(x: np.ndarray) -> np.ndarray:
        plant.restore(snap)
        plant.set_map_groups(with_values(base, x))
        for _ in range(steps):
            plant.march_step(h)
        out = plant.map_groups()
        out = turned_groups(out, -plant.speed * h) if frame == "rotating" else relabelled(out)
        return flatten(out)

    try:
        g0 = advance(x0)
        matrix = np.empty((x0.size, x0.size))
        for j in range(x0.size):  # (LM-4)
            d = epsilon * max(1.0, abs(x0[j]))
            x = x0.copy()
            x[j] += d
            matrix[:, j] = (advance(x) - g0) / d
            if report is not None and (j + 1) % 500 == 0:
                report(f"linear map: {j + 1} of {x0.size} states")
    finally:
        plant.restore(snap)
    return LinearMap(
        matrix,
        steps * h,
        frame,
        tuple(base),
        g0 - x0,
        tuple(plant.hinges),
        float(plant.speed),
    )


def _check_axisymmetric(plant) -> None:
    """A rotating-frame map needs a rotor that looks alike at every azimuth: collective pitch
    only, a free stream along the shaft, no gusts."""
    c = plant.input.at(plant.state.time)
    if c.theta1c or c.theta1s or any(any(v) for v in c.harmonics.values()):
        raise ValueError(
            "a rotating-frame linear map needs collective pitch only (cyclic or higher "
            "harmonics set): use frame = 'blade passage'"
        )
    free = np.asarray(plant.inflow.free_stream, float)
    if plant.free_stream is not None or np.hypot(free[0], free[1]) > 1e-9 * (1 + abs(free[2])):
        raise ValueError(
            "a rotating-frame linear map needs a free stream along the shaft and no gusts "
            "(hover or axial flight): use frame = 'blade passage'"
        )
