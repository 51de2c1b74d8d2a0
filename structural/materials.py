"""Uniaxial laws of the section layers: crushing lining and elasto-plastic steel.

Both are written in total form against committed history, so a Newton
iteration can re-evaluate them freely and only a converged step moves the
history on (see ``commit`` in :mod:`cavein.structural.section`).

Examples
--------
>>> import numpy as np
>>> law = ConcreteLaw(strength=1.1e6, modulus=0.71e9)
>>> s, _, _ = law.stress(np.array([-law.peak_strain]), np.zeros(1))
>>> round(float(s[0]) / 1e6, 3)
-1.1
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ConcreteLaw:
    """Lining (gypsum/concrete): parabola to the strength, linear softening to a
    residual in compression, with secant unloading (to the origin) so crushing
    is remembered through the most compressive strain reached; in tension a
    smooth cap at the small tensile strength, without memory.
    """

    strength: float
    modulus: float
    tensile_ratio: float = 0.1
    residual_ratio: float = 0.2
    ultimate_ratio: float = 2.0

    @property
    def peak_strain(self) -> float:
        # a parabola with initial slope E peaks at 2 fc / E
        return 2.0 * self.strength / self.modulus

    def _compression(self, e):
        """Envelope for e <= 0 (stress <= 0) and its slope."""
        fc, e0 = self.strength, self.peak_strain
        eu = self.ultimate_ratio * e0
        fr = self.residual_ratio * fc
        x = -e
        s = np.empty_like(e)
        d = np.empty_like(e)
        pre = x <= e0
        eta = x[pre] / e0
        s[pre] = -fc * (2 * eta - eta ** 2)
        d[pre] = fc * (2 - 2 * eta) / e0
        soft = (~pre) & (x <= eu)
        slope = (fc - fr) / (eu - e0)
        s[soft] = -(fc - slope * (x[soft] - e0))
        d[soft] = -slope
        res = x > eu
        s[res] = -fr
        d[res] = 0.0
        return s, d

    def _tension(self, e):
        """Tension, history-free: ``ft tanh(E e / ft)``, smooth so cracking never
        switches branch inside a Newton iteration; cracks close on unloading."""
        ft = self.tensile_ratio * self.strength
        if ft <= 0:
            return np.zeros_like(e), np.zeros_like(e)
        x = self.modulus * e / ft
        return ft * np.tanh(x), self.modulus / np.cosh(np.minimum(x, 300.0)) ** 2

    def stress(self, e, e_min, secant: bool = False):
        """Stress, tangent and updated most compressive strain for strain ``e``
        given the committed one ``e_min <= 0``. With ``secant`` the slope returned is
        the secant ``sigma / e`` (always >= 0), for a robust fallback iteration."""
        e = np.asarray(e, dtype=float)
        s = np.empty_like(e)
        d = np.empty_like(e)
        new_min = np.minimum(e_min, np.minimum(e, 0.0))
        comp = e < 0
        env = comp & (e <= e_min)
        s[env], d[env] = self._compression(e[env])
        sec = comp & ~env
        ref, _ = self._compression(np.minimum(e_min[sec], -1e-30))
        k = np.where(e_min[sec] < 0, ref / np.minimum(e_min[sec], -1e-30), self.modulus)
        s[sec] = k * e[sec]
        d[sec] = k
        ten = ~comp
        s[ten], d[ten] = self._tension(e[ten])
        if secant:
            nz = np.abs(e) > 1e-14
            d = np.where(nz, s / np.where(nz, e, 1.0), self.modulus)
        return s, d, new_min

    def crushed(self, e_min):
        """True where the compressive strain has passed the peak."""
        return e_min < -self.peak_strain


@dataclass(frozen=True)
class SteelLaw:
    """Bilinear elasto-plastic steel with linear kinematic hardening."""

    modulus: float
    yield_stress: float
    hardening_ratio: float = 0.01

    def stress(self, e, e_plastic):
        """Stress, tangent and updated plastic strain for total strain ``e``."""
        E = self.modulus
        H = self.hardening_ratio * E / (1.0 - self.hardening_ratio)
        trial = E * (np.asarray(e) - e_plastic)
        xi = trial - H * e_plastic
        f = np.abs(xi) - self.yield_stress
        yielding = f > 0
        dg = np.where(yielding, f / (E + H), 0.0)
        ep = e_plastic + np.sign(xi) * dg
        s = E * (e - ep)
        d = np.where(yielding, E * H / (E + H), E)
        return s, d, ep
