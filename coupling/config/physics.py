"""Which settings of a run shape its physics, for ``--resume``: a resumed run must be the
same model, or its series would hold two.

Every key of the ``[strata.*]`` and ``[coupling]`` tables is a physics key except
:data:`FREE_KEYS`, which say how long to run and how often to write (they may change on a
resume). The ring, key-moment and report settings act only after the run and may always
change (``cavein report`` redoes them). Values are compared in the key's own unit, as
written in the config, with the defaults filled in: leaving a key out and writing its
default are the same run.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

from cavein.coupling.config.run import CouplingSettings, RunConfig
from cavein.coupling.config.strata import STRATA_SECTIONS

#: Keys that may change on a resume: the run's length (and its stop at a surface settlement), the output and checkpoint cadence,
#: the speed limit that only stops a run (it does not act on the disks), and when the ranks
#: rebalance (it moves subdomain boundaries, not disks, as a change of rank count does).
FREE_KEYS = ("coupling.duration_s", "coupling.snapshot_every", "coupling.checkpoint_every", "coupling.keep_checkpoints_every",
             "coupling.max_speed_m_s", "coupling.balance_threshold", "coupling.stop_at_surface_settlement_mm")


def _sections(config: RunConfig):
    for cls in STRATA_SECTIONS:
        yield cls, getattr(config.strata, cls.SECTION.removeprefix("strata."))
    yield CouplingSettings, config.coupling


def _in_key_unit(value: Any, factor: float | None) -> Any:
    if isinstance(value, tuple):
        return list(value)
    if factor is None or value is None or isinstance(value, bool) or not isinstance(value, (int, float)):
        return value
    return float(value) / factor


def run_keys(config: RunConfig) -> dict[str, Any]:
    """Every key of the run's tables, ``section.key -> value in the key's unit`` (defaults
    filled in): the resolved config, as a user would write it.

    Examples
    --------
    >>> keys = run_keys(RunConfig())
    >>> keys["strata.domain.width_mm"], keys["coupling.interval_s"], keys["strata.bonds.enabled"]
    (800.0, 0.01, True)
    """
    keys = {}
    for cls, section in _sections(config):
        for item in dataclasses.fields(cls):
            if "toml key" in item.metadata:
                name = f"{cls.SECTION}.{item.metadata['toml key']}"
                keys[name] = _in_key_unit(getattr(section, item.name), item.metadata["factor to SI"])
    return keys


def physics_keys(config: RunConfig) -> dict[str, Any]:
    """:func:`run_keys` without :data:`FREE_KEYS`."""
    return {name: value for name, value in run_keys(config).items() if name not in FREE_KEYS}


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool) \
            and not isinstance(b, bool):
        # The record went through JSON and back; 1e-9 is far below any setting's meaning.
        return math.isclose(a, b, rel_tol=1e-9, abs_tol=0.0)
    return a == b


def changed_physics(recorded: dict[str, Any], config: RunConfig) -> list[str]:
    """The physics keys whose value in ``config`` differs from ``recorded`` (a run's
    :func:`physics_keys`), each as ``key: recorded -> now``.

    A key the record lacks (a run recorded before the key existed) counts as changed only
    if the config sets it off its default, which is what the older run ran with.

    Examples
    --------
    >>> base = RunConfig()
    >>> moved = dataclasses.replace(base, strata=dataclasses.replace(
    ...     base.strata, opening=dataclasses.replace(base.strata.opening, centre_deg=75.0)))
    >>> changed_physics(physics_keys(base), moved)
    ['strata.opening.centre_deg: 285.0 -> 75.0']
    >>> longer = dataclasses.replace(base, coupling=dataclasses.replace(base.coupling, duration=3.0))
    >>> changed_physics(physics_keys(base), longer)
    []
    """
    now = physics_keys(config)
    defaults = physics_keys(RunConfig(strata=config.strata.__class__(), coupling=CouplingSettings()))
    changes = []
    for name, value in now.items():
        if name in recorded:
            if not _same(recorded[name], value):
                changes.append(f"{name}: {recorded[name]!r} -> {value!r}")
        elif name in defaults and not _same(defaults[name], value):
            changes.append(f"{name}: not recorded (default {defaults[name]!r}) -> {value!r}")
    return changes
