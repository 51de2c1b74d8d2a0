/* fix evaporate/gate: let a fix evaporate run only on steps after a check that found atoms
   in its region, so that its forced neighbor-list rebuilds happen only when it deletes.
   See plugin/doc/fix_evaporate_gate.rst. */
#ifndef CAVEIN_FIX_EVAPORATE_GATE_H
#define CAVEIN_FIX_EVAPORATE_GATE_H

#include "fix.h"

#include <string>

namespace LAMMPS_NS {

class FixEvaporateGate : public Fix {
 public:
  FixEvaporateGate(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void end_of_step() override;
  double compute_scalar() override { return opened_; }

 private:
  int check_every_;
  std::string target_id_, region_id_;
  Fix *target_;
  class Region *region_;
  double opened_;    // checks that found atoms inside, since the fix was defined
  void gate();
};

}    // namespace LAMMPS_NS

#endif
