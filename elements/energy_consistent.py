"""Element terms for energy-consistent time stepping: exact strain-energy gradients.

The beam residual of :func:`elements.beam.beam_elastic` tests the equations with the
interpolated virtual rotation sum_a h_a dpsi_a, which is not the exact variation of the
relatively interpolated rotation R(xi) = R1 R(sum_a h_a r_a) (Crisfield & Jelenić 1999).
An energy-consistent scheme needs the exact gradient of the discrete strain energy

    U_e = 1/2 sum_g w_g [e; k] . Q C* Q^T [e; k],   e = x' - R t0,  k = axial(R' R^T)

with respect to the nodal increments u_b <- u_b + du_b, c_b <- dpsi_b (+) c_b. With the
spatial variations of the section rotation and curvature dphi = sum_b Phi_b dpsi_b,
dk = sum_b K_b dpsi_b (the exact ones used by the beam tangent, docs/theory/beam.md (B8),
(B9)) and
[N; M] = Q C* Q^T [e; k] (Bauchau, Flexible Multibody Dynamics, 2011, eq. 16.36):

    dU_e = sum_g w_g [N . (du' - dphi x x') + M . (dk - dphi x k)]

so that (docs/theory/energy_decaying.md, eq. ED-7)

    dU_e/du_b   = sum_g w_g h_b' N
    dU_e/dpsi_b = sum_g w_g [Phi_b^T (N x x' + M x k) + K_b^T M].

Where the relative rotations inside an element vanish, Phi_b -> h_b I and K_b -> h_b' I
(plus k~ terms) and this gradient coincides with the residual of beam_elastic.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from elements.beam import (
    interpolated_rotation,
    relative_rotations,
    rotate_6x6,
    rotation_work,
)
from elements.linalg import matvec_into
from elements.rotation import rotation_tensor_into

_JIT = {"cache": True}


@njit(**_JIT)
def beam_strain_energy_gradient(u, c, h, dh, w, t0, r0, cstar):
    """Strain energy (ne,) and its exact gradient (ne, 6nn) of a batch of beam elements.

    Arguments as :func:`elements.beam.beam_elastic` (the elastic quadrature). The gradient
    is node-major, each node [dU/du; dU/dpsi] for spatial rotation increments (eq. ED-7).
    """
    ne, nn = u.shape[0], u.shape[1]
    ng = h.shape[0]
    nd = 6 * nn
    energy = np.zeros(ne)
    grad = np.zeros((ne, nd))
    rot, k, dphi, dk, mats, vecs = rotation_work(nn)
    r1 = np.empty((3, 3))
    xp, rt0, spin = np.empty(3), np.empty(3), np.empty(3)
    strain, force = np.empty(6), np.empty(6)
    cs, work6, q = np.empty((6, 6)), np.empty((6, 6)), np.empty((3, 3))
    for el in range(ne):
        rel, t = relative_rotations(c[el])
        rotation_tensor_into(c[el, 0], r1)
        for g in range(ng):
            hg = h[g]
            dg = dh[el, g]
            interpolated_rotation(r1, rel, t, hg, dg, np.int64(2), rot, k, dphi, dk, mats, vecs)
            for i in range(3):
                acc = t0[el, g, i]
                for a in range(nn):
                    acc += dg[a] * u[el, a, i]
                xp[i] = acc
            matvec_into(rot, t0[el, g], rt0)
            for i in range(3):
                strain[i] = xp[i] - rt0[i]
                strain[3 + i] = k[i]
            for i in range(3):  # Q = R R0
                for j in range(3):
                    q[i, j] = rot[i, 0] * r0[el, g, 0, j]
                    q[i, j] += rot[i, 1] * r0[el, g, 1, j] + rot[i, 2] * r0[el, g, 2, j]
            rotate_6x6(q, cstar[el, g], cs, work6)
            matvec_into(cs, strain, force)
            wg = w[el, g]
            acc = 0.0
            for i in range(6):
                acc += strain[i] * force[i]
            energy[el] += 0.5 * wg * acc
            # N x x' + M x k (FMD 16.36 varied; eq. ED-7)
            for i in range(3):
                i1, i2 = (i + 1) % 3, (i + 2) % 3
                spin[i] = (
                    force[i1] * xp[i2]
                    - force[i2] * xp[i1]
                    + force[3 + i1] * k[i2]
                    - force[3 + i2] * k[i1]
                )
            for b in range(nn):
                ib = 6 * b
                for i in range(3):
                    grad[el, ib + i] += wg * dg[b] * force[i]
                for j in range(3):
                    acc = 0.0
                    for m in range(3):
                        acc += dphi[b, m, j] * spin[m] + dk[b, m, j] * force[3 + m]
                    grad[el, ib + 3 + j] += wg * acc
    return energy, grad


def strain_energy_gradient(beam, u, c):
    """Per-element strain energy (ne,) and exact gradient (ne, 6nn) of an
    :class:`elements.beam.Beam` at nodal displacements u and WM parameters c (n_nodes, 3)."""
    q = beam.elastic
    conn = beam.connectivity
    u_el = np.ascontiguousarray(np.asarray(u, float)[conn])
    c_el = np.ascontiguousarray(np.asarray(c, float)[conn])
    return beam_strain_energy_gradient(
        u_el, c_el, q.h, q.dh, q.weight, q.tangent, q.frame, q.stiffness
    )


@njit(**_JIT)
def beam_material_strains(u, c, h, dh, t0, r0, with_matrix=True):
    """Material strains and their exact strain-displacement matrix at the Gauss points.

    strain* = [Q^T x' - i1; Q^T k] (FMD 16.36) (ne, ng, 6) and, with ``with_matrix``,
    B* (ne, ng, 6, 6nn) with d strain* = B* [du_b; dpsi_b] for u_b <- u_b + du_b,
    c_b <- dpsi_b (+) c_b (eq. ED-7):

        d Gamma* = Q^T (du' + x'~ dphi),     d K* = Q^T (dk + k~ dphi)

    with dphi = sum_b Phi_b dpsi_b, dk = sum_b K_b dpsi_b the exact variations of the
    interpolated rotation. Arguments as :func:`elements.beam.beam_elastic`.
    """
    ne, nn = u.shape[0], u.shape[1]
    ng = h.shape[0]
    nd = 6 * nn
    strains = np.zeros((ne, ng, 6))
    bmat = np.zeros((ne, ng, 6, nd)) if with_matrix else np.zeros((ne, ng, 6, 0))
    rot, k, dphi, dk, mats, vecs = rotation_work(nn)
    r1 = np.empty((3, 3))
    q = np.empty((3, 3))
    xp = np.empty(3)
    qx, qk = np.empty((3, 3)), np.empty((3, 3))  # Q^T x'~ and Q^T k~
    level = 2 if with_matrix else 0
    for el in range(ne):
        rel, t = relative_rotations(c[el])
        rotation_tensor_into(c[el, 0], r1)
        for g in range(ng):
            hg = h[g]
            dg = dh[el, g]
            interpolated_rotation(r1, rel, t, hg, dg, level, rot, k, dphi, dk, mats, vecs)
            for i in range(3):
                acc = t0[el, g, i]
                for a in range(nn):
                    acc += dg[a] * u[el, a, i]
                xp[i] = acc
            for i in range(3):  # Q = R R0
                for j in range(3):
                    q[i, j] = (
                        rot[i, 0] * r0[el, g, 0, j]
                        + rot[i, 1] * r0[el, g, 1, j]
                        + rot[i, 2] * r0[el, g, 2, j]
                    )
            for i in range(3):
                strains[el, g, i] = q[0, i] * xp[0] + q[1, i] * xp[1] + q[2, i] * xp[2]
                strains[el, g, 3 + i] = q[0, i] * k[0] + q[1, i] * k[1] + q[2, i] * k[2]
            strains[el, g, 0] -= 1.0
            if not with_matrix:
                continue
            for i in range(3):  # rows of Q^T times a~: (Q^T a~)[i, :] = (q[:, i] x ...)
                qi0, qi1, qi2 = q[0, i], q[1, i], q[2, i]
                # (Q^T a~)[i, j] = sum_m q[m, i] (a~)[m, j]; a~ = [[0,-a2,a1],[a2,0,-a0],[-a1,a0,0]]
                qx[i, 0] = qi1 * xp[2] - qi2 * xp[1]
                qx[i, 1] = qi2 * xp[0] - qi0 * xp[2]
                qx[i, 2] = qi0 * xp[1] - qi1 * xp[0]
                qk[i, 0] = qi1 * k[2] - qi2 * k[1]
                qk[i, 1] = qi2 * k[0] - qi0 * k[2]
                qk[i, 2] = qi0 * k[1] - qi1 * k[0]
            for b in range(nn):
                ib = 6 * b
                for i in range(3):
                    for j in range(3):
                        bmat[el, g, i, ib + j] = q[j, i] * dg[b]
                        a_x = 0.0
                        a_k = 0.0
                        for m in range(3):
                            a_x += qx[i, m] * dphi[b, m, j]
                            a_k += q[m, i] * dk[b, m, j] + qk[i, m] * dphi[b, m, j]
                        bmat[el, g, i, ib + 3 + j] = a_x
                        bmat[el, g, 3 + i, ib + 3 + j] = a_k
    return strains, bmat


def material_strains(beam, u, c, with_matrix: bool = True):
    """:func:`beam_material_strains` of an :class:`elements.beam.Beam` (elastic points)."""
    q = beam.elastic
    conn = beam.connectivity
    u_el = np.ascontiguousarray(np.asarray(u, float)[conn])
    c_el = np.ascontiguousarray(np.asarray(c, float)[conn])
    return beam_material_strains(u_el, c_el, q.h, q.dh, q.tangent, q.frame, with_matrix)
