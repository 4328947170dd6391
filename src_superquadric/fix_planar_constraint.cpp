/* ----------------------------------------------------------------------
    iceshear: contact sub-models and energy tally for LIGGGHTS-PUBLIC 3.8.0
    (2D DEM of ice rubble in a shear box with rate-dependent friction)

    This file is part of iceshear and is compiled into LIGGGHTS(R), which
    is open-source, distributed under the terms of the GNU Public License,
    version 2 or later. iceshear is free software; you can redistribute it
    and/or modify it under the terms of the GNU General Public License as
    published by the Free Software Foundation; either version 2 of the
    License, or (at your option) any later version. It is distributed in
    the hope that it will be useful, but WITHOUT ANY WARRANTY; without even
    the implied warranty of MERCHANTABILITY or FITNESS FOR A PARTICULAR
    PURPOSE. See the GNU General Public License for more details: the
    top-level LICENSE file, or http://www.gnu.org/licenses .

    SPDX-License-Identifier: GPL-2.0-or-later

    LIGGGHTS(R) and CFDEM(R) are registered trade marks of DCS Computing
    GmbH; iceshear is not affiliated with DCS Computing GmbH.
-------------------------------------------------------------------------
    Contributing authors and copyright for this file:
    Copyright 2026-     the iceshear developers
------------------------------------------------------------------------- */

#include "fix_planar_constraint.h"
#include "atom.h"
#include "error.h"
#include "modify.h"
#include "update.h"
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

/* ---------------------------------------------------------------------- */

FixPlanarConstraint::FixPlanarConstraint(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg)
{
  if (narg != 3)
    error->fix_error(FLERR, this, "takes no arguments: fix ID group planar/constraint");
}

/* ---------------------------------------------------------------------- */

int FixPlanarConstraint::setmask()
{
  int mask = 0;
  mask |= POST_FORCE;
  return mask;
}

/* ---------------------------------------------------------------------- */

void FixPlanarConstraint::init()
{
  if (!atom->superquadric_flag || !atom->quaternion || !atom->angmom)
    error->fix_error(FLERR, this, "requires atom style superquadric (quaternion and angmom)");
  if (!atom->omega || !atom->torque)
    error->fix_error(FLERR, this, "requires per-atom omega and torque");
  // force fixes defined after this one would add fz and x/y torque back
  int me = -1;
  for (int i = 0; i < modify->nfix; i++)
    if (modify->fix[i] == this) me = i;
  for (int i = me + 1; i < modify->nfix; i++)
    if (modify->fmask[i] & POST_FORCE) {
      char msg[256];
      snprintf(msg, sizeof(msg),
               "fix %s (%s) is defined after this fix and acts in post_force: "
               "define fix planar/constraint after every force fix",
               modify->fix[i]->id, modify->fix[i]->style);
      error->fix_error(FLERR, this, msg);
    }
}

/* ---------------------------------------------------------------------- */

void FixPlanarConstraint::setup(int)
{
  constrain();
}

/* ---------------------------------------------------------------------- */

void FixPlanarConstraint::post_force(int)
{
  constrain();
}

/* ---------------------------------------------------------------------- */

void FixPlanarConstraint::constrain()
{
  double **v = atom->v;
  double **f = atom->f;
  double **omega = atom->omega;
  double **angmom = atom->angmom;
  double **torque = atom->torque;
  double **quat = atom->quaternion;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    f[i][2] = 0.0;
    v[i][2] = 0.0;
    torque[i][0] = torque[i][1] = 0.0;
    angmom[i][0] = angmom[i][1] = 0.0;
    omega[i][0] = omega[i][1] = 0.0;
    // nearest rotation about z: q = (w, 0, 0, z) / |(w, z)|
    double *q = quat[i];
    const double norm = std::sqrt(q[0]*q[0] + q[3]*q[3]);
    if (norm < 1e-6) {
      char msg[160];
      snprintf(msg, sizeof(msg), "atom %d is turned upside down about an in-plane axis "
               "(quaternion %g %g %g %g): not a rotation about z", atom->tag[i], q[0], q[1], q[2], q[3]);
      error->one(FLERR, msg);
    }
    q[0] /= norm;
    q[1] = 0.0;
    q[2] = 0.0;
    q[3] /= norm;
  }
}
