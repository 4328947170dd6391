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

// the state update, the scale and sinh/cosh are inlined into contact_step(), and contact_step()
// into the sub-model's surfacesIntersect (GCC would call them: the calls and the structs returned
// through memory were a tenth of a contact-step's instructions)
#if defined(__GNUC__)
#define ICESHEAR_RS_INLINE inline __attribute__((always_inline))
#else
#define ICESHEAR_RS_INLINE inline
#endif

namespace Iceshear {

struct RateStateLaw
{
    double mu0, a, b, v0, dc, tc, mu_max, v_init;
    bool frictionless;   // a = b = mu0 = 0: mu = 0 (e.g. the lid-wall pair)
    double ln_c0;        // mu0/a - ln(2 v0): lnC at v0 theta = dc
    double b_over_a;
    double v0_over_dc;
    double inv_a;
    double kappa_c;      // 4 (b/a) dc: the first solve's tolerance (contact_step())

    RateStateLaw() : mu0(0), a(0), b(0), v0(1), dc(1), tc(0), mu_max(0), v_init(1),
                     frictionless(true), ln_c0(0), b_over_a(0), v0_over_dc(1), inv_a(0), kappa_c(0) {}

    // law: 0 = aging (tc ignored, taken as 0), 1 = critical slip time tc
    RateStateLaw(double mu0_, double a_, double b_, double v0_, double dc_, double tc_,
                 int law, double mu_max_, double v_init_) :
        mu0(mu0_), a(a_), b(b_), v0(v0_), dc(dc_), tc(law == 1 ? tc_ : 0.0),
        mu_max(mu_max_), v_init(v_init_),
        frictionless(a_ == 0.0 && b_ == 0.0 && mu0_ == 0.0),
        ln_c0(a_ > 0.0 ? mu0_ / a_ - std::log(2.0 * v0_) : 0.0),
        b_over_a(a_ > 0.0 ? b_ / a_ : 0.0),
        v0_over_dc(v0_ / dc_),
        inv_a(a_ > 0.0 ? 1.0 / a_ : 0.0),
        kappa_c(4.0 * b_over_a * dc)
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

    // ln of the scale and the scale's inverse e^-lnC, the two numbers the solve needs of a state;
    // direct: e^-lnC in a range where sinh(mu/a) e^-lnC can be formed as a product
    struct Scale { double lnC, eL; bool direct; };
    inline Scale scale(const double theta) const
    {
        Scale s;
        s.lnC = ln_scale(theta);
        s.eL = std::exp(-s.lnC);
        s.direct = s.eL > 1e-300 && s.eL < 1e300;
        return s;
    }
    // the scale at theta1 = theta0 (1 + r) from the scale at theta0: lnC moves by (b/a) ln(1 + r);
    // for |r| < 1e-4 (a sliding contact's theta moves by ~w dt/(dc + w tc) per step) by series,
    // ln(1 + r) to r^5/5 < 2e-21 and e^-d to d^6/720, without a log or an exp
    inline Scale rescale(const Scale & s0, const double theta0, const double theta1, int & calls) const
    {
        const double r = (theta1 - theta0) / theta0;
        const double d = b_over_a * r * (1.0 + r * (-0.5 + r * (1.0 / 3.0 - 0.25 * r)));
        if (!(std::fabs(r) < 1e-4) || !(std::fabs(d) < 1e-3) || !s0.direct) { calls += 2; return scale(theta1); }
        Scale s;
        s.lnC = s0.lnC + d;
        s.eL = s0.eL * (1.0 + d * (-1.0 + d * (0.5 + d * (-1.0 / 6.0 + d * (1.0 / 24.0 - d / 120.0)))));
        s.direct = s.eL > 1e-300 && s.eL < 1e300;
        return s;
    }

    // What a contact carries from step to step besides theta (its history, CARRY_N doubles, zeros =
    // nothing yet), so that its steps need no transcendental call while it stays near the last point
    // where one was made:
    //  - CY_LNC, CY_EL, CY_ITH: lnC, e^-lnC and 1/theta_a at a state theta_a where they were formed
    //    by log and exp (the scale's anchor); scale_near() gets the scale of a state within 0.78 % of
    //    theta_a by series (a sliding contact's theta moves by ~w dt/(dc + w tc) per step: 5e-7 at
    //    dt/tc = 5e-7);
    //  - CY_Z, CY_S, CY_C: z_a = mu/a and sinh, cosh of z_a as formed by exp (the solve's anchor,
    //    speed()); the solve starts within the anchor's reach of the last step's root;
    //  - CY_MU, CY_SL, CY_CL: the last step's root mu_l and sinh, cosh of mu_l/a (CY_CL = 0: none),
    //    from which the next step's solve starts with one Newton step, formed without a series
    //    (predict() in contact_step()).
    // The anchors are exact values of the law's functions (not advanced by series from step to step),
    // so nothing drifts and a step's force does not depend on when they were formed beyond round-off;
    // CY_MU..CY_CL only move the start.
    enum { CY_LNC = 0, CY_EL, CY_ITH, CY_Z, CY_S, CY_C, CY_MU, CY_SL, CY_CL, CARRY_N };

    // the scale at theta from the carried anchor (series in r = theta/theta_a - 1, |r| < 2^-7: ln(1+r)
    // to r^8, relative r^8/9 < 2e-18, and e^-d, |d| = (b/a)|ln(1+r)| < 0.03, to d^8, d^9/9! < 6e-20),
    // else by log and exp (2 calls), which become the anchor
    ICESHEAR_RS_INLINE Scale scale_near(const double theta, double * const cy, int & calls) const
    {
        const double r = theta * cy[CY_ITH] - 1.0;   // no anchor (CY_ITH = 0): r = -1
        if (std::fabs(r) < 6.103515625e-5 && std::fabs(b_over_a * r) < 2e-4)
        {
            // the usual case (a sliding contact: theta within 2^-14 of the anchor): ln(1+r) to r^4,
            // relative r^4/5 < 3e-18, and e^-d to d^4, d^5/120 < 3e-21
            const double d = b_over_a * r * (1.0 + r * (-0.5 + r * (1.0 / 3.0 - 0.25 * r)));
            Scale s;
            s.lnC = cy[CY_LNC] + d;
            s.eL = cy[CY_EL] * (1.0 + d * (-1.0 + d * (0.5 + d * (-1.0 / 6.0 + d * (1.0 / 24.0)))));
            s.direct = s.eL > 1e-300 && s.eL < 1e300;
            return s;
        }
        if (std::fabs(r) < 0.0078125)
        {
            const double l = r * (1.0 + r * (-0.5 + r * (1.0 / 3.0 + r * (-0.25 + r * (0.2 + r * (-1.0 / 6.0 + r * (1.0 / 7.0 - 0.125 * r)))))));
            const double d = b_over_a * l;
            if (std::fabs(d) < 0.03)
            {
                Scale s;
                s.lnC = cy[CY_LNC] + d;
                s.eL = cy[CY_EL] * (1.0 + d * (-1.0 + d * (0.5 + d * (-1.0 / 6.0 + d * (1.0 / 24.0 + d * (-1.0 / 120.0 + d * (1.0 / 720.0 + d * (-1.0 / 5040.0 + d * (1.0 / 40320.0)))))))));
                s.direct = s.eL > 1e-300 && s.eL < 1e300;
                return s;
            }
        }
        calls += 2;
        const Scale s = scale(theta);
        cy[CY_LNC] = s.lnC; cy[CY_EL] = s.eL;
        cy[CY_ITH] = s.direct ? 1.0 / theta : 0.0;   // an anchor only where the series' product applies
        return s;
    }

    // sinh and cosh of mu/a at z_a >= 0.5, where they were formed from an exponential (a contact's
    // carry, or this step): within lim = 0.2 of it sinh_cosh_near() gets them by the addition theorem
    struct Anchor
    {
        double z, S, C, lim;
        Anchor() : z(0), S(0), C(1), lim(-1), formed(false) {}
        // the carried anchor (CY_Z, CY_S, CY_C; none while CY_C = 0)
        explicit Anchor(const double * const cy) : z(cy[CY_Z]), S(cy[CY_S]), C(cy[CY_C]),
            lim(cy[CY_C] >= 1.0 ? 0.2 : -1.0), formed(false) {}
        bool formed;   // made by this step (an exponential): to be stored
        void store(double * const cy) const { if (formed) { cy[CY_Z] = z; cy[CY_S] = S; cy[CY_C] = C; } }
    };

    // sinh and cosh of z in [0, 700) without an exponential where that can be done to round-off:
    // below z = 0.5 sinh by its series (to z^15, relative z^16/17! < 5e-20), above within 0.2 of the
    // anchor by the addition theorem with series of sinh dz, cosh dz (to dz^13, dz^12: relative
    // < 3e-23; the anchor has z_a >= 0.5, so sinh(z_a + dz) >= sinh(z_a)/2.1: no cancellation);
    // below 0.5 cosh = sqrt(1 + sinh^2) (C >= 1: ~1 ulp). false: the anchor is out of reach
    ICESHEAR_RS_INLINE bool sinh_cosh_near(const double z, const Anchor & an, double & S, double & C) const
    {
        if (z < 0.5)
        {
            const double q = z * z;
            S = z * (1.0 + q * (1.0 / 6.0 + q * (1.0 / 120.0 + q * (1.0 / 5040.0 + q * (1.0 / 362880.0 + q * (1.0 / 39916800.0
                      + q * (1.0 / 6227020800.0 + q * (1.0 / 1307674368000.0))))))));
            C = std::sqrt(1.0 + S * S);
            return true;
        }
        else
        {
            const double dz = z - an.z;
            if (!(std::fabs(dz) <= an.lim)) return false;
            const double q = dz * dz;
            const double ch = 1.0 + q * (0.5 + q * (1.0 / 24.0 + q * (1.0 / 720.0 + q * (1.0 / 40320.0 + q * (1.0 / 3628800.0
                              + q * (1.0 / 479001600.0))))));
            const double sh = dz * (1.0 + q * (1.0 / 6.0 + q * (1.0 / 120.0 + q * (1.0 / 5040.0 + q * (1.0 / 362880.0
                              + q * (1.0 / 39916800.0 + q * (1.0 / 6227020800.0)))))));
            S = an.S * ch + an.C * sh;
            C = an.C * ch + an.S * sh;
        }
        return true;
    }

    // the law's (uncapped) slip speed w = sinh(mu/a) e^-lnC at mu = m and w' = dw/dmu (w'' is
    // w/a^2); returns the number of transcendental calls. Direct while e^-lnC and e^(m/a) are in
    // double range, else in log space (a < ~mu/700 or lnC beyond +-690: rare states)
    inline int speed(const double m, const Scale & sc, Anchor & an, double & w, double & dw,
                     double & S, double & C) const
    {
        const double z = m * inv_a;
        if (sc.direct && z < 700.0)
        {
            int calls = 0;
            if (!sinh_cosh_near(z, an, S, C))
            {
                // sinh and cosh from one exponential (z >= 0.5: em = E - 1 loses at most coth(0.5)
                // ~ 2 ulp); em/(2E) <= 1/2 first, so no product overflows for z < 700
                const double em = std::exp(z) - 1.0, inv2E = 0.5 / (em + 1.0);
                S = (em * inv2E) * (em + 2.0);
                C = S + 2.0 * inv2E;
                an.z = z; an.S = S; an.C = C; an.lim = 0.2; an.formed = true;
                calls = 1;
            }
            w = S * sc.eL;
            dw = C * sc.eL * inv_a;
            return calls;
        }
        S = C = -1.0;   // not formed (log space)
        const double ls = z > 20.0 ? z - 0.69314718055994531 : std::log(std::sinh(z));
        w = std::exp(ls - sc.lnC);
        if (z > 20.0) { dw = w * inv_a; return 1; }
        dw = std::exp(std::log(std::cosh(z)) - sc.lnC) * inv_a;
        return 6;
    }

    // the (uncapped) mu at which the law slips at speed v > 0: a asinh(v e^lnC)
    inline double mu_at_speed(const double v, const Scale & sc) const
    {
        if (sc.direct)
        {
            const double x = v / sc.eL;
            if (x < 1e300) return a * std::asinh(x);
        }
        const double lx = std::log(v) + sc.lnC;
        return lx > 18.5 ? a * (0.69314718055994531 + lx) : a * std::asinh(std::exp(lx));
    }

    // mu, w; S, C = sinh, cosh of mu/a where formed directly (else -1: log space, or no solve)
    struct Slip { double mu, w, S, C; int iterations, calls; bool loose; };

    // what the solve needs of a contact's step, formed once for both solves (two divisions)
    struct Load
    {
        double Ftr, fn, kdt, inv_kdt, inv_fn, w_all, mu_all;
        Load(const double Ftr_, const double fn_, const double kdt_) :
            Ftr(Ftr_), fn(fn_), kdt(kdt_), inv_kdt(1.0 / kdt_), inv_fn(fn_ > 0.0 ? 1.0 / fn_ : 0.0),
            w_all(Ftr_ * inv_kdt), mu_all(Ftr_ * inv_fn) {}
    };

    // implicit friction of one contact (see the header): the load (Ftr >= 0 [N], fn = |Fn| [N],
    // kdt > 0 [N s/m]), the scale of the state the step ends in, mu_guess a start (e.g. |F| of the
    // last step over fn; any value: one left of the root is safe, below), an anchor (kept across
    // the solves of one contact-step).
    //  - fn = 0 (or a frictionless pair): the model's own fn -> 0+ limit, mu = 0 and w = Ftr/kdt
    //    (the slider carries nothing: spring and dashpot let go together).
    //  - Starts: h is concave and decreasing, so Newton from a point right of the root (h <= 0)
    //    decreases monotonically to it, and one step from a point left of it lands right of it
    //    (the tangent lies above h), and <= mu_all (h' <= -fn). The bounds right of the root are
    //    mu_all = Ftr/fn (nothing slips) and mu_w, the law's mu at w_all = Ftr/kdt (all slips); mu_w
    //    (an asinh) is formed only when an iterate lies right of it (w > w_all), which also keeps
    //    every evaluated w finite. mu_max is the cap: where an iterate at mu_max has h >= 0, the
    //    root of the capped law is mu_max.
    //  - Stop: from a right start the error after a Newton step is <= step^2 / (2a) (h''/h' <= 1/a);
    //    a step with step^2 <= 2e-16 a mu leaves mu within 1e-16 relative of the root, and w is
    //    taken to second order at the new mu (w'' = w/a^2).
    //  - The contact's force is |F| = fn mu (to round-off of mu in every regime; Ftr - kdt w would
    //    carry the round-off of Ftr when nearly all of it slips off). w is the law's at mu (relative
    //    round-off ~eps (1 + mu/a)) or from the balance (eps Ftr/(kdt w)), whichever is the more
    //    accurate; either way Ftr - kdt w = fn mu to ~eps Ftr.
    //  - mu_w = 0 (e^lnC below the double range: B/A >> 1 and a young state): mu is 0 to double
    //    precision and w = w_all.
    // kappa > 0: the first solve of a contact-step (contact_step()), which may stop early where
    // step^2 kappa C e^-lnC <= 2e-16 a mu (dc + w tc)^2 (and x = w dt/(dc + w tc) < 1e-3, and
    // step^2 <= 2e-10 a mu): the Slip is then loose
    inline Slip solve(const Load & ld, const Scale & sc, const double mu_guess, Anchor & an,
                      const double kappa = 0.0, const double dt = 0.0) const
    {
        Slip s = { 0.0, 0.0, -1.0, -1.0, 0, 0, false };
        if (!(ld.Ftr > 0.0)) return s;
        if (frictionless || !(ld.fn > 0.0)) { s.w = ld.w_all; return s; }
        const double Ftr = ld.Ftr, fn = ld.fn, kdt = ld.kdt;
        double hi = ld.mu_all < mu_max ? ld.mu_all : mu_max;
        bool bounded = false;   // hi <= mu_w
        double m = mu_guess > 0.0 && mu_guess < hi ? mu_guess : hi;
        for (int it = 1; it <= 100; it++)
        {
            double w, dw, S, C;
            s.calls += speed(m, sc, an, w, dw, S, C);
            s.iterations = it;
            if (!(w <= ld.w_all) && !bounded)
            {
                // right of mu_w (or w out of range): restart from the all-slip bound
                bounded = true;
                const double mu_w = mu_at_speed(ld.w_all, sc);
                s.calls += 1;
                if (mu_w < hi) hi = mu_w;
                if (!(hi > 0.0)) { s.w = ld.w_all; return s; }
                if (m > hi) { m = hi; continue; }
            }
            const double h = Ftr - fn * m - kdt * w;
            if (h >= 0.0 && m >= mu_max)
            {
                s.mu = mu_max;
                s.w = (Ftr - fn * mu_max) * ld.inv_kdt;
                return s;
            }
            double mn = m + h / (fn + kdt * dw);
            if (mn > hi) mn = hi;
            if (!(mn > 0.0)) mn = 0.0;
            const double step = mn - m;
            const double s2 = step * step, tol = 2e-16 * a * m;
            bool loose = false;
            if (kappa > 0.0 && S >= 0.0 && s2 <= 1e6 * tol)
            {
                const double dw_ = dc + w * tc;
                loose = w * dt < 1e-3 * dw_ && s2 * kappa * C * sc.eL <= tol * dw_ * dw_;
            }
            if (s2 <= tol || loose || it == 100)
            {
                s.loose = loose && !(s2 <= tol);
                s.mu = mn;
                const double t = step * inv_a;
                if (S >= 0.0)
                {
                    const double t2 = 0.5 * t * t, t3 = t2 * t * (1.0 / 3.0);
                    s.S = S + t * C + t2 * S + t3 * C;
                    s.C = C + t * S + t2 * C + t3 * S;
                }
                const double wl = w + step * (dw + 0.5 * step * w * inv_a * inv_a);
                s.w = kdt * wl * (mn + a) < a * Ftr ? wl : (Ftr - fn * mn) * ld.inv_kdt;
                break;
            }
            m = mn;
        }
        if (!(s.w > 0.0)) s.w = 0.0;
        if (s.w > ld.w_all) s.w = ld.w_all;
        return s;
    }

    // the same from lnC alone (tests and one-off calls)
    inline Slip solve(const double Ftr, const double fn, const double kdt, const double lnC,
                      const double mu_guess) const
    {
        Scale sc; sc.lnC = lnC; sc.eL = std::exp(-lnC); sc.direct = sc.eL > 1e-300 && sc.eL < 1e300;
        Anchor an;
        return solve(Load(Ftr, fn, kdt), sc, mu_guess, an);
    }

    // One contact-step: the slip speed w, mu and the state the step ends in. theta_old = 0: a new
    // contact (state at steady state of max(vrel, v_init)); vrel = |relative tangential velocity|;
    // F_last = the contact's |F| at the end of its last step (the solve starts from F_last/fn).
    // w and theta(w) by fixed point from w = vrel: theta moves by ~ w dt/(dc + w tc) per step, so
    // the second solve (at theta(w1)) changes w by O(dt/dc) relative and a third is not needed; it
    // is skipped when theta(w1) = theta(vrel) to 1e-12 relative (mu by < b 1e-12). The stored state
    // is theta stepped at the final w (mu used theta(w1)). Fn = 0 (fn -> 0+): mu = 0, w = Ftr/kdt, and the state steps at that w (a new
    // contact stays new until it carries a normal force). calls: transcendental calls of the
    // solves and the scales (step() makes none below x = 1e-3, where the campaign's steps are)
    struct Step { double mu, w, theta; int iterations, calls; };
    // without a carry (tests, one-off calls): a step that starts from nothing carried
    inline Step contact_step(const double theta_old, const double vrel, const double Ftr, const double fn,
                             const double kdt, const double dt, const double F_last) const
    {
        double cy[CARRY_N] = { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
        return contact_step(theta_old, vrel, Ftr, fn, kdt, dt, F_last, cy);
    }
    // cy: the contact's carry (CARRY_N doubles of its history, above), read and updated.
    //  - The first solve starts at Chebyshev's step (Newton's with the curvature) from the last
    //    step's root mu_l, with the sinh and cosh of mu_l/a carried (no series: the root moves by
    //    ~|dmu| per step, the start is then off by ~|dmu|^3/a^2); else at F_last/fn.
    //  - Its tolerance: mu1 matters only through theta2 = theta(w1), which moves with w1 by
    //    |dtheta2/dw| = dt dc (theta_old + tc)/(dc + w tc)^2 (x < 1e-3, to a relative x), so an error
    //    e1 of mu1 moves mu2 by <= b |dln theta2| = K e1, K = (b/a) dt dc (theta_old + tc) C e^-lnC /
    //    (theta2 (dc + w tc)^2) (C = cosh(mu/a), dw/dmu = C e^-lnC/a); the first solve may stop at
    //    an error 1e-16 mu / (4K) (at most 1e-10 mu), kappa below = 4 K (dc + w tc)^2 / C e^-lnC.
    //    The second step then always runs (from the first root to the root at theta2, which is theta1
    //    when theta2 = theta1 to 1e-12), to 1e-14 mu as before.
    ICESHEAR_RS_INLINE Step contact_step(const double theta_old, const double vrel, const double Ftr, const double fn,
                             const double kdt, const double dt, const double F_last, double * const cy) const
    {
        Step r = { 0.0, 0.0, theta_old, 0, 0 };
        const bool fresh = !(theta_old > 0.0);
        if (frictionless || !(fn > 0.0))
        {
            r.w = Ftr > 0.0 ? Ftr / kdt : 0.0;
            if (!frictionless && !fresh) r.theta = step(theta_old, r.w, dt);
            return r;
        }
        const Load ld(Ftr, fn, kdt);
        const double theta1 = fresh ? theta_init(vrel) : step(theta_old, vrel, dt);
        const Scale sc1 = scale_near(theta1, cy, r.calls);
        Anchor an(cy);
        double guess = F_last * ld.inv_fn;
        Slip sl;
        bool first = false;
        if (cy[CY_CL] >= 1.0 && sc1.direct)
        {
            // Chebyshev's step (Newton's with the curvature h'' = -kdt w/a^2): off by ~|dmu|^3/a^2
            const double kS = kdt * sc1.eL, m0 = cy[CY_MU], D = fn + kS * cy[CY_CL] * inv_a;
            const double dN = (Ftr - fn * m0 - kS * cy[CY_SL]) / D;
            guess = m0 + dN * (1.0 - 0.5 * kS * cy[CY_SL] * inv_a * inv_a * dN / D);
            // the usual step (sliding or creeping, the iterates within the anchor's reach): solve()'s
            // iterations, inlined, while they need no exponential and meet none of its bounds (else
            // solve() from the last iterate, right of the root after any Newton step)
            const double hi = ld.mu_all < mu_max ? ld.mu_all : mu_max;
            double m = guess;
            for (int it = 1; it <= 4 && !fresh && m > 0.0 && m < hi; it++)
            {
                double Sg, Cg;
                if (!sinh_cosh_near(m * inv_a, an, Sg, Cg)) break;
                const double w = Sg * sc1.eL, dw = Cg * sc1.eL * inv_a;
                if (!(w <= ld.w_all)) break;
                double mn = m + (Ftr - fn * m - kdt * w) / (fn + kdt * dw);
                if (mn > hi) mn = hi;
                if (!(mn > 0.0)) mn = 0.0;
                const double step_ = mn - m, s2 = step_ * step_, tol = 2e-16 * a * m;
                bool loose = false;
                if (!(s2 <= tol) && s2 <= 1e6 * tol)
                {
                    // the first solve's tolerance (above), with kappa theta1 = 4 (b/a) dt dc (theta_old + tc)
                    const double dw_ = dc + w * tc, kt1 = kappa_c * dt * (theta_old + tc);
                    loose = w * dt < 1e-3 * dw_ && s2 * kt1 * Cg * sc1.eL <= tol * dw_ * dw_ * theta1;
                }
                if (s2 <= tol || loose)
                {
                    // sinh, cosh at mn: to t^3 (a loose stop: |t| < 1e-5), t^2 (a strict one: t^2 < 2e-16 z)
                    const double tt = step_ * inv_a, t2 = 0.5 * tt * tt, t3 = loose ? t2 * tt * (1.0 / 3.0) : 0.0;
                    sl.mu = mn; sl.loose = loose; sl.iterations = it; sl.calls = 0;
                    sl.S = Sg + tt * Cg + t2 * Sg + t3 * Cg;
                    sl.C = Cg + tt * Sg + t2 * Cg + t3 * Sg;
                    const double wl = w + step_ * (dw + 0.5 * step_ * w * inv_a * inv_a);
                    sl.w = kdt * wl * (mn + a) < a * Ftr ? wl : (Ftr - fn * mn) * ld.inv_kdt;
                    if (!(sl.w > 0.0)) sl.w = 0.0;
                    if (sl.w > ld.w_all) sl.w = ld.w_all;
                    first = true;
                    break;
                }
                m = guess = mn;
            }
        }
        // (kappa: the first solve's tolerance, above; a fresh contact has no second step)
        if (!first) sl = solve(ld, sc1, guess, an, fresh ? 0.0 : kappa_c * dt * (theta_old + tc) / theta1, dt);
        r.iterations = sl.iterations;
        r.calls += sl.calls;
        double theta = theta1, S = sl.S, C = sl.C;
        if (!fresh)
        {
            theta = step(theta_old, sl.w, dt);
            const bool moved = std::fabs(theta - theta1) > 1e-12 * theta1;
            if (moved || sl.loose)
            {
                const double w1 = sl.w;
                const Scale sc2 = moved ? rescale(sc1, theta1, theta, r.calls) : sc1;
                // the second step starts at the first root mu1, whose sinh and cosh the first
                // solve left: h2(mu1) = -kdt w1 (e^-lnC2/e^-lnC1 - 1) + h1(mu1) is small (|mu2 - mu1|
                // <= a |lnC2 - lnC1| + the first solve's error), so one Newton step, with error <=
                // step^2/(2a), is the root to 1e-14 mu when step^2 <= 2e-14 a mu1; else the full
                // solve from there
                // (up to 3 such steps; sinh and cosh below mu/a = 0.5 by their series, above by Taylor
                // about mu1 to t^4 while |t| = |mu - mu1|/a < 1e-4: relative t^5/120 C/S < 3e-22,
                // as S/C = tanh >= 0.46 there, to t^2 below |t| = 1e-6)
                bool done = false;
                if (sl.S >= 0.0 && sc2.direct && sl.mu < mu_max)
                {
                    const double kS = ld.kdt * sc2.eL, mu1 = sl.mu, S1 = sl.S, C1 = sl.C;
                    double m = mu1, Sm = S1, Cm = C1;
                    for (int k = 0; k < 3; k++)
                    {
                        const double d = (Ftr - fn * m - kS * Sm) / (fn + kS * Cm * inv_a);
                        const double mu2 = m + d, t = (mu2 - mu1) * inv_a;
                        if (!(mu2 > 0.0 && mu2 <= ld.mu_all && mu2 <= mu_max)) break;
                        const double t2 = 0.5 * t * t;
                        if (mu2 * inv_a < 0.5) sinh_cosh_near(mu2 * inv_a, an, Sm, Cm);
                        else if (!(std::fabs(t) < 1e-4)) break;
                        else if (std::fabs(t) < 1e-6)
                        {
                            Sm = S1 + t * C1 + t2 * S1;
                            Cm = C1 + t * S1 + t2 * C1;
                        }
                        else
                        {
                            const double t3 = t2 * t * (1.0 / 3.0), t4 = 0.25 * t3 * t;
                            Sm = S1 + t * C1 + t2 * S1 + t3 * C1 + t4 * S1;
                            Cm = C1 + t * S1 + t2 * C1 + t3 * S1 + t4 * C1;
                        }
                        r.iterations += 1;
                        const bool conv = d * d <= 2e-14 * a * m;
                        m = mu2;
                        if (conv)
                        {
                            S = Sm; C = Cm;
                            const double w2 = S * sc2.eL;
                            sl.w = kdt * w2 * (mu2 + a) < a * Ftr ? w2 : (Ftr - fn * mu2) * ld.inv_kdt;
                            if (!(sl.w > 0.0)) sl.w = 0.0;
                            if (sl.w > ld.w_all) sl.w = ld.w_all;
                            sl.mu = mu2;
                            done = true;
                            break;
                        }
                    }
                }
                if (!done)
                {
                    sl = solve(ld, sc2, sl.mu, an);
                    S = sl.S; C = sl.C;
                    r.iterations += sl.iterations;
                    r.calls += sl.calls;
                }
                if (sl.w != w1) theta = step(theta_old, sl.w, dt);
            }
        }
        an.store(cy);
        cy[CY_MU] = sl.mu; cy[CY_SL] = S; cy[CY_CL] = S >= 0.0 ? C : 0.0;
        r.mu = sl.mu; r.w = sl.w; r.theta = theta;
        return r;
    }

    // the unregularised log form (reference for tests and docs; -inf at v = 0)
    inline double mu_log(const double v, const double theta) const
    {
        return mu0 + a * std::log(v / v0) + b * std::log(v0_over_dc * theta);
    }

    inline double theta_ss(const double v) const { return dc / v; }

    // state of a new contact whose first slip speed is v
    inline double theta_init(const double v) const { return dc / (v > v_init ? v : v_init); }

    // exact update of theta over dt at constant slip speed v:
    //   theta + x P(x) (dc/v - theta),  x = v dt/(dc + v tc),  x P(x) = 1 - e^-x;
    // for x < 1e-3 (every step of the campaign's slip-time law: x <= dt/tc) P by its series
    // (relative error < 5e-17), written with x (dc/v - theta) = dt (dc - v theta)/(dc + v tc),
    // finite at v -> 0
    ICESHEAR_RS_INLINE double step(const double theta, const double v, const double dt) const
    {
        const double dti = dt / (dc + v * tc), x = v * dti;
        // to x^2 below x = 1e-5 (relative x^3/24 < 5e-17), to x^5 below 1e-3
        if (x < 1e-5) return theta + (dc - v * theta) * dti * (1.0 + x * (-0.5 + x * (1.0 / 6.0)));
        if (x < 1e-3)
            return theta + (dc - v * theta) * dti
                           * (1.0 + x * (-0.5 + x * (1.0 / 6.0 + x * (-1.0 / 24.0 + x * (1.0 / 120.0 - x / 720.0)))));
        if (x < 1.0) return theta - std::expm1(-x) * (dc / v - theta);
        // the state forgets theta: the sum of two positive parts (theta - (theta - dc/v) cancels)
        const double e = std::exp(-x);
        return theta * e + dc / v * (1.0 - e);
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
