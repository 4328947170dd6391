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
    Derived from tangential_model_history.h of LIGGGHTS-PUBLIC 3.8.0:
    Copyright 2012-     DCS Computing GmbH, Linz
    Copyright 2009-2012 JKU Linz
------------------------------------------------------------------------- */

/* ----------------------------------------------------------------------
   iceshear: incremental Mohr-Coulomb tangential force with rate-and-state
   friction mu(v, theta) and a per-contact state variable theta in the
   contact history (Lishman, Sammonds & Feltham 2011; Lishman et al. 2013).

   pair_style gran model <n-model> tangential rate_state ...
   fix wall/gran model <n-model> tangential rate_state ...

   Same incremental (history) spring as `tangential history` and
   `tangential rate_dependent`, in series with a slider that slips at speed w
   with |Ft| = mu(w, theta) Fn, solved implicitly per step; theta evolved
   every step at w by the aging law or the critical-slip-time law
   (rate_state_law.h, docs/commands/tangential_model_rate_state.md).

   Parameters (fix property/global):
     coeffFrictionRS0, rsDirectEffect, rsEvolutionEffect  peratomtypepair [-]
     rsReferenceSpeed [m/s], rsCriticalSlip [m], rsCriticalTime [s],
     rsEvolutionLaw [0 aging | 1 slip time], coeffFrictionRSMax [-],
     rsInitialSpeedMin [m/s]                               scalar

   History per contact: shearx/y/z (spring), rs_dampx/y/z (dashpot force of
   the previous step, for its trapezoidal work), rs_theta (state [s]; 0 =
   new contact, set to the steady state of its first slip speed), rs_espring,
   and the law's carry rs_lnc ... rs_chl (rate_state_law.h, CY_*; zeros = none):
   17 values (8 before the carry: a restart written then is refused by
   LIGGGHTS' history check).

   Energies go to Iceshear::ContactTally through the same hooks as
   rate_dependent (friction, paper measure, viscous, elastic_t, wall_work,
   histogram); see tangential_model_rate_dependent.h for their definitions.

   This file is part of iceshear, built into LIGGGHTS-PUBLIC 3.8.0; like
   LIGGGHTS it is distributed under the terms of the GNU General Public
   License, version 2 or later, WITHOUT ANY WARRANTY.
------------------------------------------------------------------------- */

#ifdef TANGENTIAL_MODEL
TANGENTIAL_MODEL(TANGENTIAL_RATE_STATE,rate_state,21)
#else
#ifndef TANGENTIAL_MODEL_RATE_STATE_H_
#define TANGENTIAL_MODEL_RATE_STATE_H_
#include "contact_models.h"
#include "tangential_model_base.h"
#include "global_properties.h"
#include "rate_state_law.h"
#include "contact_tally.h"
#include <cmath>
#include <cstdio>
#include <vector>
#include "update.h"
#include "neighbor.h"
#include "atom.h"
#include "error.h"

namespace LIGGGHTS {
namespace ContactModels
{
  namespace RATE_STATE_PARAMS
  {
    inline MatrixProperty* createMu0(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createPerTypePairProperty(r, "coeffFrictionRS0", caller, sc, 0.0, 1e300); }
    inline MatrixProperty* createA(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createPerTypePairProperty(r, "rsDirectEffect", caller, sc, 0.0, 1e300); }
    inline MatrixProperty* createB(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createPerTypePairProperty(r, "rsEvolutionEffect", caller, sc, 0.0, 1e300); }
    inline ScalarProperty* createV0(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createScalarProperty(r, "rsReferenceSpeed", caller, sc, 1e-300, 1e300); }
    inline ScalarProperty* createDc(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createScalarProperty(r, "rsCriticalSlip", caller, sc, 1e-300, 1e300); }
    inline ScalarProperty* createTc(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createScalarProperty(r, "rsCriticalTime", caller, sc, 0.0, 1e300); }
    inline ScalarProperty* createLaw(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createScalarProperty(r, "rsEvolutionLaw", caller, sc, 0.0, 1.0); }
    inline ScalarProperty* createMuMax(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createScalarProperty(r, "coeffFrictionRSMax", caller, sc, 1e-300, 1e300); }
    inline ScalarProperty* createVInit(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createScalarProperty(r, "rsInitialSpeedMin", caller, sc, 1e-300, 1e300); }
  }

  template<>
  class TangentialModel<TANGENTIAL_RATE_STATE> : public TangentialModelBase
  {
    double ** mu0;
    double ** aa;
    double ** bb;
    double v0, dc, tc, law_switch, mu_max, v_init;
    int history_offset;
    int theta_offset;
    int carry_offset;
    std::vector<Iceshear::RateStateLaw> law;   // per type pair, flattened
    int ntypes;
    Iceshear::ContactTally & tally;
    Iceshear::TangentialSite site;

  public:
    TangentialModel(LAMMPS * lmp, IContactHistorySetup * hsetup, class ContactModelBase *c) :
        TangentialModelBase(lmp, hsetup, c),
        mu0(NULL), aa(NULL), bb(NULL), v0(0.0), dc(0.0), tc(0.0), law_switch(0.0), mu_max(0.0), v_init(0.0),
        ntypes(0),
        tally(Iceshear::ContactTally::of(lmp))
    {
        history_offset = hsetup->add_history_value("shearx", "1");
        hsetup->add_history_value("sheary", "1");
        hsetup->add_history_value("shearz", "1");
        site.kind = c->is_wall() ? Iceshear::ContactTally::PW : Iceshear::ContactTally::PP;
        site.self = this;
        site.damp_offset = hsetup->add_history_value("rs_dampx", "1");
        hsetup->add_history_value("rs_dampy", "1");
        hsetup->add_history_value("rs_dampz", "1");
        // scalars: no sign flip when the pair is seen from the other atom
        theta_offset = hsetup->add_history_value("rs_theta", "0");
        site.espring_offset = hsetup->add_history_value("rs_espring", "0");
        // the law's carry (RateStateLaw::CY_*): anchors of the state's scale and of sinh/cosh of
        // mu/a, and the last root, so that a contact-step needs no transcendental call near them
        static const char * const carry_names[Iceshear::RateStateLaw::CARRY_N] =
            { "rs_lnc", "rs_el", "rs_ith", "rs_z", "rs_sh", "rs_ch", "rs_mu", "rs_shl", "rs_chl" };
        carry_offset = hsetup->add_history_value(carry_names[0], "0");
        for (int k = 1; k < Iceshear::RateStateLaw::CARRY_N; k++) hsetup->add_history_value(carry_names[k], "0");
    }

    inline void postSettings(IContactHistorySetup *, ContactModelBase *) {}
    inline void registerSettings(Settings &) {}

    inline void connectToProperties(PropertyRegistry & registry)
    {
        const char *me = "tangential_model rate_state";
        registry.registerProperty("coeffFrictionRS0", &RATE_STATE_PARAMS::createMu0);
        registry.registerProperty("rsDirectEffect", &RATE_STATE_PARAMS::createA);
        registry.registerProperty("rsEvolutionEffect", &RATE_STATE_PARAMS::createB);
        registry.registerProperty("rsReferenceSpeed", &RATE_STATE_PARAMS::createV0);
        registry.registerProperty("rsCriticalSlip", &RATE_STATE_PARAMS::createDc);
        registry.registerProperty("rsCriticalTime", &RATE_STATE_PARAMS::createTc);
        registry.registerProperty("rsEvolutionLaw", &RATE_STATE_PARAMS::createLaw);
        registry.registerProperty("coeffFrictionRSMax", &RATE_STATE_PARAMS::createMuMax);
        registry.registerProperty("rsInitialSpeedMin", &RATE_STATE_PARAMS::createVInit);
        registry.connect("coeffFrictionRS0", mu0, me);
        registry.connect("rsDirectEffect", aa, me);
        registry.connect("rsEvolutionEffect", bb, me);
        registry.connect("rsReferenceSpeed", v0, me);
        registry.connect("rsCriticalSlip", dc, me);
        registry.connect("rsCriticalTime", tc, me);
        registry.connect("rsEvolutionLaw", law_switch, me);
        registry.connect("coeffFrictionRSMax", mu_max, me);
        registry.connect("rsInitialSpeedMin", v_init, me);

        ntypes = registry.max_type();
        law.assign((ntypes+1)*(ntypes+1), Iceshear::RateStateLaw());
        for (int i = 1; i <= ntypes; i++)
            for (int j = 1; j <= ntypes; j++)
            {
                const char *msg = Iceshear::rate_state_error(mu0[i][j], aa[i][j], bb[i][j], v0, dc, tc,
                                                             law_switch, mu_max, v_init);
                if (msg)
                {
                    char buf[640];
                    snprintf(buf, sizeof(buf),
                             "tangential_model rate_state: %s (got coeffFrictionRS0=%g, rsDirectEffect=%g, "
                             "rsEvolutionEffect=%g for types %d %d, rsReferenceSpeed=%g m/s, rsCriticalSlip=%g m, "
                             "rsCriticalTime=%g s, rsEvolutionLaw=%g, coeffFrictionRSMax=%g, rsInitialSpeedMin=%g m/s)",
                             msg, mu0[i][j], aa[i][j], bb[i][j], i, j, v0, dc, tc, law_switch, mu_max, v_init);
                    error->all(FLERR, buf);
                }
                law[i*(ntypes+1)+j] = Iceshear::RateStateLaw(mu0[i][j], aa[i][j], bb[i][j], v0, dc, tc,
                                                             (int)law_switch, mu_max, v_init);
            }
        // a pair that parts starts its next contact from zero history (contact_tally.h)
        Iceshear::request_surfaces_close(neighbor);
    }

    // The friction is implicit in the slip speed (rate_state_law.h, solve()): the contact is a
    // spring kt and dashpot gammat (Kelvin-Voigt) in series with a slider that slips at speed w
    // with |Ft| = mu(w, theta) |Fn|. Backward Euler over the step: the trial force of spring +
    // dashpot if nothing slipped, Ftr = -kt S_trial - gammat vtr, drops by kdt w,
    // kdt = kt dt + gammat, along its own direction; w solves Ftr - kdt w = |Fn| mu(w, theta(w)),
    // theta(w) the exact state update over the step at w. While w << |vtr| the contact acts as
    // history's sticking spring + dashpot; in steady sliding (w = |vtr|) the dashpot carries
    // nothing and |Ft| = mu(|vtr|) |Fn|, as in rate_dependent.
    inline void surfacesIntersect(const SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces)
    {
        if(sidata.contact_flags)
            *sidata.contact_flags |= CONTACT_TANGENTIAL_MODEL;

        double * const shear = &sidata.contact_history[history_offset];
        double * const damp_old = &sidata.contact_history[site.damp_offset];
        const bool update_history = sidata.computeflag && sidata.shearupdate;
        const double dt = update->dt;
        const double kt = sidata.kt;
        const double gt = sidata.gammat;
        // the start-of-step force (spring + dashpot), for the slip's trapezoidal work
        const double Fo[3] = { -kt*shear[0] + damp_old[0], -kt*shear[1] + damp_old[1], -kt*shear[2] + damp_old[2] };
        const double vtr[3] = { sidata.vtr1, sidata.vtr2, sidata.vtr3 };
        const double vrel = sqrt(vtr[0]*vtr[0] + vtr[1]*vtr[1] + vtr[2]*vtr[2]);
        if (!update_history)
        {
            // a force evaluation that does not advance the contact (a run's set-up, compute
            // pair/gran/local): the force the contact holds, as it left the last step (the solve
            // below is for a step that moves the contact by vtr dt)
            Iceshear::CoulombStep cs;
            for (int k = 0; k < 3; k++) { cs.Ft[k] = Fo[k]; cs.Fdamp[k] = damp_old[k]; cs.vdamp[k] = vtr[k]; }
            cs.Ft_spring = kt * sqrt(shear[0]*shear[0] + shear[1]*shear[1] + shear[2]*shear[2]);
            cs.Ft_friction = sqrt(Fo[0]*Fo[0] + Fo[1]*Fo[1] + Fo[2]*Fo[2]);
            cs.e_friction = 0.0;
            cs.sliding = false;
            cs.vrel = vrel;
            Iceshear::tally_and_apply_tangential(tally, sidata, i_forces, j_forces, cs, site, kt, atom->nlocal,
                                                 dt, false, atom->x);
            return;
        }
        double S[3] = { shear[0], shear[1], shear[2] };
        Iceshear::increment_shear(sidata, S, dt);

        const Iceshear::RateStateLaw & rs = law[sidata.itype*(ntypes+1)+sidata.jtype];
        const double fn = fabs(sidata.Fn);
        double * const theta_h = &sidata.contact_history[theta_offset];
        const double Ftr_v[3] = { -kt*S[0] - gt*vtr[0], -kt*S[1] - gt*vtr[1], -kt*S[2] - gt*vtr[2] };
        const double Ftr = sqrt(Ftr_v[0]*Ftr_v[0] + Ftr_v[1]*Ftr_v[1] + Ftr_v[2]*Ftr_v[2]);
        const double kdt = kt*dt + gt;
        const double Fo_mag = sqrt(Fo[0]*Fo[0] + Fo[1]*Fo[1] + Fo[2]*Fo[2]);

        // slip speed w, mu and the state over this step (rate_state_law.h, contact_step()): a new
        // contact (theta = 0) starts at steady state of its first relative speed; the solve starts
        // from the last step's |F|/Fn (in steady sliding within the step's change of the root).
        // Fn = 0 (evp's max(0, Fe + Fd) for a step, or a frictionless pair) is the model's own
        // Fn -> 0+ limit: mu = 0, w = Ftr/kdt, so |Ft| = 0, the spring keeps gammat/(kt dt + gammat)
        // of its length (backward Euler of spring + dashpot with the slider free) and theta steps
        // at that w (an aged contact stays aged).
        const Iceshear::RateStateLaw::Step st = rs.contact_step(*theta_h, vrel, Ftr, fn, kdt, dt, Fo_mag,
                                                                           &sidata.contact_history[carry_offset]);
        *theta_h = st.theta;

        // the force: Ftr shortened by kdt w along itself, |F| = fn mu (= Ftr - kdt w to round-off,
        // better conditioned when most of Ftr slips off); the slip w dt F^ comes off the spring
        Iceshear::CoulombStep cs;
        const double Fmag = fn * st.mu;
        const double inv_Ftr = Ftr > 0.0 ? 1.0 / Ftr : 0.0;
        const double f_over = Fmag * inv_Ftr;
        const double w_over = st.w * inv_Ftr;
        for (int k = 0; k < 3; k++)
        {
            cs.Ft[k] = Ftr_v[k] * f_over;
            S[k] += w_over * dt * Ftr_v[k];
            // the dashpot moves at the elastic rate vtr - slip velocity (slip along -F^)
            cs.vdamp[k] = vtr[k] + w_over * Ftr_v[k];
            cs.Fdamp[k] = -gt * cs.vdamp[k];
        }
        shear[0] = S[0]; shear[1] = S[1]; shear[2] = S[2];
        cs.Ft_spring = kt * sqrt(S[0]*S[0] + S[1]*S[1] + S[2]*S[2]);
        cs.Ft_friction = Fmag;
        // mean force of the step along the slipped displacement w dt
        cs.e_friction = 0.5 * (Fo_mag + Fmag) * st.w * dt;
        // "at the limit" (the stick/slip split of the paper's measure): more of this step's
        // tangential motion is slip than elastic deformation
        const double ve2 = cs.vdamp[0]*cs.vdamp[0] + cs.vdamp[1]*cs.vdamp[1] + cs.vdamp[2]*cs.vdamp[2];
        cs.sliding = st.w * st.w > ve2;
        cs.vrel = vrel;

        Iceshear::tally_and_apply_tangential(tally, sidata, i_forces, j_forces, cs, site, kt, atom->nlocal,
                                             dt, true, atom->x);
    }

    inline void surfacesClose(SurfacesCloseData & scdata, ForceData&, ForceData&)
    {
        if(scdata.contact_flags) *scdata.contact_flags &= ~CONTACT_TANGENTIAL_MODEL;
        if(!scdata.contact_history)
          return;
        double * const shear = &scdata.contact_history[history_offset];
        shear[0] = 0.0;
        shear[1] = 0.0;
        shear[2] = 0.0;
        double * const damp_old = &scdata.contact_history[site.damp_offset];
        damp_old[0] = damp_old[1] = damp_old[2] = 0.0;
        // the contact is gone: the next one starts fresh
        scdata.contact_history[theta_offset] = 0.0;
        for (int k = 0; k < Iceshear::RateStateLaw::CARRY_N; k++) scdata.contact_history[carry_offset + k] = 0.0;
        // its spring energy is booked by the tally (close_springs) because no step keeps it
        scdata.contact_history[site.espring_offset] = 0.0;
    }

    inline void beginPass(SurfacesIntersectData&, ForceData&, ForceData&){}
    inline void endPass(SurfacesIntersectData&, ForceData&, ForceData&){}
  };
}
}
#endif // TANGENTIAL_MODEL_RATE_STATE_H_
#endif
