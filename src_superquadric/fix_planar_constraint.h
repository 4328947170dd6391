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
   iceshear: fix planar/constraint — rigid bodies (atom style superquadric)
   move in the x-y plane and rotate about z only.

   fix ID group planar/constraint

   In post_force, after every other force fix, it zeroes fz, vz, the x/y
   components of torque, angular momentum and angular velocity, and projects
   the orientation quaternion onto a pure rotation about z. Each body keeps
   its own z. Replaces dimension 2 + fix enforce2d, which superquadrics
   refuse. See docs/commands/fix_planar_constraint.md.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS

FixStyle(planar/constraint,FixPlanarConstraint)

#else

#ifndef LMP_FIX_PLANAR_CONSTRAINT_H
#define LMP_FIX_PLANAR_CONSTRAINT_H

#include "fix.h"

namespace LAMMPS_NS {

class FixPlanarConstraint : public Fix {
 public:
  FixPlanarConstraint(class LAMMPS *, int, char **);
  int setmask();
  void init();
  void setup(int);
  void post_force(int);

 private:
  void constrain();
};

}

#endif
#endif
