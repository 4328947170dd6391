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
   iceshear: incremental Mohr-Coulomb tangential force with a rate-dependent
   friction coefficient mu(v) (Lishman & Polojarvi 2015, eq. 1).

   pair_style gran model <n-model> tangential rate_dependent ...
   fix wall/gran model <n-model> tangential rate_dependent ...

   Same incremental (history) spring as `tangential history`; the Coulomb
   limit is |Ft| <= mu(v) Fn with v = |relative tangential velocity at the
   contact point| (translation and spin). See friction_law.h for mu(v).
   With coeffFrictionSlow == coeffFrictionFast this reproduces
   `tangential history` with coeffFrict = that value, operation for operation.

   Parameters (fix property/global):
     coeffFrictionSlow, coeffFrictionFast   peratomtypepair  [-]
     frictionSpeedLow, frictionSpeedHigh    scalar           [m/s]

   Energies go to Iceshear::ContactTally:
     friction: (|Ft_old| + |Ft|)/2 x slipped distance (|Ft_trial| - |Ft|)/kt, the
               work of Ft over the slipped part of the displacement (zero in stick)
     paper:    |Ft| v dt for every contact (the measure of the paper's Fig. 5)
     viscous:  trapezoidal work of the tangential dashpot (stick only, as history)
     elastic_t:|Ft_spring|^2/(2 kt) stored now
     wall_work:F_on_particle . v_wall dt for wall contacts
------------------------------------------------------------------------- */

#ifdef TANGENTIAL_MODEL
TANGENTIAL_MODEL(TANGENTIAL_RATE_DEPENDENT,rate_dependent,20)
#else
#ifndef TANGENTIAL_MODEL_RATE_DEPENDENT_H_
#define TANGENTIAL_MODEL_RATE_DEPENDENT_H_
#include "contact_models.h"
#include "tangential_model_base.h"
#include "global_properties.h"
#include "friction_law.h"
#include "contact_tally.h"
#include <cmath>
#include <vector>
#include "update.h"
#include "neighbor.h"
#include "atom.h"
#include "error.h"

namespace LIGGGHTS {
namespace ContactModels
{
  namespace RATE_DEPENDENT_PARAMS
  {
    inline MatrixProperty* createCoeffFrictionSlow(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createPerTypePairProperty(r, "coeffFrictionSlow", caller, sc, 0.0, 1e300); }
    inline MatrixProperty* createCoeffFrictionFast(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createPerTypePairProperty(r, "coeffFrictionFast", caller, sc, 0.0, 1e300); }
    inline ScalarProperty* createFrictionSpeedLow(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createScalarProperty(r, "frictionSpeedLow", caller, sc, 1e-300, 1e300); }
    inline ScalarProperty* createFrictionSpeedHigh(PropertyRegistry & r, const char *caller, bool sc)
    { return MODEL_PARAMS::createScalarProperty(r, "frictionSpeedHigh", caller, sc, 1e-300, 1e300); }
  }

  template<>
  class TangentialModel<TANGENTIAL_RATE_DEPENDENT> : public TangentialModelBase
  {
    double ** mu_slow;
    double ** mu_fast;
    double v_low, v_high;
    int history_offset;
    std::vector<Iceshear::FrictionLaw> law;   // per type pair, flattened
    int ntypes;
    Iceshear::ContactTally & tally;
    Iceshear::TangentialSite site;

  public:
    TangentialModel(LAMMPS * lmp, IContactHistorySetup * hsetup, class ContactModelBase *c) :
        TangentialModelBase(lmp, hsetup, c),
        mu_slow(NULL), mu_fast(NULL), v_low(0.0), v_high(0.0), ntypes(0),
        tally(Iceshear::ContactTally::of(lmp))
    {
        history_offset = hsetup->add_history_value("shearx", "1");
        hsetup->add_history_value("sheary", "1");
        hsetup->add_history_value("shearz", "1");
        site.kind = c->is_wall() ? Iceshear::ContactTally::PW : Iceshear::ContactTally::PP;
        site.self = this;
        // tangential dashpot force of the previous step, for its trapezoidal work
        site.damp_offset = hsetup->add_history_value("rd_dampx", "1");
        hsetup->add_history_value("rd_dampy", "1");
        hsetup->add_history_value("rd_dampz", "1");
        // the spring's energy at the last step, booked when the contact ends (a scalar)
        site.espring_offset = hsetup->add_history_value("rd_espring", "0");
    }

    inline void postSettings(IContactHistorySetup *, ContactModelBase *) {}
    inline void registerSettings(Settings &) {}

    inline void connectToProperties(PropertyRegistry & registry)
    {
        registry.registerProperty("coeffFrictionSlow", &RATE_DEPENDENT_PARAMS::createCoeffFrictionSlow);
        registry.registerProperty("coeffFrictionFast", &RATE_DEPENDENT_PARAMS::createCoeffFrictionFast);
        registry.registerProperty("frictionSpeedLow", &RATE_DEPENDENT_PARAMS::createFrictionSpeedLow);
        registry.registerProperty("frictionSpeedHigh", &RATE_DEPENDENT_PARAMS::createFrictionSpeedHigh);
        registry.connect("coeffFrictionSlow", mu_slow, "tangential_model rate_dependent");
        registry.connect("coeffFrictionFast", mu_fast, "tangential_model rate_dependent");
        registry.connect("frictionSpeedLow", v_low, "tangential_model rate_dependent");
        registry.connect("frictionSpeedHigh", v_high, "tangential_model rate_dependent");

        ntypes = registry.max_type();
        law.assign((ntypes+1)*(ntypes+1), Iceshear::FrictionLaw());
        for (int i = 1; i <= ntypes; i++)
            for (int j = 1; j <= ntypes; j++)
            {
                const char *msg = Iceshear::friction_law_error(mu_slow[i][j], mu_fast[i][j], v_low, v_high);
                if (msg)
                {
                    char buf[512];
                    snprintf(buf, sizeof(buf),
                             "tangential_model rate_dependent: %s (got coeffFrictionSlow=%g, coeffFrictionFast=%g "
                             "for types %d %d, frictionSpeedLow=%g, frictionSpeedHigh=%g m/s)",
                             msg, mu_slow[i][j], mu_fast[i][j], i, j, v_low, v_high);
                    error->all(FLERR, buf);
                }
                law[i*(ntypes+1)+j] = Iceshear::FrictionLaw(mu_slow[i][j], mu_fast[i][j], v_low, v_high);
            }
        // a pair that parts starts its next contact from zero history (contact_tally.h)
        Iceshear::request_surfaces_close(neighbor);
    }

    inline void surfacesIntersect(const SurfacesIntersectData & sidata, ForceData & i_forces, ForceData & j_forces)
    {
        if(sidata.contact_flags)
            *sidata.contact_flags |= CONTACT_TANGENTIAL_MODEL;

        // shear history: identical arithmetic to tangential history
        double * const shear = &sidata.contact_history[history_offset];
        const bool update_history = sidata.computeflag && sidata.shearupdate;
        const double dt = update->dt;
        // spring length^2 before this step's increment: its force is the start-of-step force
        const double shrmag_old_sq = shear[0]*shear[0] + shear[1]*shear[1] + shear[2]*shear[2];
        if (update_history) Iceshear::increment_shear(sidata, shear, dt);

        const double kt = sidata.kt;
        // mu(v) >= mu_min: coulomb_step evaluates mu(v) (a log10) only above mu_min |Fn|
        const Iceshear::FrictionLaw & fl = law[sidata.itype*(ntypes+1)+sidata.jtype];
        const Iceshear::CoulombStep cs = Iceshear::coulomb_step(sidata, shear, shrmag_old_sq, kt, fl.mu_min, fl,
                                                                update_history);
        Iceshear::tally_and_apply_tangential(tally, sidata, i_forces, j_forces,
                                             cs, site, kt, atom->nlocal, dt, update_history, atom->x);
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
        // its spring energy is booked by the tally (close_springs) because no step keeps it
        scdata.contact_history[site.espring_offset] = 0.0;
    }

    inline void beginPass(SurfacesIntersectData&, ForceData&, ForceData&){}
    inline void endPass(SurfacesIntersectData&, ForceData&, ForceData&){}
  };
}
}
#endif // TANGENTIAL_MODEL_RATE_DEPENDENT_H_
#endif
