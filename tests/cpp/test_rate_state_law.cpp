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

// Unit test of src_contact_model/rate_state_law.h alone against closed forms written here
// from the equations (docs/commands/tangential_model_rate_state.md).
// Prints "N passed, M failed" and exits non-zero on any failure.
#include "rate_state_law.h"
#include <cmath>
#include <cstdio>
#include <algorithm>

static int passed = 0, failed = 0;

static void check(bool ok, const char *what, double got, double want)
{
    if (ok) passed++;
    else { failed++; std::printf("FAIL %s: got %.17g want %.17g\n", what, got, want); }
}

static bool rel(double got, double want, double tol) { return std::fabs(got - want) <= tol * std::fabs(want); }

// ---- the reference: solve(), step() and the engine's two passes as they were at af7c740 (before
// issue 27 section 4), kept verbatim but for L. in front of the law's members ----
namespace Old {
typedef Iceshear::RateStateLaw Law;
struct Slip { double mu, w; int iterations; };
static double speed_of_mu(const Law & L, const double m, const double lnC)
{
    const double z = m * L.inv_a;
    const double ls = z > 20.0 ? z - 0.69314718055994531 : std::log(std::sinh(z));
    return std::exp(std::min(ls - lnC, 700.0));
}
static Slip solve(const Law & L, const double Ftr, const double fn, const double kdt, const double lnC,
                  const double mu_guess)
{
    const double a = L.a, mu_max = L.mu_max, inv_a = L.inv_a;
    Slip s = { 0.0, 0.0, 0 };
    if (!(Ftr > 0.0)) return s;
    if (L.frictionless || !(fn > 0.0)) { s.w = Ftr / kdt; return s; }
    const double w_all = Ftr / kdt;
    const double mu_all = Ftr / fn;
    if (mu_all >= mu_max && Ftr - kdt * speed_of_mu(L, mu_max, lnC) >= fn * mu_max)
    {
        s.mu = mu_max;
        s.w = (Ftr - fn * mu_max) / kdt;
        return s;
    }
    const double lx_all = std::log(w_all) + lnC;
    const double mu_w = lx_all > 18.5 ? a * (0.69314718055994531 + lx_all) : a * std::asinh(std::exp(lx_all));
    double m = std::min(std::min(mu_all, mu_w), mu_max);
    const double eL = std::exp(-lnC);
    const bool direct = eL > 0.0 && eL < 1e300 && m * inv_a < 700.0;
    if (mu_guess > 0.0 && mu_guess < m && Ftr - fn * mu_guess - kdt * speed_of_mu(L, mu_guess, lnC) < 0.0)
        m = mu_guess;
    double w = 0.0;
    for (int it = 1; it <= 200; it++)
    {
        const double z = m * inv_a;
        double dw;
        if (direct)
        {
            const double em = std::expm1(z), E = em + 1.0;
            const double inv2E = 0.5 / E;
            w = em * (em + 2.0) * inv2E * eL;
            dw = (em * (em + 2.0) + 2.0) * inv2E * eL * inv_a;
        }
        else
        {
            w = speed_of_mu(L, m, lnC);
            const double lc = z > 20.0 ? z - 0.69314718055994531 : std::log(std::cosh(z));
            dw = std::exp(std::min(lc - lnC, 700.0)) * inv_a;
        }
        const double h = Ftr - fn * m - kdt * w;
        const double hp = -fn - kdt * dw;
        double mn = m - h / hp;
        if (!(mn > 0.0)) mn = 0.0;
        s.iterations = it;
        if (!(mn < m) || m - mn <= 1e-15 * m) { m = mn < m ? mn : m; break; }
        m = mn;
    }
    s.mu = m;
    s.w = w;
    if (!(s.w > 0.0)) s.w = 0.0;
    if (s.w > w_all) s.w = w_all;
    return s;
}
// tangential_model_rate_state.h at af7c740 for fn > 0: returns the solve and the stored theta.
// With the law's step() of now (the same update, to round-off, but for x = v dt/(dc + v tc) >= 1,
// where af7c740's theta - expm1(-x) (dc/v - theta) lost up to ulp(theta_old)/theta), so that the
// comparison is of the solve
static Slip contact_step(const Law & L, const double theta_old, const double vrel, const double Ftr,
                         const double fn, const double kdt, const double dt, double & theta_stored)
{
    const bool fresh = !(theta_old > 0.0);
    double theta = fresh ? L.theta_init(vrel) : L.step(theta_old, vrel, dt);
    double lnC = L.ln_scale(theta);
    Slip sl = solve(L, Ftr, fn, kdt, lnC, L.mu_of_lx(std::log(vrel) + lnC));
    if (!fresh)
    {
        const double theta_w = L.step(theta_old, sl.w, dt);
        if (std::fabs(theta_w - theta) > 1e-12 * theta)
        {
            theta = theta_w;
            lnC = L.ln_scale(theta);
            sl = solve(L, Ftr, fn, kdt, lnC, sl.mu);
        }
    }
    theta_stored = theta;
    return sl;
}
}

// ---- the reference of issue 27 section 4's second part: RateStateLaw as it was at 31ea499 (the ~3-call
// solve, state recomputed from theta every step), verbatim; the law of now must give its forces to 1e-12 ----
namespace Ref31ea499 {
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

    // sinh and cosh of mu/a at the last point where they were formed from an exponential: near it
    // (|dz| <= lim = min(0.05, z/4): no cancellation) sinh and cosh of z + dz follow by the addition
    // theorem with series of sinh dz, cosh dz to dz^9 / 9! (relative 3e-20), so the Newton steps
    // after the first and the state's second solve cost no transcendental call
    struct Anchor
    {
        double z, S, C, lim;
        Anchor() : z(0), S(0), C(1), lim(-1) {}
    };

    // the law's (uncapped) slip speed w = sinh(mu/a) e^-lnC at mu = m and w' = dw/dmu (w'' is
    // w/a^2); returns the number of transcendental calls. Direct while e^-lnC and e^(m/a) are in
    // double range, else in log space (a < ~mu/700 or lnC beyond +-690: rare states)
    inline int speed(const double m, const Scale & sc, Anchor & an, double & w, double & dw,
                     double & S, double & C) const
    {
        const double z = m * inv_a;
        if (sc.direct && z < 700.0)
        {
            const double dz = z - an.z;
            int calls = 0;
            if (std::fabs(dz) <= an.lim)
            {
                const double t = dz * dz;
                const double ch = 1.0 + t * (0.5 + t * (1.0 / 24.0 + t * (1.0 / 720.0 + t * (1.0 / 40320.0))));
                const double sh = dz * (1.0 + t * (1.0 / 6.0 + t * (1.0 / 120.0 + t * (1.0 / 5040.0 + t * (1.0 / 362880.0)))));
                S = an.S * ch + an.C * sh;
                C = an.C * ch + an.S * sh;
            }
            else
            {
                // sinh and cosh from one exponential: expm1 below z = 0.5 (sinh's cancellation),
                // exp above (em = E - 1 then loses at most coth(0.5) ~ 2 ulp, and exp is the cheaper
                // call); em/(2E) <= 1/2 first, so no product overflows for z < 700
                const double em = z < 0.5 ? std::expm1(z) : std::exp(z) - 1.0, inv2E = 0.5 / (em + 1.0);
                S = (em * inv2E) * (em + 2.0);
                C = S + 2.0 * inv2E;
                an.z = z; an.S = S; an.C = C; an.lim = 0.25 * z < 0.05 ? 0.25 * z : 0.05;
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
    struct Slip { double mu, w, S, C; int iterations, calls; };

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
    inline Slip solve(const Load & ld, const Scale & sc, const double mu_guess, Anchor & an) const
    {
        Slip s = { 0.0, 0.0, -1.0, -1.0, 0, 0 };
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
            if (step * step <= 2e-16 * a * m || it == 100)
            {
                s.mu = mn;
                const double t = step * inv_a;
                if (S >= 0.0) { s.S = S + t * (C + 0.5 * t * S); s.C = C + t * (S + 0.5 * t * C); }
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
    inline Step contact_step(const double theta_old, const double vrel, const double Ftr, const double fn,
                             const double kdt, const double dt, const double F_last) const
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
        const Scale sc1 = scale(theta1);
        Anchor an;
        Slip sl = solve(ld, sc1, F_last * ld.inv_fn, an);
        r.iterations = sl.iterations;
        r.calls = sl.calls + 2;
        double theta = theta1;
        if (!fresh)
        {
            theta = step(theta_old, sl.w, dt);
            if (std::fabs(theta - theta1) > 1e-12 * theta1)
            {
                const double w1 = sl.w;
                const Scale sc2 = rescale(sc1, theta1, theta, r.calls);
                // the second solve starts at the first root mu1, whose sinh and cosh the first
                // solve left: h2(mu1) = -kdt w1 (e^-lnC2/e^-lnC1 - 1) is small (|mu2 - mu1| <=
                // a |lnC2 - lnC1|), so one Newton step, with error <= step^2/(2a), is the root to
                // 1e-14 mu when step^2 <= 2e-14 a mu1; else the full solve from there
                bool done = false;
                if (sl.S >= 0.0 && sc2.direct && sl.mu < mu_max)
                {
                    const double kS = ld.kdt * sc2.eL;
                    const double d = (Ftr - fn * sl.mu - kS * sl.S) / (fn + kS * sl.C * inv_a);
                    const double mu2 = sl.mu + d;
                    if (d * d <= 2e-14 * a * sl.mu && mu2 > 0.0 && mu2 <= ld.mu_all && mu2 <= mu_max)
                    {
                        const double t = d * inv_a;
                        const double w2 = (sl.S + t * (sl.C + 0.5 * t * sl.S)) * sc2.eL;
                        sl.w = kdt * w2 * (mu2 + a) < a * Ftr ? w2 : (Ftr - fn * mu2) * ld.inv_kdt;
                        if (!(sl.w > 0.0)) sl.w = 0.0;
                        if (sl.w > ld.w_all) sl.w = ld.w_all;
                        sl.mu = mu2;
                        r.iterations += 1;
                        done = true;
                    }
                }
                if (!done)
                {
                    sl = solve(ld, sc2, sl.mu, an);
                    r.iterations += sl.iterations;
                    r.calls += sl.calls;
                }
                if (sl.w != w1) theta = step(theta_old, sl.w, dt);
            }
        }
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
    inline double step(const double theta, const double v, const double dt) const
    {
        const double inv_denom = 1.0 / (dc + v * tc);
        const double x = v * dt * inv_denom;
        if (x < 1e-3)
        {
            // to x^2 below x = 1e-5 (relative x^3/24 < 5e-17), to x^5 above
            const double P = x < 1e-5 ? 1.0 + x * (-0.5 + x * (1.0 / 6.0))
                                      : 1.0 + x * (-0.5 + x * (1.0 / 6.0 + x * (-1.0 / 24.0 + x * (1.0 / 120.0 - x / 720.0))));
            return theta + (dc - v * theta) * dt * inv_denom * P;
        }
        if (x < 1.0) return theta - std::expm1(-x) * (dc / v - theta);
        // the state forgets theta: the sum of two positive parts (theta - (theta - dc/v) cancels)
        const double e = std::exp(-x);
        return theta * e + dc / v * (1.0 - e);
    }
};
} // namespace Ref31ea499

// a reproducible uniform deviate in [0, 1) (splitmix64), and log-uniform draws
static unsigned long long rng_state = 0x2701u;
static double uniform()
{
    unsigned long long z = (rng_state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (z >> 11) * (1.0 / 9007199254740992.0);
}
static double log_uniform(double lo, double hi) { return lo * std::pow(hi / lo, uniform()); }

// |mu - min(a asinh(w e^lnC), mu_max)| relative to mu, in log space where w e^lnC leaves the range
static double law_residual(const Iceshear::RateStateLaw & L, double mu, double w, double lnC)
{
    if (!(w > 0.0)) return mu == 0.0 ? 0.0 : 1.0;
    const double eL = std::exp(-lnC);   // the law as the solve sees it (eL carries eps |lnC|)
    if (eL > 1e-300 && eL < 1e300 && w / eL < 1e300) return std::fabs(std::min(L.a * std::asinh(w / eL), L.mu_max) - mu) / (mu > 0.0 ? mu : 1e-300);
    const double lx = std::log(w) + lnC;
    double m = lx > 18.5 ? L.a * (0.69314718055994531 + lx) : L.a * std::asinh(std::exp(lx));
    if (m > L.mu_max) m = L.mu_max;
    return std::fabs(m - mu) / (mu > 0.0 ? mu : 1e-300);
}

// the root of h(mu) = Ftr - fn mu - kdt sinh(mu/a) e^-lnC, capped at mu_max, by bisection in long
// double (e^-lnC formed in double, as the solve sees it); for eL in double range
static long double root_ld(const Iceshear::RateStateLaw & L, double F, double fn, double kdt, double lnC)
{
    const long double eL = std::exp(-lnC);
    long double lo = 0.0L, hi = std::min((long double)F / fn, (long double)L.mu_max);
    if (F - fn * hi - kdt * std::sinh(hi / (long double)L.a) * eL >= 0.0L) return hi;
    for (int q = 0; q < 200; q++) {
        const long double mid = 0.5L * (lo + hi);
        if (F - fn * mid - kdt * std::sinh(mid / (long double)L.a) * eL > 0.0L) lo = mid; else hi = mid;
    }
    return 0.5L * (lo + hi);
}

// theta after dt at constant v, in long double: theta + (1 - e^-x)/x dt (dc - v theta)/(dc + v tc),
// for x >= 1 theta e^-x + dc/v (1 - e^-x) (no cancellation)
static double exact_step(const Iceshear::RateStateLaw & L, double theta, double v, double dt)
{
    const long double denom = (long double)L.dc + (long double)v * L.tc;
    const long double x = (long double)v * dt / denom;
    if (x >= 1.0L) { const long double e = std::exp(-x); return (double)(theta * e + (long double)L.dc / v * (1.0L - e)); }
    const long double P = x > 0.0L ? -std::expm1(-x) / x : 1.0L;
    return (double)(theta + P * dt * ((long double)L.dc - (long double)v * theta) / denom);
}

int main()
{
    const double mu0 = 0.872, A = 0.310, B = 0.382, V0 = 1e-3, Dc = 1e-5, tc = 10.0;
    const Iceshear::RateStateLaw aging(mu0, A, B, V0, Dc, tc, 0, 1e300, 1e-6);
    const Iceshear::RateStateLaw slipt(mu0, A, B, V0, Dc, tc, 1, 1e300, 1e-6);
    char what[160];

    // aging law ignores tc
    check(aging.tc == 0.0 && slipt.tc == tc, "law switch sets tc", aging.tc, 0.0);

    // steady state: regularised a asinh(exp(mu_log/a)/2), within a exp(-2 mu/a) of the log form
    const double speeds[] = {1e-7, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0};
    for (double v : speeds) {
        const double th = aging.theta_ss(v);
        const double mlog = mu0 + (A - B) * std::log(v / V0);
        const double mreg = A * std::asinh(0.5 * std::exp(mlog / A));
        std::snprintf(what, sizeof what, "mu_ss(%g) regularised", v);
        check(rel(aging.mu(v, th), mreg, 1e-12), what, aging.mu(v, th), mreg);
        std::snprintf(what, sizeof what, "mu_log(%g) = mu0 + (a-b) ln(v/v0)", v);
        check(rel(aging.mu_log(v, th), mlog, 1e-12), what, aging.mu_log(v, th), mlog);
        // asinh(y) - ln(2y) = ln((1 + sqrt(1 + 1/y^2))/2) <= 1/(4y^2) = exp(-2 mlog/a)
        std::snprintf(what, sizeof what, "regularisation error at %g", v);
        check(aging.mu(v, th) - mlog >= 0.0 && aging.mu(v, th) - mlog <= A * std::exp(-2 * mlog / A) * (1 + 1e-9),
              what, aging.mu(v, th) - mlog, A * std::exp(-2 * mlog / A));
    }

    // regularisation at v -> 0: mu(0) = 0, finite and non-negative everywhere, monotone in v
    check(aging.mu(0.0, 1.0) == 0.0, "mu(0) = 0", aging.mu(0.0, 1.0), 0.0);
    double prev = -1.0;
    bool mono = true, finite = true;
    for (int k = -300; k <= 10; k++) {
        const double m = aging.mu(std::pow(10.0, k), 1e-3);
        if (!(m >= 0.0) || !std::isfinite(m)) finite = false;
        if (m < prev) mono = false;
        prev = m;
    }
    check(finite, "mu finite and >= 0 for v in 1e-300..1e10", prev, 0.0);
    check(mono, "mu monotone in v", prev, 0.0);
    // small v: linear, slope a exp(psi/a) / (2 v0)
    {
        const double th = 1e-2, v = 1e-15;
        const double psi = mu0 + B * std::log(V0 * th / Dc);
        const double lin = A * v / (2 * V0) * std::exp(psi / A);
        check(rel(aging.mu(v, th), lin, 1e-9), "linear at v -> 0", aging.mu(v, th), lin);
    }
    // cap
    const Iceshear::RateStateLaw capped(mu0, A, B, V0, Dc, tc, 0, 1.5, 1e-6);
    check(capped.mu(1e3, 1e6) == 1.5, "mu capped at mu_max", capped.mu(1e3, 1e6), 1.5);
    check(capped.mu(1e-3, Dc / 1e-3) == aging.mu(1e-3, Dc / 1e-3), "cap inactive below", capped.mu(1e-3, Dc / 1e-3), aging.mu(1e-3, Dc / 1e-3));
    // frictionless pair
    const Iceshear::RateStateLaw none(0, 0, 0, V0, Dc, tc, 0, 1.0, 1e-6);
    check(none.mu(1e-2, 1.0) == 0.0, "frictionless pair", none.mu(1e-2, 1.0), 0.0);

    // evolution: exact exponential at constant v; many small steps == one big step == closed form
    for (int l = 0; l < 2; l++) {
        const Iceshear::RateStateLaw & law = l ? slipt : aging;
        const double v = 2e-3, th0 = Dc / 1e-4, T = 3.0 * (law.tc + Dc / v);
        const double tss = Dc / v, tau = law.tc + Dc / v;
        const double want = tss + (th0 - tss) * std::exp(-T / tau);
        double th = th0;
        const int n = 100000;
        for (int k = 0; k < n; k++) th = law.step(th, v, T / n);
        std::snprintf(what, sizeof what, "%s: 1e5 steps = closed form", l ? "slip-time" : "aging");
        check(rel(th, want, 1e-9), what, th, want);
        std::snprintf(what, sizeof what, "%s: one step = closed form", l ? "slip-time" : "aging");
        check(rel(law.step(th0, v, T), want, 1e-12), what, law.step(th0, v, T), want);
        // steady state is a fixed point
        std::snprintf(what, sizeof what, "%s: steady state fixed", l ? "slip-time" : "aging");
        check(rel(law.step(tss, v, 0.1), tss, 1e-12), what, law.step(tss, v, 0.1), tss);
    }
    // relaxation time: aging Dc/v, slip-time tc + Dc/v (-> tc for v tc >> Dc)
    {
        const double v = 1e-2, th0 = 1.0;
        const double t1 = aging.step(th0, v, Dc / v), t2 = slipt.step(th0, v, tc + Dc / v);
        const double e1 = Dc / v + (th0 - Dc / v) / M_E;
        check(rel(t1, e1, 1e-12), "aging: 1/e after Dc/v", t1, e1);
        check(rel(t2, e1, 1e-12), "slip-time: 1/e after tc + Dc/v", t2, e1);
    }
    // hold (v = 0): theta grows as t for both laws (aging: static friction + b ln t)
    check(aging.step(0.5, 0.0, 2.0) == 2.5, "aging hold theta += t", aging.step(0.5, 0.0, 2.0), 2.5);
    check(slipt.step(0.5, 0.0, 2.0) == 2.5, "slip-time hold theta += t", slipt.step(0.5, 0.0, 2.0), 2.5);
    {
        // static friction after hold th at reload speed v: log-form gain b ln((theta1 + th)/theta1)
        const double v = 1e-3, th1 = Dc / v;
        const double m1 = aging.mu_log(v, aging.step(th1, 0.0, 10.0));
        const double m2 = aging.mu_log(v, aging.step(th1, 0.0, 100.0));
        check(rel(m2 - m1, B * std::log((th1 + 100.0) / (th1 + 10.0)), 1e-12), "hold gain b ln t", m2 - m1,
              B * std::log((th1 + 100.0) / (th1 + 10.0)));
    }
    // direct effect of a velocity step at fixed state: a ln(v2/v1) (log form)
    {
        const double th = Dc / 1e-3;
        const double d = aging.mu_log(1e-2, th) - aging.mu_log(1e-3, th);
        check(rel(d, A * std::log(10.0), 1e-12), "direct jump a ln(v2/v1)", d, A * std::log(10.0));
    }
    // initial state: steady state of max(v, v_init)
    check(rel(aging.theta_init(1e-2), Dc / 1e-2, 1e-15), "theta_init(1e-2)", aging.theta_init(1e-2), Dc / 1e-2);
    check(rel(aging.theta_init(0.0), Dc / 1e-6, 1e-15), "theta_init(0) floored", aging.theta_init(0.0), Dc / 1e-6);
    // tiny but positive speeds do not overflow the state update
    check(std::isfinite(aging.step(1.0, 1e-300, 1e-6)) && aging.step(1.0, 1e-300, 1e-6) > 1.0, "step at v = 1e-300", aging.step(1.0, 1e-300, 1e-6), 1.0);

    // no overflow for a < mu0/709 (exp(mu0/a) = inf in a direct evaluation): mu(0) = 0, and the
    // log form at steady state of v0 (mu0) within a exp(-2 mu0/a)
    {
        const Iceshear::RateStateLaw tiny(mu0, 1e-4, 1e-4, V0, Dc, tc, 0, 5.0, 1e-6);
        check(tiny.mu(0.0, 1.0) == 0.0, "a = 1e-4: mu(0) = 0", tiny.mu(0.0, 1.0), 0.0);
        check(tiny.mu(1e-30, Dc / V0) < 0.872, "a = 1e-4: mu(1e-30) below mu0", tiny.mu(1e-30, Dc / V0), 0.872);
        check(rel(tiny.mu(V0, Dc / V0), mu0, 1e-12), "a = 1e-4: mu(v0, dc/v0) = mu0", tiny.mu(V0, Dc / V0), mu0);
        const Iceshear::RateStateLaw::Slip s = tiny.solve(0.5, 1.0, 10.0, tiny.ln_scale(Dc / V0), 0.3);
        check(std::isfinite(s.mu) && s.mu <= 0.5 && s.w >= 0.0, "a = 1e-4: solve finite", s.mu, 0.5);
    }

    // implicit friction: Ftr - kdt w = fn mu(w), mu = a asinh(w e^lnC), for a range of loads,
    // states and stiffnesses; mu and w agree with the law to 1e-12 and the force balance to
    // 1e-12 Ftr (round-off of the Newton iterate, which stops at 1e-15 relative)
    {
        const double loads[] = {1e-6, 0.2, 0.8, 1.0, 1.03, 1.2, 3.0, 40.0};
        const double kdts[] = {1e-3, 16.0, 1e4};
        const double thetas[] = {1e-4, 1e-1, 1.0, 1e3};
        bool ok = true; int worst_it = 0;
        for (double F : loads) for (double kdt : kdts) for (double th : thetas) {
            const double lnC = aging.ln_scale(th);
            for (double guess : {0.0, 0.5, 1.0, 2.0}) {
                const Iceshear::RateStateLaw::Slip s = aging.solve(F, 1.0, kdt, lnC, guess);
                const double mu_w = s.w > 0.0 ? A * std::asinh(s.w * std::exp(lnC)) : 0.0;
                const double bal = F - kdt * s.w - 1.0 * s.mu;
                if (!(s.w >= 0.0) || !(std::fabs(mu_w - s.mu) <= 1e-12 * (s.mu + 1e-300) + 1e-15) ||
                    !(std::fabs(bal) <= 1e-12 * F)) {
                    ok = false;
                    std::printf("  solve F=%g kdt=%g th=%g guess=%g: mu=%.17g mu(w)=%.17g w=%g bal=%g\n",
                                F, kdt, th, guess, s.mu, mu_w, s.w, bal);
                }
                if (s.iterations > worst_it) worst_it = s.iterations;
            }
        }
        check(ok, "solve: force balance and law", 0, 0);
        check(worst_it <= 12, "solve: at most 12 Newton iterations (7 measured)", worst_it, 12);
        // steady sliding: the trial force of a contact slipping at v is Fn mu_ss(v) + kdt v
        for (double v : {1e-6, 1e-5, 1e-4, 1e-2}) {
            const double th = Dc / v, lnC = aging.ln_scale(th), kdt = 16.0;
            const double F = aging.mu(v, th) + kdt * v;
            const Iceshear::RateStateLaw::Slip s = aging.solve(F, 1.0, kdt, lnC, 0.5);
            std::snprintf(what, sizeof what, "solve: steady sliding at %g recovers v", v);
            check(rel(s.w, v, 1e-9), what, s.w, v);
        }
        // nothing to hold: no force; no normal force: all slips, no friction; the cap
        const Iceshear::RateStateLaw::Slip z = aging.solve(0.0, 1.0, 16.0, 0.0, 0.5);
        check(z.mu == 0.0 && z.w == 0.0, "solve: Ftr = 0", z.w, 0.0);
        const Iceshear::RateStateLaw::Slip f0 = aging.solve(2.0, 0.0, 16.0, 0.0, 0.5);
        check(f0.mu == 0.0 && rel(f0.w, 2.0 / 16.0, 1e-15), "solve: Fn = 0", f0.w, 2.0 / 16.0);
        const Iceshear::RateStateLaw::Slip c = capped.solve(1e4, 1.0, 16.0, capped.ln_scale(1.0), 0.5);
        check(c.mu == 1.5 && rel(c.w, (1e4 - 1.5) / 16.0, 1e-15), "solve: at the cap", c.w, (1e4 - 1.5) / 16.0);
    }

    // ---- issue 27 section 1: what a user's parameters reach ----
    // steady sliding at V0 for a small direct effect: theta = Dc/V0 (steady state of V0), so the law
    // gives mu_ss(V0) = A asinh(exp(mu0/A)/2) (= mu0 to A exp(-2 mu0/A): to round-off below A = 0.05);
    // a contact whose trial force is Fn mu_ss + kdt V0 must slip at V0 with that mu. Until issue 27
    // the direct path overflowed (em (em + 2)) above mu/A ~ 355: w = 0, mu = 0 for A <= 0.002.
    {
        const double As[] = {1e-4, 3e-4, 1e-3, 0.002, 0.00245, 0.003, 0.01, 0.05, 0.1, 0.31, 0.5};
        for (double mmax : {5.0, 1e300})
            for (double a_ : As) {
                const Iceshear::RateStateLaw L(mu0, a_, a_, V0, Dc, tc, 0, mmax, 1e-6);
                const double th = Dc / V0, lnC = L.ln_scale(th);
                const double mss = mu0 / a_ > 40.0 ? mu0 : a_ * std::asinh(0.5 * std::exp(mu0 / a_));
                for (double kdt : {16.0, 1e4}) for (double fn : {1e-3, 1.0, 1e3}) {
                    const double F = fn * mss + kdt * V0;
                    for (double guess : {0.0, 0.5 * mss, mss, 2.0 * mss}) {
                        const Iceshear::RateStateLaw::Slip s = L.solve(F, fn, kdt, lnC, guess);
                        std::snprintf(what, sizeof what, "steady at V0, A=%g mu_max=%g kdt=%g fn=%g g=%g: mu", a_, mmax, kdt, fn, guess);
                        check(rel(s.mu, mss, 1e-9), what, s.mu, mss);
                        // w: the law's speed at mu, d ln w / d mu = 1/A: 1e-9 A^-1 relative covers mu's tolerance
                        std::snprintf(what, sizeof what, "steady at V0, A=%g mu_max=%g kdt=%g fn=%g g=%g: w", a_, mmax, kdt, fn, guess);
                        check(rel(s.w, V0, 1e-9 + 1e-12 / a_), what, s.w, V0);
                        check(std::fabs(mss - mu0) <= a_ * std::exp(-2.0 * mu0 / a_) + 1e-15, "mu_ss(V0) = mu0 within the regularisation", mss, mu0);
                    }
                }
            }
        // the cap with a small A: a contact driven far past mu_max = 0.8 < mu0 (the law's speed at 0.8
        // is sinh(400) e^-lnC ~ e^-42 m/s) slips at the cap
        const Iceshear::RateStateLaw L(mu0, 0.002, 0.002, V0, Dc, tc, 0, 0.8, 1e-6);
        const Iceshear::RateStateLaw::Slip s = L.solve(100.0, 1.0, 16.0, L.ln_scale(Dc / V0), 0.5);
        check(s.mu == 0.8 && rel(s.w, (100.0 - 0.8) / 16.0, 1e-15), "A = 0.002: capped at mu_max", s.mu, 0.8);
        // absurd forces stay finite: Ftr = 1e300 with mu_max = 1e300
        const Iceshear::RateStateLaw H(mu0, 0.002, 0.002, V0, Dc, tc, 0, 1e300, 1e-6);
        for (double F : {1e-300, 1e-10, 1.0, 1e10, 1e300}) {
            const Iceshear::RateStateLaw::Slip t = H.solve(F, 1.0, 16.0, H.ln_scale(Dc / V0), 0.5);
            const double bal = F - 16.0 * t.w - t.mu;
            std::snprintf(what, sizeof what, "A = 0.002, mu_max = 1e300, Ftr = %g: finite and balanced", F);
            check(std::isfinite(t.mu) && std::isfinite(t.w) && t.w >= 0.0 && std::fabs(bal) <= 1e-12 * F, what, bal, 0.0);
        }
    }
    // underflow of e^lnC (B/A >> 1, a young state: lnC < -745): mu(w) ~ A w e^lnC is ~0 at any
    // speed the contact can reach, so the root is mu ~ 0, w = Ftr/kdt (all the force lets go).
    // Until issue 27 mu at the bound underflowed to 0 and the solve returned w = 0 (the contact kept
    // its whole trial force)
    {
        const Iceshear::RateStateLaw L(mu0, 0.01, 1.0, V0, Dc, tc, 0, 5.0, 1e-6);
        for (double th : {1e-9 * Dc / V0, 1e-6 * Dc / V0, 1e-4 * Dc / V0, 1e-3 * Dc / V0}) {
            const double lnC = L.ln_scale(th);
            for (double F : {1e-6, 1.0, 1e3}) for (double kdt : {1e-3, 16.0, 1e4}) {
                const Iceshear::RateStateLaw::Slip s = L.solve(F, 1.0, kdt, lnC, 0.5);
                // mu of the law at w, in log space (w e^lnC may be below the double range)
                const double lx = std::log(s.w) + lnC;
                const double mu_w = lx > 18.5 ? 0.01 * (0.69314718055994531 + lx) : 0.01 * std::asinh(std::exp(lx));
                const double bal = F - kdt * s.w - s.mu;
                std::snprintf(what, sizeof what, "young state lnC = %.4g, F = %g, kdt = %g: balance and law", lnC, F, kdt);
                check(s.w > 0.0 && std::fabs(bal) <= 1e-12 * F && std::fabs(mu_w - s.mu) <= 1e-12 * s.mu + 1e-300, what, s.w, F / kdt);
            }
        }
    }

    // ---- issue 27 section 4: the solve against the reference (af7c740), forces to 1e-12 ----
    // the force a contact exerts: |F| = fn mu now, Ftr - kdt w in the reference. Both solves converge
    // to the same root, so they agree to round-off: |dF| <= 1e-12 |F| + 1e-14 Ftr (1 + mu/a). The
    // second term is the reference's own error where nearly all of Ftr slips off (|F| << Ftr): its
    // Ftr - kdt w carries the round-off of Ftr, and it stops at a step of 1e-15 mu returning w of the
    // iterate before, off by up to kdt w'(mu) 1e-15 mu <= 1e-15 Ftr (mu/a) coth(mu/a); those cases
    // are checked against a long double root below
    {
        double worst = 0.0, worst31 = 0.0; int worst_it = 0, worst_calls = 0, n = 0;
        const double loads[] = {1e-6, 0.2, 0.8, 1.0, 1.03, 1.2, 3.0, 40.0};
        const double kdts[] = {1e-3, 16.0, 1e4};
        const double thetas[] = {1e-4, 1e-1, 1.0, 1e3};
        const Ref31ea499::RateStateLaw aging31(mu0, A, B, V0, Dc, tc, 0, 1e300, 1e-6);
        for (double F : loads) for (double kdt : kdts) for (double th : thetas)
            for (double guess : {0.0, 0.5, 1.0, 2.0}) {
                const double lnC = aging.ln_scale(th);
                const Iceshear::RateStateLaw::Slip s = aging.solve(F, 1.0, kdt, lnC, guess);
                const Old::Slip o = Old::solve(aging, F, 1.0, kdt, lnC, guess);
                // and against 31ea499's solve (the same |F| = fn mu): 1e-12 relative
                const Ref31ea499::RateStateLaw::Slip o31 = aging31.solve(F, 1.0, kdt, lnC, guess);
                worst31 = std::max(worst31, o31.mu > 0.0 ? std::fabs(s.mu - o31.mu) / o31.mu : (s.mu == 0.0 ? 0.0 : 1.0));
                const double Fn_ = 1.0 * s.mu, Fo_ = F - kdt * o.w;
                const double d = std::fabs(Fn_ - Fo_) / (1e-12 * std::fabs(Fo_) + 1e-14 * F * (1.0 + s.mu / A));
                worst = std::max(worst, d); n++;
                worst_it = std::max(worst_it, s.iterations); worst_calls = std::max(worst_calls, s.calls);
            }
        std::printf("  384 unit cases vs af7c740: max |dF| / (1e-12 |F| + 1e-14 Ftr (1 + mu/a)) = %.3g; new solve <= %d iterations, <= %d calls\n",
                    worst, worst_it, worst_calls);
        check(n == 384 && worst <= 1.0, "384 unit cases: force equal to af7c740's", worst, 1.0);
        std::printf("  384 unit cases vs 31ea499: max |dF|/|F| = %.3g\n", worst31);
        check(worst31 <= 1e-12, "384 unit cases: force equal to 31ea499's to 1e-12", worst31, 1e-12);
        check(worst_it <= 12, "384 unit cases: <= 12 iterations", worst_it, 12);
    }
    // random cases over the ranges of docs/measured/code-review-2.md and beyond (A 0.003..0.5,
    // B/A 0..3, both laws, any start), single solves and whole contact-steps (two passes)
    {
        double worst = 0.0, worst_step = 0.0, worst_theta = 0.0, worst_bal = 0.0, worst_law = 0.0;
        double worst_ld = 0.0, worst_ref_err = 0.0, worst31 = 0.0, worst31_step = 0.0;
        int beyond = 0;
        int worst_it = 0, worst_calls = 0, worst_step_it = 0, worst_step_calls = 0, skipped = 0;
        const int N = 200000;
        for (int k = 0; k < N; k++) {
            const bool campaign = k % 2 == 0;
            const double a_ = campaign ? A : log_uniform(0.003, 0.5);
            const double b_ = campaign ? B : a_ * 3.0 * uniform();
            const int lw = k % 4 < 2 ? 0 : 1;
            const Iceshear::RateStateLaw L(mu0, a_, b_, V0, Dc, tc, lw, k % 8 == 7 ? 1.5 : 5.0, 1e-6);
            const double F = log_uniform(1e-8, 1e4), fn = log_uniform(1e-6, 1e4), kdt = log_uniform(1e-4, 1e5);
            const double th = log_uniform(1e-6, 1e4), lnC = L.ln_scale(th);
            const double root_guess = F / fn * log_uniform(0.3, 3.0);
            const double guess = k % 3 == 0 ? 0.0 : root_guess;
            const Iceshear::RateStateLaw::Slip s = L.solve(F, fn, kdt, lnC, guess);
            const Old::Slip o = Old::solve(L, F, fn, kdt, lnC, guess);
            const Ref31ea499::RateStateLaw R31(mu0, a_, b_, V0, Dc, tc, lw, k % 8 == 7 ? 1.5 : 5.0, 1e-6);
            {
                const Ref31ea499::RateStateLaw::Slip o31 = R31.solve(F, fn, kdt, lnC, guess);
                worst31 = std::max(worst31, o31.mu > 0.0 ? std::fabs(s.mu - o31.mu) / o31.mu : (s.mu == 0.0 ? 0.0 : 1.0));
            }
            const double Fs = fn * s.mu, Fo_ = F - kdt * o.w;
            // the reference is valid where its own balance holds (it overflows for mu/a > 355)
            if (std::fabs(Fo_ - fn * o.mu) > 1e-12 * F) { skipped++; continue; }
            if (std::fabs(Fs - Fo_) > 1e-12 * std::fabs(Fo_)) {
                // beyond 1e-12: where nearly all of Ftr slips off, the reference's Ftr - kdt w carries
                // the round-off of Ftr; the new |F| = fn mu is then checked against a long double root
                beyond++;
                const double e = std::exp(-lnC);
                if (e > 1e-300 && e < 1e300 && s.mu / a_ < 700.0) {
                    const long double Fx = fn * root_ld(L, F, fn, kdt, lnC);
                    worst_ld = std::max(worst_ld, (double)(std::fabs(Fs - Fx) / Fx));
                    worst_ref_err = std::max(worst_ref_err, (double)(std::fabs(Fo_ - Fx) / F));
                }
            }
            worst = std::max(worst, std::fabs(Fs - Fo_) / (1e-12 * std::fabs(Fo_) + 1e-14 * F * (1.0 + s.mu / a_)));
            worst_bal = std::max(worst_bal, std::fabs(F - kdt * s.w - fn * s.mu) / F);
            worst_law = std::max(worst_law, law_residual(L, s.mu, s.w, lnC) / (1.0 + s.mu / a_));
            worst_it = std::max(worst_it, s.iterations); worst_calls = std::max(worst_calls, s.calls);
            // a whole contact-step of a contact of age theta (or a new one) slipping at vrel
            const double th_old = k % 5 == 0 ? 0.0 : th, vrel = log_uniform(1e-9, 1.0), dt = log_uniform(1e-7, 1e-4);
            double th_ref;
            const Old::Slip os = Old::contact_step(L, th_old, vrel, F, fn, kdt, dt, th_ref);
            const double Fos = F - kdt * os.w;
            if (std::fabs(Fos - fn * os.mu) > 1e-12 * F) { skipped++; continue; }
            const Iceshear::RateStateLaw::Step ns = L.contact_step(th_old, vrel, F, fn, kdt, dt, root_guess * fn);
            {
                const Ref31ea499::RateStateLaw::Step o31 = R31.contact_step(th_old, vrel, F, fn, kdt, dt, root_guess * fn);
                const double dd = o31.mu > 0.0 ? std::fabs(ns.mu - o31.mu) / o31.mu : (ns.mu == 0.0 ? 0.0 : 1.0);
                worst31_step = std::max(worst31_step, dd);
            }
            worst_step = std::max(worst_step, std::fabs(fn * ns.mu - Fos) / (1e-12 * std::fabs(Fos) + 1e-14 * F * (1.0 + ns.mu / a_)));
            worst_step_it = std::max(worst_step_it, ns.iterations); worst_step_calls = std::max(worst_step_calls, ns.calls);
            // the stored state is theta stepped at the final w (exact update, in long double)
            const double th_want = th_old > 0.0 ? exact_step(L, th_old, ns.w, dt) : L.theta_init(vrel);
            worst_theta = std::max(worst_theta, std::fabs(ns.theta - th_want) / th_want);
        }
        std::printf("  %d random solves vs af7c740 (%d skipped: the reference overflows): max |dF|/(1e-12 |F| + 1e-14 Ftr (1 + mu/a)) = %.3g"
                    " (one solve), %.3g (contact-step); balance %.3g Ftr; theta vs exact step at w %.3g;"
                    " law %.3g; <= %d iterations / %d calls per solve, <= %d / %d per contact-step\n",
                    N, skipped, worst, worst_step, worst_bal, worst_theta, worst_law, worst_it, worst_calls, worst_step_it, worst_step_calls);
        check(skipped < N / 100, "random: the reference valid in > 99 % of the cases", skipped, N / 100);
        std::printf("  %d of them beyond 1e-12 |F| (|F| << Ftr): new |F| vs a long double root %.3g relative; the reference's"
                    " error there up to %.3g Ftr\n", beyond, worst_ld, worst_ref_err);
        check(worst <= 1.0, "random solves: force equal to af7c740's", worst, 1.0);
        std::printf("  the same vs 31ea499: max |dF|/|F| = %.3g (one solve), %.3g (contact-step)\n", worst31, worst31_step);
        check(worst31 <= 1e-12 && worst31_step <= 1e-12, "random: force equal to 31ea499's to 1e-12", std::max(worst31, worst31_step), 1e-12);
        check(worst_ld <= 1e-13, "random: where the reference is off, the new |F| = the long double root to 1e-13", worst_ld, 1e-13);
        check(worst_step <= 1.0, "random contact-steps: force equal to af7c740's", worst_step, 1.0);
        check(worst_bal <= 2e-15, "random: Ftr - kdt w = fn mu to round-off of Ftr", worst_bal, 2e-15);
        // mu = the law at w to the round-off that w carries: eps (1 + mu/a) relative in w, a
        // tanh(mu/a) of that in mu
        check(worst_law <= 1e-14, "random: mu = a asinh(w e^lnC) to round-off", worst_law, 1e-14);
        check(worst_theta <= 1e-14, "random: stored theta = theta stepped at the final w", worst_theta, 1e-14);
        check(worst_it <= 12 && worst_step_it <= 24, "random: iterations bounded (12 per solve)", worst_it, 12);
    }
    // ---- issue 27 section 4, the cost: contact-steps with the carry (anchors of the scale and of
    // sinh/cosh, the last root; rate_state_law.h CY_*) against 31ea499's contact_step, which formed
    // everything from theta every step. Contacts are driven through sequences of steps (load, normal
    // force and speed drifting, with jumps), both fed the same inputs and the same theta_old (31ea499's
    // stored theta), the new one carrying its own history; the force |F| = fn mu must agree to 1e-12
    // relative at every step, theta to 1e-14 ----
    {
        double worst = 0.0, worst_th = 0.0;
        int n = 0, worst_it = 0, worst_it_ref = 0;
        long calls = 0, calls_ref = 0, iters = 0, iters_ref = 0;
        // a quarter of the contacts with a small direct effect, A = B from 1e-4 (mu/a up to ~1e4: the
        // direct path to mu/a = 700, log space beyond), driven about steady sliding at V0
        const double smallA[] = {1e-4, 3e-4, 1e-3, 0.002, 0.00245, 0.003, 0.01};
        for (int c = 0; c < 3000; c++) {
            const bool campaign = c % 2 == 0, small = c % 4 == 1;
            const double a_ = campaign ? A : small ? smallA[(c / 4) % 7] : log_uniform(0.003, 0.5);
            const double b_ = campaign ? B : small ? a_ : a_ * 3.0 * uniform();
            const int lw = c % 4 < 2 ? 1 : 0;
            const double mmax = c % 8 == 7 ? 1.5 : 5.0;
            const Iceshear::RateStateLaw L(mu0, a_, b_, V0, Dc, tc, lw, mmax, 1e-6);
            const Ref31ea499::RateStateLaw R(mu0, a_, b_, V0, Dc, tc, lw, mmax, 1e-6);
            double cy[Iceshear::RateStateLaw::CARRY_N] = { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
            const double dt = c % 3 == 0 ? 5e-6 : log_uniform(1e-7, 1e-4);
            const double kt = log_uniform(1e3, 1e8), gt = log_uniform(1e-3, 1e2), kdt = kt * dt + gt;
            double fn = log_uniform(1e-3, 1e3), v = small ? V0 : log_uniform(1e-8, 1e-1), S = 0.0, F = 0.0, th = 0.0;
            if (c % 3 == 2) th = log_uniform(1e-6, 1e3);   // an aged or a young contact (not new)
            if (small) {
                // start at steady sliding at V0: theta = Dc/V0, the spring holding fn mu_ss + gt V0
                th = Dc / V0;
                const double mss = mu0 / a_ > 40.0 ? mu0 : a_ * std::asinh(0.5 * std::exp(mu0 / a_));
                S = (fn * std::min(mss, mmax) - gt * V0) / kt - V0 * dt;
            }
            const int steps = 200;
            for (int k = 0; k < steps; k++) {
                // drift, and now and then a jump (a new load, a slip burst, a reversal of speed)
                fn *= 1.0 + 0.02 * (uniform() - 0.5);
                v *= 1.0 + 0.1 * (uniform() - 0.5);
                if (uniform() < 0.02) fn = log_uniform(1e-3, 1e3);
                if (uniform() < 0.02) v = small ? V0 * log_uniform(0.3, 3.0) : log_uniform(1e-8, 1e-1);
                const double Str = S + v * dt, Ftr = std::fabs(kt * Str + gt * v);
                const Ref31ea499::RateStateLaw::Step o = R.contact_step(th, v, Ftr, fn, kdt, dt, F);
                const Iceshear::RateStateLaw::Step s = L.contact_step(th, v, Ftr, fn, kdt, dt, F, cy);
                const double Fo_ = fn * o.mu, Fs = fn * s.mu;
                const double d = Fo_ > 0.0 ? std::fabs(Fs - Fo_) / Fo_ : (Fs == 0.0 ? 0.0 : 1.0);
                if (d > worst) worst = d;
                if (o.theta > 0.0) worst_th = std::max(worst_th, std::fabs(s.theta - o.theta) / o.theta);
                worst_it = std::max(worst_it, s.iterations); worst_it_ref = std::max(worst_it_ref, o.iterations);
                calls += s.calls; calls_ref += o.calls; iters += s.iterations; iters_ref += o.iterations; n++;
                // the reference's trajectory drives both
                F = Fo_; S = Str - o.w * dt; th = o.theta;
            }
        }
        std::printf("  %d carried contact-steps vs 31ea499 (3000 contacts x 200 steps): max |dF|/|F| = %.3g, theta %.3g;"
                    " calls per contact-step %.3f (31ea499 %.3f), iterations %.3f (%.3f), <= %d (%d)\n",
                    n, worst, worst_th, (double)calls / n, (double)calls_ref / n, (double)iters / n, (double)iters_ref / n,
                    worst_it, worst_it_ref);
        check(worst <= 1e-12, "carried contact-steps: force equal to 31ea499's to 1e-12", worst, 1e-12);
        check(worst_th <= 1e-14, "carried contact-steps: stored theta equal to 31ea499's to 1e-14", worst_th, 1e-14);
        check(worst_it <= 24, "carried contact-steps: <= 24 iterations (12 per solve)", worst_it, 24);
    }

    // the state update against long double, over x = v dt/(dc + v tc) from 1e-20 to 1e6
    {
        double worst = 0.0;
        for (int k = 0; k < 100000; k++) {
            const Iceshear::RateStateLaw & L = k % 2 ? slipt : aging;
            const double th = log_uniform(1e-9, 1e6), v = log_uniform(1e-20, 1e3), dt = log_uniform(1e-9, 1.0);
            const double want = exact_step(L, th, v, dt);
            worst = std::max(worst, std::fabs(L.step(th, v, dt) - want) / want);
        }
        std::printf("  state update vs long double: max relative error %.3g\n", worst);
        check(worst <= 5e-15, "step() to a few ulp for any x", worst, 5e-15);
    }
    // the cost along a trajectory: a 1-D contact (spring kt, dashpot gt, slider) driven at a speed
    // that steps by decades every 2000 steps, dt = 5e-6 s (the campaign's small-block step), the
    // campaign's law; warm start |F_o|/Fn as the engine. Calls = log, exp, expm1, asinh (the
    // reference made 26-29 per contact-step, docs/measured/code-review-2.md)
    {
        const Iceshear::RateStateLaw L(mu0, A, B, V0, 1e-5, 10.0, 1, 5.0, 1e-6);
        const Ref31ea499::RateStateLaw R(mu0, A, B, V0, 1e-5, 10.0, 1, 5.0, 1e-6);
        double cy[Iceshear::RateStateLaw::CARRY_N] = { 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 };
        double ccalls = 0.0, citers = 0.0, worst_c = 0.0;
        int cmax_it = 0;
        const double kt = 2e6, gt = 30.0, dt = 5e-6, fn = 10.0, kdt = kt * dt + gt;
        double S = 0.0, F = 0.0, th = 0.0, calls = 0.0, worst_dF = 0.0, iters = 0.0;
        int steps = 0, max_calls = 0;
        double S_ref = 0.0, th_ref = 0.0;
        const double speeds[] = {1e-4, 1e-3, 1e-2, 1e-5, 1e-3, 1e-6, 1e-4};
        for (double v : speeds)
            for (int k = 0; k < 2000; k++) {
                // the new solve
                const double Str = S + v * dt, Ftr = kt * Str + gt * v;
                const Iceshear::RateStateLaw::Step ns = L.contact_step(th, v, Ftr, fn, kdt, dt, F);
                // the engine's step (with the carry) on the same inputs against 31ea499's
                const Iceshear::RateStateLaw::Step cs = L.contact_step(th, v, Ftr, fn, kdt, dt, F, cy);
                const Ref31ea499::RateStateLaw::Step rs = R.contact_step(th, v, Ftr, fn, kdt, dt, F);
                worst_c = std::max(worst_c, std::fabs(cs.mu - rs.mu) / rs.mu);
                ccalls += cs.calls; citers += cs.iterations; cmax_it = std::max(cmax_it, cs.iterations);
                F = fn * ns.mu; S = Str - ns.w * dt; th = ns.theta;
                calls += ns.calls; steps++; max_calls = std::max(max_calls, ns.calls); iters += ns.iterations;
                // the reference on its own trajectory (theta stored at w1): forces within 1e-6
                const double Str_r = S_ref + v * dt, Ftr_r = kt * Str_r + gt * v;
                double th_next;
                const Old::Slip os = Old::contact_step(L, th_ref, v, Ftr_r, fn, kdt, dt, th_next);
                S_ref = Str_r - os.w * dt; th_ref = th_next;
                worst_dF = std::max(worst_dF, std::fabs(F - (Ftr_r - kdt * os.w)) / (Ftr_r - kdt * os.w));
            }
        std::printf("  trajectory (%d contact-steps): %.2f transcendental calls per contact-step (max %d), %.2f Newton iterations;"
                    " |F| vs the reference's own trajectory %.2g relative\n", steps, calls / steps, max_calls, iters / steps, worst_dF);
        check(calls / steps <= 4.0, "trajectory: <= 4 transcendental calls per contact-step on average", calls / steps, 4.0);
        std::printf("  the same with the carry: %.3f calls, %.2f iterations per contact-step (max %d); |F| vs 31ea499's %.2g relative\n",
                    ccalls / steps, citers / steps, cmax_it, worst_c);
        check(ccalls / steps <= 0.5, "trajectory with the carry: <= 0.5 transcendental calls per contact-step", ccalls / steps, 0.5);
        check(worst_c <= 1e-12, "trajectory with the carry: |F| equal to 31ea499's to 1e-12", worst_c, 1e-12);
        check(cmax_it <= 24, "trajectory with the carry: <= 24 iterations", cmax_it, 24);
        // the stored theta differs from the reference's theta(w1) at O(dt/dc) of the step's change
        check(worst_dF <= 1e-6, "trajectory: |F| within 1e-6 of the reference trajectory", worst_dF, 1e-6);
    }

    // parameter checks
    check(Iceshear::rate_state_error(mu0, A, B, V0, Dc, tc, 0, 5, 1e-6) == 0, "valid accepted", 0, 0);
    check(Iceshear::rate_state_error(mu0, A, B, V0, Dc, tc, 1, 5, 1e-6) == 0, "valid slip-time accepted", 0, 0);
    check(Iceshear::rate_state_error(0, 0, 0, V0, Dc, 0, 0, 5, 1e-6) == 0, "frictionless accepted", 0, 0);
    check(Iceshear::rate_state_error(mu0, 0, B, V0, Dc, tc, 0, 5, 1e-6) != 0, "a = 0 rejected", 0, 0);
    check(Iceshear::rate_state_error(mu0, A, -0.1, V0, Dc, tc, 0, 5, 1e-6) != 0, "b < 0 rejected", 0, 0);
    check(Iceshear::rate_state_error(mu0, A, B, 0, Dc, tc, 0, 5, 1e-6) != 0, "v0 = 0 rejected", 0, 0);
    check(Iceshear::rate_state_error(mu0, A, B, V0, 0, tc, 0, 5, 1e-6) != 0, "dc = 0 rejected", 0, 0);
    check(Iceshear::rate_state_error(mu0, A, B, V0, Dc, 0, 1, 5, 1e-6) != 0, "slip-time with tc = 0 rejected", 0, 0);
    check(Iceshear::rate_state_error(mu0, A, B, V0, Dc, tc, 0.5, 5, 1e-6) != 0, "law 0.5 rejected", 0, 0);
    check(Iceshear::rate_state_error(mu0, A, B, V0, Dc, tc, 0, 0, 1e-6) != 0, "mu_max = 0 rejected", 0, 0);
    check(Iceshear::rate_state_error(mu0, A, B, V0, Dc, tc, 0, 5, 0) != 0, "v_init = 0 rejected", 0, 0);

    std::printf("%d passed, %d failed\n", passed, failed);
    return failed ? 1 : 0;
}
