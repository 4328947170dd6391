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
   iceshear: first-order rate-and-state friction law with a regularised
   direct effect (docs/commands/tangential_model_rate_state.md).

   Unregularised (Dieterich-Ruina form, as fitted to saline ice by
   Lishman, Sammonds & Feltham 2011):
       mu = mu0 + a ln(v/v0) + b ln(v0 theta/dc)
   Regularised at v -> 0 (Rice, Lapusta & Ranjith 2001), what we compute:
       mu = a asinh( v/(2 v0) exp(psi/a) ),   psi = mu0 + b ln(v0 theta/dc)
   capped at mu_max. mu >= 0, mu(0) = 0, and for v/(2v0) exp(psi/a) >> 1
   it equals the log form to within a exp(-2 mu/a).

   State evolution (theta [s]), one ODE for both laws:
       dtheta/dt = (dc - v theta) / (dc + v tc)
     aging law      (law 0): tc = 0, i.e. dtheta/dt = 1 - v theta/dc
     slip-time law  (law 1): tc > 0, relaxation time tc + dc/v (-> tc when
                    v tc >> dc: Lishman et al. 2013's constant critical slip
                    time), steady state still dc/v, aging dtheta/dt = 1 at rest.
   At constant v it is linear in theta; step() integrates it exactly:
       theta(t) = dc/v + (theta0 - dc/v) exp(-v t/(dc + v tc)).
   Steady state: theta_ss = dc/v, mu_ss = mu0 + (a - b) ln(v/v0) (log form).

   A new contact starts at steady state of max(v_first, v_init).

   Everything is computed from ln of the law's scale,
       lnC(theta) = mu0/a - ln(2 v0) + (b/a) ln(v0 theta/dc),   mu = a asinh(v e^lnC),
   so no exp(mu0/a) is ever formed (it overflows for a < mu0/709); for v e^lnC > e^18.5
   asinh(x) = ln(2x) to round-off and mu is the log form a (ln 2 + ln v + lnC).

   solve() is the implicit (backward-Euler) friction of a contact: given the trial force Ftr
   of its spring + dashpot if it did not slip, and kdt = (kt + gammat/dt) dt, the force lost
   per unit slip speed, it finds the slip speed w >= 0 and mu with
       Ftr - kdt w = Fn mu,   mu = min(a asinh(w e^lnC), mu_max),
   i.e. the law evaluated at the speed the contact slips at in this step, not at the speed
   it had (an explicit mu(v) acts as a dashpot Fn a / v integrated explicitly: unstable
   below v ~ Fn a dt / 2m). h(mu) = Ftr - Fn mu - kdt sinh(mu/a) e^-lnC is concave and
   decreasing with h(0) = Ftr >= 0, so Newton started right of the root converges to it
   monotonically and never leaves [root, start].

   Header only and free of LIGGGHTS types so the unit test can compile it alone.
------------------------------------------------------------------------- */

#ifndef ICESHEAR_RATE_STATE_LAW_H
#define ICESHEAR_RATE_STATE_LAW_H

#include <algorithm>
#include <cmath>

namespace Iceshear {

struct RateStateLaw
{
    double mu0, a, b, v0, dc, tc, mu_max, v_init;
    bool frictionless;   // a = b = mu0 = 0: mu = 0 (e.g. the lid-wall pair)
    double ln_c0;        // mu0/a - ln(2 v0): lnC at v0 theta = dc
    double b_over_a;
    double v0_over_dc;
    double inv_a;

    RateStateLaw() : mu0(0), a(0), b(0), v0(1), dc(1), tc(0), mu_max(0), v_init(1),
                     frictionless(true), ln_c0(0), b_over_a(0), v0_over_dc(1), inv_a(0) {}

    // law: 0 = aging (tc ignored, taken as 0), 1 = critical slip time tc
    RateStateLaw(double mu0_, double a_, double b_, double v0_, double dc_, double tc_,
                 int law, double mu_max_, double v_init_) :
        mu0(mu0_), a(a_), b(b_), v0(v0_), dc(dc_), tc(law == 1 ? tc_ : 0.0),
        mu_max(mu_max_), v_init(v_init_),
        frictionless(a_ == 0.0 && b_ == 0.0 && mu0_ == 0.0),
        ln_c0(a_ > 0.0 ? mu0_ / a_ - std::log(2.0 * v0_) : 0.0),
        b_over_a(a_ > 0.0 ? b_ / a_ : 0.0),
        v0_over_dc(v0_ / dc_),
        inv_a(a_ > 0.0 ? 1.0 / a_ : 0.0)
    {}

    // ln of the scale e^lnC = exp(psi/a)/(2 v0) at state theta
    inline double ln_scale(const double theta) const
    {
        return ln_c0 + b_over_a * std::log(v0_over_dc * theta);
    }

    // a asinh(e^lx), capped; e^lx = v e^lnC. Above lx = 18.5, asinh(x) - ln(2x) < 1/(4x^2) < 3e-17
    inline double mu_of_lx(const double lx) const
    {
        const double m = lx > 18.5 ? a * (0.69314718055994531 + lx) : a * std::asinh(std::exp(lx));
        return m < mu_max ? m : mu_max;
    }

    // friction coefficient at slip speed v >= 0 [m/s] and state theta > 0 [s]
    inline double mu(const double v, const double theta) const
    {
        if (frictionless || !(v > 0.0)) return 0.0;
        return mu_of_lx(std::log(v) + ln_scale(theta));
    }

    // the slip speed at which the (uncapped) law gives mu: sinh(mu/a) e^-lnC (log space:
    // finite for any a > 0 and state)
    inline double speed_of_mu(const double m, const double lnC) const
    {
        const double z = m * inv_a;
        const double ls = z > 20.0 ? z - 0.69314718055994531 : std::log(std::sinh(z));
        return std::exp(std::min(ls - lnC, 700.0));
    }

    struct Slip { double mu, w; int iterations; };

    // implicit friction of one contact (see the header): Ftr >= 0 [N], fn = |Fn| [N],
    // kdt > 0 [N s/m], lnC of the state the step ends in, mu_guess a start (e.g. mu at the
    // contact's relative speed; used only if it lies right of the root)
    inline Slip solve(const double Ftr, const double fn, const double kdt, const double lnC,
                      const double mu_guess) const
    {
        Slip s = { 0.0, 0.0, 0 };
        if (!(Ftr > 0.0)) return s;
        if (frictionless || !(fn > 0.0)) { s.w = Ftr / kdt; return s; }
        const double w_all = Ftr / kdt;      // the slip speed if the whole force let go
        // the cap: at mu_max the law slips at speed_of_mu(mu_max); beyond it mu stays mu_max
        const double mu_all = Ftr / fn;      // mu if the contact did not slip at all
        if (mu_all >= mu_max && Ftr - kdt * speed_of_mu(mu_max, lnC) >= fn * mu_max)
        {
            s.mu = mu_max;
            s.w = (Ftr - fn * mu_max) / kdt;
            return s;
        }
        // starts right of the root (h <= 0): mu_all (nothing slips), mu at w_all (all slips),
        // mu_max; the smallest is closest
        const double lx_all = std::log(w_all) + lnC;
        const double mu_w = lx_all > 18.5 ? a * (0.69314718055994531 + lx_all) : a * std::asinh(std::exp(lx_all));
        double m = std::min(std::min(mu_all, mu_w), mu_max);
        // e^-lnC once; out of double range only for absurd states (then the log-space speed)
        const double eL = std::exp(-lnC);
        const bool direct = eL > 0.0 && eL < 1e300 && m * inv_a < 700.0;
        if (mu_guess > 0.0 && mu_guess < m && Ftr - fn * mu_guess - kdt * speed_of_mu(mu_guess, lnC) < 0.0)
            m = mu_guess;
        double w = 0.0;   // the law's speed at the last iterate
        for (int it = 1; it <= 200; it++)
        {
            const double z = m * inv_a;
            double dw;   // the law's speed at m (w) and its derivative in mu
            if (direct)
            {
                // sinh and cosh from one expm1, without sinh's cancellation at small z
                const double em = std::expm1(z), E = em + 1.0;
                const double inv2E = 0.5 / E;
                w = em * (em + 2.0) * inv2E * eL;
                dw = (em * (em + 2.0) + 2.0) * inv2E * eL * inv_a;
            }
            else
            {
                w = speed_of_mu(m, lnC);
                const double lc = z > 20.0 ? z - 0.69314718055994531 : std::log(std::cosh(z));
                dw = std::exp(std::min(lc - lnC, 700.0)) * inv_a;
            }
            const double h = Ftr - fn * m - kdt * w;
            const double hp = -fn - kdt * dw;
            double mn = m - h / hp;           // h <= 0, hp < 0: mn <= m
            if (!(mn > 0.0)) mn = 0.0;
            s.iterations = it;
            // converged: the last step moved mu by <= 1e-15 relative, so w (the law's speed at m,
            // accurate also when w kdt << Ftr) is the speed at the root to the same order
            if (!(mn < m) || m - mn <= 1e-15 * m) { m = mn < m ? mn : m; break; }
            m = mn;
        }
        s.mu = m;
        // the caller takes |Ft| = Ftr - kdt w: the force balance holds to round-off of Ftr
        s.w = w;
        if (!(s.w > 0.0)) s.w = 0.0;
        if (s.w > w_all) s.w = w_all;
        return s;
    }

    // the unregularised log form (reference for tests and docs; -inf at v = 0)
    inline double mu_log(const double v, const double theta) const
    {
        return mu0 + a * std::log(v / v0) + b * std::log(v0_over_dc * theta);
    }

    inline double theta_ss(const double v) const { return dc / v; }

    // state of a new contact whose first slip speed is v
    inline double theta_init(const double v) const { return dc / (v > v_init ? v : v_init); }

    // exact update of theta over dt at constant slip speed v
    inline double step(const double theta, const double v, const double dt) const
    {
        const double denom = dc + v * tc;
        const double x = v * dt / denom;
        if (x < 1e-12)   // v ~ 0: first order, error O(x^2) relative
            return theta + dt * (dc - v * theta) / denom;
        return theta - std::expm1(-x) * (dc / v - theta);
    }
};

// parameter check shared by the engine and the unit test; returns NULL when fine
inline const char * rate_state_error(double mu0, double a, double b, double v0, double dc, double tc,
                                     double law, double mu_max, double v_init)
{
    if (!(law == 0.0 || law == 1.0)) return "rsEvolutionLaw must be 0 (aging) or 1 (critical slip time)";
    const bool frictionless = (a == 0.0 && b == 0.0 && mu0 == 0.0);
    if (!frictionless && !(a > 0.0))
        return "rsDirectEffect must be > 0 (or rsDirectEffect = rsEvolutionEffect = coeffFrictionRS0 = 0 for a frictionless pair)";
    if (!(b >= 0.0)) return "rsEvolutionEffect must be >= 0";
    if (!(mu0 >= 0.0)) return "coeffFrictionRS0 must be >= 0";
    if (!(v0 > 0.0)) return "rsReferenceSpeed must be > 0 m/s";
    if (!(dc > 0.0)) return "rsCriticalSlip must be > 0 m";
    if (!(tc >= 0.0)) return "rsCriticalTime must be >= 0 s";
    if (law == 1.0 && !(tc > 0.0)) return "rsCriticalTime must be > 0 s for rsEvolutionLaw 1 (critical slip time)";
    if (!(mu_max > 0.0)) return "coeffFrictionRSMax must be > 0";
    if (!(v_init > 0.0)) return "rsInitialSpeedMin must be > 0 m/s";
    return 0;
}

} // namespace Iceshear

#endif
