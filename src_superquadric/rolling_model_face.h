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
   iceshear: rolling model "face" — the moment a flat face contact carries,
   for superquadric blocks in plane motion (superquadric build only).

   pair_style gran model evp tangential rate_dependent rolling_friction face surface superquadric
   fix wall/gran model evp tangential rate_dependent rolling_friction face surface superquadric ...

   A superquadric contact is one point; a real flat face pressed on a face is a
   strip of width w carrying a pressure distribution, which resists relative
   rotation about z without tilting: its normal springs and dashpots, per unit
   width kn/w and gamma_n/w, give about the strip's centre
     spring   M_s = kr phi,      kr = kn w^2 / 12   (phi: relative tilt of the faces)
     dashpot  M_d = cr omega_rel, cr = gamma_n w^2 / 12
   (kn, gamma_n of the normal model: evp). A compressive pressure keeps its
   centroid inside the face: |M_s + M_d| <= Fn w/2; at that limit the face lifts
   at one edge and the body pivots, as a real block does. The single contact
   point, at s from the strip's centre, already carries Fn s; this model adds the
   rest, M_s + M_d - Fn s, so the face's moment no longer depends on where on the
   flat face the single point happens to sit (it jumps across a flat face at the
   slightest tilt, the source of the chatter). w is the overlap of the two faces
   along the contact tangent (a wall: the block's face); no moment unless the
   contact normal is within 10 deg of a face normal of each body (the flat part
   of a blockiness-8 face) and the contact point lies in the overlap.
   Energies go to Iceshear::ContactTally: M_s^2/(2 kr) to elastic_n (the strip's
   normal springs), the moment's work less that change to viscous, and the stored
   energy a face contact still holds when it stops being one (corner, faces apart)
   to viscous too.
   See docs/commands/rolling_model_face.md.
------------------------------------------------------------------------- */

#ifdef ROLLING_MODEL
ROLLING_MODEL(ROLLING_FACE,face,20)
#else
#ifndef ROLLING_MODEL_FACE_H_
#define ROLLING_MODEL_FACE_H_
#include "contact_models.h"
#include "rolling_model_base.h"
#include "contact_tally.h"
#include "atom.h"
#include "update.h"
#include "error.h"
#include "math_extra.h"
#include <algorithm>
#include <cmath>

namespace LIGGGHTS {
namespace ContactModels
{
  using namespace LAMMPS_NS;

  template<>
  class RollingModel<ROLLING_FACE> : public RollingModelBase
  {
  public:
    RollingModel(class LAMMPS * lmp, IContactHistorySetup * hsetup, class ContactModelBase * c) :
      RollingModelBase(lmp, hsetup, c),
      tally(Iceshear::ContactTally::of(lmp)),
      kind(c->is_wall() ? Iceshear::ContactTally::PW : Iceshear::ContactTally::PP)
    {
      history_offset = hsetup->add_history_value("face_stored_energy", "0");   // previous step's
      hsetup->add_history_value("face_moment", "1");                          // for the work (the moment on j: changes sign when the pair is listed as (j,i))
    }

    void registerSettings(Settings &) {}
    inline void postSettings(IContactHistorySetup *, ContactModelBase *) {}
    void connectToProperties(PropertyRegistry &)
    {
      if (!atom->superquadric_flag)
        error->all(FLERR, "rolling_friction face requires atom style superquadric");
    }

    void surfacesIntersect(SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces)
    {
      if (sidata.contact_flags) *sidata.contact_flags |= CONTACT_ROLLING_MODEL;
      double * const hist = &sidata.contact_history[history_offset];
      const bool update_history = sidata.computeflag && sidata.shearupdate;

      double w, phi, s;
      const double Fn = fabs(sidata.Fn);
      if (!sidata.is_non_spherical || Fn <= 0.0 || !face_geometry(sidata, w, phi, s))
      {
        // no face contact (corner, faces apart along the tangent): the body pivots freely. The strip's
        // stored energy leaves with the face contact, which the model removes from the bodies without
        // a moment doing work: count it as a loss (else it vanishes from the books)
        if (update_history)
        {
          if (hist[0] > 0.0 && tally.budget_on)
          {
            double wa0;
            Iceshear::contact_weight(sidata.is_wall, sidata.j, atom->nlocal, sidata.area_ratio, wa0);
            tally.viscous[kind] += wa0 * hist[0];
          }
          hist[0] = 0.0;
          hist[1] = 0.0;
        }
        return;
      }
      // the strip's moment about its centre, limited so that its pressure centroid stays in the
      // face (|M_strip| <= Fn w/2); the single point already carries Fn s of it
      const double Mmax = 0.5 * w * Fn;
      // relative spin about z (plane motion)
      const double wz = sidata.is_wall ? sidata.wr3 : atom->omega[sidata.i][2] - atom->omega[sidata.j][2];
      const double w2_12 = w * w / 12.0;
      const double kr = sidata.kn * w2_12;
      const double cr = sidata.gamman * w2_12;
      const double Ms = std::min(Mmax, std::max(-Mmax, kr * phi));
      const double Mstrip = std::min(Mmax, std::max(-Mmax, Ms + cr * wz));
      const double M = Mstrip - Fn * s;
      const double E = 0.5 * Ms * Ms / kr;

      double wa;
      Iceshear::contact_weight(sidata.is_wall, sidata.j, atom->nlocal, sidata.area_ratio, wa);
      // the books only if fix contact/energy asks for them; hist[] is kept regardless
      const bool budget = tally.budget_on;
      if (budget) tally.elastic_n[kind] += wa * E;
      if (update_history)
      {
        // work of the moment on the bodies over the step (trapezoidal, as evp), less the change
        // of the stored energy: dashpot and lift-off losses
        if (budget)
        {
          const double work_in = -0.5 * (hist[1] + M) * wz * update->dt;
          tally.viscous[kind] += wa * (-work_in - (E - hist[0]));
        }
        hist[0] = E;
        hist[1] = M;
      }

      // the moment opposes the relative tilt and spin: -M on i, +M on j
      const double area = sidata.is_wall ? sidata.area_ratio : 1.0;
      i_forces.delta_torque[2] -= M * area;
      if (!sidata.is_wall)
        j_forces.delta_torque[2] += M;
    }

    void surfacesClose(SurfacesCloseData & scdata, ForceData &, ForceData &)
    {
      if (scdata.contact_flags) *scdata.contact_flags &= ~CONTACT_ROLLING_MODEL;
      if (scdata.contact_history)
      {
        double * const hist = &scdata.contact_history[history_offset];
        hist[0] = 0.0;
        hist[1] = 0.0;
      }
    }

    void beginPass(SurfacesIntersectData &, ForceData &, ForceData &) {}
    void endPass(SurfacesIntersectData &, ForceData &, ForceData &) {}

  private:
    // the face of body i whose normal is nearest the outward contact normal nout: its half-length
    // along the tangent (returned), the signed angle phi from nout to the face normal about z, and
    // |cos| of that angle
    inline double face_of(int i, const double *nout, double & phi, double & align) const
    {
      double R[3][3];
      MathExtra::quat_to_mat(atom->quaternion[i], R);
      double nb[3];
      MathExtra::transpose_matvec(R, nout, nb);
      const int k = fabs(nb[1]) >= fabs(nb[0]) ? 1 : 0;
      const double sign = nb[k] >= 0.0 ? 1.0 : -1.0;
      const double f[2] = { sign * R[0][k], sign * R[1][k] };
      align = fabs(nb[k]);
      phi = atan2(nout[0]*f[1] - nout[1]*f[0], nout[0]*f[0] + nout[1]*f[1]);
      return atom->shape[i][1 - k];
    }

    // face contact: width w of the faces' overlap along the tangent, relative tilt phi of the
    // faces, position s of the contact point from the overlap's centre; false for a corner contact
    inline bool face_geometry(const SurfacesIntersectData & sidata, double & w, double & phi, double & s) const
    {
      static const double cos_flat = cos(10.0 * M_PI / 180.0);
      const double *en = sidata.en;
      const double t[2] = { -en[1], en[0] };   // tangent in the plane of motion
      const double nout_i[3] = { -en[0], -en[1], -en[2] };
      double phi_i, align_i;
      const double hi = face_of(sidata.i, nout_i, phi_i, align_i);
      if (align_i < cos_flat) return false;
      const double * const xi = atom->x[sidata.i];
      const double ci = xi[0]*t[0] + xi[1]*t[1];
      double lower = ci - hi, upper = ci + hi;
      phi = phi_i;
      if (!sidata.is_wall)
      {
        double phi_j, align_j;
        const double hj = face_of(sidata.j, en, phi_j, align_j);
        if (align_j < cos_flat) return false;
        const double * const xj = atom->x[sidata.j];
        const double cj = xj[0]*t[0] + xj[1]*t[1];
        lower = std::max(lower, cj - hj);
        upper = std::min(upper, cj + hj);
        phi = phi_i - phi_j;
      }
      w = upper - lower;
      if (w <= 0.0) return false;
      const double *p = sidata.contact_point;
      s = p[0]*t[0] + p[1]*t[1] - 0.5*(lower + upper);
      return fabs(s) < 0.5*w;
    }

    int history_offset;
    Iceshear::ContactTally & tally;
    const int kind;
  };
}
}
#endif // ROLLING_MODEL_FACE_H_
#endif
