"""The ring under the key-moment loads: internal forces (Fig. 14), the collapse curve
(Fig. 15) and the deformed ring with its hinges (Fig. 16).

Read from a :class:`cavein.structural.results.RingResult` whose moments are the key moments in
order; moments the ring did not reach (after a collapse) are left out. Units as the result
gives them: model scale, N m and N for the whole ring width (moment positive with tension
inside, axial force positive in compression), convergence in mm.
"""
from __future__ import annotations

import numpy as np

from cavein.coupling.report.style import Drawing, moment_colors, panel_grid, subplots

DEFORMED_SHARE = 0.2  # the largest displacement is drawn as this share of the radius


def node_table(record) -> dict[str, np.ndarray]:
    """The nodes of one moment as arrays sorted by angle (degrees from the crown, clockwise)."""
    def get(node, name):
        return node[name] if isinstance(node, dict) else getattr(node, name)

    names = ("angle_deg", "ux_mm", "uy_mm", "moment_Nm", "axial_N")
    table = {name: np.array([get(n, name) for n in record.nodes], dtype=float) for name in names}
    order = np.argsort(table["angle_deg"], kind="stable")
    return {name: values[order] for name, values in table.items()}


def analysed(ring) -> list:
    return [m for m in ring.moments if m.analysed]


def _joints(ax, joints_deg) -> None:
    for angle in joints_deg:
        ax.axvline(angle, color="0.7", lw=0.8, ls=":")


def forces_figure(ring, joints_deg):
    """Fig. 14: bending moment and axial force around the ring, one line per moment."""
    records = analysed(ring)
    colours = moment_colors(max(m.moment for m in ring.moments))
    fig, (top, bottom) = subplots(2, 1, figsize=(8.0, 6.5), sharex=True, layout="constrained")
    for record in records:
        nodes = node_table(record)
        colour = colours[record.moment - 1]
        top.plot(nodes["angle_deg"], nodes["moment_Nm"], color=colour, lw=1.2, label=f"moment {record.moment}")
        bottom.plot(nodes["angle_deg"], nodes["axial_N"], color=colour, lw=1.2, label=f"moment {record.moment}")
        if record.hinges:
            at = np.interp(record.hinges, nodes["angle_deg"], nodes["moment_Nm"])
            top.plot(record.hinges, at, "o", mfc="none", mec=colour, ms=8, mew=1.5)
    for ax in (top, bottom):
        _joints(ax, joints_deg)
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    top.set_ylabel("bending moment (N·m)\n+: tension inside")
    top.set_title("circles: plastic hinges present at that moment; dotted: joints", fontsize=9, loc="left")
    bottom.set_ylabel("axial force (N)\n+: compression")
    bottom.set_xlabel("angle from the crown, clockwise (°)")
    bottom.set_xlim(0.0, 360.0)
    bottom.set_xticks(np.arange(0, 361, 30))
    return Drawing(fig, 14, "internal_forces", "Internal forces of the ring at the key moments (model scale)")


def collapse_figure(ring):
    """Fig. 15: load moment against top-bottom convergence, hinges as they form."""
    records = analysed(ring)
    fig, ax = subplots(figsize=(7.0, 4.8), layout="constrained")
    prototype = [m.convergence_prototype_mm for m in records]
    numbers = [m.moment for m in records]
    ax.plot(prototype, numbers, "o-", color="k", lw=1.5)
    seen: list = []
    for record, x in zip(records, prototype):
        new = [h for h in record.hinges if h not in seen]
        seen += new
        if new:
            ax.annotate("hinge " + ", ".join(f"{h:g}°" for h in new), (x, record.moment), xytext=(8, -4),
                        textcoords="offset points", fontsize=8, color="tab:red")
    if ring.collapse_moment is not None:
        hit = [m for m in records if m.moment == ring.collapse_moment]
        if hit:
            ax.plot(hit[0].convergence_prototype_mm, hit[0].moment, "*", color="tab:red", ms=16,
                    label=f"collapse at moment {ring.collapse_moment}: {hit[0].collapse_reason}")
            ax.legend(fontsize=8, loc="lower right")
    ax.set_xlabel("top-bottom convergence, prototype (mm)")
    ax.set_ylabel("load moment")
    ax.set_yticks(numbers)
    ax.grid(alpha=0.3)
    ratios = [m.convergence_prototype_mm / m.convergence_mm for m in records if m.convergence_mm]
    if ratios:
        ratio = float(np.median(ratios))
        model = ax.secondary_xaxis("top", functions=(lambda x: x / ratio, lambda x: x * ratio))
        model.set_xlabel("top-bottom convergence, model (mm)")
    return Drawing(fig, 15, "collapse_curve", "Convergence of the ring through the key moments")


def deformed_figure(ring, radius_m: float, joints_deg):
    """Fig. 16: the deformed ring at each moment (displacements magnified), hinges marked."""
    records = analysed(ring)
    tables = [node_table(m) for m in records]
    largest = max([float(np.max(np.hypot(t["ux_mm"], t["uy_mm"]))) for t in tables] + [1e-12])
    radius_mm = radius_m * 1e3
    scale = DEFORMED_SHARE * radius_mm / largest
    fig, axes = panel_grid(len(records), (3.4, 3.6))
    circle = np.radians(np.linspace(0.0, 360.0, 361))
    for ax, record, nodes in zip(axes, records, tables):
        theta = np.radians(nodes["angle_deg"])
        x = radius_mm * np.sin(theta) + scale * nodes["ux_mm"]
        y = radius_mm * np.cos(theta) + scale * nodes["uy_mm"]
        ax.plot(radius_mm * np.sin(circle), radius_mm * np.cos(circle), color="0.6", ls="--", lw=0.8)
        ax.plot(np.append(x, x[0]), np.append(y, y[0]), color="k", lw=1.5)
        for angle in joints_deg:
            t = np.radians(angle)
            ax.plot([0.9 * radius_mm * np.sin(t), 1.1 * radius_mm * np.sin(t)],
                    [0.9 * radius_mm * np.cos(t), 1.1 * radius_mm * np.cos(t)], color="0.5", lw=1.0)
        for angles, style in ((record.hinges, dict(mfc="tab:red", mec="tab:red")),
                              (record.open_joints, dict(mfc="none", mec="tab:orange"))):
            if angles:
                hx = np.interp(angles, nodes["angle_deg"], x)
                hy = np.interp(angles, nodes["angle_deg"], y)
                ax.plot(hx, hy, "o", ms=7, mew=1.5, **style)
        state = "collapsed" if record.collapsed else "stands"
        ax.set_title(f"moment {record.moment}: convergence {record.convergence_mm:.3g} mm\n"
                     f"{len(record.hinges)} plastic hinges, {state}", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("y (mm)")
    return Drawing(fig, 16, "deformed_ring", f"Deformed ring (displacements x {scale:.3g}; "
                "dashed: undeformed; ticks: joints; red dots: plastic hinges; orange rings: open joints; model scale)")
