"""Darcy solver against exact discrete/analytic solutions and the Goodman (1965) tunnel inflow."""
import numpy as np
import pytest

from cavein.coupling.flow.darcy import BoundaryHeads, build_tunnel_flow, harmonic_fill, solve_darcy
from cavein.coupling.flow.water import GAMMA_W
from cavein.coupling.geometry.grid import CellGrid
from cavein.coupling.geometry.tunnel import TunnelGeometry, opening_arc

PAPER_GRID = CellGrid(x0=0.0, y0=0.0, dx=0.02, dy=0.02, nx=40, ny=33)
# Crown 400 mm below the 660 mm surface, diameter 124 mm, horizontally centred.
PAPER_TUNNEL = TunnelGeometry(cx=0.4, cy=0.66 - 0.4 - 0.062, radius=0.062)
PAPER_ARC = opening_arc(285.0, 0.05, 0.062)
SOIL_B = 1.33e-4


def rel_err(value, exact):
    return np.max(np.abs(np.asarray(value) - exact)) / np.max(np.abs(exact))


@pytest.mark.parametrize("axis", ["y", "x"])
def test_layered_column_is_exact(axis):
    """Series resistances: layered k, heads at both ends, no-flow sides (1D exact)."""
    rng = np.random.default_rng(1)
    n, step, h_in, h_out = 20, 0.05, 5.0, 2.0
    k_layer = np.exp(rng.normal(np.log(1e-4), 1.0, n))
    resistance = np.concatenate([[0.0], np.cumsum(step / k_layer)])
    q = (h_in - h_out) / resistance[-1]           # per unit cross-section
    h_exact = h_in - q * (resistance[:-1] + step / (2 * k_layer))
    if axis == "y":
        grid = CellGrid(x0=0.0, y0=1.0, dx=0.1, dy=step, nx=3, ny=n)
        k = np.repeat(k_layer[:, None], 3, axis=1)
        field = solve_darcy(grid, k, BoundaryHeads(bottom=h_in, top=h_out))
        head, grad, vel, width = field.head[:, 1], field.gradient_y[:, 1], field.velocity_y[:, 0], grid.width
        inflow, outflow = field.boundary["bottom"].net, -field.boundary["top"].net
    else:
        grid = CellGrid(x0=0.0, y0=0.0, dx=step, dy=0.1, nx=n, ny=3)
        k = np.repeat(k_layer[None, :], 3, axis=0)
        field = solve_darcy(grid, k, BoundaryHeads(left=h_in, right=h_out))
        head, grad, vel, width = field.head[2, :], field.gradient_x[2, :], field.velocity_x[0, :], grid.height
        inflow, outflow = field.boundary["left"].net, -field.boundary["right"].net
    assert rel_err(head, h_exact) < 1e-10
    assert rel_err(grad, q / k_layer) < 1e-10
    assert rel_err(vel, np.full(n, q)) < 1e-10
    assert rel_err(inflow, q * width) < 1e-10
    assert rel_err(outflow, q * width) < 1e-10


def test_uniform_gradient_2d_is_exact_with_fixed_cells():
    a, b, c, k = 0.7, -1.3, 4.0, 3e-4
    grid = CellGrid(x0=-0.1, y0=0.3, dx=0.03, dy=0.02, nx=17, ny=11)

    def exact(x, y):
        return c + a * x + b * y

    xc, yc = grid.x_centres(), grid.y_centres()
    boundary = BoundaryHeads(left=exact(grid.x0, yc), right=exact(grid.x0 + grid.width, yc),
                             bottom=exact(xc, grid.y0), top=exact(xc, grid.y0 + grid.height))
    X, Y = grid.centres()
    fixed = np.zeros(grid.shape, bool)
    fixed[4:7, 6:9] = True
    field = solve_darcy(grid, np.full(grid.shape, k), boundary, fixed=fixed, fixed_head=exact(X, Y))
    assert rel_err(field.head, exact(X, Y)) < 1e-10
    assert rel_err(field.gradient_x[~fixed], -a) < 1e-10
    assert rel_err(field.gradient_y[~fixed], -b) < 1e-10
    assert rel_err(field.velocity_x[~fixed], -k * a) < 1e-10
    assert rel_err(field.pressure, GAMMA_W * (exact(X, Y) - Y)) < 1e-10
    assert abs(field.fixed_inflow) < 1e-10 * abs(field.boundary["left"].net)


def test_hydrostatic_state_has_no_flow_around_inactive_tunnel():
    model = build_tunnel_flow(PAPER_GRID, PAPER_TUNNEL, PAPER_ARC, water_table=0.66)
    field = solve_darcy(PAPER_GRID, np.full(PAPER_GRID.shape, SOIL_B), BoundaryHeads.uniform(0.66),
                        active=model.active, open_x=model.open_x, open_y=model.open_y)
    assert np.nanmax(np.abs(field.head - 0.66)) < 1e-12
    assert np.nanmax(np.abs(field.velocity_x)) < 1e-16 and np.nanmax(np.abs(field.velocity_y)) < 1e-16
    _, y = PAPER_GRID.centres()
    # The filled pressure inside the tunnel continues the hydrostatic (harmonic) field.
    assert rel_err(field.pressure_for_drag, GAMMA_W * (0.66 - y)) < 1e-10


def test_mass_balance_on_lognormal_field():
    rng = np.random.default_rng(7)
    grid = CellGrid(x0=0.0, y0=0.0, dx=0.01, dy=0.015, nx=60, ny=45)
    k = np.exp(rng.normal(np.log(1e-4), 1.5, grid.shape))
    tunnel = TunnelGeometry(cx=0.31, cy=0.3, radius=0.09)
    model = build_tunnel_flow(grid, tunnel, (200.0, 340.0), water_table=grid.height)
    boundary = BoundaryHeads(left=1.0 + rng.random(grid.ny), right=None,
                             bottom=rng.random(grid.nx), top=2.0)
    field = solve_darcy(grid, k, boundary, active=model.active, drain=model.drain,
                        open_x=model.open_x, open_y=model.open_y)
    through = sum(s.inflow + s.outflow for s in field.boundary.values())
    assert field.boundary["left"].inflow > 0 and field.boundary["bottom"].outflow > 0
    assert field.boundary["right"].inflow == field.boundary["right"].outflow == 0.0
    assert abs(field.mass_balance_residual) < 1e-10 * through
    net = field.flux_x[:, :-1] - field.flux_x[:, 1:] + field.flux_y[:-1, :] - field.flux_y[1:, :]
    drained = np.zeros(grid.shape, bool)
    drained.flat[model.drain.cell] = True
    assert np.max(np.abs(net[model.active & ~drained])) < 1e-10 * through
    # What the cells next to the drained wall take in from their neighbours, they discharge.
    assert abs(net[drained].sum() - field.drain_inflow) < 1e-10 * through
    assert np.all(net[~model.active] == 0.0)


def test_amg_matches_direct():
    pytest.importorskip("pyamg")
    rng = np.random.default_rng(3)
    model = build_tunnel_flow(PAPER_GRID, PAPER_TUNNEL, PAPER_ARC, water_table=0.66)
    k = np.exp(rng.normal(np.log(SOIL_B), 1.0, PAPER_GRID.shape))
    direct, amg = model.solve(k), model.solve(k, method="amg", tol=1e-12)
    assert np.nanmax(np.abs(amg.head - direct.head)) < 1e-8
    assert abs(amg.opening_flow_rate / direct.opening_flow_rate - 1) < 1e-6


def goodman_error(cells_per_radius: int) -> float:
    """Relative error of the drained-tunnel inflow against Q = 2 pi k H / ln(2H/r)."""
    r, depth, half_width, below = 1.0, 5.0, 40.0, 40.0   # hydrostatic far field at 8 H
    cell = r / cells_per_radius
    grid = CellGrid(x0=-half_width, y0=-below, dx=cell, dy=cell,
                    nx=round(2 * half_width / cell), ny=round((depth + below) / cell))
    k = 2e-4
    model = build_tunnel_flow(grid, TunnelGeometry(0.0, 0.0, r), (0.0, 360.0), water_table=depth)
    field = model.solve(np.full(grid.shape, k))
    assert abs(field.mass_balance_residual) < 1e-10 * field.opening_flow_rate
    return field.opening_flow_rate / (2 * np.pi * k * depth / np.log(2 * depth / r)) - 1


def test_goodman_inflow_converges():
    errors = [goodman_error(n) for n in (2, 4, 8)]
    print("Goodman relative errors at r/dx = 2, 4, 8:", errors)
    assert all(abs(fine) < abs(coarse) for coarse, fine in zip(errors, errors[1:]))
    assert abs(errors[-1]) < 0.01   # the rest is the finite domain (8 H): -0.59 % at r/dx = 16


@pytest.mark.long
def test_goodman_inflow_fine():
    assert abs(goodman_error(16)) < 0.0065


def test_paper_model_builds_and_drains():
    model = build_tunnel_flow(PAPER_GRID, PAPER_TUNNEL, PAPER_ARC, water_table=0.66,
                              domain=(0.0, 0.8, 0.0, 0.66))
    X, Y = PAPER_GRID.centres()
    inside = (X - 0.4) ** 2 + (Y - PAPER_TUNNEL.cy) ** 2 < 0.062 ** 2
    assert np.array_equal(~model.active, inside)
    drain = model.drain
    wall_x = PAPER_TUNNEL.cx + (X.flat[drain.across] - X.flat[drain.cell]) * drain.fraction + \
        (X.flat[drain.cell] - PAPER_TUNNEL.cx)
    wall_y = drain.head
    angles = PAPER_TUNNEL.angle_of(wall_x, wall_y)
    assert drain.cell.size >= 2 and np.all((angles > 255) & (angles < 315))
    assert np.allclose(np.hypot(wall_x - PAPER_TUNNEL.cx, wall_y - PAPER_TUNNEL.cy), 0.062)
    assert np.all(X.flat[drain.cell] < 0.4 - 0.04)                  # left waist
    field = model.solve(np.full(PAPER_GRID.shape, SOIL_B))
    assert field.opening_flow_rate > 0 and field.drain_inflow == field.opening_flow_rate
    # p = 0 on the wall: along each link, the line from the soil cell's pressure to the
    # tunnel cell's ghost pressure crosses zero at the wall point (exact for a tunnel cell
    # behind one link; the mean of its links' ghosts otherwise).
    drag = field.drag_pressure()
    single = np.bincount(drain.across, minlength=drag.size)[drain.across] == 1
    p_cell, p_ghost = field.pressure.flat[drain.cell], drag.flat[drain.across]
    on_wall = p_cell + (p_ghost - p_cell) * drain.fraction
    assert single.any() and np.max(np.abs(on_wall[single])) < 1e-9 * np.nanmax(field.pressure)
    assert abs(field.mass_balance_residual) < 1e-12 * field.opening_flow_rate
    assert all(s.inflow > 0 and s.outflow == 0 for s in field.boundary.values())
    drawdown = 0.66 - np.nanmin(field.head)
    for corner in ((0, 0), (0, -1), (-1, -1), (-1, 0)):
        assert abs(field.head[corner] - 0.66) < 2e-3 * drawdown
    # Water near the opening moves towards it (+x on the left of it).
    j, i = np.unravel_index(drain.cell[drain.axis == 0][0], PAPER_GRID.shape)
    assert field.velocity_x[j, i - 3] > 0


def test_pressure_for_drag_fills_only_inactive_cells():
    model = build_tunnel_flow(PAPER_GRID, PAPER_TUNNEL, PAPER_ARC, water_table=0.66)
    field = model.solve(np.full(PAPER_GRID.shape, SOIL_B))
    fill = field.pressure_for_drag
    assert np.all(np.isfinite(fill))
    assert np.array_equal(fill[model.active], field.pressure[model.active])
    # The tunnel cells behind the drained wall hold ghost pressures (negative: p = 0 lies
    # between them and the soil); every other tunnel cell is the harmonic fill, within the
    # range of what it is filled from (the maximum principle).
    ghost = np.zeros(PAPER_GRID.shape, bool)
    ghost.flat[model.drain.across] = True
    assert fill[ghost].max() < 0
    filled = ~model.active & ~ghost
    known = np.concatenate([field.pressure[model.wall], fill[ghost]])
    assert fill[filled].min() >= known.min() - 1e-9 and fill[filled].max() <= known.max() + 1e-9
    # A linear field is discrete-harmonic, so it continues into the tunnel unchanged.
    X, Y = PAPER_GRID.centres()
    linear = 3.0 + 2.0 * X - 5.0 * Y
    assert rel_err(harmonic_fill(np.where(model.active, linear, np.nan), model.active), linear) < 1e-10


def test_cut_faces_are_partly_open():
    model = build_tunnel_flow(PAPER_GRID, PAPER_TUNNEL, PAPER_ARC, water_table=0.66)
    plain = build_tunnel_flow(PAPER_GRID, PAPER_TUNNEL, PAPER_ARC, water_table=0.66, cut_faces=False)
    partial = (model.open_x > 0) & (model.open_x < 1)
    assert partial.any() and np.all(plain.open_x == 1.0)
    # The faces on the line x = cx are blocked over exactly the tunnel diameter.
    blocked = PAPER_GRID.dy * (1 - model.open_x[:, 20]).sum()
    assert abs(blocked - 2 * 0.062) < 1e-12
    assert abs(PAPER_GRID.dx * (1 - model.open_y).sum(axis=1).max() - 2 * 0.062) < 0.02


# --- bad input --------------------------------------------------------------------------

def test_rejects_mismatched_conductivity_size():
    with pytest.raises(ValueError, match="conductivity"):
        solve_darcy(PAPER_GRID, np.ones(100), BoundaryHeads.uniform(0.0))


@pytest.mark.parametrize("bad", [0.0, -1e-4, np.nan])
def test_rejects_bad_conductivity(bad):
    k = np.full(PAPER_GRID.shape, SOIL_B)
    k[3, 4] = bad
    with pytest.raises(ValueError, match="conductivity"):
        solve_darcy(PAPER_GRID, k, BoundaryHeads.uniform(0.66))
    model = build_tunnel_flow(PAPER_GRID, PAPER_TUNNEL, PAPER_ARC, water_table=0.66)
    with pytest.raises(ValueError, match="conductivity"):
        model.solve(k)


def test_ignores_conductivity_of_inactive_cells():
    model = build_tunnel_flow(PAPER_GRID, PAPER_TUNNEL, PAPER_ARC, water_table=0.66)
    k = np.where(model.active, SOIL_B, 0.0)
    assert model.solve(k).opening_flow_rate > 0


def test_rejects_nan_boundary_head_and_wrong_length():
    k = np.ones(PAPER_GRID.shape)
    with pytest.raises(ValueError, match="boundary.left"):
        solve_darcy(PAPER_GRID, k, BoundaryHeads(left=np.nan))
    with pytest.raises(ValueError, match="boundary.top"):
        solve_darcy(PAPER_GRID, k, BoundaryHeads(top=np.ones(7)))


def test_rejects_bad_masks_and_fixed_heads():
    k = np.ones(PAPER_GRID.shape)
    with pytest.raises(ValueError, match="active"):
        solve_darcy(PAPER_GRID, k, BoundaryHeads.uniform(0.0), active=np.ones((3, 3), bool))
    fixed = np.zeros(PAPER_GRID.shape, bool)
    fixed[5, 5] = True
    with pytest.raises(ValueError, match="fixed_head"):
        solve_darcy(PAPER_GRID, k, BoundaryHeads.uniform(0.0), fixed=fixed)
    with pytest.raises(ValueError, match="fixed_head"):
        solve_darcy(PAPER_GRID, k, BoundaryHeads.uniform(0.0), fixed=fixed, fixed_head=np.nan)
    with pytest.raises(ValueError, match="fixed cells must be active"):
        solve_darcy(PAPER_GRID, k, BoundaryHeads.uniform(0.0), fixed=fixed, fixed_head=0.0, active=~fixed)
    with pytest.raises(ValueError, match="open_x"):
        solve_darcy(PAPER_GRID, k, BoundaryHeads.uniform(0.0), open_x=np.full((33, 41), 1.5))


def test_rejects_undetermined_head():
    with pytest.raises(ValueError, match="not connected"):
        solve_darcy(PAPER_GRID, np.ones(PAPER_GRID.shape), BoundaryHeads())
    active = np.ones(PAPER_GRID.shape, bool)
    active[10:15, 10] = active[10:15, 14] = active[10, 10:15] = active[14, 10:15] = False
    with pytest.raises(ValueError, match="not connected"):   # a walled-in pocket of soil
        solve_darcy(PAPER_GRID, np.ones(PAPER_GRID.shape), BoundaryHeads.uniform(1.0), active=active)


def test_rejects_unknown_method():
    with pytest.raises(ValueError, match="method"):
        solve_darcy(PAPER_GRID, np.ones(PAPER_GRID.shape), BoundaryHeads.uniform(0.0), method="cg")


def test_rejects_grid_not_covering_domain():
    with pytest.raises(ValueError, match="does not cover the domain"):
        build_tunnel_flow(PAPER_GRID, PAPER_TUNNEL, PAPER_ARC, water_table=0.66, domain=(0.0, 0.9, 0.0, 0.66))


def test_rejects_tunnel_outside_grid():
    with pytest.raises(ValueError, match="tunnel"):
        build_tunnel_flow(PAPER_GRID, TunnelGeometry(cx=0.03, cy=0.3, radius=0.062), PAPER_ARC, water_table=0.66)
    with pytest.raises(ValueError, match="tunnel.cx"):
        build_tunnel_flow(PAPER_GRID, TunnelGeometry(cx=np.nan, cy=0.3, radius=0.062), PAPER_ARC, water_table=0.66)


@pytest.mark.parametrize("arc, message", [((250.0, 370.0), "in \\[0, 360\\]"), ((-10.0, 20.0), "in \\[0, 360\\]"),
                                          ((90.0, 90.0), "empty"), ((np.nan, 20.0), "opening_deg"),
                                          ((10.0,), "opening_deg")])
def test_rejects_bad_opening_arc(arc, message):
    with pytest.raises(ValueError, match=message):
        build_tunnel_flow(PAPER_GRID, PAPER_TUNNEL, arc, water_table=0.66)


def test_opening_arc_helper():
    start, end = opening_arc(285.0, 0.05, 0.062)
    assert abs((end - start) - np.degrees(0.05 / 0.062)) < 1e-12
    assert opening_arc(0.0, 2 * np.pi * 0.062, 0.062) == (0.0, 360.0)
    assert opening_arc(355.0, 0.02, 0.062)[1] < 10.0            # wraps through the crown
    for bad in (0.0, -0.01, 1.0, np.nan):
        with pytest.raises(ValueError, match="length"):
            opening_arc(285.0, bad, 0.062)


def _projections(arc):
    """The arc's projected lengths on x and on y (m), each monotone piece counted."""
    start, end = np.radians(arc[0]), np.radians(arc[1] if arc[1] > arc[0] else arc[1] + 360.0)
    s = np.linspace(start, end, 20001)
    x, y = 0.062 * np.sin(s), 0.062 * np.cos(s)
    return np.abs(np.diff(x)).sum(), np.abs(np.diff(y)).sum()


@pytest.mark.parametrize("arc", [opening_arc(0.0, 0.05, 0.062), opening_arc(150.0, 0.04, 0.062)])
def test_drained_wall_projects_onto_the_link_faces(arc):
    """The x-links' faces add up to the drained arc's projection on y, the y-links' to its
    projection on x (what the normal flux through the wall needs), on 5 mm cells; the crown
    arc wraps through 0 degrees."""
    grid = CellGrid.covering(0.0, 0.8, 0.0, 0.66, 0.005)
    drain = build_tunnel_flow(grid, PAPER_TUNNEL, arc, water_table=0.66).drain
    on_x, on_y = _projections(arc)
    assert abs(drain.face_length[drain.axis == 0].sum() / on_y - 1) < 0.02
    assert abs(drain.face_length[drain.axis == 1].sum() / on_x - 1) < 0.02


def test_short_arc_still_drains():
    tiny = build_tunnel_flow(PAPER_GRID, PAPER_TUNNEL, opening_arc(100.0, 0.001, 0.062), water_table=0.66)
    assert 1 <= tiny.drain.cell.size <= 2
    assert np.all(tiny.wall.flat[tiny.drain.cell])
    assert tiny.solve(np.full(PAPER_GRID.shape, SOIL_B)).opening_flow_rate > 0


def test_rejects_water_table_below_top_or_nan():
    with pytest.raises(ValueError, match="water_table"):
        build_tunnel_flow(PAPER_GRID, PAPER_TUNNEL, PAPER_ARC, water_table=0.5)
    with pytest.raises(ValueError, match="water_table"):
        build_tunnel_flow(PAPER_GRID, PAPER_TUNNEL, PAPER_ARC, water_table=np.nan)
