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
   fix multisphere/planar: see fix_multisphere_planar.h and
   docs/commands/fix_multisphere_planar.md.

   What a planar body is here (checked for every body, error otherwise):
     fflag = (1,1,0), tflag = (0,0,1)             template flags
     ex_space[2] = ey_space[2] = 0, ez_space = (0,0,+-1)   principal axes
     angmom[0] = angmom[1] = 0, omega[0] = omega[1] = 0, vcm[2] = 0
     quat = (q0,0,0,q3) or (0,q1,q2,0)            a rotation about z
   These hold exactly for all time under stock fix multisphere too: the
   flags never change x/y angular momentum or z velocity, and a rotation
   about z keeps the quaternion's zero pairs at zero. So every product of
   the stock integrator (FixMultisphere::initial_integrate/final_integrate,
   MathExtra::angmom_to_omega/richardson/mq_to_omega, set_xv/set_v) with one
   of those zeros is an exact zero, and adding it changes no bit: they are
   left out here, the remaining operations keep the stock order.
------------------------------------------------------------------------- */

#include <cmath>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "fix_multisphere_planar.h"
#include "multisphere.h"
#include "custom_value_tracker.h"
#include "vector_container.h"
#include "scalar_container.h"
#include "math_extra.h"
#include "atom.h"
#include "domain.h"
#include "comm.h"
#include "update.h"
#include "modify.h"
#include "error.h"
#include "fix_gravity.h"
#include "vector_liggghts.h"

using namespace LAMMPS_NS;

namespace {

// the body arrays of Multisphere by name (its members are private to
// FixMultisphere, and friendship is not inherited)
template<typename C> C *body_prop(Multisphere &ms, const char *name, Error *error)
{
  C *c = ms.prop().getElementProperty<C>(name);
  if (!c)
  {
    char msg[256];
    snprintf(msg,sizeof(msg),"Fix multisphere/planar: no body property '%s' (not LIGGGHTS 3.8.0?)",name);
    error->all(FLERR,msg);
  }
  return c;
}

inline double **vec3(Multisphere &ms, const char *name, Error *error)
{ return body_prop<VectorContainer<double,3> >(ms,name,error)->begin(); }

inline double **vec4(Multisphere &ms, const char *name, Error *error)
{ return body_prop<VectorContainer<double,4> >(ms,name,error)->begin(); }

inline bool **flag3(Multisphere &ms, const char *name, Error *error)
{ return body_prop<VectorContainer<bool,3> >(ms,name,error)->begin(); }

template<typename T> T *scalar(Multisphere &ms, const char *name, Error *error)
{ return body_prop<ScalarContainer<T> >(ms,name,error)->begin(); }

} // namespace

/* ---------------------------------------------------------------------- */

FixMultispherePlanar::FixMultispherePlanar(LAMMPS *lmp, int narg, char **arg) :
  FixMultisphere(lmp, narg, arg),
  has_stream_(false),
  nbody_checked_(-1),
  tag_max_checked_(-1)
{
  // FixMultisphere checks unknown keywords only for its own style names
  for (int iarg = 3; iarg < narg; iarg += 2)
  {
    if (strcmp(arg[iarg],"allow_group_and_set") == 0)
      continue; // value checked by FixMultisphere
    char msg[256];
    snprintf(msg,sizeof(msg),"Fix multisphere/planar: unknown keyword '%s' "
             "(allowed: allow_group_and_set yes|no)",arg[iarg]);
    error->all(FLERR,msg);
  }

  // read as fix multisphere: restart data of either fix goes to the other,
  // and every find_fix_style("multisphere") finds this one (as LIGGGHTS'
  // own fix concave does)
  delete [] style;
  style = new char[strlen("multisphere")+1];
  strcpy(style,"multisphere");
}

/* ---------------------------------------------------------------------- */

void FixMultispherePlanar::init()
{
  FixMultisphere::init();
  // fixes are added or removed only between runs: look it up once per run, not every step
  has_stream_ = modify->n_fixes_style("insert/stream") > 0;

  if (comm->nprocs != 1)
    error->all(FLERR,"Fix multisphere/planar runs serial only (1 MPI rank; use fix multisphere in parallel)");
  if (domain->xperiodic || domain->yperiodic || domain->zperiodic)
    error->all(FLERR,"Fix multisphere/planar needs a non-periodic box (boundary f f f; use fix multisphere otherwise)");
  if (fix_heat_)
    error->all(FLERR,"Fix multisphere/planar does not do heat transfer (use fix multisphere)");
  if (CAdd_ != 0.)
    error->all(FLERR,"Fix multisphere/planar has no added mass (CAddRhoFluid; use fix multisphere)");

  nbody_checked_ = -1; // check the bodies again at the next step
}

/* ---------------------------------------------------------------------- */

void FixMultispherePlanar::setup(int vflag)
{
  check_planar();
  FixMultisphere::setup(vflag);
}

/* ----------------------------------------------------------------------
   every body must be planar (see the top of this file); checked whenever
   the body count or the largest body tag changed (insertion, deletion)
------------------------------------------------------------------------- */

void FixMultispherePlanar::check_planar()
{
  const int nbody = data().n_body();
  const int tagmax = data().tag_max_body();
  if (nbody == nbody_checked_ && tagmax == tag_max_checked_)
    return;

  Multisphere &ms = data();
  double **vcm = vec3(ms,"vcm",error);
  double **angmom = vec3(ms,"angmom",error);
  double **omega = vec3(ms,"omega",error);
  double **quat = vec4(ms,"quat",error);
  double **ex = vec3(ms,"ex_space",error);
  double **ey = vec3(ms,"ey_space",error);
  double **ez = vec3(ms,"ez_space",error);
  bool **fflag = flag3(ms,"fflag",error);
  bool **tflag = flag3(ms,"tflag",error);

  for (int ib = 0; ib < nbody; ib++)
  {
    const char *what = 0;
    if (!fflag[ib][0] || !fflag[ib][1] || fflag[ib][2] || tflag[ib][0] || tflag[ib][1] || !tflag[ib][2])
      what = "template flags are not 'fflag on on off tflag off off on'";
    else if (ex[ib][2] != 0. || ey[ib][2] != 0. || ez[ib][0] != 0. || ez[ib][1] != 0.)
      what = "a principal axis of inertia is not z (inertia_tensor with xz or yz terms?)";
    else if (angmom[ib][0] != 0. || angmom[ib][1] != 0. || omega[ib][0] != 0. || omega[ib][1] != 0.)
      what = "it rotates about x or y";
    else if (vcm[ib][2] != 0.)
      what = "it moves along z";
    else if (!((quat[ib][1] == 0. && quat[ib][2] == 0.) || (quat[ib][0] == 0. && quat[ib][3] == 0.)))
      what = "its orientation is not a rotation about z";
    if (what)
    {
      char msg[512];
      snprintf(msg,sizeof(msg),"Fix multisphere/planar: body %d is not planar: %s "
               "(allowed: bodies in the x-y plane, 'fflag on on off tflag off off on', "
               "inertia_tensor without xz/yz terms; use fix multisphere for 3D bodies)",
               data().tag(ib),what);
      error->one(FLERR,msg);
    }
  }
  nbody_checked_ = nbody;
  tag_max_checked_ = tagmax;
}

/* ----------------------------------------------------------------------
   FixMultisphere::initial_integrate for planar bodies: velocity Verlet for
   vcm x,y and xcm, angmom z; omega z from angmom z (angmom_to_omega), the
   quaternion a full step by Richardson iteration (MathExtra::richardson
   with w = (0,0,wz), m = (0,0,mz)), principal axes from it (q_to_exyz)
------------------------------------------------------------------------- */

void FixMultispherePlanar::initial_integrate(int vflag)
{
  check_planar();

  Multisphere &ms = data();
  double **xcm = vec3(ms,"xcm",error);
  double **vcm = vec3(ms,"vcm",error);
  double **fcm = vec3(ms,"fcm",error);
  double **torquecm = vec3(ms,"torque",error);
  double **ex = vec3(ms,"ex_space",error);
  double **ey = vec3(ms,"ey_space",error);
  double **ez = vec3(ms,"ez_space",error);
  double **angmom = vec3(ms,"angmom",error);
  double **omega = vec3(ms,"omega",error);
  double **quat = vec4(ms,"quat",error);
  double **inertia = vec3(ms,"inertia",error);
  double *masstotal = scalar<double>(ms,"masstotal",error);
  int *start_step = scalar<int>(ms,"start_step",error);
  double **v_integrate = vec3(ms,"v_integrate",error);
  const int nbody = ms.n_body();
  const int timestep = update->ntimestep;
  const bool has_stream = has_stream_;
  const double hdtq = 0.5*dtq;

  for (int ib = 0; ib < nbody; ib++)
  {
    if (has_stream && timestep < start_step[ib])
    {
      vectorCopy3D(v_integrate[ib],vcm[ib]);
      xcm[ib][0] += dtv * vcm[ib][0];
      xcm[ib][1] += dtv * vcm[ib][1];
      xcm[ib][2] += dtv * vcm[ib][2];
      continue;
    }

    // vcm 1/2 step, xcm full step (vcm[2] = 0: xcm[2] += 0)
    const double dtfm = dtf / masstotal[ib];
    vcm[ib][0] += dtfm * fcm[ib][0];
    vcm[ib][1] += dtfm * fcm[ib][1];
    xcm[ib][0] += dtv * vcm[ib][0];
    xcm[ib][1] += dtv * vcm[ib][1];

    // angmom z 1/2 step, omega z = (mz ez_z / I_z) ez_z (angmom_to_omega)
    angmom[ib][2] += dtf * torquecm[ib][2];
    const double mz = angmom[ib][2];
    const double Iz = inertia[ib][2];
    const double ezz = ez[ib][2];
    double wz = (Iz == 0.) ? 0. : (mz*ezz / Iz) * ezz;

    // Richardson iteration of dq/dt = 1/2 w q for w = (0,0,wz)
    double *q = quat[ib];
    double wq[4] = { -(wz*q[3]), -(wz*q[2]), wz*q[1], q[0]*wz };
    double qfull[4], qhalf[4];
    for (int k = 0; k < 4; k++) qfull[k] = q[k] + dtq * wq[k];
    MathExtra::qnormalize(qfull);
    for (int k = 0; k < 4; k++) qhalf[k] = q[k] + hdtq * wq[k];
    MathExtra::qnormalize(qhalf);

    // omega at 1/2 step from m and qhalf (mq_to_omega): wz = R22 (R22 mz / I_z)
    const double r22 = qhalf[0]*qhalf[0] - qhalf[1]*qhalf[1] - qhalf[2]*qhalf[2] + qhalf[3]*qhalf[3];
    wz = (Iz == 0.) ? 0. : r22 * ((r22*mz) / Iz);
    wq[0] = -(wz*qhalf[3]); wq[1] = -(wz*qhalf[2]); wq[2] = wz*qhalf[1]; wq[3] = qhalf[0]*wz;
    for (int k = 0; k < 4; k++) qhalf[k] += hdtq * wq[k];
    MathExtra::qnormalize(qhalf);
    for (int k = 0; k < 4; k++) q[k] = 2.0*qhalf[k] - qfull[k];
    MathExtra::qnormalize(q);

    omega[ib][0] = 0.;
    omega[ib][1] = 0.;
    omega[ib][2] = wz;
    MathExtra::q_to_exyz(q,ex[ib],ey[ib],ez[ib]);
  }

  if (vflag) v_setup(vflag);
  else evflag = 0;

  if (evflag) set_xv();   // stock path: it also tallies the rigid-body virial
  else set_planar<true>();

  rev_comm_flag_ = MS_COMM_REV_X_V_OMEGA;
  reverse_comm();
}

/* ----------------------------------------------------------------------
   FixMultisphere::final_integrate for planar bodies
------------------------------------------------------------------------- */

void FixMultispherePlanar::final_integrate()
{
  calc_force(false);

  Multisphere &ms = data();
  double **vcm = vec3(ms,"vcm",error);
  double **fcm = vec3(ms,"fcm",error);
  double **torquecm = vec3(ms,"torque",error);
  double **ez = vec3(ms,"ez_space",error);
  double **angmom = vec3(ms,"angmom",error);
  double **omega = vec3(ms,"omega",error);
  double **inertia = vec3(ms,"inertia",error);
  double *masstotal = scalar<double>(ms,"masstotal",error);
  int *start_step = scalar<int>(ms,"start_step",error);
  const int nbody = ms.n_body();
  const int timestep = update->ntimestep;
  const bool has_stream = has_stream_;

  for (int ib = 0; ib < nbody; ib++)
  {
    if (has_stream && timestep < start_step[ib]) continue;

    const double dtfm = dtf / masstotal[ib];
    vcm[ib][0] += dtfm * fcm[ib][0];
    vcm[ib][1] += dtfm * fcm[ib][1];
    angmom[ib][2] += dtf * torquecm[ib][2];

    const double Iz = inertia[ib][2];
    const double ezz = ez[ib][2];
    omega[ib][0] = 0.;
    omega[ib][1] = 0.;
    omega[ib][2] = (Iz == 0.) ? 0. : (angmom[ib][2]*ezz / Iz) * ezz;
  }

  if (evflag) set_v();
  else set_planar<false>();

  rev_comm_flag_ = MS_COMM_REV_V_OMEGA;
  reverse_comm();
  fw_comm_flag_ = MS_COMM_FW_V_OMEGA;
  forward_comm();
}

/* ----------------------------------------------------------------------
   FixMultisphere::calc_force for a serial non-periodic box: forces of the
   local spheres (no ghosts, unwrapped = x), torque about z only (x/y
   torques are discarded by tflag), then gravity and drag force on bodies
------------------------------------------------------------------------- */

void FixMultispherePlanar::calc_force(bool setupflag)
{
  double **x = atom->x;
  double **f = atom->f;
  double **torque = atom->torque;
  const int nlocal = atom->nlocal;

  Multisphere &ms = data();
  double **xcm = vec3(ms,"xcm",error);
  double **fcm = vec3(ms,"fcm",error);
  double **torquecm = vec3(ms,"torque",error);
  double *masstotal = scalar<double>(ms,"masstotal",error);
  const int nbody = ms.n_body();

  for (int i = 0; i < nlocal; i++)
  {
    if (body_[i] < 0) continue;
    const int ib = map(body_[i]);
    if (ib < 0) continue;

    const double *fi = f[i];
    fcm[ib][0] += fi[0];
    fcm[ib][1] += fi[1];
    fcm[ib][2] += fi[2];
    const double dx = x[i][0] - xcm[ib][0];
    const double dy = x[i][1] - xcm[ib][1];
    torquecm[ib][2] += dx*fi[1] - dy*fi[0] + torque[i][2];
  }

  if (fix_gravity_)
  {
    double grav[3];
    fix_gravity_->get_gravity(grav);
    for (int ib = 0; ib < nbody; ib++)
    {
      fcm[ib][0] += masstotal[ib]*grav[0];
      fcm[ib][1] += masstotal[ib]*grav[1];
      fcm[ib][2] += masstotal[ib]*grav[2];
    }
  }
  if (add_dragforce_)
  {
    double **dragforce_cm = vec3(ms,"dragforce_cm",error);
    double **hdtorque_cm = vec3(ms,"hdtorque_cm",error);
    for (int ib = 0; ib < nbody; ib++)
    {
      vectorAdd3D(fcm[ib],dragforce_cm[ib],fcm[ib]);
      vectorAdd3D(torquecm[ib],hdtorque_cm[ib],torquecm[ib]);
    }
  }
}

/* ----------------------------------------------------------------------
   FixMultisphere::set_xv (POSITIONS true) and set_v (false) for planar bodies without virial:
   r = ex d0 + ey d1 (+ ez d2), v = vcm + w x r with w = (0,0,wz); with POSITIONS also x = r + xcm
   and the body quaternion. One loop for both, in stock's order of operations (bitwise stock).
------------------------------------------------------------------------- */

template <bool POSITIONS>
void FixMultispherePlanar::set_planar()
{
  double **x = atom->x;
  double **v = atom->v;
  double **omega_one = atom->omega;
  double **quat_one = atom->quaternion;
  const int nlocal = atom->nlocal;

  Multisphere &ms = data();
  double **vcm = vec3(ms,"vcm",error);
  double **ex = vec3(ms,"ex_space",error);
  double **ey = vec3(ms,"ey_space",error);
  double **omega = vec3(ms,"omega",error);
  double **xcm = POSITIONS ? vec3(ms,"xcm",error) : NULL;
  double **ez = POSITIONS ? vec3(ms,"ez_space",error) : NULL;
  double **quat = POSITIONS ? vec4(ms,"quat",error) : NULL;

  for (int i = 0; i < nlocal; i++)
  {
    if (body_[i] < 0) continue;
    const int ib = map(body_[i]);
    if (ib < 0) continue;

    const double *d = displace_[i];
    const double r0 = ex[ib][0]*d[0] + ey[ib][0]*d[1];
    const double r1 = ex[ib][1]*d[0] + ey[ib][1]*d[1];
    const double wz = omega[ib][2];

    v[i][0] = -(wz*r1) + vcm[ib][0];
    v[i][1] = wz*r0 + vcm[ib][1];
    v[i][2] = vcm[ib][2];

    if (POSITIONS)
    {
      x[i][0] = r0 + xcm[ib][0];
      x[i][1] = r1 + xcm[ib][1];
      const double r2 = ez[ib][2]*d[2];
      x[i][2] = r2 + xcm[ib][2];
    }

    omega_one[i][0] = 0.;
    omega_one[i][1] = 0.;
    omega_one[i][2] = wz;

    if (POSITIONS && quat_one) vectorCopy4D(quat[ib],quat_one[i]);
  }
}
