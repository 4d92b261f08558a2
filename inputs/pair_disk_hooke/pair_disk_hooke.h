/* pair_style disk/hooke -- the normal-only linear spring-dashpot of Saitoh, Magnanimo &
   Luding (2012), Eq. (2), and nothing else:

       f_ij = (k_n delta_ij - eta_n v_n,ij) n_ij,   delta_ij = r_i + r_j - |x_i - x_j| > 0,

   with n_ij = (x_i - x_j)/|x_i - x_j|, v_n,ij = (v_i - v_j) . n_ij and a constant (not
   mass-scaled) eta_n.  Radii are the per-atom radii (atom_style sphere), read at every
   force evaluation, so disks may grow (fix adapt).  The elastic energy k_n delta^2 / 2 is
   tallied per contact; the virial is the pairwise sum of r_ij f_ij.

   Usage:  pair_style disk/hooke k_n eta_n
           pair_coeff * *
*/
#ifndef JAMMING2D_PAIR_DISK_HOOKE_H
#define JAMMING2D_PAIR_DISK_HOOKE_H

#include "pair.h"

namespace LAMMPS_NS {

class PairDiskHooke : public Pair {
 public:
  PairDiskHooke(class LAMMPS *);
  ~PairDiskHooke() override;

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  double single(int, int, int, int, double, double, double, double &) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  double memory_usage() override;

 protected:
  double kn;       // normal spring constant k_n [force/length]
  double etan;     // normal viscosity eta_n [force/velocity]
  double *maxrad;  // largest radius of each atom type at the start of the run (cut-offs)

  void allocate();
};

}    // namespace LAMMPS_NS

#endif
