/* Registers cavein's styles with LAMMPS and exports the C entry points that the
   Python driver calls through ctypes (see coupling/plugin.py). */

#include "lammpsplugin.h"

#include "fix_bond_contacts.h"
#include "fix_contact_history.h"
#include "fix_darcy_drag.h"
#include "fix_evaporate_gate.h"
#include "fix_sector_loads.h"
#include "fix_plane_wall.h"
#include "fix_tunnel_wall.h"
#include "atom.h"
#include "force.h"
#include "pair_linear_contactbond.h"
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

int find_sector_fix(void *handle, const char *fix_id, FixSectorLoads **out)
{
  auto *lmp = static_cast<LAMMPS *>(handle);
  Fix *fix = lmp->modify->get_fix_by_id(fix_id);
  if (!fix) return NO_SUCH_FIX;
  if (strcmp(fix->style, "sector/loads") != 0) return WRONG_STYLE;
  *out = static_cast<FixSectorLoads *>(fix);
  return OK;
}

Pair *linear_contactbond_creator(LAMMPS *lmp)
{
  return new PairLinearContactBond(lmp);
}

Fix *bond_contacts_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixBondContacts(lmp, argc, argv);
}

Fix *evaporate_gate_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixEvaporateGate(lmp, argc, argv);
}

Fix *sector_loads_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixSectorLoads(lmp, argc, argv);
}

Fix *tunnel_wall_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixTunnelWall(lmp, argc, argv);
}

Fix *plane_wall_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixPlaneWall(lmp, argc, argv);
}

Fix *contact_history_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixContactHistory(lmp, argc, argv);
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

  plugin.style = "pair";
  plugin.name = "linear/contactbond";
  plugin.info = "cavein: 2D linear contact model with PFC-style linear contact bonds";
  plugin.creator.v1 = (lammpsplugin_factory1 *) &linear_contactbond_creator;
  (*register_style)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "bond/contacts";
  plugin.info = "cavein: bond the touching disks of a group for pair linear/contactbond";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &bond_contacts_creator;
  (*register_style)(&plugin, lmp);

  plugin.name = "evaporate/gate";
  plugin.info = "cavein: let fix evaporate run (and rebuild lists) only when its region holds atoms";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &evaporate_gate_creator;
  (*register_style)(&plugin, lmp);

  plugin.name = "sector/loads";
  plugin.info = "cavein: earth pressure on 12 sectors of a tunnel wall, sampled: each window's samples, mean, maximum";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &sector_loads_creator;
  (*register_style)(&plugin, lmp);

  plugin.name = "tunnel/wall";
  plugin.info = "cavein: rigid circular tunnel lining, closed or opened, on the disks near it (wall/gran's hooke law)";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &tunnel_wall_creator;
  (*register_style)(&plugin, lmp);

  plugin.name = "plane/wall";
  plugin.info = "cavein: flat walls normal to x or y on the disks near them (wall/gran's hooke law)";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &plane_wall_creator;
  (*register_style)(&plugin, lmp);

  plugin.name = FixContactHistory::STYLE;
  plugin.info = "cavein: contact and bond records of pair linear/contactbond (internal)";
  plugin.creator.v2 = (lammpsplugin_factory2 *) &contact_history_creator;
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

// Seepage factor of every cell (ny rows of nx values, each finite and > 0) and the unit
// weight of water that separates the buoyancy from the seepage force. Every rank calls it.
CAVEIN_EXPORT int cavein_darcy_set_seepage_factor(void *lmp, const char *fix_id, const double *factor,
                                                  int nx, int ny, double gamma_w)
{
  FixDarcyDrag *fix = nullptr;
  if (int status = find_darcy_fix(lmp, fix_id, &fix)) return status;
  if (nx != fix->nx() || ny != fix->ny()) return SIZE_MISMATCH;
  if (!(std::isfinite(gamma_w) && gamma_w >= 0.0)) return NOT_FINITE;
  for (long k = 0; k < (long) nx * ny; ++k)
    if (!(std::isfinite(factor[k]) && factor[k] > 0.0)) return NOT_FINITE;
  fix->set_seepage_factor(factor, gamma_w);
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

// The samples of fix sector/loads `fix_id`'s last complete window: `count` rows of 12
// sector pressures (Pa) into `out` (room for `capacity` rows, at least the fix's W / N),
// the step at which the window closed into `step` (-1 before any). The same on every rank.
// With too small a `capacity`, `count` is set to the rows needed and SIZE_MISMATCH returned.
CAVEIN_EXPORT int cavein_sector_samples(void *lmp, const char *fix_id, double *out, int capacity,
                                        int *count, double *step)
{
  FixSectorLoads *fix = nullptr;
  if (int status = find_sector_fix(lmp, fix_id, &fix)) return status;
  if (capacity < fix->sample_capacity()) {
    *count = fix->sample_capacity();
    return SIZE_MISMATCH;
  }
  *count = fix->sample_count();
  *step = (double) fix->closed_at();
  std::memcpy(out, fix->samples(), sizeof(double) * (size_t) *count * FixSectorLoads::SECTORS);
  return OK;
}

// Contact records held by this rank's atoms (both atoms of a pair hold one): partner IDs,
// normal force (compression > 0) and shear force on the lower-ID atom, bonded flag.
// Returns the number of records, filling at most `capacity`; -1 if there are none because
// pair linear/contactbond never ran. Not collective.
CAVEIN_EXPORT int cavein_contact_records(void *handle, int capacity, int *itag, int *jtag,
                                         double *fn, double *fs, int *bonded)
{
  auto *lmp = static_cast<LAMMPS *>(handle);
  auto *hist = dynamic_cast<FixContactHistory *>(lmp->modify->get_fix_by_id(FixContactHistory::ID));
  if (!hist) return -1;
  hist->flush();
  const int nlocal = lmp->atom->nlocal;
  const tagint *tag = lmp->atom->tag;
  int n = 0;
  for (int i = 0; i < nlocal; ++i)
    for (int k = 0; k < hist->count(i); ++k, ++n) {
      if (n >= capacity) continue;
      const double *rec = hist->record(i, k);
      itag[n] = (int) tag[i];
      jtag[n] = (int) hist->partner(i, k);
      fn[n] = rec[FixContactHistory::FN];
      fs[n] = rec[FixContactHistory::FS];
      bonded[n] = rec[FixContactHistory::STATE] == 1.0;
    }
  return n;
}
