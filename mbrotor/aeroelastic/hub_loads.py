"""Hub loads: what the blades transmit to the hub, in the hub frame with the HART II signs.

The joints that attach to the hub node carry every load between rotor and hub. In the residual a
joint adds B^T lambda (plus a revolute spring-damper's generalized force) to its nodes' rows as an
internal force, so the load it applies ON the hub node is minus that part of the hub's rows: force
F and moment M about the hub node, moved to the hub centre (M + (x_hub - x_0) x F) and resolved in
the hub frame H (docs/conventions.md, "Hub loads": x aft at azimuth 0, y to the advancing side, z
up the shaft, the rotor turning about +z). Then

    thrust T = F_z,   H-force = F_x (aft),   Y-force = F_y,
    rolling moment = -M_x (advancing side down positive),
    pitching moment = M_y (nose up positive),
    torque Q = -M_z (the shaft torque that drives the rotor), power P = Q Omega.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from elements.joints import RevoluteJoint
from mbrotor.model.system import Model, Motion, State


@dataclass(frozen=True)
class HubLoads:
    """Rotor loads on the hub in the hub frame (N, N m, W)."""

    thrust: float
    h_force: float
    y_force: float
    roll_moment: float
    pitch_moment: float
    torque: float
    power: float
    force: np.ndarray  # (3,) in H
    moment: np.ndarray  # (3,) in H, about the hub centre


def hub_loads(
    model: Model,
    state: State,
    hub: int,
    motion: Motion | None = None,
    time: float = 0.0,
    axes: np.ndarray | None = None,
    centre: np.ndarray | None = None,
    speed: float = 0.0,
    ground: int | None = None,
) -> HubLoads:
    """Loads the joints at node ``hub`` apply to it (module text; docs/theory/coupling.md
    (CP-4)). ``axes`` (3, 3) holds the
    hub-frame axes as columns in inertial components (identity: the inertial frame is H);
    ``centre`` the hub centre (default the hub node); ``speed`` Omega for the power; a joint
    between the hub and ``ground`` (a free shaft's bearing) is not the rotor's: skipped."""
    axes = np.eye(3) if axes is None else np.asarray(axes, float)
    x = model.positions + state.u
    centre = x[hub] if centre is None else np.asarray(centre, float)
    omega = np.zeros((model.n_nodes, 3)) if motion is None else motion.velocity[:, 3:]
    angles = model.joint_angles(state) if model.revolute_joints else np.zeros(0)
    on_hub = np.zeros(6)
    offset, revolute = 0, 0
    for joint in model.joints:
        a, b, m = joint.node_a, joint.node_b, joint.n_equations
        lam = state.multipliers[offset : offset + m]
        offset += m
        is_revolute = isinstance(joint, RevoluteJoint)
        theta = angles[revolute] if is_revolute else None
        revolute += is_revolute
        if hub not in (a, b) or (ground is not None and ground in (a, b)):
            continue
        args = (model.positions[a], model.positions[b], state.u[a], state.u[b])
        args += (state.c[a], state.c[b], lam)
        if is_revolute:
            _, jac, _ = joint.evaluate(*args, theta=theta, time=time)
            internal = (
                jac.T @ lam
                + joint.spring(state.c[a], state.c[b], omega[a], omega[b], theta, time)[0]
            )
        else:
            _, jac, _ = joint.evaluate(*args)
            internal = jac.T @ lam
        on_hub -= internal[:6] if hub == a else internal[6:]
    force = on_hub[:3]
    moment = on_hub[3:] + np.cross(x[hub] - centre, force)
    return resolved_hub_loads(force, moment, axes, speed)


def resolved_hub_loads(force, moment, axes: np.ndarray, speed: float) -> HubLoads:
    """:class:`HubLoads` of the force and moment (about the hub centre, inertial components)
    the rotor puts on the hub, resolved in the hub frame ``axes`` (columns) with the HART II
    signs of the module text; ``speed`` Omega for the power."""
    f, mh = axes.T @ np.asarray(force, float), axes.T @ np.asarray(moment, float)
    torque = -float(mh[2])
    return HubLoads(
        thrust=float(f[2]),
        h_force=float(f[0]),
        y_force=float(f[1]),
        roll_moment=-float(mh[0]),
        pitch_moment=float(mh[1]),
        torque=torque,
        power=torque * speed,
        force=f,
        moment=mh,
    )
