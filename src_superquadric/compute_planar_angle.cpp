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


#include "compute_planar_angle.h"

#include <cmath>
#include "atom.h"
#include "error.h"
#include "memory.h"
#include "update.h"

using namespace LAMMPS_NS;

ComputePlanarAngle::ComputePlanarAngle(LAMMPS *lmp, int &iarg, int narg, char **arg) :
  Compute(lmp, iarg, narg, arg), nmax(0), angle(NULL)
{
  if (narg != iarg) error->all(FLERR, "Illegal compute planar/angle command: no arguments after the style");
#ifndef SUPERQUADRIC_ACTIVE_FLAG
  error->all(FLERR, "compute planar/angle needs the superquadric build (bash engine/build.sh superquadric)");
#endif
  peratom_flag = 1;
  size_peratom_cols = 0;
}

ComputePlanarAngle::~ComputePlanarAngle()
{
  memory->destroy(angle);
}

void ComputePlanarAngle::init()
{
#ifdef SUPERQUADRIC_ACTIVE_FLAG
  if (!atom->superquadric_flag)
    error->all(FLERR, "compute planar/angle requires atom style superquadric");
#endif
}

void ComputePlanarAngle::compute_peratom()
{
  invoked_peratom = update->ntimestep;
  if (atom->nmax > nmax) {
    memory->destroy(angle);
    nmax = atom->nmax;
    memory->create(angle, nmax, "planar/angle:angle");
    vector_atom = angle;
  }
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
#ifdef SUPERQUADRIC_ACTIVE_FLAG
  double **q = atom->quaternion;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) { angle[i] = 0.0; continue; }
    // q and -q are the same rotation: 2 atan2 gives (-2 pi, 2 pi]; wrap to (-pi, pi]
    double th = 2.0 * atan2(q[i][3], q[i][0]);
    if (th > M_PI) th -= 2.0 * M_PI;
    else if (th <= -M_PI) th += 2.0 * M_PI;
    angle[i] = th;
  }
#else
  for (int i = 0; i < nlocal; i++) angle[i] = 0.0;
  (void) mask;
#endif
}

double ComputePlanarAngle::memory_usage()
{
  return (double) nmax * sizeof(double);
}
