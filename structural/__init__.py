"""cavein's structural part: a nonlinear segmental ring driven to collapse by earth pressure.

A 2D ring of shield-tunnel segments (geometrically exact, shear-deformable
layered beams assembled with scikit-fem), longitudinal joints of contact
springs and a bolt, compression-only soil springs, follower earth pressure;
static path following (Newton, arc-length), HHT dynamics, a load sequence
with hinge tracking and collapse detection. SI units inside; the TOML config,
the load CSV and ``ring.json`` state their units in their key names.

Public API
----------
RingConfig (and Geometry, Layout, Lining, Joints, Soil, Loading, Solver)
    parameters, SI; ``read_config(path)`` reads a TOML file.
LoadTable.read_csv(path), LoadState
    earth pressure at the 12 sector angles (kPa), moment by moment.
analyse(config, table) -> RingResult
    the sequence; ``RingResult.moments`` are MomentRecord with NodeRecord nodes,
    ``RingResult.write_json(path)`` writes ring.json atomically.
RingModel, follow_path, integrate, critical_pressure
    the assembled ring, static path following, HHT dynamics, buckling check.

Examples
--------
>>> import numpy as np
>>> import cavein.structural
>>> table = cavein.structural.LoadTable((cavein.structural.LoadState(1, pressure_kpa=np.full(12, 8.0)),))
>>> cavein.structural.analyse(cavein.structural.RingConfig(), table).moments[0].collapsed
False
"""
from cavein.structural.buckling import critical_pressure
from cavein.structural.config import Geometry, Joints, Layout, Lining, Loading, RingConfig, Soil, Solver
from cavein.structural.dynamic import integrate
from cavein.structural.loads import LoadState, LoadTable
from cavein.structural.model import LoadLevel, RingModel
from cavein.structural.results import MomentRecord, NodeRecord, RingResult
from cavein.structural.sequence import analyse
from cavein.structural.static import follow_path
from cavein.structural.tomlconfig import read_config

__all__ = ["Geometry", "Joints", "Layout", "Lining", "Loading", "RingConfig", "Soil", "Solver",
           "LoadState", "LoadTable", "LoadLevel", "RingModel", "MomentRecord", "NodeRecord",
           "RingResult", "analyse", "follow_path", "integrate", "critical_pressure", "read_config"]
