/* fix sector/loads: the earth pressure on 12 sectors of 30 deg of a circular tunnel wall,
   sampled every N steps from a fix wall/gran/region's contacts, as the mean and the maximum
   over each window of W steps, and every sample of the window. See
   plugin/doc/fix_sector_loads.rst. */
#ifndef CAVEIN_FIX_SECTOR_LOADS_H
#define CAVEIN_FIX_SECTOR_LOADS_H

#include "fix.h"

#include <array>
#include <string>
#include <vector>

namespace LAMMPS_NS {

class FixSectorLoads : public Fix {
 public:
  static constexpr int SECTORS = 12;
  // Vector entries after the 2 x 12 statistics: the sample count and the closing step of
  // the last complete window.
  static constexpr int COUNT = 2 * SECTORS, CLOSED_AT = 2 * SECTORS + 1;

  FixSectorLoads(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void end_of_step() override;
  double compute_vector(int) override;
  double compute_array(int, int) override;

  // The last complete window's samples, row after row of SECTORS pressures (Pa).
  const double *samples() const { return published_.data(); }
  int sample_count() const { return published_count_; }
  int sample_capacity() const { return capacity_; }
  bigint closed_at() const { return published_step_; }

 private:
  int window_;
  int capacity_;    // W / N: the most samples a window can hold
  std::string wall_id_;
  Fix *wall_;
  double cx_, cy_, radius_;
  int samples_, published_count_;
  bigint window_index_, published_step_;
  std::array<double, SECTORS> sum_, max_, mean_out_, max_out_;
  // Allocated once: the window being filled and the last complete one, swapped at a close.
  std::vector<double> current_, published_;
  void sample(double *pressure);
  void clear();
  void find_wall();
};

}    // namespace LAMMPS_NS

#endif
