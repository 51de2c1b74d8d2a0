"""Stability of a converged equilibrium: is the tangent still positive definite?

Loss of positive definiteness of the tangent stiffness is where a static path
loses stability (a limit or bifurcation point); a ring that is a mechanism
(hinges and no bedding to hold it) has a zero eigenvalue. The check here is
the lowest eigenvalue ``omega^2`` of ``K_sym x = omega^2 M x`` (the symmetric
part of the reduced tangent, the follower load's small skew part left out;
``M`` the consistent mass), reported as ``sign(omega^2) |omega| / omega_2``
against the free ring's lowest bending frequency ``omega_2``
(:func:`cavein.structural.dynamic.lowest_bending_frequency`). Using the mass as
the metric makes the number independent of units and of the mix of
translations and rotations among the unknowns.

Examples
--------
>>> import numpy as np
>>> from cavein.structural.config import RingConfig, Joints, Soil, Lining
>>> from cavein.structural.model import LoadLevel, RingModel
>>> model = RingModel(RingConfig(joints=Joints(model="rigid"), soil=Soil(springs=False),
...                              lining=Lining(section="elastic")))
>>> ev = model.evaluate(np.zeros(model.mesh.n_dofs), model.initial_state(),
...                     LoadLevel.uniform(0.0), LoadLevel.uniform(0.0), 0.0)
>>> 0.1 < lowest_frequency_ratio(model, ev) < 1.0     # clamped at one node, it swings below omega_2
True
"""
from __future__ import annotations

import numpy as np
from scipy.linalg import eigh

from cavein.structural.dynamic import lowest_bending_frequency, mass_matrix


def lowest_frequency_ratio(model, ev, mass=None) -> float:
    """Signed lowest eigenfrequency of the tangent at ``ev`` over ``omega_2`` (negative: unstable)."""
    M = (mass if mass is not None else mass_matrix(model)).toarray()
    K = ev.tangent.toarray()
    K = 0.5 * (K + K.T)
    w2 = float(eigh(K, M, eigvals_only=True, subset_by_index=[0, 0])[0])
    return float(np.sign(w2) * np.sqrt(abs(w2)) / lowest_bending_frequency(model))
