"""Aerodynamic stations on a beam: their kinematics from the structure, their loads back to it.

A blade's lifting line is cut into ``n`` strips of equal reference arclength between two
arclengths (the root cutout and the tip); a station sits at the centre of each strip and
stands for its width. At a station in element e at xi, with the element's Lagrange shape
functions N_a(xi) (the beam's own interpolation, :func:`elements.beam.lagrange_basis`):

    x = sum_a N_a x_a,   v = sum_a N_a v_a,   omega = sum_a N_a omega_a,
    F = F_1 exp(sum_a N_a log(F_1^T F_a)),   F_a = R(c_a) E_a

(E_a the reference section frame of node a; the frame is interpolated relative to the
element's first node, as the beam interpolates its rotations; Crisfield & Jelenic 1999).
Rigid motion is reproduced exactly: a spinning blade's stations move at Omega x x.

Loads go back as work-consistent nodal loads: a station force f and moment m per span,
times the strip width w, give node a of its element N_a w f and N_a w m. The virtual work of
the nodal loads on any nodal virtual displacement equals that of the station loads on the
interpolated one (sum_a N_a du_a . w f), and the resultant force and its moment about any
point are the stations' exactly (sum_a N_a = 1, sum_a N_a x_a = x).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from elements.beam import lagrange_basis
from elements.rotation import (
    rotation_tensor_into,
    wm_from_rotation_tensor,
    wm_from_rotation_vector,
    wm_to_rotation_vector,
)
from mbrotor.model.arclength import element_arclength, xi_at_arclength
from mbrotor.model.system import Model, Motion, State


@dataclass(frozen=True)
class BeamStations:
    """Stations on one beam of a model: element, xi, shape functions, widths, arclengths."""

    beam: int
    element: np.ndarray  # (n,) element index within the beam
    xi: np.ndarray  # (n,) natural coordinate in [-1, 1]
    shape: np.ndarray  # (n, order + 1) shape functions at the stations
    nodes: np.ndarray  # (n, order + 1) global node indices of the stations' elements
    width: np.ndarray  # (n,) strip widths (m)
    arclength: np.ndarray  # (n,) reference arclength from the beam's first node (m)

    def __len__(self) -> int:
        return self.xi.size


def strip_stations(model: Model, beam_index: int, start: float, end: float, n: int):
    """``n`` equal strips of reference arclength between ``start`` and ``end`` (m from the
    beam's first node), a station at each strip centre."""
    beam = model.beams[beam_index]
    lengths = element_arclength(beam, np.arange(beam.n_elements), 1.0)
    total = float(lengths.sum())
    if not (n >= 1 and 0.0 <= start < end <= total * (1.0 + 1e-12)):
        raise ValueError(
            f"stations need n >= 1 and 0 <= start < end <= {total:g} m (the beam's length), "
            f"got n = {n}, start = {start:g}, end = {end:g}"
        )
    width = (end - start) / n
    s = start + width * (np.arange(n) + 0.5)
    bounds = np.concatenate([[0.0], np.cumsum(lengths)])
    element = np.clip(np.searchsorted(bounds, s, side="right") - 1, 0, beam.n_elements - 1)
    xi = xi_at_arclength(beam, element, s - bounds[element])
    shape = lagrange_basis(beam.order, xi)[0]
    return BeamStations(
        beam_index, element, xi, shape, beam.connectivity[element], np.full(n, width), s
    )


@dataclass(frozen=True)
class StationKinematics:
    """Per station (n, ...): position, section frame (columns e1 e2 e3), velocity, omega."""

    position: np.ndarray
    frame: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray


def station_kinematics(
    model: Model, stations: BeamStations, state: State, motion: Motion
) -> StationKinematics:
    """Interpolate the structure's configuration and motion to the stations (module text;
    docs/theory/coupling.md (CP-1))."""
    return stacked_kinematics(model, (stations,), state, motion)


def stacked_kinematics(
    model: Model, stations: Sequence[BeamStations], state: State, motion: Motion
) -> StationKinematics:
    """:func:`station_kinematics` of several beams' stations (a rotor's blades), stacked in
    their order, in one pass of one compiled kernel."""
    nodes = np.concatenate([st.nodes for st in stations])
    shape = np.concatenate([st.shape for st in stations])
    reference = np.concatenate([model.beams[st.beam].frames[st.nodes] for st in stations])
    n = nodes.shape[0]
    position, velocity, omega = np.empty((n, 3)), np.empty((n, 3)), np.empty((n, 3))
    frame = np.empty((n, 3, 3))
    _interpolate(
        np.ascontiguousarray(shape, dtype=float),
        np.ascontiguousarray(nodes, dtype=np.int64),
        reference,
        np.ascontiguousarray(model.positions, dtype=float),
        np.ascontiguousarray(state.u, dtype=float),
        np.ascontiguousarray(state.c, dtype=float),
        np.ascontiguousarray(motion.velocity, dtype=float),
        position,
        frame,
        velocity,
        omega,
    )
    return StationKinematics(position, frame, velocity, omega)


@njit(cache=True)
def _interpolate(  # pragma: no cover (numba)
    shape, nodes, reference, positions, u, c, nodal_velocity, position, frame, velocity, omega
):
    """Per station s of nodes ``nodes[s]`` with shape functions ``shape[s]`` and reference
    frames ``reference[s]`` (module text): x, v, omega = sum_a N_a (.)_a and
    F = F_1 exp(sum_a N_a log(F_1^T F_a)), F_a = R(c_a) E_a (log(F_1^T F_1) = 0 is left
    out of the sum)."""
    n_s, n_a = shape.shape
    frames = np.empty((n_a, 3, 3))
    turn = np.empty((3, 3))
    relative = np.empty((3, 3))
    blend = np.empty(3)
    for s in range(n_s):
        for i in range(3):
            position[s, i] = velocity[s, i] = omega[s, i] = 0.0
        for a in range(n_a):
            node, weight = nodes[s, a], shape[s, a]
            for i in range(3):
                position[s, i] += weight * (positions[node, i] + u[node, i])
                velocity[s, i] += weight * nodal_velocity[node, i]
                omega[s, i] += weight * nodal_velocity[node, 3 + i]
            rotation_tensor_into(c[node], turn)
            for i in range(3):
                for k in range(3):
                    frames[a, i, k] = (
                        turn[i, 0] * reference[s, a, 0, k]
                        + turn[i, 1] * reference[s, a, 1, k]
                        + turn[i, 2] * reference[s, a, 2, k]
                    )
        blend[:] = 0.0
        for a in range(1, n_a):
            for i in range(3):
                for k in range(3):
                    relative[i, k] = (
                        frames[0, 0, i] * frames[a, 0, k]
                        + frames[0, 1, i] * frames[a, 1, k]
                        + frames[0, 2, i] * frames[a, 2, k]
                    )
            log = wm_to_rotation_vector(wm_from_rotation_tensor(relative))
            for i in range(3):
                blend[i] += shape[s, a] * log[i]
        rotation_tensor_into(wm_from_rotation_vector(blend), turn)
        for i in range(3):
            for k in range(3):
                frame[s, i, k] = (
                    frames[0, i, 0] * turn[0, k]
                    + frames[0, i, 1] * turn[1, k]
                    + frames[0, i, 2] * turn[2, k]
                )


def nodal_loads(model: Model, stations: BeamStations, force, moment) -> np.ndarray:
    """Work-consistent nodal loads (n_nodes, 6) of station forces and moments per span
    (docs/theory/coupling.md (CP-2))."""
    force = np.asarray(force, float).reshape(len(stations), 3)
    moment = np.asarray(moment, float).reshape(len(stations), 3)
    weights = stations.shape * stations.width[:, None]  # (n, nn)
    out = np.zeros((model.n_nodes, 6))
    np.add.at(out[:, :3], stations.nodes, weights[..., None] * force[:, None, :])
    np.add.at(out[:, 3:], stations.nodes, weights[..., None] * moment[:, None, :])
    return out


def element_loads(
    stations: Sequence[BeamStations],
    n_elements: Sequence[int],
    per_span: np.ndarray,
    jacobian: np.ndarray | None = None,
):
    """Per beam of ``stations`` (its ``n_elements``), the element blocks (ne, 6 nn) of the
    stations' loads per span ``per_span`` (n, 6), all beams' stations stacked in order,
    and with their kinematic ``jacobian`` (n, 6, 12) the blocks df/dq, df/dv (ne, 6 nn,
    6 nn), else None, None (docs/theory/coupling.md (CP-2), (CP-3)):

        f_a = sum_s w_s N_a(xi_s) F_s,   df_a/dq_b = sum_s w_s N_a N_b dF_s/dk_s.
    """
    nn = stations[0].shape.shape[1]
    offsets = np.concatenate([[0], np.cumsum(n_elements)])
    element = np.concatenate([st.element + o for st, o in zip(stations, offsets, strict=False)])
    shape = np.concatenate([st.shape for st in stations])
    width = np.concatenate([st.width for st in stations])
    total = int(offsets[-1])
    f = np.zeros((total, 6 * nn))
    tangent = jacobian is not None
    dq = np.zeros((total, 6 * nn, 6 * nn) if tangent else (0, 0, 0))
    dv = np.zeros_like(dq)
    _scatter(
        element,
        np.ascontiguousarray(shape),
        width,
        np.ascontiguousarray(per_span),
        np.zeros((0, 6, 12)) if jacobian is None else np.ascontiguousarray(jacobian),
        f,
        dq,
        dv,
    )
    parts = [slice(offsets[k], offsets[k + 1]) for k in range(len(stations))]
    if not tangent:
        return [(f[part], None, None) for part in parts]
    return [(f[part], dq[part], dv[part]) for part in parts]


@njit(cache=True)
def _scatter(element, shape, width, per_span, jacobian, f, dq, dv):  # pragma: no cover (numba)
    """f[e, 6a + i] += N_a w F_i and, with a non-empty ``jacobian``, dq[e, 6a + i, 6b + j]
    += N_a N_b w dF_i/dk_j (k < 6), dv the same for k >= 6, for the station s in element e."""
    n_s, n_a = shape.shape
    tangent = jacobian.shape[0] > 0
    for s in range(n_s):
        e = element[s]
        for a in range(n_a):
            weight = shape[s, a] * width[s]
            for i in range(6):
                f[e, 6 * a + i] += weight * per_span[s, i]
            if not tangent:
                continue
            for b in range(n_a):
                pair = shape[s, a] * shape[s, b] * width[s]
                for i in range(6):
                    for j in range(6):
                        dq[e, 6 * a + i, 6 * b + j] += pair * jacobian[s, i, j]
                        dv[e, 6 * a + i, 6 * b + j] += pair * jacobian[s, i, 6 + j]
