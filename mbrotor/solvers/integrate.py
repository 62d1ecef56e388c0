"""Implicit time integration: generalized-alpha on the rotation group.

Scheme: Chung & Hulbert (1993, J. Appl. Mech. 60, 371-375) in the Lie-group form of Arnold &
Brüls (2007, Multibody Syst. Dyn. 18, 185-202, Algorithm 1), with the spatial tangent
(velocities [u_dot, omega], omega = axial(R_dot R^T)) and the exponential map for the
rotation increments (Bauchau, Flexible Multibody Dynamics, 2011, ch. 17); the configuration
itself is stored in Wiener–Milenkovic parameters (docs/theory/dynamics.md, whose labels
(D1)... are cited below):

    Delta_n = h v_n + h^2 (1/2 - beta) a_n + h^2 beta a_{n+1}
    q_{n+1} = Delta_n (+) q_n            (u added, R_{n+1} = exp(Delta_rot~) R_n)
    v_{n+1} = v_n + h (1 - gamma) a_n + h gamma a_{n+1}
    (1 - alpha_m) a_{n+1} + alpha_m a_n = (1 - alpha_f) vdot_{n+1} + alpha_f vdot_n   (D10)

a is the algorithmic (pseudo-)acceleration, vdot the true one; the equations of motion hold
at t_{n+1} with vdot_{n+1}. Newton corrects the configuration with the same nodal increments
as the statics ([du, dpsi], c <- dpsi (+) c), so the iteration matrix is

    S = K + gamma/(beta h) C T + (1 - alpha_m)/((1 - alpha_f) beta h^2) M T,         (D11)

with T = J^-1(Delta_rot), the inverse left Jacobian of the exponential map, on the
rotation columns (docs/theory/rotations.md (WM-13)). S is factorized by the model's
assembler (a band LU in a bandwidth-reducing order; :mod:`mbrotor.model.assembly`). The
factorized S is reused across iterations and steps while the residual falls by at least a
factor 20 per iteration (modified Newton; iterations that reuse it evaluate the residual
alone, without the matrix).
The matrix is also refreshed at the start of a step that follows a slow one, and at the
start of every step once a reused matrix has gone stale (a rotor turns under its matrix).
A step that fails is retried with halved steps down to ``min_step`` and grows back after
easy steps; then
:class:`DynamicsError` reports the time, step, worst node and DOF and the residual history.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse.linalg as spla

from elements.rotation import vectorized
from mbrotor.model.system import Model, Motion, State


@dataclass(frozen=True)
class GeneralizedAlpha:
    """Parameters from the spectral radius at infinite frequency rho_inf in [0, 1].

    alpha_m = (2 rho - 1)/(rho + 1), alpha_f = rho/(rho + 1), gamma = 1/2 - alpha_m + alpha_f,
    beta = (1 - alpha_m + alpha_f)^2 / 4   (Chung & Hulbert 1993, eqs. 25 and 17-19; D9).
    rho_inf = 1 is the trapezoidal rule (no dissipation).
    """

    rho_inf: float = 0.8

    def __post_init__(self):
        if not 0.0 <= self.rho_inf <= 1.0:
            raise ValueError(f"rho_inf must lie in [0, 1], got {self.rho_inf!r}")

    @property
    def alpha_m(self) -> float:
        return (2.0 * self.rho_inf - 1.0) / (self.rho_inf + 1.0)

    @property
    def alpha_f(self) -> float:
        return self.rho_inf / (self.rho_inf + 1.0)

    @property
    def gamma(self) -> float:
        return 0.5 - self.alpha_m + self.alpha_f

    @property
    def beta(self) -> float:
        return 0.25 * (1.0 - self.alpha_m + self.alpha_f) ** 2


@dataclass(frozen=True)
class DynamicOptions:
    """Settings of :func:`integrate`."""

    scheme: GeneralizedAlpha = field(default_factory=GeneralizedAlpha)
    residual_tol: float = 1e-8
    increment_tol: float = 1e-8
    max_iterations: int = 12
    min_step: float = 1e-8
    reuse_ratio: float = 0.05


@dataclass(frozen=True)
class PastStep:
    """What the predictor (D12a) keeps of an earlier accepted state: the step that left it,
    its true accelerations and its joint multipliers."""

    step: float
    acceleration: np.ndarray  # (n, 6)
    multipliers: np.ndarray


@dataclass(frozen=True)
class DynamicState:
    """Everything the scheme carries from step to step; ``past`` holds up to two earlier
    states for the predictor, newest first (empty at a start or after a step change), and
    ``extrapolate`` whether the predictor may use them (False once a step failed with them)."""

    time: float
    state: State
    motion: Motion  # velocities and true accelerations
    pseudo: np.ndarray  # algorithmic accelerations a, (n, 6)
    past: tuple[PastStep, ...] = ()
    extrapolate: bool = True


class DynamicsError(RuntimeError):
    """A time step could not be converged even at the smallest step size."""


def initial_conditions(model: Model, state=None, velocity=None, time: float = 0.0):
    """Initial state with accelerations consistent with the equations of motion (D13).

    Solves M vdot + B^T dlambda = -r(q, v, vdot = 0) with the joints' acceleration-level
    constraints B vdot = -Bdot v (driven nodes take their prescribed motion). Bdot v is the
    second difference of the constraints along the motion q(t) = exp(t v) q. A singular mass
    matrix (massless rotations, i22 = i33 = 0) cannot give accelerations: they start at zero
    and a warning says so.
    """
    n = model.n_nodes
    state = state or model.reference_state()
    vel = np.zeros((n, 6)) if velocity is None else np.asarray(velocity, float).reshape(n, 6)
    state, motion = model.prescribed(time, state, Motion(vel, np.zeros((n, 6))))
    terms = model.dynamic_terms(state, motion, mass_factor=1.0, stiffness_factor=0.0, time=time)
    rhs = terms.residual.copy()
    rhs[6 * n :] += _constraint_velocity_term(model, state, motion, time)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", spla.MatrixRankWarning)
        try:
            vdot = -spla.spsolve(terms.matrix.tocsc(), rhs)
        except RuntimeError:
            vdot = np.full(model.n_dof, np.nan)
    if not np.all(np.isfinite(vdot)):
        warnings.warn(
            "the mass matrix is singular (sections or bodies without rotary inertia?): "
            "initial accelerations set to zero",
            RuntimeWarning,
            stacklevel=2,
        )
        vdot = np.zeros(model.n_dof)
    acc = motion.acceleration.copy()
    free = model.assembler.free
    nodal = free[free < 6 * n]
    acc.ravel()[nodal] = vdot[nodal]
    motion = Motion(motion.velocity, acc)
    state = State(state.u, state.c, state.multipliers + vdot[6 * n :], state.joint_angles)
    return DynamicState(time, model.accepted(state), motion, acc.copy())


def _constraint_velocity_term(model: Model, state: State, motion: Motion, time: float):
    """Scaled Bdot v of the joints: central second difference of the constraint rows."""
    n6 = 6 * model.n_nodes
    v = motion.velocity
    extent = np.linalg.norm(np.ptp(model.positions, axis=0)) or 1.0
    rate = max(
        float(np.max(np.abs(v[:, :3]), initial=0.0)) / extent,
        float(np.max(np.abs(v[:, 3:]), initial=0.0)),
    )
    if not model.joints or rate == 0.0:
        return np.zeros(model.n_dof - n6)
    eps = 1e-4 / rate
    step = np.zeros(model.n_dof)
    step[:n6] = eps * v.ravel()

    def rows(s):
        terms = model.dynamic_terms(s, motion, mass_factor=1.0, stiffness_factor=0.0, time=time)
        return terms.residual[n6:]

    return (rows(state.incremented(step)) - 2.0 * rows(state) + rows(state.incremented(-step))) / (
        eps * eps
    )


def _kinematics(start: DynamicState, state: State, h: float, ga: GeneralizedAlpha):
    """Algorithmic and true accelerations, velocities and the rotation increments (D10)."""
    du = state.u - start.state.u
    # rotation increment as the rotation vector of R_{n+1} R_n^T (the exponential map, as in
    # the predictor), so a uniform rotation solves the discrete equations exactly
    drot = vectorized.wm_to_rotation_vector(vectorized.wm_compose(state.c, -start.state.c))
    delta = np.concatenate([du, drot], axis=1)
    v0, a0, vd0 = start.motion.velocity, start.pseudo, start.motion.acceleration
    a1 = (delta - h * v0 - h * h * (0.5 - ga.beta) * a0) / (ga.beta * h * h)
    v1 = v0 + h * (1.0 - ga.gamma) * a0 + h * ga.gamma * a1
    vd1 = ((1.0 - ga.alpha_m) * a1 + ga.alpha_m * a0 - ga.alpha_f * vd0) / (1.0 - ga.alpha_f)
    return a1, Motion(v1, vd1), drot


def predicted(start: DynamicState, h: float) -> tuple[np.ndarray, np.ndarray]:
    """True accelerations and joint multipliers predicted at t_n + h (D12a).

    Both extrapolate over the earlier states of equal steps: constant with none (D12, a start
    or a changed step), linearly with one, quadratically with two. The multipliers matter most:
    the reaction forces at a blade root turn with the rotor, and held constant they leave a
    residual of the centrifugal force times the step's azimuth. Extrapolation gains where a
    step turns the response's harmonics by less than 60 deg and loses above (a harmonic turned
    by phi per step leaves an error |2 sin(phi/2)|^k, k = 1 constant, 3 quadratic): a coarse
    step of a flexible blade may fail with it, and :func:`integrate` then retries with (D12)
    and keeps to it.
    """
    vd0, lam0 = start.motion.acceleration, start.state.multipliers
    past = []
    for earlier in start.past if start.extrapolate else ():  # the run of equal earlier steps
        if abs(earlier.step - h) > 1e-9 * h:
            break
        past.append(earlier)
    if not past:
        return vd0, lam0
    if len(past) == 1:
        return 2.0 * vd0 - past[0].acceleration, 2.0 * lam0 - past[0].multipliers
    one, two = past
    return (
        3.0 * vd0 - 3.0 * one.acceleration + two.acceleration,
        3.0 * lam0 - 3.0 * one.multipliers + two.multipliers,
    )


def _try_step(model, start: DynamicState, h, opts: DynamicOptions, cache: dict):
    ga = opts.scheme
    t1 = start.time + h
    v0, a0 = start.motion.velocity, start.pseudo
    vd1, multipliers = predicted(start, h)
    a1 = ((1.0 - ga.alpha_f) * vd1 + ga.alpha_f * start.motion.acceleration - ga.alpha_m * a0) / (
        1.0 - ga.alpha_m
    )  # (D10) solved for a_{n+1}
    delta = h * v0 + h * h * ((0.5 - ga.beta) * a0 + ga.beta * a1)
    dc = vectorized.wm_from_rotation_vector(np.ascontiguousarray(delta[:, 3:]))
    state = State(
        start.state.u + delta[:, :3],
        vectorized.wm_compose(dc, start.state.c),
        multipliers,
        start.state.joint_angles,
    )
    state = model.prescribed(t1, state)
    damping = ga.gamma / (ga.beta * h)  # factors of C and M in S (D11)
    mass = (1.0 - ga.alpha_m) / ((1.0 - ga.alpha_f) * ga.beta * h * h)
    extent = np.linalg.norm(np.ptp(model.positions, axis=0)) or 1.0
    round_off = model.round_off_force
    history = []
    inc = np.inf
    factors = {"damping_factor": damping, "mass_factor": mass}
    for it in range(1, opts.max_iterations + 1):
        a1, motion, drot = _kinematics(start, state, h, ga)
        state, motion = model.prescribed(t1, state, motion)
        # the matrix is assembled only where it will be factorized; otherwise the residual
        # alone, its constraint rows scaled as in the factorized matrix
        fresh_step = it == 1 and (cache.get("last_iterations", 0) > 3 or cache.get("stale"))
        refresh = cache.get("lu") is None or cache.get("h") != h or fresh_step
        if refresh:
            transform = vectorized.rotation_vector_tangent_inverse(drot)
            terms = model.dynamic_terms(
                state, motion, **factors, column_transform=transform, time=t1
            )
            res, force_scale = terms.residual, terms.force_scale
        else:
            res, force_scale = model.dynamic_residual(state, motion, t1, cache["scale"])
        rnorm = float(np.max(np.abs(res)))
        history.append(rnorm)
        # floor: round-off of the iteration matrix acting on the configuration (matters for
        # a steady rigid rotor, whose physical forces, and so force_scale, are nearly zero)
        diagonal = terms.matrix.diagonal() if refresh else cache["diagonal"]
        floor = 100.0 * np.finfo(float).eps * float(np.max(np.abs(diagonal)))
        tol = max(opts.residual_tol * force_scale, round_off, floor * extent)
        if not np.isfinite(rnorm):
            return None, it, history, int(np.argmax(~np.isfinite(res)))
        if rnorm <= tol and inc <= opts.increment_tol:
            driven = model.prescribed(t1, state, motion)
            past = (PastStep(h, start.motion.acceleration, start.state.multipliers),)
            new = DynamicState(
                t1,
                model.accepted(driven[0]),
                driven[1],
                a1,
                past + start.past[:1],
                start.extrapolate,
            )
            return new, it, history, -1
        stale = len(history) > 1 and rnorm > opts.reuse_ratio * history[-2]
        if stale and not refresh:
            transform = vectorized.rotation_vector_tangent_inverse(drot)
            terms = model.dynamic_terms(
                state, motion, **factors, column_transform=transform, time=t1
            )
            res, refresh = terms.residual, True
            diagonal = terms.matrix.diagonal()
            cache["stale"] = True  # from now on refresh at each step's start (a rotor turns
            # under its matrix: one from the last step is a poor one for this step)
        if refresh:
            try:
                cache["lu"] = model.assembler.factorize(terms.matrix)
            except RuntimeError:  # exactly singular iteration matrix
                return None, it, history, int(np.argmax(np.abs(res)))
            cache.update(h=h, scale=terms.constraint_scale, diagonal=diagonal)
        d = -cache["lu"].solve(res)
        if not np.all(np.isfinite(d)):
            return None, it, history, int(np.argmax(np.abs(res)))
        d6 = d[: 6 * model.n_nodes].reshape(-1, 6)
        inc = max(float(np.max(np.abs(d6[:, :3]))) / extent, float(np.max(np.abs(d6[:, 3:]))))
        state = state.incremented(d)
    return None, opts.max_iterations, history, int(np.argmax(np.abs(res)))


def integrate(
    model: Model,
    t_end: float,
    dt: float,
    options: DynamicOptions | None = None,
    initial: DynamicState | None = None,
    on_step: Callable[[DynamicState], None] | None = None,
) -> DynamicState:
    """March from ``initial`` (default: rest at t = 0) to ``t_end`` with steps ``dt``.

    ``on_step`` is called after every accepted step (write results there: whatever it has
    written stays written if a later step fails). A failed step is retried once with the
    constant predictor (D12) if it used extrapolation, then with halved steps, which grow
    back toward ``dt`` after easy steps but land on the end of the step that failed: every
    ``dt`` from the start is reached (a free wake advances on that grid).
    """
    opts = options or DynamicOptions()
    if not (dt > 0.0 and np.isfinite(dt)):
        raise ValueError(f"time step must be positive and finite, got {dt!r}")
    current = initial or initial_conditions(model)
    cache: dict = {}
    h = dt
    grid = None  # the end of the step of size dt being covered in shorter steps
    while t_end - current.time > 1e-9 * dt:
        remaining = t_end - current.time
        if grid is not None:
            remaining = grid - current.time
        h = remaining if remaining < 1.01 * h else h  # land without a sliver step
        new, iterations, history, worst = _try_step(model, current, h, opts, cache)
        extrapolated = current.extrapolate and any(
            abs(p.step - h) <= 1e-9 * h for p in current.past[:1]
        )
        if new is None and extrapolated:
            current = dataclasses.replace(current, extrapolate=False)  # retry with (D12)
            cache.clear()
            continue
        if new is None:
            if h / 2.0 < opts.min_step:
                raise DynamicsError(
                    f"time step from t = {current.time:.6g} s failed at the minimum step "
                    f"{h:.3g} s: residual history {', '.join(f'{r:.2e}' for r in history)}; "
                    f"worst at {model.describe_dof(max(worst, 0))}"
                )
            if grid is None:
                grid = min(current.time + h, t_end)
            h /= 2.0
            cache.clear()
            continue
        current = new
        cache["last_iterations"] = iterations
        if on_step is not None:
            on_step(current)
        if iterations <= opts.max_iterations // 2 and h < dt:
            h = min(2.0 * h, dt)
            cache.clear()
        if grid is not None and grid - current.time <= 1e-9 * dt:  # on the grid again
            grid = min(grid + dt, t_end) if h < dt else None
    return current
