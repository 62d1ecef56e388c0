"""The memory a rotor's time-marching scheme carries from one step to the next, as named
groups of arrays: what the linearization of the scheme (:mod:`mbrotor.rotor.linear_map`)
perturbs.

A plant (and its inflow) offers ``map_groups()``, the independent arrays of its state between
two steps (hinge angles and rates, the air velocity sampled for the next step, inflow states,
wake markers, the lifting lines kept for the near wake, ...), and ``set_map_groups(groups)``,
which takes such arrays back and derives everything else the next step needs from them (rates,
predicted positions, wake boundaries), so that marching from there is marching from the state
the groups describe.

Two symmetries of a rotor act on the groups (docs/theory/linear_map.md):

- **relabelling** the blades (:func:`relabelled`): after 1/N_b of a revolution blade k - 1
  stands where blade k stood; the arrays of a group that is ``per_blade`` (axis 0 the blade)
  roll by one along that axis;
- **turning** the rotor about the shaft, z of the hub frame (:func:`turned_groups`): a
  ``kind = "vector"`` group (last axis a 3-vector in the hub frame) turns, a ``"harmonics"``
  group (a_0, s_1, c_1[, s_2, c_2], a distribution over the disk's azimuth) becomes
  f'(psi) = f(psi - angle) (:func:`aero.inflow.chen.rotate_harmonics` into axes turned back by
  the angle), a ``"scalar"`` group stays; a group of ``kind = None`` (disk states of no stated
  layout) cannot be turned.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from aero.inflow.chen import rotate_harmonics
from wake.rotor_wake import turned

KINDS = ("scalar", "vector", "harmonics", None)
#: the group of a hinged rotor's hinge angles and rates (N_b, 4): q_1, q_2, their rates
HINGE_GROUP = "hinge angles and rates"


@dataclass(frozen=True)
class MapGroup:
    """One named array of a marching scheme's state (module text)."""

    name: str
    values: np.ndarray
    per_blade: bool = False  # axis 0 is the blade index
    kind: str | None = "scalar"

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"MapGroup.kind must be one of {KINDS}, got {self.kind!r}")
        values = np.array(self.values, dtype=float)
        if self.kind == "vector" and (values.ndim == 0 or values.shape[-1] != 3):
            raise ValueError(f"the vector group {self.name!r} must end in 3 components")
        object.__setattr__(self, "values", values)


def by_name(groups) -> dict[str, np.ndarray]:
    """The groups' arrays by name."""
    return {g.name: g.values for g in groups}


def flatten(groups) -> np.ndarray:
    """All groups' values as one vector, in order."""
    return np.concatenate([g.values.ravel() for g in groups]) if groups else np.zeros(0)


def with_values(groups, vector: np.ndarray) -> list[MapGroup]:
    """The groups with their values taken from ``vector`` (the layout of :func:`flatten`)."""
    vector = np.asarray(vector, float)
    size = sum(g.values.size for g in groups)
    if vector.shape != (size,):
        raise ValueError(f"a state vector of the groups has {size} entries, got {vector.shape}")
    out, at = [], 0
    for g in groups:
        n = g.values.size
        out.append(replace(g, values=vector[at : at + n].reshape(g.values.shape)))
        at += n
    return out


def slices(groups) -> dict[str, slice]:
    """Where each group's entries lie in the vector of :func:`flatten`."""
    out, at = {}, 0
    for g in groups:
        out[g.name] = slice(at, at + g.values.size)
        at += g.values.size
    return out


def relabelled(groups) -> list[MapGroup]:
    """Blade k's arrays moved to blade k + 1 (the last to the first): the state 1/N_b of a
    revolution on, told from the blades' places (module text)."""
    return [replace(g, values=np.roll(g.values, 1, axis=0)) if g.per_blade else g for g in groups]


def turned_groups(groups, angle: float) -> list[MapGroup]:
    """The groups of a rotor turned by ``angle`` (rad) about z of the hub frame (module
    text)."""
    out = []
    for g in groups:
        v = g.values
        if g.kind == "vector":
            v = turned(v, angle)
        elif g.kind == "harmonics":
            v = rotate_harmonics(v, -angle)  # the field turned on: axes turned back
        elif g.kind is None:
            raise ValueError(
                f"the state group {g.name!r} has no stated azimuthal layout, so it cannot be "
                "turned with the rotor (linearize over a blade passage instead)"
            )
        out.append(replace(g, values=v))
    return out
