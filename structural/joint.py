"""Longitudinal joints: two rigid end plates joined by compression-only springs
across the contact zone and one tension-only bolt spring.

For plates at the segment ends A and B with rotations ``thA, thB`` the
kinematics are exact: with ``psi = phi_j + (thA + thB)/2`` the opening at
depth ``z`` is ``delta0 - z * rho`` where ``delta0 = (uB - uA) . a1(psi)`` and
``rho = 2 sin((thB - thA)/2)``; the slip ``(uB - uA) . a2(psi)`` meets a
linear shear spring. Compression springs crush (perfectly plastic) at the
lining strength times their area; the bolt yields at its yield force. A
joint is a hinge once its rotational stiffness at constant axial force has
dropped below 2 % of the closed joint's: the compression zone has crushed
down to one line of springs (plastic hinge) or the joint rocks on its edge
with the bolt yielded or slack.

Examples
--------
>>> import numpy as np
>>> from cavein.structural.config import RingConfig
>>> from cavein.structural.mesh import RingMesh
>>> cfg = RingConfig()
>>> joints = JointSprings(RingMesh.build(cfg), cfg)
>>> joints.z.size, round(float(joints.z.max()) * 1e3, 2)
(6, 1.75)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from cavein.structural.config import RingConfig
from cavein.structural.mesh import RingMesh


@dataclass
class JointState:
    closure: np.ndarray
    bolt_set: np.ndarray
    crushed: np.ndarray


@dataclass
class JointEvaluation:
    residual: np.ndarray
    tangent: sparse.csr_matrix
    axial: np.ndarray
    moment: np.ndarray
    rotation: np.ndarray
    hinge: np.ndarray
    crushed: np.ndarray
    state: JointState


def spring_forces(delta, closure, k, crush):
    """Compression-only springs: force (tension positive), tangent, new plastic closure."""
    e = delta - closure
    active = e <= 0.0
    trial = np.where(active, k * e, 0.0)
    crushing = trial < -crush
    force = np.where(crushing, -crush, trial)
    stiff = np.where(active & ~crushing, k, 0.0)
    new_closure = np.where(crushing, delta + crush / k, closure)
    return force, stiff, new_closure, crushing


def bolt_forces(delta, bolt_set, k, yield_force):
    """Tension-only bolt: force, tangent, new plastic elongation."""
    e = delta - bolt_set
    active = e >= 0.0
    trial = np.where(active, k * e, 0.0)
    yielding = trial > yield_force
    force = np.where(yielding, yield_force, trial)
    stiff = np.where(active & ~yielding, k, 0.0)
    new_set = np.where(yielding & (k > 0), delta - yield_force / np.where(k > 0, k, 1.0), bolt_set)
    return force, stiff, new_set


class JointSprings:
    """All spring joints of the ring."""

    def __init__(self, mesh: RingMesh, config: RingConfig) -> None:
        j, g = config.joints, config.geometry
        n = int(j.compression_springs)
        if not j.contact_height <= g.thickness:
            raise ValueError(f"joints.contact_height must be in (0, thickness = {g.thickness}] m, "
                             f"got {j.contact_height}")
        if not abs(j.bolt_position) < g.thickness / 2:
            raise ValueError(f"joints.bolt_position must lie inside the section (|z| < {g.thickness / 2} m), "
                             f"got {j.bolt_position}")
        h = j.contact_height
        self.z = -h / 2 + (np.arange(n) + 0.5) * h / n
        area = h / n * g.width
        self.k = np.full(n, j.contact_stiffness * area)
        self.crush = np.full(n, config.lining.compressive_strength * area)
        self.z_bolt = j.bolt_position
        self.k_bolt = j.bolt_stiffness
        self.bolt_yield = j.bolt_yield
        self.k_shear = j.shear_stiffness
        self.rotational_stiffness = float(self.k @ self.z ** 2)
        self.pairs = mesh.joint_pairs
        self.phi = -np.radians(mesh.joint_angles)
        self.angles = mesh.joint_angles
        self.n_dofs = mesh.n_dofs
        idx = np.hstack([3 * self.pairs[:, [0]] + np.arange(3), 3 * self.pairs[:, [1]] + np.arange(3)])
        self.dofs = idx

    def initial_state(self) -> JointState:
        nj = self.pairs.shape[0]
        return JointState(np.zeros((nj, self.z.size)), np.zeros(nj), np.zeros((nj, self.z.size), bool))

    def local(self, q):
        """Opening at the centre, rotation measure, slip and their derivatives for
        joint dof vectors ``q`` of shape (nj, 6): [uAx, uAy, thA, uBx, uBy, thB]."""
        du = q[:, 3:5] - q[:, 0:2]
        psi = self.phi + 0.5 * (q[:, 2] + q[:, 5])
        dth = q[:, 5] - q[:, 2]
        a1 = np.stack([np.cos(psi), np.sin(psi)], axis=1)
        a2 = np.stack([-np.sin(psi), np.cos(psi)], axis=1)
        d0 = np.einsum("ij,ij->i", du, a1)
        slip = np.einsum("ij,ij->i", du, a2)
        rho = 2 * np.sin(0.5 * dth)
        nj = q.shape[0]
        g_d0 = np.zeros((nj, 6)); g_s = np.zeros((nj, 6)); g_r = np.zeros((nj, 6))
        g_d0[:, 0:2], g_d0[:, 3:5] = -a1, a1
        g_d0[:, 2] = g_d0[:, 5] = 0.5 * slip
        g_s[:, 0:2], g_s[:, 3:5] = -a2, a2
        g_s[:, 2] = g_s[:, 5] = -0.5 * d0
        c = np.cos(0.5 * dth)
        g_r[:, 2], g_r[:, 5] = -c, c
        h_d0 = np.zeros((nj, 6, 6)); h_s = np.zeros((nj, 6, 6)); h_r = np.zeros((nj, 6, 6))
        for t in (2, 5):
            for comp in range(2):
                for (node, sign) in ((0, -1.0), (3, 1.0)):
                    h_d0[:, node + comp, t] = h_d0[:, t, node + comp] = 0.5 * sign * a2[:, comp]
                    h_s[:, node + comp, t] = h_s[:, t, node + comp] = -0.5 * sign * a1[:, comp]
            for t2 in (2, 5):
                h_d0[:, t, t2] = -0.25 * d0
                h_s[:, t, t2] = -0.25 * slip
        sn = 0.5 * np.sin(0.5 * dth)
        h_r[:, 2, 2] = h_r[:, 5, 5] = -sn
        h_r[:, 2, 5] = h_r[:, 5, 2] = sn
        return d0, rho, slip, (g_d0, g_r, g_s), (h_d0, h_r, h_s)

    def evaluate(self, u, state: JointState) -> JointEvaluation:
        q = u[self.dofs]
        d0, rho, slip, (g_d0, g_r, g_s), (h_d0, h_r, h_s) = self.local(q)
        delta = d0[:, None] - self.z[None, :] * rho[:, None]
        f, k, closure, crushing = spring_forces(delta, state.closure, self.k, self.crush)
        db = d0 - self.z_bolt * rho
        fb, kb, bolt_set = bolt_forces(db, state.bolt_set, self.k_bolt, self.bolt_yield)
        fn = f.sum(axis=1) + fb
        fm = f @ self.z + fb * self.z_bolt
        shear = self.k_shear * slip
        res = fn[:, None] * g_d0 - fm[:, None] * g_r + shear[:, None] * g_s
        k0 = k.sum(axis=1) + kb
        k1 = k @ self.z + kb * self.z_bolt
        k2 = k @ self.z ** 2 + kb * self.z_bolt ** 2
        outer = lambda a, b: np.einsum("ni,nj->nij", a, b)
        kmat = (k0[:, None, None] * outer(g_d0, g_d0)
                - k1[:, None, None] * (outer(g_d0, g_r) + outer(g_r, g_d0))
                + k2[:, None, None] * outer(g_r, g_r)
                + fn[:, None, None] * h_d0 - fm[:, None, None] * h_r
                + self.k_shear * outer(g_s, g_s) + shear[:, None, None] * h_s)
        residual = np.zeros(self.n_dofs)
        np.add.at(residual, self.dofs, res)
        rows = np.repeat(self.dofs[:, :, None], 6, axis=2)
        cols = np.repeat(self.dofs[:, None, :], 6, axis=1)
        tangent = sparse.csr_matrix((kmat.ravel(), (rows.ravel(), cols.ravel())),
                                    shape=(self.n_dofs, self.n_dofs))
        crushed = state.crushed | crushing
        # rotational stiffness at constant axial force: zero once the contact is a
        # single line (rocking about an edge, or what is left after crushing)
        condensed = k2 - np.where(k0 > 0, k1 ** 2 / np.where(k0 > 0, k0, 1.0), 0.0)
        hinge = condensed < 0.02 * self.rotational_stiffness
        return JointEvaluation(residual, tangent, -fn, -fm, rho, hinge, crushed.any(axis=1),
                               JointState(closure, bolt_set, crushed))
