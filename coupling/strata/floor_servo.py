"""Raise the floor of a bed until the tunnel carries the soil it replaced.

In level ground the soil below a tunnel's place holds up the soil above it and the soil in
that place. Cut out and replaced by a fixed wall, the column above settles onto the crown
(gravity closes the grain-scale gaps there), but nothing closes the gaps at the invert: the
soil below only rebounds elastically, by microns. So the invert carries almost nothing and
the soil's resultant on the tunnel points down (quick preset, cut bed: -240 N/m against the
level ground's +163). The floor servo restores the invert's share without moving the tunnel:
it raises the box floor in steps, lets the bed come to rest after each, and measures the
soil's upward resultant on the wall, until that reaches ``1 - TOLERANCE`` of the buoyant
weight of the solid the cut removed (what the level ground held up there). Measured at
rest, because during a rise the moving column pushes on the invert far harder than it rests
on it (quick preset: 189 N/m while rising at 2 mm/s, 9 N/m once at rest). The floor only
rises: lowering it unloads the invert far more than the same rise loaded it (tiny case:
+40 N/m at 0.22 mm, -23 N/m back at 0.18 mm), so a servo that goes both ways hunts. The steps
follow the secant of the resultant against the rise, between ``MIN_STEP`` and ``MAX_STEP``
(in d_min). The floor's final height is part of the bed (``Bed.floor``): every later stage
puts its floor there.

Examples
--------
>>> next_rise(0.0, 10.0, None, target=100.0, d_min=0.005)
2e-05
>>> round(next_rise(2e-05, 50.0, (0.0, 10.0), target=100.0, d_min=0.005), 9)
4.5e-05
>>> round(next_rise(2e-05, 5.0, (0.0, 10.0), target=100.0, d_min=0.005), 9)
4e-05
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cavein.coupling.config.strata import StrataConfig
from cavein.coupling.lammps.wall import wall_contacts

MAX_RATE = 2e-3        # m/s: how fast the floor moves between two rests
FIRST_STEP = 0.004     # x d_min: a rise while no secant is known (or the last one fell)
MIN_STEP = 0.0005      # x d_min
MAX_STEP = 0.01        # x d_min
TOLERANCE = 0.05       # the servo stops at (1 - TOLERANCE) of the target or above
MAX_MOVES = 40         # moves after which the servo gives up
MAX_RISE = 1.0         # x d_max: the rise after which the servo gives up


@dataclass(frozen=True)
class FloorServo:
    """What the servo did: target and reached upward resultant of the soil on the wall at rest
    (N/m), the floor's rise (m), the moves it took and the simulated time (s)."""

    target: float
    reached: float
    rise: float
    moves: int
    time: float


def next_rise(rise: float, resultant: float, previous: tuple[float, float] | None, target: float,
              d_min: float) -> float:
    """The floor height (m) to try next, from the last rest ``(rise, resultant)`` and the one
    before it (``previous``; None at the start): the secant's step, or ``FIRST_STEP`` while the
    secant does not rise, within ``MIN_STEP`` and ``MAX_STEP``."""
    step = FIRST_STEP * d_min
    if previous is not None and rise > previous[0] and resultant > previous[1]:
        step = (target - resultant) * (rise - previous[0]) / (resultant - previous[1])
    return rise + float(np.clip(step, MIN_STEP * d_min, MAX_STEP * d_min))


def upward_resultant(lmp) -> float:
    """The vertical force (N/m, up positive) of the soil on the tunnel wall, over all ranks.

    Summed with ``math.fsum`` (correctly rounded whatever the order or the CPU's SIMD): the
    servo's steps follow from it, and a last-bit difference would give another host another bed.
    """
    _, _, _, fy = wall_contacts(lmp)
    return -math.fsum(fy.tolist())


def _move_floor(lmp, start: float, end: float, dt: float) -> None:
    steps = max(1, int(math.ceil(abs(end - start) / (MAX_RATE * dt))))
    lmp.set_internal_variable("floor_base", start)
    lmp.set_internal_variable("floor_t0", lmp.get_thermo("time"))
    lmp.set_internal_variable("floor_rate", (end - start) / (steps * dt))
    lmp.command(f"run {steps} pre no post no")
    lmp.set_internal_variable("floor_base", end)
    lmp.set_internal_variable("floor_rate", 0.0)


def _rest(lmp, settle_steps: int, settle_speed: float) -> None:
    lmp.command(f"fix floor_rest all halt 500 v_rms_speed < {settle_speed!r} error continue")
    lmp.command(f"run {settle_steps} post no")
    lmp.command("unfix floor_rest")
    # A run that a halt ended leaves the wall's per-atom contact array unset: refresh it.
    lmp.command("run 0 post no")


def raise_floor(lmp, config: StrataConfig, target: float, dt: float, settle_steps: int,
                settle_speed: float) -> FloorServo:
    """Raise the floor of ``strata_tunnel.in``'s bed in ``lmp`` until the soil's upward
    resultant on the wall at rest reaches ``1 - TOLERANCE`` of ``target`` (N/m)."""
    start = lmp.get_thermo("time")
    _rest(lmp, settle_steps, settle_speed)
    rise, resultant, previous, moves = 0.0, upward_resultant(lmp), None, 0
    while resultant < (1.0 - TOLERANCE) * target:
        if moves == MAX_MOVES or rise > MAX_RISE * config.particles.d_max:
            raise RuntimeError(f"the floor servo stopped after {moves} moves ({rise * 1e3:.3g} mm): the soil's "
                               f"upward resultant on the tunnel is {resultant:.4g} N/m at rest, the target "
                               f"{target:.4g} N/m")
        new = next_rise(rise, resultant, previous, target, config.particles.d_min)
        _move_floor(lmp, rise, new, dt)
        _rest(lmp, settle_steps, settle_speed)
        previous, rise, moves = (rise, resultant), new, moves + 1
        resultant = upward_resultant(lmp)
        lmp.command(f'print "floor servo: move {moves}, floor {rise:.6e} m, uplift {resultant:.6g} N/m '
                    f'(target {target:.6g})"')
    return FloorServo(target=target, reached=resultant, rise=rise, moves=moves, time=lmp.get_thermo("time") - start)
