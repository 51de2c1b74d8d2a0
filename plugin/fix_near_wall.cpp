#include "fix_near_wall.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "memory.h"
#include "neighbor.h"
#include "update.h"

#include <cstring>

using namespace LAMMPS_NS;

FixNearWall::FixNearWall(LAMMPS *lmp, int narg, char **arg, int surfaces) :
    Fix(lmp, narg, arg), surfaces_(surfaces), history_(nullptr), stale_(true), built_nlocal_(-1)
{
  if (surfaces < 1 || surfaces > MAX_SURFACES) error->all(FLERR, "Fix {}: bad surface count", style);
  if (domain->dimension != 2) error->all(FLERR, "Fix {} requires dimension 2", style);
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Fix {} requires atom_style sphere (radius, rmass, omega, torque)", style);
  peratom_flag = 1;
  size_peratom_cols = COLUMNS;
  peratom_freq = 1;
  restart_peratom = 1;
  create_attribute = 1;
}

void FixNearWall::start_storage()
{
  grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nlocal; ++i) set_arrays(i);
}

FixNearWall::~FixNearWall()
{
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(history_);
  memory->destroy(array_atom);
}

int FixNearWall::setmask()
{
  return FixConst::POST_FORCE;
}

void FixNearWall::init()
{
  // The near list is exact only if no disk moves more than half the skin between rebuilds.
  if (neighbor->every != 1 || neighbor->delay != 0 || !neighbor->dist_check)
    error->all(FLERR, "Fix {} needs neigh_modify every 1 delay 0 check yes", style);
  stale_ = true;
}

void FixNearWall::setup(int vflag)
{
  stale_ = true;
  post_force(vflag);
}

void FixNearWall::clear_row(int i)
{
  double *row = array_atom[i];
  for (int m = 0; m < COLUMNS; ++m) row[m] = 0.0;
}

// Disks within the skin of touching, after LAMMPS rebuilt its lists (or the wall moved).
// Rows of every other disk are cleared: they hold no contact until the next rebuild.
void FixNearWall::build_near()
{
  const int nlocal = atom->nlocal;
  double **x = atom->x;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  const double margin = neighbor->skin;
  near_.clear();
  for (int i = 0; i < nlocal; ++i) {
    clear_row(i);
    if ((mask[i] & groupbit) && near(x[i][0], x[i][1], radius[i], margin)) near_.push_back(i);
    else
      for (int m = 0; m < 2 * surfaces_; ++m) history_[i][m] = 0.0;
  }
  built_nlocal_ = nlocal;
  stale_ = false;
}

void FixNearWall::post_force(int /*vflag*/)
{
  if (stale_ || neighbor->ago == 0 || atom->nlocal != built_nlocal_) build_near();
  const bool update_history = !update->setupflag;
  const double dt = update->dt;
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double **omega = atom->omega;
  double **torque = atom->torque;
  const double *radius = atom->radius;
  const double *rmass = atom->rmass;
  Contact found[MAX_SURFACES];
  for (const int i : near_) {
    clear_row(i);
    int primary = -1;
    const int n = contacts(x[i][0], x[i][1], radius[i], found, primary);
    if (n < 0) continue;    // outside the region: history kept, as wall/gran/region does
    double *history = history_[i];
    bool touching[MAX_SURFACES] = {false, false, false, false};
    for (int c = 0; c < n; ++c) {
      const Contact &k = found[c];
      // touch(): rsq < radsum^2 for hooke
      if (!(k.r * k.r < radius[i] * radius[i])) continue;
      touching[k.surface] = true;
      double out[3];
      wall_force(law_, k.dx, k.dy, k.r, radius[i], rmass[i], v[i], omega[i][2], dt,
                 history + 2 * k.surface, update_history, out);
      f[i][0] += out[0];
      f[i][1] += out[1];
      torque[i][2] += out[2];
      if (primary < 0 || c == primary || array_atom[i][0] == 0.0) {
        double *row = array_atom[i];
        row[0] = 1.0;
        row[1] = out[0];
        row[2] = out[1];
        row[3] = 0.0;
        row[4] = x[i][0] - k.dx;
        row[5] = x[i][1] - k.dy;
        row[6] = x[i][2];
        row[7] = radius[i];
      }
    }
    for (int s = 0; s < surfaces_; ++s)
      if (!touching[s]) history[2 * s] = history[2 * s + 1] = 0.0;
  }
}

void FixNearWall::grow_arrays(int nmax)
{
  memory->grow(history_, nmax, 2 * surfaces_, "near_wall:history");
  memory->grow(array_atom, nmax, COLUMNS, "near_wall:array_atom");
}

void FixNearWall::copy_arrays(int i, int j, int /*delflag*/)
{
  for (int m = 0; m < 2 * surfaces_; ++m) history_[j][m] = history_[i][m];
  for (int m = 0; m < COLUMNS; ++m) array_atom[j][m] = array_atom[i][m];
}

void FixNearWall::set_arrays(int i)
{
  for (int m = 0; m < 2 * surfaces_; ++m) history_[i][m] = 0.0;
  clear_row(i);
}

int FixNearWall::pack_exchange(int i, double *buf)
{
  int n = 0;
  for (int m = 0; m < 2 * surfaces_; ++m) buf[n++] = history_[i][m];
  for (int m = 0; m < COLUMNS; ++m) buf[n++] = array_atom[i][m];
  return n;
}

int FixNearWall::unpack_exchange(int nlocal, double *buf)
{
  int n = 0;
  for (int m = 0; m < 2 * surfaces_; ++m) history_[nlocal][m] = buf[n++];
  for (int m = 0; m < COLUMNS; ++m) array_atom[nlocal][m] = buf[n++];
  return n;
}

int FixNearWall::pack_restart(int i, double *buf)
{
  int n = 1;
  for (int m = 0; m < 2 * surfaces_; ++m) buf[n++] = history_[i][m];
  // buf[0] is the count other fixes skip by.
  buf[0] = n;
  return n;
}

void FixNearWall::unpack_restart(int nlocal, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int i = 0; i < nth; ++i) m += static_cast<int>(extra[nlocal][m]);
  const int count = static_cast<int>(extra[nlocal][m]) - 1;
  ++m;
  if (count != 2 * surfaces_)
    error->one(FLERR, "Fix {}: the restart file holds {} history values per atom, not {}", style, count,
               2 * surfaces_);
  for (int k = 0; k < count; ++k) history_[nlocal][k] = extra[nlocal][m++];
}

int FixNearWall::size_restart(int /*nlocal*/)
{
  return 1 + 2 * surfaces_;
}

int FixNearWall::maxsize_restart()
{
  return 1 + 2 * surfaces_;
}

double FixNearWall::memory_usage()
{
  return (double) atom->nmax * (2 * surfaces_ + COLUMNS) * sizeof(double) + near_.capacity() * sizeof(int);
}
