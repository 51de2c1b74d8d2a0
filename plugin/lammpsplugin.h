/* The LAMMPS plugin ABI, declared here because the wheel ships no lammpsplugin.h.
   Layout as documented in the LAMMPS manual ("Writing plugins"). */
#ifndef CAVEIN_LAMMPSPLUGIN_H
#define CAVEIN_LAMMPSPLUGIN_H

// The wheel ships no version.h. This is the version of the lammps wheel pinned in
// pyproject.toml; LAMMPS only logs a notice when it differs.
#ifndef LAMMPS_VERSION
#define LAMMPS_VERSION "22 Jul 2025"
#endif

extern "C" {

typedef void *(lammpsplugin_factory1)(void *);
typedef void *(lammpsplugin_factory2)(void *, int, char **);

typedef struct {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    lammpsplugin_factory1 *v1;
    lammpsplugin_factory2 *v2;
  } creator;
  void *handle;
} lammpsplugin_t;

typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);

/* Entry point LAMMPS looks up after dlopen(). */
__attribute__((visibility("default"))) void lammpsplugin_init(void *lmp, void *handle,
                                                              void *regfunc);
}

#endif
