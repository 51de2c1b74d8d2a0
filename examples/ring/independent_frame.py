"""An independent small-displacement model of the jointed ring on Winkler springs, and the
decomposition of moment 1 of the synthetic table it gives (issue 17, point 6).

The model is a plane frame written with numpy alone: straight Euler-Bernoulli elements
(E A, E I of the gypsum rectangle) on the centre-line circle; at each joint two nodes tied by
compression-only contact springs over the contact height, a tension-only bolt and a linear
shear spring; radial Winkler springs at the nodes (compression-only with the slack fraction
of :mod:`cavein.structural.soil`, or two-sided); the sector pressures interpolated linearly and
applied radially on the outer surface as dead loads; the active sets found by iteration. It
reads the ring's constants from a :class:`cavein.structural.config.RingConfig` and shares no other
code with ``structural``. ``tests/test_ring_stiffness.py`` checks the ring against it.

Run from the repository root: ``python examples/ring/independent_frame.py`` (a few seconds):
moment 1's convergence (prototype mm) split into the uniform part, the n = 2 part and the
n = 1 part (the upward resultant of water and earth), with no, two-sided and
compression-only springs, jointed and continuous.
"""
import dataclasses
from pathlib import Path

import numpy as np

from cavein.structural.config import RingConfig  # noqa: F401  (the type Frame reads)
from cavein.structural.loads import LoadTable
from cavein.structural.soil import SLACK
from cavein.structural.tomlconfig import read_config

HERE = Path(__file__).parent

SECTORS = np.arange(0.0, 360.0, 30.0)


def _interp(values, angle):
    return np.interp(np.mod(angle, 360.0), np.append(SECTORS, 360.0), np.append(values, values[0]))


def _sector(values, angle):
    k = np.floor(np.mod(np.asarray(angle) + 15.0, 360.0) / 30.0).astype(int) % 12
    return np.asarray(values, float)[k]


class Frame:
    """Jointed ring of straight frame elements (see the module docstring). SI units."""

    def __init__(self, cfg: RingConfig, two_sided=False, elements_per_deg=0.6):
        g, lin, j = cfg.geometry, cfg.lining, cfg.joints
        self.Ro, self.R, self.b = g.outer_radius, g.centre_radius, g.width
        self.EA = lin.elastic_modulus * g.width * g.thickness
        self.EI = lin.elastic_modulus * g.width * g.thickness ** 3 / 12
        self.rigid = j.model == "rigid"
        n = j.compression_springs
        self.zs = -j.contact_height / 2 + (np.arange(n) + 0.5) * j.contact_height / n
        self.ks = np.full(n, j.contact_stiffness * j.contact_height / n * g.width)
        self.zb, self.kb, self.kshear = j.bolt_position, j.bolt_stiffness, j.shear_stiffness
        self.k_soil = cfg.soil.subgrade_modulus(g.outer_radius) if cfg.soil.springs else 0.0
        self.two_sided = two_sided
        joints = np.sort(cfg.layout.joints_deg)
        if self.rigid:
            joints = joints[:1]
        spans = np.diff(np.append(joints, joints[0] + 360.0))
        ang, starts, ends, elems = [], [], [], []
        for a0, span in zip(joints, spans):
            m = max(2, int(round(span * elements_per_deg)))
            first = len(ang)
            ang += list(a0 + np.linspace(0.0, span, m + 1))
            elems += [(first + i, first + i + 1) for i in range(m)]
            starts.append(first)
            ends.append(len(ang) - 1)
        self.ang = np.mod(np.array(ang), 360.0)
        th = np.radians(self.ang)
        self.n = np.stack([np.sin(th), np.cos(th)], 1)       # outward normal (x right, y up)
        self.t = np.stack([np.cos(th), -np.sin(th)], 1)      # clockwise tangent
        self.xy = self.R * self.n
        self.elems = np.array(elems)
        self.pairs = [(ends[k - 1], starts[k]) for k in range(len(joints))]
        self.ndof = 3 * len(ang)
        L = np.linalg.norm(self.xy[self.elems[:, 1]] - self.xy[self.elems[:, 0]], axis=1)
        self.share = np.zeros(len(ang))
        np.add.at(self.share, self.elems[:, 0], L / 2)
        np.add.at(self.share, self.elems[:, 1], L / 2)

    def node(self, angle):
        return int(np.argmin(np.abs((self.ang - angle + 180.0) % 360.0 - 180.0)))

    def _frame_stiffness(self):
        K = np.zeros((self.ndof, self.ndof))
        for a, c in self.elems:
            d = self.xy[c] - self.xy[a]
            L = np.linalg.norm(d)
            cs, sn = d / L
            k = np.zeros((6, 6))
            k[np.ix_([0, 3], [0, 3])] = self.EA / L * np.array([[1, -1], [-1, 1]])
            k[np.ix_([1, 2, 4, 5], [1, 2, 4, 5])] = self.EI / L ** 3 * np.array(
                [[12, 6 * L, -12, 6 * L], [6 * L, 4 * L * L, -6 * L, 2 * L * L],
                 [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L * L, -6 * L, 4 * L * L]])
            T = np.zeros((6, 6))
            for o in (0, 3):
                T[o:o + 2, o:o + 2] = [[cs, sn], [-sn, cs]]
                T[o + 2, o + 2] = 1.0
            dofs = [3 * a, 3 * a + 1, 3 * a + 2, 3 * c, 3 * c + 1, 3 * c + 2]
            K[np.ix_(dofs, dofs)] += T.T @ k @ T
        return K

    def _opening_row(self, A, z):
        # opening at depth z (outward) of the face pair: (uB - uA) . t - z (thB - thA)
        t = self.t[A]
        return np.array([-t[0], -t[1], z, t[0], t[1], -z])

    def load(self, pressure_pa):
        """Nodal forces of a radial pressure (Pa, inward positive) at the 12 sector angles."""
        q = _interp(pressure_pa, self.ang) * self.b * self.Ro / self.R * self.share
        f = np.zeros(self.ndof)
        f[0::3], f[1::3] = -q * self.n[:, 0], -q * self.n[:, 1]
        return f

    def solve(self, f, bedding=np.ones(12), fixed=()):
        K0 = self._frame_stiffness()
        ksoil = self.k_soil * self.b * self.Ro / self.R * self.share * _sector(bedding, self.ang)
        soil_on = np.ones(len(self.ang), bool)
        contact_on = [np.ones(self.zs.size, bool) for _ in self.pairs]
        bolt_on = [False] * len(self.pairs)
        free = np.setdiff1d(np.arange(self.ndof), np.asarray(fixed, int))
        for _ in range(100):
            K = K0.copy()
            for (A, B), con, bon in zip(self.pairs, contact_on, bolt_on):
                dofs = [3 * A, 3 * A + 1, 3 * A + 2, 3 * B, 3 * B + 1, 3 * B + 2]
                if self.rigid:
                    big = 1e6 * self.EA / self.R
                    tie = np.hstack([np.eye(3), -np.eye(3)])
                    K[np.ix_(dofs, dofs)] += big * tie.T @ tie
                    continue
                rows = [self._opening_row(A, z) for z, on in zip(self.zs, con) if on]
                kk = [k for k, on in zip(self.ks, con) if on]
                if bon:
                    rows.append(self._opening_row(A, self.zb))
                    kk.append(self.kb)
                n = self.n[A]
                rows.append(np.array([-n[0], -n[1], 0.0, n[0], n[1], 0.0]))
                kk.append(self.kshear)
                Bm = np.array(rows)
                K[np.ix_(dofs, dofs)] += Bm.T @ (np.array(kk)[:, None] * Bm)
            kn = ksoil * (1.0 if self.two_sided else np.where(soil_on, 1.0, SLACK))
            for c1 in range(2):
                for c2 in range(2):
                    idx = 3 * np.arange(kn.size)
                    K[idx + c1, idx + c2] += kn * self.n[:, c1] * self.n[:, c2]
            u = np.zeros(self.ndof)
            u[free] = np.linalg.solve(K[np.ix_(free, free)], f[free])
            new_soil = u[0::3] * self.n[:, 0] + u[1::3] * self.n[:, 1] >= 0
            new_contact, new_bolt = [], []
            for A, B in self.pairs:
                q = u[[3 * A, 3 * A + 1, 3 * A + 2, 3 * B, 3 * B + 1, 3 * B + 2]]
                new_contact.append(np.array([self._opening_row(A, z) @ q <= 0 for z in self.zs]))
                new_bolt.append(bool(self._opening_row(A, self.zb) @ q > 0))
            settled = np.array_equal(new_soil, soil_on) and (self.rigid or (
                new_bolt == bolt_on and all(np.array_equal(a, b) for a, b in zip(new_contact, contact_on))))
            soil_on, contact_on, bolt_on = new_soil, new_contact, new_bolt
            if settled:
                return u
        raise RuntimeError("active set did not settle")

    def convergence(self, u):
        return u[3 * self.node(180.0) + 1] - u[3 * self.node(0.0) + 1]


def harmonics(values, orders):
    """The given Fourier orders of 12 sector values (n = 0 the mean)."""
    a = np.radians(SECTORS)
    out = np.zeros(12)
    for n in orders:
        if n == 0:
            out += np.mean(values)
        else:
            out += 2 * np.mean(values * np.cos(n * a)) * np.cos(n * a) \
                + 2 * np.mean(values * np.sin(n * a)) * np.sin(n * a)
    return out


def main():
    cfg = read_config(HERE / "paper_collapse.toml")
    state = LoadTable.read_csv(HERE / "paper_like_loads.csv").states[0]
    earth, water = state.pressure_pa, state.water_pa
    total = earth + water
    loads = {"n = 0 (uniform)": harmonics(total, [0]), "n = 0 + 2": harmonics(total, [0, 2]),
             "n = 0 + 1 + 2": harmonics(total, [0, 1, 2]), "earth only (table)": earth,
             "water only (table)": water, "earth + water (table)": total}
    ratio = cfg.geometry.similarity_ratio
    rigid = dataclasses.replace(cfg, joints=dataclasses.replace(cfg.joints, model="rigid"))
    results = {}
    print("moment 1, prototype mm | jointed: two-sided, compression-only | continuous: two-sided, compression-only")
    for name, p in loads.items():
        row = []
        for c in (cfg, rigid):
            for two in (True, False):
                fr = Frame(c, two_sided=two)
                row.append(fr.convergence(fr.solve(fr.load(p), fixed=[3 * fr.node(180.0)])) * 1e3 * ratio)
        print(f"{name:24s} | {row[0]:6.2f} {row[1]:6.2f} | {row[2]:6.2f} {row[3]:6.2f}")
        results[name] = row
    # the paper's 1.14 mm less the uniform shortening leaves this much ovalisation; the n = 2
    # amplitude that gives it on this ring (jointed), at the table's n = 2 share per kPa
    p2 = 2 * np.mean(total * np.cos(2 * np.radians(SECTORS))) / 1e3
    uniform = results["n = 0 (uniform)"]
    for col, law in ((0, "two-sided"), (1, "compression-only")):
        per_kpa = (results["n = 0 + 2"][col] - uniform[col]) / p2
        left = 1.14 - uniform[col]
        print(f"paper's 1.14 mm - uniform {uniform[col]:.2f} mm = {left:.2f} mm of ovalisation: "
              f"n = 2 amplitude {left / per_kpa:.3f} kPa with {law} springs "
              f"({per_kpa:.2f} mm per kPa; the table has {p2:.3f} kPa)")


if __name__ == "__main__":
    main()
