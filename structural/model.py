"""The assembled ring: segments, joints, soil springs, loads and supports.

Unknowns are the nodal ``ux, uy, theta`` (m, m, rad). Rigid joints merge
the two end nodes of adjacent segments (the closed ring is tied by hand);
spring joints keep them apart. Rigid-body motion is removed by supports
that carry no load when the loads balance: without soil springs the node
nearest ``support_deg`` is clamped (a statically determinate support of the
closed ring); with soil springs, which carry any imbalance of the given
pressures, only the node's ``ux`` is fixed against a spin (tangential at the
invert or the crown, the intended support places).

Examples
--------
>>> import numpy as np
>>> from cavein.structural.config import RingConfig
>>> model = RingModel(RingConfig())
>>> ev = model.evaluate(np.zeros(model.mesh.n_dofs), model.initial_state(),
...                     LoadLevel.uniform(0.0), LoadLevel.uniform(1e3), 0.0)
>>> float(np.abs(ev.residual).max()) < 1e-9
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from cavein.structural.beam import BeamEvaluation, SegmentBeam
from cavein.structural.config import RingConfig
from cavein.structural.joint import JointEvaluation, JointSprings, JointState
from cavein.structural.mesh import RingMesh
from cavein.structural.pressure import PressureLoad
from cavein.structural.section import SectionState, make_section
from cavein.structural.soil import SoilSprings


@dataclass
class LoadLevel:
    """Sector earth pressures and pore pressures (Pa, 12 values each), the sector bedding
    factors (0 to 1) and optional extra nodal forces (N).

    Pressures are interpolated between two levels, and so is the bedding: the soil behind a
    sector goes (or comes back) as the moment's load is applied, from the last moment's
    equilibrium, as the strata between two key moments lose it.
    """

    pressure: np.ndarray
    nodal: np.ndarray | None = None
    water: np.ndarray | None = None
    bedding: np.ndarray | None = None

    def __post_init__(self) -> None:
        self.pressure = np.asarray(self.pressure, dtype=float)
        self.water = np.zeros(12) if self.water is None else np.asarray(self.water, dtype=float)
        self.bedding = np.ones(12) if self.bedding is None else np.asarray(self.bedding, dtype=float)

    @classmethod
    def uniform(cls, p: float) -> "LoadLevel":
        return cls(np.full(12, float(p)))

    @classmethod
    def of(cls, state, water: bool = True) -> "LoadLevel":
        """The level of a :class:`cavein.structural.loads.LoadState` (``water``: with its pore pressure)."""
        return cls(state.pressure_pa, None, state.water_pa if water else None, state.bedding)


@dataclass
class ModelState:
    section: SectionState
    joints: JointState | None


@dataclass
class Evaluation:
    residual: np.ndarray
    tangent: sparse.csr_matrix
    reference: np.ndarray
    state: ModelState
    beam: BeamEvaluation
    joints: JointEvaluation | None


class RingModel:
    """Segmental ring ready for the solvers.

    Parameters
    ----------
    config
        The ring's parameters (SI units).
    support_deg
        Angle (from the crown, clockwise) of the support node.
    supports
        ``"auto"`` as described above, or ``"symmetric"``: deformation kept
        symmetric about the vertical axis (``ux`` and ``theta`` fixed at the
        crown and the invert, ``uy`` at the right waist). For symmetric loads
        these supports carry nothing; they keep the rigid spin, itself
        unstable under dead radial load, out of buckling checks.
    """

    def __init__(self, config: RingConfig, support_deg: float = 180.0, supports: str = "auto") -> None:
        if supports not in ("auto", "symmetric"):
            raise ValueError(f"supports must be 'auto' or 'symmetric', got {supports!r}")
        self.supports = supports
        self.config = config
        self.mesh = RingMesh.build(config)
        self.section = make_section(config.lining, config.geometry)
        self.beam = SegmentBeam(self.mesh, self.section)
        self.pressure = PressureLoad(self.mesh, config)
        self.soil = (SoilSprings(self.mesh, config)
                     if config.soil.springs and config.soil.subgrade_modulus(config.geometry.outer_radius) > 0
                     else None)
        self.joints = JointSprings(self.mesh, config) if config.joints.model == "springs" else None
        self.follower = config.loading.follower
        self.gravity = config.loading.self_weight
        self.evaluations = 0
        self._build_map(support_deg)

    def _build_map(self, support_deg: float) -> None:
        mesh = self.mesh
        rep = np.arange(mesh.n_nodes)
        if self.joints is None:
            for a, b in mesh.joint_pairs:
                rep[b] = rep[a]
        joint_nodes = set(mesh.joint_pairs.ravel().tolist())
        gap = np.abs((mesh.node_angle - support_deg + 180.0) % 360.0 - 180.0)
        gap[list(joint_nodes)] += 1e3
        self.support_node = int(np.argmin(gap))
        # with soil only the spin is free: ux is tangential at the invert
        fixed_comp = (0, 1, 2) if self.soil is None else (0,)
        unique = np.unique(rep)
        index = -np.ones(mesh.n_nodes, int)
        index[unique] = np.arange(unique.size)
        full = np.arange(mesh.n_dofs)
        red = 3 * index[rep[full // 3]] + full % 3
        T = sparse.csr_matrix((np.ones(mesh.n_dofs), (full, red)), shape=(mesh.n_dofs, 3 * unique.size))
        fixed = [3 * index[rep[self.support_node]] + c for c in fixed_comp]
        if self.supports == "symmetric":
            fixed = [3 * index[rep[self.node_nearest(a)]] + c
                     for a, c in ((0.0, 0), (0.0, 2), (180.0, 0), (180.0, 2), (90.0, 1))]
        keep = np.setdiff1d(np.arange(3 * unique.size), fixed)
        self.T = T[:, keep].tocsr()
        self.TT = self.T.T.tocsr()

    @property
    def n_free(self) -> int:
        return self.T.shape[1]

    def initial_state(self) -> ModelState:
        return ModelState(self.beam.initial_state(),
                          None if self.joints is None else self.joints.initial_state())

    def evaluate(self, u, state: ModelState, base: LoadLevel, target: LoadLevel, lam: float,
                 secant: bool = False) -> Evaluation:
        """Reduced residual, tangent and d(load)/d(lam) at full displacement ``u``
        (``secant``: lining layers contribute their secant instead of tangent slope)."""
        self.evaluations += 1
        beam = self.beam.evaluate(u, state.section, secant)
        r = beam.residual.copy()
        K = beam.tangent
        jev = None
        if self.joints is not None:
            jev = self.joints.evaluate(u, state.joints)
            r += jev.residual
            K = K + jev.tangent
        bedding_change = None
        if self.soil is not None:
            # The soil goes as the load changes: the bedding moves from the base level's to
            # the target's with lam, so that a moment whose strata lost the soil behind some
            # sectors is followed from the last equilibrium instead of starting from a jump.
            fs, ks = self.soil.evaluate(u, base.bedding + lam * (target.bedding - base.bedding))
            r += fs
            K = K + ks
            if np.any(target.bedding != base.bedding):
                bedding_change, _ = self.soil.evaluate(u, target.bedding - base.bedding)
        p = base.pressure + lam * (target.pressure - base.pressure)
        dp = target.pressure - base.pressure
        pw = base.water + lam * (target.water - base.water)
        dpw = target.water - base.water
        r -= self.pressure.force(u, p, self.follower, self.gravity)
        ref = self.pressure.force(u, dp, self.follower, False)
        if self.follower:
            K = K - self.pressure.stiffness(p)
        if np.any(pw != 0.0) or np.any(dpw != 0.0):
            # pore water pushes normal to the deformed extrados whatever ``follower`` says
            r -= self.pressure.force(u, pw, True)
            ref = ref + self.pressure.force(u, dpw, True)
            K = K - self.pressure.stiffness(pw)
        for level, weight in ((base, 1.0 - lam), (target, lam)):
            if level.nodal is not None:
                r -= weight * level.nodal
        if target.nodal is not None:
            ref = ref + target.nodal
        if base.nodal is not None:
            ref = ref - base.nodal
        if bedding_change is not None:
            # d(residual)/d(lam) of the springs, as a load: r = internal - load.
            ref = ref - bedding_change
        trial = ModelState(beam.response.state, None if jev is None else jev.state)
        return Evaluation(self.TT @ r, (self.TT @ K @ self.T).tocsc(), self.TT @ ref, trial, beam, jev)

    def node_nearest(self, angle_deg: float) -> int:
        gap = np.abs((self.mesh.node_angle - angle_deg + 180.0) % 360.0 - 180.0)
        return int(np.argmin(gap))
