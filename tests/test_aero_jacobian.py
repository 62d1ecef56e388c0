"""The analytic section-load Jacobian (aero.sections.section_loads_and_jacobian, the C-81
table's slopes, StripAeroGroup with jacobian="analytic") against finite differences of the
same loads, BeamDyn style: the exact derivative must equal central differences of the
residual it linearizes (docs/theory/section_jacobian.md)."""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from rotors import small_rotor
from scipy.spatial.transform import Rotation

from aero.airfoil import LinearAirfoil
from aero.airfoil_model import shipped_table_path
from aero.c81 import C81Table, read_c81
from aero.inflow import PetersHe
from aero.sections import AirData, section_loads, section_loads_and_jacobian
from mbrotor.aeroelastic.controls import Controls
from mbrotor.aeroelastic.stations import StationKinematics
from mbrotor.aeroelastic.strip import kinematic_jacobian
from mbrotor.model.system import State
from mbrotor.solvers.linearize import RotatingFrame, rotating_motion

AIR = AirData(1.2, 340.0)
SPEED = 109.0  # rad/s


@functools.lru_cache(maxsize=1)
def naca23012() -> C81Table:
    return read_c81(shipped_table_path("naca23012"))


def random_sections(n: int, seed: int):
    """Rotor-like stations: random frames, ~100 m/s in-plane flow at every angle of attack
    (reverse flow included), pitch rates, a linear air field u(x) = u0 + G x."""
    rng = np.random.default_rng(seed)
    frame = Rotation.random(n, random_state=rng).as_matrix()
    position = rng.uniform(-2.0, 2.0, (n, 3))
    u0 = rng.normal(0.0, 5.0, 3)
    gradient = rng.normal(0.0, 3.0, (3, 3))
    speed = rng.uniform(20.0, 200.0, n)
    alpha = rng.uniform(-math.pi, math.pi, n)
    spanwise = rng.normal(0.0, 15.0, n)
    air = u0 + position @ gradient.T
    # section velocity giving the chosen in-plane flow (the pitch-rate downwash adds to it)
    w = (
        spanwise[:, None] * frame[:, :, 0]
        - speed[:, None] * np.cos(alpha)[:, None] * frame[:, :, 1]
        + speed[:, None] * np.sin(alpha)[:, None] * frame[:, :, 2]
    )
    omega = rng.normal(0.0, 20.0, (n, 3))
    kin = StationKinematics(position, frame, air - w, omega)
    chord = rng.uniform(0.1, 0.5, n)
    offset = rng.uniform(-0.05, 0.05, n)
    return kin, u0, gradient, chord, offset


def per_span(sl):
    return np.concatenate([sl.force, sl.moment_vector], axis=1)


@pytest.mark.parametrize(
    "airfoil, options",
    [
        ("c81", {}),
        ("c81", {"yawed_drag": True}),
        ("c81", {"noncirculatory_pitch_rate": True}),
        ("linear", {"yawed_drag": True, "noncirculatory_pitch_rate": True}),
    ],
)
def test_section_jacobian_equals_central_differences(airfoil, options):
    """d[force; moment]/d(x, theta, v, omega) of section_loads_and_jacobian against central
    differences (kinematic_jacobian, central=True) of section_loads in the same linear air
    field, to 1e-7 of each column group's largest entry. The C-81 table brings its exact
    bilinear slopes; the Prandtl-Glauert thin airfoil has none (central differences of its
    coefficients inside the analytic chain)."""
    foil = naca23012() if airfoil == "c81" else LinearAirfoil(cd0=0.01, prandtl_glauert=True)
    kin, u0, gradient, chord, offset = random_sections(40, seed=7)
    n = chord.size

    def loads(k, copies=1):
        return section_loads(
            k.frame,
            k.velocity,
            k.angular_velocity,
            u0 + k.position @ gradient.T,
            np.tile(chord, copies),
            np.tile(offset, copies),
            foil,
            AIR,
            **options,
        )

    base = loads(kin)
    exact_loads, exact = section_loads_and_jacobian(
        kin.frame,
        kin.velocity,
        kin.angular_velocity,
        u0 + kin.position @ gradient.T,
        np.broadcast_to(gradient, (n, 3, 3)),
        chord,
        offset,
        foil,
        AIR,
        **options,
    )
    for name in ("alpha", "mach", "cl", "cd", "cm", "normal_force", "force", "moment_vector"):
        np.testing.assert_allclose(
            getattr(exact_loads, name),
            getattr(base, name),
            rtol=1e-13,
            atol=1e-12 * np.abs(getattr(base, name)).max(),
        )
    differenced = kinematic_jacobian(loads, kin, per_span(base), central=True)
    assert np.all(np.abs(np.cos(base.alpha)) > 0.0)
    assert np.any(np.abs(base.alpha) > math.pi / 2)  # reverse flow is in the sample
    for group in range(4):
        block = slice(3 * group, 3 * group + 3)
        scale = np.abs(differenced[:, :, block]).max()
        assert scale > 0.0
        error = np.abs(exact[:, :, block] - differenced[:, :, block]).max()
        assert error <= 1e-7 * scale, (group, error / scale)


def test_c81_slopes_are_the_exact_bilinear_derivatives():
    """coefficients_and_slopes: the values of coefficients() bit for bit; inside a cell the
    slopes equal central differences (the interpolant is linear in each variable there);
    across the wrap gap of a table that does not close the circle the alpha slope is
    (v_first - v_last) / gap; the Mach slope is zero where Mach is clamped, and on a grid
    line both slopes are the right-hand ones (what a forward difference sees)."""
    table = naca23012()
    rng = np.random.default_rng(3)
    alpha = rng.uniform(-math.pi, math.pi, 200)
    mach = rng.uniform(0.0, 0.9, 200)
    values, d_alpha, d_mach = table.coefficients_and_slopes(alpha, mach)
    for v, c in zip(values, table.coefficients(alpha, mach), strict=True):
        np.testing.assert_array_equal(v, c)
    h = 1e-7
    up, down = table.coefficients(alpha + h, mach), table.coefficients(alpha - h, mach)
    for k in range(3):
        fd = (up[k] - down[k]) / (2 * h)
        np.testing.assert_allclose(d_alpha[k], fd, rtol=1e-6, atol=1e-6 * np.abs(fd).max())
    up, down = table.coefficients(alpha, mach + h), table.coefficients(alpha, mach - h)
    inside = (mach > table.mach_cl[0]) & (mach < table.mach_cl[-1])
    for k in range(3):
        fd = (up[k] - down[k]) / (2 * h)
        np.testing.assert_allclose(
            d_mach[k][inside], fd[inside], rtol=1e-6, atol=1e-6 * np.abs(fd).max()
        )
    # a table from -170 to 170 deg, two Mach numbers, cl = alpha_deg + 100 M
    alpha_deg = np.array([-170.0, 0.0, 170.0])
    grid = np.array([0.2, 0.6])
    cl = alpha_deg[:, None] + 100.0 * grid[None, :]
    gap = C81Table("gap", grid, alpha_deg, cl, grid, alpha_deg, cl, grid, alpha_deg, cl)
    _, da, dm = gap.coefficients_and_slopes(
        np.radians([175.0, -175.0, 10.0, 0.0]), np.array([0.4, 0.1, 0.9, 0.2])
    )
    across = (cl[0, 0] - cl[-1, 0]) / math.radians(20.0)
    np.testing.assert_allclose(da[0][:2], [across * 1.0, across], rtol=1e-12)
    np.testing.assert_allclose(da[0][2:], 1.0 / math.radians(1.0), rtol=1e-12)
    np.testing.assert_allclose(dm[0], [100.0, 0.0, 0.0, 100.0], rtol=1e-12)  # clamped: 0


@functools.lru_cache(maxsize=1)
def forward_flight_rotor():
    """A 2-blade hingeless rotor in forward flight (30 m/s, shaft 4 deg aft) with the
    NACA 23012 table and Peters-He inflow, its inflow states set non-uniform (the air
    velocity then varies along and across the disk)."""
    section = {
        "EA": 1e8, "GA2": 3e7, "GA3": 3e7, "GJ": 2e3, "EI2": 2e3, "EI3": 3e4,
        "m": 0.7, "i22": 2e-5, "i33": 6e-4,
    }  # fmt: skip
    built = small_rotor(
        2, 4, section, 5e4, SPEED, PetersHe((2, 1, 1)),
        controls=Controls(math.radians(6.0), math.radians(1.5), math.radians(-2.0)),
        twist_deg=-8.0, stations=12, airfoil=naca23012(), air=AIR, wind_speed=30.0,
        shaft_tilt=math.radians(4.0),
    )  # fmt: skip
    rng = np.random.default_rng(5)
    built.inflow.states = rng.uniform(0.01, 0.04, built.inflow.model.n_states)
    return built


def test_strip_group_analytic_tangent_equals_central_differences():
    """StripAeroGroup.beam_terms of a deflected, spinning rotor in forward flight (Peters-He
    air velocity, C-81 table): with jacobian="analytic" the loads equal those of the
    finite-difference switch and the element matrices df/dq, df/dv equal the central-
    difference ones to 1e-6 of their largest entry (the air velocity's gradient is a
    forward difference inside the analytic path)."""
    built = forward_flight_rotor()
    model, group = built.model, built.aero
    rng = np.random.default_rng(11)
    state = model.prescribed(0.0, model.reference_state())
    u = state.u + 2e-3 * rng.standard_normal(state.u.shape)
    c = state.c + 2e-3 * rng.standard_normal(state.c.shape)
    state = State(u, c, state.multipliers, state.joint_angles)
    motion = rotating_motion(
        model, state, RotatingFrame(np.array([0.0, 0.0, 1.0]), SPEED, np.zeros(3))
    )
    terms = {}
    for kind in ("analytic", "central", "forward"):
        for blade in group.blades:
            blade.jacobian = kind
        terms[kind] = group.beam_terms(model, state, motion, 0.0, True)
    for blade in group.blades:
        blade.jacobian = "analytic"
    for exact, central, forward in zip(
        terms["analytic"], terms["central"], terms["forward"], strict=True
    ):
        np.testing.assert_array_equal(exact[0], central[0])  # the loads are one evaluation
        for k in (1, 2):
            scale = np.abs(central[k]).max()
            assert scale > 0.0
            assert np.abs(exact[k] - central[k]).max() <= 1e-6 * scale
            assert np.abs(forward[k] - central[k]).max() <= 1e-5 * scale  # the old path
    residual = group.beam_terms(model, state, motion, 0.0, False)
    for r, exact in zip(residual, terms["analytic"], strict=True):
        np.testing.assert_array_equal(r[0], exact[0])
        assert r[1] is None and r[2] is None


def test_jacobian_switch_is_checked_and_central_differences_still_select_it():
    built = forward_flight_rotor()
    blade = built.aero.blades[0]
    assert blade.jacobian == "analytic" and not blade.central
    blade.central = True
    assert blade.jacobian == "central"
    blade.central = False
    assert blade.jacobian == "analytic"
    cls = type(blade)
    with pytest.raises(ValueError, match="jacobian must be one of"):
        cls(
            blade.beam,
            blade.stations,
            blade.geometry,
            blade.air,
            blade.air_velocity,
            jacobian="backward",
        )
