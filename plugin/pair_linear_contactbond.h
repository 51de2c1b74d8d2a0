/* pair_style linear/contactbond: PFC-style linear contact model with linear contact bonds
   for 2D disks. See plugin/doc/pair_linear_contactbond.rst. */
#ifndef CAVEIN_PAIR_LINEAR_CONTACTBOND_H
#define CAVEIN_PAIR_LINEAR_CONTACTBOND_H

#include "pair.h"

namespace LAMMPS_NS {

class FixContactHistory;

class PairLinearContactBond : public Pair {
 public:
  PairLinearContactBond(class LAMMPS *);
  ~PairLinearContactBond() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  double memory_usage() override;

  // Bonds every pair of group atoms in the neighbor list whose gap is below
  // tolerance * min(ri, rj); returns the number of new bonds over all ranks. Collective.
  // thickness > 0: tensile and shear are stresses, applied over a section 2 min(ri, rj) x thickness.
  double bond_contacts(int groupbit, double tolerance, double tensile, double shear, double thickness = 0.0);

 private:
  double **kn_, **ks_, **mu_, **damping_, **rolling_;
  int maxpartners_;
  int restart_format_;
  double maxrad_;
  FixContactHistory *history_;

  void allocate();
  double parse_value(const char *keyword, const char *text);
};

}    // namespace LAMMPS_NS

#endif
