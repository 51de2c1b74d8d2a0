#include "fix_sector_loads.h"

#include "atom.h"
#include "error.h"
#include "modify.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <mpi.h>
#include <utility>

using namespace LAMMPS_NS;

namespace {

// A contact this far inside the ring line (relative) is on the opening's pocket, not on the
// lining: the same test as coupling.strata.sectors.sector_loads.
constexpr double RING_TOLERANCE = 1e-6;

double number(Error *error, const char *text, const char *what)
{
  char *end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value))
    error->all(FLERR, "Fix sector/loads: {} must be a finite number, got {}", what, text);
  return value;
}

int steps(Error *error, const char *text, const char *what)
{
  const double value = number(error, text, what);
  if (!(value >= 1.0 && value <= 1e9) || value != std::floor(value))
    error->all(FLERR, "Fix sector/loads: {} must be a whole number of steps in [1, 1e9], got {}", what, text);
  return (int) value;
}

}    // namespace

// Arguments: ID group sector/loads N W wall-fix-ID cx cy R
FixSectorLoads::FixSectorLoads(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), window_(1), capacity_(1), wall_(nullptr), cx_(0.0), cy_(0.0), radius_(0.0),
    samples_(0), published_count_(0), window_index_(-1), published_step_(-1)
{
  if (narg != 9)
    error->all(FLERR, "Fix sector/loads: expected fix ID group sector/loads N W wall-fix-ID cx cy R");
  nevery = steps(error, arg[3], "N");
  window_ = steps(error, arg[4], "W");
  if (window_ % nevery != 0)
    error->all(FLERR, "Fix sector/loads: W ({}) must be a multiple of N ({})", window_, nevery);
  wall_id_ = arg[5];
  cx_ = number(error, arg[6], "cx");
  cy_ = number(error, arg[7], "cy");
  radius_ = number(error, arg[8], "R");
  if (!(radius_ > 0.0)) error->all(FLERR, "Fix sector/loads: R must be > 0, got {}", arg[8]);
  capacity_ = window_ / nevery;
  vector_flag = 1;
  size_vector = 2 * SECTORS + 2;
  array_flag = 1;
  size_array_rows = capacity_;
  size_array_cols = SECTORS;
  global_freq = window_;
  extvector = 0;
  extarray = 0;
  current_.assign((size_t) capacity_ * SECTORS, 0.0);
  published_.assign((size_t) capacity_ * SECTORS, 0.0);
  clear();
  mean_out_.fill(0.0);
  max_out_.fill(0.0);
}

int FixSectorLoads::setmask()
{
  return FixConst::END_OF_STEP;
}

void FixSectorLoads::init()
{
  find_wall();
}

// Looked up again at every sample: opening the tunnel replaces the wall fix by one of the
// same ID between two runs that need not call init() (run ... pre no).
void FixSectorLoads::find_wall()
{
  wall_ = modify->get_fix_by_id(wall_id_);
  if (!wall_) error->all(FLERR, "Fix sector/loads: no fix with ID {}", wall_id_);
  // fix wall/gran/region ... contacts: per atom, the contact flag, the force on the atom
  // (3), the contact point (3) and the atom's radius.
  if (!wall_->peratom_flag || wall_->size_peratom_cols < 6)
    error->all(FLERR, "Fix sector/loads: fix {} has no per-atom contacts (give its 'contacts' keyword)",
               wall_id_);
}

void FixSectorLoads::clear()
{
  samples_ = 0;
  sum_.fill(0.0);
  max_.fill(0.0);
}

// Normal force of the lining on the disks, summed per sector and over all ranks, as a
// pressure (Pa: N per m of tunnel over the sector's arc). The wall pushes a disk outward;
// the disk presses the lining inward by the same force.
void FixSectorLoads::sample(double *pressure)
{
  find_wall();
  std::array<double, SECTORS> local{};
  double **contact = wall_->array_atom;
  const int *mask = atom->mask;
  const double step = 2.0 * M_PI / SECTORS;
  for (int i = 0; i < atom->nlocal; ++i) {
    if (!(mask[i] & groupbit) || contact[i][0] <= 0.0) continue;
    const double dx = contact[i][4] - cx_, dy = contact[i][5] - cy_;
    const double r = std::sqrt(dx * dx + dy * dy);
    if (r < radius_ * (1.0 - RING_TOLERANCE)) continue;
    // Angle from the crown, clockwise, as everywhere in cavein; sector k spans k*30 +- 15.
    double angle = std::atan2(dx, dy);
    if (angle < 0.0) angle += 2.0 * M_PI;
    const int k = ((int) std::floor(angle / step + 0.5)) % SECTORS;
    local[k] += (contact[i][1] * dx + contact[i][2] * dy) / r;
  }
  MPI_Allreduce(local.data(), pressure, SECTORS, MPI_DOUBLE, MPI_SUM, world);
  const double arc = radius_ * step;
  for (int k = 0; k < SECTORS; ++k) pressure[k] /= arc;
}

void FixSectorLoads::end_of_step()
{
  // The window a step belongs to closes at the first multiple of W at or after it. Samples
  // of another window still held (a run that stopped short of a close, or a step count
  // reset backwards) are dropped, so a window never holds more than W / N samples.
  const bigint step = update->ntimestep;
  const bigint index = (step + window_ - 1) / window_;
  if (samples_ && index != window_index_) clear();
  window_index_ = index;
  double *pressure = current_.data() + (size_t) samples_ * SECTORS;
  sample(pressure);
  for (int k = 0; k < SECTORS; ++k) {
    sum_[k] += pressure[k];
    max_[k] = samples_ ? std::max(max_[k], pressure[k]) : pressure[k];
  }
  ++samples_;
  if (step % window_ == 0) {
    for (int k = 0; k < SECTORS; ++k) {
      mean_out_[k] = sum_[k] / samples_;
      max_out_[k] = max_[k];
    }
    std::swap(current_, published_);
    published_count_ = samples_;
    published_step_ = step;
    clear();
  }
}

// 0..11: mean pressure of each sector over the last complete window (Pa); 12..23: maximum;
// 24: the window's number of samples; 25: the step at which it closed (-1: none yet).
double FixSectorLoads::compute_vector(int n)
{
  if (n == COUNT) return published_count_;
  if (n == CLOSED_AT) return (double) published_step_;
  return n < SECTORS ? mean_out_[n] : max_out_[n - SECTORS];
}

// Row i: the i-th sample of the last complete window, column k: sector k's pressure (Pa);
// rows past the window's sample count are 0.
double FixSectorLoads::compute_array(int i, int k)
{
  if (i < 0 || i >= published_count_ || k < 0 || k >= SECTORS) return 0.0;
  return published_[(size_t) i * SECTORS + k];
}
