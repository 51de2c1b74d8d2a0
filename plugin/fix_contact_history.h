/* Internal fix of pair linear/contactbond: per-atom contact and bond records, keyed by the
   partner's atom ID, that migrate with their atoms and survive binary restarts. */
#ifndef CAVEIN_FIX_CONTACT_HISTORY_H
#define CAVEIN_FIX_CONTACT_HISTORY_H

#include "fix.h"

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
    TOUCHED,    // 1 once the pair computation kept the record this step
    ROLL,       // rolling moment on the lower-ID atom about z (force*distance); last, so
                // that restarts written before it existed read with ROLL = 0
    NFIELD
  };
  static constexpr const char *ID = "cavein_contacts";
  static constexpr const char *STYLE = "CAVEIN_CONTACT_HISTORY";

  FixContactHistory(class LAMMPS *, int, char **);
  ~FixContactHistory() override;
  int setmask() override { return 0; }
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

  int find(int i, tagint partner) const
  {
    for (int k = 0; k < npartner_[i]; ++k)
      if (partner_[k][i] == partner) return k;
    return -1;
  }
  int add(int i, tagint partner);
  double *record(int i, int k) { return values_[k] + (std::size_t) i * NFIELD; }
  int count(int i) const { return npartner_[i]; }
  tagint partner(int i, int k) const { return partner_[k][i]; }
  // Drops every record of an owned atom that the last pair computation did not keep.
  void sweep();

  int max_partners() const { return maxpartners_; }
  void mark_stale() { stale_ = true; }
  void add_created(double n) { created_ += n; }
  // Per-rank counts, each pair counted on the rank owning its lower-ID atom.
  double broken_tension = 0.0, broken_shear = 0.0, lost = 0.0;

 private:
  int maxpartners_;
  int nmax_rows_ = 0;    // atoms allocated in partner_ and values_
  int *npartner_;
  // Slot-major: partner_[k][i] is atom i's k-th partner ID, values_[k] + i * NFIELD its record.
  tagint **partner_;
  double **values_;
  double created_;    // bonds created, identical on every rank
  bool stale_;
  double totals_[7];
  void reduce();
};

}    // namespace LAMMPS_NS

#endif
