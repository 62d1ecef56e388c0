"""Biot-Savart segment sums (wake.biot_savart) against closed forms and each other.

Closed forms: the infinite line vortex Gamma / (2 pi d) and the finite segment
Gamma / (4 pi h) (cos a1 - cos a2) (Leishman, *Principles of Helicopter Aerodynamics*,
2nd ed., 2006, ch. 10; Katz & Plotkin, *Low-Speed Aerodynamics*, 2nd ed., 2001, the
straight vortex segment); the regular N-gon ring at its centre N Gamma tan(pi/N) / (2 pi R)
(each side at the inradius subtends +-pi/N; derived in validation/wake.py); core profiles
of Vatistas et al. (1991) and Lamb-Oseen at h = r_c.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from wake.biot_savart import _build_tree, _far_field, _pack, induced_velocity, thread_count

GAMMA = 2.5


def _line(length=1e8):
    """A long segment along +x centred at the origin."""
    return np.array([[-length, 0.0, 0.0]]), np.array([[length, 0.0, 0.0]])


def _random_segments(rng, n, *, spread=1.0, length=0.3):
    x1 = spread * rng.normal(size=(n, 3))
    return x1, x1 + length * rng.normal(size=(n, 3)), rng.normal(size=n)


def _helical_wake(n_per_filament, *, seed=0):
    """4 blades x 3 trailed filaments (r = 0.4, 0.7, 1.0 R; Gamma -0.3, -0.2, 1) over 4 turns,
    contracting (Landgrebe-like 0.78 + 0.22 exp(-zeta / 2)) and perturbed by 1 % R noise."""
    rng = np.random.default_rng(seed)
    zeta = np.linspace(0.0, 8.0 * math.pi, n_per_filament + 1)
    x1, x2, gamma = [], [], []
    for blade in range(4):
        for r, g in ((0.4, -0.3), (0.7, -0.2), (1.0, 1.0)):
            psi = 0.5 * math.pi * blade - zeta
            rr = r * (0.78 + 0.22 * np.exp(-zeta / 2.0))
            pts = np.column_stack([rr * np.cos(psi), rr * np.sin(psi), -0.05 * zeta])
            pts += 0.01 * rng.normal(size=pts.shape)
            x1.append(pts[:-1])
            x2.append(pts[1:])
            gamma.append(np.full(n_per_filament, g))
    return np.concatenate(x1), np.concatenate(x2), np.concatenate(gamma)


def _rms_error(u, reference):
    return math.sqrt(
        np.mean(np.sum((u - reference) ** 2, axis=1)) / np.mean(np.sum(reference**2, axis=1))
    )


@pytest.mark.parametrize("method", ["direct", "numpy", "tree"])
def test_long_segment_is_the_infinite_line(method):
    """u = Gamma / (2 pi d) along +z at +y of a filament along +x (right-hand rule)."""
    d = np.array([1e-3, 0.1, 1.0, 30.0])
    targets = np.column_stack([np.zeros(4), d, np.zeros(4)])
    u = induced_velocity(targets, *_line(), GAMMA, 0.0, method=method)
    np.testing.assert_allclose(u[:, 2], GAMMA / (2 * math.pi * d), rtol=1e-12)
    np.testing.assert_array_equal(u[:, :2], 0.0)


def test_finite_segment_closed_form():
    """Gamma / (4 pi h) (cos a1 - cos a2) along r1 x r2, at random points about a segment."""
    rng = np.random.default_rng(3)
    a, b = np.array([0.2, -0.1, 0.4]), np.array([1.1, 0.5, -0.3])
    targets = rng.normal(size=(200, 3))
    r0, r1, r2 = b - a, targets - a, targets - b
    cross = np.cross(r1, r2)
    h = np.linalg.norm(cross, axis=1) / np.linalg.norm(r0)
    cos1 = r1 @ r0 / (np.linalg.norm(r1, axis=1) * np.linalg.norm(r0))
    cos2 = r2 @ r0 / (np.linalg.norm(r2, axis=1) * np.linalg.norm(r0))
    speed = GAMMA / (4 * math.pi * h) * (cos1 - cos2)
    exact = speed[:, None] * cross / np.linalg.norm(cross, axis=1)[:, None]
    u = induced_velocity(targets, a[None], b[None], GAMMA, 0.0)
    np.testing.assert_allclose(u, exact, rtol=1e-11, atol=1e-14 * np.abs(exact).max())


def test_far_from_a_segment_no_cancellation():
    """At |r| = 1e5 l the segment is the vortex particle Gamma l x r / (4 pi |r|^3) to
    O((l / r)^2) = 1e-10; the textbook cos a1 - cos a2 form loses ~ eps (r / l)^2 = 1e-6."""
    a, b = np.array([[0.0, 0.0, 0.0]]), np.array([[1.0, 0.0, 0.0]])
    rng = np.random.default_rng(4)
    direction = rng.normal(size=(20, 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    targets = 0.5 * (a + b) + 1e5 * direction
    r = targets - 0.5 * (a + b)
    particle = GAMMA * np.cross(b - a, r) / (4 * math.pi * np.linalg.norm(r, axis=1)[:, None] ** 3)
    u = induced_velocity(targets, a, b, GAMMA, 0.0)
    scale = np.linalg.norm(particle, axis=1)
    assert np.max(np.linalg.norm(u - particle, axis=1) / scale) < 1e-9


@pytest.mark.parametrize("n_sides", [3, 4, 8, 36, 360])
def test_polygon_ring_at_its_centre(n_sides):
    """Regular N-gon (circumradius R), counter-clockwise about +z: N Gamma tan(pi/N) / (2 pi R)."""
    radius = 0.7
    phi = 2 * math.pi * np.arange(n_sides + 1) / n_sides + 0.3
    corners = radius * np.column_stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)])
    u = induced_velocity(np.zeros((1, 3)), corners[:-1], corners[1:], GAMMA, 0.0)[0]
    exact = n_sides * GAMMA * math.tan(math.pi / n_sides) / (2 * math.pi * radius)
    np.testing.assert_allclose(u, [0.0, 0.0, exact], rtol=1e-13, atol=1e-14 * exact)
    if n_sides == 360:  # the circular ring Gamma / (2 R), to O((pi / N)^2 / 3)
        assert abs(u[2] / (GAMMA / (2 * radius)) - 1) < (math.pi / n_sides) ** 2 / 2


@pytest.mark.parametrize(
    ("core", "n_vatistas", "factor"),
    [
        ("vatistas", 2.0, 2.0**-0.5),  # h^2 / (2 h^4)^(1/2) at h = r_c
        ("vatistas", 1.0, 0.5),  # Scully: h^2 / (r_c^2 + h^2)
        ("vatistas", 4.0, 2.0**-0.25),
        ("lamb-oseen", 2.0, 1.0 - math.exp(-1.25643)),
    ],
)
def test_core_profile_at_the_core_radius(core, n_vatistas, factor):
    """Vatistas: v(r_c) = Gamma / (2 pi r_c) 2^(-1/n); Lamb-Oseen: (1 - exp(-alpha)) times it."""
    rc = 0.04
    u = induced_velocity(
        np.array([[0.0, rc, 0.0]]), *_line(), GAMMA, rc, core=core, n_vatistas=n_vatistas
    )
    assert u[0, 2] == pytest.approx(factor * GAMMA / (2 * math.pi * rc), rel=1e-12)


@pytest.mark.parametrize("core", ["vatistas", "lamb-oseen"])
def test_core_swirl_peaks_at_the_core_radius(core):
    """alpha = 1.25643 and n = 2 both put the peak swirl at h = r_c."""
    rc = 0.04
    h = rc * np.linspace(0.5, 1.5, 1001)
    targets = np.column_stack([np.zeros_like(h), h, np.zeros_like(h)])
    u = induced_velocity(targets, *_line(), GAMMA, rc, core=core)[:, 2]
    assert h[np.argmax(u)] / rc == pytest.approx(1.0, abs=2e-3)


def test_near_the_axis_inside_a_core_is_solid_body_rotation():
    """Vatistas n = 2 for h << r_c: u = Gamma h / (2 pi r_c^2), down to h = 1e-9 r_c (the
    form |r1 x r2|^2 / (|r1||r2| - r1.r2) keeps the denominator exact next to the segment)."""
    rc = 0.01
    h = rc * np.array([1e-9, 1e-6, 1e-4])
    targets = np.column_stack([np.full(3, 0.3), h, np.zeros(3)])
    a, b = np.array([[-2.0, 0.0, 0.0]]), np.array([[3.0, 0.0, 0.0]])
    u = induced_velocity(targets, a, b, GAMMA, rc)[:, 2]
    finite = 0.5 * (2.3 / np.hypot(2.3, h) + 2.7 / np.hypot(2.7, h))  # (cos a1 - cos a2) / 2
    np.testing.assert_allclose(u, GAMMA * h / (2 * math.pi * rc**2) * finite, rtol=1e-6)


@pytest.mark.parametrize("rc", [0.0, 0.05])
def test_on_the_line_at_the_ends_and_zero_length_give_zero(rc):
    """Exactly 0 from eq. (BS); the tree's far-field expansion (targets beyond the ends, more
    than 2 half lengths away) gives round-off instead, its A x r being 0 only in exact
    arithmetic."""
    a, b = np.array([0.1, 0.2, 0.3]), np.array([1.0, -0.5, 0.8])
    on_line = [a, b, 0.5 * (a + b), a + 0.25 * (b - a), a - 2.0 * (b - a), b + 3.0 * (b - a)]
    for method, atol in (("direct", 0.0), ("numpy", 0.0), ("tree", 1e-15)):
        u = induced_velocity(np.array(on_line), a[None], b[None], GAMMA, rc, method=method)
        np.testing.assert_allclose(u, 0.0, rtol=0, atol=atol)
        np.testing.assert_array_equal(u[:4], 0.0)
        zero = induced_velocity(np.ones((2, 3)), a[None], a[None], GAMMA, rc, method=method)
        np.testing.assert_array_equal(zero, 0.0)


def test_numba_kernel_matches_numpy_reference():
    """Same formula, two implementations: 1e-12 for each core model, r_c = 0 mixed in."""
    rng = np.random.default_rng(5)
    x1, x2, gamma = _random_segments(rng, 300)
    rc = np.where(rng.random(300) < 0.3, 0.0, 0.05 * rng.random(300))
    targets = np.concatenate([rng.normal(size=(200, 3)), x1[:20], 0.5 * (x1 + x2)[20:40]])
    for core, n in (("vatistas", 2.0), ("vatistas", 1.5), ("lamb-oseen", 2.0)):
        kwargs = {"core": core, "n_vatistas": n}
        direct = induced_velocity(targets, x1, x2, gamma, rc, method="direct", **kwargs)
        reference = induced_velocity(targets, x1, x2, gamma, rc, method="numpy", **kwargs)
        scale = np.abs(reference).max()
        np.testing.assert_allclose(direct, reference, rtol=1e-12, atol=1e-12 * scale)


def test_vectorized_kernel_on_a_helical_wake():
    """The direct kernel (FMA contraction, reassociated sums, the one-division Vatistas form)
    against the numpy path, which evaluates (BS) in its written order: 1e-12 per target on
    3000 segments with cores, targets at the wake nodes (the measured worst is ~3e-15)."""
    x1, x2, gamma = _helical_wake(250)
    targets = np.concatenate([x1, x2[-1:]])
    rc = 0.005 + 0.01 * np.random.default_rng(10).random(x1.shape[0])
    direct = induced_velocity(targets, x1, x2, gamma, rc)
    reference = induced_velocity(targets, x1, x2, gamma, rc, method="numpy")
    error = np.linalg.norm(direct - reference, axis=1) / np.linalg.norm(reference, axis=1)
    assert error.max() < 1e-12


@pytest.mark.parametrize(
    ("core", "n_vatistas"), [("vatistas", 2.0), ("vatistas", 1.5), ("lamb-oseen", 2.0)]
)
def test_float32_path_on_a_helical_wake(core, n_vatistas):
    """precision="float32": relative error per target < 1e-4 against float64 on 3000 cored
    segments (measured 2e-5 on the 8000-segment benchmark wake), the wake far from the
    origin (the path works about the box centre)."""
    x1, x2, gamma = _helical_wake(250)
    offset = np.array([300.0, -200.0, 50.0])
    targets = np.concatenate([x1, x2[-1:]]) + offset
    kwargs = {"core": core, "n_vatistas": n_vatistas}
    exact = induced_velocity(targets, x1 + offset, x2 + offset, gamma, 0.01, **kwargs)
    single = induced_velocity(
        targets, x1 + offset, x2 + offset, gamma, 0.01, precision="float32", **kwargs
    )
    assert single.dtype == np.float64
    error = np.linalg.norm(single - exact, axis=1) / np.linalg.norm(exact, axis=1)
    assert 1e-9 < error.max() < 1e-4  # really single precision, and accurate to it


def test_float32_path_closed_forms():
    """Float32 against the segment of half length L at distance d from its middle,
    Gamma / (4 pi d) 2 L / sqrt(L^2 + d^2) (1e-5), the N-gon ring at its centre, and exact
    zeros on the line, at the ends and from zero-length segments."""
    d, half = np.array([1e-3, 0.1, 1.0, 30.0]), 10.0
    targets = np.column_stack([np.zeros(4), d, np.zeros(4)])
    u = induced_velocity(targets, *_line(half), GAMMA, 0.0, precision="float32")
    exact = GAMMA / (4 * math.pi * d) * 2 * half / np.hypot(half, d)
    np.testing.assert_allclose(u[:, 2], exact, rtol=1e-5)
    phi = 2 * math.pi * np.arange(37) / 36
    corners = 0.7 * np.column_stack([np.cos(phi), np.sin(phi), np.zeros_like(phi)])
    ring = induced_velocity(
        np.zeros((1, 3)), corners[:-1], corners[1:], GAMMA, 0.0, precision="float32"
    )
    exact = 36 * GAMMA * math.tan(math.pi / 36) / (2 * math.pi * 0.7)
    np.testing.assert_allclose(ring[0], [0.0, 0.0, exact], rtol=1e-6, atol=1e-6 * exact)
    a, b = np.array([0.1, 0.2, 0.3]), np.array([1.0, -0.5, 0.8])
    on_line = np.array([a, b, 0.5 * (a + b), a - 2.0 * (b - a)])
    for rc in (0.0, 0.05):
        u = induced_velocity(on_line, a[None], b[None], GAMMA, rc, precision="float32")
        np.testing.assert_array_equal(u, 0.0)
        zero = induced_velocity(np.ones((2, 3)), a[None], a[None], GAMMA, rc, precision="float32")
        np.testing.assert_array_equal(zero, 0.0)


def test_reversal_rotation_and_superposition():
    rng = np.random.default_rng(6)
    x1, x2, gamma = _random_segments(rng, 50)
    targets = rng.normal(size=(40, 3))
    u = induced_velocity(targets, x1, x2, gamma, 0.02)
    scale = np.abs(u).max()
    reversed_ = induced_velocity(targets, x2, x1, gamma, 0.02)
    np.testing.assert_allclose(reversed_, -u, rtol=1e-12, atol=1e-13 * scale)
    np.testing.assert_allclose(
        induced_velocity(targets, x1, x2, -gamma, 0.02), -u, rtol=0, atol=1e-15 * scale
    )
    rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    rotation *= np.sign(np.linalg.det(rotation))  # proper rotation (det +1)
    turned = induced_velocity(targets @ rotation.T, x1 @ rotation.T, x2 @ rotation.T, gamma, 0.02)
    np.testing.assert_allclose(turned, u @ rotation.T, rtol=1e-10, atol=1e-12 * scale)
    halves = induced_velocity(targets, x1[:25], x2[:25], gamma[:25], 0.02) + induced_velocity(
        targets, x1[25:], x2[25:], gamma[25:], 0.02
    )
    np.testing.assert_allclose(halves, u, rtol=1e-12, atol=1e-13 * scale)


def test_tree_with_theta_zero_is_the_direct_sum():
    x1, x2, gamma = _helical_wake(60)
    targets = np.concatenate([x1, x2[-1:]])
    direct = induced_velocity(targets, x1, x2, gamma, 0.01)
    tree = induced_velocity(targets, x1, x2, gamma, 0.01, method="tree", theta=0.0, leaf_size=4)
    np.testing.assert_allclose(tree, direct, rtol=1e-12, atol=1e-12 * np.abs(direct).max())


def test_tree_error_on_a_helical_wake():
    """3000 segments, targets at the wake nodes and over the disk: relative RMS error
    < 1e-2 at theta = 0.5 (second-order expansion: error ~ theta^3)."""
    x1, x2, gamma = _helical_wake(250)
    rng = np.random.default_rng(7)
    disk = np.column_stack([rng.uniform(-1, 1, (300, 2)), np.zeros(300)])
    targets = np.concatenate([x1, disk])
    rc = 0.005 + 0.01 * rng.random(x1.shape[0])
    direct = induced_velocity(targets, x1, x2, gamma, rc)
    errors = {}
    for theta in (0.3, 0.5, 0.7):
        tree = induced_velocity(targets, x1, x2, gamma, rc, method="tree", theta=theta)
        errors[theta] = _rms_error(tree, direct)
    assert errors[0.5] < 1e-2
    assert errors[0.3] < errors[0.5] / 3 < errors[0.7] / 9


def test_tree_far_field_is_third_order():
    """One cluster of 20 segments: the error of its lumped far field (_far_field, kept to
    second order) falls as (radius / |r|)^3, 8 times per doubling of |r| (worst of 12
    directions)."""
    rng = np.random.default_rng(9)
    x1, x2, gamma = _random_segments(rng, 20, spread=0.05, length=0.2)  # long: dl dl / 12 counts
    tree = _build_tree(_pack(x1, x2, gamma, np.zeros(20)), leaf_size=20)
    moments = tree.moments[0]
    directions = rng.normal(size=(12, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    errors = []
    for distance in math.sqrt(moments[3]) * np.array([8.0, 16.0, 32.0, 64.0]):
        targets = moments[:3] + distance * directions
        exact = induced_velocity(targets, x1, x2, gamma, 0.0)
        lumped = np.array([_far_field(*p, moments) for p in targets])
        errors.append(
            np.max(np.linalg.norm(lumped - exact, axis=1) / np.linalg.norm(exact, axis=1))
        )
    assert errors[0] < 0.01  # at 8 radii, relative to the cluster's own velocity
    assert np.all(np.array(errors[:-1]) / np.array(errors[1:]) > 6.5)


def test_tree_with_thick_cores():
    """Cores as wide as the segment spacing do not spoil the tree: lumped clusters stay
    5 r_c away from the target, where the Vatistas factor is 1 to 8e-4."""
    x1, x2, gamma = _helical_wake(100)
    targets = np.concatenate([x1, x2[-1:]])
    errors = []
    for rc in (0.02, 0.2):
        direct = induced_velocity(targets, x1, x2, gamma, rc)
        tree = induced_velocity(targets, x1, x2, gamma, rc, method="tree")
        errors.append(_rms_error(tree, direct))
    assert errors[1] <= errors[0] < 1e-2


def test_degenerate_trees():
    """Coincident midpoints (no octant split ever separates them) and a single segment."""
    rng = np.random.default_rng(8)
    x1 = np.tile([0.3, 0.1, 0.0], (100, 1)) + 0.05 * rng.normal(size=(100, 3))
    x2 = 2 * np.array([0.3, 0.1, 0.0]) - x1  # every midpoint at (0.3, 0.1, 0)
    gamma = rng.normal(size=100)
    targets = rng.normal(size=(30, 3))
    direct = induced_velocity(targets, x1, x2, gamma, 0.0)
    tree = induced_velocity(targets, x1, x2, gamma, 0.0, method="tree", leaf_size=8)
    assert _rms_error(tree, direct) < 1e-2
    one = induced_velocity(targets, x1[:1], x2[:1], gamma[:1], 0.0, method="tree", theta=0.0)
    np.testing.assert_allclose(one, induced_velocity(targets, x1[:1], x2[:1], gamma[:1], 0.0))


def test_empty_inputs_and_thread_count():
    assert induced_velocity(np.zeros((0, 3)), *_line(), 1.0, 0.0).shape == (0, 3)
    empty = np.zeros((0, 3))
    np.testing.assert_array_equal(induced_velocity(np.ones((2, 3)), empty, empty, [], []), 0.0)
    assert thread_count() == numba.get_num_threads() >= 1


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"targets": np.zeros((4, 2))}, "targets"),
        ({"x1": np.zeros(3)}, "x1"),
        ({"x2": np.zeros((3, 3))}, "x1 and x2"),
        ({"gamma": np.ones(3)}, "gamma"),
        ({"core_radius": -0.1}, "core_radius"),
        ({"core_radius": np.ones((2, 2))}, "core_radius"),
        ({"targets": np.full((1, 3), np.nan)}, "targets"),
        ({"core": "rankine"}, "core"),
        ({"n_vatistas": 0.0}, "n_vatistas"),
        ({"method": "fmm"}, "method"),
        ({"theta": 1.0}, "theta"),
        ({"leaf_size": 0}, "leaf_size"),
        ({"precision": "float16"}, "precision"),
        ({"precision": "float32", "method": "tree"}, "float32"),
    ],
)
def test_bad_input_names_the_argument(kwargs, message):
    args = {
        "targets": np.zeros((4, 3)),
        "x1": np.zeros((2, 3)),
        "x2": np.ones((2, 3)),
        "gamma": np.ones(2),
        "core_radius": 0.01,
    }
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        induced_velocity(**args)


def test_validation_case_vortex_analytic():
    from validation.wake import vortex_analytic

    keys, _ = vortex_analytic()
    assert keys["max_relative_error"] < 1e-10
    np.testing.assert_allclose(keys["u_straight"], keys["u_straight_exact"], rtol=1e-10)
    np.testing.assert_allclose(keys["u_ring_centre"], keys["u_ring_exact"], rtol=1e-10)
    for name in ("vatistas", "lamb_oseen"):
        assert keys[f"u_core_{name}_at_rc"] == pytest.approx(
            keys[f"u_core_{name}_at_rc_exact"], rel=1e-10
        )
