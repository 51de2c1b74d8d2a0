#include "wall_law.h"

#include "error.h"

#include <cmath>
#include <cstdlib>
#include <cstring>

using namespace LAMMPS_NS;

namespace {

constexpr double kPi = 3.14159265358979323846;
// GranSubModTangential's threshold for re-projecting the history onto the tangent plane.
constexpr double kFrameEpsilon = 1e-10;

double number(Error *error, const char *who, const char *text, const char *what)
{
  char *end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value))
    error->all(FLERR, "Fix {}: {} must be a finite number, got {}", who, what, text);
  return value;
}

void expect(Error *error, const char *who, int narg, char **arg, int iarg, const char *word)
{
  if (iarg >= narg || strcmp(arg[iarg], word) != 0)
    error->all(FLERR, "Fix {}: expected '{}' at argument {} (granular hooke KN DAMP tangential "
               "linear_history KT XT MU damping mass_velocity|coeff_restitution [limit_damping])",
               who, word, iarg + 1);
}

}    // namespace

int WallLaw::parse(Error *error, const char *who, int narg, char **arg, int iarg)
{
  expect(error, who, narg, arg, iarg++, "granular");
  expect(error, who, narg, arg, iarg++, "hooke");
  if (iarg + 2 > narg) error->all(FLERR, "Fix {}: hooke needs KN DAMP", who);
  kn = number(error, who, arg[iarg++], "KN");
  dashpot = number(error, who, arg[iarg++], "DAMP");
  expect(error, who, narg, arg, iarg++, "tangential");
  expect(error, who, narg, arg, iarg++, "linear_history");
  if (iarg + 3 > narg) error->all(FLERR, "Fix {}: linear_history needs KT XT MU", who);
  kt = number(error, who, arg[iarg++], "KT");
  xt = number(error, who, arg[iarg++], "XT");
  mu = number(error, who, arg[iarg++], "MU");
  expect(error, who, narg, arg, iarg++, "damping");
  if (iarg >= narg) error->all(FLERR, "Fix {}: damping needs a model", who);
  if (strcmp(arg[iarg], "mass_velocity") == 0) {
    damping = MASS_VELOCITY;
    damp = dashpot;
  } else if (strcmp(arg[iarg], "coeff_restitution") == 0) {
    damping = COEFF_RESTITUTION;
    if (!(dashpot > 0.0 && dashpot <= 1.0))
      error->all(FLERR, "Fix {}: coeff_restitution needs 0 < DAMP <= 1, got {}", who, dashpot);
    // GranSubModDampingCoeffRestitution::init() for the hooke normal model.
    const double log_e = std::log(dashpot);
    damp = -2.0 * log_e / std::sqrt(kPi * kPi + log_e * log_e);
  } else {
    error->all(FLERR, "Fix {}: damping model must be mass_velocity or coeff_restitution, got {}", who,
               arg[iarg]);
  }
  ++iarg;
  if (iarg < narg && strcmp(arg[iarg], "limit_damping") == 0) {
    limit_damping = true;
    ++iarg;
  }
  if (kn < 0.0 || dashpot < 0.0 || kt < 0.0 || xt < 0.0 || mu < 0.0)
    error->all(FLERR, "Fix {}: KN, DAMP, KT, XT and MU must be >= 0", who);
  if (!(kt > 0.0)) error->all(FLERR, "Fix {}: KT must be > 0", who);
  return iarg;
}

// GranularModel::calculate_forces() with a wall (vj = 0, omegaj = 0) in the xy plane, the
// hooke normal model, mass_velocity or coeff_restitution damping and linear_history
// tangential model without synchronized Verlet. The z components vanish in 2D and are left
// out; every operation on x and y is kept in LAMMPS's order.
void LAMMPS_NS::wall_force(const WallLaw &law, double dx, double dy, double r, double radius, double mass,
                           const double *v, double wz, double dt, double *history, bool update, double *out)
{
  const double rinv = 1.0 / r;
  const double delta = radius - r;
  const double nx = dx * rinv, ny = dy * rinv;
  // The relative velocity splits along the full-step normal in this LAMMPS (newer ones use
  // the half-step normal; the bit-for-bit test in tests/test_near_walls.py tells).
  const double hx = nx, hy = ny;
  const double vnnr = v[0] * hx + v[1] * hy;
  const double vtx = v[0] - vnnr * hx, vty = v[1] - vnnr * hy;
  // vtr = vt - (radius omega) x n, with omega along z.
  const double wr = radius * wz;
  const double vtrx = vtx - (-wr * hy), vtry = vty - (wr * hx);

  const double fnormal = law.kn * delta;
  const double prefactor = law.damping == WallLaw::MASS_VELOCITY
      ? law.damp * mass
      : law.damp * std::sqrt(mass * fnormal / delta);
  double fntot = fnormal + (-prefactor * vnnr);
  if (law.limit_damping && fntot < 0.0) fntot = 0.0;
  const double fscrit = std::fabs(fntot) * law.mu;
  const double damp_t = law.xt * prefactor;

  if (update) {
    const double rsht = history[0] * nx + history[1] * ny;
    if (std::fabs(rsht) * law.kt > kFrameEpsilon * fscrit) {
      // Project onto the tangent and keep the length (rotate_rescale_vec).
      const double length = std::sqrt(history[0] * history[0] + history[1] * history[1]);
      history[0] -= rsht * nx;
      history[1] -= rsht * ny;
      const double projected = std::sqrt(history[0] * history[0] + history[1] * history[1]);
      const double scale = projected > 0.0 ? length / projected : 0.0;
      history[0] *= scale;
      history[1] *= scale;
    }
    history[0] += dt * vtrx;
    history[1] += dt * vtry;
  }
  const double fdx = -damp_t * vtrx, fdy = -damp_t * vtry;
  double fsx = -law.kt * history[0] + fdx, fsy = -law.kt * history[1] + fdy;
  const double magfs = std::sqrt(fsx * fsx + fsy * fsy);
  if (magfs > fscrit) {
    const double shrmag = std::sqrt(history[0] * history[0] + history[1] * history[1]);
    if (shrmag != 0.0) {
      const double scale = fscrit / magfs;
      fsx *= scale;
      fsy *= scale;
      history[0] = (fsx - fdx) * (-1.0 / law.kt);
      history[1] = (fsy - fdy) * (-1.0 / law.kt);
    } else {
      fsx = fsy = 0.0;
    }
  }
  out[0] = fntot * nx + fsx;
  out[1] = fntot * ny + fsy;
  // torque = -(n x fs) radius
  out[2] = -(nx * fsy - ny * fsx) * radius;
}
