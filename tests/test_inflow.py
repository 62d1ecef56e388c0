"""Inflow models (aero.inflow): momentum/Glauert, Pitt-Peters, Peters-HaQuang, Peters-He.

Sources per test; formulas, checks and traps as in docs/theory/inflow.md.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from aero.inflow import (
    Flight,
    InflowModel,
    PetersHaQuang,
    PetersHe,
    PittPeters,
    RotorLoading,
    UniformMomentum,
    glauert_inflow,
    mean_induced_inflow,
)
from aero.inflow.momentum import axial_induced_ratio
from aero.inflow.peters_he import h_coefficient, log_double_factorial, radial_shapes

C_T = 0.008
HOVER = Flight(omega=40.0, radius=5.0, rho=1.225)


def uniform_disk(flight, thrust_coefficient=C_T, n_radial=64, n_azimuth=32):
    """Uniform pressure jump with the given C_T."""
    p = thrust_coefficient * flight.rho * flight.tip_speed**2
    return RotorLoading.from_disk_pressure(
        lambda r, psi: np.full(np.broadcast_shapes(r.shape, psi.shape), p),
        flight,
        n_radial,
        n_azimuth,
    )


def test_double_factorials_and_shapes_match_closed_forms():
    """phi_1^0 = sqrt 3, phi_3^0 = sqrt 7 (1 - 2.5 r^2), phi_2^1 = sqrt 7.5 r, phi_3^2 =
    3.6228 r^2, phi_4^3 = 4.4371 r^3 (Peters & He 1995; docs/theory/inflow.md (I16))."""
    assert math.exp(log_double_factorial(7)) == pytest.approx(105.0)
    assert math.exp(log_double_factorial(8)) == pytest.approx(384.0)
    assert h_coefficient(1, 0) == pytest.approx(1.0) and h_coefficient(2, 1) == pytest.approx(2 / 3)
    r = np.linspace(0.0, 1.0, 11)
    assert np.allclose(radial_shapes(0, 3, r)[1], math.sqrt(3.0))
    assert np.allclose(radial_shapes(0, 3, r)[3], math.sqrt(7.0) * (1 - 2.5 * r**2))
    assert np.allclose(radial_shapes(1, 2, r)[2], math.sqrt(7.5) * r)
    assert np.allclose(radial_shapes(2, 3, r)[3], 3.6228 * r**2, rtol=1e-4)
    assert np.allclose(radial_shapes(3, 4, r)[4], 4.4371 * r**3, rtol=1e-4)


def test_shapes_match_the_double_factorial_polynomial():
    """The recurrence equals the defining polynomial of Peters & He (1995) for small n."""
    r = np.linspace(0.0, 1.0, 9)
    for m, n in [(0, 5), (1, 6), (2, 7), (4, 9), (5, 10)]:
        poly = sum(
            (-1) ** ((q - m) // 2)
            * math.exp(
                log_double_factorial(n + q)
                - log_double_factorial(q - m)
                - log_double_factorial(q + m)
                - log_double_factorial(n - q - 1)
            )
            * r**q
            for q in range(m, n, 2)
        )
        poly *= math.sqrt((2 * n + 1) * h_coefficient(n, m))
        assert np.allclose(radial_shapes(m, n, r)[n], poly, atol=1e-10)


def test_one_state_gives_nine_sixteenths():
    """Peters & He (1995): the single (0,1) state gives (9/16) C_T / V for any loading."""
    fast_climb = Flight(40.0, 5.0, 1.225, mu_z=1.0)
    q = fast_climb.rho * fast_climb.tip_speed**2
    for shape in (lambda r: 1.0 + 0 * r, lambda r: r, lambda r: r**3):
        loading = RotorLoading.from_disk_pressure(
            lambda r, psi, s=shape: q * s(r) + 0 * psi, fast_climb, 48, 8
        )
        c_t = loading.coefficients(fast_climb)[0]
        states = PetersHe((1,)).steady_states(loading, fast_climb)
        v_t = fast_climb.total_velocity(math.sqrt(3.0) * states[0])
        assert math.sqrt(3.0) * states[0] == pytest.approx(9.0 / 16.0 * c_t / v_t, rel=1e-10)


def test_uniform_loading_converges_to_momentum_with_m0_states():
    """Peters & He (1995): a uniform disk in axial flow converges to C_T / (2 V) as m = 0
    shapes are added (linear regime: lightly loaded rotor in fast climb, V_T = V)."""
    flight = Flight(40.0, 5.0, 1.225, mu_z=1.0)
    loading = uniform_disk(flight, thrust_coefficient=1e-6, n_radial=96, n_azimuth=8)
    momentum = 1e-6 / (2.0 * flight.total_velocity(0.0))
    r = np.array([0.3, 0.5, 0.7])
    errors = []
    for count in (1, 2, 4, 8, 16, 32):
        model = PetersHe((count,))
        states = model.steady_states(loading, flight)
        errors.append(np.max(np.abs(model.induced_velocity(states, r, 0.0, flight) / momentum - 1)))
    assert errors[0] == pytest.approx(0.125, abs=1e-6)  # one state: 9/8 of momentum
    assert errors[-1] < 0.012 and errors[-1] < errors[2] < errors[0]


def test_forcing_half_uniform_loading_is_not_twice_momentum():
    """The 1/2 on tau (Peters & He 1995): in hover a uniform disk gives lambda_h, not 2x."""
    model = PetersHe((16,))
    states = model.steady_states(uniform_disk(HOVER, n_azimuth=8), HOVER)
    ratio = model.induced_velocity(states, 0.5, 0.0, HOVER) / math.sqrt(C_T / 2.0)
    assert ratio == pytest.approx(1.0, abs=0.02)


def test_peters_he_with_over_100_states_does_not_overflow():
    """log-gamma double factorials and the Legendre recurrence: 120 shapes, 105 states."""
    assert math.isfinite(h_coefficient(239, 0)) and h_coefficient(239, 0) > 0.0
    # the quadrature must resolve the shapes (>= 160 points for n = 239) and the harmonics
    cases = [
        (PetersHe((120,)), uniform_disk(HOVER, n_radial=160, n_azimuth=4)),
        (PetersHe.triangular(13), uniform_disk(HOVER, n_radial=96, n_azimuth=64)),
    ]
    for model, loading in cases:
        assert model.n_states > 100
        states = model.steady_states(loading, HOVER)
        assert np.all(np.isfinite(states))
        ratio = model.induced_velocity(states, 0.5, 0.0, HOVER) / math.sqrt(C_T / 2.0)
        assert ratio == pytest.approx(1.0, abs=0.02)


def test_glauert_hover_and_high_speed_limit():
    """Glauert (1926): lambda_h = sqrt(C_T / 2); lambda_i -> C_T / (2 mu) at high mu."""
    assert glauert_inflow(C_T, 0.0) == pytest.approx(math.sqrt(C_T / 2.0), rel=1e-12)
    assert glauert_inflow(C_T, 0.4) == pytest.approx(C_T / 0.8, rel=1e-3)
    for mu, mu_z in [(0.05, 0.0), (0.1, -0.02), (0.2, 0.03), (0.0, 0.1)]:
        lam = glauert_inflow(C_T, mu, mu_z)
        assert lam == pytest.approx(C_T / (2.0 * math.hypot(mu, mu_z + lam)), rel=1e-12)
    assert glauert_inflow(-C_T, 0.1, 0.02) == pytest.approx(-glauert_inflow(C_T, 0.1, -0.02))


def test_descent_treatment_is_continuous():
    """Momentum branches (Johnson 1980, Sec. 4.1) joined by the vortex-ring fit: E = 1 at
    hover and at the windmill boundary x = -2, the windmill branch below, and the
    forward-flight blend continuous in mu and mu_z."""
    for x in (0.0, -2.0):
        assert axial_induced_ratio(x - 1e-9) == pytest.approx(
            axial_induced_ratio(x + 1e-9), abs=1e-4
        )
    assert axial_induced_ratio(-4.0) == pytest.approx(2.0 - math.sqrt(3.0))
    assert max(axial_induced_ratio(x) for x in np.linspace(-2, 0, 41)) < 2.2
    lambda_h = math.sqrt(C_T / 2.0)
    grid = np.linspace(-1.99, 1.0, 2991) * lambda_h  # steps of 1e-3 lambda_h
    for mu in (0.0, 0.5 * lambda_h, 0.62 * lambda_h, 0.8 * lambda_h, 1.0 * lambda_h):
        values = np.array([mean_induced_inflow(C_T, mu, z) for z in grid]) / lambda_h
        assert np.all(np.isfinite(values)) and np.max(np.abs(np.diff(values))) < 0.01
    for mu_z in (-1.8 * lambda_h, -0.25 * lambda_h, -0.1 * lambda_h):
        speeds = np.linspace(0.0, 1.2, 1201) * lambda_h
        values = np.array([mean_induced_inflow(C_T, mu, mu_z) for mu in speeds]) / lambda_h
        assert np.max(np.abs(np.diff(values))) < 0.01
    assert mean_induced_inflow(C_T, 2.0 * lambda_h, -lambda_h) == pytest.approx(
        glauert_inflow(C_T, 2.0 * lambda_h, -lambda_h)
    )


def test_pitt_peters_hover_time_constant():
    """Pitt & Peters (1981), Peters & HaQuang (1988): tau_0 = 2 / (3 pi lambda_0) in 1/Omega,
    from a small thrust step of the nonlinear lambda_0 equation."""
    model = PittPeters()
    start = model.steady_states(RotorLoading.from_coefficients(HOVER, C_T), HOVER)
    stepped = RotorLoading.from_coefficients(HOVER, C_T * (1 + 1e-4))
    final = model.steady_states(stepped, HOVER)
    tau = 2.0 / (3.0 * math.pi * final[0]) / HOVER.omega
    sol = solve_ivp(
        lambda t, s: model.state_derivative(s, stepped, HOVER),
        (0.0, 3.0 * tau),
        start,
        rtol=1e-11,
        atol=1e-15,
        dense_output=True,
    )
    t = np.linspace(0.2 * tau, 2.5 * tau, 40)
    gap = final[0] - sol.sol(t)[0]
    fitted = -1.0 / np.polyfit(t, np.log(gap), 1)[0]
    assert fitted == pytest.approx(tau, rel=2e-3)
    # the uniform momentum model relaxes with the same time constant
    lag = UniformMomentum().state_derivative(start[:1], stepped, HOVER)[0]
    assert lag * tau == pytest.approx(final[0] - start[0], rel=1e-3)


def test_longitudinal_gradient_sign_and_value():
    """More inflow at the rear (psi = 0 aft): Pitt-Peters k_x = (15 pi / 32) tan(chi / 2)
    exactly; Peters-He under a uniform disk within 4 % (the V_T / V ratio)."""
    flight = Flight(40.0, 5.0, 1.225, mu=0.15)
    loading = uniform_disk(flight)
    for model in (PittPeters(), PetersHaQuang(), PetersHe(), PetersHe.triangular(6)):
        states = model.steady_states(loading, flight)
        rear = model.induced_velocity(states, 0.8, 0.0, flight)
        front = model.induced_velocity(states, 0.8, math.pi, flight)
        assert rear > front > 0.0
        if isinstance(model, PetersHe):
            lambda_0 = math.sqrt(3.0) * states[0]
            lambda_c = math.sqrt(7.5) * states[model.cosine_index.index((1, 2))]
            tolerance = 0.04
        else:
            lambda_0, lambda_c, tolerance = states[0], states[2], 1e-9
        x_skew = math.tan(0.5 * flight.wake_skew_angle(lambda_0))
        assert lambda_c / lambda_0 == pytest.approx(15 * math.pi / 32 * x_skew, rel=tolerance)


def test_pitching_moment_alone_pins_the_l13_coupling():
    """A pure first-harmonic cos(psi) load (no thrust, no roll): lambda = L V^-1 {0, 0, -C_M}
    gives lambda_0 / lambda_c = L_13 / L_33 = -(15 pi X / 64) / (2 (1 - X^2)), the
    Peters-HaQuang 1988 gain matrix of docs/theory/inflow.md (I11) (L_13 = -L_31)."""
    flight = Flight(40.0, 5.0, 1.225, mu=0.1, mu_z=0.05)  # climb keeps chi below 90 deg
    r = np.linspace(0.05, 0.95, 10)
    psi = np.array([0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi])
    loading = RotorLoading(200.0 * np.outer(np.cos(psi), r), r, np.full(r.size, 0.1), psi)
    for model in (PittPeters(), PetersHaQuang()):
        forcing = model.forcing(loading, flight)
        assert abs(forcing[0]) < 1e-12 * abs(forcing[2]) and abs(forcing[1]) < 1e-12 * abs(
            forcing[2]
        )
        states = model.steady_states(loading, flight)
        x_skew = math.tan(0.5 * flight.wake_skew_angle(states[0]))
        expected = -(15.0 * math.pi * x_skew / 64.0) / (2.0 * (1.0 - x_skew**2))
        assert states[0] / states[2] == pytest.approx(expected, rel=1e-9)
        assert states[2] * forcing[2] > 0.0  # lambda_c follows the load's aft-minus-front sign


def test_peters_haquang_is_continuous_through_90_degrees():
    """The Peters-HaQuang/Chen X-form with the mirror rule X = tan(min(chi, pi - chi)/2):
    L, the right-hand side and the steady states are continuous at chi = 90 deg +- eps."""
    model = PetersHaQuang()
    mu, eps = 0.05, 1e-7
    loading = RotorLoading.from_coefficients(HOVER, C_T, 1e-4, -2e-4)
    lambda_m = 0.03
    below = Flight(40.0, 5.0, 1.225, mu=mu, mu_z=-lambda_m + eps)
    above = Flight(40.0, 5.0, 1.225, mu=mu, mu_z=-lambda_m - eps)
    assert below.wake_skew_angle(lambda_m) < math.pi / 2 < above.wake_skew_angle(lambda_m)
    gain_below, gain_above = (model.gain_matrix(f, lambda_m) for f in (below, above))
    assert np.max(np.abs(gain_below - gain_above)) < 1e-5
    states = np.array([lambda_m, 0.001, 0.002])
    rates = [model.state_derivative(states, loading, f) for f in (below, above)]
    assert np.max(np.abs(rates[0] - rates[1])) < 1e-5 * np.max(np.abs(rates[0]))
    # steady states across a descent sweep through chi = 90 deg: no jump
    sweep = np.linspace(-0.10, -0.06, 81)
    steady = np.array(
        [model.steady_states(loading, Flight(40.0, 5.0, 1.225, mu=mu, mu_z=z)) for z in sweep]
    )
    chi = [
        Flight(40.0, 5.0, 1.225, mu=mu, mu_z=z).wake_skew_angle(s[0])
        for z, s in zip(sweep, steady, strict=True)
    ]
    assert min(chi) < math.pi / 2 < max(chi)
    assert np.max(np.abs(np.diff(steady, axis=0))) < 0.05 * np.max(np.abs(steady))
    # vertical descent: L back to its axial form
    vertical = Flight(40.0, 5.0, 1.225, mu=0.0, mu_z=-0.2)
    assert np.allclose(model.gain_matrix(vertical, 0.03), np.diag([0.5, 2.0, 2.0]))


def test_loading_coefficients_follow_the_hub_signs():
    """docs/conventions.md hub loads: lift behind the hub pitches nose down (C_M < 0), lift on the
    advancing side (psi = 90 deg) rolls it up (C_L < 0); from_coefficients round-trips."""
    r = np.linspace(0.05, 0.95, 10)
    aft = RotorLoading.from_blades(np.ones((1, 10)), r, [0.0])
    advancing = RotorLoading.from_blades(np.ones((1, 10)), r, [math.pi / 2])
    assert aft.coefficients(HOVER)[2] < 0.0 and abs(aft.coefficients(HOVER)[1]) < 1e-18
    assert advancing.coefficients(HOVER)[1] < 0.0
    assert aft.thrust(HOVER) == pytest.approx(HOVER.radius)  # midpoint cells cover [0, 1]
    tunnel = Flight.from_free_stream(40.0, 5.0, 1.225, (30.0, 0.0, 2.0))  # shaft tilted aft
    assert tunnel.mu == pytest.approx(0.15) and tunnel.mu_z == pytest.approx(-0.01)
    target = (C_T, 3e-4, -2e-4)
    assert np.allclose(RotorLoading.from_coefficients(HOVER, *target).coefficients(HOVER), target)


@pytest.mark.parametrize("model", [UniformMomentum(), PittPeters(), PetersHaQuang(), PetersHe()])
def test_steady_states_are_equilibria(model):
    """state_derivative vanishes at steady_states (forward flight with hub moments)."""
    assert isinstance(model, InflowModel)
    flight = Flight(40.0, 5.0, 1.225, mu=0.1, mu_z=0.01)
    loading = RotorLoading.from_coefficients(flight, C_T, 2e-4, -1e-4)
    states = model.steady_states(loading, flight)
    assert states.shape == (model.n_states,)
    rate = model.state_derivative(states, loading, flight)
    assert np.max(np.abs(rate)) < 1e-9 * flight.omega * np.max(np.abs(states))


def test_peters_he_integrates_from_rest_to_steady():
    """The dynamic equations are stable and settle on steady_states (forward flight)."""
    model = PetersHe()
    flight = Flight(40.0, 5.0, 1.225, mu=0.12)
    loading = uniform_disk(flight, n_radial=32, n_azimuth=16)
    steady = model.steady_states(loading, flight)
    start = model.initial_states()
    start[0] = 0.01
    sol = solve_ivp(
        lambda t, s: model.state_derivative(s, loading, flight),
        (0.0, 3.0),
        start,
        method="BDF",
        rtol=1e-9,
        atol=1e-12,
    )
    assert sol.success
    assert np.allclose(sol.y[:, -1], steady, atol=1e-6)
    shape = model.induced_velocity(steady, np.ones((2, 3)) * 0.5, np.zeros(3), flight).shape
    assert shape == (2, 3)


def test_validation_cases_meet_their_criteria():
    """validation.inflow: peters-he-hover within 5 % at r_bar = 0.5, 0.75; skewed-inflow
    k_x against (15 pi / 32) tan(chi / 2); hover-momentum within 0.5 % of the closed form."""
    from validation.inflow import hover_momentum, peters_he_hover, skewed_inflow

    keys, _ = peters_he_hover()
    for r in (0.5, 0.75):
        assert abs(keys["relative_error"][np.argmin(np.abs(keys["r"] - r))]) < 0.05
    keys, _ = skewed_inflow()
    assert keys["kx"][0] == pytest.approx(keys["kx_closed_form"][0], rel=1e-9)
    assert keys["kx"][1] == pytest.approx(keys["kx_closed_form"][1], rel=0.05)
    keys, _ = hover_momentum(n_stations=16)
    assert abs(keys["ct"] / keys["ct_closed_form"] - 1.0) < 0.005
    assert keys["lambda"] == pytest.approx(math.sqrt(keys["ct"] / 2.0), rel=1e-10)


def test_glauert_gradient_is_tan_half_skew_with_more_inflow_aft():
    """Glauert (1926), Johnson (1980) Sec. 4.2.1: lambda_i = lambda_0 (1 + tan(chi/2) r cos psi);
    in hover chi = 0 and the inflow is uniform."""
    import math

    from aero.inflow import Flight, Glauert

    model = Glauert()
    forward = Flight(omega=20.0, radius=5.0, rho=1.2, mu=0.2, mu_z=0.0)
    lam0 = 0.03
    chi = math.atan2(0.2, lam0)
    r, psi = np.array([1.0, 1.0, 0.5]), np.array([0.0, math.pi, math.pi / 2])
    got = model.induced_velocity([lam0], r, psi, forward)
    kappa = math.tan(chi / 2.0)
    assert got == pytest.approx([lam0 * (1 + kappa), lam0 * (1 - kappa), lam0])
    hover = Flight(omega=20.0, radius=5.0, rho=1.2)
    assert model.induced_velocity([lam0], r, psi, hover) == pytest.approx([lam0] * 3)


@pytest.mark.parametrize("x_skew", [0.0, 0.3, 1.0])
def test_the_closed_form_gain_solve_is_the_matrix_solve(x_skew):
    """Pitt-Peters' L(X)^-1 lambda in closed form against the 3 x 3 solve of (I11)."""
    from aero.inflow.pitt_peters import gain_matrix, solve_gain

    lam = np.array([0.05, -0.01, 0.02])
    expected = np.linalg.solve(gain_matrix(x_skew), lam)
    assert solve_gain(x_skew, lam) == pytest.approx(expected, rel=1e-13, abs=1e-16)
