"""Geometrically exact, shear-deformable planar beam (Reissner/Simo-type, the
planar counterpart of a Hughes-Liu beam with section integration) assembled by
scikit-fem on the arc-length mesh.

With the director angle ``phi = phi0 + theta`` and ``a1 = (cos phi, sin phi)``,
``a2 = (-sin phi, cos phi)`` (outward normal for the clockwise ring), the
strains of the current centre-line tangent ``r' = X' + u'`` are
``eps = r'.a1 - |X'|``, ``gamma = r'.a2`` and ``kappa = theta'``: exact for
any rotation. Membrane, shear and bending are all integrated at one point per
element (reduced integration against locking of the curved ring).

Examples
--------
>>> import numpy as np
>>> from cavein.structural.config import RingConfig, Lining
>>> from cavein.structural.mesh import RingMesh
>>> from cavein.structural.section import make_section
>>> cfg = RingConfig(lining=Lining(section="elastic"))
>>> mesh = RingMesh.build(cfg)
>>> beam = SegmentBeam(mesh, make_section(cfg.lining, cfg.geometry))
>>> u = np.zeros(mesh.n_dofs)
>>> c, s = np.cos(0.3), np.sin(0.3)
>>> X = mesh.node_xy
>>> u[0::3], u[1::3], u[2::3] = c * X[0] - s * X[1] - X[0], s * X[0] + c * X[1] - X[1], 0.3
>>> float(np.abs(beam.evaluate(u, beam.initial_state()).residual).max()) < 1e-9
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse
from skfem import BilinearForm, LinearForm

from cavein.structural.mesh import RingMesh
from cavein.structural.section import SectionResponse, SectionState


@LinearForm
def _internal_work(v, w):
    dvx, dvy, vt, dvt = v.grad[0][0], v.grad[1][0], v.value[2], v.grad[2][0]
    d_eps = dvx * w["a1x"] + dvy * w["a1y"] + w["gam"] * vt
    d_gam = dvx * w["a2x"] + dvy * w["a2y"] - w["stretch"] * vt
    return w["N"] * d_eps + w["V"] * d_gam + w["M"] * dvt


_PARTS: dict = {}


def _parts(f):
    # the basis functions are the same objects at every assembly: stack their
    # (ux', uy', theta, theta') once, as plain arrays
    hit = _PARTS.get(id(f))
    if hit is not None and hit[0] is f:
        return hit[1]
    g, val = np.asarray(f.grad), np.asarray(f.value)
    out = np.stack([g[0, 0], g[1, 0], val[2], g[2, 0]])
    _PARTS[id(f)] = (f, out)
    return out


@BilinearForm
def _tangent(u, v, w):
    # (ux', uy', theta, theta') of trial and test, coupled by the 4 x 4 tangent
    # coefficients C built per element in tangent_coefficients
    return np.einsum("aeq,abeq,beq->eq", _parts(v), np.asarray(w["C"]), _parts(u))


def tangent_coefficients(k, resp, V, ga):
    """Material (B^T D B) plus geometric (N, V times the second variation of the
    strains) coefficients of the consistent tangent, shape (4, 4, elements, 1)."""
    col = lambda a: np.asarray(a)[:, None]
    zero = np.zeros_like(k["a1x"])
    one = np.ones_like(zero)
    # rows: eps, gamma, kappa as linear maps of (ux', uy', theta, theta')
    B = np.array([[k["a1x"], k["a1y"], k["gam"], zero],
                  [k["a2x"], k["a2y"], -k["stretch"], zero],
                  [zero, zero, zero, one]])
    dnn, dnm, dmm = col(resp.d_nn), col(resp.d_nm), col(resp.d_mm)
    D = np.array([[dnn, zero, dnm], [zero, ga * one, zero], [dnm, zero, dmm]])
    C = np.einsum("iaeq,ijeq,jbeq->abeq", B, D, B)
    N = col(resp.axial)
    side = [N * k["a2x"] - V * k["a1x"], N * k["a2y"] - V * k["a1y"]]
    for c in range(2):
        C[c, 2] += side[c]
        C[2, c] += side[c]
    C[2, 2] += -N * k["stretch"] - V * k["gam"]
    return C


@dataclass
class BeamEvaluation:
    """Internal force vector, tangent and section response at a displacement."""

    residual: np.ndarray
    tangent: sparse.csr_matrix
    response: SectionResponse
    shear: np.ndarray
    strain: np.ndarray
    curvature: np.ndarray


class SegmentBeam:
    """All segment elements of the ring (the joints are elsewhere)."""

    def __init__(self, mesh: RingMesh, section) -> None:
        self.mesh = mesh
        self.section = section
        xy = mesh.node_xy
        i, j = mesh.elements
        ds = mesh.node_s[j] - mesh.node_s[i]
        chord = (xy[:, j] - xy[:, i]) / ds
        self.reference_stretch = np.linalg.norm(chord, axis=0)[:, None]
        self.phi0 = np.arctan2(chord[1], chord[0])[:, None]

    def initial_state(self) -> SectionState:
        return self.section.initial_state(self.mesh.n_elements)

    def kinematics(self, u: np.ndarray):
        w = self.mesh.basis.interpolate(u)
        rx = self.reference_stretch * np.cos(self.phi0) + w.grad[0][0]
        ry = self.reference_stretch * np.sin(self.phi0) + w.grad[1][0]
        phi = self.phi0 + w.value[2]
        c, s = np.cos(phi), np.sin(phi)
        stretch = rx * c + ry * s
        gam = -rx * s + ry * c
        return dict(a1x=c, a1y=s, a2x=-s, a2y=c, stretch=stretch, gam=gam,
                    eps=stretch - self.reference_stretch, kappa=w.grad[2][0])

    def evaluate(self, u: np.ndarray, state: SectionState, secant: bool = False) -> BeamEvaluation:
        k = self.kinematics(u)
        resp = self.section.response(k["eps"][:, 0], k["kappa"][:, 0], state, secant)
        V = self.section.ga * k["gam"]
        col = lambda a: np.asarray(a)[:, None]
        fields = dict(a1x=k["a1x"], a1y=k["a1y"], a2x=k["a2x"], a2y=k["a2y"],
                      stretch=k["stretch"], gam=k["gam"], N=col(resp.axial), V=V,
                      M=col(resp.moment))
        basis = self.mesh.basis
        residual = _internal_work.assemble(basis, **fields)
        tangent = _tangent.assemble(basis, C=tangent_coefficients(k, resp, V, self.section.ga))
        return BeamEvaluation(residual, tangent, resp, V[:, 0], k["eps"][:, 0], k["kappa"][:, 0])
