"""Read a ring config from TOML (units in the key names) into :class:`RingConfig` (SI).

Every section and key is optional; its keys are the fields of the records of
:mod:`cavein.structural.config` (one per section, :data:`~cavein.structural.config.SECTIONS`), read and
checked by :mod:`cavein.structural.tomlio`, the reader of every cavein config. Unknown sections or
keys are refused with a message naming them, and a value out of range is refused naming the
key as written, with the value in the key's unit and the range it must lie in. The keys::

{ring keys}

Examples
--------
>>> cfg = parse_config({"joints": {"model": "rigid"}, "soil": {"springs": False},
...                     "lining": {"section": "elastic", "elastic_modulus_MPa": 1000.0}})
>>> cfg.joints.model, cfg.lining.elastic_modulus
('rigid', 1000000000.0)
>>> parse_config({"soil": {"modulus": 1.0}})
Traceback (most recent call last):
...
ValueError: unknown key 'soil.modulus'; allowed keys in [soil]: springs, young_modulus_MPa, poisson_ratio, modulus_MPa_per_m
>>> parse_config({"joints": {"contact_height_mm": -1}})
Traceback (most recent call last):
...
ValueError: joints.contact_height_mm = -1 is out of range: must be > 0 mm
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

from cavein.structural.config import SECTIONS, LayoutKeys, RingConfig
from cavein.structural.tomlio import read_section, read_toml_file, reject_unknown_sections, toml_layout

#: The key the solver no longer takes, and why (issue 17).
REMOVED = {("solver", "four_hinge_collapse"): "solver.four_hinge_collapse was removed (issue 17): collapse is a "
           "loss of equilibrium; four plastic hinges are reported as 'four_hinge_mechanism'"}


def parse_config(data: dict) -> RingConfig:
    """Build the config from a parsed TOML mapping."""
    reject_unknown_sections(data, {cls.SECTION for cls in SECTIONS})
    parts = {}
    for cls in SECTIONS:
        table = data.get(cls.SECTION, {})
        if not isinstance(table, dict):
            raise ValueError(f"[{cls.SECTION}] must be a table")
        for name in table:
            if (cls.SECTION, name) in REMOVED:
                raise ValueError(REMOVED[cls.SECTION, name])
        parts[cls.SECTION] = read_section(cls, table, cls.SECTION)
    layout: LayoutKeys = parts.pop(LayoutKeys.SECTION)
    return RingConfig(layout=layout.layout(), **parts)


def read_config(path) -> RingConfig:
    """Read and validate a ring TOML file; errors name the file."""
    path = Path(path)
    data = read_toml_file(path, "ring config")
    try:
        return parse_config(data)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None


def config_fields(config: RingConfig) -> dict:
    """The config as plain values (SI), for the record of a run."""
    return dataclasses.asdict(config)


# The key list of the module docstring, from the fields (no docstring under python -OO).
if __doc__:
    __doc__ = __doc__.replace("{ring keys}", toml_layout(*SECTIONS))
