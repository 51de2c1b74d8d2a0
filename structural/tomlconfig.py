"""Read a ring config from TOML (units in the key names) into :class:`RingConfig` (SI).

Every key is optional; unknown sections or keys are rejected with a message
naming them, and out-of-range values raise ``ValueError`` naming the TOML key.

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
"""
from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from pathlib import Path

from structural.config import (PAPER_JOINTS_DEG, SHANGHAI_FIRST_JOINT_DEG, SHANGHAI_SEGMENTS_DEG,
                               Geometry, Joints, Layout, Lining, Loading, RingConfig, Soil, Solver)

MM, MPA = 1e-3, 1e6

# section -> toml key -> (field, factor to SI); factor None: copy as is
KEYS = {
    "geometry": {
        "outer_diameter_mm": ("outer_diameter", MM), "thickness_mm": ("thickness", MM),
        "width_mm": ("width", MM), "similarity_ratio": ("similarity_ratio", None),
        "prototype_outer_diameter_m": ("prototype_outer_diameter", 1.0),
        "prototype_thickness_m": ("prototype_thickness", 1.0),
        "prototype_width_m": ("prototype_width", 1.0),
        "prototype_strength_MPa": ("prototype_strength", MPA),
    },
    "lining": {
        "compressive_strength_MPa": ("compressive_strength", MPA),
        "elastic_modulus_MPa": ("elastic_modulus", MPA),
        "tensile_strength_ratio": ("tensile_strength_ratio", None),
        "residual_strength_ratio": ("residual_strength_ratio", None),
        "ultimate_strain_ratio": ("ultimate_strain_ratio", None),
        "poisson_ratio": ("poisson_ratio", None), "density_kg_m3": ("density", 1.0),
        "section": ("section", None), "concrete_layers": ("concrete_layers", None),
        "steel_positions_mm": ("steel_positions", MM), "steel_areas_mm2": ("steel_areas", MM ** 2),
        "steel_modulus_MPa": ("steel_modulus", MPA), "steel_yield_MPa": ("steel_yield", MPA),
        "steel_hardening_ratio": ("steel_hardening_ratio", None),
    },
    "joints": {
        "model": ("model", None), "compression_springs": ("compression_springs", None),
        "contact_height_mm": ("contact_height", MM),
        "contact_stiffness_MPa_per_mm": ("contact_stiffness", MPA / MM),
        "bolt_position_mm": ("bolt_position", MM), "bolt_stiffness_N_per_mm": ("bolt_stiffness", 1 / MM),
        "bolt_yield_N": ("bolt_yield", 1.0), "shear_stiffness_N_per_mm": ("shear_stiffness", 1 / MM),
    },
    "soil": {"springs": ("springs", None), "young_modulus_MPa": ("young_modulus", MPA),
             "poisson_ratio": ("poisson_ratio", None), "modulus_MPa_per_m": ("modulus", MPA)},
    "loading": {"follower": ("follower", None), "self_weight": ("self_weight", None),
                "gravity_m_s2": ("gravity", 1.0), "water": ("water", None),
                "negative_pressure": ("negative_pressure", None)},
    "solver": {
        "elements": ("elements", None), "load_steps": ("load_steps", None),
        "max_iterations": ("max_iterations", None), "tolerance": ("tolerance", None),
        "min_step": ("min_step", None), "arc_length_steps": ("arc_length_steps", None),
        "collapse_convergence_ratio": ("collapse_convergence_ratio", None),
        "stability_ratio": ("stability_ratio", None),
        "dynamic_moments": ("dynamic_moments", None), "hht_alpha": ("hht_alpha", None),
        "rise_time_s": ("rise_time", 1.0), "duration_s": ("duration", 1.0),
        "time_step_s": ("time_step", 1.0), "damping_ratio": ("damping_ratio", None),
    },
}
LAYOUT_KEYS = ("preset", "segments_deg", "first_joint_deg", "joints_deg", "rotation_deg")
CLASSES = {"geometry": Geometry, "lining": Lining, "joints": Joints, "soil": Soil,
           "loading": Loading, "solver": Solver}


def _convert(value, factor, switch: bool = False):
    # A switch takes true or false only: the string "false" is truthy and would turn it on.
    if switch and not isinstance(value, bool):
        raise ValueError(f"expected true or false (a TOML boolean, without quotes), got {value!r}")
    if factor is None:
        return tuple(value) if isinstance(value, list) else value
    if isinstance(value, list):
        values = [_convert(v, factor) for v in value]
        return tuple(values)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"expected a number, got {value!r}")
    if not math.isfinite(value):
        raise ValueError(f"expected a finite number, got {value!r}")
    return float(value) * factor


def _build(section: str, table: dict):
    cls = CLASSES[section]
    switches = {f.name for f in dataclasses.fields(cls) if isinstance(f.default, bool)}
    kwargs = {}
    for key, value in table.items():
        field, factor = KEYS[section][key]
        try:
            kwargs[field] = _convert(value, factor, switch=field in switches)
        except ValueError as exc:
            raise ValueError(f"{section}.{key}: {exc}") from None
    try:
        return cls(**kwargs)
    except (ValueError, TypeError) as exc:
        msg = str(exc)
        # "section.field must be X, got SI": the key as written, with the value as written.
        for key, (field, _) in KEYS[section].items():
            found = re.fullmatch(rf"{section}\.{field} must be (.*), got .*", msg, flags=re.S)
            if found and key in table:
                raise ValueError(f"{section}.{key} = {_written(table[key])} is out of range: must be "
                                 f"{found.group(1)}" + ("" if KEYS[section][key][1] in (None, 1.0) else
                                                       f" (checked in SI: {section}.{field})")) from None
        for key, (field, _) in KEYS[section].items():
            if key == field:
                continue
            msg = re.sub(rf"\b{section}\.{field}\b", f"{section}.{key} ({section}.{field} in SI)", msg)
        if f"{section}." not in msg:
            msg = f"[{section}]: {msg}"
        raise ValueError(msg) from None


def _written(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:.10g}"
    return repr(value) if isinstance(value, str) else str(value)


def _layout(table: dict) -> Layout:
    preset = table.get("preset", "shanghai")
    rotation = float(table.get("rotation_deg", 0.0))
    if "joints_deg" in table:
        if "segments_deg" in table:
            raise ValueError("layout: give joints_deg or segments_deg, not both")
        return Layout.from_joints(table["joints_deg"], rotation)
    if "segments_deg" in table:
        return Layout(tuple(float(s) for s in table["segments_deg"]),
                      float(table.get("first_joint_deg", 0.0)), rotation)
    if preset == "shanghai":
        return Layout(SHANGHAI_SEGMENTS_DEG, float(table.get("first_joint_deg", SHANGHAI_FIRST_JOINT_DEG)), rotation)
    if preset == "paper":
        return Layout.from_joints(PAPER_JOINTS_DEG, rotation)
    raise ValueError(f"layout.preset must be 'shanghai' or 'paper', got {preset!r}")


def parse_config(data: dict) -> RingConfig:
    """Build the config from a parsed TOML mapping."""
    allowed = set(KEYS) | {"layout"}
    for section, table in data.items():
        if section not in allowed:
            raise ValueError(f"unknown section [{section}]; allowed: {', '.join(sorted(allowed))}")
        if not isinstance(table, dict):
            raise ValueError(f"[{section}] must be a table")
        keys = LAYOUT_KEYS if section == "layout" else tuple(KEYS[section])
        for key in table:
            if section == "solver" and key == "four_hinge_collapse":
                raise ValueError("solver.four_hinge_collapse was removed (issue 17): collapse is a loss of "
                                 "equilibrium; four plastic hinges are reported as 'four_hinge_mechanism'")
            if key not in keys:
                raise ValueError(f"unknown key '{section}.{key}'; allowed keys in [{section}]: "
                                 f"{', '.join(keys)}")
    parts = {s: _build(s, data.get(s, {})) for s in CLASSES}
    return RingConfig(layout=_layout(data.get("layout", {})), **parts)


def read_config(path) -> RingConfig:
    """Read and validate a ring TOML file."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path}: is a directory, not a ring config (TOML)")
    with path.open("rb") as fh:
        try:
            data = tomllib.load(fh)
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise ValueError(f"{path}: not valid TOML: {exc}") from None
    try:
        return parse_config(data)
    except ValueError as exc:
        raise ValueError(f"{path}: {exc}") from None


def config_fields(config: RingConfig) -> dict:
    """The config as plain values (SI), for the record of a run."""
    return dataclasses.asdict(config)
