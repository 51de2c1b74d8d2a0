#include "fix_darcy_drag.h"

#include "atom.h"
#include "comm.h"
#include "disk_cell_overlap.h"
#include "domain.h"
#include "error.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mpi.h>

using namespace LAMMPS_NS;
using namespace FixConst;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

FixDarcyDrag::FixDarcyDrag(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), xlo_(0.0), ylo_(0.0), dx_(0.0), dy_(0.0), nx_(0), ny_(0),
    thickness_(1.0), drag_local_{0.0, 0.0, 0.0}, drag_total_{0.0, 0.0, 0.0}, reduced_(false),
    extlist_{1, 1, 0}
{
  if (narg < 9)
    error->all(FLERR,
               "Illegal fix darcy/drag command: expected fix ID group darcy/drag "
               "xlo ylo dx dy nx ny [keyword value ...], got {} arguments",
               narg);
  if (domain->dimension != 2) error->all(FLERR, "Fix darcy/drag requires dimension 2");
  if (!atom->radius_flag)
    error->all(FLERR, "Fix darcy/drag requires per-atom radius (atom_style sphere)");

  xlo_ = parse_number("xlo", arg[3]);
  ylo_ = parse_number("ylo", arg[4]);
  dx_ = parse_number("dx", arg[5]);
  dy_ = parse_number("dy", arg[6]);
  nx_ = parse_count("nx", arg[7]);
  ny_ = parse_count("ny", arg[8]);
  if (!(dx_ > 0.0)) error->all(FLERR, "Fix darcy/drag argument dx must be > 0, got {}", arg[5]);
  if (!(dy_ > 0.0)) error->all(FLERR, "Fix darcy/drag argument dy must be > 0, got {}", arg[6]);
  if (nx_ < 2) error->all(FLERR, "Fix darcy/drag argument nx must be an integer >= 2, got {}", arg[7]);
  if (ny_ < 2) error->all(FLERR, "Fix darcy/drag argument ny must be an integer >= 2, got {}", arg[8]);
  if ((double) nx_ * ny_ > 1.0e9)
    error->all(FLERR, "Fix darcy/drag grid nx*ny = {} exceeds 1e9 cells", (double) nx_ * ny_);

  pressure_.assign((size_t) nx_ * ny_, 0.0);

  int iarg = 9;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "thickness") == 0) {
      if (iarg + 2 > narg) error->all(FLERR, "Fix darcy/drag keyword thickness needs a value");
      thickness_ = parse_number("thickness", arg[iarg + 1]);
      if (!(thickness_ > 0.0))
        error->all(FLERR, "Fix darcy/drag keyword thickness must be > 0, got {}", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "hydrostatic") == 0) {
      if (iarg + 3 > narg)
        error->all(FLERR, "Fix darcy/drag keyword hydrostatic needs two values: gamma_w y_water");
      const double gamma_w = parse_number("hydrostatic gamma_w", arg[iarg + 1]);
      const double y_water = parse_number("hydrostatic y_water", arg[iarg + 2]);
      if (!(gamma_w > 0.0))
        error->all(FLERR, "Fix darcy/drag keyword hydrostatic gamma_w must be > 0, got {}",
                   arg[iarg + 1]);
      for (int j = 0; j < ny_; ++j) {
        const double yc = ylo_ + (j + 0.5) * dy_;
        // Above the water table the pores are dry: no suction is modelled.
        const double p = std::max(0.0, gamma_w * (y_water - yc));
        std::fill(pressure_.begin() + (size_t) j * nx_, pressure_.begin() + (size_t) (j + 1) * nx_, p);
      }
      iarg += 3;
    } else {
      error->all(FLERR, "Fix darcy/drag: unknown keyword {} (allowed: thickness, hydrostatic)",
                 arg[iarg]);
    }
  }

  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extvector = -1;
  extlist = extlist_;
  restart_global = 1;
}

FixDarcyDrag::~FixDarcyDrag()
{
  // extlist points at our own member; keep the base destructor from freeing it.
  extlist = nullptr;
}

double FixDarcyDrag::parse_number(const char *keyword, const char *text)
{
  char *end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value))
    error->all(FLERR, "Fix darcy/drag argument {} must be a finite number, got '{}'", keyword, text);
  return value;
}

int FixDarcyDrag::parse_count(const char *keyword, const char *text)
{
  char *end = nullptr;
  const long value = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || value < 0 || value > 1000000000L)
    error->all(FLERR, "Fix darcy/drag argument {} must be a whole number >= 2, got '{}'", keyword,
               text);
  return (int) value;
}

int FixDarcyDrag::setmask()
{
  return POST_FORCE;
}

void FixDarcyDrag::init()
{
  if (domain->dimension != 2) error->all(FLERR, "Fix darcy/drag requires dimension 2");
}

void FixDarcyDrag::setup(int /*vflag*/)
{
  apply_drag();
}

void FixDarcyDrag::post_force(int /*vflag*/)
{
  apply_drag();
}

// F = -V grad(p), with grad(p) the gradient of the bilinear interpolant of the
// cell-centred pressures (linear extrapolation in the outer half cells). The force field
// is then continuous across cell faces, so a particle crossing a face sees no jump, and a
// linear pressure field (hydrostatic, uniform gradient) is reproduced exactly.
void FixDarcyDrag::apply_drag()
{
  double **x = atom->x;
  double **f = atom->f;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const double xhi = xlo_ + nx_ * dx_, yhi = ylo_ + ny_ * dy_;
  const double *p = pressure_.data();
  const double inv_dx = 1.0 / dx_, inv_dy = 1.0 / dy_;
  const double disk_volume_factor = kPi * thickness_;

  double fx_sum = 0.0, fy_sum = 0.0, outside = 0.0;
  for (int a = 0; a < nlocal; ++a) {
    if (!(mask[a] & groupbit)) continue;
    const double xa = x[a][0], ya = x[a][1];
    if (!(xa >= xlo_ && xa <= xhi && ya >= ylo_ && ya <= yhi)) {
      outside += 1.0;
      continue;
    }
    const double sx = (xa - xlo_) * inv_dx - 0.5, sy = (ya - ylo_) * inv_dy - 0.5;
    const int i = std::clamp((int) std::floor(sx), 0, nx_ - 2);
    const int j = std::clamp((int) std::floor(sy), 0, ny_ - 2);
    const double tx = sx - i, ty = sy - j;
    const size_t k = (size_t) j * nx_ + i;
    const double p00 = p[k], p10 = p[k + 1], p01 = p[k + nx_], p11 = p[k + nx_ + 1];
    const double dpdx = ((1.0 - ty) * (p10 - p00) + ty * (p11 - p01)) * inv_dx;
    const double dpdy = ((1.0 - tx) * (p01 - p00) + tx * (p11 - p10)) * inv_dy;
    const double volume = disk_volume_factor * radius[a] * radius[a];
    const double fx = -volume * dpdx, fy = -volume * dpdy;
    f[a][0] += fx;
    f[a][1] += fy;
    fx_sum += fx;
    fy_sum += fy;
  }
  drag_local_[0] = fx_sum;
  drag_local_[1] = fy_sum;
  drag_local_[2] = outside;
  reduced_ = false;
}

double FixDarcyDrag::compute_vector(int n)
{
  if (!reduced_) {
    MPI_Allreduce(drag_local_, drag_total_, 3, MPI_DOUBLE, MPI_SUM, world);
    reduced_ = true;
  }
  return drag_total_[n];
}

void FixDarcyDrag::geometry(double *out) const
{
  out[0] = xlo_;
  out[1] = ylo_;
  out[2] = dx_;
  out[3] = dy_;
  out[4] = thickness_;
}

void FixDarcyDrag::set_pressure(const double *p)
{
  std::copy(p, p + pressure_.size(), pressure_.begin());
}

// Exact disk/cell overlap areas of the group's owned atoms, summed over ranks; every
// rank must call this together.
void FixDarcyDrag::solid_fraction(double *out) const
{
  std::vector<double> area(pressure_.size(), 0.0);
  double **x = atom->x;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  for (int a = 0; a < nlocal; ++a) {
    if (!(mask[a] & groupbit)) continue;
    const double r = radius[a], xa = x[a][0], ya = x[a][1];
    const int i0 = std::max(0, (int) std::floor((xa - r - xlo_) / dx_));
    const int i1 = std::min(nx_ - 1, (int) std::floor((xa + r - xlo_) / dx_));
    const int j0 = std::max(0, (int) std::floor((ya - r - ylo_) / dy_));
    const int j1 = std::min(ny_ - 1, (int) std::floor((ya + r - ylo_) / dy_));
    for (int j = j0; j <= j1; ++j) {
      const double cy0 = ylo_ + j * dy_ - ya;
      for (int i = i0; i <= i1; ++i) {
        const double cx0 = xlo_ + i * dx_ - xa;
        area[(size_t) j * nx_ + i] +=
            cavein::disk_rectangle_overlap(r, cx0, cx0 + dx_, cy0, cy0 + dy_);
      }
    }
  }
  MPI_Allreduce(area.data(), out, (int) area.size(), MPI_DOUBLE, MPI_SUM, world);
  const double cell_area = dx_ * dy_;
  for (size_t k = 0; k < area.size(); ++k) out[k] /= cell_area;
}

void FixDarcyDrag::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  const double header[2] = {(double) nx_, (double) ny_};
  const int size = (int) ((2 + pressure_.size()) * sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(header, sizeof(double), 2, fp);
  fwrite(pressure_.data(), sizeof(double), pressure_.size(), fp);
}

void FixDarcyDrag::restart(char *buf)
{
  const auto *values = reinterpret_cast<const double *>(buf);
  if ((int) values[0] != nx_ || (int) values[1] != ny_)
    error->all(FLERR, "Fix darcy/drag restart holds a {}x{} grid but the fix defines {}x{}",
               (int) values[0], (int) values[1], nx_, ny_);
  std::copy(values + 2, values + 2 + pressure_.size(), pressure_.begin());
}
