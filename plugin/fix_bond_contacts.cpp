#include "fix_bond_contacts.h"

#include "error.h"
#include "force.h"
#include "pair_linear_contactbond.h"

#include <cmath>
#include <cstdlib>
#include <cstring>

using namespace LAMMPS_NS;

FixBondContacts::FixBondContacts(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), tolerance_(-1.0), tensile_(-1.0), shear_(-1.0), thickness_(0.0), created_(0.0),
    done_(false), pair_(nullptr)
{
  scalar_flag = 1;
  global_freq = 1;
  extscalar = 0;

  for (int iarg = 3; iarg < narg; iarg += 2) {
    const char *key = arg[iarg];
    double *target = nullptr;
    if (!strcmp(key, "tolerance")) target = &tolerance_;
    else if (!strcmp(key, "tensile")) target = &tensile_;
    else if (!strcmp(key, "shear")) target = &shear_;
    else if (!strcmp(key, "area")) target = &thickness_;
    else
      error->all(FLERR, "Fix bond/contacts: unknown keyword {} (allowed: tolerance, tensile, shear, area)",
                 key);
    if (iarg + 1 >= narg) error->all(FLERR, "Fix bond/contacts: keyword {} needs a value", key);
    *target = parse_value(key, arg[iarg + 1]);
    if (target == &thickness_) {
      if (thickness_ < 0.0)
        error->all(FLERR, "Fix bond/contacts: area must be >= 0 (the disks' thickness, distance units; "
                   "0: strengths are forces), got {}", arg[iarg + 1]);
      continue;
    }
    if (*target < 0.0)
      error->all(FLERR, "Fix bond/contacts: {} must be >= 0 ({}), got {}", key,
                 target == &tolerance_ ? "a fraction of the smaller radius" : "force, or stress with area",
                 arg[iarg + 1]);
  }
  if (tolerance_ < 0.0 || tensile_ < 0.0 || shear_ < 0.0)
    error->all(FLERR, "Fix bond/contacts: expected fix ID group bond/contacts tolerance T "
               "tensile FT shear FS");
}

double FixBondContacts::parse_value(const char *keyword, const char *text)
{
  char *end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value))
    error->all(FLERR, "Fix bond/contacts: {} must be a finite number, got '{}'", keyword, text);
  return value;
}

void FixBondContacts::init()
{
  pair_ = dynamic_cast<PairLinearContactBond *>(force->pair_match("linear/contactbond", 1, 0));
  if (!pair_) error->all(FLERR, "Fix bond/contacts requires pair_style linear/contactbond");
}

// After the set-up force computation the neighbor list is current: bond from it. Only
// once, so that a fix left in place does not bond new contacts at every run.
void FixBondContacts::setup(int /*vflag*/)
{
  if (done_) return;
  created_ = pair_->bond_contacts(groupbit, tolerance_, tensile_, shear_, thickness_);
  done_ = true;
}
