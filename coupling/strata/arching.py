"""Terzaghi's arching over a yielding trapdoor, the benchmark of the soil's arching
(``examples/trapdoor``).

A strip of width B at depth H under a cohesionless soil of unit weight gamma and friction
angle phi, with the ratio K of horizontal to vertical stress on the two vertical slip planes
above the door's edges, carries (Terzaghi 1943, no surcharge)::

    sigma_v = gamma B / (2 K tan phi) (1 - exp(-2 K tan phi H / B))

K lies between Jaky's K0 = 1 - sin phi and 1 (Terzaghi's own measurements gave about 1);
the smaller K, the less the arch carries. Units: Pa, N/m^3, m.

Examples
--------
>>> round(load_ratio(2.0, 30.0, 1.0), 4)      # sigma_v / (gamma H) at H/B = 2, phi 30, K 1
0.39
>>> load_ratio(1e-9, 30.0, 1.0) > 0.999999    # a shallow door carries the whole column
True
>>> round(load_ratio(2.0, 30.0, 1.0 - math.sin(math.radians(30.0))), 4)
0.5931
"""
from __future__ import annotations

import math


def arching_stress(unit_weight: float, width: float, depth: float, friction_angle_deg: float, k: float) -> float:
    """sigma_v (Pa) on the door: unit weight (N/m^3), door width and depth (m), phi (deg), K."""
    if not (width > 0 and depth >= 0 and 0 < friction_angle_deg < 90 and k > 0):
        raise ValueError(f"arching: width > 0 m, depth >= 0 m, 0 < phi < 90 deg, K > 0 needed; got "
                         f"B = {width}, H = {depth}, phi = {friction_angle_deg}, K = {k}")
    a = 2.0 * k * math.tan(math.radians(friction_angle_deg))
    return unit_weight * width / a * -math.expm1(-a * depth / width)


def load_ratio(depth_over_width: float, friction_angle_deg: float, k: float) -> float:
    """sigma_v / (gamma H): the share of the overburden the door carries under the arch."""
    return arching_stress(1.0, 1.0, depth_over_width, friction_angle_deg, k) / depth_over_width


BAND_TOLERANCE = 0.40
"""How far outside Terzaghi's band (K between K0 and 1) a measured minimum may lie, relative."""


def judge_minima(depth_over_width, minima, friction_angle_deg: float) -> dict:
    """The benchmark's criteria on the minimum load ratios measured at each H/B: they fall with
    H/B, and each lies between the K = 1 and K = K0 curves within :data:`BAND_TOLERANCE`
    (below K = 1's by at most 40 % of it, above K0's by at most 40 % of it).

    >>> judge_minima([1, 2], [0.5, 0.4], 30.0)["holds"]
    True
    >>> judge_minima([1, 2], [0.5, 0.6], 30.0)["falls_with_depth"]
    False
    """
    k0 = 1.0 - math.sin(math.radians(friction_angle_deg))
    rows = []
    for hb, found in zip(depth_over_width, minima):
        low, high = load_ratio(hb, friction_angle_deg, 1.0), load_ratio(hb, friction_angle_deg, k0)
        within = (1 - BAND_TOLERANCE) * low <= found <= (1 + BAND_TOLERANCE) * high
        rows.append({"depth_over_width": float(hb), "minimum_ratio": float(found), "terzaghi_k1": low,
                     "terzaghi_k0": high, "k0": k0, "within": bool(within),
                     "between_k0_and_k1": bool(low <= found <= high)})
    order = sorted(rows, key=lambda r: r["depth_over_width"])
    falls = all(b["minimum_ratio"] < a["minimum_ratio"] for a, b in zip(order, order[1:]))
    return {"rows": rows, "falls_with_depth": bool(falls), "tolerance": BAND_TOLERANCE,
            "holds": bool(falls and all(r["within"] for r in rows))}
