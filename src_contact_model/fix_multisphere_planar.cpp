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

   Per step the sphere loops (force sums, sphere x/v) run over each body's
   own atoms (lists built at re-neighbouring), with the body's values
   loaded once per body, and the body arrays are found once per run, not
   by name every step. The atoms of a body are visited in increasing atom
   index, as the stock loop over all atoms visits them, so every sum adds
   the same terms in the same order.
------------------------------------------------------------------------- */

#include <cmath>
#ifdef __SSE2__
#include <emmintrin.h>
#endif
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

inline bool **flag3(Multisphere &ms, const char *name, Error *error)
{ return body_prop<VectorContainer<bool,3> >(ms,name,error)->begin(); }

#ifdef __SSE2__
// lanes: body a (low) and body b (high)
inline __m128d ld2(const double *a, const double *b) { return _mm_setr_pd(*a, *b); }
inline void st2(__m128d v, double *a, double *b) { _mm_storel_pd(a, v); _mm_storeh_pd(b, v); }

// MathExtra::qnormalize of both lanes: norm = 1 / sqrt(((q0 q0 + q1 q1) + q2 q2) + q3 q3), q *= norm
inline void qnormalize2(__m128d q[4])
{
  const __m128d s = _mm_add_pd(_mm_add_pd(_mm_add_pd(_mm_mul_pd(q[0],q[0]),_mm_mul_pd(q[1],q[1])),
                                          _mm_mul_pd(q[2],q[2])),_mm_mul_pd(q[3],q[3]));
  const __m128d norm = _mm_div_pd(_mm_set1_pd(1.0),_mm_sqrt_pd(s));
  for (int k = 0; k < 4; k++) q[k] = _mm_mul_pd(q[k],norm);
}

// the scalar body loop of FixMultispherePlanar::initial_integrate for two bodies (lanes), in three
// phases: load, compute (registers only), store. With no memory operation between the loads and the
// stores the compiler can interleave the arithmetic of two such pairs (their sqrt/div chains overlap).
struct PlanarPair
{
  __m128d masstotal, vcx, vcy, fx, fy, xcx, xcy, am, tq, Iz, ezz, q[4];   // in
  __m128d ovcx, ovcy, oxcx, oxcy, omz, owz, oq[4], oex[3], oey[3], oez[3]; // out

  inline void load(int ja, int jb, double **xcm, double **vcm, double **fcm, double **torquecm, double **ez,
                   double **angmom, double **quat, double **inertia, const double *mass)
  {
    masstotal = ld2(&mass[ja],&mass[jb]);
    vcx = ld2(&vcm[ja][0],&vcm[jb][0]); vcy = ld2(&vcm[ja][1],&vcm[jb][1]);
    fx = ld2(&fcm[ja][0],&fcm[jb][0]);  fy = ld2(&fcm[ja][1],&fcm[jb][1]);
    xcx = ld2(&xcm[ja][0],&xcm[jb][0]); xcy = ld2(&xcm[ja][1],&xcm[jb][1]);
    am = ld2(&angmom[ja][2],&angmom[jb][2]);
    tq = ld2(&torquecm[ja][2],&torquecm[jb][2]);
    Iz = ld2(&inertia[ja][2],&inertia[jb][2]);
    ezz = ld2(&ez[ja][2],&ez[jb][2]);
    for (int k = 0; k < 4; k++) q[k] = ld2(&quat[ja][k],&quat[jb][k]);
  }

  inline void compute(__m128d vdtf, __m128d vdtv, __m128d vdtq, __m128d vhdtq)
  {
    const __m128d zero = _mm_setzero_pd();
    const __m128d sign = _mm_set1_pd(-0.0);
    const __m128d two = _mm_set1_pd(2.0);

    // vcm 1/2 step, xcm full step
    const __m128d dtfm = _mm_div_pd(vdtf,masstotal);
    ovcx = _mm_add_pd(vcx,_mm_mul_pd(dtfm,fx));
    ovcy = _mm_add_pd(vcy,_mm_mul_pd(dtfm,fy));
    oxcx = _mm_add_pd(xcx,_mm_mul_pd(vdtv,ovcx));
    oxcy = _mm_add_pd(xcy,_mm_mul_pd(vdtv,ovcy));

    // angmom z 1/2 step, omega z = (mz ez_z / I_z) ez_z, 0 where I_z = 0
    const __m128d mz = _mm_add_pd(am,_mm_mul_pd(vdtf,tq));
    omz = mz;
    const __m128d Iz0 = _mm_cmpeq_pd(Iz,zero);
    __m128d wz = _mm_andnot_pd(Iz0,_mm_mul_pd(_mm_div_pd(_mm_mul_pd(mz,ezz),Iz),ezz));

    // Richardson iteration of dq/dt = 1/2 w q for w = (0,0,wz)
    __m128d wq[4] = { _mm_xor_pd(_mm_mul_pd(wz,q[3]),sign), _mm_xor_pd(_mm_mul_pd(wz,q[2]),sign),
                      _mm_mul_pd(wz,q[1]), _mm_mul_pd(q[0],wz) };
    __m128d qfull[4], qhalf[4];
    for (int k = 0; k < 4; k++) qfull[k] = _mm_add_pd(q[k],_mm_mul_pd(vdtq,wq[k]));
    qnormalize2(qfull);
    for (int k = 0; k < 4; k++) qhalf[k] = _mm_add_pd(q[k],_mm_mul_pd(vhdtq,wq[k]));
    qnormalize2(qhalf);

    // omega at 1/2 step from m and qhalf: wz = R22 (R22 mz / I_z)
    const __m128d r22 = _mm_add_pd(_mm_sub_pd(_mm_sub_pd(_mm_mul_pd(qhalf[0],qhalf[0]),_mm_mul_pd(qhalf[1],qhalf[1])),
                                              _mm_mul_pd(qhalf[2],qhalf[2])),_mm_mul_pd(qhalf[3],qhalf[3]));
    wz = _mm_andnot_pd(Iz0,_mm_mul_pd(r22,_mm_div_pd(_mm_mul_pd(r22,mz),Iz)));
    owz = wz;
    wq[0] = _mm_xor_pd(_mm_mul_pd(wz,qhalf[3]),sign);
    wq[1] = _mm_xor_pd(_mm_mul_pd(wz,qhalf[2]),sign);
    wq[2] = _mm_mul_pd(wz,qhalf[1]);
    wq[3] = _mm_mul_pd(qhalf[0],wz);
    for (int k = 0; k < 4; k++) qhalf[k] = _mm_add_pd(qhalf[k],_mm_mul_pd(vhdtq,wq[k]));
    qnormalize2(qhalf);
    for (int k = 0; k < 4; k++) oq[k] = _mm_sub_pd(_mm_mul_pd(two,qhalf[k]),qfull[k]);
    qnormalize2(oq);

    // MathExtra::q_to_exyz, term by term
    const __m128d q00 = _mm_mul_pd(oq[0],oq[0]), q11 = _mm_mul_pd(oq[1],oq[1]);
    const __m128d q22 = _mm_mul_pd(oq[2],oq[2]), q33 = _mm_mul_pd(oq[3],oq[3]);
    const __m128d q12 = _mm_mul_pd(oq[1],oq[2]), q03 = _mm_mul_pd(oq[0],oq[3]);
    const __m128d q13 = _mm_mul_pd(oq[1],oq[3]), q02 = _mm_mul_pd(oq[0],oq[2]);
    const __m128d q23 = _mm_mul_pd(oq[2],oq[3]), q01 = _mm_mul_pd(oq[0],oq[1]);
    oex[0] = _mm_sub_pd(_mm_sub_pd(_mm_add_pd(q00,q11),q22),q33);
    oex[1] = _mm_mul_pd(two,_mm_add_pd(q12,q03));
    oex[2] = _mm_mul_pd(two,_mm_sub_pd(q13,q02));
    oey[0] = _mm_mul_pd(two,_mm_sub_pd(q12,q03));
    oey[1] = _mm_sub_pd(_mm_add_pd(_mm_sub_pd(q00,q11),q22),q33);
    oey[2] = _mm_mul_pd(two,_mm_add_pd(q23,q01));
    oez[0] = _mm_mul_pd(two,_mm_add_pd(q13,q02));
    oez[1] = _mm_mul_pd(two,_mm_sub_pd(q23,q01));
    oez[2] = _mm_add_pd(_mm_sub_pd(_mm_sub_pd(q00,q11),q22),q33);
  }

  inline void store(int ja, int jb, double **xcm, double **vcm, double **ex, double **ey, double **ez,
                    double **angmom, double **omega, double **quat) const
  {
    const __m128d zero = _mm_setzero_pd();
    st2(ovcx,&vcm[ja][0],&vcm[jb][0]); st2(ovcy,&vcm[ja][1],&vcm[jb][1]);
    st2(oxcx,&xcm[ja][0],&xcm[jb][0]); st2(oxcy,&xcm[ja][1],&xcm[jb][1]);
    st2(omz,&angmom[ja][2],&angmom[jb][2]);
    for (int k = 0; k < 4; k++) st2(oq[k],&quat[ja][k],&quat[jb][k]);
    st2(zero,&omega[ja][0],&omega[jb][0]);
    st2(zero,&omega[ja][1],&omega[jb][1]);
    st2(owz,&omega[ja][2],&omega[jb][2]);
    for (int k = 0; k < 3; k++)
    {
      st2(oex[k],&ex[ja][k],&ex[jb][k]);
      st2(oey[k],&ey[ja][k],&ey[jb][k]);
      st2(oez[k],&ez[ja][k],&ez[jb][k]);
    }
  }
};

// the scalar body loop of FixMultispherePlanar::final_integrate for bodies ia and ia+1
inline void planar_final_pair(int ia, double **vcm, double **fcm, double **torquecm, double **ez,
                              double **angmom, double **omega, double **inertia, const double *masstotal,
                              double dtf)
{
  const int ja = ia, jb = ia+1;
  const __m128d zero = _mm_setzero_pd();
  const __m128d vdtf = _mm_set1_pd(dtf);
  const __m128d dtfm = _mm_div_pd(vdtf,ld2(&masstotal[ja],&masstotal[jb]));
  st2(_mm_add_pd(ld2(&vcm[ja][0],&vcm[jb][0]),_mm_mul_pd(dtfm,ld2(&fcm[ja][0],&fcm[jb][0]))),&vcm[ja][0],&vcm[jb][0]);
  st2(_mm_add_pd(ld2(&vcm[ja][1],&vcm[jb][1]),_mm_mul_pd(dtfm,ld2(&fcm[ja][1],&fcm[jb][1]))),&vcm[ja][1],&vcm[jb][1]);
  const __m128d mz = _mm_add_pd(ld2(&angmom[ja][2],&angmom[jb][2]),
                                _mm_mul_pd(vdtf,ld2(&torquecm[ja][2],&torquecm[jb][2])));
  st2(mz,&angmom[ja][2],&angmom[jb][2]);
  const __m128d Iz = ld2(&inertia[ja][2],&inertia[jb][2]);
  const __m128d ezz = ld2(&ez[ja][2],&ez[jb][2]);
  st2(zero,&omega[ja][0],&omega[jb][0]);
  st2(zero,&omega[ja][1],&omega[jb][1]);
  st2(_mm_andnot_pd(_mm_cmpeq_pd(Iz,zero),_mm_mul_pd(_mm_div_pd(_mm_mul_pd(mz,ezz),Iz),ezz)),
      &omega[ja][2],&omega[jb][2]);
}
#endif

} // namespace

/* ---------------------------------------------------------------------- */

FixMultispherePlanar::FixMultispherePlanar(LAMMPS *lmp, int narg, char **arg) :
  FixMultisphere(lmp, narg, arg),
  has_stream_(false),
  nbody_checked_(-1),
  tag_max_checked_(-1),
  c_xcm_(0), c_vcm_(0), c_fcm_(0), c_torque_(0), c_ex_(0), c_ey_(0), c_ez_(0),
  c_angmom_(0), c_omega_(0), c_inertia_(0), c_v_integrate_(0), c_dragforce_(0), c_hdtorque_(0),
  c_quat_(0), c_masstotal_(0), c_start_step_(0),
  lists_nlocal_(-1),
  lists_nbody_(-1)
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

  find_body_arrays();
}

/* ----------------------------------------------------------------------
   the body containers by name (once; the containers themselves never move)
------------------------------------------------------------------------- */

void FixMultispherePlanar::find_body_arrays()
{
  Multisphere &ms = data();
  c_xcm_ = body_prop<VectorContainer<double,3> >(ms,"xcm",error);
  c_vcm_ = body_prop<VectorContainer<double,3> >(ms,"vcm",error);
  c_fcm_ = body_prop<VectorContainer<double,3> >(ms,"fcm",error);
  c_torque_ = body_prop<VectorContainer<double,3> >(ms,"torque",error);
  c_ex_ = body_prop<VectorContainer<double,3> >(ms,"ex_space",error);
  c_ey_ = body_prop<VectorContainer<double,3> >(ms,"ey_space",error);
  c_ez_ = body_prop<VectorContainer<double,3> >(ms,"ez_space",error);
  c_angmom_ = body_prop<VectorContainer<double,3> >(ms,"angmom",error);
  c_omega_ = body_prop<VectorContainer<double,3> >(ms,"omega",error);
  c_inertia_ = body_prop<VectorContainer<double,3> >(ms,"inertia",error);
  c_v_integrate_ = body_prop<VectorContainer<double,3> >(ms,"v_integrate",error);
  c_dragforce_ = body_prop<VectorContainer<double,3> >(ms,"dragforce_cm",error);
  c_hdtorque_ = body_prop<VectorContainer<double,3> >(ms,"hdtorque_cm",error);
  c_quat_ = body_prop<VectorContainer<double,4> >(ms,"quat",error);
  c_masstotal_ = body_prop<ScalarContainer<double> >(ms,"masstotal",error);
  c_start_step_ = body_prop<ScalarContainer<int> >(ms,"start_step",error);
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

  find_body_arrays();
  nbody_checked_ = -1; // check the bodies again at the next step
  lists_nlocal_ = -1;  // and rebuild the per-body atom lists
}

/* ---------------------------------------------------------------------- */

void FixMultispherePlanar::setup(int vflag)
{
  check_planar();
  build_body_atoms();
  FixMultisphere::setup(vflag);
}

/* ---------------------------------------------------------------------- */

void FixMultispherePlanar::setup_pre_neighbor()
{
  FixMultisphere::setup_pre_neighbor();   // calls pre_neighbor() (this class's)
}

void FixMultispherePlanar::pre_neighbor()
{
  FixMultisphere::pre_neighbor();         // bodies exchanged, map generated, lost atoms flagged
  build_body_atoms();
}

/* ----------------------------------------------------------------------
   body_atoms_: the local atoms of every local body in increasing atom index
   (a counting sort by body of the atoms 0..nlocal-1)
------------------------------------------------------------------------- */

void FixMultispherePlanar::build_body_atoms()
{
  const int nlocal = atom->nlocal;
  const int nbody = data().n_body();
  body_first_.assign(nbody+1,0);
  for (int i = 0; i < nlocal; i++)
  {
    if (body_[i] < 0) continue;
    const int ib = map(body_[i]);
    if (ib < 0) continue;
    body_first_[ib+1]++;
  }
  for (int ib = 0; ib < nbody; ib++)
    body_first_[ib+1] += body_first_[ib];
  body_atoms_.resize(body_first_[nbody] > 0 ? body_first_[nbody] : 1);
  std::vector<int> next(body_first_.begin(), body_first_.end()-1);
  for (int i = 0; i < nlocal; i++)
  {
    if (body_[i] < 0) continue;
    const int ib = map(body_[i]);
    if (ib < 0) continue;
    body_atoms_[next[ib]++] = i;
  }
  lists_nlocal_ = nlocal;
  lists_nbody_ = nbody;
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
  double **vcm = c_vcm_->begin();
  double **angmom = c_angmom_->begin();
  double **omega = c_omega_->begin();
  double **quat = c_quat_->begin();
  double **ex = c_ex_->begin();
  double **ey = c_ey_->begin();
  double **ez = c_ez_->begin();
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
   with w = (0,0,wz), m = (0,0,mz)), principal axes from it (q_to_exyz,
   the same expressions written out here)
------------------------------------------------------------------------- */

void FixMultispherePlanar::initial_integrate(int vflag)
{
  check_planar();

  double **xcm = c_xcm_->begin();
  double **vcm = c_vcm_->begin();
  double **fcm = c_fcm_->begin();
  double **torquecm = c_torque_->begin();
  double **ex = c_ex_->begin();
  double **ey = c_ey_->begin();
  double **ez = c_ez_->begin();
  double **angmom = c_angmom_->begin();
  double **omega = c_omega_->begin();
  double **quat = c_quat_->begin();
  double **inertia = c_inertia_->begin();
  double *masstotal = c_masstotal_->begin();
  int *start_step = c_start_step_->begin();
  double **v_integrate = c_v_integrate_->begin();
  const int nbody = data().n_body();
  const int timestep = update->ntimestep;
  const bool has_stream = has_stream_;
  const double hdtq = 0.5*dtq;

  int ib0 = 0;
#ifdef __SSE2__
  // two bodies at a time in the two lanes of SSE2 registers: each lane does exactly the scalar
  // loop's operations below (IEEE add, mul, div and sqrt, correctly rounded per lane), so the
  // results are the same bits; the sqrt/div chains of two bodies overlap instead of queueing
  if (!has_stream)
  {
    const __m128d vdtf = _mm_set1_pd(dtf), vdtv = _mm_set1_pd(dtv);
    const __m128d vdtq = _mm_set1_pd(dtq), vhdtq = _mm_set1_pd(hdtq);
    PlanarPair A, B;
    for (; ib0+3 < nbody; ib0 += 4)   // two pairs: load both, compute both, store both
    {
      A.load(ib0,ib0+1,xcm,vcm,fcm,torquecm,ez,angmom,quat,inertia,masstotal);
      B.load(ib0+2,ib0+3,xcm,vcm,fcm,torquecm,ez,angmom,quat,inertia,masstotal);
      A.compute(vdtf,vdtv,vdtq,vhdtq);
      B.compute(vdtf,vdtv,vdtq,vhdtq);
      A.store(ib0,ib0+1,xcm,vcm,ex,ey,ez,angmom,omega,quat);
      B.store(ib0+2,ib0+3,xcm,vcm,ex,ey,ez,angmom,omega,quat);
    }
    for (; ib0+1 < nbody; ib0 += 2)
    {
      A.load(ib0,ib0+1,xcm,vcm,fcm,torquecm,ez,angmom,quat,inertia,masstotal);
      A.compute(vdtf,vdtv,vdtq,vhdtq);
      A.store(ib0,ib0+1,xcm,vcm,ex,ey,ez,angmom,omega,quat);
    }
  }
#endif

  for (int ib = ib0; ib < nbody; ib++)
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
    double *vc = vcm[ib];
    double *xc = xcm[ib];
    const double dtfm = dtf / masstotal[ib];
    const double vx = vc[0] + dtfm * fcm[ib][0];
    const double vy = vc[1] + dtfm * fcm[ib][1];
    vc[0] = vx;
    vc[1] = vy;
    xc[0] += dtv * vx;
    xc[1] += dtv * vy;

    // angmom z 1/2 step, omega z = (mz ez_z / I_z) ez_z (angmom_to_omega)
    const double mz = angmom[ib][2] + dtf * torquecm[ib][2];
    angmom[ib][2] = mz;
    const double Iz = inertia[ib][2];
    const double ezz = ez[ib][2];
    double wz = (Iz == 0.) ? 0. : (mz*ezz / Iz) * ezz;

    // Richardson iteration of dq/dt = 1/2 w q for w = (0,0,wz)
    double *qb = quat[ib];
    double q[4] = { qb[0], qb[1], qb[2], qb[3] };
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
    qb[0] = q[0]; qb[1] = q[1]; qb[2] = q[2]; qb[3] = q[3];

    omega[ib][0] = 0.;
    omega[ib][1] = 0.;
    omega[ib][2] = wz;

    // MathExtra::q_to_exyz, term by term
    double *exb = ex[ib], *eyb = ey[ib], *ezb = ez[ib];
    exb[0] = q[0]*q[0] + q[1]*q[1] - q[2]*q[2] - q[3]*q[3];
    exb[1] = 2.0 * (q[1]*q[2] + q[0]*q[3]);
    exb[2] = 2.0 * (q[1]*q[3] - q[0]*q[2]);
    eyb[0] = 2.0 * (q[1]*q[2] - q[0]*q[3]);
    eyb[1] = q[0]*q[0] - q[1]*q[1] + q[2]*q[2] - q[3]*q[3];
    eyb[2] = 2.0 * (q[2]*q[3] + q[0]*q[1]);
    ezb[0] = 2.0 * (q[1]*q[3] + q[0]*q[2]);
    ezb[1] = 2.0 * (q[2]*q[3] - q[0]*q[1]);
    ezb[2] = q[0]*q[0] - q[1]*q[1] - q[2]*q[2] + q[3]*q[3];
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

  double **vcm = c_vcm_->begin();
  double **fcm = c_fcm_->begin();
  double **torquecm = c_torque_->begin();
  double **ez = c_ez_->begin();
  double **angmom = c_angmom_->begin();
  double **omega = c_omega_->begin();
  double **inertia = c_inertia_->begin();
  double *masstotal = c_masstotal_->begin();
  int *start_step = c_start_step_->begin();
  const int nbody = data().n_body();
  const int timestep = update->ntimestep;
  const bool has_stream = has_stream_;

  int ib0 = 0;
#ifdef __SSE2__
  if (!has_stream)   // two bodies at a time, the scalar loop's operations per lane (as initial_integrate)
    for (; ib0+1 < nbody; ib0 += 2)
      planar_final_pair(ib0,vcm,fcm,torquecm,ez,angmom,omega,inertia,masstotal,dtf);
#endif

  for (int ib = ib0; ib < nbody; ib++)
  {
    if (has_stream && timestep < start_step[ib]) continue;

    const double dtfm = dtf / masstotal[ib];
    vcm[ib][0] += dtfm * fcm[ib][0];
    vcm[ib][1] += dtfm * fcm[ib][1];
    const double mz = angmom[ib][2] + dtf * torquecm[ib][2];
    angmom[ib][2] = mz;

    const double Iz = inertia[ib][2];
    const double ezz = ez[ib][2];
    omega[ib][0] = 0.;
    omega[ib][1] = 0.;
    omega[ib][2] = (Iz == 0.) ? 0. : (mz*ezz / Iz) * ezz;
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
   torques are discarded by tflag), then gravity and drag force on bodies.
   Per body over its own atoms, in increasing atom index (the stock order).
------------------------------------------------------------------------- */

void FixMultispherePlanar::calc_force(bool setupflag)
{
  ensure_body_atoms();

  double **xcm = c_xcm_->begin();
  double **fcm = c_fcm_->begin();
  double **torquecm = c_torque_->begin();
  double *masstotal = c_masstotal_->begin();
  const int nbody = data().n_body();

  if (atom->nlocal > 0)
  {
    // atom arrays are contiguous rows of 3 (memory->create)
    const double * const x = atom->x[0];
    const double * const f = atom->f[0];
    const double * const torque = atom->torque[0];
    const int * const first = &body_first_[0];
    const int * const atoms = &body_atoms_[0];

    for (int ib = 0; ib < nbody; ib++)
    {
      double *fc = fcm[ib];
      double fz = fc[2];
      double tz = torquecm[ib][2];
#ifdef __SSE2__
      // (fx, fy) and (dx, dy) of a sphere in the two lanes of one register: the same IEEE
      // operations per lane in the scalar loop's order (below), so the same bits
      __m128d fxy = _mm_loadu_pd(fc);
      const __m128d xc = _mm_loadu_pd(xcm[ib]);
      for (int k = first[ib]; k < first[ib+1]; k++)
      {
        const int i3 = 3*atoms[k];
        const __m128d f01 = _mm_loadu_pd(&f[i3]);
        fxy = _mm_add_pd(fxy,f01);
        fz += f[i3+2];
        const __m128d p = _mm_mul_pd(_mm_sub_pd(_mm_loadu_pd(&x[i3]),xc),_mm_shuffle_pd(f01,f01,1)); // dx f1, dy f0
        tz += _mm_cvtsd_f64(_mm_sub_sd(p,_mm_unpackhi_pd(p,p))) + torque[i3+2];
      }
      _mm_storeu_pd(fc,fxy);
#else
      double fx = fc[0], fy = fc[1];
      const double xc0 = xcm[ib][0], xc1 = xcm[ib][1];
      for (int k = first[ib]; k < first[ib+1]; k++)
      {
        const int i3 = 3*atoms[k];
        const double f0 = f[i3], f1 = f[i3+1];
        fx += f0;
        fy += f1;
        fz += f[i3+2];
        const double dx = x[i3] - xc0;
        const double dy = x[i3+1] - xc1;
        tz += dx*f1 - dy*f0 + torque[i3+2];
      }
      fc[0] = fx; fc[1] = fy;
#endif
      fc[2] = fz;
      torquecm[ib][2] = tz;
    }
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
    double **dragforce_cm = c_dragforce_->begin();
    double **hdtorque_cm = c_hdtorque_->begin();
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
   and the body quaternion. One loop for both, in stock's order of operations (bitwise stock);
   per body over its own atoms, the body's values loaded once.
------------------------------------------------------------------------- */

template <bool POSITIONS>
void FixMultispherePlanar::set_planar()
{
  ensure_body_atoms();
  if (atom->nlocal == 0) return;

  double * const x = atom->x[0];
  double * const v = atom->v[0];
  double * const omega_one = atom->omega[0];
  double **quat_one = atom->quaternion;
  const double * const d = displace_[0];

  double **vcm = c_vcm_->begin();
  double **ex = c_ex_->begin();
  double **ey = c_ey_->begin();
  double **omega = c_omega_->begin();
  double **xcm = POSITIONS ? c_xcm_->begin() : NULL;
  double **ez = POSITIONS ? c_ez_->begin() : NULL;
  double **quat = POSITIONS ? c_quat_->begin() : NULL;
  const int nbody = data().n_body();
  const int * const first = &body_first_[0];
  const int * const atoms = &body_atoms_[0];

  for (int ib = 0; ib < nbody; ib++)
  {
    const double ex0 = ex[ib][0], ex1 = ex[ib][1];
    const double ey0 = ey[ib][0], ey1 = ey[ib][1];
    const double wz = omega[ib][2];
    const double vc0 = vcm[ib][0], vc1 = vcm[ib][1], vc2 = vcm[ib][2];
    double xc0 = 0., xc1 = 0., xc2 = 0., ez2 = 0.;
    if (POSITIONS)
    {
      xc0 = xcm[ib][0]; xc1 = xcm[ib][1]; xc2 = xcm[ib][2];
      ez2 = ez[ib][2];
    }
#ifdef __SSE2__
    // (x, y) of a sphere in the two lanes of one register: r = ex d0 + ey d1 as (ex0, ex1) d0 +
    // (ey0, ey1) d1, v = (-(wz r1), wz r0) + vcm; per lane the scalar loop's operations (below) in
    // its order, so the same bits with a third of the arithmetic instructions
    const __m128d vex = _mm_setr_pd(ex0,ex1), vey = _mm_setr_pd(ey0,ey1);
    const __m128d vvc = _mm_setr_pd(vc0,vc1), vxc = _mm_setr_pd(xc0,xc1);
    const __m128d vwz = _mm_set1_pd(wz), neg_lo = _mm_setr_pd(-0.0,0.0), zero = _mm_setzero_pd();
    for (int k = first[ib]; k < first[ib+1]; k++)
    {
      const int i = atoms[k];
      const int i3 = 3*i;
      const __m128d r = _mm_add_pd(_mm_mul_pd(vex,_mm_load1_pd(&d[i3])),_mm_mul_pd(vey,_mm_load1_pd(&d[i3+1])));
      _mm_storeu_pd(&v[i3],_mm_add_pd(_mm_xor_pd(_mm_mul_pd(vwz,_mm_shuffle_pd(r,r,1)),neg_lo),vvc));
      v[i3+2] = vc2;
      if (POSITIONS)
      {
        _mm_storeu_pd(&x[i3],_mm_add_pd(r,vxc));
        const double r2 = ez2*d[i3+2];
        x[i3+2] = r2 + xc2;
      }
      _mm_storeu_pd(&omega_one[i3],zero);
      omega_one[i3+2] = wz;
      if (POSITIONS && quat_one) vectorCopy4D(quat[ib],quat_one[i]);
    }
#else
    for (int k = first[ib]; k < first[ib+1]; k++)
    {
      const int i = atoms[k];
      const int i3 = 3*i;
      const double d0 = d[i3], d1 = d[i3+1];
      const double r0 = ex0*d0 + ey0*d1;
      const double r1 = ex1*d0 + ey1*d1;

      v[i3] = -(wz*r1) + vc0;
      v[i3+1] = wz*r0 + vc1;
      v[i3+2] = vc2;

      if (POSITIONS)
      {
        x[i3] = r0 + xc0;
        x[i3+1] = r1 + xc1;
        const double r2 = ez2*d[i3+2];
        x[i3+2] = r2 + xc2;
      }

      omega_one[i3] = 0.;
      omega_one[i3+1] = 0.;
      omega_one[i3+2] = wz;

      if (POSITIONS && quat_one) vectorCopy4D(quat[ib],quat_one[i]);
    }
#endif
  }
}
