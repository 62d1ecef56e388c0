"""The rotor's free-vortex wake (wake.rotor_wake): lattice bookkeeping, start, marching,
the self-influence of the near wake, miss distances."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wake.biot_savart import _pair_velocities, induced_velocity, segment_influence
from wake.rotor_wake import (
    RotorWakeSettings,
    advance,
    helical_start,
    induced,
    line_strengths,
    miss_distance,
    near_wake_lines,
    predicted,
    release_points,
    segments,
    self_influence,
    tip_strength,
)

OMEGA, NB, S = 100.0, 2, 6


def settings(**kw):
    """Tip vortex alone unless asked (the row of blade b's tip vortex is then b)."""
    base = dict(
        n_blades=NB, omega=OMEGA, dzeta=math.radians(10.0), revolutions=1.0, inboard_lines=()
    )
    base.update(kw)
    return RotorWakeSettings(**base)


def lines_at(time, radius=1.0, cutout=0.3, lift=0.0):
    """Straight lifting lines of NB blades at psi = Omega t + 2 pi k / NB, S stations."""
    r = np.linspace(cutout, radius, S + 1)
    out = []
    for k in range(NB):
        psi = OMEGA * time + 2 * math.pi * k / NB
        out.append(np.stack([r * math.cos(psi), r * math.sin(psi), np.full_like(r, lift)], -1))
    return np.array(out)


def loaded(gamma0=2.0):
    """An elliptic-like bound circulation per blade (NB, S)."""
    x = (np.arange(S) + 0.5) / S
    return np.tile(gamma0 * np.sqrt(x * (1.2 - x)), (NB, 1))


def test_vortex_lines_do_not_end_inside_the_near_wake():
    """Helmholtz: at every lattice node of ages 1..K-1 the segment strengths balance (N1-N3)."""
    s = settings()
    state = helical_start(s, lines_at(0.0), loaded(), np.array([5.0, 0.0, -1.0]), 0.0)
    # a varying history, so that shed vorticity is there too
    rng = np.random.default_rng(1)
    state = type(state)(state.tip, state.edges, state.gamma + rng.normal(0, 0.3, state.gamma.shape))
    x1, x2, g, _ = segments(state, s)
    lines = near_wake_lines(state)
    k = s.near_steps
    for b in range(NB):
        for age in range(1, k):
            for e in range(S + 1):
                node = lines[b, age, e]
                out = np.sum(g[np.all(np.isclose(x1, node), axis=1)])
                into = np.sum(g[np.all(np.isclose(x2, node), axis=1)])
                assert into == pytest.approx(out, abs=1e-12)


def test_the_helical_start_turns_the_tip_back_and_convects_it():
    s = settings()
    w = np.array([3.0, 0.0, -2.0])
    state = helical_start(s, lines_at(0.0), loaded(), w, 0.0)
    zeta = s.free_wake().wake_age()
    expected = np.stack([np.cos(-zeta), np.sin(-zeta), np.zeros_like(zeta)], -1)
    expected += w * (zeta / OMEGA)[:, None]
    assert state.tip.markers[0] == pytest.approx(expected, abs=1e-12)
    assert state.tip.circulation[0] == pytest.approx(np.max(loaded()[0]))
    # the near-wake history: the lifting line as it was one step ago
    back = lines_at(-s.dt)[0] + w * s.dt
    assert state.edges[0, 1] == pytest.approx(back, abs=1e-12)


def test_without_circulation_the_wake_moves_with_the_free_stream():
    """With Gamma = 0 the markers see the free stream alone: behind a tip at rest they lie on
    the straight line tip + V zeta / Omega, which (F6) and (F7) carry exactly (linear)."""
    s = settings()
    free = np.array([4.0, 1.0, -0.5])
    still = lines_at(0.0)
    state = helical_start(s, still, np.zeros((NB, S)), free, 0.0)
    zeta = s.free_wake().wake_age()
    straight = still[:, -1][:, None] + free * (zeta / OMEGA)[None, :, None]
    tip = type(state.tip)(straight, state.tip.circulation, state.tip.filament_length0, 0.0)
    state = type(state)(tip, state.edges, state.gamma)
    for _ in range(4):
        state = advance(state, s, still, np.zeros((NB, S)), free)
    assert state.tip.markers == pytest.approx(straight, abs=1e-12)


def test_the_tip_strength_is_the_signed_peak():
    gamma = np.array([[1.0, 3.0, 2.0], [1.0, -4.0, 2.0]])
    assert tip_strength(gamma) == pytest.approx([3.0, -4.0])


def test_a_horseshoe_gives_the_lifting_line_downwash():
    """One blade at rest in a uniform stream along -y: uniform Gamma makes a horseshoe whose
    trailers run aft; at mid-span of the bound vortex the downwash is
    2 Gamma / (4 pi h) (1 + cos) per trailer (Katz & Plotkin, eq. 2.72), here with the
    near-wake trailers as long as the lattice."""
    s = RotorWakeSettings(
        n_blades=1,
        omega=OMEGA,
        dzeta=math.radians(10.0),
        revolutions=1.0,
        near_wake=math.radians(60.0),
        near_core_radius=1e-6,
        inboard_lines=(),
    )
    r = np.linspace(0.0, 1.0, S + 1)
    edges = np.stack([r, np.zeros_like(r), np.zeros_like(r)], -1)[None]
    gamma = np.full((1, S), 2.0)
    u = 7.0
    state = helical_start(s, edges, gamma, np.array([0.0, -u * OMEGA / OMEGA, 0.0]), 0.0)
    # undo the turning: a straight wake along -y (the start turns it about z)
    k = s.near_steps
    aft = np.arange(k + 1) * s.dt * u
    straight = edges[:, None] - aft[None, :, None, None] * np.array([0.0, 1.0, 0.0])
    tip = state.tip.markers.copy()
    tip[0, : k + 1] = straight[0, :, -1]
    free = type(state.tip)(tip, state.tip.circulation, state.tip.filament_length0, 0.0)
    state = type(state)(free, straight, state.gamma)
    far = s.free_wake().n_ages
    state.tip.circulation[...] = 0.0  # the far wake off
    assert far > k
    p = np.array([[0.5, 0.0, 0.0]])
    w = induced(state, s, p)[0]
    length = aft[-1]
    h = 0.5
    cos = length / math.hypot(length, h)
    expected = -2.0 * 2.0 / (4 * math.pi * h) * cos  # two trailers, downward (-z)
    assert w[2] == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("shed", [True, False])
def test_self_influence_is_the_velocity_of_the_youngest_rings(shed):
    """A[:, j] of self_influence = d(normal velocity)/d(Gamma_j of ages 0 and 1) of the
    predicted wake, by differences (the wake is linear in Gamma); without the shed lines
    (sections that carry the shed wake themselves) alike."""
    s = settings(shed=shed)
    state = helical_start(s, lines_at(0.0), loaded(), np.array([5.0, 0.0, -1.0]), 0.0)
    edges = lines_at(s.dt)
    ahead = predicted(state, s, edges)
    points = 0.5 * (edges[:, 1:] + edges[:, :-1]) + np.array([0.0, 0.0, 0.01])
    normals = np.tile(np.array([0.0, 0.0, 1.0]), (NB, S, 1))
    a = self_influence(ahead, s, points.reshape(-1, 3), normals.reshape(-1, 3))
    base = induced(ahead, s, points.reshape(-1, 3))[:, 2].reshape(NB, S)
    for b in range(NB):
        for j in (0, 3, S - 1):
            g = ahead.gamma.copy()
            g[b, :2, j] += 1.0
            bumped = type(ahead)(ahead.tip, ahead.edges, g)
            change = induced(bumped, s, points.reshape(-1, 3))[:, 2].reshape(NB, S) - base
            assert a[b, :, j] == pytest.approx(change[b], abs=1e-9)


def test_without_shed_lines_the_lattice_keeps_the_bound_and_trailed_lines():
    """shed = False drops the spanwise lines of ages 1..K-1 (N2): the bound line (N1), the
    trailed lines (N3) and the far wake are those of the full lattice."""
    full, trailed_only = settings(), settings(shed=False)
    state = helical_start(full, lines_at(0.0), loaded(), np.array([5.0, 0.0, -1.0]), 0.0)
    rng = np.random.default_rng(2)
    state = type(state)(state.tip, state.edges, state.gamma + rng.normal(0, 0.3, state.gamma.shape))
    a, b = segments(state, full), segments(state, trailed_only)
    k = full.near_steps
    dropped = NB * (k - 1) * S
    assert a[0].shape[0] - b[0].shape[0] == dropped
    bound = NB * S  # the bound lines come first, then the shed ones, in blade-age order
    x1_bound = a[0][: NB * k * S].reshape(NB, k, S, 3)[:, 0].reshape(-1, 3)
    np.testing.assert_array_equal(b[0][:bound], x1_bound)
    np.testing.assert_array_equal(b[0][bound:], a[0][NB * k * S :])
    np.testing.assert_array_equal(b[2][bound:], a[2][NB * k * S :])


def test_segment_influence_sums_to_the_induced_velocity():
    rng = np.random.default_rng(3)
    x1, x2 = rng.normal(size=(20, 3)), rng.normal(size=(20, 3))
    gamma, core = rng.uniform(0.5, 2, 20), 0.05
    targets = rng.normal(size=(7, 3))
    u = segment_influence(targets, x1, x2, core)
    direct = induced_velocity(targets, x1, x2, gamma, core)
    assert np.einsum("mnk,n->mk", u, gamma) == pytest.approx(direct, abs=1e-12)


@pytest.mark.parametrize(
    "core, n_vatistas, radius", [("vatistas", 2.0, 0.05), ("vatistas", 1.5, 0.2),
                                 ("lamb-oseen", 2.0, 0.1), ("vatistas", 2.0, 0.0)]
)  # fmt: skip
def test_segment_influence_is_the_numpy_reference_pair_by_pair(core, n_vatistas, radius):
    """The compiled pairs against eq. (BS) of the numpy path, every core model, a singular
    line, a target on a segment's line and a zero-length segment."""
    rng = np.random.default_rng(5)
    x1, x2 = rng.normal(size=(15, 3)), rng.normal(size=(15, 3))
    x2[3] = x1[3]  # zero length
    targets = np.vstack([rng.normal(size=(6, 3)), 0.3 * x1[0] + 0.7 * x2[0]])  # on a line
    u = segment_influence(targets, x1, x2, radius, core=core, n_vatistas=n_vatistas)
    strength = np.full(15, 1.0 / (4.0 * np.pi))
    ref = _pair_velocities(targets, x1, x2, strength, np.full(15, radius), core, n_vatistas)
    assert u == pytest.approx(ref, rel=1e-12, abs=1e-14)
    assert np.all(u[:, 3] == 0.0) and np.all(u[-1, 0] == 0.0)


def test_miss_distance_of_a_vortex_below_the_blade():
    s = settings()
    state = helical_start(s, lines_at(0.0), loaded(), np.array([0.0, 0.0, -50.0]), 0.0)
    # its own vortex descends away; the far wake of blade 1 lies 0.2 below blade 0's line
    markers = state.tip.markers.copy()
    y = np.linspace(-1, 1, markers.shape[1])
    markers[1] = np.stack([np.full_like(y, 0.6), y, np.full_like(y, -0.2)], -1)
    tip = type(state.tip)(markers, state.tip.circulation, state.tip.filament_length0, 0.0)
    state = type(state)(tip, state.edges, state.gamma)
    d, owner = miss_distance(state, s, 0, lines_at(0.0)[0])
    assert owner == 1 and d == pytest.approx(0.2, abs=1e-9)


def test_settings_are_checked():
    with pytest.raises(ValueError, match="tip_core_radius"):
        settings(tip_core_radius=0.0)
    with pytest.raises(ValueError, match="shorter than the wake"):
        settings(near_wake=math.radians(400.0))


def test_the_rotor_lifting_line_gives_the_elliptic_lift_slope():
    """The rotor's lattice and lifting line on a fixed elliptic wing, AR 6, 40 equal strips:
    cl_alpha within 2 % of 2 pi / (1 + 2 / AR) (Prandtl; issue 7's elliptic-wing criterion);
    measured +0.7 %, first order in the strip width."""
    from validation.lifting_surface import lifting_line_slope, rotor_lattice_slope

    coarse, fine = rotor_lattice_slope(6.0, 20), rotor_lattice_slope(6.0, 40)
    exact = float(lifting_line_slope(6.0))
    assert fine == pytest.approx(exact, rel=0.02)
    assert abs(fine - exact) < 0.6 * abs(coarse - exact)  # converging


def test_the_far_wake_lines_release_no_net_circulation():
    """Eq. (L1): with a root line the line strengths telescope to zero, the tip vortex takes
    the peak outboard of the last inboard line, and the inboard lines leave their edges."""
    s = settings(inboard_lines=(0.0, 0.5))
    gamma = np.array([[1.0, 2.0, 3.0, 5.0, 4.0, 2.0], [-1.0, 0.5, 2.0, 1.0, -3.0, -2.0]])
    strength = line_strengths(gamma, s).reshape(NB, 3)
    assert strength.sum(axis=1) == pytest.approx([0.0, 0.0])
    # lines leave edges 0 and 3: -Gamma_2, Gamma_2 - Gamma_p, Gamma_p
    assert strength[0] == pytest.approx([-3.0, 3.0 - 5.0, 5.0])
    assert strength[1] == pytest.approx([-2.0, 2.0 + 3.0, -3.0])  # a negative peak
    edges = lines_at(0.0)
    start = release_points(edges, s).reshape(NB, 3, 3)
    assert start[:, 0] == pytest.approx(edges[:, 0])
    assert start[:, 1] == pytest.approx(edges[:, 3])
    assert start[:, 2] == pytest.approx(edges[:, -1])
    assert line_strengths(gamma, settings(inboard_lines=())) == pytest.approx(tip_strength(gamma))


def test_inboard_lines_march_with_the_tip_vortex():
    """With two inboard lines each blade has three far-wake rows (tip last), each leaving
    its edge; the rows' circulations at release sum to zero per blade."""
    s = settings(inboard_lines=(0.0, 0.5))
    state = helical_start(s, lines_at(0.0), loaded(), np.array([5.0, 0.0, -1.0]), 0.0)
    for step in range(1, 3):
        state = advance(state, s, lines_at(step * s.dt), loaded(), np.array([5.0, 0.0, -1.0]))
    markers = state.tip.markers
    assert markers.shape == (NB * 3, s.free_wake().n_ages + 1, 3)
    assert np.all(np.isfinite(markers))
    assert markers[2::3, 0] == pytest.approx(lines_at(2 * s.dt)[:, -1])
    assert state.tip.circulation[:, 0].reshape(NB, 3).sum(axis=1) == pytest.approx([0, 0])
    d, owner = miss_distance(state, s, 0, lines_at(2 * s.dt)[0])
    assert np.isfinite(d) and owner in (0, 1)
