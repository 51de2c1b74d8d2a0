#include "fix_plane_wall.h"

#include "error.h"

#include <cmath>
#include <cstdlib>
#include <cstring>

using namespace LAMMPS_NS;

namespace {

constexpr double kBig = 1.0e20;

double bound(Error *error, const char *text, double none)
{
  if (strcmp(text, "NULL") == 0) return none;
  char *end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value))
    error->all(FLERR, "Fix plane/wall: a wall position must be a finite number or NULL, got {}", text);
  return value;
}

}    // namespace

// Arguments: ID group plane/wall granular hooke ... (wall_law.h) xplane|yplane LO HI
FixPlaneWall::FixPlaneWall(LAMMPS *lmp, int narg, char **arg) :
    FixNearWall(lmp, narg, arg, 1), axis_(0), lo_(-kBig), hi_(kBig)
{
  int iarg = parse_law(narg, arg, 3);
  if (iarg + 3 != narg) error->all(FLERR, "Fix plane/wall: expected xplane|yplane LO HI after the contact law");
  if (strcmp(arg[iarg], "xplane") == 0) axis_ = 0;
  else if (strcmp(arg[iarg], "yplane") == 0) axis_ = 1;
  else error->all(FLERR, "Fix plane/wall: expected xplane or yplane, got {}", arg[iarg]);
  lo_ = bound(error, arg[iarg + 1], -kBig);
  hi_ = bound(error, arg[iarg + 2], kBig);
  if (!(lo_ < hi_)) error->all(FLERR, "Fix plane/wall: LO must be below HI");
  start_storage();
}

// wall/gran's choice: the nearer of the two planes, signed towards the disk.
double FixPlaneWall::offset(double x, double y) const
{
  const double s = axis_ == 0 ? x : y;
  const double del1 = s - lo_, del2 = hi_ - s;
  return del1 < del2 ? del1 : -del2;
}

bool FixPlaneWall::near(double x, double y, double radius, double margin) const
{
  return std::fabs(offset(x, y)) < radius + margin;
}

int FixPlaneWall::contacts(double x, double y, double /*radius*/, Contact *out, int &primary) const
{
  const double d = offset(x, y);
  primary = 0;
  out[0] = {0, axis_ == 0 ? d : 0.0, axis_ == 0 ? 0.0 : d, std::sqrt(d * d)};
  return 1;
}
