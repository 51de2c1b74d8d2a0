/* fix bond/contacts: install linear contact bonds of pair linear/contactbond between the
   group's touching (or nearly touching) disks, once, at the set-up of the next run. */
#ifndef CAVEIN_FIX_BOND_CONTACTS_H
#define CAVEIN_FIX_BOND_CONTACTS_H

#include "fix.h"

namespace LAMMPS_NS {

class FixBondContacts : public Fix {
 public:
  FixBondContacts(class LAMMPS *, int, char **);
  int setmask() override { return 0; }
  void init() override;
  void setup(int) override;
  double compute_scalar() override { return created_; }

 private:
  // thickness_ > 0: tensile_ and shear_ are stresses over a bond section 2 min(ri, rj) x thickness_.
  double tolerance_, tensile_, shear_, thickness_;
  double created_;
  bool done_;
  class PairLinearContactBond *pair_;
  double parse_value(const char *keyword, const char *text);
};

}    // namespace LAMMPS_NS

#endif
