"""Velocity induced by straight vortex segments at target points (Biot-Savart law).

Segment i runs from x1[i] to x2[i] with circulation gamma[i] (right-hand rule about
x1 -> x2) and core radius r_c[i]. With r1 = p - x1, r2 = p - x2 (Leishman, *Principles of
Helicopter Aerodynamics*, 2nd ed., 2006, ch. 10; the cancellation-free form of OpenFAST OLAF)

    u = Gamma / (4 pi) (|r1| + |r2|) (r1 x r2) / (|r1| |r2| (|r1| |r2| + r1.r2)) f(h),   (BS)

f the core factor (:func:`wake.vortex_core.core_factor`) of the distance
h = |r1 x r2| / |x2 - x1| from the segment's line. Where r1.r2 < 0 the identity
|r1||r2| + r1.r2 = |r1 x r2|^2 / (|r1||r2| - r1.r2) is used, so (BS) stays free of
cancellation next to the segment too. A target on the segment's line (sin of the angle
between r1 and r2 below 1e-12), at an endpoint, or a zero-length segment contributes 0.

Three paths, one formula: ``direct`` (numba, parallel over targets), ``numpy`` (vectorized
reference) and ``tree`` (Barnes & Hut, *Nature* 324, 1986, 446-449: octree over segment
midpoints, far clusters lumped into a vortex-particle expansion, see :func:`_far_field`).
The numba sum (:func:`_segments_velocity`) spends 2 square roots on |r1|, |r2| and, for the
Vatistas n = 2 core, 1 square root and 1 division on the rest of (BS) (docs/theory/wake.md,
"Kernel arithmetic"); ``precision="float32"`` runs it in single precision.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from numba import njit, prange

from wake.vortex_core import CORE_MODELS, LAMB_OSEEN_ALPHA, check_core_model, core_factor

METHODS = ("direct", "numpy", "tree")
PRECISIONS = ("float64", "float32")
_ON_LINE = 1e-12  # |r1 x r2| <= _ON_LINE |r1||r2|: on the line or an endpoint, no velocity
_ON_LINE_F32 = 1e-6  # the same in float32 (its round-off in r1 x r2 is ~6e-8 |r1||r2|)
_MAX_DEPTH = 21  # octree levels below the root (21 bits per axis in a 63-bit Morton code)
_STACK = 8 * (_MAX_DEPTH + 1)  # tree traversal stack per target: 7 siblings wait per level
_MOMENTS = 34  # tree node: x_c (3), radius^2, A (3), M (9), T (18)
_CORE_REACH = 5.0  # core radii around each segment inside its tree node's sphere
_PAIRS = np.array([[0, 0], [1, 1], [2, 2], [0, 1], [0, 2], [1, 2]])  # symmetric (j, k) of T
# numpy error model: no zero-division checks (every division is guarded or selected away)
_JIT = {"cache": True, "error_model": "numpy"}
# the segment sum may reassociate (it then vectorizes) and fuse multiply-adds; no other
# fast-math flag (r_c = 0 relies on inf, and dead pairs' 0 / 0 is selected away)
_SUM_JIT = {**_JIT, "fastmath": {"reassoc", "contract"}}


def thread_count() -> int:
    """Number of threads the parallel numba kernels run on (numba.get_num_threads())."""
    return numba.get_num_threads()


def induced_velocity(
    targets,
    x1,
    x2,
    gamma,
    core_radius,
    *,
    core: str = "vatistas",
    n_vatistas: float = 2.0,
    method: str = "direct",
    theta: float = 0.5,
    leaf_size: int = 32,
    precision: str = "float64",
) -> np.ndarray:
    """Velocity (m, 3) induced at targets (m, 3) by segments x1 -> x2 (n, 3) each, eq. (BS).

    gamma (n,) circulation (m^2/s) and core_radius (n,) r_c (m; 0 = singular line) may be
    scalars. core: "vatistas" (exponent n_vatistas) or "lamb-oseen". method: "direct",
    "numpy" or "tree"; the tree path takes the multipole-acceptance parameter theta in
    [0, 1) (0: exact) and the number of segments per leaf, leaf_size. precision "float32"
    (direct path only) sums in single precision about the segments' bounding-box centre,
    in units of its size (relative error 2e-5 on the benchmark wake, see
    :func:`_float32_velocity`); the result is float64 either way.
    """
    targets = _points("targets", targets)
    x1, x2 = _points("x1", x1), _points("x2", x2)
    if x1.shape != x2.shape:
        raise ValueError(f"x1 and x2 must have the same shape, got {x1.shape} and {x2.shape}")
    n = x1.shape[0]
    gamma = _per_segment("gamma", gamma, n)
    core_radius = _per_segment("core_radius", core_radius, n)
    if np.any(core_radius < 0.0):
        raise ValueError("core_radius must be >= 0")
    check_core_model(core, n_vatistas)
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if not (0.0 <= theta < 1.0):
        raise ValueError(f"theta must be in [0, 1), got {theta!r}")
    if int(leaf_size) < 1:
        raise ValueError(f"leaf_size must be >= 1, got {leaf_size!r}")
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {PRECISIONS}, got {precision!r}")
    if precision == "float32" and method != "direct":
        raise ValueError(f"precision 'float32' needs method 'direct', got {method!r}")
    out = np.zeros((targets.shape[0], 3))
    if n == 0 or targets.shape[0] == 0:
        return out
    code = CORE_MODELS.index(core)
    if method == "numpy":
        strength = gamma / (4.0 * math.pi)
        return _numpy_velocity(targets, x1, x2, strength, core_radius, core, n_vatistas)
    if precision == "float32":
        return _float32_velocity(targets, x1, x2, gamma, core_radius, code, float(n_vatistas))
    segments = _pack(x1, x2, gamma, core_radius)
    if method == "direct":
        on_line2 = _ON_LINE**2
        _direct_kernel(targets, segments, code, float(n_vatistas), LAMB_OSEEN_ALPHA, on_line2, out)
        return out
    tree = _build_tree(segments, leaf_size=int(leaf_size))
    _tree_kernel(
        targets,
        tree.segments,
        tree.nodes,
        tree.moments,
        float(theta),
        code,
        float(n_vatistas),
        LAMB_OSEEN_ALPHA,
        out,
    )
    return out


def _points(name: str, value) -> np.ndarray:
    a = np.ascontiguousarray(value, dtype=float)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name} must have shape (k, 3), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


def _per_segment(name: str, value, n: int) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"{name} must be a scalar or have shape ({n},), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be finite")
    return a


def _pack(x1, x2, gamma, core_radius, dtype=np.float64) -> np.ndarray:
    """Segments packed (8, n): rows x1, x2 (3 each), Gamma / (4 pi) (0 for a zero-length
    segment), r_c^2 |x2 - x1|^2."""
    seg = np.empty((8, x1.shape[0]), dtype=dtype)
    seg[0:3], seg[3:6] = x1.T, x2.T
    length2 = np.sum((x2 - x1) ** 2, axis=1)
    seg[6] = np.where(length2 > 0.0, gamma / (4.0 * math.pi), 0.0)
    seg[7] = core_radius**2 * length2
    return seg


def _float32_velocity(targets, x1, x2, gamma, core_radius, code, n_vatistas) -> np.ndarray:
    """Direct sum in float32: coordinates about the centre c of the segments' bounding box in
    units of its size L, x' = (x - c) / L (r_c' = r_c / L), so the float32 range holds the
    powers of |r| in (BS); u = u' / L since (BS) is homogeneous of degree -1 in length.
    A target within ~1e-6 of a segment's line (sin of the angle, _ON_LINE_F32) gets no
    velocity from it."""
    lo = np.minimum(x1.min(axis=0), x2.min(axis=0))
    hi = np.maximum(x1.max(axis=0), x2.max(axis=0))
    centre, size = 0.5 * (lo + hi), float(np.max(hi - lo))
    size = size if size > 0.0 else 1.0  # all segments of zero length: no velocity anyway
    scaled = [np.ascontiguousarray((x - centre) / size, dtype=np.float32) for x in (x1, x2)]
    segments = _pack(*scaled, gamma, core_radius / size, dtype=np.float32)
    points = np.ascontiguousarray((targets - centre) / size, dtype=np.float32)
    out = np.zeros((targets.shape[0], 3))
    on_line2 = np.float32(_ON_LINE_F32**2)
    _direct_kernel(points, segments, code, n_vatistas, LAMB_OSEEN_ALPHA, on_line2, out)
    return out / size


# ---------------------------------------------------------------------------- numpy path


def _numpy_velocity(targets, x1, x2, strength, rc, core, n_vatistas, chunk_pairs=200_000):
    """Eq. (BS) vectorized over (target, segment) pairs, in chunks of targets."""
    out = np.zeros((targets.shape[0], 3))
    step = max(1, chunk_pairs // x1.shape[0])
    for start in range(0, targets.shape[0], step):
        chunk = targets[start : start + step]
        pairs = _pair_velocities(chunk, x1, x2, strength, rc, core, n_vatistas)
        out[start : start + step] = np.sum(pairs, axis=1)
    return out


def _pair_velocities(targets, x1, x2, strength, rc, core, n_vatistas) -> np.ndarray:
    """(m, n, 3): eq. (BS) with core factor at each target of each segment x1 -> x2 (n, 3)
    of strength Gamma / (4 pi) and core radius rc (n,), in the textbook order of operations
    (the reference of the numba sum)."""
    x1, x2 = x1[None], x2[None]
    length2 = np.sum((x2 - x1) ** 2, axis=-1)
    p = targets[:, None, :]
    r1, r2 = p - x1, p - x2
    n1, n2 = np.linalg.norm(r1, axis=-1), np.linalg.norm(r2, axis=-1)
    n12 = n1 * n2
    c = np.cross(r1, r2)
    c2 = np.sum(c * c, axis=-1)
    dot = np.sum(r1 * r2, axis=-1)
    live = (c2 > (_ON_LINE * n12) ** 2) & (length2 > 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = np.where(dot >= 0.0, n12 + dot, c2 / (n12 - dot))  # |r1||r2| + r1.r2
        f = core_factor(np.sqrt(c2 / length2), rc, core=core, n_vatistas=n_vatistas)
        scale = np.where(live, strength * (n1 + n2) * f / (n12 * denom), 0.0)  # eq. (BS)
    return scale[..., None] * c


def segment_influence(
    targets, x1, x2, core_radius, *, core: str = "vatistas", n_vatistas: float = 2.0
) -> np.ndarray:
    """(m, n, 3): velocity at each target (m, 3) of each segment x1 -> x2 (n, 3) at unit
    circulation, eq. (BS) with the core factor (compiled, one pair at a time; the numpy
    :func:`_pair_velocities` is its reference)."""
    targets = _points("targets", targets)
    x1, x2 = _points("x1", x1), _points("x2", x2)
    if x1.shape != x2.shape:
        raise ValueError(f"x1 and x2 must have the same shape, got {x1.shape} and {x2.shape}")
    core_radius = _per_segment("core_radius", core_radius, x1.shape[0])
    check_core_model(core, n_vatistas)
    out = np.empty((targets.shape[0], x1.shape[0], 3))
    segments = _pack(x1, x2, 1.0, core_radius)
    code = CORE_MODELS.index(core)
    _influence_kernel(
        targets, segments, code, float(n_vatistas), LAMB_OSEEN_ALPHA, _ON_LINE**2, out
    )
    return out


# ---------------------------------------------------------------------------- numba kernels
# Compiled on first use and cached (no eager signatures): a process compiles or loads only
# the paths it calls, and the float32 instance only when it is asked for. The packed
# segments (:func:`_pack`) fix the types: float64 (or float32) C arrays, int64 core code.


@njit(inline="always", **_SUM_JIT)  # inlined in numba's IR: the caller's loops vectorize
def _pair(px, py, pz, seg, i, on_line2):
    """Eq. (BS) without core at p for segment i, as (top, bottom, c2, r1 x r2, live) with
    u = seg[6, i] top / bottom f r1 x r2, c2 = |r1 x r2|^2.

    top / bottom = (|r1| + |r2|) / (|r1||r2| (|r1||r2| + r1.r2)), the last factor taken as
    c2 / (|r1||r2| - r1.r2) where r1.r2 < 0. live is False on the segment's line and at its
    ends (c2 <= on_line2 |r1|^2 |r2|^2); a zero-length segment has seg[6] = 0.
    """
    one = seg.dtype.type(1.0)
    ax, ay, az = px - seg[0, i], py - seg[1, i], pz - seg[2, i]  # r1
    bx, by, bz = px - seg[3, i], py - seg[4, i], pz - seg[5, i]  # r2
    cx, cy, cz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx  # r1 x r2
    c2 = cx * cx + cy * cy + cz * cz
    a = ax * ax + ay * ay + az * az
    b = bx * bx + by * by + bz * bz
    dot = ax * bx + ay * by + az * bz
    n1, n2 = math.sqrt(a), math.sqrt(b)
    n12 = n1 * n2
    ahead = dot >= 0.0  # selections, not branches: the loops vectorize
    top = (n1 + n2) * (one if ahead else n12 - dot)
    bottom = n12 * (n12 + dot if ahead else c2)
    return top, bottom, c2, cx, cy, cz, c2 > on_line2 * a * b


@njit(**_SUM_JIT)
def _segments_velocity(px, py, pz, seg, start, stop, core, n_vatistas, alpha, on_line2):
    """Sum of eq. (BS) with core factor at p over segments start..stop-1 in the precision of
    seg (one loop per core model, so that each vectorizes).

    Core factors from seg[7] = g = r_c^2 |x2 - x1|^2, with h^2 = c2 / |x2 - x1|^2:
    Vatistas n = 2, f = c2 / sqrt(c2^2 + g^2), merged into the one division of (BS);
    Vatistas n, f = (1 + (g / c2)^n)^(-1/n); Lamb-Oseen, f = 1 - exp(-alpha c2 / g).
    r_c = 0 gives f = 1 in all three (g = 0).
    """
    zero, one = seg.dtype.type(0.0), seg.dtype.type(1.0)
    n, alpha = seg.dtype.type(n_vatistas), seg.dtype.type(alpha)
    u = v = w = zero  # float32 sums in float32: 16 lanes, error as with float64 sums
    if core == 1:
        for i in range(start, stop):
            top, bottom, c2, cx, cy, cz, live = _pair(px, py, pz, seg, i, on_line2)
            f = -math.expm1(-alpha * c2 / seg[7, i])  # Lamb-Oseen; exp(-inf) = 0 at r_c = 0
            k = seg[6, i] * top * f / bottom if live else zero
            u, v, w = u + k * cx, v + k * cy, w + k * cz
    elif n == 2.0:
        for i in range(start, stop):
            top, bottom, c2, cx, cy, cz, live = _pair(px, py, pz, seg, i, on_line2)
            g = seg[7, i]
            k = seg[6, i] * top * c2 / (bottom * math.sqrt(c2 * c2 + g * g)) if live else zero
            u, v, w = u + k * cx, v + k * cy, w + k * cz
    else:
        for i in range(start, stop):
            top, bottom, c2, cx, cy, cz, live = _pair(px, py, pz, seg, i, on_line2)
            f = (one + (seg[7, i] / c2) ** n) ** (-one / n)  # Vatistas et al. 1991
            k = seg[6, i] * top * f / bottom if live else zero
            u, v, w = u + k * cx, v + k * cy, w + k * cz
    return u, v, w


@njit(**_JIT)
def _influence_kernel(targets, segments, core, n_vatistas, alpha, on_line2, out):
    """out[j, i] = eq. (BS) with core factor at targets[j] of segment i alone (the pairs of an
    influence matrix; the core factors of :func:`_segments_velocity`, one pair at a time)."""
    n = segments.shape[1]
    for j in range(targets.shape[0]):
        px, py, pz = targets[j, 0], targets[j, 1], targets[j, 2]
        for i in range(n):
            top, bottom, c2, cx, cy, cz, live = _pair(px, py, pz, segments, i, on_line2)
            g = segments[7, i]
            if not live:
                k = 0.0
            elif core == 1:
                k = segments[6, i] * top * -math.expm1(-alpha * c2 / g) / bottom
            elif n_vatistas == 2.0:
                k = segments[6, i] * top * c2 / (bottom * math.sqrt(c2 * c2 + g * g))
            else:
                f = (1.0 + (g / c2) ** n_vatistas) ** (-1.0 / n_vatistas)
                k = segments[6, i] * top * f / bottom
            out[j, i, 0], out[j, i, 1], out[j, i, 2] = k * cx, k * cy, k * cz


@njit(parallel=True, **_JIT)
def _direct_kernel(targets, segments, core, n_vatistas, alpha, on_line2, out):
    """out[j] = sum over all segments of eq. (BS) at targets[j]; threads over targets."""
    n = segments.shape[1]
    for j in prange(targets.shape[0]):
        u, v, w = _segments_velocity(
            targets[j, 0],
            targets[j, 1],
            targets[j, 2],
            segments,
            0,
            n,
            core,
            n_vatistas,
            alpha,
            on_line2,
        )
        out[j, 0], out[j, 1], out[j, 2] = u, v, w


# ---------------------------------------------------------------------------- tree path


class _SegmentTree(NamedTuple):
    """Octree over segment midpoints (Barnes & Hut 1986), for :func:`induced_velocity`.

    segments: packed (8, n) as in :func:`_pack`, in Morton order (each node owns a
    contiguous range of columns); nodes (k, 4) int: [first segment, segment count, first
    child, child count] (children contiguous, count 0 for a leaf; node 0 is the root);
    moments (k, 34): [x_c (3), radius^2, A (3), M (9), T (18)] of :func:`_far_field`.
    """

    segments: np.ndarray
    nodes: np.ndarray
    moments: np.ndarray


def _build_tree(segments: np.ndarray, *, leaf_size: int = 32) -> _SegmentTree:
    """Octree of packed segments (see :func:`_pack`) with at most leaf_size per leaf.

    Segments sorted by the Morton code of their midpoints: the cells of level L are the runs
    of equal code >> 3 (_MAX_DEPTH - L); a cell with more than leaf_size segments splits
    into its non-empty octants, down to level _MAX_DEPTH.
    """
    mid = 0.5 * (segments[0:3] + segments[3:6]).T
    codes = _morton_codes(mid)
    order = np.argsort(codes, kind="stable")
    segments, codes = np.ascontiguousarray(segments[:, order]), codes[order]
    levels = _octree_levels(codes, leaf_size)
    first = np.cumsum([0] + [level[0].size for level in levels])  # global id of each level
    nodes = np.zeros((first[-1], 4), dtype=np.int64)
    for depth, (start, count, parent) in enumerate(levels):
        ids = slice(first[depth], first[depth + 1])
        nodes[ids, 0], nodes[ids, 1] = start, count
        if depth > 0:  # children of one parent are contiguous, in parent order
            above = first[depth - 1] + parent
            np.add.at(nodes[:, 3], above, 1)
            firsts = np.flatnonzero(np.r_[True, parent[1:] != parent[:-1]])
            nodes[above[firsts], 2] = first[depth] + firsts
    return _SegmentTree(segments, nodes, _node_moments(segments, nodes))


def _morton_codes(points: np.ndarray) -> np.ndarray:
    """Morton (z-order) codes: bit 3 b + axis is bit b of the axis's _MAX_DEPTH-bit cell index
    in the bounding cube, so code >> 3 (_MAX_DEPTH - L) names the level-L cell."""
    lo = points.min(axis=0)
    side = max(float(np.max(points.max(axis=0) - lo)), 1e-300)
    cells = 1 << _MAX_DEPTH
    index = np.clip(((points - lo) / side * cells).astype(np.int64), 0, cells - 1)
    codes = np.zeros(points.shape[0], dtype=np.int64)
    for bit in range(_MAX_DEPTH):
        for axis in range(3):
            codes |= ((index[:, axis] >> bit) & 1) << (3 * bit + axis)
    return codes


def _octree_levels(codes: np.ndarray, leaf_size: int) -> list:
    """Per level: (first segment, segment count, parent's index in the level above)."""
    levels = [(np.array([0]), np.array([codes.size]), np.array([-1]))]
    for depth in range(1, _MAX_DEPTH + 1):
        start, count, _ = levels[-1]
        split = np.flatnonzero(count > leaf_size)
        if split.size == 0:
            break
        members = _ranges(start[split], count[split])  # segments of the cells that split
        parent = np.repeat(split, count[split])
        cell = codes[members] >> (3 * (_MAX_DEPTH - depth))
        new = np.r_[True, (cell[1:] != cell[:-1]) | (parent[1:] != parent[:-1])]
        heads = np.flatnonzero(new)
        levels.append((members[heads], np.diff(np.r_[heads, members.size]), parent[heads]))
    return levels


def _ranges(start: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Concatenation of arange(start[i], start[i] + count[i])."""
    offsets = np.cumsum(count) - count
    return np.repeat(start - offsets, count) + np.arange(int(count.sum()))


def _node_moments(segments: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """Per node the moments of _far_field: x_c (weights |alpha_i|), radius^2 of the sphere
    about x_c holding every segment and _CORE_REACH r_c around it, A, M and T (its symmetric
    pairs _PAIRS)."""
    members = _ranges(nodes[:, 0], nodes[:, 1])
    node = np.repeat(np.arange(nodes.shape[0]), nodes[:, 1])
    heads = np.cumsum(nodes[:, 1]) - nodes[:, 1]
    seg = segments[:, members]
    dl = (seg[3:6] - seg[0:3]).T
    alpha = seg[6][:, None] * dl  # Gamma dl / (4 pi)
    weight = np.linalg.norm(alpha, axis=1)
    mid = 0.5 * (seg[0:3] + seg[3:6]).T
    total = np.add.reduceat(weight, heads)
    plain = np.add.reduceat(mid, heads) / nodes[:, 1:2]
    with np.errstate(invalid="ignore", divide="ignore"):
        centroid = np.add.reduceat(weight[:, None] * mid, heads) / total[:, None]
    centroid = np.where(total[:, None] > 0.0, centroid, plain)
    d = mid - centroid[node]
    length = np.linalg.norm(dl, axis=1)
    reach = np.linalg.norm(d, axis=1) + 0.5 * length
    with np.errstate(invalid="ignore", divide="ignore"):
        core_radius = np.where(length > 0.0, np.sqrt(seg[7]) / length, 0.0)  # sqrt(g) / |dl|
    reach += _CORE_REACH * core_radius
    second = (
        d[:, _PAIRS[:, 0]] * d[:, _PAIRS[:, 1]] + dl[:, _PAIRS[:, 0]] * dl[:, _PAIRS[:, 1]] / 12
    )
    moments = np.empty((nodes.shape[0], _MOMENTS))
    moments[:, 0:3] = centroid
    moments[:, 3] = np.maximum.reduceat(reach, heads) ** 2
    moments[:, 4:7] = np.add.reduceat(alpha, heads)  # A = sum alpha_i
    first = (alpha[:, :, None] * d[:, None, :]).reshape(-1, 9)  # M = sum alpha_i (x) d_i
    moments[:, 7:16] = np.add.reduceat(first, heads)
    second = (alpha[:, :, None] * second[:, None, :]).reshape(-1, 18)  # T = sum alpha_i (x) D_i
    moments[:, 16:34] = np.add.reduceat(second, heads)
    return moments


@njit(inline="always", **_JIT)
def _second_moment_row(mom, m, rx, ry, rz):
    """Row m of T contracted with r: ((T r)_m0, (T r)_m1, (T r)_m2, trace T_m, r.T_m.r)."""
    t = mom[16 + 6 * m : 22 + 6 * m]  # xx, yy, zz, xy, xz, yz
    p0 = t[0] * rx + t[3] * ry + t[4] * rz
    p1 = t[3] * rx + t[1] * ry + t[5] * rz
    p2 = t[4] * rx + t[5] * ry + t[2] * rz
    return p0, p1, p2, t[0] + t[1] + t[2], p0 * rx + p1 * ry + p2 * rz


@njit(**_JIT)
def _far_field(px, py, pz, mom):
    """Vortex-particle far field of a cluster to second order in d / |r| (derived here).

    Segment i is the line x = m_i + s dl_i, s in [-1/2, 1/2], of strength
    alpha_i = Gamma_i dl_i / (4 pi): u = sum alpha_i x int f(p - x) ds, f(r) = r / |r|^3.
    Taylor expansion about the centroid x_c (r = p - x_c, d_i = m_i - x_c): the s-integral
    has no first moment and the second moment dl dl / 12, so with A = sum alpha_i,
    M = sum alpha_i (x) d_i, T = sum alpha_i (x) D_i, D_i = d_i d_i + dl_i dl_i / 12,

        u = A x r / |r|^3                                       (vortex particle)
          - eps(M) / |r|^3 + 3 (M r) x r / |r|^5                (first order)
          - 3 eps(T r) / |r|^5 - 1.5 tr(T) x r / |r|^5
          + 7.5 (r.T.r) x r / |r|^7 + O(|d|^3 / |r|^5),         (second order)

    eps(B)_l = e_lmj B_mj, (T r)_mj = T_mjk r_k, tr(T)_m = T_mjj, (r.T.r)_m = T_mjk r_j r_k;
    the second-order terms are (1/2) D_jk del_j del_k f, with del_j del_k f_m =
    15 r_j r_k r_m / |r|^7 - 3 (delta_jm r_k + delta_jk r_m + delta_km r_j) / |r|^5.
    The core factor is taken as 1: a node's sphere reaches _CORE_REACH r_c beyond each
    segment, so lumped segments are at least 5 r_c from the target (Vatistas n = 2:
    f > 1 - 5^-4 / 2 = 0.9992).
    """
    rx, ry, rz = px - mom[0], py - mom[1], pz - mom[2]
    r2 = rx * rx + ry * ry + rz * rz
    inv3 = 1.0 / (r2 * math.sqrt(r2))
    inv5 = inv3 / r2
    inv7 = inv5 / r2
    ax, ay, az = mom[4], mom[5], mom[6]
    m = mom[7:16]
    ex, ey, ez = m[5] - m[7], m[6] - m[2], m[1] - m[3]  # eps(M) = sum alpha x d
    mx = m[0] * rx + m[1] * ry + m[2] * rz  # M r
    my = m[3] * rx + m[4] * ry + m[5] * rz
    mz = m[6] * rx + m[7] * ry + m[8] * rz
    u = (ay * rz - az * ry - ex) * inv3 + 3.0 * (my * rz - mz * ry) * inv5
    v = (az * rx - ax * rz - ey) * inv3 + 3.0 * (mz * rx - mx * rz) * inv5
    w = (ax * ry - ay * rx - ez) * inv3 + 3.0 * (mx * ry - my * rx) * inv5
    px0, px1, px2, sx, vx = _second_moment_row(mom, 0, rx, ry, rz)
    py0, py1, py2, sy, vy = _second_moment_row(mom, 1, rx, ry, rz)
    pz0, pz1, pz2, sz, vz = _second_moment_row(mom, 2, rx, ry, rz)
    # -3 eps(T r) / |r|^5: eps(P) = (P_yz - P_zy, P_zx - P_xz, P_xy - P_yx)
    u += -3.0 * (py2 - pz1) * inv5 - 1.5 * (sy * rz - sz * ry) * inv5
    v += -3.0 * (pz0 - px2) * inv5 - 1.5 * (sz * rx - sx * rz) * inv5
    w += -3.0 * (px1 - py0) * inv5 - 1.5 * (sx * ry - sy * rx) * inv5
    u += 7.5 * (vy * rz - vz * ry) * inv7
    v += 7.5 * (vz * rx - vx * rz) * inv7
    w += 7.5 * (vx * ry - vy * rx) * inv7
    return u, v, w


@njit(parallel=True, **_JIT)
def _tree_kernel(targets, segments, nodes, moments, theta, core, n_vatistas, alpha, out):
    """Barnes-Hut sum: a node is lumped (_far_field) when radius < theta |p - x_c|, else its
    children are visited; a leaf that is not lumped is summed directly, eq. (BS)."""
    theta2 = theta * theta
    for j in prange(targets.shape[0]):
        px, py, pz = targets[j, 0], targets[j, 1], targets[j, 2]
        stack = np.empty(_STACK, np.int64)
        stack[0] = 0
        top = 1
        u = v = w = 0.0
        while top > 0:
            top -= 1
            k = stack[top]
            mom = moments[k]
            rx, ry, rz = px - mom[0], py - mom[1], pz - mom[2]
            if mom[3] < theta2 * (rx * rx + ry * ry + rz * rz):  # acceptance (Barnes & Hut)
                du, dv, dw = _far_field(px, py, pz, mom)
            elif nodes[k, 3] == 0:
                first = nodes[k, 0]
                last = first + nodes[k, 1]
                du, dv, dw = _segments_velocity(
                    px, py, pz, segments, first, last, core, n_vatistas, alpha, _ON_LINE**2
                )
            else:
                for c in range(nodes[k, 2], nodes[k, 2] + nodes[k, 3]):
                    stack[top] = c
                    top += 1
                continue
            u += du
            v += dv
            w += dw
        out[j, 0], out[j, 1], out[j, 2] = u, v, w
