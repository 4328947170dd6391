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
