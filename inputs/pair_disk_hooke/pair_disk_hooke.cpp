/* pair_style disk/hooke: see pair_disk_hooke.h and README.md beside it. */

#include "pair_disk_hooke.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "utils.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;

PairDiskHooke::PairDiskHooke(LAMMPS *lmp) : Pair(lmp), kn(0.0), etan(0.0), maxrad(nullptr)
{
  single_enable = 1;
  restartinfo = 1;
  one_coeff = 1;              // one law for every type pair: pair_coeff * *
  finitecutflag = 1;          // the cut-off follows the atoms' radii
  no_virial_fdotr_compute = 1;  // the virial is tallied pair by pair (per-atom virial too)
}

PairDiskHooke::~PairDiskHooke()
{
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(maxrad);
  }
}

void PairDiskHooke::allocate()
{
  allocated = 1;
  const int n = atom->ntypes + 1;
  memory->create(setflag, n, n, "pair:setflag");
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++) setflag[i][j] = 0;
  memory->create(cutsq, n, n, "pair:cutsq");
  memory->create(maxrad, n, "pair:maxrad");
}

/* f = (k_n delta - eta_n v_n) n on i for every overlapping pair of the half list */
void PairDiskHooke::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  const double *radius = atom->radius;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;

  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  double evdwl = 0.0;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xi = x[i][0], yi = x[i][1], zi = x[i][2];
    const double vxi = v[i][0], vyi = v[i][1], vzi = v[i][2];
    const double radi = radius[i];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    double fxi = 0.0, fyi = 0.0, fzi = 0.0;

    for (int jj = 0; jj < jnum; jj++) {
      const int j = jlist[jj] & NEIGHMASK;
      const double delx = xi - x[j][0];
      const double dely = yi - x[j][1];
      const double delz = zi - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double radsum = radi + radius[j];
      if (rsq >= radsum * radsum) continue;

      const double r = sqrt(rsq);
      const double rinv = 1.0 / r;
      const double nx = delx * rinv, ny = dely * rinv, nz = delz * rinv;
      const double delta = radsum - r;
      const double vn = (vxi - v[j][0]) * nx + (vyi - v[j][1]) * ny + (vzi - v[j][2]) * nz;
      const double fn = kn * delta - etan * vn;
      const double fx = fn * nx, fy = fn * ny, fz = fn * nz;

      fxi += fx;
      fyi += fy;
      fzi += fz;
      if (newton_pair || j < nlocal) {
        f[j][0] -= fx;
        f[j][1] -= fy;
        f[j][2] -= fz;
      }
      if (evflag) {
        if (eflag) evdwl = 0.5 * kn * delta * delta;
        ev_tally_xyz(i, j, nlocal, newton_pair, evdwl, 0.0, fx, fy, fz, delx, dely, delz);
      }
    }
    f[i][0] += fxi;
    f[i][1] += fyi;
    f[i][2] += fzi;
  }
}

/* pair_style disk/hooke k_n eta_n */
void PairDiskHooke::settings(int narg, char **arg)
{
  if (narg != 2) error->all(FLERR, "Illegal pair_style disk/hooke command: expected k_n eta_n");
  kn = utils::numeric(FLERR, arg[0], false, lmp);
  etan = utils::numeric(FLERR, arg[1], false, lmp);
  if (kn <= 0.0) error->all(FLERR, "pair_style disk/hooke: k_n = {} must be > 0", kn);
  if (etan < 0.0) error->all(FLERR, "pair_style disk/hooke: eta_n = {} must be >= 0", etan);
}

/* pair_coeff * *  (no coefficients: the law is the same for every pair) */
void PairDiskHooke::coeff(int narg, char **arg)
{
  if (narg != 2) error->all(FLERR, "Illegal pair_coeff command for disk/hooke: use pair_coeff * *");
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, arg[0], 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, arg[1], 1, atom->ntypes, jlo, jhi, error);
  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = MAX(jlo, i); j <= jhi; j++) {
      setflag[i][j] = 1;
      count++;
    }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients");
}

/* size neighbor lists (cut-off r_i + r_j + skin per pair), radii of this run's start */
void PairDiskHooke::init_style()
{
  if (!atom->radius_flag || !atom->rmass_flag)
    error->all(FLERR, "Pair disk/hooke requires per-atom radius and mass (atom_style sphere)");
  if (comm->ghost_velocity == 0)
    error->all(FLERR, "Pair disk/hooke requires ghost atoms to store velocity: comm_modify vel yes");

  neighbor->add_request(this, NeighConst::REQ_SIZE);

  const int ntypes = atom->ntypes;
  double *onerad = new double[ntypes + 1];
  for (int t = 0; t <= ntypes; t++) onerad[t] = 0.0;
  const double *radius = atom->radius;
  const int *type = atom->type;
  for (int i = 0; i < atom->nlocal; i++) onerad[type[i]] = MAX(onerad[type[i]], radius[i]);
  MPI_Allreduce(onerad, maxrad, ntypes + 1, MPI_DOUBLE, MPI_MAX, world);
  delete[] onerad;
}

double PairDiskHooke::init_one(int i, int j)
{
  if (setflag[i][j] == 0) error->all(FLERR, "All pair coeffs are not set (pair_coeff * *)");
  return maxrad[i] + maxrad[j];
}

/* the same law for one pair (compute pair/local, ...): energy returned, fforce = |f|/r */
double PairDiskHooke::single(int i, int j, int /*itype*/, int /*jtype*/, double rsq,
                             double /*factor_coul*/, double /*factor_lj*/, double &fforce)
{
  const double radsum = atom->radius[i] + atom->radius[j];
  if (rsq >= radsum * radsum) {
    fforce = 0.0;
    return 0.0;
  }
  double **x = atom->x;
  double **v = atom->v;
  const double r = sqrt(rsq);
  const double rinv = 1.0 / r;
  const double delta = radsum - r;
  const double vn = ((v[i][0] - v[j][0]) * (x[i][0] - x[j][0]) +
                     (v[i][1] - v[j][1]) * (x[i][1] - x[j][1]) +
                     (v[i][2] - v[j][2]) * (x[i][2] - x[j][2])) * rinv;
  fforce = (kn * delta - etan * vn) * rinv;
  return 0.5 * kn * delta * delta;
}

void PairDiskHooke::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) fwrite(&setflag[i][j], sizeof(int), 1, fp);
}

void PairDiskHooke::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  const int me = comm->me;
  for (int i = 1; i <= atom->ntypes; i++)
    for (int j = i; j <= atom->ntypes; j++) {
      if (me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
      MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
    }
}

void PairDiskHooke::write_restart_settings(FILE *fp)
{
  fwrite(&kn, sizeof(double), 1, fp);
  fwrite(&etan, sizeof(double), 1, fp);
}

void PairDiskHooke::read_restart_settings(FILE *fp)
{
  if (comm->me == 0) {
    utils::sfread(FLERR, &kn, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &etan, sizeof(double), 1, fp, nullptr, error);
  }
  MPI_Bcast(&kn, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&etan, 1, MPI_DOUBLE, 0, world);
}

double PairDiskHooke::memory_usage()
{
  return Pair::memory_usage() + (atom->ntypes + 1) * sizeof(double);
}
