"""The config of a whole study (``cavein run``): strata, coupling, key moments, ring, report.

One TOML file, every section optional, unknown sections and keys refused with their name (key moments: :mod:`cavein.coupling.leakage.moments`)::

    [strata.*], [coupling]   the leakage run (see :mod:`cavein.coupling.config.run`)
    [ring]                   config_file = "ring.toml" (relative to this file), and/or the ring's
                             own sections inline as [ring.geometry], [ring.joints], ...
                             (see :mod:`cavein.structural.tomlconfig`); default: the paper's 1:50 ring
    [moments]                {moments keys}
    [report]                 {report keys}

Everything is read and checked here, before any LAMMPS work starts.

Examples
--------
>>> study = study_config_from_toml({"report": {"animation": False}})
>>> study.report.animation, study.ring.geometry.similarity_ratio
(False, 50.0)
>>> study_config_from_toml({"report": {"frames": 3}})
Traceback (most recent call last):
...
ValueError: unknown key 'report.frames'; allowed keys in [report]: animation, end_of_run, ring_history, history_stride, history_samples, history_decimation, friction_angle_deg
"""
from __future__ import annotations

import pathlib
from dataclasses import dataclass, field
from typing import Any, ClassVar

from cavein.coupling.config.moments import MomentSettings, moment_settings_from_toml
from cavein.coupling.config.run import CouplingSettings, RunConfig, run_config_from_toml
from cavein.structural.config import RingConfig
from cavein.structural.tomlconfig import parse_config
from cavein.structural.tomlio import (check_keys, key, key_table, read_section, read_toml_file, switch, toml_name, whole,
                               within)


@dataclass(frozen=True)
class ReportSettings:
    """What the report holds beyond the figures of the paper.

    ``animation``: a GIF of the erosion from the dumps. ``end_of_run``: also show, and load the
    ring with, the last state of the record after the key moments. ``ring_history``: also drive the ring
    through the whole sector-load history in time with the dynamic solver, which the paper
    could not do: with ``history_samples`` (and a run folder that holds them,
    ``sector_samples.h5``) through every sample the DEM took of the loads, or every
    ``history_decimation``-th of them (0, the default: the last of each interval) and always each
    interval's peak of each sector
    (:mod:`cavein.coupling.study.history_loads`); otherwise through the interval means of every
    ``history_stride``-th coupling interval.
    ``friction_angle_deg``: the soil's calibrated friction angle (deg), for K0 = 1 - sin(phi)
    of the geostatic pressure the at-rest loads are drawn against (Fig. 6); the default, 17,
    is that of disks that roll freely (:mod:`cavein.coupling.strata.calibrate`), as in the quick
    preset; a soil with rolling resistance sets its own (soil B's 37.25 in the model test).
    """

    SECTION: ClassVar[str] = "report"

    animation: bool = key("animation", None, switch(), default=True)
    end_of_run: bool = key("end_of_run", None, switch(), default=True)
    ring_history: bool = key("ring_history", None, switch(), default=False)
    history_stride: int = key("history_stride", None, whole(1, note="coupling intervals"), default=5)
    history_samples: bool = key("history_samples", None, switch(), default=True)
    history_decimation: int = key("history_decimation", None,
                                  whole(0, note="samples; 0: each interval's last only"), default=0)
    friction_angle_deg: float = key("friction_angle_deg", 1.0, within(0.0, 90.0, "()"), default=17.0)

    def __post_init__(self) -> None:
        check_keys(self)


@dataclass(frozen=True)
class StudyConfig:
    """A checked study: the leakage run and what is made of it afterwards."""

    run: RunConfig = field(default_factory=RunConfig)
    moments: MomentSettings = field(default_factory=MomentSettings)
    ring: RingConfig = field(default_factory=RingConfig)
    report: ReportSettings = field(default_factory=ReportSettings)
    document: dict = field(default_factory=dict, repr=False)
    """The TOML document as read, recorded in the summary."""

    def __post_init__(self) -> None:
        times = self.moments.times_s
        duration = self.run.coupling.duration
        if times is not None and times and times[-1] > duration * (1 + 1e-9):
            late = [t for t in times if t > duration * (1 + 1e-9)]
            raise ValueError(f"{toml_name(MomentSettings, 'times_s')} = {list(times)}: {late} lie past the run's end, "
                             f"{toml_name(CouplingSettings, 'duration')} = {duration:g} s: must be in [0, {duration:g}] s")


def _ring_from_toml(table: dict | None, base: pathlib.Path | None) -> RingConfig:
    table = dict(table or {})
    document: dict[str, Any] = {}
    name = table.pop("config_file", None)
    if name is not None:
        if not isinstance(name, str):
            raise ValueError(f"ring.config_file = {name!r} must be a path (string)")
        path = pathlib.Path(name)
        if not path.is_absolute() and base is not None:
            path = base / path
        document = read_toml_file(path, "ring.config_file:")
    for section, values in table.items():
        if not isinstance(values, dict):
            raise ValueError(f"ring.{section} must be a table ([ring.{section}]) or config_file")
        document[section] = {**document.get(section, {}), **values}
    try:
        return parse_config(document)
    except ValueError as error:
        raise ValueError(f"[ring]: {error}") from None


def inline_ring_file(document: dict, base: pathlib.Path | None) -> dict:
    """``document`` with ``[ring] config_file`` replaced by that file's tables (the inline
    tables still win), so that the document stands alone: the run folder's record."""
    ring = dict(document.get("ring") or {})
    name = ring.pop("config_file", None)
    if not isinstance(name, str):
        return document
    path = pathlib.Path(name)
    if not path.is_absolute() and base is not None:
        path = base / path
    inlined = read_toml_file(path, "ring.config_file:")
    for section, values in ring.items():
        inlined[section] = {**inlined.get(section, {}), **values}
    return {**document, "ring": inlined}


def study_config_from_toml(document: dict, base: pathlib.Path | None = None) -> StudyConfig:
    """The study described by a parsed TOML document; ``base`` resolves relative file names."""
    run = run_config_from_toml(document)
    return StudyConfig(run=run, moments=moment_settings_from_toml(document.get("moments")),
                       ring=_ring_from_toml(document.get("ring"), base),
                       report=read_section(ReportSettings, document.get("report"), ReportSettings.SECTION),
                       document=document)


def load_study_config(path: pathlib.Path) -> StudyConfig:
    """Read and check a study config file; errors name the file and the key."""
    path = pathlib.Path(path)
    document = read_toml_file(path)
    try:
        return study_config_from_toml(document, base=path.parent)
    except (ValueError, FileNotFoundError) as error:
        raise type(error)(f"{path}: {error}") from error


# The key lists of the module docstring, from the key tables (no docstring under python -OO).
if __doc__:
    __doc__ = (__doc__.replace("{moments keys}", ", ".join(key_table(MomentSettings)))
               .replace("{report keys}", ", ".join(key_table(ReportSettings))))
