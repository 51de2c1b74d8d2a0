"""``make_figures``: the report's figures, one per figure 8-16 of the paper, and before them
Fig. 6, the loads of the bed at rest on the paper's 12 monitoring sectors.

Fig. 6 comes from the bed record in the run's series (skipped, with a logged note, for a
run that has none); strata figures (8-13) from the run folder and the key moments; ring
figures (14-16) from the ring result, and are skipped (with a logged note) when there is none.
"""
from __future__ import annotations

import logging
import pathlib

from cavein.coupling.leakage.moments import KeyMoment
from cavein.coupling.report.at_rest import at_rest_figure
from cavein.coupling.report.loads import history_figure, polar_figure
from cavein.coupling.report.monitoring import monitoring_figure
from cavein.coupling.report.ring import analysed, collapse_figure, deformed_figure, forces_figure
from cavein.coupling.report.run_data import RunData
from cavein.coupling.report.strata import chains_figure, porosity_figure, strata_figure
from cavein.coupling.report.style import Figure, save
from cavein.structural.config import RingConfig

log = logging.getLogger(__name__)


def make_figures(run_dir, moments: list[KeyMoment], ring, out_dir, *, ring_config=None,
                 friction_angle_deg: float = 17.0) -> list[Figure]:
    """Draw figures 6 and 8-16 of the run in ``run_dir`` into ``out_dir``; returns them by number.

    ``moments``: the key moments (at least one, rows of the run's series); ``ring``: a
    :class:`cavein.structural.results.RingResult` over those moments, or None to skip figures
    14-16; ``ring_config``: the ring's :class:`cavein.structural.config.RingConfig` (its radius and
    joints; None: the default ring); ``friction_angle_deg``: the soil's, for K0 of Fig. 6
    (``[report] friction_angle_deg``).
    """
    run = RunData.open(run_dir)
    check_moments(moments, run)
    figures = []
    if run.bed is None:
        log.warning("report: the run's series has no bed record: figure 6 (loads at rest) skipped")
    else:
        figures.append(save(at_rest_figure(run, friction_angle_deg), out_dir))
    drawers = [strata_figure, porosity_figure, chains_figure, monitoring_figure, history_figure, polar_figure]
    figures += [save(draw(run, moments), out_dir) for draw in drawers]
    if ring is None or not analysed(ring):
        why = "no ring result" if ring is None else "the ring result has no analysed moment"
        log.warning("report: %s: figures 14-16 (internal forces, collapse curve, deformed ring) skipped", why)
        return figures
    return figures + ring_figures(ring, ring_config, out_dir)


def ring_figures(ring, ring_config, out_dir) -> list[Figure]:
    """Draw figures 14-16 of a ring result into ``out_dir`` (what ``cavein ring`` draws too).

    ``ring``: a :class:`cavein.structural.results.RingResult` with at least one analysed moment;
    ``ring_config``: its :class:`cavein.structural.config.RingConfig` (None: the default ring).
    """
    if not analysed(ring):
        raise ValueError("figures 14-16: the ring result has no analysed moment")
    if ring_config is None:
        ring_config = RingConfig()
    joints = [float(a) for a in ring_config.layout.joints_deg]
    return [save(forces_figure(ring, joints), out_dir), save(collapse_figure(ring), out_dir),
            save(deformed_figure(ring, ring_config.geometry.centre_radius, joints), out_dir)]


def check_moments(moments, run: RunData) -> None:
    """Refuse an empty list, records that are not :class:`KeyMoment`, rows not in the series."""
    if not moments:
        raise ValueError("moments: at least one key moment is needed (the leak start)")
    for moment in moments:
        if not isinstance(moment, KeyMoment):
            raise ValueError(f"moments: expected KeyMoment records, got {type(moment).__name__}")
        if not 0 <= moment.row < run.series.rows:
            raise ValueError(f"moment {moment.number}: row {moment.row} is not a row of "
                             f"{run.folder / 'series.h5'} ({run.series.rows} rows)")
