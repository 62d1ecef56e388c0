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
- ``frame = "blade-passage"`` (any steady flight): G(X) = P Phi^(N/N_b)(X), the steps of 1/N_b
  of a revolution followed by the relabelling P of the blades; a periodic trimmed rotor is a
  fixed point, and ln(z) / (T / N_b) are its Floquet exponents (LM-3), frequencies modulo
  N_b Omega.

A = dG/dX by one-sided differences, column j = (G(X + d_j e_j) - G(X)) / d_j with
d_j = epsilon max(1, |X_j|) (LM-4); the scheme is explicit (RK4 blades, a fixed step of the
wake), so G is smooth and the error is of order epsilon. ``residual`` = G(X) - X says how far
the state linearized about is from a fixed point (a wandering free wake in hover is not one:
the map is then the linearization about that state, not about an equilibrium).

Inputs and outputs (LM-6): B = dG/du for a step of the controls u at the step's start
(collective in the rotating frame, where a cyclic input would not be steady; collective and
cyclic over a blade passage), C = dy/dX and D = dy/du for the hub loads y after G (thrust and
torque in the rotating frame, whose in-plane moments turn with it; thrust, roll, pitch and
torque over a blade passage), so X_(n+1) = A X_n + B u_n, y_(n+1) = C X_n + D u_n about the
state; the steady gain C (I - A)^-1 B + D (LM-7) is the change of the hub loads at the fixed
point per unit change of the controls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse.linalg as spla

from mbrotor.aeroelastic.marching_state import (
    HINGE_GROUP,
    MapGroup,
    flatten,
    relabelled,
    slices,
    turned_groups,
    with_values,
)

FRAMES = ("rotating", "blade-passage")
#: multipliers smaller than this are the scheme's pure delays (kept records): no exponent
DELAY_MULTIPLIER = 1e-8
#: the controls each frame's map takes as inputs (a cyclic input is not steady in the rotating
#: frame) and the hub loads it gives as outputs (the in-plane moments turn with that frame)
INPUTS = {"rotating": ("theta0",), "blade-passage": ("theta0", "theta1c", "theta1s")}
OUTPUTS = {
    "rotating": ("thrust", "torque"),
    "blade-passage": ("thrust", "roll_moment", "pitch_moment", "torque"),
}
CONTROL_STEP = 1e-6  # rad, the controls' finite difference
#: cyclic pitch (rad) a rotating-frame map takes for none (what a hover moment trim leaves)
AXISYMMETRY_TOL = math.radians(0.05)
#: states up to which :func:`modes_of` finds every multiplier (above: the least damped ones)
DENSE_LIMIT = 1500


@dataclass(frozen=True)
class LinearModes:
    """What a run keeps of a :class:`LinearMap`: its exponents (1/s, complex, least damped
    first) with each group's ``participation`` (name: (m,)), the hinge block's exponents
    (``blade_exponents``), the largest |G(X) - X| of each group (``residual``), the map's
    ``frame``, ``period`` (s), ``n_states``, the wall time it took (s), and the steady gain
    of its hub-load ``outputs`` to its control ``inputs``."""

    frame: str
    period: float
    n_states: int
    exponents: np.ndarray
    participation: dict
    blade_exponents: np.ndarray
    residual: dict
    wall_s: float
    steady_gain: np.ndarray  # (outputs, inputs), LinearMap.steady_gain
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]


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
    control: np.ndarray  # B (n, inputs): dG/du, u the controls of INPUTS[frame] (rad)
    output: np.ndarray  # C (outputs, n): the hub loads OUTPUTS[frame] after G, d/dX
    feedthrough: np.ndarray  # D (outputs, inputs)

    @property
    def inputs(self) -> tuple[str, ...]:
        return INPUTS[self.frame]

    @property
    def outputs(self) -> tuple[str, ...]:
        return OUTPUTS[self.frame]

    def steady_gain(self) -> np.ndarray:
        """(outputs, inputs): the change of the hub loads at the fixed point per unit change of
        the controls (N/rad, N m/rad), C (I - A)^-1 B + D (LM-7)."""
        shift = np.linalg.solve(np.eye(self.size) - self.matrix, self.control)
        return self.output @ shift + self.feedthrough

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
        """(z, right, left): all of A's eigenvalues (``count`` None), or the ``count`` of
        largest modulus, or those nearest the exponent ``near`` (1/s; shift and invert about
        exp(near period)), with their right and left eigenvectors (columns; A r = z r,
        l^T A = z l^T); the pure delays (|z| < DELAY_MULTIPLIER) left out."""
        if count is None or count >= self.size - 2:
            z, left, right = scipy.linalg.eig(self.matrix, left=True, right=True)
            left = left.conj()
        else:
            options = {"which": "LM"} if near is None else {"sigma": np.exp(near * self.period)}
            z, right = spla.eigs(self.matrix, k=count, **options)
            found, left = spla.eigs(self.matrix.T, k=min(count + 6, self.size - 2), **options)
            pick = np.array([np.argmin(np.abs(found - value)) for value in z], dtype=int)
            same = np.abs(found[pick] - z) <= 1e-6 * np.maximum(np.abs(z), 1.0)
            z, right, left = z[same], right[:, same], left[:, pick[same]]
        keep = np.abs(z) >= DELAY_MULTIPLIER
        order = np.argsort(-np.abs(z[keep]))
        return z[keep][order], right[:, keep][:, order], left[:, keep][:, order]

    def exponents(self, count: int | None = None, near: complex | None = None):
        """(lambda = ln(z) / period (1/s), right, left) of :meth:`multipliers` (LM-2, LM-3)."""
        z, right, left = self.multipliers(count, near)
        return np.log(z.astype(complex)) / self.period, right, left

    def participation(self, right: np.ndarray, left: np.ndarray) -> dict[str, np.ndarray]:
        """Each group's share of the modes (columns of ``right`` and ``left``): the
        participation factors |l_i r_i| / sum_j |l_j r_j| (LM-5) summed over the group's
        states, the same in any units; the hinge group split into its hinges ("flap",
        "lag": angle and rate)."""
        factors = np.abs(left * right)
        factors /= factors.sum(axis=0)
        at, out = self.where(), {}
        for g in self.groups:
            rows = factors[at[g.name]]
            if g.name == HINGE_GROUP:
                per = rows.reshape(g.values.shape + (-1,))  # (N_b, 4, modes): q1, q2, rates
                for k, kind in enumerate(self.hinges):
                    out[kind] = per[:, k].sum(axis=0) + per[:, k + 2].sum(axis=0)
            else:
                out[g.name] = rows.sum(axis=0)
        return out

    def blade_exponents(self) -> np.ndarray:
        """Exponents (1/s) of the hinge block alone (:meth:`block`): the blades under frozen
        air, each blade's flap and lag pairs."""
        z = np.linalg.eigvals(self.block([HINGE_GROUP]))
        return np.log(z.astype(complex)) / self.period


def modes_of(lm: LinearMap, count: int = 40, wall_s: float = 0.0) -> LinearModes:
    """The modes of ``lm``: every multiplier up to DENSE_LIMIT states; above, the ``count`` of
    largest modulus and the ``count`` / 4 nearest each of the blades' own exponents (upper
    members of the hinge block's pairs), so the blade modes are found among the wake's."""
    if lm.size <= DENSE_LIMIT:
        lam, right, left = lm.exponents()
    else:
        found = [lm.exponents(count)]
        own = lm.blade_exponents()
        for guess in np.unique(np.round(own[own.imag > 0])):
            found.append(lm.exponents(max(count // 4, 2), near=guess))
        lam, right, left = (np.concatenate([f[k] for f in found], axis=-1) for k in range(3))
        keep = [i for i in range(lam.size) if not np.any(np.abs(lam[:i] - lam[i]) < 1e-9)]
        lam, right, left = lam[keep], right[:, keep], left[:, keep]
    order = np.argsort(-lam.real)
    lam, right, left = lam[order], right[:, order], left[:, order]
    residual = {n: float(np.max(np.abs(lm.residual[at]))) for n, at in lm.where().items()}
    return LinearModes(
        lm.frame,
        lm.period,
        lm.size,
        lam,
        lm.participation(right, left),
        lm.blade_exponents(),
        residual,
        wall_s,
        lm.steady_gain(),
        lm.inputs,
        lm.outputs,
    )


def linear_map(plant, frame: str = "rotating", epsilon: float = 1e-7, report=None) -> LinearMap:
    """A of ``plant`` (a plant with ``map_groups``: :class:`mbrotor.rotor.hinged_rotor.
    HingedRotor`) about its state now (module text); the plant is left as it was. ``report``
    receives a progress line now and then."""
    problem = linear_map_problem(plant, frame)
    if problem:
        raise (TypeError if not hasattr(plant, "map_groups") else ValueError)(problem)
    h = 2.0 * math.pi / plant.speed / plant.steps
    steps = 1 if frame == "rotating" else plant.steps // plant.design.n_blades
    snap = plant.snapshot()
    base = plant.map_groups()
    x0 = flatten(base)
    inputs, outputs = INPUTS[frame], OUTPUTS[frame]
    u0 = np.array(plant.controls.vector())

    def advance(x: np.ndarray, u: np.ndarray = u0) -> tuple[np.ndarray, np.ndarray]:
        plant.restore(snap)
        plant.controls = plant.controls.with_vector(u)  # a step of the controls at t_n
        plant.set_map_groups(with_values(base, x))
        for _ in range(steps):
            plant.march_step(h)
        out = plant.map_groups()
        out = turned_groups(out, -plant.speed * h) if frame == "rotating" else relabelled(out)
        loads = plant.hub_loads()
        return flatten(out), np.array([getattr(loads, name) for name in outputs])

    try:
        g0, y0 = advance(x0)
        matrix, output = np.empty((x0.size, x0.size)), np.empty((len(outputs), x0.size))
        for j in range(x0.size):  # (LM-4)
            d = epsilon * max(1.0, abs(x0[j]))
            x = x0.copy()
            x[j] += d
            g, y = advance(x)
            matrix[:, j], output[:, j] = (g - g0) / d, (y - y0) / d
            if report is not None and (j + 1) % 500 == 0:
                report(f"linear map: {j + 1} of {x0.size} states")
        control, feedthrough = (
            np.empty((x0.size, len(inputs))),
            np.empty((len(outputs), len(inputs))),
        )
        for k in range(len(inputs)):  # (LM-6): the controls' columns
            u = u0.copy()
            u[k] += CONTROL_STEP
            g, y = advance(x0, u)
            control[:, k], feedthrough[:, k] = (g - g0) / CONTROL_STEP, (y - y0) / CONTROL_STEP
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
        control,
        output,
        feedthrough,
    )


def linear_map_problem(plant, frame: str, controls: bool = True) -> str | None:
    """Why ``plant`` cannot be linearized in ``frame`` now (None: it can): a plant or inflow
    without map groups; a rotating frame for inflow states that cannot be turned (Peters-He)
    or a rotor that does not look alike at every azimuth (cyclic or higher harmonics above
    AXISYMMETRY_TOL, checked with ``controls``; a free stream across the shaft; gusts). Asked
    before a run marches, so that none ends without the map it was asked for."""
    if frame not in FRAMES:
        return f"frame must be one of {FRAMES}, got {frame!r}"
    if not hasattr(plant, "map_groups"):
        return (
            f"{type(plant).__name__} offers no map groups: linearize a rotor of rigid blades in "
            'hinge coordinates ([blade] formulation = "hinge-coordinates")'
        )
    if not hasattr(plant.inflow, "map_groups"):
        return (
            f"the inflow {type(plant.inflow).__name__} offers no map groups: a finite-state "
            "model or the state-space wake"
        )
    n_blades = plant.design.n_blades
    if frame == "blade-passage" and plant.steps % n_blades:
        return (
            f"a blade passage is {plant.steps}/{n_blades} steps: choose steps per revolution "
            f"divisible by the {n_blades} blades"
        )
    if frame != "rotating":
        return None
    unturnable = [g.name for g in plant.inflow.map_groups() if g.kind is None]
    if unturnable:
        return (
            f"the {unturnable[0]} have no stated azimuthal layout, so they cannot be turned "
            "with the rotor: use frame 'blade-passage'"
        )
    c = plant.input.at(plant.state.time)
    cyclic = [c.theta1c, c.theta1s] + [v for pair in c.harmonics.values() for v in pair]
    if controls and max(abs(v) for v in cyclic) > AXISYMMETRY_TOL:
        return (
            f"a rotating-frame linear map needs collective pitch only (cyclic or higher "
            f"harmonics up to {math.degrees(AXISYMMETRY_TOL):g} deg), got "
            f"{math.degrees(max(abs(v) for v in cyclic)):.3g} deg: use frame 'blade-passage'"
        )
    free = np.asarray(plant.inflow.free_stream, float)
    if plant.free_stream is not None or np.hypot(free[0], free[1]) > 1e-9 * (1 + abs(free[2])):
        return (
            "a rotating-frame linear map needs a free stream along the shaft and no gusts "
            "(hover or axial flight): use frame 'blade-passage'"
        )
    return None
