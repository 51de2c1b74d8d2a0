"""What a run may count: steps, cells, disks and samples within the engine's integers and memory.

Checked with the config (:class:`cavein.coupling.config.run.RunConfig`), so that ``cavein plan``,
``cavein config FILE`` and every run refuse a model that cannot run before any work, naming
the key the user wrote and the largest (or smallest) value that fits:

* LAMMPS (its default ``smallbig`` build) counts the steps of one ``run``, the steps between
  two dumps and the rows of a fix's window in 32-bit integers (``MAXSMALLINT``,
  2^31 - 1), atom IDs in 32-bit integers too, and the step number in a 64-bit one;
* the flow grid's cells are indexed in 32-bit integers (the plugin's grid, scipy's sparse
  matrix of the 5-point Darcy stencil, 5 entries a cell);
* memory: the direct flow solve takes about :data:`BYTES_PER_PRESSURE_CELL` a pressure cell
  (measured with scipy's ``spsolve`` on the 5-point Laplacian: 1.6, 1.8 and 2.1 kB per
  cell at 9e4, 3.6e5 and 1e6 cells, peak resident set), a disk about 1.12 kB
  (:data:`cavein.coupling.study.plan.MEASURED`), against this machine's physical memory.
"""
from __future__ import annotations

import math
import os

#: LAMMPS's MAXSMALLINT: the largest step count of one run, dump interval, window length.
LAMMPS_INT = 2 ** 31 - 1
#: LAMMPS's MAXBIGINT: the largest step number.
LAMMPS_BIGINT = 2 ** 63 - 1
#: Flow cells: 5 matrix entries a cell within a 32-bit index.
MAX_CELLS = LAMMPS_INT // 5
BYTES_PER_PRESSURE_CELL = 2100.0
BYTES_PER_DISK = 1120.0


def physical_memory() -> int | None:
    """Bytes of physical memory of this machine; None if it cannot be read."""
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return None


def gib(n: float) -> str:
    n = n / 2 ** 30
    return f"{n:,.1f} GiB" if n < 1e6 else f"{n:.3g} GiB"


def estimated_disks(strata) -> int:
    """Disks of the packing by area (soil area times solid fraction over the mean disk
    area of a uniform diameter distribution), without drawing them."""
    box, particles = strata.domain, strata.particles
    a, b = particles.d_min, particles.d_max
    mean_square = (a * a + a * b + b * b) / 3.0
    return int(box.width * box.height * (1.0 - particles.target_porosity) / (math.pi / 4.0 * mean_square))


def check_counts(config, name) -> None:
    """Refuse ``config`` (a RunConfig) if it counts beyond what the engine or memory allow;
    ``name(field)`` gives the TOML name of a ``[coupling]`` key. Raises ValueError."""
    coupling = config.coupling
    steps = config.steps_per_interval
    if steps > LAMMPS_INT:
        raise ValueError(f"{name('interval')} = {coupling.interval:g} s is out of range: it takes {steps:,} steps "
                         f"of {config.timestep:.3g} s, more than LAMMPS runs at once ({LAMMPS_INT:,}): must be "
                         f"<= {LAMMPS_INT * config.timestep:.4g} s")
    if steps * coupling.snapshot_every > LAMMPS_INT:
        raise ValueError(f"{name('snapshot_every')} = {coupling.snapshot_every:.6g} is out of range: must be a whole "
                         f"number <= {LAMMPS_INT // steps:,} (LAMMPS counts the {steps:,} steps of an interval times "
                         f"it, the steps between two dumps, in a 32-bit integer)")
    if coupling.checkpoint_every > LAMMPS_INT:
        raise ValueError(f"{name('checkpoint_every')} = {coupling.checkpoint_every:.6g} is out of range: must be a "
                         f"whole number <= {LAMMPS_INT:,}")
    if config.intervals * steps > LAMMPS_BIGINT:
        raise ValueError(f"{name('duration')} = {coupling.duration:g} s is out of range: its "
                         f"{config.intervals * steps:.3g} steps exceed LAMMPS's step counter ({LAMMPS_BIGINT:.3g}): "
                         f"must be <= {LAMMPS_BIGINT // steps * coupling.interval:.3g} s")
    memory = physical_memory()
    # Imported here: the engine's module imports this package. Its sampling period, the rows
    # of the interval's window that fix sector/loads holds and rank 0 copies into the file.
    from cavein.coupling.engines.lammps import loads_every
    samples = steps // loads_every(config)
    need = samples * 13 * 8 * 3
    if memory is not None and need > memory:
        raise ValueError(f"{name('interval')} = {coupling.interval:g} s is out of range: its {samples:.3g} samples "
                         f"of the sector loads take about {gib(need)}, more than this machine's {gib(memory)}: "
                         f"must be <= {coupling.interval * memory / need:.3g} s")
    box = config.strata.domain
    nx, ny = (math.ceil(length / coupling.cell - 1e-9) for length in (box.width, box.height))
    cells = nx * ny * coupling.refine ** 2
    need = cells * BYTES_PER_PRESSURE_CELL
    smallest = math.sqrt(box.width * box.height / MAX_CELLS) * coupling.refine
    if cells > MAX_CELLS or (memory is not None and need > memory):
        fits = f"at most {MAX_CELLS:,} cells (32-bit cell indices)"
        if memory is not None and need > memory:
            fits += f" and about {BYTES_PER_PRESSURE_CELL / 1e3:.1f} kB a pressure cell in this machine's {gib(memory)}"
            smallest = max(smallest, math.sqrt(box.width * box.height * BYTES_PER_PRESSURE_CELL / memory)
                           * coupling.refine)
        raise ValueError(f"{name('cell')} = {coupling.cell * 1e3:g} mm is out of range: it makes {nx:,} x {ny:,} "
                         f"porosity cells ({cells:.3g} pressure cells, about {gib(need)} for the flow solve): "
                         f"must be >= {smallest * 1e3:.3g} mm ({fits})")
    disks = estimated_disks(config.strata)
    need = disks * BYTES_PER_DISK
    if disks > LAMMPS_INT or (memory is not None and need > memory):
        why = (f"more than LAMMPS's 32-bit atom IDs ({LAMMPS_INT:,})" if disks > LAMMPS_INT
               else f"about {gib(need)}, more than this machine's {gib(memory)}")
        raise ValueError(f"strata.particles.d_min_mm = {config.strata.particles.d_min * 1e3:g} and d_max_mm = "
                         f"{config.strata.particles.d_max * 1e3:g} fill the {box.width * 1e3:g} x "
                         f"{box.height * 1e3:g} mm box with about {disks:.3g} disks, {why}: choose larger disks "
                         "or a smaller box (strata.domain)")
