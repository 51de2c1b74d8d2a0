"""An animation of the erosion: the disks of every dump (or an even subsample), as a GIF.

Disks keep the colour band of their height at the leak start (as in Fig. 8), so the cave
and the sagging strata read as they develop. Kept small for a report: at most
``max_frames`` frames of a small figure.
"""
from __future__ import annotations

import pathlib

import numpy as np
from matplotlib.animation import PillowWriter

from cavein.coupling.report.run_data import RunData, read_dump
from cavein.coupling.report.strata import band_of, draw_disks
from cavein.coupling.report.style import draw_tunnel, strata_axes, subplots


def frame_picks(count: int, max_frames: int) -> np.ndarray:
    """Indices of an even subsample of ``count`` frames, the first and last always kept.

    Examples
    --------
    >>> frame_picks(5, 10).tolist(), frame_picks(100, 4).tolist()
    ([0, 1, 2, 3, 4], [0, 33, 66, 99])
    """
    if count <= max_frames:
        return np.arange(count)
    return np.unique(np.linspace(0, count - 1, max_frames).astype(int))


def make_animation(run_dir, out_path, *, max_frames: int = 60, fps: int = 8, dpi: int = 80,
                   max_bytes: int = 5_000_000) -> pathlib.Path:
    """Write the erosion GIF of the run in ``run_dir`` to ``out_path``; returns the path.

    A GIF larger than ``max_bytes`` (fine-grained runs draw busy frames) is written again
    with half the frames, down to two.
    """
    if not (isinstance(max_frames, int) and max_frames >= 2):
        raise ValueError(f"max_frames = {max_frames!r} must be a whole number >= 2")
    run = RunData.open(run_dir)
    if not run.dumps:
        raise FileNotFoundError(f"no dumps in {pathlib.Path(run_dir) / 'dumps'}: nothing to animate")
    out_path = pathlib.Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    frames = max_frames
    while True:
        _write_gif(run, out_path, frame_picks(len(run.dumps), frames), fps, dpi)
        if out_path.stat().st_size <= max_bytes or frames <= 2:
            return out_path
        frames = max(2, frames // 2)


def _write_gif(run: RunData, out_path: pathlib.Path, picks: np.ndarray, fps: int, dpi: int) -> None:
    initial = run.first_dump()
    height = run.strata.domain.height
    aspect = height / run.strata.domain.width
    fig, ax = subplots(figsize=(5.0, 5.0 * aspect + 0.7), layout="constrained")
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(out_path), dpi=dpi):
        for pick in picks:
            time_s, path = run.dumps[pick]
            frame = read_dump(path, run.seconds_per_step)
            ax.clear()
            draw_disks(ax, frame, band_of(initial, frame, height))
            draw_tunnel(ax, run.strata)
            strata_axes(ax, run.strata)
            ax.set_title(f"t = {time_s:.3f} s, {initial.ids.size - frame.ids.size} disks lost", fontsize=9)
            writer.grab_frame()
