#include "fix_darcy_drag.h"

#include "atom.h"
#include "comm.h"
#include "disk_cell_overlap.h"
#include "domain.h"
#include "error.h"
#include "modify.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mpi.h>

using namespace LAMMPS_NS;

// The drag of the bilinear pressure grid on one disk, as the three loops over the atoms
// (the drag alone, the fused pass, the totals) read it: the constants are copied into the
// struct once per loop, so that stores into the force array cannot alias them.
struct FixDarcyDrag::DragLookup {
  double xlo, ylo, inv_dx, inv_dy, sx_hi, sy_hi, minus_volume_factor;
  int last_i, last_j, squares_x;
  const double *table;

  // The drag (N per metre of disk thickness) on a disk of radius r at (px, py) in fx, fy;
  // false, and nothing written, when its centre lies outside the grid.
  inline bool at(double px, double py, double r, double &fx, double &fy) const
  {
    // Grid coordinates s = position / cell - 1/2 put cell centres on whole numbers; the grid
    // spans s in [-1/2, n - 1/2].
    const double sx = (px - xlo) * inv_dx - 0.5, sy = (py - ylo) * inv_dy - 0.5;
    if (!(sx >= -0.5 && sx <= sx_hi && sy >= -0.5 && sy <= sy_hi)) return false;
    // Truncation equals floor here: negative s only occurs in the first half cell, where
    // both give the first square after clamping.
    int i = (int) sx, j = (int) sy;
    i = i > last_i ? last_i : i;
    j = j > last_j ? last_j : j;
    const double tx = sx - i, ty = sy - j;
    const double *g = table + 4 * ((size_t) j * squares_x + i);
    const double scale = minus_volume_factor * r * r;
    fx = scale * (g[0] + g[1] * ty);
    fy = scale * (g[2] + g[3] * tx);
    return true;
  }
};
using namespace FixConst;

namespace {
constexpr double kPi = 3.14159265358979323846;


// a if condition else b, without a branch: the sign of f v is a coin toss from atom to atom,
// and a mispredicted branch per component cost more than the rest of the pass.
inline double pick(bool condition, double a, double b)
{
  std::uint64_t ua, ub;
  std::memcpy(&ua, &a, sizeof ua);
  std::memcpy(&ub, &b, sizeof ub);
  const std::uint64_t mask = -(std::uint64_t) condition;
  const std::uint64_t bits = (ua & mask) | (ub & ~mask);
  double out;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}
}

FixDarcyDrag::FixDarcyDrag(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), xlo_(0.0), ylo_(0.0), dx_(0.0), dy_(0.0), nx_(0), ny_(0),
    thickness_(1.0), gravity_(0.0), local_damping_(false), damping_linear_(0.0), damping_angular_(0.0),
    totals_{0.0, 0.0, 0.0}, totals_current_(false), extlist_{1, 1, 0}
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
  factor_.assign((size_t) nx_ * ny_, 1.0);
  gamma_w_ = 0.0;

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
    } else if (strcmp(arg[iarg], "gravity") == 0) {
      if (iarg + 2 > narg) error->all(FLERR, "Fix darcy/drag keyword gravity needs a value: g");
      gravity_ = parse_number("gravity", arg[iarg + 1]);
      if (!(gravity_ >= 0.0))
        error->all(FLERR, "Fix darcy/drag keyword gravity must be >= 0, got {}", arg[iarg + 1]);
      iarg += 2;
    } else if (strcmp(arg[iarg], "local_damping") == 0) {
      if (iarg + 3 > narg)
        error->all(FLERR, "Fix darcy/drag keyword local_damping needs two values: linear angular");
      damping_linear_ = parse_number("local_damping linear", arg[iarg + 1]);
      damping_angular_ = parse_number("local_damping angular", arg[iarg + 2]);
      if (!(damping_linear_ >= 0.0 && damping_linear_ < 1.0 && damping_angular_ >= 0.0 && damping_angular_ < 1.0))
        error->all(FLERR, "Fix darcy/drag keyword local_damping needs values in [0, 1), got {} {}",
                   arg[iarg + 1], arg[iarg + 2]);
      local_damping_ = true;
      iarg += 3;
    } else {
      error->all(FLERR, "Fix darcy/drag: unknown keyword {} (allowed: thickness, hydrostatic, gravity, "
                 "local_damping)", arg[iarg]);
    }
  }

  update_gradient_table();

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
  if (gravity_ > 0.0 && !atom->rmass_flag) error->all(FLERR, "Fix darcy/drag gravity needs per-atom masses");
  if (local_damping_) {
    if (!atom->omega_flag || !atom->torque_flag)
      error->all(FLERR, "Fix darcy/drag local_damping needs atom_style sphere");
    // Local damping acts on the net force: no force may be added after it.
    bool after = false;
    for (auto *fix : modify->get_fix_list()) {
      if (after && (fix->setmask() & POST_FORCE))
        error->all(FLERR, "Fix darcy/drag with local_damping must be the last fix that adds forces; fix {} "
                   "comes after it", fix->id);
      if (fix == this) after = true;
    }
  }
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
//
// Within the square between four cell centres the interpolant's gradient is
//   dp/dx = A + B ty,  dp/dy = C + D tx   (tx, ty in [0, 1] across the square),
// so set_pressure() stores A, B, C, D per square and the step loop, which runs every
// timestep over every atom, does four loads and two multiply-adds.
//
// A seepage factor f scales the seepage part of the force and leaves the buoyancy:
//   F = V [f (-grad p - gamma_w y^) + gamma_w y^] = -V [f grad p + (f - 1) gamma_w y^],
// so it folds into the table (A, B, D times f; C times f plus (f - 1) gamma_w) and costs
// the step loop nothing. A square takes the mean factor of its four cells.
void FixDarcyDrag::update_gradient_table()
{
  const int sx = nx_ - 1, sy = ny_ - 1;
  gradient_.resize((size_t) 4 * sx * sy);
  const double *p = pressure_.data();
  const double *fc = factor_.data();
  for (int j = 0; j < sy; ++j)
    for (int i = 0; i < sx; ++i) {
      const size_t k = (size_t) j * nx_ + i;
      const double p00 = p[k], p10 = p[k + 1], p01 = p[k + nx_], p11 = p[k + nx_ + 1];
      const double f = 0.25 * (fc[k] + fc[k + 1] + fc[k + nx_] + fc[k + nx_ + 1]);
      double *g = &gradient_[4 * ((size_t) j * sx + i)];
      g[0] = f * (p10 - p00) / dx_;
      g[1] = f * ((p11 - p01) - (p10 - p00)) / dx_;
      g[2] = f * (p01 - p00) / dy_ + (f - 1.0) * gamma_w_;
      g[3] = f * ((p11 - p10) - (p01 - p00)) / dy_;
    }
}

void FixDarcyDrag::apply_drag()
{
  double *const *const x = atom->x;
  double *const *const f = atom->f;
  const double *const radius = atom->radius;
  const int *const mask = atom->mask;
  const int nlocal = atom->nlocal, bit = groupbit;
  if (gravity_ > 0.0 || local_damping_) {
    apply_all();
    return;
  }
  const DragLookup drag = lookup();
  for (int a = 0; a < nlocal; ++a) {
    if (!(mask[a] & bit)) continue;
    double fx, fy;
    if (!drag.at(x[a][0], x[a][1], radius[a], fx, fy)) continue;
    f[a][0] += fx;
    f[a][1] += fy;
  }
  totals_current_ = false;
}

// Gravity, the drag and local damping in one pass over the atoms: what fix gravity (0 -1 0),
// this fix and fix damping/cundall L A did one after the other, in that order and with the
// same arithmetic (f += m (-g); f += drag; f *= 1 - L sign(f v), per component, and the
// torque likewise with A).
void FixDarcyDrag::apply_all()
{
  double *const *const x = atom->x;
  double *const *const f = atom->f;
  double *const *const v = atom->v;
  double *const *const omega = atom->omega;
  double *const *const torque = atom->torque;
  const double *const radius = atom->radius;
  const double *const rmass = atom->rmass;
  const int *const mask = atom->mask;
  const int nlocal = atom->nlocal, bit = groupbit;
  const DragLookup drag = lookup();
  const bool gravity = gravity_ > 0.0, damping = local_damping_;
  const double yacc = -gravity_, xacc = 0.0 * gravity_;
  // damping/cundall's factors 1 - gamma sign, with the sign an int as there.
  const double f_with = 1.0 - damping_linear_ * 1, f_against = 1.0 - damping_linear_ * -1;
  const double t_with = 1.0 - damping_angular_ * 1, t_against = 1.0 - damping_angular_ * -1;

  for (int a = 0; a < nlocal; ++a) {
    if (!(mask[a] & bit)) continue;
    double *fa = f[a];
    if (gravity) {
      const double m = rmass[a];
      fa[0] += m * xacc;
      fa[1] += m * yacc;
      fa[2] += m * 0.0;
    }
    double fx, fy;
    if (drag.at(x[a][0], x[a][1], radius[a], fx, fy)) {
      fa[0] += fx;
      fa[1] += fy;
    }
    if (damping) {
      // Only f x, y and the torque's z: fix enforce2d (before this fix) zeroed the others,
      // and damping/cundall's factor leaves a zero as it is.
      const double *va = v[a];
      fa[0] *= pick(fa[0] * va[0] >= 0.0, f_with, f_against);
      fa[1] *= pick(fa[1] * va[1] >= 0.0, f_with, f_against);
      double *ta = torque[a];
      ta[2] *= pick(ta[2] * omega[a][2] >= 0.0, t_with, t_against);
    }
  }
  totals_current_ = false;
}

// The totals are asked for rarely (thermo output, the Python driver), so they are summed
// here rather than in the step loop; positions have not moved since post_force().
void FixDarcyDrag::sum_totals()
{
  double **x = atom->x;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const DragLookup drag = lookup();
  double local[3] = {0.0, 0.0, 0.0};
  for (int a = 0; a < nlocal; ++a) {
    if (!(mask[a] & groupbit)) continue;
    double fx, fy;
    if (!drag.at(x[a][0], x[a][1], radius[a], fx, fy)) {
      local[2] += 1.0;
      continue;
    }
    local[0] += fx;
    local[1] += fy;
  }
  MPI_Allreduce(local, totals_, 3, MPI_DOUBLE, MPI_SUM, world);
  totals_current_ = true;
}

FixDarcyDrag::DragLookup FixDarcyDrag::lookup() const
{
  return DragLookup{xlo_, ylo_, 1.0 / dx_, 1.0 / dy_, nx_ - 0.5, ny_ - 0.5, -kPi * thickness_,
                    nx_ - 2, ny_ - 2, nx_ - 1, gradient_.data()};
}

double FixDarcyDrag::compute_vector(int n)
{
  if (!totals_current_) sum_totals();
  return totals_[n];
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
  update_gradient_table();
  totals_current_ = false;
}

void FixDarcyDrag::set_seepage_factor(const double *factor, double gamma_w)
{
  std::copy(factor, factor + factor_.size(), factor_.begin());
  gamma_w_ = gamma_w;
  update_gradient_table();
  totals_current_ = false;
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
  update_gradient_table();
}
