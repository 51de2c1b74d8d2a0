/* The machinery shared by cavein's rigid walls (fix tunnel/wall, fix plane/wall): the contact
   law of wall/gran (wall_law.h) applied only to the disks near the wall, a list refreshed
   whenever LAMMPS rebuilds its neighbour lists (a disk moves less than half the skin between
   two rebuilds, so a disk further than the skin from the wall cannot reach it before the
   next one). Tangential history per wall surface and disk, kept through atom exchanges and
   restart files; per-atom contacts as wall/gran's `contacts` keyword gives them. */
#ifndef CAVEIN_FIX_NEAR_WALL_H
#define CAVEIN_FIX_NEAR_WALL_H

#include "fix.h"
#include "wall_law.h"

#include <vector>

namespace LAMMPS_NS {

class FixNearWall : public Fix {
 public:
  // Per-atom columns, as wall/gran ... contacts: flag, force (3), contact point (3), radius.
  static constexpr int COLUMNS = 8;
  static constexpr int MAX_SURFACES = 4;

  FixNearWall(class LAMMPS *, int, char **, int surfaces);
  ~FixNearWall() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;
  double memory_usage() override;

  int near_count() const { return (int) near_.size(); }

 protected:
  struct Contact {
    int surface;        // which surface (history slot), 0 .. surfaces - 1
    double dx, dy, r;   // from the contact point to the disk's centre, and its length
  };
  WallLaw law_;
  // Reads the contact law from arg[iarg]; returns the index after it.
  int parse_law(int narg, char **arg, int iarg) { return law_.parse(error, style, narg, arg, iarg); }
  // Call after the constructor has parsed its arguments: allocates and registers per-atom storage.
  void start_storage();
  // Forces a refresh of the near list at the next step (the geometry changed).
  void refresh() { stale_ = true; }
  // Whether a disk at (x, y) of radius `radius` lies within `margin` of touching the wall.
  virtual bool near(double x, double y, double radius, double margin) const = 0;
  // The disk's contacts (count; -1: its centre is outside the wall's region, where the wall
  // acts not at all, as wall/gran/region skips it). `primary`: a contact whose force and
  // point the per-atom output prefers to the others (-1: none, the last one counts).
  virtual int contacts(double x, double y, double radius, Contact *out, int &primary) const = 0;

 private:
  int surfaces_;
  double **history_;          // per atom: 2 components per surface
  std::vector<int> near_;
  bool stale_;
  int built_nlocal_;
  void build_near();
  void clear_row(int i);
};

}    // namespace LAMMPS_NS

#endif
