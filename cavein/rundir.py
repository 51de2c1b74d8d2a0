"""A finished (or stopped) run directory, opened for analysis: :func:`open_run` gives a
:class:`Run` with the series as numpy, pandas or xarray, the key moments, the ring's result
and the config.

What it reads (see :mod:`cavein.coupling.study.run` for the whole layout)::

    DIR/series.h5          one row per coupling interval (required)
    DIR/summary.json       key moments, config, figures (written by the post-processing)
    DIR/ring/ring.json     the ring at the key moments
    DIR/ring/nodes.csv     its nodes, moment by moment
    DIR/config.toml        the config as given, where the run copied it

A run that never reached its post-processing (a ``cavein strata`` run, or one stopped
early) opens with its series only: no moments, no ring, the leakage settings as config.

Units are the series' own (its column names say them: ``time_s``, ``sector_pressure_kpa``,
``layer_settlement_m``); pandas frames carry them in ``frame.attrs["units"]``, xarray
variables and coordinates in ``.attrs["units"]``.

Examples
--------
A made-up two-row run folder (a real one is written by ``cavein run``):

>>> import tempfile, pathlib
>>> from cavein.coupling.output.series import Column, TimeSeriesWriter
>>> folder = pathlib.Path(tempfile.mkdtemp())
>>> columns = [Column("time_s", "s"), Column("sector_pressure_kpa", "kPa", 12),
...            Column("layer_settlement_m", "m", 2), Column("inrush_count", "1", dtype="int64")]
>>> with TimeSeriesWriter.create(folder / "series.h5", columns, {"layer_heights_m": [0.0, 0.01]}) as out:
...     for k in range(2):
...         out.append({"time_s": 0.01 * (k + 1), "sector_pressure_kpa": [1.0 + k] * 12,
...                     "layer_settlement_m": [0.0, 1e-3 * k], "inrush_count": 3 * k})
>>> run = open_run(folder)
>>> run.time_s.tolist(), run.moments, run.ring is None
([0.01, 0.02], [], True)
>>> run.to_pandas("sector_pressure_kpa")[30].tolist()
[1.0, 2.0]
>>> run.to_pandas()["inrush_count"].tolist(), run.to_pandas().attrs["units"]["inrush_count"]
([0, 3], '1')
>>> ds = run.to_xarray()
>>> ds["layer_settlement_m"].sel(layer=1).values.tolist(), ds["layer_settlement_m"].attrs["units"]
([0.0, 0.001], 'm')
>>> dict(ds.sizes), ds["sector_angle"].attrs["units"], ds["layer_height"].values.tolist()
({'time': 2, 'sector_angle': 12, 'layer': 2}, 'deg', [0.0, 0.01])
"""
from __future__ import annotations

import importlib
import json
import pathlib
import tomllib
from dataclasses import dataclass, field

import numpy as np

from cavein.coupling.leakage.moments import KeyMoment
from cavein.coupling.output.series import TimeSeries, read_time_series
from cavein.structural.angles import SECTOR_ANGLES
from cavein.structural.results import RingResult

EXTRA = "analysis"  # the optional dependencies of pyproject.toml that bring pandas and xarray
TIME, SECTOR, LAYER = "time", "sector_angle", "layer"
_COORD_ATTRS = {
    TIME: {"units": "s", "long_name": "time since the start of the run"},
    SECTOR: {"units": "deg", "long_name": "centre of the 30 deg sector, from the crown, clockwise"},
    "layer_height": {"units": "m", "long_name": "height of the monitoring layer above the tunnel crown"},
}


def _optional(module: str, what: str):
    try:
        return importlib.import_module(module)
    except ImportError:
        raise ImportError(f"{what} needs {module}, an optional dependency of cavein: "
                          f"pip install 'cavein[{EXTRA}]' (or pip install {module})") from None


@dataclass(frozen=True)
class Run:
    """One run directory, read when opened (:func:`open_run`).

    Attributes
    ----------
    folder : pathlib.Path
        The run directory.
    series : cavein.coupling.output.series.TimeSeries
        The columns as numpy arrays (``series["time_s"]``), their ``units`` and the file's
        ``metadata``.
    layer_heights_m : tuple of float
        Height of each monitoring layer above the tunnel crown (m), in the order of the
        ``layer_*`` columns.
    summary : dict or None
        ``summary.json`` (None when the post-processing has not run).
    moments : list of cavein.coupling.leakage.moments.KeyMoment
        The key moments the post-processing found, in order (``row`` is their series row).
    ring : cavein.structural.results.RingResult or None
        The ring at the key moments (``ring/ring.json``).
    config : dict
        The config of the run: ``config.toml`` in the folder if the run copied it, else the
        study config as ``summary.json`` recorded it (the TOML document, units in the key
        names), else the leakage settings from ``series.h5`` (the run config's fields, SI).
    """

    folder: pathlib.Path
    series: TimeSeries = field(repr=False)
    layer_heights_m: tuple[float, ...]
    summary: dict | None = field(repr=False)
    moments: list[KeyMoment]
    ring: RingResult | None = field(repr=False)
    config: dict = field(repr=False)

    @property
    def time_s(self) -> np.ndarray:
        """Time of each series row (s)."""
        return self.series["time_s"]

    @property
    def figures(self) -> dict[int, pathlib.Path]:
        """The report's figures as PNG files, by the paper's figure number."""
        if self.summary is None:
            return {}
        return {int(f["number"]): self.folder / "figures" / f["png"] for f in self.summary["figures"]}

    def to_pandas(self, name: str | None = None):
        """The series as a ``pandas.DataFrame`` indexed by time (s).

        Parameters
        ----------
        name : str, optional
            None: every one-number column (inrush, flow rate, porosity, ...), one frame column
            each. A sector column (``sector_pressure_kpa``, ``sector_water_kpa``, ...): one
            frame column per sector, labelled by its angle (deg). A layer column
            (``layer_settlement_m``): one column per layer, labelled 0, 1, ... (their heights
            in ``attrs["layer_height_m"]``).

        Returns
        -------
        pandas.DataFrame
            ``attrs["units"]``: a dict column -> unit (``name`` None) or the column's unit.
        """
        pd = _optional("pandas", "Run.to_pandas")
        index = pd.Index(np.asarray(self.time_s, dtype=float), name="time_s")
        if name is None:
            scalars = {k: v for k, v in self.series.data.items() if v.ndim == 1 and k != "time_s"}
            frame = pd.DataFrame(scalars, index=index)
            frame.attrs["units"] = {k: self.series.units[k] for k in scalars}
            return frame
        values = self._column(name)
        if values.ndim != 2:
            raise ValueError(f"{name!r} is a one-number column: it is a column of to_pandas()")
        dim = _dimension(name)
        labels = {SECTOR: pd.Index(SECTOR_ANGLES.astype(float), name="sector_angle_deg"),
                  LAYER: pd.RangeIndex(values.shape[1], name="layer")}.get(dim)
        frame = pd.DataFrame(values, index=index, columns=labels)
        frame.attrs["units"] = self.series.units[name]
        if dim == LAYER:
            frame.attrs["layer_height_m"] = list(self.layer_heights_m)
        return frame

    def to_xarray(self):
        """The series as an ``xarray.Dataset``.

        Dimensions ``time`` (s), ``sector_angle`` (deg, the 12 sector centres from the
        crown, clockwise) and ``layer`` (with the coordinate ``layer_height``, m above the
        crown); every column is a variable with its ``units`` attribute, e.g.
        ``ds["sector_pressure_kpa"].sel(sector_angle=0)`` is the crown load.
        """
        xr = _optional("xarray", "Run.to_xarray")
        coords = {TIME: (TIME, np.asarray(self.time_s, dtype=float), _COORD_ATTRS[TIME]),
                  SECTOR: (SECTOR, SECTOR_ANGLES.astype(float), _COORD_ATTRS[SECTOR])}
        variables = {}
        for name, values in self.series.data.items():
            if name == "time_s":
                continue
            dims = (TIME,) if values.ndim == 1 else (TIME, _dimension(name))
            if dims[-1] == LAYER and LAYER not in coords:
                heights = np.asarray(self.layer_heights_m, dtype=float)
                if heights.size != values.shape[1]:
                    heights = np.full(values.shape[1], np.nan)
                coords["layer_height"] = (LAYER, heights, _COORD_ATTRS["layer_height"])
                coords[LAYER] = (LAYER, np.arange(values.shape[1]))
            variables[name] = (dims, values, {"units": self.series.units[name]})
        return xr.Dataset(variables, coords=coords, attrs={"source": str(self.folder)})

    def ring_nodes(self):
        """``ring/nodes.csv`` as a ``pandas.DataFrame`` (columns named with their units)."""
        pd = _optional("pandas", "Run.ring_nodes")
        path = self.folder / "ring" / "nodes.csv"
        if not path.is_file():
            raise FileNotFoundError(f"{path}: no ring node table (the ring did not run, or the run "
                                    "predates nodes.csv; 'cavein report' writes it)")
        return pd.read_csv(path, comment="#")

    def _column(self, name: str) -> np.ndarray:
        if name not in self.series.data:
            raise KeyError(f"{self.folder / 'series.h5'} has no column {name!r}; columns: "
                           f"{', '.join(self.series.data)}")
        return self.series.data[name]


def _dimension(name: str) -> str:
    """The second dimension of a vector column, from its name."""
    if name.startswith("sector_"):
        return SECTOR
    if name.startswith("layer_"):
        return LAYER
    return f"{name}_index"


def open_run(folder) -> Run:
    """Open a run directory written by ``cavein run`` (or ``cavein strata``).

    Parameters
    ----------
    folder : str or path
        The run directory (``--out`` of the run).

    Returns
    -------
    Run
        Raises FileNotFoundError naming the folder when it holds no ``series.h5``.
    """
    folder = pathlib.Path(folder)
    path = folder / "series.h5"
    if not path.is_file():
        raise FileNotFoundError(f"{folder}: no series.h5 here, so not a cavein run directory")
    series = read_time_series(path)
    summary = _read_json(folder / "summary.json")
    ring = RingResult.read_json(folder / "ring" / "ring.json") if (folder / "ring" / "ring.json").is_file() else None
    return Run(folder=folder, series=series, layer_heights_m=_layer_heights(series), summary=summary,
               moments=_moments(summary, series), ring=ring, config=_config(folder, summary, series))


def _read_json(path: pathlib.Path) -> dict | None:
    if not path.is_file():
        return None
    with path.open() as fh:
        return json.load(fh)


def _layer_heights(series: TimeSeries) -> tuple[float, ...]:
    text = series.metadata.get("layer_heights_m")
    return tuple(float(h) for h in (json.loads(text) if isinstance(text, str) else text or ()))


def _moments(summary: dict | None, series: TimeSeries) -> list[KeyMoment]:
    if summary is None:
        return []
    times = np.asarray(series["time_s"], dtype=float)
    return [KeyMoment(number=int(m["number"]), kind=m["kind"], time_s=float(m["time_s"]),
                      crown_pressure_kpa=float(m["crown_pressure_kpa"]),
                      row=int(np.argmin(np.abs(times - m["time_s"]))))
            for m in summary["key_moments"]]


def _config(folder: pathlib.Path, summary: dict | None, series: TimeSeries) -> dict:
    copy = folder / "config.toml"
    if copy.is_file():
        with copy.open("rb") as fh:
            return tomllib.load(fh)
    if summary is not None and "config" in summary:
        return summary["config"]
    text = series.metadata.get("config")
    return json.loads(text) if isinstance(text, str) else dict(text or {})
