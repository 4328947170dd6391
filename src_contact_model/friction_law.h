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
   iceshear: rate-dependent ice-ice friction law (Lishman & Polojarvi 2015, eq. 1)

   mu(v) = mu_slow                                            v <= v_low
         = mu_fast + (mu_slow - mu_fast) log10(v_high/v) / log10(v_high/v_low)
         = mu_fast                                            v >= v_high

   With mu_slow = 0.7, mu_fast = 0.1, v_low = 1e-6 m/s, v_high = 1e-2 m/s this
   is mu = 0.1 - 0.15 log10(100 v). mu_slow == mu_fast is constant friction.
   mu_fast > mu_slow (velocity strengthening) is allowed: the formula is the
   same log-linear interpolation.

   Header only and free of LIGGGHTS types so the unit test can compile it alone.
------------------------------------------------------------------------- */

#ifndef ICESHEAR_FRICTION_LAW_H
#define ICESHEAR_FRICTION_LAW_H

#include <cmath>

namespace Iceshear {

struct FrictionLaw
{
    double mu_slow, mu_fast, v_low, v_high;
    double log_v_high;   // cached log10(v_high)
    double slope;        // (mu_slow - mu_fast) / log10(v_high / v_low)
    double mu_min;       // the smallest mu at any speed

    FrictionLaw() : mu_slow(0), mu_fast(0), v_low(1e-6), v_high(1e-2), log_v_high(-2), slope(0),
                    mu_min(0) {}

    FrictionLaw(double ms, double mf, double vl, double vh) :
        mu_slow(ms), mu_fast(mf), v_low(vl), v_high(vh),
        log_v_high(std::log10(vh)),
        slope((ms - mf) / std::log10(vh / vl)),
        mu_min(ms < mf ? ms : mf)
    {}

    // friction coefficient at sliding speed v [m/s]
    inline double operator()(const double v) const { return mu(v); }
    inline double mu(const double v) const
    {
        if (mu_slow == mu_fast || v <= v_low) return mu_slow;
        if (v >= v_high) return mu_fast;
        return mu_fast + slope * (log_v_high - std::log10(v));
    }
};

// parameter check shared by the engine and the unit test; returns NULL when fine
inline const char * friction_law_error(double ms, double mf, double vl, double vh)
{
    if (!(ms >= 0.0) || !(mf >= 0.0)) return "coeffFrictionSlow and coeffFrictionFast must be >= 0";
    if (!(vl > 0.0)) return "frictionSpeedLow must be > 0 m/s";
    if (!(vh > vl)) return "frictionSpeedHigh must be > frictionSpeedLow";
    return 0;
}

} // namespace Iceshear

#endif
