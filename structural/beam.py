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
>>> from structural.config import RingConfig, Lining
>>> from structural.mesh import RingMesh
>>> from structural.section import make_section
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

from structural.mesh import RingMesh
from structural.section import SectionResponse, SectionState


@LinearForm
def _internal_work(v, w):
    dvx, dvy, vt, dvt = v.grad[0][0], v.grad[1][0], v.value[2], v.grad[2][0]
    d_eps = dvx * w["a1x"] + dvy * w["a1y"] + w["gam"] * vt
    d_gam = dvx * w["a2x"] + dvy * w["a2y"] - w["stretch"] * vt
    return w["N"] * d_eps + w["V"] * d_gam + w["M"] * dvt


def _parts(f):
    # plain arrays: DiscreteField arithmetic wraps every intermediate result
    g, val = np.asarray(f.grad), np.asarray(f.value)
    return g[0, 0], g[1, 0], val[2], g[2, 0]


@BilinearForm
def _tangent(u, v, w):
    dux, duy, ut, dut = _parts(u)
    dvx, dvy, vt, dvt = _parts(v)
    w = {k: np.asarray(w[k]) for k in ("a1x", "a1y", "a2x", "a2y", "gam", "stretch",
                                       "Dnn", "Dnm", "Dmm", "GA", "N", "V")}
    a1x, a1y, a2x, a2y = w["a1x"], w["a1y"], w["a2x"], w["a2y"]
    ua1, ua2 = dux * a1x + duy * a1y, dux * a2x + duy * a2y
    va1, va2 = dvx * a1x + dvy * a1y, dvx * a2x + dvy * a2y
    be_u = ua1 + w["gam"] * ut
    bg_u = ua2 - w["stretch"] * ut
    be_v = va1 + w["gam"] * vt
    bg_v = va2 - w["stretch"] * vt
    material = (be_v * (w["Dnn"] * be_u + w["Dnm"] * dut) + bg_v * w["GA"] * bg_u
                + dvt * (w["Dnm"] * be_u + w["Dmm"] * dut))
    geometric = (w["N"] * (va2 * ut + ua2 * vt - w["stretch"] * vt * ut)
                 - w["V"] * (va1 * ut + ua1 * vt + w["gam"] * vt * ut))
    return material + geometric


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
        tangent = _tangent.assemble(basis, Dnn=col(resp.d_nn), Dnm=col(resp.d_nm),
                                    Dmm=col(resp.d_mm),
                                    GA=np.full_like(V, self.section.ga), **fields)
        return BeamEvaluation(residual, tangent, resp, V[:, 0], k["eps"][:, 0], k["kappa"][:, 0])
