#include "fix_tunnel_wall.h"

#include "error.h"

#include <cmath>
#include <cstdlib>
#include <cstring>

using namespace LAMMPS_NS;

namespace {

double number(Error *error, const char *text, const char *what)
{
  char *end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value))
    error->all(FLERR, "Fix tunnel/wall: {} must be a finite number, got {}", what, text);
  return value;
}

// Region cylinder's inside(): the boundary counts as inside.
inline bool inside(double x, double y, double cx, double cy, double r)
{
  const double dx = x - cx, dy = y - cy;
  return std::sqrt(dx * dx + dy * dy) <= r;
}

}    // namespace

// Arguments: ID group tunnel/wall granular hooke ... (wall_law.h) cx cy R [opening ...]
FixTunnelWall::FixTunnelWall(LAMMPS *lmp, int narg, char **arg) :
    FixNearWall(lmp, narg, arg, 4), cx_(0.0), cy_(0.0), r_(0.0), open_(false), px_(0.0), py_(0.0),
    pr_(0.0), ax_(0.0), ay_(0.0), bx_(0.0), by_(0.0), er_(0.0)
{
  int iarg = parse_law(narg, arg, 3);
  if (iarg + 3 > narg) error->all(FLERR, "Fix tunnel/wall: expected cx cy R after the contact law");
  cx_ = number(error, arg[iarg], "cx");
  cy_ = number(error, arg[iarg + 1], "cy");
  r_ = number(error, arg[iarg + 2], "R");
  if (!(r_ > 0.0)) error->all(FLERR, "Fix tunnel/wall: R must be > 0, got {}", arg[iarg + 2]);
  iarg += 3;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "opening") == 0) iarg = read_opening(narg, arg, iarg + 1);
    else
      error->all(FLERR, "Fix tunnel/wall: unknown keyword {} (allowed: opening)", arg[iarg]);
  }
  start_storage();
}

// opening px py pr ax ay bx by er: the pocket circle and the two rounded edges.
int FixTunnelWall::read_opening(int narg, char **arg, int iarg)
{
  if (iarg + 8 > narg)
    error->all(FLERR, "Fix tunnel/wall: opening needs pocket_x pocket_y pocket_r edge_a_x edge_a_y "
               "edge_b_x edge_b_y edge_r");
  px_ = number(error, arg[iarg], "pocket_x");
  py_ = number(error, arg[iarg + 1], "pocket_y");
  pr_ = number(error, arg[iarg + 2], "pocket_r");
  ax_ = number(error, arg[iarg + 3], "edge_a_x");
  ay_ = number(error, arg[iarg + 4], "edge_a_y");
  bx_ = number(error, arg[iarg + 5], "edge_b_x");
  by_ = number(error, arg[iarg + 6], "edge_b_y");
  er_ = number(error, arg[iarg + 7], "edge_r");
  if (!(pr_ > 0.0 && er_ > 0.0)) error->all(FLERR, "Fix tunnel/wall: pocket_r and edge_r must be > 0");
  open_ = true;
  refresh();
  return iarg + 8;
}

// fix_modify ID opening ...: open the wall between two runs, keeping every history.
int FixTunnelWall::modify_param(int narg, char **arg)
{
  if (strcmp(arg[0], "opening") == 0) return read_opening(narg, arg, 1);
  return 0;
}

bool FixTunnelWall::near(double x, double y, double radius, double margin) const
{
  const double reach = radius + margin;
  const double dx = x - cx_, dy = y - cy_;
  if (std::fabs(std::sqrt(dx * dx + dy * dy) - r_) < reach) return true;
  if (!open_) return false;
  const double px = x - px_, py = y - py_;
  if (std::sqrt(px * px + py * py) < pr_ + reach) return true;
  const double qx = x - ax_, qy = y - ay_, sx = x - bx_, sy = y - by_;
  return std::sqrt(qx * qx + qy * qy) < er_ + reach || std::sqrt(sx * sx + sy * sy) < er_ + reach;
}

// The contacts of region tunnel_open = intersect(union(tunnel_outside, tunnel_pocket),
// outside edge a, outside edge b) (or of tunnel_outside alone while closed), in the order
// and with the tests of LAMMPS's regions: cylinder surface_exterior/surface_interior, a
// union keeping a contact whose point lies in no other part, an intersection one whose
// point lies in every other part.
int FixTunnelWall::contacts(double x, double y, double radius, Contact *out, int &primary) const
{
  const double dx = x - cx_, dy = y - cy_;
  const double rc = std::sqrt(dx * dx + dy * dy);
  const bool outside_ring = !(rc <= r_);
  int n = 0;
  primary = -1;
  if (!open_) {
    if (!outside_ring) return -1;
  } else {
    const bool in_pocket = inside(x, y, px_, py_, pr_);
    if (!((outside_ring || in_pocket) && !inside(x, y, ax_, ay_, er_) && !inside(x, y, bx_, by_, er_)))
      return -1;
  }
  const double cutoff = radius;
  auto keep_open = [&](double qx, double qy, int from) {
    if (!open_) return true;
    // the union's test (ring and pocket exclude each other's interiors) ...
    if (from == RING && inside(qx, qy, px_, py_, pr_)) return false;
    if (from == POCKET && !inside(qx, qy, cx_, cy_, r_)) return false;
    if ((from == EDGE_A || from == EDGE_B) && !(!inside(qx, qy, cx_, cy_, r_) || inside(qx, qy, px_, py_, pr_)))
      return false;
    // ... then the intersection's: outside both edges (an edge's own contacts excepted)
    if (from != EDGE_A && inside(qx, qy, ax_, ay_, er_)) return false;
    if (from != EDGE_B && inside(qx, qy, bx_, by_, er_)) return false;
    return true;
  };
  // ring: cylinder side out, surface_exterior
  if (outside_ring && rc < r_ + cutoff) {
    const double qx = cx_ + dx * r_ / rc, qy = cy_ + dy * r_ / rc;
    const double ex = x - qx, ey = y - qy, d = std::sqrt(ex * ex + ey * ey);
    if (d < cutoff && keep_open(qx, qy, RING)) {
      primary = n;
      out[n++] = {RING, ex, ey, d};
    }
  }
  if (!open_) return n;
  // pocket: cylinder side in, surface_interior
  {
    const double ex = x - px_, ey = y - py_, d = std::sqrt(ex * ex + ey * ey);
    const double delta = pr_ - d;
    if (d <= pr_ && delta < cutoff && d > 0.0) {
      const double qx = x - ex * (1.0 - pr_ / d), qy = y - ey * (1.0 - pr_ / d);
      if (keep_open(qx, qy, POCKET)) out[n++] = {POCKET, ex * (1.0 - pr_ / d), ey * (1.0 - pr_ / d), delta};
    }
  }
  // edges: cylinders side out, surface_exterior
  const double edge_x[2] = {ax_, bx_}, edge_y[2] = {ay_, by_};
  for (int e = 0; e < 2; ++e) {
    const double ex = x - edge_x[e], ey = y - edge_y[e], d = std::sqrt(ex * ex + ey * ey);
    if (d >= er_ + cutoff || d <= er_) continue;
    const double qx = edge_x[e] + ex * er_ / d, qy = edge_y[e] + ey * er_ / d;
    const double gx = x - qx, gy = y - qy, g = std::sqrt(gx * gx + gy * gy);
    if (g < cutoff && keep_open(qx, qy, EDGE_A + e)) out[n++] = {EDGE_A + e, gx, gy, g};
  }
  return n;
}
