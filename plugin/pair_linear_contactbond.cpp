#include "pair_linear_contactbond.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "fix_contact_history.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <mpi.h>

using namespace LAMMPS_NS;

namespace {
using H = FixContactHistory;

// Table 2 of the reference paper (N/m, N/m, -); the damping ratio is our addition.
constexpr double kDefaultKn = 1.0e8, kDefaultKs = 5.0e7, kDefaultMu = 0.8, kDefaultDamping = 0.0;
// Rolling resistance is not part of PFC's linear contact bond model: off unless asked for.
constexpr double kDefaultRolling = 0.0;
constexpr int kDefaultMaxPartners = 16;
// Binary restarts written before the rolling coefficient existed start with maxpartners
// (>= 1); newer ones start with this marker, then maxpartners, then five coefficients.
constexpr int kRestartFormat2 = -2;
}    // namespace

PairLinearContactBond::PairLinearContactBond(LAMMPS *lmp) :
    Pair(lmp), kn_(nullptr), ks_(nullptr), mu_(nullptr), damping_(nullptr), rolling_(nullptr),
    maxpartners_(kDefaultMaxPartners), restart_format_(2), maxrad_(0.0), history_(nullptr)
{
  single_enable = 0;
  restartinfo = 1;
  finitecutflag = 1;
  // Forces on ghosts are never computed (newton off), so the virial is tallied per pair.
  no_virial_fdotr_compute = 1;
}

// The history fix outlives the pair style on purpose: a new pair_style command with other
// coefficients keeps the bonds. `unfix cavein_contacts` drops them.
PairLinearContactBond::~PairLinearContactBond()
{
  if (copymode) return;
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(kn_);
    memory->destroy(ks_);
    memory->destroy(mu_);
    memory->destroy(damping_);
    memory->destroy(rolling_);
  }
}

void PairLinearContactBond::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) setflag[i][j] = 0;
  memory->create(cutsq, n, n, "pair:cutsq");
  memory->create(kn_, n, n, "pair:kn");
  memory->create(ks_, n, n, "pair:ks");
  memory->create(mu_, n, n, "pair:mu");
  memory->create(damping_, n, n, "pair:damping");
  memory->create(rolling_, n, n, "pair:rolling");
}

double PairLinearContactBond::parse_value(const char *keyword, const char *text)
{
  char *end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value))
    error->all(FLERR, "Pair linear/contactbond: {} must be a finite number, got '{}'", keyword, text);
  return value;
}

void PairLinearContactBond::settings(int narg, char **arg)
{
  int iarg = 0;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "maxpartners") == 0) {
      if (iarg + 2 > narg)
        error->all(FLERR, "Pair linear/contactbond: keyword maxpartners needs a value");
      const double v = parse_value("maxpartners", arg[iarg + 1]);
      if (v < 1 || v > 1000 || v != std::floor(v))
        error->all(FLERR, "Pair linear/contactbond: maxpartners must be a whole number in "
                   "[1, 1000], got {}", arg[iarg + 1]);
      maxpartners_ = (int) v;
      iarg += 2;
    } else {
      error->all(FLERR, "Pair linear/contactbond: unknown pair_style keyword {} (allowed: "
                 "maxpartners)", arg[iarg]);
    }
  }
}

void PairLinearContactBond::coeff(int narg, char **arg)
{
  if (narg < 2)
    error->all(FLERR, "Pair linear/contactbond: expected pair_coeff I J [kn v] [ks v] [mu v] "
               "[damping v] [rolling v]");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);

  double kn = kDefaultKn, ks = kDefaultKs, mu = kDefaultMu, damping = kDefaultDamping;
  double rolling = kDefaultRolling;
  for (int iarg = 2; iarg < narg; iarg += 2) {
    const char *key = arg[iarg];
    if (strcmp(key, "kn") && strcmp(key, "ks") && strcmp(key, "mu") && strcmp(key, "damping") &&
        strcmp(key, "rolling"))
      error->all(FLERR, "Pair linear/contactbond: unknown pair_coeff keyword {} (allowed: kn, "
                 "ks, mu, damping, rolling)", key);
    if (iarg + 1 >= narg)
      error->all(FLERR, "Pair linear/contactbond: pair_coeff keyword {} needs a value", key);
    const double v = parse_value(key, arg[iarg + 1]);
    if (!strcmp(key, "kn")) {
      if (!(v > 0.0)) error->all(FLERR, "Pair linear/contactbond: kn must be > 0 (force/distance), got {}", arg[iarg + 1]);
      kn = v;
    } else if (!strcmp(key, "ks")) {
      if (!(v >= 0.0)) error->all(FLERR, "Pair linear/contactbond: ks must be >= 0 (force/distance), got {}", arg[iarg + 1]);
      ks = v;
    } else if (!strcmp(key, "mu")) {
      if (!(v >= 0.0)) error->all(FLERR, "Pair linear/contactbond: mu must be >= 0, got {}", arg[iarg + 1]);
      mu = v;
    } else if (!strcmp(key, "rolling")) {
      if (!(v >= 0.0))
        error->all(FLERR, "Pair linear/contactbond: rolling must be >= 0 (rolling friction "
                   "coefficient), got {}", arg[iarg + 1]);
      rolling = v;
    } else {
      if (!(v >= 0.0 && v <= 1.0))
        error->all(FLERR, "Pair linear/contactbond: damping must be in [0, 1] (critical damping "
                   "ratio), got {}", arg[iarg + 1]);
      damping = v;
    }
  }

  int count = 0;
  for (int i = ilo; i <= ihi; ++i)
    for (int j = std::max(jlo, i); j <= jhi; ++j) {
      kn_[i][j] = kn;
      ks_[i][j] = ks;
      mu_[i][j] = mu;
      damping_[i][j] = damping;
      rolling_[i][j] = rolling;
      setflag[i][j] = 1;
      ++count;
    }
  if (count == 0) error->all(FLERR, "Pair linear/contactbond: pair_coeff {} {} sets no type pair", arg[0], arg[1]);
}

void PairLinearContactBond::init_style()
{
  if (domain->dimension != 2)
    error->all(FLERR, "Pair linear/contactbond requires dimension 2 (its shear law is planar)");
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Pair linear/contactbond requires atom_style sphere");
  if (force->newton_pair)
    error->all(FLERR, "Pair linear/contactbond requires newton_pair off (use: newton off): "
               "each rank updates the records of its own atoms");
  if (!comm->ghost_velocity)
    error->all(FLERR, "Pair linear/contactbond requires ghost velocities (use: comm_modify vel yes)");
  if (!atom->tag_enable) error->all(FLERR, "Pair linear/contactbond requires atom IDs");

  neighbor->add_request(this, NeighConst::REQ_SIZE);

  // The records live in a fix so that they travel with their atoms; re-use one that
  // a previous pair style instance or a restart left behind.
  Fix *fix = modify->get_fix_by_id(H::ID);
  if (fix && strcmp(fix->style, H::STYLE) != 0)
    error->all(FLERR, "Pair linear/contactbond: fix ID {} is taken by a fix of style {}", H::ID, fix->style);
  if (!fix) fix = modify->add_fix(fmt::format("{} all {} {}", H::ID, H::STYLE, maxpartners_), 0);
  history_ = static_cast<FixContactHistory *>(fix);
  if (history_->max_partners() != maxpartners_)
    error->all(FLERR, "Pair linear/contactbond: maxpartners {} differs from the {} of the existing "
               "contact records; unfix {} first to drop them", maxpartners_,
               history_->max_partners(), H::ID);

  double local = 0.0;
  for (int i = 0; i < atom->nlocal; ++i) local = std::max(local, atom->radius[i]);
  MPI_Allreduce(&local, &maxrad_, 1, MPI_DOUBLE, MPI_MAX, world);
}

double PairLinearContactBond::init_one(int i, int j)
{
  if (!setflag[i][j])
    error->all(FLERR, "Pair linear/contactbond: no pair_coeff for atom types {} {} (this style "
               "does not mix coefficients)", i, j);
  kn_[j][i] = kn_[i][j];
  ks_[j][i] = ks_[i][j];
  mu_[j][i] = mu_[i][j];
  damping_[j][i] = damping_[i][j];
  rolling_[j][i] = rolling_[i][j];
  // The size-aware neighbor list adds the skin to ri + rj; this cutoff sets the ghost cutoff.
  return 2.0 * maxrad_;
}

void PairLinearContactBond::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  double **x = atom->x, **v = atom->v, **f = atom->f;
  double **omega = atom->omega, **torque = atom->torque;
  const double *radius = atom->radius, *rmass = atom->rmass;
  const tagint *tag = atom->tag;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  // The set-up force computation of a run evaluates the state without advancing time,
  // so it must not advance the shear displacement either (or every run start would).
  const double dt = update->setupflag ? 0.0 : update->dt;
  FixContactHistory &hist = *history_;

  const int inum = list->inum;
  const int *ilist = list->ilist, *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  // Records are read in list order from the pair store, rebuilt after each list build.
  hist.open(list);

  for (int ii = 0; ii < inum; ++ii) {
    const int i = ilist[ii];
    const int *jlist = firstneigh[i];
    int *slots = hist.slots(ii);
    for (int jj = 0; jj < numneigh[i]; ++jj) {
      const int j = jlist[jj] & NEIGHMASK;
      const double dxij = x[i][0] - x[j][0], dyij = x[i][1] - x[j][1];
      const double rsq = dxij * dxij + dyij * dyij;
      const double radsum = radius[i] + radius[j];
      const bool touching = rsq < radsum * radsum;
      int &slot = slots[jj];
      if (!touching && slot < 0) continue;
      // An open contact that was never bonded, or whose bond broke, keeps no record.
      if ((!touching && hist.pair_record(slot)[H::STATE] != 1.0) || rsq == 0.0) {
        if (slot >= 0) hist.drop(slot);
        continue;
      }
      if (slot < 0) hist.create(slot, i, j);
      double *rec = hist.pair_record(slot);

      // Canonical order (a = lower atom ID): every copy of the pair, on any rank, runs the
      // same operations on the same numbers, so both records stay bitwise identical and
      // both ranks agree on breakage.
      const bool i_first = tag[i] < tag[j];
      const int a = i_first ? i : j, b = i_first ? j : i;
      const double dx = x[a][0] - x[b][0], dy = x[a][1] - x[b][1];
      const double r = std::sqrt(dx * dx + dy * dy);
      const double nx = dx / r, ny = dy / r, tx = -ny, ty = nx;
      const double gap = r - (radius[a] + radius[b]);
      // Lever arms to the middle of the overlap (or of the gap of a stretched bond).
      const double la = radius[a] + 0.5 * gap, lb = radius[b] + 0.5 * gap;
      const double dvx = v[a][0] - v[b][0], dvy = v[a][1] - v[b][1];
      const double vn = dvx * nx + dvy * ny;
      const double vt = dvx * tx + dvy * ty - (la * omega[a][2] + lb * omega[b][2]);
      const int ta = type[a], tb = type[b];
      const double kn = kn_[ta][tb], ks = ks_[ta][tb];

      double slip = rec[H::SLIP] + vt * dt;
      double fs = -ks * slip;
      double fn_el = 0.0;
      bool bonded = rec[H::STATE] == 1.0, keep = true;
      if (bonded) {
        fn_el = kn * (rec[H::GREF] - gap);
        const bool tension_break = -fn_el > rec[H::TENSILE];
        const bool shear_break = std::fabs(fs) > rec[H::SHEAR];
        if (tension_break || shear_break) {
          bonded = false;
          rec[H::STATE] = 0.0;
          if (a < nlocal) {
            if (tension_break) hist.broken_tension += 1.0;
            else hist.broken_shear += 1.0;
          }
        }
      }
      if (!bonded) {
        if (gap >= 0.0) {
          keep = false;
          fn_el = fs = 0.0;
        } else {
          fn_el = -kn * gap;
          const double cap = mu_[ta][tb] * fn_el;
          if (std::fabs(fs) > cap) {
            // Coulomb slip: the spring keeps the stretch that carries mu Fn.
            slip = std::copysign(cap, slip) / (ks > 0.0 ? ks : 1.0);
            fs = -std::copysign(cap, slip);
          }
        }
      }
      // Rolling resistance (PFC's rolling resistance linear model): an incremental
      // spring on the relative rotation, k_r = k_s Rbar^2, capped at mu_r Rbar Fn. Only
      // compression caps it, so a bonded pair in tension carries no moment.
      double roll = 0.0;
      const double mu_r = rolling_[ta][tb];
      if (keep && mu_r > 0.0) {
        const double rbar = radius[a] * radius[b] / (radius[a] + radius[b]);
        roll = rec[H::ROLL] - ks * rbar * rbar * (omega[a][2] - omega[b][2]) * dt;
        const double cap = mu_r * rbar * std::max(fn_el, 0.0);
        if (std::fabs(roll) > cap) roll = std::copysign(cap, roll);
      }
      double fn = fn_el;
      if (keep && damping_[ta][tb] > 0.0) {
        const double meff = rmass[a] * rmass[b] / (rmass[a] + rmass[b]);
        fn -= 2.0 * damping_[ta][tb] * std::sqrt(meff * kn) * vn;
        if (!bonded) fn = std::max(fn, 0.0);
      }

      if (!keep) {
        hist.drop(slot);
        continue;
      }
      rec[H::SLIP] = slip;
      rec[H::FN] = fn;
      rec[H::FS] = fs;
      rec[H::ROLL] = roll;

      // Force and torque on a; b gets the opposite force and the torque of its own arm.
      const double fxa = fn * nx + fs * tx, fya = fn * ny + fs * ty;
      const double sign_i = i_first ? 1.0 : -1.0;
      f[i][0] += sign_i * fxa;
      f[i][1] += sign_i * fya;
      torque[i][2] += sign_i * roll - (i_first ? la : lb) * fs;
      if (j < nlocal) {
        f[j][0] -= sign_i * fxa;
        f[j][1] -= sign_i * fya;
        torque[j][2] += -sign_i * roll - (i_first ? lb : la) * fs;
      }
      if (evflag)
        ev_tally_xyz(i, j, nlocal, 0, 0.0, 0.0, sign_i * fxa, sign_i * fya, 0.0, dxij, dyij, 0.0);
    }
  }
}

double PairLinearContactBond::bond_contacts(int groupbit, double tolerance, double tensile, double shear,
                                            double thickness)
{
  if (!list || !history_)
    error->all(FLERR, "Pair linear/contactbond: bonding needs a set-up run (internal error)");
  double **x = atom->x;
  const double *radius = atom->radius;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  double created = 0.0;

  FixContactHistory &hist = *history_;
  hist.open(list);
  for (int ii = 0; ii < list->inum; ++ii) {
    const int i = list->ilist[ii];
    if (!(mask[i] & groupbit)) continue;
    const int *jlist = list->firstneigh[i];
    int *slots = hist.slots(ii);
    for (int jj = 0; jj < list->numneigh[i]; ++jj) {
      const int j = jlist[jj] & NEIGHMASK;
      if (!(mask[j] & groupbit)) continue;
      const bool i_first = tag[i] < tag[j];
      const int a = i_first ? i : j, b = i_first ? j : i;
      const double dx = x[a][0] - x[b][0], dy = x[a][1] - x[b][1];
      const double gap = std::sqrt(dx * dx + dy * dy) - (radius[a] + radius[b]);
      if (!(gap < tolerance * std::min(radius[a], radius[b]))) continue;
      int &slot = slots[jj];
      if (slot < 0) hist.create(slot, i, j);
      double *rec = hist.pair_record(slot);
      if (rec[H::STATE] == 1.0) continue;
      rec[H::STATE] = 1.0;
      // Bonding must not change any force: an overlapping pair keeps its compression,
      // a pair with an open gap becomes force-free at that gap.
      rec[H::GREF] = std::max(gap, 0.0);
      // Strengths given as stresses act on the bond's section, PFC's parallel-bond
      // rectangle 2 min(ri, rj) x thickness (radius multiplier 1).
      const double section = thickness > 0.0 ? 2.0 * std::min(radius[a], radius[b]) * thickness : 1.0;
      rec[H::TENSILE] = tensile * section;
      rec[H::SHEAR] = shear * section;
      if (a < nlocal) created += 1.0;
    }
  }
  double total = 0.0;
  MPI_Allreduce(&created, &total, 1, MPI_DOUBLE, MPI_SUM, world);
  history_->add_created(total);
  return total;
}

void PairLinearContactBond::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; ++i)
    for (int j = i; j <= atom->ntypes; ++j) {
      fwrite(&setflag[i][j], sizeof(int), 1, fp);
      if (setflag[i][j]) {
        const double c[5] = {kn_[i][j], ks_[i][j], mu_[i][j], damping_[i][j], rolling_[i][j]};
        fwrite(c, sizeof(double), 5, fp);
      }
    }
}

void PairLinearContactBond::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  const int me = comm->me;
  for (int i = 1; i <= atom->ntypes; ++i)
    for (int j = i; j <= atom->ntypes; ++j) {
      if (me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
      if (!setflag[i][j]) continue;
      const int ncoeff = restart_format_ >= 2 ? 5 : 4;
      double c[5] = {0.0, 0.0, 0.0, 0.0, kDefaultRolling};
      if (me == 0) utils::sfread(FLERR, c, sizeof(double), ncoeff, fp, nullptr, error);
      MPI_Bcast(c, 5, MPI_DOUBLE, 0, world);
      kn_[i][j] = c[0];
      ks_[i][j] = c[1];
      mu_[i][j] = c[2];
      damping_[i][j] = c[3];
      rolling_[i][j] = c[4];
    }
}

void PairLinearContactBond::write_restart_settings(FILE *fp)
{
  fwrite(&kRestartFormat2, sizeof(int), 1, fp);
  fwrite(&maxpartners_, sizeof(int), 1, fp);
}

void PairLinearContactBond::read_restart_settings(FILE *fp)
{
  int first = 0;
  if (comm->me == 0) utils::sfread(FLERR, &first, sizeof(int), 1, fp, nullptr, error);
  MPI_Bcast(&first, 1, MPI_INT, 0, world);
  restart_format_ = first == kRestartFormat2 ? 2 : 1;
  maxpartners_ = first;
  if (restart_format_ == 2) {
    if (comm->me == 0) utils::sfread(FLERR, &maxpartners_, sizeof(int), 1, fp, nullptr, error);
    MPI_Bcast(&maxpartners_, 1, MPI_INT, 0, world);
  }
}

double PairLinearContactBond::memory_usage()
{
  const double n = atom->ntypes + 1;
  return 6.0 * n * n * sizeof(double);
}
