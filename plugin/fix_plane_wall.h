/* fix plane/wall: a pair of flat walls normal to x or y (the box sides, the box floor) with
   fix wall/gran's contact law, acting only on the disks near them. See
   plugin/doc/fix_plane_wall.rst. */
#ifndef CAVEIN_FIX_PLANE_WALL_H
#define CAVEIN_FIX_PLANE_WALL_H

#include "fix_near_wall.h"

namespace LAMMPS_NS {

class FixPlaneWall : public FixNearWall {
 public:
  FixPlaneWall(class LAMMPS *, int, char **);

 protected:
  bool near(double x, double y, double radius, double margin) const override;
  int contacts(double x, double y, double radius, Contact *out, int &primary) const override;

 private:
  int axis_;          // 0: xplane, 1: yplane
  double lo_, hi_;    // NULL: +-1e20, as wall/gran's BIG
  double offset(double x, double y) const;
};

}    // namespace LAMMPS_NS

#endif
