"""Rigid bodies and generalized-alpha dynamics against analytical and published results.

Sources: Chung & Hulbert (1993) J. Appl. Mech. 60 for the scheme parameters; cantilever
frequencies beta_1 L = 1.8751 (Euler–Bernoulli, e.g. Meirovitch, Elements of Vibration
Analysis, 1986, table 7.1); tip-mass oscillator with Rayleigh's effective beam mass
33/140 m_beam (Rayleigh, Theory of Sound, 1877); spin-up: Simo & Vu-Quoc (1988) CMAME 66,
example 5.1, tip lag peak -0.572 m at t = 6.75 s (digitized figure).
"""

from __future__ import annotations

import numpy as np
import pytest

from elements.body import RigidBody, body_inertial
from elements.rotation import vectorized as V
from elements.section import Section
from mbrotor.model.system import Drive, Motion
from mbrotor.solvers.integrate import (
    DynamicOptions,
    DynamicsError,
    GeneralizedAlpha,
    initial_conditions,
    integrate,
)
from validation.beams import straight_cantilever
from validation.dynamics import spin_up


def _cantilever(n_el=6, order=3, rho_a=1.0, i_rot=1e-5):
    sec = Section.from_properties(
        EA=1e4,
        GA2=1e4,
        GA3=1e4,
        GJ=1.0,
        EI2=1.0,
        EI3=1.0,
        mass_per_length=rho_a,
        i22=i_rot,
        i33=i_rot,
    )
    return straight_cantilever(1.0, n_el, order, sec)


def _upward_crossing_periods(t, z):
    idx = np.where((z[:-1] < 0) & (z[1:] >= 0))[0]
    tc = t[idx] - z[idx] * (t[idx + 1] - t[idx]) / (z[idx + 1] - z[idx])
    return np.diff(tc)


def _free_vibration(model, t_end, dt, rho_inf, amplitude=1e-3):
    x = model.positions[:, 0]
    vel = np.zeros((model.n_nodes, 6))
    vel[:, 2] = amplitude * (x / x.max()) ** 2
    ini = initial_conditions(model, velocity=vel)
    hist = []

    def record(step):
        energy = model.kinetic_energy(step.state, step.motion) + model.strain_energy(step.state)
        hist.append((step.time, step.state.u[-1, 2], energy))

    e0 = model.kinetic_energy(ini.state, ini.motion)
    opts = DynamicOptions(scheme=GeneralizedAlpha(rho_inf))
    integrate(model, t_end, dt, opts, initial=ini, on_step=record)
    h = np.array(hist)
    return h[:, 0], h[:, 1], h[:, 2], e0


def test_scheme_parameters():
    """Chung & Hulbert (1993) eq. 25: rho_inf = 1 is the trapezoidal rule."""
    ga = GeneralizedAlpha(1.0)
    assert (ga.alpha_m, ga.alpha_f, ga.gamma, ga.beta) == (0.5, 0.5, 0.5, 0.25)
    ga = GeneralizedAlpha(0.0)
    assert np.allclose((ga.alpha_m, ga.alpha_f, ga.gamma, ga.beta), (-1.0, 0.0, 1.5, 1.0))
    with pytest.raises(ValueError, match="rho_inf"):
        GeneralizedAlpha(1.5)


def test_rigid_body_inertial_tangents_match_finite_differences():
    rng = np.random.default_rng(5)
    a = rng.normal(size=(3, 3))
    body = RigidBody.from_properties(2.0, a @ a.T + np.eye(3), centre_of_mass=(0.1, -0.2, 0.3))
    m0 = body.mass_matrix[None]
    c, w, acc, al = (rng.normal(size=(1, 3)) for _ in range(4))
    _, mass, gyro, stiff = body_inertial(c, w, acc, al, m0)
    h = 1e-6

    def res(cc=c, ww=w, aa=acc, ll=al):
        return body_inertial(cc, ww, aa, ll, m0)[0][0]

    for j in range(3):
        e = np.zeros((1, 3))
        e[0, j] = h
        assert np.allclose((res(ww=w + e) - res(ww=w - e)) / (2 * h), gyro[0][:, 3 + j], atol=1e-6)
        assert np.allclose((res(aa=acc + e) - res(aa=acc - e)) / (2 * h), mass[0][:, j], atol=1e-6)
        assert np.allclose(
            (res(ll=al + e) - res(ll=al - e)) / (2 * h), mass[0][:, 3 + j], atol=1e-6
        )
        cp = V.wm_compose(V.wm_from_rotation_vector(e), c)
        cm = V.wm_compose(V.wm_from_rotation_vector(-e), c)
        assert np.allclose((res(cc=cp) - res(cc=cm)) / (2 * h), stiff[0][:, 3 + j], atol=1e-6)


def test_rigid_body_rejects_bad_properties():
    with pytest.raises(ValueError, match="mass must be a positive"):
        RigidBody.from_properties(-1.0)
    with pytest.raises(ValueError, match="symmetric"):
        RigidBody(np.triu(np.ones((6, 6))))


def test_cantilever_period_and_energy_with_trapezoidal_rule():
    """First bending period 2 pi/(1.8751^2 sqrt(EI/rho A L^4)); energy conserved at rho = 1."""
    model = _cantilever()
    t1 = 2 * np.pi / (1.8751**2)
    t, z, energy, e0 = _free_vibration(model, 2.2 * t1, t1 / 60, 1.0)
    periods = _upward_crossing_periods(t, z)
    assert abs(periods[0] / t1 - 1.0) < 2e-3
    assert np.max(np.abs(energy / e0 - 1.0)) < 1e-6


def test_second_order_accuracy_in_time():
    """Period error of the trapezoidal rule falls as h^2: (omega h)^2/12 to leading order."""
    model = _cantilever(n_el=3)
    t1 = 2 * np.pi / (1.8751**2)
    errors = []
    for n in (20, 40):
        t, z, _, _ = _free_vibration(model, 2.3 * t1, t1 / n, 1.0)
        errors.append(_upward_crossing_periods(t, z)[0])
    ref = errors[1] + (errors[1] - errors[0]) / 3.0  # Richardson extrapolation
    ratio = (errors[0] - ref) / (errors[1] - ref)
    assert 3.5 < ratio < 4.5
    assert (
        abs((errors[0] - ref) / ref - (2 * np.pi / 20) ** 2 / 12) < 0.3 * (2 * np.pi / 20) ** 2 / 12
    )


def test_numerical_dissipation_damps_a_nonlinear_vibration():
    """rho_inf = 0.5 dissipates the energy of a large-amplitude vibration.

    Generalized-alpha dissipates an algorithmic energy, not the physical one step by step:
    the physical energy may rise by a small fraction of itself over one step (measured
    here below 3e-4); a strictly monotone decay needs an energy-decaying scheme.
    """
    model = _cantilever(n_el=4)
    _, _, energy, e0 = _free_vibration(model, 3.0, 0.02, 0.5, amplitude=1.0)
    assert energy[-1] < 0.999 * e0
    assert np.max(np.diff(energy)) < 1e-3 * e0
    _, _, energy_1, _ = _free_vibration(model, 3.0, 0.02, 1.0, amplitude=1.0)
    assert abs(energy_1[-1] / e0 - 1.0) < 5e-3  # the trapezoidal rule keeps it


def test_tip_mass_oscillator():
    """Light cantilever with a tip body: omega^2 = 3EI/L^3 / (M + 33/140 m_beam)."""
    model = _cantilever(n_el=4, rho_a=1e-3, i_rot=1e-9)
    tip_mass = 1.0
    model.add_rigid_body(model.n_nodes - 1, RigidBody.from_properties(tip_mass, 1e-6 * np.eye(3)))
    k = 3.0
    omega = np.sqrt(k / (tip_mass + 33.0 / 140.0 * 1e-3))
    period = 2 * np.pi / omega
    vel = np.zeros((model.n_nodes, 6))
    vel[-1, 2] = 1e-3
    ini = initial_conditions(model, velocity=vel)
    hist = []
    integrate(
        model,
        2.2 * period,
        period / 80,
        DynamicOptions(scheme=GeneralizedAlpha(1.0)),
        initial=ini,
        on_step=lambda s: hist.append((s.time, s.state.u[-1, 2])),
    )
    h = np.array(hist)
    # shear flexibility adds PL/GA to the static deflection: k = 1/(L^3/3EI + L/GA)
    k_timoshenko = 1.0 / (1.0 / 3.0 + 1.0 / 1e4)
    expected = period * np.sqrt(k / k_timoshenko)
    assert abs(_upward_crossing_periods(h[:, 0], h[:, 1])[0] / expected - 1.0) < 2e-3


def test_driven_node_follows_its_prescribed_rotation():
    model = _cantilever(n_el=2)
    model.clamped.clear()
    model.drive(0, Drive(np.array([0.0, 0.0, 1.0]), lambda t: t**2, lambda t: 2 * t, lambda t: 2.0))
    final = integrate(model, 0.5, 0.01)
    expected = V.wm_from_rotation_vector(np.array([0.0, 0.0, 0.25]))
    assert np.allclose(final.state.c[0], expected)
    assert np.allclose(final.motion.velocity[0], [0, 0, 0, 0, 0, 1.0])
    assert np.allclose(final.motion.acceleration[0], [0, 0, 0, 0, 0, 2.0])
    assert np.allclose(final.state.u[0], 0.0)


def test_failure_reports_time_node_and_dof():
    model = _cantilever(n_el=2)
    model.add_nodal_load(model.n_nodes - 1, force=(0.0, 0.0, 1e3))
    opts = DynamicOptions(max_iterations=1, min_step=0.05)
    with pytest.raises(DynamicsError, match=r"t = 0 s .* node \d+ DOF (u|psi)\d"):
        integrate(model, 1.0, 0.1, opts)


def test_results_written_before_a_failure_are_kept():
    """Steps accepted before a failure reach on_step: a load that jumps at t = 0.05 s."""
    model = _cantilever(n_el=2)
    model.beams[0].add_distributed_load(force=(0.0, 0.0, 1.0))
    written = []

    def record(step):
        written.append(step.time)
        if step.time >= 0.05 - 1e-12:
            model.beams[0].dead_load[:, 2] = 1e9  # an impossible load from here on

    with pytest.raises(DynamicsError):
        integrate(
            model, 1.0, 0.01, DynamicOptions(max_iterations=4, min_step=0.004), on_step=record
        )
    assert len(written) >= 5 and np.all(np.diff(written) > 0)


def _hinged_point_mass(omega):
    """Ground node 0, a hinge about z at the origin (node 1) and a point mass rigidly held
    1 m out along x (node 2), spinning at omega."""
    from elements.joints import RevoluteJoint, RigidConnection
    from mbrotor.model.system import Model

    model = Model(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]))
    model.clamp(0)
    model.add_joint(RevoluteJoint(0, 1, np.array([0.0, 0.0, 1.0])))
    model.add_joint(RigidConnection(1, 2))
    model.add_rigid_body(1, RigidBody.from_properties(1e-3, 1e-4 * np.eye(3)))
    model.add_rigid_body(2, RigidBody.from_properties(1.0, 1e-4 * np.eye(3)))
    vel = np.zeros((3, 6))
    vel[2, 1] = omega
    vel[1:, 5] = omega
    return model, vel


def test_initial_accelerations_include_the_centripetal_term():
    """A mass held rigidly 1 m from a hinge, spinning at omega: a = -omega^2 r = -9 m/s^2
    (from the constraints' Bdot v; a flexible rod would start unstretched, with a = 0)."""
    model, vel = _hinged_point_mass(3.0)
    ini = initial_conditions(model, velocity=vel)
    assert np.isclose(ini.motion.acceleration[-1, 0], -9.0, rtol=2e-3)
    assert abs(ini.motion.acceleration[-1, 1]) < 1e-6


def test_steady_rotation_is_exact_with_a_driven_joint():
    """A rigid rotor at constant speed: no spurious driving torque, steps converge."""
    from elements.joints import RevoluteJoint
    from mbrotor.model.system import Model

    omega = 10.0
    model = Model(np.zeros((2, 3)) + [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    model.clamp(0)
    model.add_rigid_body(1, RigidBody.from_properties(1.0, np.diag([0.3, 0.3, 0.3])))
    model.add_joint(RevoluteJoint(0, 1, np.array([0.0, 0.0, 1.0]), driver=lambda t: omega * t))
    vel = np.zeros((2, 6))
    vel[1, 5] = omega
    ini = initial_conditions(model, velocity=vel)
    dt = np.radians(1.0) / omega
    final = integrate(model, 400 * dt, dt, initial=ini)
    torque = final.state.multipliers[5]
    assert abs(torque) < 1e-6 * 0.3 * omega**2
    assert np.isclose(final.state.joint_angles[0], omega * 400 * dt)


def _generalized_alpha_step(model, start, h, ga):
    """The discrete equations of one step as docs/theory/dynamics.md states them, built
    from public pieces: state -> (residual and iteration matrix at t_n + h).

    Delta = [u_{n+1} - u_n; log(R_{n+1} R_n^T)] gives the algorithmic acceleration a_{n+1}
    (D10), the velocity and the true acceleration, and the matrix takes the factors of (D11)
    with T = J^-1(Delta_rot) on the rotation columns.
    """
    t1 = start.time + h
    v0, a0, vd0 = start.motion.velocity, start.pseudo, start.motion.acceleration

    def terms(state):
        du = state.u - start.state.u
        drot = V.wm_to_rotation_vector(V.wm_compose(state.c, -start.state.c))
        delta = np.concatenate([du, drot], axis=1)
        a1 = (delta - h * v0 - h * h * (0.5 - ga.beta) * a0) / (ga.beta * h * h)
        v1 = v0 + h * (1.0 - ga.gamma) * a0 + h * ga.gamma * a1
        vd1 = ((1.0 - ga.alpha_m) * a1 + ga.alpha_m * a0 - ga.alpha_f * vd0) / (1.0 - ga.alpha_f)
        state, motion = model.prescribed(t1, state, Motion(v1, vd1))
        return model.dynamic_terms(
            state,
            motion,
            damping_factor=ga.gamma / (ga.beta * h),
            mass_factor=(1 - ga.alpha_m) / ((1 - ga.alpha_f) * ga.beta * h * h),
            column_transform=V.rotation_vector_tangent_inverse(drot),
            time=t1,
        )

    return terms


def test_iteration_matrix_matches_finite_differences():
    """S = K + gamma/(beta h) C T + ... against central differences of the step residual.

    The step residual is written from the documented scheme; the step that integrate takes
    solves it (so these are the integrator's equations), and the matrix Model.dynamic_terms
    assembles with the scheme's factors is its derivative.
    """
    model, vel = _hinged_point_mass(5.0)
    model.joints[0] = type(model.joints[0])(
        0, 1, np.array([0.0, 0.0, 1.0]), stiffness=3.0, damping=0.2, rest_angle=lambda t: 0.1 * t
    )
    ga = GeneralizedAlpha(0.8)
    h = 0.01
    start = integrate(
        model, 5 * h, h, DynamicOptions(scheme=ga), initial=initial_conditions(model, velocity=vel)
    )
    terms = _generalized_alpha_step(model, start, h, ga)
    stepped = integrate(model, 6 * h, h, DynamicOptions(scheme=ga), initial=start).state
    rng = np.random.default_rng(1)
    trial = stepped.incremented(
        np.concatenate([1e-4 * rng.normal(size=6 * model.n_nodes), np.zeros(model.n_multipliers)])
    )
    free = model.assembler.free
    solved = np.max(np.abs(terms(stepped).residual[free]))
    assert solved < 1e-6 * np.max(np.abs(terms(trial).residual[free]))

    matrix = terms(trial).matrix.toarray()
    fd = np.zeros_like(matrix)
    eps = 1e-7
    for j in free:
        e = np.zeros(model.n_dof)
        e[j] = eps
        fd[:, j] = (
            terms(trial.incremented(e)).residual - terms(trial.incremented(-e)).residual
        ) / (2 * eps)
    rows = free[free < 6 * model.n_nodes]  # constraint rows carry a state-dependent scale
    block = np.ix_(rows, free)
    assert np.max(np.abs(matrix[block] - fd[block])) < 1e-5 * np.max(np.abs(fd[block]))


def test_initial_accelerations_satisfy_the_equations_of_motion():
    model = _cantilever(n_el=2)
    model.add_nodal_load(model.n_nodes - 1, force=(0.0, 0.0, 1.0))
    ini = initial_conditions(model)
    terms = model.dynamic_terms(ini.state, ini.motion)
    assert np.max(np.abs(terms.residual)) < 1e-10
    assert ini.motion.acceleration[-1, 2] > 0.0
    assert isinstance(ini.motion, Motion)


def test_spin_up_peak_lag_matches_simo_vu_quoc():
    """Peak tip lag -0.572 m near t = 6.75 s (Simo & Vu-Quoc 1988, ex. 5.1), coarse model."""
    keys = spin_up(t_end=9.0, dt=0.025, n_elements=4)
    t, d = keys["time"], keys["tip_transverse_deflection_m"]
    assert abs(d.min() / -0.572 - 1.0) < 0.02
    assert abs(t[np.argmin(d)] - 6.75) < 0.15


@pytest.mark.slow
def test_spin_up_whole_manoeuvre_stays_bounded_and_smooth():
    """After the spin-up the tip oscillates by millimetres only (Simo & Vu-Quoc 1988)."""
    keys = spin_up(t_end=30.0, dt=0.02, n_elements=10)
    t, d = keys["time"], keys["tip_transverse_deflection_m"]
    assert abs(d.min() / -0.572 - 1.0) < 0.02
    assert np.max(np.abs(d[t > 15.5])) < 0.01
    assert np.max(np.abs(np.diff(d))) < 0.02  # smooth: no jumps between steps


def test_rotating_blade_steady_stretch_and_tension():
    """Exact axial solution x + u = sin(kx)/(k cos kL), k = Omega sqrt(rho A/EA)."""
    from validation.dynamics import rotating_blade_steady

    keys = rotating_blade_steady(ramp_time=1.0, t_end=2.5)
    assert keys["relative_error"] < 5e-3
    # the geometrically exact answer, not the linear one (3.6 % away)
    exact, linear = keys["tip_stretch_exact_m"], keys["tip_stretch_linear_m"]
    assert abs(keys["tip_stretch_m"] - exact) < 0.2 * abs(exact - linear)


@pytest.mark.slow
def test_pendulum_energy_case():
    """Drift <= 0.5 % of m g L/2 with rho_inf = 1; with rho_inf = 0.5 the one-step increases
    of the physical energy stay below 1e-4 of it (generalized-alpha is not strictly
    energy-decaying)."""
    from validation.dynamics import pendulum_energy

    keys = pendulum_energy()
    assert keys["energy_drift_rel"][0] <= 5e-3
    assert keys["max_energy_increase_rel"][1] < 1e-4


def test_a_halved_step_lands_on_the_step_that_failed(monkeypatch):
    """A failed step is covered in shorter steps that end where it would have ended: every
    multiple of dt is an accepted time (a free wake advances on that grid; it refused the
    0.5 + 1 dt the step grew back to before)."""
    import mbrotor.solvers.integrate as integ

    model = _cantilever(n_el=2)
    model.add_nodal_load(model.n_nodes - 1, force=(0.0, 0.0, 1.0))
    dt, real, failed = 0.01, integ._try_step, []

    def failing(model, start, h, opts, cache):  # the full step from t = 2 dt fails twice
        if abs(start.time - 2 * dt) < 1e-12 and h > 0.75 * dt and len(failed) < 2:
            failed.append(start.extrapolate)
            return None, opts.max_iterations, [1.0], 0
        return real(model, start, h, opts, cache)

    monkeypatch.setattr(integ, "_try_step", failing)
    times = []
    integrate(model, 10 * dt, dt, on_step=lambda s: times.append(s.time))
    assert failed == [True, False]  # first with extrapolation, then with (D12), then halved
    t = np.array(times)
    assert np.any(np.abs(t - 2.5 * dt) < 1e-12)  # the halved step
    for k in range(1, 11):
        assert np.min(np.abs(t - k * dt)) < 1e-9 * dt, f"{k} dt not reached"
