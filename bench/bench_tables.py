"""The markdown table of a ``bench/run`` result (``results.json``), for the README's Performance section.

Examples
--------
>>> results = {"environment": {"started_utc": "t0", "cpus": 2, "loadavg_1_5_15": [4.0, 4.0, 4.0]},
...            "sections": {"e2e": {"wall_seconds": 480.0, "section": {"loadavg_before": [4.1, 0, 0]}}}}
>>> print(results_table(results).splitlines()[-1])
| 7. end to end, `cavein run examples/quick.toml` | 480 s (8.0 min) | <= 600 s | yes | no bed build in its logs; load 4.1 |
"""
from __future__ import annotations


def spread(value: dict, digits: int = 2) -> str:
    """``median (min-max)`` of a ``{"median", "min", "max"}`` record."""
    return f"{value['median']:.{digits}f} ({value['min']:.{digits}f}-{value['max']:.{digits}f})"


def rate(value: float) -> str:
    return f"{value / 1e6:.2f} M"


def met(ok: bool) -> str:
    return "yes" if ok else "**no**"


def _row(cells) -> str:
    return "| " + " | ".join(cells) + " |"


def _load(section: dict) -> str:
    when = section["section"].get("finished_utc")
    return f"load {section['section']['loadavg_before'][0]:g}" + (f", {when}" if when else "")


def _parallel_notes(p: dict) -> str:
    notes = ""
    if "speedup_first_block" in p:
        notes += f"first interval of each launch {spread(p['speedup_first_block'])}; "
    steal = p.get("host_steal_fraction_median") or {}
    if steal.get("1") is not None and steal.get("2") is not None:
        notes += (f"CPU time taken by the host (steal) {100 * steal['1']:.1f} % in 1-rank, "
                  f"{100 * steal['2']:.1f} % in 2-rank launches; ")
    return notes


def _sections_by_run(results: dict) -> str:
    runs: dict[str, list[str]] = {}
    for name, r in results["sections"].items():
        started = r.get("section", {}).get("run_started_utc") or results["environment"]["started_utc"]
        runs.setdefault(started, []).append(name)
    return "; ".join(f"{when}: {', '.join(names)}" for when, names in sorted(runs.items()))


def results_table(results: dict) -> str:
    s = results["sections"]
    env = results["environment"]
    lines = [f"Measured {env['started_utc']} on {env['cpus']} cores, load average "
             f"{env['loadavg_1_5_15'][0]:g} at the start (other jobs share the machine). "
             "Ratios are per-repeat ratios inside one process (1 vs 2 ranks: neighbouring launches), "
             "as median (min-max); CPU time of the process unless marked wall."
             + (" Sections were re-measured with `--merge`; by the start of the run that measured them: "
                + _sections_by_run(results) + "." if "merged_into" in results else ""), "",
             _row(["comparison", "measured", "target", "met", "notes"]), _row(["---"] * 5)]
    if "coupled" in s and "error" not in s["coupled"]:
        c = s["coupled"]
        ratio = c["speed_coupled_over_uncoupled"]
        lines.append(_row(["1. coupled / uncoupled speed (14k-disk bonded bed, 40x33 cells, 0.01 s interval)",
                           spread(ratio["cpu"]), ">= 0.9", met(ratio["cpu"]["median"] >= 0.9),
                           f"wall {spread(ratio['wall'])}; coupling {100 * c['coupling_share_of_interval_wall']['median']:.2f} % "
                           f"of the interval; {_load(c)}"]))
    bonded_notes = []
    if "bonded" in s and "error" not in s["bonded"]:
        bonded_notes.append(f"touching lattice {spread(s['bonded']['speed_bonded_over_unbonded']['cpu'])}")
    if "polydisperse" in s and "error" not in s["polydisperse"]:
        p = s["polydisperse"]["speed_bonded_over_unbonded"]
        bonded_notes.append(f"packed 0.25-2.5 mm {spread(p['fine'])}, 4.8-7.2 mm {spread(p['coarse'])}")
    if "strata" in s and "error" not in s["strata"]:
        st = s["strata"]["speed_bonded_over_unbonded"]
        lines.append(_row(["2. bonded / unbonded speed (strata bed, ~14k disks)", spread(st["cpu"]), ">= 0.5",
                           met(st["cpu"]["median"] >= 0.5), "; ".join(bonded_notes + [_load(s["strata"])])]))
    elif bonded_notes:
        lines.append(_row(["2. bonded / unbonded speed", bonded_notes[0], ">= 0.5", "", "; ".join(bonded_notes[1:])]))
    if "liggghts" in s and "error" not in s["liggghts"]:
        g = s["liggghts"]
        lines.append(_row(["LIGGGHTS engine / LAMMPS engine speed, same bed (tiny example, cohesionless)",
                           spread(g["speed_liggghts_over_lammps"]["wall"]), "-", "",
                           f"bare LIGGGHTS (no coupling chunks) {spread(g['speed_liggghts_bare_over_lammps']['wall'])}; "
                           f"{_load(g)}"]))
    if "parallel" in s and "error" not in s["parallel"]:
        p = s["parallel"]
        lines.append(_row([f"3. 2 ranks / 1 rank, quick preset DEM stage ({p['atoms']} disks, wall)",
                           spread(p["speedup_2_over_1_ranks_wall"]), ">= 1.6",
                           met(p["speedup_2_over_1_ranks_wall"]["median"] >= 1.6),
                           f"procgrid {p['procgrid_2_ranks'][0]}x{p['procgrid_2_ranks'][1]}; "
                           + _parallel_notes(p) + _load(p)]))
    if "growth" in s and "error" not in s["growth"]:
        g = s["growth"]
        costs = ", ".join(f"{int(n) // 1000}k: {v['median']:.3g}" for n, v in g["cpu_seconds_per_simulated_second"].items())
        lines.append(_row(["4. growth: CPU s per simulated s (bonded lattice, dt 0.5 us)", costs,
                           "exponent ~1", f"exponent {g['power_law_exponent']:.2f}",
                           (f"LAMMPS pair granular on the same lattice: exponent "
                            f"{g['reference']['power_law_exponent']:.2f}; " if "reference" in g else "")
                           + f"memory {g['bed_resident_bytes_per_atom_slope'] / 1e3:.2f} kB/disk held "
                           f"(peak RSS {g['peak_memory'][-1]['peak_rss_bytes'] / 2**20:.0f} MiB at "
                           f"{g['peak_memory'][-1]['atoms'] // 1000}k); {_load(g)}"]))
    if "flow" in s and "error" not in s["flow"]:
        for size, row in s["flow"]["sizes"].items():
            amg = f", AMG {row['solve_amg_s']:.3g} s (direct/AMG {row['ratio_solve_direct_over_amg']:.2f})" \
                if "solve_amg_s" in row else ""
            lines.append(_row([f"5. flow solve {size} cells", f"direct {row['solve_direct_s']:.3g} s{amg}", "-", "",
                               f"{row['unknowns']} unknowns; {_load(s['flow'])}"]))
    if "ring" in s and "error" not in s["ring"]:
        for run in s["ring"]["runs"]:
            lines.append(_row([f"6. ring, six moments, {run['elements']} elements", f"{run['total_s']:.2f} s",
                               "< 5 s at ~200", met(run["total_s"] < 5) if 150 <= run["elements"] <= 250 else "",
                               f"{run['evaluations']} evaluations; {_load(s['ring'])}"]))
    if "e2e" in s and "error" not in s["e2e"]:
        e = s["e2e"]
        build = e.get("bed_build_lammps_wall_seconds")
        note = f"bed build {build:.0f} s of it (LAMMPS logs); " if build else "no bed build in its logs; "
        timings = e.get("study_timings") or {}
        if timings.get("strata_s") is not None:
            note += (f"strata stage (bed + leakage) {timings['strata_s']:.0f} s, ring {timings['ring_s']:.1f} s, "
                     f"report {timings['report_s']:.0f} s; ")
        lines.append(_row(["7. end to end, `cavein run examples/quick.toml`",
                           f"{e['wall_seconds']:.0f} s ({e['wall_seconds'] / 60:.1f} min)", "<= 600 s",
                           met(e["wall_seconds"] <= 600), note + _load(e)]))
    if "fixes" in s and "error" not in s["fixes"]:
        f = s["fixes"]
        builds = f["neighbour_builds_per_interval"]
        if "step_over_pair_only" in f:
            ratio = f["step_over_pair_only"]
            lines.append(_row(["8. lean leakage step: quick leakage step / pair-only step (issue 18)",
                               spread(ratio), "<= 1.4", met(ratio["median"] <= 1.4),
                               f"{f['all_fixes_ns_per_atom_step']['median']:.0f} ns per atom-step against "
                               f"{f['pair_only_ns_per_atom_step']:.0f}; the deck before it (region walls, "
                               f"fix gravity, fix damping/cundall) {spread(f['regions_step_over_pair_only'])}, "
                               f"lean / old speed {spread(f['speed_lean_over_regions'])}; {_load(f)}"]))
        if "speed_all_over_inrush_ungated" in f:
            lines.append(_row(["profile: quick leakage step, inrush removal gated (as now) / ungated",
                               spread(f["speed_all_over_inrush_ungated"]), "-", "",
                               f"neighbour builds per interval {builds['all']} vs {builds['inrush_ungated']} "
                               f"(each ungated evaporate call forces one); {_load(f)}"]))
    lines += throughput_rows(s)
    failed = [name for name, r in s.items() if "error" in r]
    if failed:
        lines += ["", "Failed sections: " + ", ".join(failed) + " (see results.json)."]
    return "\n".join(lines) + "\n"


def throughput_rows(s: dict) -> list[str]:
    """Atom-steps per CPU second (one core) of our contacts next to LAMMPS' plain granular."""
    rows = []
    if "strata" in s and "error" not in s["strata"]:
        v = s["strata"]["atom_steps_per_cpu_second"]
        rows.append(_row(["atom-steps/s per core, strata bed (4-8 mm, plugin)",
                          f"bonded {rate(v['bonded']['median'])}, unbonded {rate(v['unbonded']['median'])}",
                          "-", "", "all cavein fixes on (walls, drag, damping)"]))
    if "polydisperse" in s and "error" not in s["polydisperse"]:
        p = s["polydisperse"]
        v = p["atom_steps_per_cpu_second"]
        for size, label in (("fine", "0.25-2.5 mm (paper)"), ("coarse", "4.8-7.2 mm (quick)")):
            bed = p["beds"][size]
            rows.append(_row([f"atom-steps/s per core, packed {label}, {bed['atoms']} disks",
                              f"bonded {rate(v[size + '/bonded']['median'])}, LAMMPS pair granular "
                              f"{rate(v[size + '/granular']['median'])}", "-",
                              f"ratio {spread(p['speed_bonded_over_granular'][size])}",
                              f"dt {bed['timestep_s']:.3g} s; granular: no plugin, no drag or damping fix"]))
    if "bonded" in s and "error" not in s["bonded"]:
        v = s["bonded"]["atom_steps_per_cpu_second"]
        rows.append(_row([f"atom-steps/s per core, touching lattice, {s['bonded']['atoms']} disks",
                          f"bonded {rate(v['touching/contactbond_bonded'])}, LAMMPS pair granular "
                          f"{rate(v['touching/granular_newton_on'])}", "-",
                          f"ratio {spread(s['bonded']['speed_bonded_over_granular_newton_on']['cpu'])}",
                          "walls and gravity only"]))
    return rows
