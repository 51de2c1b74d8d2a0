/* The disk-wall contact law of LAMMPS's `fix wall/gran ... granular hooke KN DAMP tangential
   linear_history KT XT MU damping MODEL [limit_damping]` (GRANULAR package, 22 Jul 2025),
   written out for 2D disks so that cavein's near-wall fixes (tunnel/wall, plane/wall) give
   the same forces as wall/gran and wall/gran/region on the same contacts. */
#ifndef CAVEIN_WALL_LAW_H
#define CAVEIN_WALL_LAW_H

namespace LAMMPS_NS {

class Error;

struct WallLaw {
  enum Damping { MASS_VELOCITY, COEFF_RESTITUTION };
  double kn = 0.0;       // normal stiffness (N/m)
  double dashpot = 0.0;  // the DAMP argument: gamma (1/s) or the restitution e
  double kt = 0.0;       // tangential stiffness (N/m)
  double xt = 0.0;       // tangential damping over normal damping
  double mu = 0.0;       // friction coefficient
  Damping damping = MASS_VELOCITY;
  bool limit_damping = false;
  double damp = 0.0;     // the damping model's prefactor coefficient, from dashpot

  // Reads `granular hooke KN DAMP tangential linear_history KT XT MU damping MODEL
  // [limit_damping]` from arg[iarg]; returns the index after it. `who` names the fix.
  int parse(Error *error, const char *who, int narg, char **arg, int iarg);
};

// Force (fx, fy) and torque tz of the wall on a disk of radius `radius`, mass `mass`,
// velocity v (vx, vy) and spin wz, with (dx, dy) from the contact point to the centre and r
// its length (< radius). `history` holds the two tangential displacement components of
// this contact; it is advanced when `update` (not in a run's set-up), as wall/gran does.
void wall_force(const WallLaw &law, double dx, double dy, double r, double radius, double mass,
                const double *v, double wz, double dt, double *history, bool update, double *out);

}    // namespace LAMMPS_NS

#endif
