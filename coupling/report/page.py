"""``report.md`` of a study: a markdown page with the figures and the numbers of
``summary.json`` (:mod:`cavein.coupling.study.summary`), next to the paper's."""
from __future__ import annotations

import pathlib

from cavein.coupling.output.atomic import atomic_path


def _moment_table(summary: dict) -> list[str]:
    lines = ["| moment | kind | time (s) | crown load (kPa) | convergence model / prototype (mm) | plastic hinges (deg) |",
             "| --- | --- | --- | --- | --- | --- |"]
    for m in summary["key_moments"]:
        conv = (f"{m['convergence_mm']:.3f} / {m['convergence_prototype_mm']:.1f}"
                if "convergence_mm" in m else "not analysed")
        if m.get("ring_analysed") is False:
            conv = "after collapse"
        hinges = ", ".join(f"{h:g}" for h in m.get("hinges_deg", [])) or "none"
        lines.append(f"| {m['number']} | {m['kind'].replace('_', ' ')} | {m['time_s']:.3f} | "
                     f"{m['crown_pressure_kpa']:.2f} | {conv} | {hinges} |")
    return lines


def write_report_page(summary: dict, figures, animation, path: pathlib.Path) -> pathlib.Path:
    """A markdown page with the figures and the numbers, next to the paper's."""
    run, ring, paper = summary["run"], summary["ring"], summary["paper"]
    impacts = ", ".join(f"{v:.2f}" for v in summary["impacts_kpa"]) or "none found"
    lines = [
        "# cavein report", "",
        f"Coupled leakage run of {run['intervals']} coupling intervals ({run['end_time_s']:.3g} s simulated, "
        f"interval {run['coupling_interval_s']:g} s, timestep {run['timestep_s']:.3g} s, RES "
        f"{run['particle_size_check_res']:.3g}); opening {run['opening_deg'][0]:.0f}-{run['opening_deg'][1]:.0f} "
        f"deg from the crown at t = {run['opened_at_s']:g} s. Inrush at the end: "
        f"{summary['inrush']['final_mass_kg_per_m']:.4g} kg per metre of tunnel.", "",
        "## Key moments and the ring", "", *_moment_table(summary), "",
        *[f"Key-moment detection: {note}." for note in summary["moment_notes"]],
        "" if summary["moment_notes"] else None,
        f"Impact peaks of the crown load (kPa): {impacts} (paper: {paper['impacts_seen']} impacts, the third "
        f"{paper['third_impact_kpa']} kPa).", "",
    ]
    if ring is not None:
        order = ", ".join(f"{h['angle_deg']:g} deg (moment {h['moment']})" for h in ring["hinges_in_order"]) or "none"
        collapse = (f"moment {ring['collapse_moment']} ({ring['collapse_reason']})"
                    if ring["collapse_moment"] is not None else "none: the ring stands")
        lines += [f"Plastic hinges in order of formation: {order}. Collapse: {collapse}.", "",
                  "Paper: hinges at 12 and 168 deg (moment 4), then 80 and 304 deg (moment 5), collapse at "
                  "moment 5 with 242.82 mm prototype convergence; convergence 1.14, 20.53 and 3.92 mm "
                  "(prototype) at moments 1 to 3.", ""]
    else:
        lines += ["No key moment was found, so the ring was not analysed.", ""]
    lines += ["## Figures", ""]
    for figure in figures:
        lines += [f"### Figure {figure.number}: {figure.title}", "",
                  f"![{figure.title}](figures/{figure.png.name})", ""]
    if animation is not None:
        lines += ["### Erosion", "", f"![erosion](figures/{animation.name})", ""]
    versions = ", ".join(f"{k} {v}" for k, v in summary["versions"].items())
    lines += ["## Software", "", versions, ""]
    path = pathlib.Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(line for line in lines if line is not None))
    return path
