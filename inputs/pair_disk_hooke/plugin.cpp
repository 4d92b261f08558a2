/* Registers pair_style disk/hooke with a LAMMPS that loads this library with `plugin load`.

   The LAMMPS wheel ships the headers of the classes but not the one that declares the
   plugin record, so it is declared here.  LAMMPS calls lammpsplugin_init(lmp, handle,
   regfunc) after dlopen(); the record names the style and gives a factory for it; LAMMPS
   accepts it only if its version string equals LAMMPS' own (given by the build as
   JAMMING2D_LAMMPS_VERSION, e.g. "22 Jul 2025"). */

#include "pair_disk_hooke.h"

#ifndef JAMMING2D_LAMMPS_VERSION
#error "JAMMING2D_LAMMPS_VERSION (the LAMMPS version string) must be given by the build"
#endif

using namespace LAMMPS_NS;

extern "C" {
// the registration record, laid out as LAMMPS' plugin loader reads it
typedef void *(plugin_factory_v1)(void *);
typedef void *(plugin_factory_v2)(void *, int, char **);
typedef struct {
  const char *version;
  const char *style;
  const char *name;
  const char *info;
  const char *author;
  union {
    plugin_factory_v1 *v1;    // pair, bond, ... styles: constructed from LAMMPS * only
    plugin_factory_v2 *v2;    // fix and compute styles: also their arguments
  } creator;
  void *handle;
} plugin_record;
typedef void (*plugin_register_fn)(plugin_record *, void *);

void lammpsplugin_init(void *lmp, void *handle, void *regfunc);
}

static Pair *create_pair_disk_hooke(LAMMPS *lmp)
{
  return new PairDiskHooke(lmp);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  plugin_record record;
  record.version = JAMMING2D_LAMMPS_VERSION;
  record.style = "pair";
  record.name = "disk/hooke";
  record.info = "normal-only linear spring-dashpot f = k_n delta - eta_n v_n (Saitoh et al. 2012, Eq. 2)";
  record.author = "jamming2d";
  record.creator.v1 = (plugin_factory_v1 *) &create_pair_disk_hooke;
  record.handle = handle;
  ((plugin_register_fn) regfunc)(&record, lmp);
}
