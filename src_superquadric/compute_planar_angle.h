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


/* ----------------------------------------------------------------------
   iceshear: compute planar/angle — the rotation angle about z of each body
   (atom style superquadric), from its orientation quaternion.

   compute ID group planar/angle

   Per-atom vector: theta = 2 atan2(q_z, q_w) wrapped to (-pi, pi] [rad]
   (0 for atoms outside the group). For bodies kept planar by fix
   planar/constraint (quaternion (w, 0, 0, z)) this is the exact angle;
   equal-style variables read it as c_ID[atom-ID] (needs atom_modify map).
   See docs/commands/compute_planar_angle.md.
------------------------------------------------------------------------- */

#ifdef COMPUTE_CLASS

ComputeStyle(planar/angle,ComputePlanarAngle)

#else

#ifndef LMP_COMPUTE_PLANAR_ANGLE_H
#define LMP_COMPUTE_PLANAR_ANGLE_H

#include "compute.h"

namespace LAMMPS_NS {

class ComputePlanarAngle : public Compute {
 public:
  ComputePlanarAngle(class LAMMPS *, int &iarg, int, char **);
  ~ComputePlanarAngle();
  void init();
  void compute_peratom();
  double memory_usage();

 private:
  int nmax;
  double *angle;
};

}

#endif
#endif
