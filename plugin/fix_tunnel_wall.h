/* fix tunnel/wall: the rigid circular lining of a tunnel, closed or with an opening, as
   cavein's decks built it from regions for fix wall/gran/region (common/tunnel_wall.in,
   common/tunnel_wall_open.in), acting only on the disks near it. See
   plugin/doc/fix_tunnel_wall.rst. */
#ifndef CAVEIN_FIX_TUNNEL_WALL_H
#define CAVEIN_FIX_TUNNEL_WALL_H

#include "fix_near_wall.h"

namespace LAMMPS_NS {

class FixTunnelWall : public FixNearWall {
 public:
  // History slots: the ring, the opening's pocket arc, the two rounded edges.
  enum Surface { RING = 0, POCKET = 1, EDGE_A = 2, EDGE_B = 3 };

  FixTunnelWall(class LAMMPS *, int, char **);
  int modify_param(int, char **) override;

 protected:
  bool near(double x, double y, double radius, double margin) const override;
  int contacts(double x, double y, double radius, Contact *out, int &primary) const override;

 private:
  double cx_, cy_, r_;
  bool open_;
  double px_, py_, pr_, ax_, ay_, bx_, by_, er_;
  int read_opening(int narg, char **arg, int iarg);
};

}    // namespace LAMMPS_NS

#endif
