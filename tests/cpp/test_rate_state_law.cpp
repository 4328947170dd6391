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

static int passed = 0, failed = 0;

static void check(bool ok, const char *what, double got, double want)
{
    if (ok) passed++;
    else { failed++; std::printf("FAIL %s: got %.17g want %.17g\n", what, got, want); }
}

static bool rel(double got, double want, double tol) { return std::fabs(got - want) <= tol * std::fabs(want); }

int main()
{
    const double mu0 = 0.872, A = 0.310, B = 0.382, V0 = 1e-3, Dc = 1e-5, tc = 10.0;
    const Iceshear::RateStateLaw aging(mu0, A, B, V0, Dc, tc, 0, 1e300, 1e-6);
    const Iceshear::RateStateLaw slipt(mu0, A, B, V0, Dc, tc, 1, 1e300, 1e-6);
    char what[96];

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
