"""Displacement-based geometrically exact beam in the inertial frame.

Formulation (Bauchau, *Flexible Multibody Dynamics*, 2011, ch. 16-17, "FMD"; Hodges,
*Nonlinear Composite Beam Theory*, 2006): nodal unknowns are the displacement u and the
Wiener–Milenkovic parameters c of the rotation R from the reference configuration, both in
the inertial frame. With Q = R R0 the section orientation, the sectional strains are

    Gamma* = Q^T (x0' + u') - i1,      K* = Q^T k,   k = axial(R' R^T)       (FMD 16.36; B1)

(the reference curvature cancels exactly, so a curved, twisted beam is strain-free in its
reference state). Rotations are interpolated relative to the element's first node
(Crisfield & Jelenić 1999, Proc. R. Soc. A 455): r_a = (-c_1) (+) c_a, r(xi) = sum h_a r_a,
R(xi) = R(c_1) R(r(xi)) (B3), which keeps the strains objective and blind to rescaling.

The weak form uses Lagrange test functions for the virtual displacement and the virtual
spatial rotation (FMD 16.49; BeamDyn theory, Wang et al. 2017, eq. 24)

    f_u,a   = ∫ h_a' N ds,       f_psi,a = ∫ (h_a' M + h_a N x x') ds                (B5)

with [N; M] = Q C* Q^T [e; k] the spatial stress resultants. The tangent is the exact
derivative of this residual with respect to nodal increments applied as c_a <- dpsi_a (+) c_a,
u_a <- u_a + du_a (derived in docs/theory/beam.md, (B7)-(B12)).

Equations are numbered in docs/theory/beam.md; the labels (B1)... below are that page's.
Frames, section axes and orderings: docs/conventions.md.

Longer than 600 lines because the element is one concept: its strains, internal, inertial
and distributed forces share the interpolation, and each force sits beside its exact tangent
(the numba kernels are small; the Python around them batches elements of one order).

Quadrature: the elastic terms use ``order`` Gauss points by default (reduced integration,
free of shear locking and of spurious zero-energy modes for orders 1-3); inertia and
distributed loads use ``order + 1`` points.

The numba kernels work on batches of elements of one order: arrays with a leading element
axis. :class:`Beam` holds the reference data and calls them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from elements.inertia import inertial_work, rigid_inertial_into
from elements.linalg import cross_into, matmul_into, matvec_into
from elements.linalg import small_matmul as _mm
from elements.linalg import small_matvec as _mv
from elements.rotation import (
    compose_into,
    rotation_tensor_into,
    skew,
    tangent_derivative_into,
    tangent_into,
    tangent_inverse_into,
    vectorized,
    wm_from_rotation_vector,
    wm_rotation_tensor,
)
from elements.section import Section

_JIT = {"cache": True}


# ---------------------------------------------------------------------------
# Lagrange shape functions on equally spaced nodes in [-1, 1]


def lagrange_basis(order: int, xi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Shape functions h (len(xi), order+1) and their xi-derivatives at points xi."""
    if order not in (1, 2, 3):
        raise ValueError(f"beam element order must be 1, 2 or 3, got {order!r}")
    nodes = np.linspace(-1.0, 1.0, order + 1)
    xi = np.atleast_1d(np.asarray(xi, float))
    h = np.ones((xi.size, order + 1))
    dh = np.zeros((xi.size, order + 1))
    for a in range(order + 1):
        others = [nodes[b] for b in range(order + 1) if b != a]
        denom = np.prod([nodes[a] - o for o in others])
        h[:, a] = np.prod([xi - o for o in others], axis=0) / denom
        for k in range(order):
            terms = [xi - o for j, o in enumerate(others) if j != k]
            dh[:, a] += np.prod(terms, axis=0) / denom if terms else 1.0 / denom
    return h, dh


def chain_connectivity(n_elements: int, order: int, first_node: int = 0) -> np.ndarray:
    """Connectivity (n_elements, order+1) of a chain of elements sharing end nodes."""
    start = first_node + order * np.arange(n_elements)[:, None]
    return start + np.arange(order + 1)[None, :]


# ---------------------------------------------------------------------------
# Numba kernels (one element batch at a time). Each batch kernel allocates its work arrays
# once; the per-point helpers below write into them. The four helpers relative_rotations,
# rotation_work, interpolated_rotation and rotate_6x6 are public: elements.energy_consistent
# builds its exact strain-energy gradient on the same interpolation.


@njit(**_JIT)
def relative_rotations(c):
    """Nodal rotations relative to the element's first node, and their variation matrices.

    For one element's nodal WM parameters c (nn, 3) returns rel (nn, 3), r_a = (-c_1) (+) c_a,
    i.e. R(r_a) = R(c_1)^T R(c_a) (docs/theory/beam.md (B3)), and t (nn, 3, 3),
    T_a = H(r_a)^-1 R(c_1)^T, with dr_a = T_a (dpsi_a - dpsi_1) for spatial nodal increments
    (B7). rel[0] = 0. Both are the inputs of :func:`interpolated_rotation`.
    """
    nn = c.shape[0]
    rel = np.empty((nn, 3))
    t = np.empty((nn, 3, 3))
    relative_rotations_into(c, rel, t, np.empty((3, 3, 3)))
    return rel, t


@njit(**_JIT)
def relative_rotations_into(c, rel, t, work):
    """:func:`relative_rotations` into rel (nn, 3) and t (nn, 3, 3), without allocating;
    work (3, 3, 3) is scratch (R(c_1)^T in work[0])."""
    r1t, hinv, neg = work[0], work[1], work[2, 0]
    for i in range(3):
        neg[i] = -c[0, i]
    rotation_tensor_into(neg, r1t)
    for a in range(c.shape[0]):
        compose_into(neg, c[a], rel[a])
        tangent_inverse_into(rel[a], hinv)
        matmul_into(hinv, r1t, t[a])


@njit(**_JIT)
def _element_rotations(nn):
    """rel (nn, 3), t (nn, 3, 3), R(c_1) (3, 3) of one element and the scratch of
    :func:`relative_rotations_into`."""
    return np.empty((nn, 3)), np.empty((nn, 3, 3)), np.empty((3, 3)), np.empty((3, 3, 3))


@njit(**_JIT)
def rotation_work(nn):
    """Work arrays of :func:`interpolated_rotation` for an element of nn nodes.

    Returns (rot (3, 3), k (3,), dphi (nn, 3, 3), dk (nn, 3, 3), mats (5, 3, 3),
    vecs (2, 3)): its four outputs and its two scratch arrays, allocated once per batch.
    """
    return (
        np.empty((3, 3)),
        np.empty(3),
        np.empty((nn, 3, 3)),
        np.empty((nn, 3, 3)),
        np.empty((5, 3, 3)),
        np.empty((2, 3)),
    )


# Callers pass ``level`` as np.int64(...), not a bare constant: numba compiles a separate
# specialization for each literal integer argument.
@njit(**_JIT)
def interpolated_rotation(r1, rel, t, h, dh, level, rot, k, dphi, dk, mats, vecs):
    """Rotation at a point and, by ``level``, its first variations with respect to nodal dpsi.

    r1 = R(c_1); rel, t from :func:`relative_rotations`; h, dh (nn,) the shape functions and
    their arclength derivatives at the point. Writes R(xi) = R1 R(r(xi)) into rot and the
    spatial curvature k = R1 H(r) r' into k (docs/theory/beam.md (B3)); level >= 1 adds
    dphi (nn, 3, 3), dphi[b] = d(virtual rotation)/d(dpsi_b) (B8), and level 2 dk
    (nn, 3, 3), dk[b] = dk/d(dpsi_b) (B9). mats (5, 3, 3) and vecs (2, 3) are scratch;
    :func:`rotation_work` allocates all of them.
    """
    nn = rel.shape[0]
    r, rp = vecs[0], vecs[1]
    rr, r1hr, dhr, p = mats[0], mats[1], mats[2], mats[3]
    for i in range(3):
        acc = 0.0
        accp = 0.0
        for a in range(nn):
            acc += h[a] * rel[a, i]
            accp += dh[a] * rel[a, i]
        r[i] = acc
        rp[i] = accp
    rotation_tensor_into(r, rr)
    matmul_into(r1, rr, rot)
    tangent_into(r, rr)
    matmul_into(r1, rr, r1hr)
    for i in range(3):
        k[i] = r1hr[i, 0] * rp[0] + r1hr[i, 1] * rp[1] + r1hr[i, 2] * rp[2]
    if level == 0:
        return
    for i in range(3):
        for j in range(3):
            dphi[0, i, j] = 1.0 if i == j else 0.0
    if level == 2:
        tangent_derivative_into(r, rp, rr)
        matmul_into(r1, rr, dhr)
        # dk[0] = -k~ (element by element: an in-place array operation costs more here)
        dk[0, 0, 0] = dk[0, 1, 1] = dk[0, 2, 2] = 0.0
        dk[0, 0, 1], dk[0, 0, 2] = k[2], -k[1]
        dk[0, 1, 0], dk[0, 1, 2] = -k[2], k[0]
        dk[0, 2, 0], dk[0, 2, 1] = k[1], -k[0]
    for b in range(1, nn):
        matmul_into(r1hr, t[b], p)
        if level == 2:
            matmul_into(dhr, t[b], rr)
        for i in range(3):
            for j in range(3):
                ab = h[b] * p[i, j]
                dphi[b, i, j] = ab
                dphi[0, i, j] -= ab
                if level == 2:
                    bb = h[b] * rr[i, j] + dh[b] * p[i, j]
                    dk[b, i, j] = bb
                    dk[0, i, j] -= bb


@njit(**_JIT)
def rotate_6x6(q, m, out, work):
    """out = diag(Q, Q) m diag(Q, Q)^T for a rotation q (3, 3) and a 6x6 m.

    Turns a section stiffness or mass matrix from the section frame to inertial components
    (docs/theory/beam.md (B2)); work (6, 6) is scratch. No allocation.
    """
    for i in range(6):
        for bj in range(0, 6, 3):
            for j in range(3):
                work[i, bj + j] = (
                    m[i, bj] * q[j, 0] + m[i, bj + 1] * q[j, 1] + m[i, bj + 2] * q[j, 2]
                )
    for bi in range(0, 6, 3):
        for i in range(3):
            for col in range(6):
                out[bi + i, col] = (
                    q[i, 0] * work[bi, col]
                    + q[i, 1] * work[bi + 1, col]
                    + q[i, 2] * work[bi + 2, col]
                )


@njit(**_JIT)
def rotated_product(q, m, x, out, work):
    """out = diag(Q, Q) m diag(Q, Q)^T x (6,) for a rotation q (3, 3), a 6x6 m and x (6,),
    through the section frame (Q^T x, then m, then Q): a quarter of :func:`rotate_6x6`'s
    work. work (6, 6) is scratch. No allocation."""
    local, product = work[0], work[1]
    for b in range(0, 6, 3):
        for i in range(3):
            local[b + i] = 0.0 + q[0, i] * x[b] + q[1, i] * x[b + 1] + q[2, i] * x[b + 2]
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += m[i, j] * local[j]
        product[i] = acc
    for b in range(0, 6, 3):
        for i in range(3):
            out[b + i] = (
                0.0 + q[i, 0] * product[b] + q[i, 1] * product[b + 1] + q[i, 2] * product[b + 2]
            )


@njit(**_JIT)
def _rotate_mass_rows(q, mstar, out, work):
    """The entries of diag(Q, Q) M* diag(Q, Q)^T that :func:`_inertial_load_into` reads: out[0, 0]
    and rows 3..5 (the rest of out is left as it was). work (6, 6) is scratch."""
    for i in range(3):  # work rows 3..5 = Q M*[3:6, :]
        for col in range(6):
            work[3 + i, col] = (
                q[i, 0] * mstar[3, col] + q[i, 1] * mstar[4, col] + q[i, 2] * mstar[5, col]
            )
    for i in range(3):
        for bj in range(0, 6, 3):
            for j in range(3):
                out[3 + i, bj + j] = (
                    work[3 + i, bj] * q[j, 0]
                    + work[3 + i, bj + 1] * q[j, 1]
                    + work[3 + i, bj + 2] * q[j, 2]
                )
    acc = 0.0
    for i in range(3):
        for j in range(3):
            acc += q[0, i] * mstar[i, j] * q[0, j]
    out[0, 0] = acc


@njit(**_JIT)
def _elastic_force_variation(cs, force, xp, k, dg, dphi, dk, geo, dforce):
    """d[N; M]/d[du_b, dpsi_b] (6, 6nn) at a point (FMD 16.36 varied; (B10), (B11)).

    With strains [x' - R t0; k] and resultants Q C* Q^T strains, the rotation columns are
    cs (R t0~ dphi_b; dk_b) + (cs [e~; k~] - [N~; M~]) dphi_b = geo dphi_b + cs[:, 3:] dk_b
    where geo = cs [x'~; k~] - [N~; M~] (e + R t0 = x'); the du columns are cs[:, :3] h_b'.
    """
    nn = dg.shape[0]
    for i in range(6):
        # row i of cs [x'~; k~]: (cs[i, :3] x x') + (cs[i, 3:] x k)
        geo[i, 0] = cs[i, 1] * xp[2] - cs[i, 2] * xp[1] + cs[i, 4] * k[2] - cs[i, 5] * k[1]
        geo[i, 1] = cs[i, 2] * xp[0] - cs[i, 0] * xp[2] + cs[i, 5] * k[0] - cs[i, 3] * k[2]
        geo[i, 2] = cs[i, 0] * xp[1] - cs[i, 1] * xp[0] + cs[i, 3] * k[1] - cs[i, 4] * k[0]
    for blk in range(0, 6, 3):  # - [N~; M~]
        f0, f1, f2 = force[blk], force[blk + 1], force[blk + 2]
        geo[blk, 1] += f2
        geo[blk, 2] -= f1
        geo[blk + 1, 0] -= f2
        geo[blk + 1, 2] += f0
        geo[blk + 2, 0] += f1
        geo[blk + 2, 1] -= f0
    for b in range(nn):
        c0 = 6 * b
        for i in range(6):
            for j in range(3):
                dforce[i, c0 + j] = cs[i, j] * dg[b]
                acc = 0.0
                for m in range(3):
                    acc += geo[i, m] * dphi[b, m, j] + cs[i, 3 + m] * dk[b, m, j]
                dforce[i, c0 + 3 + j] = acc


@njit(**_JIT)
def beam_elastic(u, c, h, dh, w, t0, r0, cstar, tangent=True):
    """Elastic residual and tangent of a batch of elements (FMD 16.36 and 16.49).

    Strains (B1), (B2) at the elastic Gauss points, residual (B5), tangent (B12).

    u, c: (ne, nn, 3) nodal displacements and WM parameters; h: (ng, nn) shape functions;
    dh: (ne, ng, nn) arclength derivatives; w: (ne, ng) weights times Jacobian; t0: (ne, ng, 3)
    reference unit tangents; r0: (ne, ng, 3, 3) reference section frames; cstar: (ne, ng, 6, 6)
    section stiffness. Returns residual (ne, 6nn) and tangent (ne, 6nn, 6nn), node-major,
    each node [force; moment] against [du; dpsi]; ``tangent=False`` skips the tangent
    (returned with shape (ne, 0, 0)).
    """
    ne, nn = u.shape[0], u.shape[1]
    nd = 6 * nn
    res = np.zeros((ne, nd))
    tan = np.zeros((ne, nd, nd)) if tangent else np.zeros((ne, 0, 0))
    work = _elastic_work(nn)
    rotation = rotation_work(nn)
    rel, t, r1, scratch = _element_rotations(nn)
    for el in range(ne):
        relative_rotations_into(c[el], rel, t, scratch)
        rotation_tensor_into(c[el, 0], r1)
        _elastic_element(
            u[el],
            rel,
            t,
            r1,
            h,
            dh[el],
            w[el],
            t0[el],
            r0[el],
            cstar[el],
            1.0,
            tangent,
            res[el],
            tan[el],
            work,
            rotation,
        )
    return res, tan


@njit(**_JIT)
def _elastic_work(nn):
    """Scratch of :func:`_elastic_element` for an element of nn nodes."""
    nd = 6 * nn
    return (
        np.empty((3, 3)),  # q
        np.empty((3, 3)),  # xp, rt0, nx
        np.empty((2, 6)),  # strain, force
        np.empty((2, 6, 6)),  # cs, work6
        np.empty((6, 3)),  # geo
        np.empty((6, nd)),  # dforce
        np.empty((3, nd)),  # xdf
    )


@njit(**_JIT)
def _elastic_element(
    u, rel, t, r1, h, dh, w, t0, r0, cstar, factor, tangent, res, tan, work, rotation
):
    """One element of :func:`beam_elastic` (its arrays without the element axis; rel, t of
    :func:`relative_rotations`, r1 = R(c_1)): adds the residual (B5) into res (nd,) and
    ``factor`` times the tangent (B12) into tan (nd, nd)."""
    nn = u.shape[0]
    ng = h.shape[0]
    nd = 6 * nn
    rot, k, dphi, dk, mats, vecs = rotation
    q, vec3, vec6, mat6, geo, dforce, xdf = work
    xp, rt0, nx = vec3[0], vec3[1], vec3[2]
    strain, force = vec6[0], vec6[1]
    cs, work6 = mat6[0], mat6[1]
    level = 2 if tangent else 0
    for g in range(ng):
        hg = h[g]
        dg = dh[g]
        interpolated_rotation(r1, rel, t, hg, dg, level, rot, k, dphi, dk, mats, vecs)
        for i in range(3):
            acc = t0[g, i]
            for a in range(nn):
                acc += dg[a] * u[a, i]
            xp[i] = acc
        matmul_into(rot, r0[g], q)
        matvec_into(rot, t0[g], rt0)
        for i in range(3):
            strain[i] = xp[i] - rt0[i]
            strain[3 + i] = k[i]
        if tangent:
            rotate_6x6(q, cstar[g], cs, work6)
            matvec_into(cs, strain, force)
        else:  # the resultants alone: Q C* Q^T strain without the 6x6 product
            rotated_product(q, cstar[g], strain, force, work6)
        cross_into(force[0:3], xp, nx)
        wg = w[g]
        for a in range(nn):
            ia = 6 * a
            wd = wg * dg[a]
            wh = wg * hg[a]
            for i in range(3):
                res[ia + i] += wd * force[i]
                res[ia + 3 + i] += wd * force[3 + i] + wh * nx[i]
        if not tangent:
            continue
        _elastic_force_variation(cs, force, xp, k, dg, dphi, dk, geo, dforce)
        for j in range(nd):  # x'~ dN, shared by every test function
            xdf[0, j] = xp[1] * dforce[2, j] - xp[2] * dforce[1, j]
            xdf[1, j] = xp[2] * dforce[0, j] - xp[0] * dforce[2, j]
            xdf[2, j] = xp[0] * dforce[1, j] - xp[1] * dforce[0, j]
        n0, n1, n2 = force[0], force[1], force[2]
        wg *= factor
        for a in range(nn):
            ia = 6 * a
            wd = wg * dg[a]
            wh = wg * hg[a]
            for i in range(3):
                for j in range(nd):
                    tan[ia + i, j] += wd * dforce[i, j]
                    tan[ia + 3 + i, j] += wd * dforce[3 + i, j] - wh * xdf[i, j]
            for b in range(nn):  # + h_a h_b' N~ on the du columns
                f = wh * dg[b]
                ib = 6 * b
                tan[ia + 3, ib + 1] -= f * n2
                tan[ia + 3, ib + 2] += f * n1
                tan[ia + 4, ib + 0] += f * n2
                tan[ia + 4, ib + 2] -= f * n0
                tan[ia + 5, ib + 0] -= f * n1
                tan[ia + 5, ib + 1] += f * n0


@njit(**_JIT)
def beam_damping(u, c, v, omega, h, dh, w, t0, r0, cstar, mu):
    """Strain-rate (stiffness-proportional) structural damping of a batch of elements.

    Damping resultants F_d = mu Q C* Q^T [v' - omega x x'; omega'] (B15) (the spatial form of the
    material strain rates, d/dt(Q^T x') = Q^T (v' - omega x x') and d/dt K* = Q^T omega',
    Bauchau, *Flexible Multibody Dynamics*, 2011, Sec. 16.4), assembled like the elastic
    resultants (FMD 16.36); a rigid motion has no strain rate and no damping force. Returns
    the residual (ne, 6nn) and its derivative with respect to the nodal velocities [v, omega]
    (ne, 6nn, 6nn); the derivative with respect to the configuration is left out (the
    iteration matrix only). Arguments as :func:`beam_elastic`, plus v, omega (ne, nn, 3)
    and the coefficient mu (s).
    """
    ne, nn = u.shape[0], u.shape[1]
    ng = h.shape[0]
    nd = 6 * nn
    res = np.zeros((ne, nd))
    dv = np.zeros((ne, nd, nd))
    rot, k, dphi, dk, mats, vecs = rotation_work(nn)
    r1, q = np.empty((3, 3)), np.empty((3, 3))
    xp, rate, force, nx = np.empty(3), np.empty(6), np.empty(6), np.empty(3)
    om, dom, dvel = np.empty(3), np.empty(3), np.empty(3)
    cs, work6 = np.empty((6, 6)), np.empty((6, 6))
    dforce = np.empty((6, nd))
    for el in range(ne):
        rel, t = relative_rotations(c[el])
        rotation_tensor_into(c[el, 0], r1)
        for g in range(ng):
            hg = h[g]
            dg = dh[el, g]
            interpolated_rotation(r1, rel, t, hg, dg, np.int64(0), rot, k, dphi, dk, mats, vecs)
            for i in range(3):
                acc, a_om, a_dom, a_dv = t0[el, g, i], 0.0, 0.0, 0.0
                for a in range(nn):
                    acc += dg[a] * u[el, a, i]
                    a_om += hg[a] * omega[el, a, i]
                    a_dom += dg[a] * omega[el, a, i]
                    a_dv += dg[a] * v[el, a, i]
                xp[i], om[i], dom[i], dvel[i] = acc, a_om, a_dom, a_dv
            cross_into(om, xp, nx)
            for i in range(3):
                rate[i] = dvel[i] - nx[i]  # v' - omega x x'
                rate[3 + i] = dom[i]  # omega'
            matmul_into(rot, r0[el, g], q)
            rotate_6x6(q, cstar[el, g], cs, work6)
            for i in range(6):
                acc = 0.0
                for j in range(6):
                    acc += cs[i, j] * rate[j]
                force[i] = mu * acc
            cross_into(force[0:3], xp, nx)
            wg = w[el, g]
            for a in range(nn):
                ia = 6 * a
                for i in range(3):
                    res[el, ia + i] += wg * dg[a] * force[i]
                    res[el, ia + 3 + i] += wg * (dg[a] * force[3 + i] + hg[a] * nx[i])
            # d force / d [v_b, omega_b] = mu cs [dg_b I, x'~ h_b; 0, dg_b I]
            for b in range(nn):
                ib = 6 * b
                for i in range(6):
                    for j in range(3):
                        dforce[i, ib + j] = mu * cs[i, j] * dg[b]
                    # (cs[:, :3] x'~)[i, j] = (cs[i, :3] x x')... row i of cs_f times x'~
                    x0 = cs[i, 1] * xp[2] - cs[i, 2] * xp[1]
                    x1 = cs[i, 2] * xp[0] - cs[i, 0] * xp[2]
                    x2 = cs[i, 0] * xp[1] - cs[i, 1] * xp[0]
                    dforce[i, ib + 3] = mu * (hg[b] * x0 + cs[i, 3] * dg[b])
                    dforce[i, ib + 4] = mu * (hg[b] * x1 + cs[i, 4] * dg[b])
                    dforce[i, ib + 5] = mu * (hg[b] * x2 + cs[i, 5] * dg[b])
            for a in range(nn):
                ia = 6 * a
                for j in range(nd):
                    f0, f1, f2 = dforce[0, j], dforce[1, j], dforce[2, j]
                    for i in range(3):
                        dv[el, ia + i, j] += wg * dg[a] * dforce[i, j]
                    # moment rows: dg_a dF_m + h_a (dF_f x x')
                    dv[el, ia + 3, j] += wg * (
                        dg[a] * dforce[3, j] + hg[a] * (f1 * xp[2] - f2 * xp[1])
                    )
                    dv[el, ia + 4, j] += wg * (
                        dg[a] * dforce[4, j] + hg[a] * (f2 * xp[0] - f0 * xp[2])
                    )
                    dv[el, ia + 5, j] += wg * (
                        dg[a] * dforce[5, j] + hg[a] * (f0 * xp[1] - f1 * xp[0])
                    )
    return res, dv


@njit(**_JIT)
def _inertial_load_into(ms, point, load, tangent, gyro, stiff, sk):
    """[f_I; m_I] of :func:`elements.inertia.rigid_inertial_into` (FMD eq. 16.73; (B13)) into
    load (6,), the same sums written with scalars (that kernel's array views and slices cost
    more than its arithmetic here); if ``tangent``, also its gyroscopic matrix into gyro
    (6, 6) and orientation stiffness into stiff (6, 3) ((D3) differentiated), sk (8, 3, 3)
    scratch (one signature for both: one compile). ms: spatial
    mass (6, 6) with m eta~ = ms[3:6, :3] and rho = ms[3:6, 3:6]; point: omega, a, alpha
    (3, 3).
    """
    m = ms[0, 0]
    e0, e1, e2 = ms[5, 1], ms[3, 2], ms[4, 0]  # m eta, from m eta~ = ms[3:6, 0:3]
    w0, w1, w2 = point[0, 0], point[0, 1], point[0, 2]
    a0, a1, a2 = point[1, 0], point[1, 1], point[1, 2]
    b0, b1, b2 = point[2, 0], point[2, 1], point[2, 2]
    rw0 = 0.0 + ms[3, 3] * w0 + ms[3, 4] * w1 + ms[3, 5] * w2  # rho omega
    rw1 = 0.0 + ms[4, 3] * w0 + ms[4, 4] * w1 + ms[4, 5] * w2
    rw2 = 0.0 + ms[5, 3] * w0 + ms[5, 4] * w1 + ms[5, 5] * w2
    ra0 = 0.0 + ms[3, 3] * b0 + ms[3, 4] * b1 + ms[3, 5] * b2  # rho alpha
    ra1 = 0.0 + ms[4, 3] * b0 + ms[4, 4] * b1 + ms[4, 5] * b2
    ra2 = 0.0 + ms[5, 3] * b0 + ms[5, 4] * b1 + ms[5, 5] * b2
    we0, we1, we2 = w1 * e2 - w2 * e1, w2 * e0 - w0 * e2, w0 * e1 - w1 * e0  # omega x m eta
    load[0] = m * a0 + b1 * e2 - b2 * e1 + w1 * we2 - w2 * we1
    load[1] = m * a1 + b2 * e0 - b0 * e2 + w2 * we0 - w0 * we2
    load[2] = m * a2 + b0 * e1 - b1 * e0 + w0 * we1 - w1 * we0
    load[3] = ms[3, 0] * a0 + ms[3, 1] * a1 + ms[3, 2] * a2 + ra0 + w1 * rw2 - w2 * rw1
    load[4] = ms[4, 0] * a0 + ms[4, 1] * a1 + ms[4, 2] * a2 + ra1 + w2 * rw0 - w0 * rw2
    load[5] = ms[5, 0] * a0 + ms[5, 1] * a1 + ms[5, 2] * a2 + ra2 + w0 * rw1 - w1 * rw0
    if not tangent:
        return
    _skew_at(sk, 0, w0, w1, w2)
    _skew_at(sk, 1, b0, b1, b2)
    _skew_at(sk, 2, point[1, 0], point[1, 1], point[1, 2])
    _skew_at(sk, 3, rw0, rw1, rw2)
    _skew_at(sk, 4, ra0, ra1, ra2)
    _skew_at(sk, 5, w1 * e2 - w2 * e1, w2 * e0 - w0 * e2, w0 * e1 - w1 * e0)  # (omega x m eta)~
    for i in range(3):
        for j in range(3):
            w_e = w_rho = w_w = 0.0
            for k in range(3):
                w_e += sk[0, i, k] * ms[3 + k, j]
                w_rho += sk[0, i, k] * ms[3 + k, 3 + j]
                w_w += sk[0, i, k] * sk[0, k, j]
            gyro[i, j] = gyro[3 + i, j] = 0.0
            gyro[i, 3 + j] = -sk[5, i, j] - w_e  # -(omega~ m eta)~ - omega~ m eta~
            gyro[3 + i, 3 + j] = w_rho - sk[3, i, j]  # omega~ rho - (rho omega)~
            sk[6, i, j] = w_rho
            sk[7, i, j] = sk[1, i, j] + w_w  # alpha~ + omega~ omega~
    for i in range(3):
        for j in range(3):
            force = moment = 0.0
            for k in range(3):
                force -= sk[7, i, k] * ms[3 + k, j]
                moment += (
                    sk[2, i, k] * ms[3 + k, j]
                    + ms[3 + i, 3 + k] * sk[1, k, j]
                    + sk[6, i, k] * sk[0, k, j]
                    - sk[0, i, k] * sk[3, k, j]
                )
            stiff[i, j] = force  # -(alpha~ + omega~ omega~) m eta~
            # a~ m eta~ + rho alpha~ + omega~ rho omega~ - omega~ (rho omega)~ - (rho alpha)~
            stiff[3 + i, j] = moment - sk[4, i, j]


@njit(**_JIT)
def _inertial_load(ms, point, load, gyro=None, stiff=None, sk=None):
    """:func:`_inertial_load_into`, the matrices when gyro, stiff and sk are given."""
    if gyro is None:
        gyro, stiff, sk = np.empty((6, 6)), np.empty((6, 3)), np.empty((8, 3, 3))
        _inertial_load_into(ms, point, load, False, gyro, stiff, sk)
    else:
        _inertial_load_into(ms, point, load, True, gyro, stiff, sk)


@njit(**_JIT)
def beam_inertial(c, omega, acc, alpha, h, w, r0, mstar, tangent=True):
    """Inertial forces of a batch of elements and their tangents (FMD 16.73; BeamDyn eq. 13).

    Point forces (B13), matrices (B14).

    Angular velocities omega and accelerations (acc, alpha) are nodal, spatial, and
    interpolated with h (the inertial forces do not depend on the linear velocity).
    At each point, with eta = Q eta*, rho = Q rho* Q^T:
        f_I = m a + (alpha~ + omega~ omega~) m eta
        m_I = m eta~ a + rho alpha + omega~ rho omega
    Returns residual (ne, 6nn) and the mass, gyroscopic (d/d[v, omega]) and stiffness
    (d/d[du, dpsi]) matrices (ne, 6nn, 6nn); ``tangent=False`` skips the matrices (returned
    with shape (ne, 0, 0)).
    """
    ne, nn = c.shape[0], c.shape[1]
    ng = h.shape[0]
    nd = 6 * nn
    shape = (ne, nd, nd) if tangent else (ne, 0, 0)
    res = np.zeros((ne, nd))
    mass, gyro, stiff = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    rotation = rotation_work(nn)
    work = _inertial_work(nn)
    ms, point, load, gpt, kpt, kphi = work[2][0], work[3], work[4], work[5], work[6], work[7]
    rel, t, r1, scratch = _element_rotations(nn)
    for el in range(ne):
        relative_rotations_into(c[el], rel, t, scratch)
        rotation_tensor_into(c[el, 0], r1)
        for g in range(ng):
            hg = h[g]
            _inertial_point(
                rel,
                t,
                r1,
                hg,
                r0[el, g],
                mstar[el, g],
                omega[el],
                acc[el],
                alpha[el],
                int(tangent),
                work,
                rotation,
            )
            if tangent:
                rigid_inertial_into(
                    ms, point[0], point[1], point[2], True, load, gpt, kpt, *work[8:10]
                )
                for b in range(nn):
                    matmul_into(kpt, rotation[2][b], kphi[b])
            else:
                _inertial_load_into(ms, point, load, tangent, gpt, kpt, work[0])
            wq = w[el, g]
            for a in range(nn):
                wa = wq * hg[a]
                for i in range(6):
                    res[el, 6 * a + i] += wa * load[i]
            if not tangent:
                continue
            for a in range(nn):
                ia = 6 * a
                wa = wq * hg[a]
                for b in range(nn):
                    ib = 6 * b
                    wab = wa * hg[b]
                    for i in range(6):
                        for j in range(6):
                            mass[el, ia + i, ib + j] += wab * ms[i, j]
                            gyro[el, ia + i, ib + j] += wab * gpt[i, j]
                        for j in range(3):
                            stiff[el, ia + i, ib + 3 + j] += wa * kphi[b, i, j]
    return res, mass, gyro, stiff


@njit(**_JIT)
def _inertial_work(nn):
    """Scratch of :func:`_inertial_point` and :func:`_inertial_element` (nn nodes)."""
    inertia_mats, inertia_vecs = inertial_work()
    return (
        np.empty((8, 3, 3)),  # scratch of _inertial_load_into's tangent
        np.empty((3, 3)),  # q
        np.empty((3, 6, 6)),  # spatial mass ms, scratch, d gyro + m ms
        np.empty((3, 3)),  # interpolated omega, acc, alpha
        np.empty(6),  # load
        np.empty((6, 6)),  # gyroscopic matrix at the point
        np.empty((6, 3)),  # orientation stiffness at the point
        np.empty((nn, 6, 3)),  # its product with each dphi_b
        inertia_mats,
        inertia_vecs,
        np.empty((nn, 6, 6)),  # per column node: the combined point matrix
    )


@njit(**_JIT)
def _inertial_point(rel, t, r1, hg, r0, mstar, omega, acc, alpha, level, work, rotation):
    """At one point of an element (rel, t of :func:`relative_rotations`, r1 = R(c_1)): the
    rotation and its variations to ``level`` (:func:`interpolated_rotation`), the spatial mass
    (B2) into work[2][0] and the interpolated omega, acc, alpha into work[3] (3, 3).
    omega, acc, alpha: nodal (nn, 3)."""
    nn = rel.shape[0]
    rot, k, dphi, dk, mats, vecs = rotation
    q, mat6, point = work[1], work[2], work[3]
    interpolated_rotation(r1, rel, t, hg, hg, level, rot, k, dphi, dk, mats, vecs)
    matmul_into(rot, r0, q)
    if level:
        rotate_6x6(q, mstar, mat6[0], mat6[1])
    else:  # the inertial forces read m and the rows of m eta~ and rho (_inertial_load_into)
        _rotate_mass_rows(q, mstar, mat6[0], mat6[1])
    for i in range(3):
        point[:, i] = 0.0
        for a in range(nn):
            point[0, i] += hg[a] * omega[a, i]
            point[1, i] += hg[a] * acc[a, i]
            point[2, i] += hg[a] * alpha[a, i]


@njit(**_JIT)
def _skew_at(out, n, v0, v1, v2):
    """out[n] = skew matrix of (v0, v1, v2); no view, no allocation."""
    out[n, 0, 0] = out[n, 1, 1] = out[n, 2, 2] = 0.0
    out[n, 0, 1], out[n, 0, 2] = -v2, v1
    out[n, 1, 0], out[n, 1, 2] = v2, -v0
    out[n, 2, 0], out[n, 2, 1] = -v1, v0


@njit(**_JIT)
def _inertial_element(
    rel, t, r1, omega, acc, alpha, h, w, r0, mstar, factors, transform, res, mat, work, rotation
):
    """One element of :func:`beam_inertial` with its matrices combined: adds the residual
    into res (nd,) and s K + (d G + m M) T into mat (nd, nd) (``factors`` = (s, d, m), T the
    per-node column transform ``transform`` (nn, 3, 3) of the rotation columns; mat of
    shape (0, 0) skips the matrix). Per point, column block b of the sum is
    w h_a [h_b (d G + m M)[:, :3], h_b (d G + m M)[:, 3:] T_b + s K dphi_b] (B14)."""
    nn = rel.shape[0]
    ng = h.shape[0]
    tangent = mat.shape[0] > 0
    s, d, m = factors
    ms, dyn, point, load, gpt, kpt = work[2][0], work[2][2], work[3], work[4], work[5], work[6]
    kphi, column, dphi = work[7], work[10], rotation[2]
    for g in range(ng):
        hg = h[g]
        _inertial_point(
            rel, t, r1, hg, r0[g], mstar[g], omega, acc, alpha, int(tangent), work, rotation
        )
        _inertial_load_into(ms, point, load, tangent, gpt, kpt, work[0])
        if tangent:
            for b in range(nn):
                matmul_into(kpt, dphi[b], kphi[b])
        wq = w[g]
        for a in range(nn):
            wa = wq * hg[a]
            for i in range(6):
                res[6 * a + i] += wa * load[i]
        if not tangent:
            continue
        for i in range(6):
            for j in range(6):
                dyn[i, j] = d * gpt[i, j] + m * ms[i, j]
        for b in range(nn):
            hb = hg[b]
            tb = transform[b]
            for i in range(6):
                for j in range(3):
                    column[b, i, j] = hb * dyn[i, j]
                    column[b, i, 3 + j] = (
                        hb * (dyn[i, 3] * tb[0, j] + dyn[i, 4] * tb[1, j] + dyn[i, 5] * tb[2, j])
                        + s * kphi[b, i, j]
                    )
        for a in range(nn):
            ia = 6 * a
            wa = wq * hg[a]
            for b in range(nn):
                ib = 6 * b
                for i in range(6):
                    for j in range(6):
                        mat[ia + i, ib + j] += wa * column[b, i, j]


@njit(**_JIT)
def beam_dynamic(
    nodes, u, c, velocity, acceleration, transform, elastic, inertial, factors, tangent
):
    """Elastic plus inertial residual and iteration-matrix blocks of a batch of elements.

    The blocks :func:`beam_elastic` and :func:`beam_inertial` give, summed in one pass:
    residual (ne, 6nn) and s (K_e + K_i) + (d G + m M) T (ne, 6nn, 6nn), ``factors`` =
    (s, d, m), T the per-node column transform of the rotation columns (docs/theory/
    dynamics.md (D11)). The nodal arrays are global and read through ``nodes`` (ne, nn):
    u, c (n, 3), velocity and acceleration (n, 6) [linear; angular], transform (n, 3, 3)
    (or (0, 3, 3) for the identity). ``elastic`` = (h, dh, w, t0, r0, cstar) and ``inertial``
    = (h, w, r0, mstar), the arrays of the two quadratures as in those kernels.
    ``tangent=False`` gives the residual alone (the matrix blocks (ne, 0, 0)). Also returns
    the largest |entry| of the elastic and of the inertial residual blocks.
    """
    eh, edh, ew, et0, er0, ecs = elastic
    ih, iw, ir0, ims = inertial
    ne, nn = nodes.shape
    nd = 6 * nn
    res = np.zeros((ne, nd))
    mat = np.zeros((ne, nd, nd)) if tangent else np.zeros((ne, 0, 0))
    local = np.empty((5, nn, 3))  # u, c, omega, acc, alpha of the element's nodes
    columns = np.zeros((nn, 3, 3))
    for a in range(nn):
        for i in range(3):
            columns[a, i, i] = 1.0
    parts = np.empty((2, nd))  # elastic and inertial residual of one element
    e_work, i_work, rotation = _elastic_work(nn), _inertial_work(nn), rotation_work(nn)
    rel, t, r1, scratch = _element_rotations(nn)
    peak_elastic, peak_inertial = 0.0, 0.0
    for el in range(ne):
        for a in range(nn):
            n = nodes[el, a]
            for i in range(3):
                local[0, a, i] = u[n, i]
                local[1, a, i] = c[n, i]
                local[2, a, i] = velocity[n, 3 + i]
                local[3, a, i] = acceleration[n, i]
                local[4, a, i] = acceleration[n, 3 + i]
            if transform.shape[0]:  # entry by entry: a slice assignment compiles slowly
                for i in range(3):
                    for j in range(3):
                        columns[a, i, j] = transform[n, i, j]
        parts[:] = 0.0
        relative_rotations_into(local[1], rel, t, scratch)  # shared by both quadratures
        rotation_tensor_into(local[1, 0], r1)
        _elastic_element(
            local[0],
            rel,
            t,
            r1,
            eh,
            edh[el],
            ew[el],
            et0[el],
            er0[el],
            ecs[el],
            factors[0],
            tangent,
            parts[0],
            mat[el],
            e_work,
            rotation,
        )
        _inertial_element(
            rel,
            t,
            r1,
            local[2],
            local[3],
            local[4],
            ih,
            iw[el],
            ir0[el],
            ims[el],
            factors,
            columns,
            parts[1],
            mat[el],
            i_work,
            rotation,
        )
        for i in range(nd):
            res[el, i] = parts[0, i] + parts[1, i]
            peak_elastic = max(peak_elastic, abs(parts[0, i]))
            peak_inertial = max(peak_inertial, abs(parts[1, i]))
    return res, mat, peak_elastic, peak_inertial


@njit(**_JIT)
def beam_distributed(c, h, w, dead, follower):
    """Work-equivalent nodal loads of uniform distributed loads and their tangent (B6).

    dead (ne, 6): force and moment per length fixed in the inertial frame; follower (ne, 6):
    per length, expressed in the reference configuration and turning with the section:
    p = R(xi) p0. Returns loads (ne, 6nn) (to be subtracted from the residual) and
    d(loads)/d[du, dpsi] (ne, 6nn, 6nn).
    """
    ne, nn = c.shape[0], c.shape[1]
    ng = h.shape[0]
    nd = 6 * nn
    load = np.zeros((ne, nd))
    tan = np.zeros((ne, nd, nd))
    rot, k, dphi, dk, mats, vecs = rotation_work(nn)
    r1 = np.empty((3, 3))
    for el in range(ne):
        rel, t = relative_rotations(c[el])
        rotation_tensor_into(c[el, 0], r1)
        for g in range(ng):
            hg = h[g]
            interpolated_rotation(r1, rel, t, hg, hg, np.int64(1), rot, k, dphi, dk, mats, vecs)
            pf = _mv(rot, follower[el, 0:3])
            pm = _mv(rot, follower[el, 3:6])
            wq = w[el, g]
            for a in range(nn):
                ia = 6 * a
                load[el, ia : ia + 3] += wq * hg[a] * (dead[el, 0:3] + pf)
                load[el, ia + 3 : ia + 6] += wq * hg[a] * (dead[el, 3:6] + pm)
                for b in range(nn):
                    db = dphi[b]
                    tan[el, ia : ia + 3, 6 * b + 3 : 6 * b + 6] -= wq * hg[a] * _mm(skew(pf), db)
                    tan[el, ia + 3 : ia + 6, 6 * b + 3 : 6 * b + 6] -= (
                        wq * hg[a] * _mm(skew(pm), db)
                    )
    return load, tan


@njit(**_JIT)
def beam_sectional(u, c, h, dh, t0, r0, cstar, x0):
    """Positions, material strains and stress resultants at points of a batch of elements.

    Returns x (ne, ng, 3) deformed reference-line points, strain* (ne, ng, 6) (B1) and
    resultants* (ne, ng, 6) = C* strain*, both in the deformed section frame.
    """
    ne, nn = u.shape[0], u.shape[1]
    ng = h.shape[0]
    pos = np.zeros((ne, ng, 3))
    strains = np.zeros((ne, ng, 6))
    forces = np.zeros((ne, ng, 6))
    rot, k, dphi, dk, mats, vecs = rotation_work(nn)
    r1 = np.empty((3, 3))
    for el in range(ne):
        rel, t = relative_rotations(c[el])
        rotation_tensor_into(c[el, 0], r1)
        for g in range(ng):
            interpolated_rotation(
                r1, rel, t, h[g], dh[el, g], np.int64(0), rot, k, dphi, dk, mats, vecs
            )
            xp = t0[el, g].copy()
            for a in range(nn):
                xp += dh[el, g, a] * u[el, a]
                pos[el, g] += h[g, a] * (x0[el, a] + u[el, a])
            q = _mm(rot, r0[el, g])
            strains[el, g, 0:3] = _mv(q.T, xp)
            strains[el, g, 0] -= 1.0
            strains[el, g, 3:6] = _mv(q.T, k)
            forces[el, g] = _mv(cstar[el, g], strains[el, g])
    return pos, strains, forces


# ---------------------------------------------------------------------------
# Reference geometry


def _align_frame(frame: np.ndarray, tangent: np.ndarray) -> np.ndarray:
    """Turn ``frame`` by the smallest rotation that takes its axis 1 onto ``tangent`` (B4)."""
    e1 = frame[:, 0]
    axis = np.cross(e1, tangent)
    s = np.linalg.norm(axis)
    cosang = float(np.clip(e1 @ tangent, -1.0, 1.0))
    if s < 1e-15:
        if cosang > 0.0:
            return frame.copy()
        raise ValueError("section axis 1 is opposite to the reference-line tangent")
    angle = np.arctan2(s, cosang)
    turn = wm_rotation_tensor(wm_from_rotation_vector(axis / s * angle))
    return turn @ frame


@dataclass(frozen=True)
class Quadrature:
    """Reference data of a batch of elements at one set of Gauss points."""

    h: np.ndarray  # (ng, nn)
    dh: np.ndarray  # (ne, ng, nn) derivatives along the arclength
    weight: np.ndarray  # (ne, ng) Gauss weight times ds/dxi
    tangent: np.ndarray  # (ne, ng, 3) unit reference tangent
    frame: np.ndarray  # (ne, ng, 3, 3) reference section frame R0 (columns: axes 1,2,3)
    stiffness: np.ndarray  # (ne, ng, 6, 6)
    mass: np.ndarray  # (ne, ng, 6, 6)


def _quadrature(order, n_gauss, x_el, frames_el, sections):
    """Shape functions, weights, tangents and reference frames (B4) at n_gauss points."""
    xi, wts = np.polynomial.legendre.leggauss(n_gauss)
    h, dhx = lagrange_basis(order, xi)
    dxdxi = np.einsum("ga,eai->egi", dhx, x_el)
    jac = np.linalg.norm(dxdxi, axis=-1)
    if np.any(jac <= 1e-12 * np.max(jac)):
        raise ValueError("degenerate beam element: zero length at a quadrature point")
    tangent = dxdxi / jac[..., None]
    ne = x_el.shape[0]
    frame = np.empty((ne, n_gauss, 3, 3))
    for e in range(ne):
        c_nodes = vectorized.wm_from_rotation_tensor(frames_el[e])
        rel, _ = relative_rotations(c_nodes)
        r1 = frames_el[e, 0]
        for g in range(n_gauss):
            interp = r1 @ wm_rotation_tensor(h[g] @ rel)
            frame[e, g] = _align_frame(interp, tangent[e, g])
    stiff = np.stack([s.stiffness for s in sections])[:, None].repeat(n_gauss, axis=1)
    mass = np.stack([s.mass for s in sections])[:, None].repeat(n_gauss, axis=1)
    return Quadrature(
        h=h,
        dh=dhx[None] / jac[..., None],
        weight=wts[None] * jac,
        tangent=tangent,
        frame=frame,
        stiffness=np.ascontiguousarray(stiff),
        mass=np.ascontiguousarray(mass),
    )


@dataclass
class Beam:
    """Beam elements of one Lagrange order over a set of global nodes.

    ``connectivity`` (ne, order+1) indexes global nodes; ``positions`` (n_nodes, 3) and
    ``frames`` (n_nodes, 3, 3) are the reference positions and section orientations at the
    nodes (columns: section axes 1, 2, 3 in the inertial frame; axis 1 is re-aligned with
    the interpolated tangent at each Gauss point). ``sections`` gives one Section per element
    (or one for all). Distributed loads are uniform per element, per unit length.
    ``elastic_points`` sets the Gauss points of the elastic terms (default ``order``,
    reduced integration; ``order + 1`` is full integration, which locks in shear).
    """

    positions: np.ndarray
    frames: np.ndarray
    connectivity: np.ndarray
    sections: list
    order: int
    elastic_points: int | None = None
    damping: float = 0.0  # strain-rate damping coefficient mu (s): zeta = mu omega / 2
    elastic: Quadrature = field(init=False)
    inertial: Quadrature = field(init=False)
    dead_load: np.ndarray = field(init=False)
    follower_load: np.ndarray = field(init=False)

    def __post_init__(self):
        self.connectivity = np.asarray(self.connectivity, dtype=np.int64)
        ne, nn = self.connectivity.shape
        if not (np.isfinite(self.damping) and self.damping >= 0.0):
            raise ValueError(f"beam damping must be finite and >= 0, got {self.damping!r}")
        if nn != self.order + 1:
            raise ValueError(
                f"connectivity has {nn} nodes per element; "
                f"order {self.order} needs {self.order + 1}"
            )
        if isinstance(self.sections, Section):
            self.sections = [self.sections] * ne
        if len(self.sections) != ne:
            raise ValueError(f"{len(self.sections)} sections given for {ne} elements")
        positions = np.asarray(self.positions, float)
        frames = np.asarray(self.frames, float)
        n_nodes = positions.shape[0]
        if self.connectivity.min() < 0 or self.connectivity.max() >= n_nodes:
            raise ValueError(
                f"beam connectivity refers to nodes outside 0..{n_nodes - 1}: "
                f"{self.connectivity.min()}..{self.connectivity.max()}"
            )
        if frames.shape != (n_nodes, 3, 3):
            raise ValueError(f"frames must have shape ({n_nodes}, 3, 3), got {frames.shape}")
        used = np.unique(self.connectivity)
        gram = np.einsum("nji,njk->nik", frames[used], frames[used]) - np.eye(3)
        bad = used[(np.abs(gram).max(axis=(1, 2)) > 1e-8) | (np.linalg.det(frames[used]) < 0)]
        if bad.size:
            raise ValueError(
                f"section frame of node {int(bad[0])} is not a rotation (orthonormal columns, "
                "determinant +1)"
            )
        x_el = positions[self.connectivity]
        f_el = frames[self.connectivity]
        n_elastic = self.order if self.elastic_points is None else int(self.elastic_points)
        self.elastic = _quadrature(self.order, n_elastic, x_el, f_el, self.sections)
        self.inertial = _quadrature(self.order, self.order + 1, x_el, f_el, self.sections)
        self.dead_load = np.zeros((ne, 6))
        self.follower_load = np.zeros((ne, 6))

    @property
    def n_elements(self) -> int:
        return self.connectivity.shape[0]

    def add_distributed_load(
        self, force=(0.0, 0.0, 0.0), moment=(0.0, 0.0, 0.0), follower=False, elements=None
    ):
        """Uniform force and moment per unit length on some (default all) elements.

        Dead loads keep their inertial direction; follower loads are given in the reference
        configuration and turn with the section.
        """
        load = np.concatenate([np.asarray(force, float), np.asarray(moment, float)])
        if load.shape != (6,) or not np.all(np.isfinite(load)):
            raise ValueError("distributed force and moment must be finite 3-vectors")
        target = self.follower_load if follower else self.dead_load
        target[slice(None) if elements is None else elements] += load

    def _gather(self, a):
        return np.ascontiguousarray(np.asarray(a, float)[self.connectivity])

    def elastic_forces(self, u, c, tangent: bool = True):
        """Residual blocks (ne, 6nn) and tangent blocks (ne, 6nn, 6nn) of internal forces.

        ``tangent=False`` skips the tangent (returned with shape (ne, 0, 0)).
        """
        q = self.elastic
        g = self._gather
        return beam_elastic(
            g(u), g(c), q.h, q.dh, q.weight, q.tangent, q.frame, q.stiffness, tangent
        )

    def damping_forces(self, u, c, v, omega):
        """Structural damping residual blocks (ne, 6nn) and their velocity derivative
        (ne, 6nn, 6nn) (:func:`beam_damping`, coefficient ``damping``)."""
        q = self.elastic
        g = self._gather
        return beam_damping(
            g(u),
            g(c),
            g(v),
            g(omega),
            q.h,
            q.dh,
            q.weight,
            q.tangent,
            q.frame,
            q.stiffness,
            float(self.damping),
        )

    def inertial_forces(self, c, omega, acc, alpha, tangent: bool = True):
        """Inertial residual blocks and mass, gyroscopic and stiffness blocks.

        ``tangent=False`` skips the three matrices (returned with shape (ne, 0, 0)).
        """
        q = self.inertial
        g = self._gather
        return beam_inertial(
            g(c), g(omega), g(acc), g(alpha), q.h, q.weight, q.frame, q.mass, tangent
        )

    @property
    def loaded(self) -> bool:
        """Whether any element carries a distributed load."""
        return bool(self.dead_load.any() or self.follower_load.any())

    def distributed_forces(self, c, scale: float = 1.0):
        """Nodal equivalents of the distributed loads (times ``scale``) and their tangent."""
        if not self.loaded:
            nd = 6 * (self.order + 1)
            return np.zeros((self.n_elements, nd)), np.zeros((self.n_elements, nd, nd))
        q = self.inertial
        return beam_distributed(
            self._gather(c), q.h, q.weight, scale * self.dead_load, scale * self.follower_load
        )

    def sectional(self, u, c):
        """Points, material strains and stress resultants at the elastic Gauss points."""
        q = self.elastic
        x0 = self._gather(self.positions)
        return beam_sectional(
            self._gather(u), self._gather(c), q.h, q.dh, q.tangent, q.frame, q.stiffness, x0
        )

    def dof_map(self) -> np.ndarray:
        """Global DOF indices (ne, 6nn) of each element's residual entries."""
        return (6 * self.connectivity[:, :, None] + np.arange(6)).reshape(self.n_elements, -1)


def _joined(quadratures: list[Quadrature]) -> Quadrature:
    """One Quadrature over the elements of several (same shape functions and points)."""
    first = quadratures[0]
    if any(q.h.shape != first.h.shape or not np.array_equal(q.h, first.h) for q in quadratures):
        raise ValueError("beams joined in a batch need the same shape functions and points")

    def cat(name):
        return np.ascontiguousarray(np.concatenate([getattr(q, name) for q in quadratures]))

    fields = ("dh", "weight", "tangent", "frame", "stiffness", "mass")
    return Quadrature(h=first.h, **{name: cat(name) for name in fields})


@dataclass(frozen=True)
class BeamBatch:
    """Several beams of one order and quadrature whose elements are evaluated together.

    One kernel call covers every element of the batch (instead of one call per beam);
    ``parts`` are the element slices of each beam in the stacked blocks. The batch copies
    the beams' reference data: build it again after changing a beam's elements.
    """

    beams: tuple  # indices of the beams, in the caller's list
    parts: tuple  # slice of each beam's elements in the batch
    connectivity: np.ndarray  # (ne, nn) of all elements
    elastic: Quadrature
    inertial: Quadrature

    @classmethod
    def of(cls, beams: list[Beam], indices) -> BeamBatch:
        ends = np.cumsum([0] + [b.n_elements for b in beams])
        return cls(
            tuple(int(i) for i in indices),
            tuple(slice(int(lo), int(hi)) for lo, hi in zip(ends[:-1], ends[1:], strict=True)),
            np.ascontiguousarray(np.concatenate([b.connectivity for b in beams])),
            _joined([b.elastic for b in beams]),
            _joined([b.inertial for b in beams]),
        )

    @staticmethod
    def key(beam: Beam) -> tuple:
        """Beams with equal keys can share a batch."""
        return beam.order, beam.elastic.h.shape[0], beam.inertial.h.shape[0]

    def _gather(self, a):
        return np.ascontiguousarray(np.asarray(a, float)[self.connectivity])

    def elastic_forces(self, u, c, tangent: bool = True):
        """:meth:`Beam.elastic_forces` of every element of the batch."""
        q = self.elastic
        g = self._gather
        return beam_elastic(
            g(u), g(c), q.h, q.dh, q.weight, q.tangent, q.frame, q.stiffness, tangent
        )

    def dynamic_forces(self, u, c, velocity, acceleration, factors, transform, tangent=True):
        """:func:`beam_dynamic` of every element of the batch: residual and iteration-matrix
        blocks, the largest elastic and inertial residual entries. Nodal arrays are global:
        u, c (n, 3), velocity, acceleration (n, 6), transform (n, 3, 3) or (0, 3, 3)."""
        e, i = self.elastic, self.inertial
        if not transform.flags.writeable:  # one kernel signature: read-only arrays type apart
            transform = transform.copy()
        return beam_dynamic(
            self.connectivity,
            u,
            c,
            velocity,
            acceleration,
            transform,
            (e.h, e.dh, e.weight, e.tangent, e.frame, e.stiffness),
            (i.h, i.weight, i.frame, i.mass),
            factors,
            tangent,
        )

    def inertial_forces(self, c, omega, acc, alpha, tangent: bool = True):
        """:meth:`Beam.inertial_forces` of every element of the batch."""
        q = self.inertial
        g = self._gather
        return beam_inertial(
            g(c), g(omega), g(acc), g(alpha), q.h, q.weight, q.frame, q.mass, tangent
        )


def beam_batches(beams: list[Beam]) -> list[BeamBatch]:
    """The beams grouped into batches of equal :meth:`BeamBatch.key`, in first-seen order."""
    members: dict[tuple, list[int]] = {}
    for index, beam in enumerate(beams):
        members.setdefault(BeamBatch.key(beam), []).append(index)
    return [BeamBatch.of([beams[i] for i in index], index) for index in members.values()]
