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
    Structure after the normal models of LIGGGHTS-PUBLIC 3.8.0:
    Copyright 2012-     DCS Computing GmbH, Linz
    Copyright 2009-2012 JKU Linz
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   iceshear: elastic-viscous-plastic normal contact for planar ice blocks
   (after Hopkins 1992 and Paavilainen et al. 2009; Lishman & Polojarvi 2015).

   pair_style gran model evp tangential <t-model> ...
   fix wall/gran model evp tangential <t-model> ...

   Per unit out-of-plane thickness t the 2D stiffnesses [Pa] become springs:
     kn = normalStiffness * t,  kt = tangentialStiffness * t          [N/m]
   Elastic:  Fe = kn (delta - delta_p), delta = overlap, delta_p = permanent
             (plastic) overlap of this contact, kept in its history.
   Plastic:  Fe <= Fp = plasticLimit * t * c, c = chord of the overlap lens
             in the plane of motion (pair: circle-circle chord; wall:
             2 sqrt(delta (2 r - delta))). Loading beyond Fp grows delta_p.
   Viscous:  Fd = -gamma_n vn, gamma_n = 2 zeta sqrt(meff kn), zeta =
             dampingRatio (fraction of critical); the same zeta gives the
             tangential dashpot gamma_t = 2 zeta sqrt(meff kt).
   Fn = max(0, Fe + Fd): compressive only, no freeze bonds.

   Energies go to Iceshear::ContactTally (viscous, plastic, elastic now), each as the
   trapezoidal work of its force over the step, as velocity Verlet integrates it.
------------------------------------------------------------------------- */

#ifdef NORMAL_MODEL
NORMAL_MODEL(EVP,evp,20)
#else
#ifndef NORMAL_MODEL_EVP_H_
#define NORMAL_MODEL_EVP_H_
#include "contact_models.h"
#include "normal_model_base.h"
#include "global_properties.h"
#include "contact_tally.h"
#include "atom.h"
#include "update.h"
#include "neighbor.h"
#include "force.h"
#include "error.h"
#include <cmath>
#include <vector>

namespace LIGGGHTS {
namespace ContactModels
{
  namespace EVP_PARAMS
  {
    inline MatrixProperty* createNormalStiffness(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createPerTypePairProperty(r, "normalStiffness", caller, sc, 0.0, 1e300); }
    inline MatrixProperty* createTangentialStiffness(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createPerTypePairProperty(r, "tangentialStiffness", caller, sc, 0.0, 1e300); }
    inline MatrixProperty* createPlasticLimit(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createPerTypePairProperty(r, "plasticLimit", caller, sc, 0.0, 1e300); }
    inline MatrixProperty* createDampingRatio(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createPerTypePairProperty(r, "dampingRatio", caller, sc, 0.0, 1e300); }
    inline ScalarProperty* createOutOfPlaneThickness(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createScalarProperty(r, "outOfPlaneThickness", caller, sc, 1e-300, 1e300); }
  }

  template<>
  class NormalModel<EVP> : public NormalModelBase
  {
  public:
    NormalModel(LAMMPS * lmp, IContactHistorySetup * hsetup, class ContactModelBase * c) :
      NormalModelBase(lmp, hsetup, c),
      ntypes(0), E_n(NULL), E_t(NULL), sigma_p(NULL), zeta(NULL), thickness(0.0),
      tangential_damping(true),
      tally(Iceshear::ContactTally::of(lmp)),
      kind(c->is_wall() ? Iceshear::ContactTally::PW : Iceshear::ContactTally::PP)
    {
      plastic_offset = hsetup->add_history_value("evp_plastic_overlap", "0");
      hsetup->add_history_value("evp_elastic_force", "0");   // Fe of the previous step
      hsetup->add_history_value("evp_damping_force", "0");   // dashpot force of the previous step
    }

    void registerSettings(Settings & settings)
    {
      settings.registerOnOff("tangential_damping", tangential_damping, true);
    }

    inline void postSettings(IContactHistorySetup *, ContactModelBase *) {}

    void connectToProperties(PropertyRegistry & registry)
    {
      registry.registerProperty("normalStiffness", &EVP_PARAMS::createNormalStiffness);
      registry.registerProperty("tangentialStiffness", &EVP_PARAMS::createTangentialStiffness);
      registry.registerProperty("plasticLimit", &EVP_PARAMS::createPlasticLimit);
      registry.registerProperty("dampingRatio", &EVP_PARAMS::createDampingRatio);
      registry.registerProperty("outOfPlaneThickness", &EVP_PARAMS::createOutOfPlaneThickness);
      registry.connect("normalStiffness", E_n, "model evp");
      registry.connect("tangentialStiffness", E_t, "model evp");
      registry.connect("plasticLimit", sigma_p, "model evp");
      registry.connect("dampingRatio", zeta, "model evp");
      registry.connect("outOfPlaneThickness", thickness, "model evp");
      if (force->cg_active())
        error->cg(FLERR, "model evp");

      // constants of each type pair, so the force loop needs one sqrt (of meff) and no division
      ntypes = registry.max_type();
      pairs.assign((ntypes+1)*(ntypes+1), PairConstants());
      for (int i = 1; i <= ntypes; i++)
        for (int j = 1; j <= ntypes; j++)
        {
          PairConstants & c = pairs[i*(ntypes+1)+j];
          c.kn = E_n[i][j] * thickness;
          c.kt = E_t[i][j] * thickness;
          if (!(c.kt > 0.0))
          {
            // k_t = 0: no tangential spring (its energy would be 0/0)
            char buf[256];
            snprintf(buf, sizeof(buf), "model evp: tangentialStiffness must be > 0 Pa (got %g for types %d %d)",
                     E_t[i][j], i, j);
            error->all(FLERR, buf);
          }
          c.sqrt_kn = sqrt(c.kn);
          c.sqrt_kt = sqrt(c.kt);
          c.half_inv_kn = 0.5 / c.kn;
          c.fp_per_chord = sigma_p[i][j] * thickness;
          c.two_zeta = 2.0 * zeta[i][j];
        }
      // a pair that parts starts its next contact from zero history (contact_tally.h)
      Iceshear::request_surfaces_close(neighbor);
    }

    inline double stressStrainExponent() { return 1.; }

    // (chord of the overlap lens in the plane of motion)^2 times den^2; returns den^2 in den2.
    // Pair: c^2 = 4 (r_i^2 - a^2), a = (d^2 + r_i^2 - r_j^2) / (2d), d = centre distance, so
    // c^2 d^2 = 4 d^2 r_i^2 - (d^2 + r_i^2 - r_j^2)^2: no division or sqrt in the force loop.
    // Wall: c^2 = 4 delta (2 r - delta).
    // Non-spherical (superquadric) bodies: radi/radj are volume-equivalent sphere radii, not the
    // contact's; the chord is that of a sphere of the surface model's effective radius reff
    // (curvature-based with surface superquadric curvature_radius_method): c^2 = 4 delta (2 reff - delta),
    // exact for a wall and the small-overlap limit 8 reff delta of the pair lens.
    static inline double chord_sq_scaled(const SurfacesIntersectData & sidata, double & den2)
    {
      const double ri = sidata.radi;
      const double dn = sidata.deltan;
#ifdef NONSPHERICAL_ACTIVE_FLAG
      if (sidata.is_non_spherical)
      {
        den2 = 1.0;
        return 4.0 * dn * (2.0*sidata.reff - dn);
      }
#endif
      if (sidata.is_wall)
      {
        den2 = 1.0;
        return 4.0 * dn * (2.0*ri - dn);
      }
      const double rj = sidata.radj;
      const double d = ri + rj - dn;
      const double d2 = d*d;
      const double s = d2 + ri*ri - rj*rj;
      den2 = d2;
      return 4.0*d2*ri*ri - s*s;
    }

    inline void surfacesIntersect(SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces)
    {
      if (sidata.contact_flags)
        *sidata.contact_flags |= CONTACT_NORMAL_MODEL;
      const bool update_history = sidata.computeflag && sidata.shearupdate;
      const int itype = sidata.itype;
      const int jtype = sidata.jtype;
      const double meff = sidata.meff;

      const PairConstants & c = pairs[itype*(ntypes+1)+jtype];
      const double kn = c.kn;
      const double kt = c.kt;
      const double sqrt_meff = sqrt(meff);
      const double gamman = c.two_zeta * sqrt_meff * c.sqrt_kn;
      const double gammat = tangential_damping ? c.two_zeta * sqrt_meff * c.sqrt_kt : 0.0;

      double * const delta_p = &sidata.contact_history[plastic_offset];
      const double deltan = sidata.deltan;

      // elastic trial force and plastic cap Fp = sigma_p t chord (compared squared: the sqrt
      // is taken only when the cap is reached, which Table 1's values never do)
      const double Fe_trial = kn * (deltan - *delta_p);
      double Fe = Fe_trial;
      double Fp = 0.0;
      bool yielding = false;
      if (Fe_trial > 0.0)
      {
        double den2;
        const double c2 = chord_sq_scaled(sidata, den2);
        const double fpc = c.fp_per_chord;
        if (Fe_trial*Fe_trial*den2 > fpc*fpc*c2)
        {
          Fp = c2 > 0.0 ? fpc * sqrt(c2 / den2) : 0.0;
          Fe = Fp;
          yielding = true;
        }
      }
      if (Fe < 0.0) Fe = 0.0;   // lens smaller than the permanent dent: spring not loaded

      const double Fd = -gamman * sidata.vn;
      double Fn = Fe + Fd;
      if (Fn < 0.0) Fn = 0.0;   // compressive only
      const double Fd_eff = Fn - Fe;

      double wa;
      const double w = Iceshear::contact_weight(sidata.is_wall, sidata.j, atom->nlocal, sidata.area_ratio, wa);
      // the books only if fix contact/energy asks for them (budget); delta_p[1], [2] (last
      // elastic and dashpot force) are history whether booked or not
      const bool budget = tally.budget_on;
      if (update_history)
      {
        if (yielding)
        {
          if (budget)
          {
            // mean force of the step times the plastic increment (Fe_trial - Fp)/kn:
            // trapezoidal work, as for the tangential slip
            const double Fe_old = delta_p[1];
            tally.plastic[kind] += wa * (Fe_old + Fp) * (Fe_trial - Fp) * c.half_inv_kn;
          }
          *delta_p = deltan - Fp / kn;
          if (budget)
          {
            tally.plastic_events += w;
            tally.n_plastic += w;
          }
        }
        // trapezoidal work of the dashpot over this step's overlap increment -vn dt
        if (budget) tally.viscous[kind] += -wa * 0.5 * (delta_p[2] + Fd_eff) * sidata.vn * update->dt;
        delta_p[1] = Fe;
        delta_p[2] = Fd_eff;
      }
      // "stored now": not again in a pass of compute pair/gran/local (computeflag 0)
      if (sidata.computeflag && budget)
      {
        tally.elastic_n[kind] += wa * Fe * Fe * c.half_inv_kn;
        tally.n_contacts[kind] += w;
      }

      sidata.Fn = Fn;
      sidata.kn = kn;
      sidata.kt = kt;
      sidata.gamman = gamman;
      sidata.gammat = gammat;

      if (sidata.is_wall)
      {
        const double Fn_ = Fn * sidata.area_ratio;
        i_forces.delta_F[0] += Fn_ * sidata.en[0];
        i_forces.delta_F[1] += Fn_ * sidata.en[1];
        i_forces.delta_F[2] += Fn_ * sidata.en[2];
      }
      else
      {
        i_forces.delta_F[0] += Fn * sidata.en[0];
        i_forces.delta_F[1] += Fn * sidata.en[1];
        i_forces.delta_F[2] += Fn * sidata.en[2];
        j_forces.delta_F[0] += -Fn * sidata.en[0];
        j_forces.delta_F[1] += -Fn * sidata.en[1];
        j_forces.delta_F[2] += -Fn * sidata.en[2];
      }
#ifdef NONSPHERICAL_ACTIVE_FLAG
      // on a non-spherical body the normal force acts off-centre: torque (contact point - centre) x F,
      // as LIGGGHTS' normal_model_hooke_stiffness.h
      if (sidata.is_non_spherical)
      {
        const double area = sidata.is_wall ? sidata.area_ratio : 1.0;
        const double Fn_i[3] = { Fn * area * sidata.en[0], Fn * area * sidata.en[1], Fn * area * sidata.en[2] };
        double xci[3], torque_i[3];
        vectorSubtract3D(sidata.contact_point, atom->x[sidata.i], xci);
        vectorCross3D(xci, Fn_i, torque_i);
        i_forces.delta_torque[0] += torque_i[0];
        i_forces.delta_torque[1] += torque_i[1];
        i_forces.delta_torque[2] += torque_i[2];
        if (!sidata.is_wall)
        {
          const double Fn_j[3] = { -Fn_i[0], -Fn_i[1], -Fn_i[2] };
          double xcj[3], torque_j[3];
          vectorSubtract3D(sidata.contact_point, atom->x[sidata.j], xcj);
          vectorCross3D(xcj, Fn_j, torque_j);
          j_forces.delta_torque[0] += torque_j[0];
          j_forces.delta_torque[1] += torque_j[1];
          j_forces.delta_torque[2] += torque_j[2];
        }
      }
#endif
    }

    void surfacesClose(SurfacesCloseData & scdata, ForceData&, ForceData&)
    {
      if (scdata.contact_flags)
        *scdata.contact_flags |= CONTACT_NORMAL_MODEL;   // as the stock normal models do
      // a new contact starts without permanent deformation
      if (scdata.contact_history)
      {
        scdata.contact_history[plastic_offset] = 0.0;
        scdata.contact_history[plastic_offset+1] = 0.0;
        scdata.contact_history[plastic_offset+2] = 0.0;
      }
    }

    void beginPass(SurfacesIntersectData&, ForceData&, ForceData&){}
    void endPass(SurfacesIntersectData&, ForceData&, ForceData&){}

  protected:
    struct PairConstants
    {
      double kn, kt, sqrt_kn, sqrt_kt, half_inv_kn, fp_per_chord, two_zeta;
      PairConstants() : kn(0), kt(0), sqrt_kn(0), sqrt_kt(0), half_inv_kn(0), fp_per_chord(0), two_zeta(0) {}
    };
    std::vector<PairConstants> pairs;
    int ntypes;
    double ** E_n;
    double ** E_t;
    double ** sigma_p;
    double ** zeta;
    double thickness;
    bool tangential_damping;
    int plastic_offset;
    Iceshear::ContactTally & tally;
    const int kind;
  };
}
}
#endif // NORMAL_MODEL_EVP_H_
#endif
