"""Steady Darcy flow on the cell grid: ``div(k grad h) = 0`` for total head ``h = p/gamma_w + y``.

Units at this boundary: lengths and heads in m (``y`` is elevation), hydraulic conductivity
``k`` in m/s, pressure in Pa, ``gamma_w`` in N/m^3; flow rates are per metre of tunnel
(m^3/s/m), fluxes positive in +x / +y.

Discretisation: cell-centred finite volumes. The transmissibility of a face between cells
P and Q is ``k_f * (face length) / (centre distance)`` with the harmonic mean
``k_f = 2 k_P k_Q / (k_P + k_Q)`` (exact for layered media). A Dirichlet head on a domain
side acts at the face itself, half a cell from the centre (``T = k_P * length / (d/2)``),
so no cell value is overwritten. Inactive cells have zero conductance; Dirichlet ("fixed")
cells are eliminated from the unknowns and the net flux into them is reported.

Two layers: :func:`solve_darcy` is the general core (any conductivity field, heads on the
four sides, fixed cells, inactive cells, partially open faces); :func:`build_tunnel_flow`
sets up the paper's model test (hydrostatic far field, p = 0 at the opening, impermeable
tunnel) once, and :meth:`TunnelFlowModel.solve` is then called every coupling interval.

Examples
--------
>>> from cavein.coupling.geometry.grid import CellGrid
>>> from cavein.coupling.geometry.tunnel import TunnelGeometry, opening_arc
>>> grid = CellGrid(x0=0.0, y0=0.0, dx=0.02, dy=0.02, nx=40, ny=33)
>>> tunnel = TunnelGeometry(cx=0.4, cy=0.198, radius=0.062)
>>> model = build_tunnel_flow(grid, tunnel, opening_arc(285.0, 0.05, 0.062), water_table=0.66)
>>> field = model.solve(np.full(grid.shape, 1.33e-4))
>>> field.opening_flow_rate > 0, abs(field.mass_balance_residual) < 1e-12
(True, True)
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components
from scipy.sparse.linalg import splu, spsolve

from cavein.coupling.flow.wall_drain import WallDrain, wall_drain
from cavein.coupling.flow.water import GAMMA_W
from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.geometry.tunnel import TunnelGeometry

SIDES = ("left", "right", "bottom", "top")


@dataclass(frozen=True)
class BoundaryHeads:
    """Total head (m) held on each side of the grid; ``None`` means no flow through that side.

    A value is a scalar or one value per boundary face (``ny`` for left/right, ``nx`` for
    bottom/top), acting at the face centres.
    """

    left: float | np.ndarray | None = None
    right: float | np.ndarray | None = None
    bottom: float | np.ndarray | None = None
    top: float | np.ndarray | None = None

    @classmethod
    def uniform(cls, head: float) -> "BoundaryHeads":
        """The same head on all four sides (hydrostatic everywhere for a water table at ``head``)."""
        return cls(left=head, right=head, bottom=head, top=head)

    def side(self, grid: CellGrid, name: str) -> np.ndarray | None:
        value = getattr(self, name)
        if value is None:
            return None
        count = grid.ny if name in ("left", "right") else grid.nx
        array = np.broadcast_to(np.asarray(value, dtype=float), (count,)) if np.ndim(value) == 0 \
            else np.asarray(value, dtype=float)
        if array.shape != (count,):
            raise ValueError(f"boundary.{name} needs 1 or {count} values, got shape {array.shape}")
        if not np.all(np.isfinite(array)):
            raise ValueError(f"boundary.{name} head must be finite (no NaN/inf)")
        return array


@dataclass(frozen=True)
class SideFlow:
    """Water through one side of the grid, m^3/s per metre: both parts are >= 0."""

    inflow: float
    outflow: float

    @property
    def net(self) -> float:
        return self.inflow - self.outflow


@dataclass(frozen=True, eq=False)
class FlowField:
    """A solved flow field. Cell arrays are shaped ``grid.shape``, NaN on inactive cells.

    Attributes
    ----------
    head, pressure : total head (m) and pore pressure ``gamma_w (h - y)`` (Pa).
    gradient_x, gradient_y : hydraulic gradient ``i = -grad h`` (dimensionless), the mean
        of the cell's two opposite faces, each from its flux and the cell's own ``k``.
    velocity_x, velocity_y : Darcy (superficial) velocity ``k i`` (m/s).
    flux_x, flux_y : face fluxes (m^3/s/m), shaped ``(ny, nx+1)`` and ``(ny+1, nx)``.
    boundary : water through each side, see :class:`SideFlow`.
    fixed_inflow : net flow (m^3/s/m) from the soil into the fixed cells.
    drain, drain_inflow : the drained wall (:class:`~cavein.coupling.flow.wall_drain.WallDrain`, or
        None) and the flow (m^3/s/m) from the soil through it.
    pressure_for_drag : :meth:`drag_pressure` with nothing drained.
    """

    grid: CellGrid
    head: np.ndarray
    pressure: np.ndarray
    gradient_x: np.ndarray
    gradient_y: np.ndarray
    velocity_x: np.ndarray
    velocity_y: np.ndarray
    flux_x: np.ndarray
    flux_y: np.ndarray
    boundary: dict[str, SideFlow]
    fixed_inflow: float
    active: np.ndarray
    fixed: np.ndarray
    gamma_w: float
    drain: WallDrain | None = None
    drain_inflow: float = 0.0

    def drag_pressure(self, drained: np.ndarray | None = None) -> np.ndarray:
        """The pore pressure (Pa) the drag fix gets, on every cell.

        Active cells keep their solved pressure; ``drained`` cells (inactive ones open to the
        air, such as the tunnel behind an opening) are held at p = 0; every other inactive
        cell takes the discrete harmonic (Laplace) extension of those, so bilinear
        interpolation of cell values sees no artificial jump at a closed wall, and the
        wall's neighbours feel no gradient towards it. Next to drained cells the disks feel
        the full gradient out of the soil instead. The tunnel cells behind a drained wall
        take the ghost pressures that put p = 0 on the wall itself
        (:meth:`WallDrain.ghost_pressure`).
        """
        known = self.active.copy() if drained is None else self.active | drained
        values = np.where(self.active, self.pressure, 0.0)
        if self.drain is not None:
            cells, ghost = self.drain.ghost_pressure(values)
            values.flat[cells] = ghost
            known.flat[cells] = True
        return harmonic_fill(values, known)

    @property
    def pressure_for_drag(self) -> np.ndarray:
        return self.drag_pressure()

    @property
    def opening_flow_rate(self) -> float:
        """Flow into the tunnel opening (the drained wall and the fixed cells), m^3/s per
        metre, positive inwards."""
        return self.fixed_inflow + self.drain_inflow

    @property
    def mass_balance_residual(self) -> float:
        """Net boundary inflow minus the flow into the fixed cells (0 up to solver error)."""
        return sum(flow.net for flow in self.boundary.values()) - self.opening_flow_rate


def _cell_mask(grid: CellGrid, name: str, mask, default: bool) -> np.ndarray:
    if mask is None:
        return np.full(grid.shape, default)
    array = np.asarray(mask)
    if array.dtype != bool:
        raise ValueError(f"{name} must be a boolean mask, got dtype {array.dtype}")
    grid.require_shape(name, array)
    return array.reshape(grid.shape)


def _face_fraction(name: str, values, shape: tuple[int, int]) -> np.ndarray:
    if values is None:
        return np.ones(shape)
    array = np.asarray(values, dtype=float)
    if array.shape != shape:
        raise ValueError(f"{name} must be shaped {shape} (faces), got {array.shape}")
    if not np.all(np.isfinite(array)) or np.any((array < 0) | (array > 1)):
        raise ValueError(f"{name} (open face fraction) must lie in [0, 1]")
    return array


def _harmonic(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    total = a + b
    return np.divide(2.0 * a * b, total, out=np.zeros_like(total), where=total > 0)


def harmonic_fill(values: np.ndarray, known: np.ndarray) -> np.ndarray:
    """Copy of ``values`` with the unknown cells replaced by the discrete Laplace extension.

    Each unknown cell equals the mean of its in-grid 4-neighbours (the grid edge acts as a
    no-flux side); known cells are never changed. All zeros if nothing is known.

    >>> v = np.array([[1.0, 0.0, 3.0]]); harmonic_fill(v, np.array([[True, False, True]]))
    array([[1., 2., 3.]])
    """
    values = np.asarray(values, dtype=float)
    out = np.where(known, values, 0.0)
    unknown = ~known
    if not unknown.any() or not known.any():
        return out
    index = np.full(values.shape, -1)
    index[unknown] = np.arange(unknown.sum())
    rows, cols, diag = [], [], np.zeros(unknown.sum())
    rhs = np.zeros(unknown.sum())
    # Each in-grid neighbour pair (a, b), in both orientations, adds one Laplacian edge.
    for a, b in (((slice(None), slice(None, -1)), (slice(None), slice(1, None))),
                 ((slice(None, -1), slice(None)), (slice(1, None), slice(None)))):
        for p, q in ((a, b), (b, a)):
            ip, iq = index[p], index[q]
            rows_here = ip >= 0
            np.add.at(diag, ip[rows_here], 1.0)
            both = rows_here & (iq >= 0)
            rows.append(ip[both])
            cols.append(iq[both])
            to_known = rows_here & (iq < 0)
            np.add.at(rhs, ip[to_known], out[q][to_known])
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    n = unknown.sum()
    matrix = sp.csc_matrix((np.concatenate([diag, -np.ones(rows.size)]),
                            (np.concatenate([np.arange(n), rows]), np.concatenate([np.arange(n), cols]))),
                           shape=(n, n))
    out[unknown] = spsolve(matrix, rhs)
    return out


def _solve_linear(matrix: sp.csr_matrix, rhs: np.ndarray, method: str, tol: float) -> np.ndarray:
    if method == "direct":
        # The matrix is symmetric positive definite: a minimum-degree ordering of A + A^T with
        # diagonal pivots halves the factorisation time against spsolve's default COLAMD.
        factor = splu(matrix.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                      options={"SymmetricMode": True})
        return factor.solve(rhs)
    if method == "amg":
        try:
            import pyamg
        except ImportError as error:  # optional dependency (extra "amg")
            raise ImportError("method='amg' needs pyamg (pip install cavein[amg])") from error
        residuals: list[float] = []
        solver = pyamg.smoothed_aggregation_solver(matrix)
        x = solver.solve(rhs, tol=tol, accel="cg", maxiter=500, residuals=residuals)
        if residuals[-1] > 10 * tol * max(residuals[0], np.finfo(float).tiny):
            raise RuntimeError(f"AMG did not converge: relative residual {residuals[-1] / residuals[0]:.2e}")
        return x
    raise ValueError(f"method must be 'direct' or 'amg', got {method!r}")


def solve_darcy(grid: CellGrid, conductivity, boundary: BoundaryHeads, *, active=None,
                fixed=None, fixed_head=None, open_x=None, open_y=None, drain: WallDrain | None = None,
                gamma_w: float = GAMMA_W, method: str = "direct", tol: float = 1e-10) -> FlowField:
    """Solve steady Darcy flow on ``grid``.

    Parameters
    ----------
    conductivity : array, one value per cell, m/s; must be finite and > 0 on active cells
        (values on inactive cells are ignored).
    boundary : heads on the four sides (``None``: no flow).
    active : bool mask, default all; inactive cells carry no flow.
    fixed, fixed_head : bool mask of Dirichlet cells (must be active) and their head (m),
        scalar or per cell.
    open_x, open_y : open fraction in [0, 1] of each x-normal face ``(ny, nx+1)`` and
        y-normal face ``(ny+1, nx)``, multiplying its transmissibility (cut cells).
    drain : a drained stretch of a wall (heads held on the wall itself, reached from the
        active cells next to it; see :mod:`cavein.coupling.flow.wall_drain`).
    method : ``"direct"`` (SuperLU) or ``"amg"`` (pyamg smoothed aggregation + CG, to
        relative residual ``tol``).

    >>> grid = CellGrid(x0=0.0, y0=0.0, dx=1.0, dy=1.0, nx=4, ny=1)
    >>> f = solve_darcy(grid, np.ones(4), BoundaryHeads(left=1.0, right=0.0))
    >>> f.head.round(3).tolist(), round(f.boundary["left"].inflow, 3)
    ([[0.875, 0.625, 0.375, 0.125]], 0.25)
    """
    if not (np.isfinite(gamma_w) and gamma_w > 0):
        raise ValueError(f"gamma_w must be finite and > 0 N/m^3, got {gamma_w}")
    k = grid.require_shape("conductivity", conductivity)
    active = _cell_mask(grid, "active", active, True)
    fixed = _cell_mask(grid, "fixed", fixed, False)
    if np.any(fixed & ~active):
        raise ValueError("fixed cells must be active cells")
    if not active.any():
        raise ValueError("active mask has no active cell")
    k_active = k[active]
    if not np.all(np.isfinite(k_active)) or np.any(k_active <= 0):
        raise ValueError("conductivity must be finite and > 0 m/s on every active cell, got "
                         f"min {np.nanmin(k_active) if np.isfinite(k_active).any() else np.nan:g}"
                         f"{' and NaN/inf' if not np.all(np.isfinite(k_active)) else ''}")
    head_fixed = np.zeros(grid.shape)
    if fixed.any():
        if fixed_head is None:
            raise ValueError("fixed_head is required when fixed cells are given")
        values = np.broadcast_to(np.asarray(fixed_head, dtype=float), grid.shape) \
            if np.ndim(fixed_head) == 0 else grid.require_shape("fixed_head", fixed_head)
        if not np.all(np.isfinite(values[fixed])):
            raise ValueError("fixed_head must be finite on the fixed cells")
        head_fixed[fixed] = values[fixed]
    ny, nx = grid.shape
    open_x = _face_fraction("open_x", open_x, (ny, nx + 1))
    open_y = _face_fraction("open_y", open_y, (ny + 1, nx))
    sides = {name: boundary.side(grid, name) for name in SIDES}
    tx, ty = _transmissibilities(grid, np.where(active, k, 0.0), sides, open_x, open_y)
    # Side heads live in a ring of ghost cells half a cell beyond the boundary faces (the
    # boundary transmissibility already uses the half distance), so one stencil serves all.
    known = _ghosted(fixed, {name: None if v is None else np.ones(v.size, bool) for name, v in sides.items()})
    known_head = _ghosted(np.where(fixed, head_fixed, 0.0), sides)
    free = active & ~fixed
    n_free = int(free.sum())
    drain_t, drain_th = np.zeros(grid.shape), np.zeros(grid.shape)
    if drain is not None:
        if not np.all(free.flat[drain.cell]):
            raise ValueError("drain links must start at active cells that are not fixed")
        link = k.flat[drain.cell] * drain.conductance
        np.add.at(drain_t.reshape(-1), drain.cell, link)
        np.add.at(drain_th.reshape(-1), drain.cell, link * drain.head)
    head = known_head.copy()
    if n_free:
        index = np.full(grid.shape, -1)
        index[free] = np.arange(n_free)
        west, east, south, north = tx[:, :-1], tx[:, 1:], ty[:-1, :], ty[1:, :]
        neighbours = ((west, (slice(1, -1), slice(0, -2))), (east, (slice(1, -1), slice(2, None))),
                      (south, (slice(0, -2), slice(1, -1))), (north, (slice(2, None), slice(1, -1))))
        rhs = sum(t * known_head[at] for t, at in neighbours) + drain_th
        anchored = (sum(t * known[at] for t, at in neighbours) + drain_t) > 0
        ia, ib, tv = [], [], []
        for t, a, b in ((tx[:, 1:-1], index[:, :-1], index[:, 1:]), (ty[1:-1, :], index[:-1, :], index[1:, :])):
            link = (a >= 0) & (b >= 0) & (t > 0)
            ia.append(a[link])
            ib.append(b[link])
            tv.append(t[link])
        ia, ib, tv = np.concatenate(ia), np.concatenate(ib), np.concatenate(tv)
        _require_anchored(free, ia, ib, anchored[free])
        diag = (west + east + south + north + drain_t)[free]
        diagonal = np.arange(n_free)
        matrix = sp.csr_matrix((np.concatenate([diag, -tv, -tv]),
                                (np.concatenate([diagonal, ia, ib]), np.concatenate([diagonal, ib, ia]))),
                               shape=(n_free, n_free))
        head[1:-1, 1:-1][free] = _solve_linear(matrix, rhs[free], method, tol)
    field = _field(grid, k, head, tx, ty, active, fixed, gamma_w)
    if drain is None:
        return field
    link = k.flat[drain.cell] * drain.conductance
    inflow = float(np.sum(link * (head[1:-1, 1:-1].flat[drain.cell] - drain.head)))
    return dataclasses.replace(field, drain=drain, drain_inflow=inflow)


def _transmissibilities(grid: CellGrid, kk: np.ndarray, sides: dict, open_x: np.ndarray,
                        open_y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Face transmissibilities (m^2/s per metre): harmonic mean inside, half cell at the sides."""
    ny, nx, dx, dy = grid.ny, grid.nx, grid.dx, grid.dy
    tx = np.zeros((ny, nx + 1))
    ty = np.zeros((ny + 1, nx))
    tx[:, 1:-1] = _harmonic(kk[:, :-1], kk[:, 1:]) * dy / dx
    ty[1:-1, :] = _harmonic(kk[:-1, :], kk[1:, :]) * dx / dy
    if sides["left"] is not None:
        tx[:, 0] = 2.0 * kk[:, 0] * dy / dx
    if sides["right"] is not None:
        tx[:, -1] = 2.0 * kk[:, -1] * dy / dx
    if sides["bottom"] is not None:
        ty[0, :] = 2.0 * kk[0, :] * dx / dy
    if sides["top"] is not None:
        ty[-1, :] = 2.0 * kk[-1, :] * dx / dy
    return tx * open_x, ty * open_y


def _ghosted(cells: np.ndarray, sides: dict) -> np.ndarray:
    """``cells`` padded by one ghost ring holding the side values (zero/False where None)."""
    out = np.pad(cells, 1)
    for name, where in (("left", (slice(1, -1), 0)), ("right", (slice(1, -1), -1)),
                        ("bottom", (0, slice(1, -1))), ("top", (-1, slice(1, -1)))):
        if sides[name] is not None:
            out[where] = sides[name]
    return out


def _require_anchored(free: np.ndarray, ia, ib, anchored: np.ndarray) -> None:
    """Raise unless every connected group of free cells reaches a known head."""
    n = anchored.size
    graph = sp.coo_matrix((np.ones(ia.size), (ia, ib)), shape=(n, n))
    count, labels = connected_components(graph, directed=False)
    reached = np.bincount(labels, weights=anchored.astype(float), minlength=count) > 0
    floating = ~reached[labels]
    if floating.any():
        j, i = np.argwhere(free)[np.flatnonzero(floating)[0]]
        raise ValueError(f"{int(floating.sum())} active cells (e.g. row j={j}, column i={i}) are not "
                         "connected to any boundary head or fixed cell; the head there is undefined")


def _field(grid, k, ghosted_head, tx, ty, active, fixed, gamma_w) -> FlowField:
    g = np.where(np.pad(active, 1, constant_values=True), ghosted_head, 0.0)
    fx = tx * (g[1:-1, :-1] - g[1:-1, 1:])
    fy = ty * (g[:-1, 1:-1] - g[1:, 1:-1])
    head = ghosted_head[1:-1, 1:-1]
    boundary = {}
    for name, flux in (("left", fx[:, 0]), ("right", -fx[:, -1]), ("bottom", fy[0, :]), ("top", -fy[-1, :])):
        boundary[name] = SideFlow(inflow=float(flux[flux > 0].sum()),
                                  outflow=float(np.abs(flux[flux < 0]).sum()))
    net_in = fx[:, :-1] - fx[:, 1:] + fy[:-1, :] - fy[1:, :]
    nan = np.where(active, 1.0, np.nan)
    vx = 0.5 * (fx[:, :-1] + fx[:, 1:]) / grid.dy * nan
    vy = 0.5 * (fy[:-1, :] + fy[1:, :]) / grid.dx * nan
    kk = np.where(active, k, 1.0)
    _, y = grid.centres()
    pressure = gamma_w * (head - y) * nan
    return FlowField(grid=grid, head=head * nan, pressure=pressure, gradient_x=vx / kk, gradient_y=vy / kk,
                     velocity_x=vx, velocity_y=vy, flux_x=fx, flux_y=fy, boundary=boundary,
                     fixed_inflow=float(net_in[fixed].sum()),
                     active=active, fixed=fixed, gamma_w=gamma_w)


# --- the paper's model test -------------------------------------------------------------

def _arc_span(opening_deg: tuple[float, float]) -> tuple[float, float]:
    try:
        start, end = (float(a) for a in opening_deg)
    except (TypeError, ValueError) as error:
        raise ValueError(f"opening_deg must be two angles (start, end) in degrees, "
                         f"got {opening_deg!r}") from error
    if not all(np.isfinite(a) and 0.0 <= a <= 360.0 for a in (start, end)):
        raise ValueError(f"opening_deg angles must lie on the ring, in [0, 360] deg, got ({start}, {end})")
    span = 360.0 if (start, end) == (0.0, 360.0) else (end - start) % 360.0
    if span == 0.0:
        raise ValueError(f"opening_deg arc is empty: start = end = {start} (use (0, 360) for the full ring)")
    return start, span


@dataclass(frozen=True, eq=False)
class TunnelFlowModel:
    """The paper's flow set-up on a grid, built once by :func:`build_tunnel_flow`.

    ``active`` excludes the cells whose centre is inside the tunnel; ``drain`` links the soil
    cells in front of the opening to p = 0 on the wall itself; ``wall`` marks the soil cells
    the wall overlaps or that touch a tunnel cell; ``open_x``, ``open_y`` are the open
    fractions of the faces the wall cuts.
    """

    grid: CellGrid
    tunnel: TunnelGeometry
    opening_deg: tuple[float, float]
    water_table: float
    active: np.ndarray
    wall: np.ndarray
    drain: WallDrain
    open_x: np.ndarray
    open_y: np.ndarray
    gamma_w: float = GAMMA_W

    @property
    def boundary(self) -> BoundaryHeads:
        return BoundaryHeads.uniform(self.water_table)

    def solve(self, conductivity, method: str = "direct", tol: float = 1e-10) -> FlowField:
        """Solve for a conductivity field (m/s, one value per cell; inactive cells ignored)."""
        return solve_darcy(self.grid, conductivity, self.boundary, active=self.active,
                           drain=self.drain, open_x=self.open_x, open_y=self.open_y, gamma_w=self.gamma_w, method=method, tol=tol)


def _blocked_length(lo, hi, centre: float, radius: float, offset) -> np.ndarray:
    """Length of each segment [lo, hi] (at distance ``offset`` from the centre line) inside the circle."""
    half = np.sqrt(np.clip(radius ** 2 - offset ** 2, 0.0, None))
    return np.clip(np.minimum(hi, centre + half) - np.maximum(lo, centre - half), 0.0, None)


def build_tunnel_flow(grid: CellGrid, tunnel: TunnelGeometry, opening_deg: tuple[float, float],
                      water_table: float, *, domain: tuple[float, float, float, float] | None = None,
                      cut_faces: bool = True, gamma_w: float = GAMMA_W) -> TunnelFlowModel:
    """Set up the model test's flow problem.

    Boundary conditions (paper, section 3.1.2): head ``water_table`` on all four sides, i.e.
    p = 0 at the strata top when the water table is at the top and hydrostatic
    ``p = gamma_w (water_table - y)`` on the sides and bottom; the tunnel is impermeable; the
    wall is held at p = 0 over the opening's arc ``opening_deg = (start, end)`` (degrees from
    the crown, clockwise from ``start``; ``(0, 360)`` drains the whole ring), on the wall
    itself (:func:`~cavein.coupling.flow.wall_drain.wall_drain`).

    Cut cells: a cell is active (soil) iff its centre lies outside the tunnel circle. Faces
    the wall crosses keep only the open part of their length (``cut_faces=True``), so the
    ring's staircase does not add flow area. The *wall cells* are the active cells that the
    circle overlaps or that touch an inactive cell.

    Parameters
    ----------
    water_table : elevation (m) of the water table; must not be below the grid top
        (a free surface inside the grid is not modelled).
    domain : optional soil box ``(xlo, xhi, ylo, yhi)`` (m) the grid must cover.
    """
    for name, value in (("tunnel.cx", tunnel.cx), ("tunnel.cy", tunnel.cy), ("water_table", water_table)):
        if not np.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value}")
    if domain is not None and not grid.covers(*domain):
        raise ValueError(f"grid [{grid.x0}, {grid.x0 + grid.width}] x [{grid.y0}, {grid.y0 + grid.height}] m "
                         f"does not cover the domain (xlo, xhi, ylo, yhi) = {tuple(domain)}")
    top = grid.y0 + grid.height
    if water_table < top - 1e-12:
        raise ValueError(f"water_table must be >= the grid top {top:g} m, got {water_table:g} m")
    r, cx, cy = tunnel.radius, tunnel.cx, tunnel.cy
    if not (grid.x0 < cx - r and cx + r < grid.x0 + grid.width and grid.y0 < cy - r and cy + r < top):
        raise ValueError(f"tunnel (centre ({cx:g}, {cy:g}) m, radius {r:g} m) must lie inside the grid "
                         f"[{grid.x0:g}, {grid.x0 + grid.width:g}] x [{grid.y0:g}, {top:g}] m")
    start, span = _arc_span(opening_deg)

    x, y = grid.centres()
    active = ~tunnel.contains(x, y)
    gap_x = np.maximum(np.abs(x - cx) - grid.dx / 2, 0.0)
    gap_y = np.maximum(np.abs(y - cy) - grid.dy / 2, 0.0)
    overlapped = gap_x ** 2 + gap_y ** 2 < r ** 2
    padded = np.pad(~active, 1, constant_values=False)
    touches = padded[:-2, 1:-1] | padded[2:, 1:-1] | padded[1:-1, :-2] | padded[1:-1, 2:]
    wall = active & (overlapped | touches)
    drain = wall_drain(grid, tunnel, (start, (start + span) % 360.0) if span < 360.0 else (0.0, 360.0))

    open_x = np.ones((grid.ny, grid.nx + 1))
    open_y = np.ones((grid.ny + 1, grid.nx))
    if cut_faces:
        xf = grid.x0 + np.arange(grid.nx + 1) * grid.dx
        yf = grid.y0 + np.arange(grid.ny + 1) * grid.dy
        ylo, yhi = (yf[:-1])[:, None], (yf[1:])[:, None]
        open_x -= _blocked_length(ylo, yhi, cy, r, xf[None, :] - cx) / grid.dy
        xlo, xhi = (xf[:-1])[None, :], (xf[1:])[None, :]
        open_y -= _blocked_length(xlo, xhi, cx, r, yf[:, None] - cy) / grid.dx
        np.clip(open_x, 0.0, 1.0, out=open_x)
        np.clip(open_y, 0.0, 1.0, out=open_y)
    return TunnelFlowModel(grid=grid, tunnel=tunnel,
                           opening_deg=(float(opening_deg[0]), float(opening_deg[1])),
                           water_table=float(water_table), active=active, wall=wall, drain=drain,
                           open_x=open_x, open_y=open_y, gamma_w=gamma_w)
