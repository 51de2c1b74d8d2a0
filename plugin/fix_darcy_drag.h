/* fix darcy/drag: seepage force of a pore-pressure grid on 2D disks. */
#ifndef CAVEIN_FIX_DARCY_DRAG_H
#define CAVEIN_FIX_DARCY_DRAG_H

#include "fix.h"

#include <vector>

namespace LAMMPS_NS {

class FixDarcyDrag : public Fix {
 public:
  FixDarcyDrag(class LAMMPS *, int, char **);
  ~FixDarcyDrag() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

  // Grid geometry and the Python hand-over; see plugin/doc/fix_darcy_drag.rst.
  int nx() const { return nx_; }
  int ny() const { return ny_; }
  void geometry(double *out) const;
  void set_pressure(const double *p);
  void set_seepage_factor(const double *factor, double gamma_w);
  void solid_fraction(double *out) const;

 private:
  double xlo_, ylo_, dx_, dy_;
  int nx_, ny_;
  double thickness_;
  double gravity_;                  // g (m/s^2) along -y; 0: none
  bool local_damping_;
  double damping_linear_, damping_angular_;
  std::vector<double> pressure_;    // cell-centred, index j * nx + i
  std::vector<double> factor_;      // seepage factor per cell (1: the force is -V grad p)
  double gamma_w_;                  // unit weight of water that splits buoyancy off
  std::vector<double> gradient_;    // A, B, C, D per square between four cell centres
  struct DragLookup;

  double totals_[3];    // fx, fy, atoms outside: over all ranks, at the last step
  bool totals_current_;
  int extlist_[3];

  double parse_number(const char *keyword, const char *text);
  int parse_count(const char *keyword, const char *text);
  void apply_drag();
  void apply_all();
  void update_gradient_table();
  void sum_totals();
  DragLookup lookup() const;    // the grid's drag per disk, for the loops over the atoms
};

}    // namespace LAMMPS_NS

#endif
