/* Registers cavein's styles with LAMMPS and exports the C entry points that the
   Python driver calls through ctypes (see coupling/plugin.py). */

#include "lammpsplugin.h"

#include "fix_darcy_drag.h"
#include "lammps.h"
#include "modify.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

namespace {

Fix *darcy_drag_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixDarcyDrag(lmp, argc, argv);
}

// Return codes shared with coupling/plugin.py.
enum Status { OK = 0, NO_SUCH_FIX = 1, WRONG_STYLE = 2, SIZE_MISMATCH = 3, NOT_FINITE = 4 };

int find_darcy_fix(void *handle, const char *fix_id, FixDarcyDrag **out)
{
  auto *lmp = static_cast<LAMMPS *>(handle);
  Fix *fix = lmp->modify->get_fix_by_id(fix_id);
  if (!fix) return NO_SUCH_FIX;
  if (strcmp(fix->style, "darcy/drag") != 0) return WRONG_STYLE;
  *out = static_cast<FixDarcyDrag *>(fix);
  return OK;
}

}    // namespace

#define CAVEIN_EXPORT extern "C" __attribute__((visibility("default")))

void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  lammpsplugin_t plugin;
  auto register_style = (lammpsplugin_regfunc) regfunc;

  plugin.version = LAMMPS_VERSION;
  plugin.style = "fix";
  plugin.name = "darcy/drag";
  plugin.info = "cavein: seepage force -V grad(p) from a pore-pressure grid, and cell solid fraction";
  plugin.author = "cavein developers";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &darcy_drag_creator;
  plugin.handle = handle;
  (*register_style)(&plugin, lmp);
}

// Grid of fix `fix_id`: nx, ny and {xlo, ylo, dx, dy, thickness}.
CAVEIN_EXPORT int cavein_darcy_grid(void *lmp, const char *fix_id, int *nx, int *ny, double *geometry)
{
  FixDarcyDrag *fix = nullptr;
  if (int status = find_darcy_fix(lmp, fix_id, &fix)) return status;
  *nx = fix->nx();
  *ny = fix->ny();
  fix->geometry(geometry);
  return OK;
}

// Copy a cell-centred pore-pressure array (ny rows of nx values) into the fix. Each MPI
// rank holds its own copy of the grid, so every rank calls this.
CAVEIN_EXPORT int cavein_darcy_set_pressure(void *lmp, const char *fix_id, const double *pressure,
                                            int nx, int ny)
{
  FixDarcyDrag *fix = nullptr;
  if (int status = find_darcy_fix(lmp, fix_id, &fix)) return status;
  if (nx != fix->nx() || ny != fix->ny()) return SIZE_MISMATCH;
  for (long k = 0; k < (long) nx * ny; ++k)
    if (!std::isfinite(pressure[k])) return NOT_FINITE;
  fix->set_pressure(pressure);
  return OK;
}

// Solid (disk) area fraction of every cell, summed over all ranks: a collective call.
CAVEIN_EXPORT int cavein_darcy_solid_fraction(void *lmp, const char *fix_id, double *out, int nx,
                                              int ny)
{
  FixDarcyDrag *fix = nullptr;
  if (int status = find_darcy_fix(lmp, fix_id, &fix)) return status;
  if (nx != fix->nx() || ny != fix->ny()) return SIZE_MISMATCH;
  fix->solid_fraction(out);
  return OK;
}
