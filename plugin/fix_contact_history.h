/* Internal fix of pair linear/contactbond: the contact and bond records.

   Two stores hold them. Between neighbor-list builds the pair style reads and writes a
   record per listed pair, in list order (the "pair store", like LAMMPS' fix neigh/history).
   Per-atom records, keyed by the partner's atom ID, are what migrates with the atoms and
   goes into restart files; the pair store is written back into them ("flushed") before any
   atom changes its index, and rebuilt from them after each neighbor-list build. */
#ifndef CAVEIN_FIX_CONTACT_HISTORY_H
#define CAVEIN_FIX_CONTACT_HISTORY_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixContactHistory : public Fix {
 public:
  // Fields of one record; both atoms of a pair hold bitwise-identical copies.
  enum Field {
    STATE,      // 1 bonded, 0 frictional contact (never bonded or broken)
    GREF,       // reference gap of the bond (distance)
    TENSILE,    // tensile strength of the bond (force)
    SHEAR,      // shear strength of the bond (force)
    SLIP,       // shear displacement along t = z x n, n from higher-ID to lower-ID atom
    FN,         // last normal force, compression > 0, on the lower-ID atom along n
    FS,         // last shear force on the lower-ID atom along t
    TOUCHED,    // 1 while the record is live (in the pair store; claims during build())
    ROLL,       // rolling moment on the lower-ID atom about z (force*distance); last, so
                // that restarts written before it existed read with ROLL = 0
    NFIELD
  };
  static constexpr const char *ID = "cavein_contacts";
  static constexpr const char *STYLE = "CAVEIN_CONTACT_HISTORY";

  FixContactHistory(class LAMMPS *, int, char **);
  ~FixContactHistory() override;
  int setmask() override;
  void post_neighbor() override;
  void setup_post_neighbor() override { post_neighbor(); }
  void min_post_neighbor() override { post_neighbor(); }
  void post_run() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  double memory_usage() override;

  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;

  // Per-atom records (current only after flush()).
  int count(int i) const { return npartner_[i]; }
  tagint partner(int i, int k) const { return partner_[k][i]; }
  double *record(int i, int k) { return values_[k] + (std::size_t) i * NFIELD; }
  // Writes the pair store back into the per-atom records, if it changed since. Safe at any
  // moment of a step at which no atom has changed its index since the last list build.
  void flush();

  // The pair store. Every user of `list` that reads or writes records calls open() first:
  // it builds the store after a list build and marks it changed. slots(ii) is the row of
  // the ii-th atom of `list`: one entry per neighbor, the index of the pair's record or -1.
  void open(class NeighList *list)
  {
    if (!built_) build(list);
    dirty_ = stale_ = true;
  }
  int *slots(int ii) { return slot_.data() + first_[ii]; }
  double *pair_record(int s) { return pool_.data() + (std::size_t) s * NFIELD; }
  // A zeroed record for owned atom i and neighbor j; the slot entry is set to it.
  void create(int &slot, int i, int j);
  void drop(int &slot);

  int max_partners() const { return maxpartners_; }
  void add_created(double n) { created_ += n; }
  // Per-rank counts, each pair counted on the rank owning its lower-ID atom.
  double broken_tension = 0.0, broken_shear = 0.0, lost = 0.0;

 private:
  int maxpartners_;
  int nmax_rows_ = 0;    // atoms allocated in partner_ and values_
  int find(int i, tagint partner) const
  {
    for (int k = 0; k < npartner_[i]; ++k)
      if (partner_[k][i] == partner) return k;
    return -1;
  }
  void build(class NeighList *list);
  void append(int i, tagint partner, const double *rec);
  void too_many(tagint atom_id) const;
  // Writes the pair store back while its indices still hold, and lets the next open()
  // rebuild it: at a new list, at the end of a run, and at the first callback of a step
  // that changes atom indices (migration, deletion, creation, sorting).
  void release()
  {
    flush();
    built_ = false;
  }
  int *npartner_;
  // Slot-major: partner_[k][i] is atom i's k-th partner ID, values_[k] + i * NFIELD its record.
  tagint **partner_;
  double **values_;
  // The pair store, valid while built_: records in pool_, their two atoms in ends_.
  struct Ends {
    int i, j;    // local indices at the build (j may be a ghost)
    tagint ti, tj;
  };
  std::vector<int> first_, slot_;
  std::vector<double> pool_;
  std::vector<Ends> ends_;
  std::vector<int> live_;    // live records per owned atom, to enforce maxpartners
  int nlocal_built_ = 0;
  bool built_ = false, dirty_ = false;
  double created_;    // bonds created, identical on every rank
  bool stale_;
  double totals_[7];
  void reduce();
};

}    // namespace LAMMPS_NS

#endif
