#include "fix_evaporate_gate.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "modify.h"
#include "region.h"
#include "update.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mpi.h>

using namespace LAMMPS_NS;

// Arguments: ID group evaporate/gate N fix-ID region-ID
FixEvaporateGate::FixEvaporateGate(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), check_every_(1), target_(nullptr), region_(nullptr), opened_(0.0)
{
  if (narg != 6)
    error->all(FLERR, "Fix evaporate/gate: expected fix ID group evaporate/gate N fix-ID region-ID");
  char *end = nullptr;
  const double every = std::strtod(arg[3], &end);
  if (end == arg[3] || *end != '\0' || !(every >= 1.0 && every <= 1e9) || every != std::floor(every))
    error->all(FLERR, "Fix evaporate/gate: N must be a whole number of steps in [1, 1e9], got {}", arg[3]);
  check_every_ = (int) every;
  target_id_ = arg[4];
  region_id_ = arg[5];
  scalar_flag = 1;
  global_freq = 1;
  extscalar = 0;
  // The gate acts at the end of every step: the fix evaporate re-arms itself after each
  // deletion, and only the gate may decide its next step.
  nevery = 1;
}

int FixEvaporateGate::setmask()
{
  return FixConst::END_OF_STEP;
}

void FixEvaporateGate::init()
{
  target_ = modify->get_fix_by_id(target_id_);
  if (!target_) error->all(FLERR, "Fix evaporate/gate: no fix with ID {}", target_id_);
  if (strcmp(target_->style, "evaporate") != 0)
    error->all(FLERR, "Fix evaporate/gate: fix {} is of style {}, not evaporate", target_id_, target_->style);
  region_ = domain->get_region_by_id(region_id_);
  if (!region_) error->all(FLERR, "Fix evaporate/gate: no region with ID {}", region_id_);
}

void FixEvaporateGate::setup(int /*vflag*/)
{
  gate();
}

void FixEvaporateGate::end_of_step()
{
  if (update->ntimestep % check_every_ == 0) {
    gate();
  } else {
    target_->next_reneighbor = -1;
  }
}

// fix evaporate deletes (in pre_exchange) only on the step its next_reneighbor names, and
// forces a list rebuild there; -1 names no step.
void FixEvaporateGate::gate()
{
  region_->prematch();
  double **x = atom->x;
  const int *mask = atom->mask;
  int local = 0;
  for (int i = 0; i < atom->nlocal; ++i)
    if ((mask[i] & groupbit) && region_->match(x[i][0], x[i][1], x[i][2])) ++local;
  int total = 0;
  MPI_Allreduce(&local, &total, 1, MPI_INT, MPI_SUM, world);
  target_->next_reneighbor = total > 0 ? update->ntimestep + 1 : -1;
  if (total > 0) opened_ += 1.0;
}
