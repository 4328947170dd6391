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
   iceshear: fix multisphere/planar — fix multisphere for clumps that move
   in the x-y plane (template flags fflag on on off, tflag off off on).

   fix ID group multisphere/planar keyword value ...
     the keywords of fix multisphere (allow_group_and_set yes|no)

   The same bodies, restart data, computes and dumps as fix multisphere
   (the fix is a FixMultisphere and its style reads as "multisphere", as
   LIGGGHTS' own "concave" does, so restarts go both ways). Only the body
   integration, the force/torque sums and the sphere x/v update are
   replaced: x, y, the rotation about z and their rates, the scalar moment
   of inertia about z; the quaternion stays a pure z rotation. Every
   operation of the stock integrator whose operand is an exact zero for a
   planar body is left out and the others are done in the same order, so
   the trajectory is bitwise the stock one (docs/commands/
   fix_multisphere_planar.md). Serial, non-periodic boxes only.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS

FixStyle(multisphere/planar,FixMultispherePlanar)

#else

#ifndef LMP_FIX_MULTISPHERE_PLANAR_H
#define LMP_FIX_MULTISPHERE_PLANAR_H

#include <vector>
#include "fix_multisphere.h"
#include "vector_container.h"
#include "scalar_container.h"

namespace LAMMPS_NS {

class FixMultispherePlanar : public FixMultisphere
{
 public:
  FixMultispherePlanar(class LAMMPS *, int, char **);

  virtual void init();
  virtual void setup(int);
  virtual void setup_pre_neighbor();
  virtual void pre_neighbor();
  virtual void initial_integrate(int);
  virtual void final_integrate();
  virtual void calc_force(bool setupflag);

 private:
  void check_planar();
  void find_body_arrays();
  void build_body_atoms();
  inline void ensure_body_atoms()
  { if (atom->nlocal != lists_nlocal_ || data().n_body() != lists_nbody_) build_body_atoms(); }
  template <bool POSITIONS> void set_planar();   // set_xv (true) / set_v (false)

  bool has_stream_;      // a fix insert/stream exists (bodies wait for their start step); set in init()
  int nbody_checked_;    // bodies checked for planarity (re-checked when this changes)
  int tag_max_checked_;

  // the body containers of Multisphere, looked up by name once (init) instead of every step; the
  // containers live as long as the Multisphere, their arrays (begin()) move when they grow
  VectorContainer<double,3> *c_xcm_, *c_vcm_, *c_fcm_, *c_torque_, *c_ex_, *c_ey_, *c_ez_,
                            *c_angmom_, *c_omega_, *c_inertia_, *c_v_integrate_, *c_dragforce_, *c_hdtorque_;
  VectorContainer<double,4> *c_quat_;
  ScalarContainer<double> *c_masstotal_;
  ScalarContainer<int> *c_start_step_;

  // the local atoms of each local body, in increasing atom index (so the force sums add in the
  // order of the stock loop over atoms): atoms body_atoms_[body_first_[ib] .. body_first_[ib+1]-1].
  // Built in pre_neighbor (after exchange, sort and the body map; atoms do not move between two
  // pre_neighbor calls) and whenever nlocal or the body count differ from the build's.
  std::vector<int> body_first_;
  std::vector<int> body_atoms_;
  int lists_nlocal_;
  int lists_nbody_;
};

}

#endif
#endif
