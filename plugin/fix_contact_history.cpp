#include "fix_contact_history.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "memory.h"
#include "neigh_list.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mpi.h>
#ifdef __linux__
#include <sys/mman.h>
#endif

using namespace LAMMPS_NS;

namespace {
// The per-atom records are touched only at list builds, flushes, migration and restarts.
// Stored slot-major, slot k of all atoms in one block, the slots no atom uses are never
// touched and stay out of resident memory; the blocks are 2 MB-aligned and marked for
// transparent huge pages (Linux: enabled "always" or "madvise") for the builds' sweeps.
constexpr std::size_t kHugePage = std::size_t(2) << 20;

// Slot-major storage: slot k of every atom is contiguous (atom i at slots[k] + i * width),
// so a sweep over atoms in memory order streams through each slot.
template <typename T> T **grow_slots(T **slots, int old_n, int new_n, int nslots, int width)
{
  const std::size_t per_slot = (std::size_t) std::max(new_n, 1) * width;
  const std::size_t bytes = sizeof(T) * per_slot * nslots;
  const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
  T *data = static_cast<T *>(std::aligned_alloc(kHugePage, rounded));
  if (!data) return nullptr;
#ifdef MADV_HUGEPAGE
  madvise(data, rounded, MADV_HUGEPAGE);    // a hint: failure is harmless
#endif
  if (slots) {
    for (int k = 0; k < nslots; ++k)
      std::memcpy(data + k * per_slot, slots[k], sizeof(T) * (std::size_t) old_n * width);
    std::free(slots[0]);
  } else {
    slots = static_cast<T **>(std::malloc(sizeof(T *) * nslots));
    if (!slots) return nullptr;
  }
  for (int k = 0; k < nslots; ++k) slots[k] = data + k * per_slot;
  return slots;
}

template <typename T> void free_slots(T **slots)
{
  if (!slots) return;
  std::free(slots[0]);
  std::free(slots);
}
}    // namespace

// Arguments: ID all CAVEIN_CONTACT_HISTORY maxpartners. Created by pair linear/contactbond.
FixContactHistory::FixContactHistory(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), maxpartners_(0), npartner_(nullptr), partner_(nullptr),
    values_(nullptr), created_(0.0), stale_(true), totals_{}
{
  if (narg != 4) error->all(FLERR, "Fix {} is internal to pair linear/contactbond", STYLE);
  maxpartners_ = std::atoi(arg[3]);
  if (maxpartners_ < 1) error->all(FLERR, "Fix {}: maxpartners must be >= 1", STYLE);

  restart_global = 1;
  restart_peratom = 1;
  create_attribute = 1;
  vector_flag = 1;
  size_vector = 7;
  global_freq = 1;
  extvector = 0;
  maxexchange = 1 + maxpartners_ * (1 + NFIELD);

  FixContactHistory::grow_arrays(atom->nmax);
  atom->add_callback(Atom::GROW);
  atom->add_callback(Atom::RESTART);
  for (int i = 0; i < atom->nmax; ++i) npartner_[i] = 0;
}

FixContactHistory::~FixContactHistory()
{
  if (copymode) return;
  atom->delete_callback(id, Atom::GROW);
  atom->delete_callback(id, Atom::RESTART);
  memory->destroy(npartner_);
  free_slots(partner_);
  free_slots(values_);
}

int FixContactHistory::setmask()
{
  return FixConst::POST_NEIGHBOR | FixConst::MIN_POST_NEIGHBOR;
}

void FixContactHistory::too_many(tagint atom_id) const
{
  error->one(FLERR,
             "Atom {} has more than {} contacts or bonds: raise the maxpartners keyword of "
             "pair_style linear/contactbond",
             atom_id, maxpartners_);
}

void FixContactHistory::append(int i, tagint partner, const double *rec)
{
  const int k = npartner_[i];
  if (k == maxpartners_) too_many(atom->tag[i]);
  partner_[k][i] = partner;
  std::copy(rec, rec + NFIELD, values_[k] + (std::size_t) i * NFIELD);
  npartner_[i] = k + 1;
}

// A new list: no index has changed since the old one's build unless a callback already
// released the store.
void FixContactHistory::post_neighbor()
{
  release();
}

// Between runs the per-atom records are the truth: commands may add, delete or move atoms.
void FixContactHistory::post_run()
{
  release();
}

void FixContactHistory::build(NeighList *list)
{
  const int nlocal = atom->nlocal;
  const tagint *tag = atom->tag;
  // TOUCHED marks the per-atom records claimed by a listed pair; the others are dropped.
  for (int i = 0; i < nlocal; ++i)
    for (int k = 0; k < npartner_[i]; ++k) values_[k][(std::size_t) i * NFIELD + TOUCHED] = 0.0;

  const int inum = list->inum;
  first_.resize(inum + 1);
  first_[0] = 0;
  for (int ii = 0; ii < inum; ++ii) first_[ii + 1] = first_[ii] + list->numneigh[list->ilist[ii]];
  slot_.assign(first_[inum], -1);
  pool_.clear();
  ends_.clear();
  live_.assign(nlocal, 0);
  nlocal_built_ = nlocal;

  for (int ii = 0; ii < inum; ++ii) {
    const int i = list->ilist[ii];
    const int *jlist = list->firstneigh[i];
    int *row = slots(ii);
    for (int jj = 0; jj < list->numneigh[i]; ++jj) {
      const int j = jlist[jj] & NEIGHMASK;
      const int ki = find(i, tag[j]);
      const int kj = j < nlocal ? find(j, tag[i]) : -1;
      if (ki < 0 && kj < 0) continue;
      double *src = ki >= 0 ? record(i, ki) : record(j, kj);
      src[TOUCHED] = 1.0;
      if (kj >= 0) record(j, kj)[TOUCHED] = 1.0;
      row[jj] = (int) ends_.size();
      pool_.insert(pool_.end(), src, src + NFIELD);
      ends_.push_back({i, j, tag[i], tag[j]});
      ++live_[i];
      if (j < nlocal) ++live_[j];
    }
  }
  // A bond whose pair left the neighbor list (stretched past the skin) can no longer be
  // evaluated, so it is counted as broken, on the rank owning its lower-ID atom.
  for (int i = 0; i < nlocal; ++i)
    for (int k = 0; k < npartner_[i]; ++k) {
      const double *rec = record(i, k);
      if (rec[TOUCHED] == 0.0 && rec[STATE] == 1.0 && tag[i] < partner_[k][i]) lost += 1.0;
    }
  built_ = true;
  dirty_ = true;    // the unclaimed per-atom records are gone from the truth
  stale_ = true;
}

void FixContactHistory::create(int &slot, int i, int j)
{
  const int nlocal = nlocal_built_;
  if (++live_[i] > maxpartners_) too_many(atom->tag[i]);
  if (j < nlocal && ++live_[j] > maxpartners_) too_many(atom->tag[j]);
  slot = (int) ends_.size();
  pool_.resize(pool_.size() + NFIELD, 0.0);
  pool_[(std::size_t) slot * NFIELD + TOUCHED] = 1.0;
  ends_.push_back({i, j, atom->tag[i], atom->tag[j]});
}

void FixContactHistory::drop(int &slot)
{
  const Ends &e = ends_[slot];
  --live_[e.i];
  if (e.j < nlocal_built_) --live_[e.j];
  pool_[(std::size_t) slot * NFIELD + TOUCHED] = 0.0;
  slot = -1;
}

void FixContactHistory::flush()
{
  if (!dirty_) return;
  for (int i = 0; i < nlocal_built_; ++i) npartner_[i] = 0;
  const std::size_t n = ends_.size();
  for (std::size_t s = 0; s < n; ++s) {
    const double *rec = pool_.data() + s * NFIELD;
    if (rec[TOUCHED] == 0.0) continue;
    const Ends &e = ends_[s];
    append(e.i, e.tj, rec);
    if (e.j < nlocal_built_) append(e.j, e.ti, rec);
  }
  dirty_ = false;
}

void FixContactHistory::reduce()
{
  flush();
  const int nlocal = atom->nlocal;
  const tagint *tag = atom->tag;
  double local[6] = {0.0, 0.0, broken_tension, broken_shear, lost, 0.0};
  for (int i = 0; i < nlocal; ++i)
    for (int k = 0; k < npartner_[i]; ++k) {
      if (tag[i] > partner_[k][i]) continue;
      if (values_[k][i * NFIELD + STATE] == 1.0)
        local[1] += 1.0;
      else
        local[5] += 1.0;
    }
  double global[6];
  MPI_Allreduce(local, global, 6, MPI_DOUBLE, MPI_SUM, world);
  totals_[0] = created_;
  totals_[1] = global[1];
  totals_[2] = created_ - global[1];
  totals_[3] = global[2];
  totals_[4] = global[3];
  totals_[5] = global[4];
  totals_[6] = global[5];
  stale_ = false;
}

// created, intact, broken (= created - intact), broken in tension, in shear, lost beyond
// the neighbor cutoff, frictional contacts. A collective call.
double FixContactHistory::compute_vector(int n)
{
  if (stale_) reduce();
  return totals_[n];
}

void FixContactHistory::write_restart(FILE *fp)
{
  if (comm->me != 0) return;
  const int size = sizeof(double);
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(&created_, sizeof(double), 1, fp);
}

void FixContactHistory::restart(char *buf)
{
  created_ = reinterpret_cast<const double *>(buf)[0];
  stale_ = true;
}

double FixContactHistory::memory_usage()
{
  const double per_atom = sizeof(int) + maxpartners_ * (sizeof(tagint) + NFIELD * sizeof(double));
  return atom->nmax * per_atom + sizeof(int) * (first_.capacity() + slot_.capacity() + live_.capacity()) +
      sizeof(double) * pool_.capacity() + sizeof(Ends) * ends_.capacity();
}

void FixContactHistory::grow_arrays(int nmax)
{
  flush();    // indices hold, only the arrays move
  memory->grow(npartner_, nmax, "contact_history:npartner");
  partner_ = grow_slots(partner_, nmax_rows_, nmax, maxpartners_, 1);
  values_ = grow_slots(values_, nmax_rows_, nmax, maxpartners_, (int) NFIELD);
  if (!partner_ || !values_)
    error->one(FLERR, "Fix {}: out of memory for the contact records of {} atoms", STYLE, nmax);
  nmax_rows_ = nmax;
}

void FixContactHistory::copy_arrays(int i, int j, int /*delflag*/)
{
  release();
  npartner_[j] = npartner_[i];
  for (int k = 0; k < npartner_[i]; ++k) {
    partner_[k][j] = partner_[k][i];
    std::copy(values_[k] + i * NFIELD, values_[k] + (i + 1) * NFIELD, values_[k] + j * NFIELD);
  }
}

void FixContactHistory::set_arrays(int i)
{
  release();
  npartner_[i] = 0;
}

int FixContactHistory::pack_exchange(int i, double *buf)
{
  release();
  int m = 0;
  buf[m++] = ubuf(npartner_[i]).d;
  for (int k = 0; k < npartner_[i]; ++k) {
    buf[m++] = ubuf(partner_[k][i]).d;
    for (int v = 0; v < NFIELD; ++v) buf[m++] = values_[k][i * NFIELD + v];
  }
  return m;
}

int FixContactHistory::unpack_exchange(int i, double *buf)
{
  release();
  int m = 0;
  npartner_[i] = (int) ubuf(buf[m++]).i;
  for (int k = 0; k < npartner_[i]; ++k) {
    partner_[k][i] = (tagint) ubuf(buf[m++]).i;
    for (int v = 0; v < NFIELD; ++v) values_[k][i * NFIELD + v] = buf[m++];
  }
  return m;
}

// Restart layout per atom: total count (this value included), npartner, then per record
// the partner ID and the fields. IDs are stored as doubles, exact below 2^53.
int FixContactHistory::pack_restart(int i, double *buf)
{
  flush();    // restart files written during a run (restart command) see the current step
  int m = 1;
  buf[m++] = npartner_[i];
  for (int k = 0; k < npartner_[i]; ++k) {
    buf[m++] = (double) partner_[k][i];
    for (int v = 0; v < NFIELD; ++v) buf[m++] = values_[k][i * NFIELD + v];
  }
  buf[0] = m;
  return m;
}

void FixContactHistory::unpack_restart(int i, int nth)
{
  double **extra = atom->extra;
  int m = 0;
  for (int n = 0; n < nth; ++n) m += static_cast<int>(extra[i][m]);
  const int size = static_cast<int>(extra[i][m++]);
  const int count = static_cast<int>(extra[i][m++]);
  if (count > maxpartners_)
    error->one(FLERR,
               "Restart holds {} contact records for atom {} but maxpartners is {}: raise the "
               "maxpartners keyword of pair_style linear/contactbond",
               count, atom->tag[i], maxpartners_);
  // Files written before a field was appended hold fewer fields per record; the size of
  // the atom's block tells how many, and the missing ones start at zero.
  const int nfield = count > 0 ? (size - 2) / count - 1 : NFIELD;
  if (nfield < TOUCHED + 1 || nfield > NFIELD)
    error->one(FLERR, "Restart contact records of atom {} hold {} fields, this plugin reads {} "
               "to {}: the file was written by another cavein version", atom->tag[i], nfield,
               TOUCHED + 1, (int) NFIELD);
  npartner_[i] = count;
  for (int k = 0; k < count; ++k) {
    partner_[k][i] = (tagint) extra[i][m++];
    double *rec = values_[k] + i * NFIELD;
    for (int v = 0; v < nfield; ++v) rec[v] = extra[i][m++];
    std::fill(rec + nfield, rec + NFIELD, 0.0);
    rec[TOUCHED] = 0.0;
  }
}

int FixContactHistory::size_restart(int i)
{
  flush();
  return 2 + npartner_[i] * (1 + NFIELD);
}

int FixContactHistory::maxsize_restart()
{
  return 2 + maxpartners_ * (1 + NFIELD);
}
