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

// Unit test of the histogram binning of src_contact_model/contact_tally.h (LogBins, the threshold
// table fix contact/energy bins with) against the binning of main 31ea499, copied here verbatim
// (fast_log10 and ContactTally::bin_of as they were): every double must land in the same bin.
// Checked, for the bins the decks and the scaling configurations use and some odd ones:
//   - every edge's threshold, the doubles within +-65536 ulps of it (2048 for 7131 bins), and the old binning's
//     monotonicity there (the table assumes it; away from an edge the old u = (log10 x - lo)/d
//     is farther than its rounding error from an integer, so only the edges can break it);
//   - the nominal decimal edges (10^(lo + k d) as doubles) and their neighbours;
//   - zero, -0, negatives, denormals, DBL_MIN, DBL_MAX, inf, NaN;
//   - 2e6 log-uniform values over 1e-320 .. 1e300 and 2e6 random bit patterns.
// Prints "N passed, M failed" and exits non-zero on any failure.
#include "contact_tally.h"
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdint.h>

namespace old_31ea499 {

inline double fast_log10(double x)
{
    union { double d; uint64_t u; } b;
    b.d = x;
    const int e = (int)((b.u >> 52) & 0x7ff) - 1023;
    b.u = (b.u & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL;   // mantissa m in [1,2)
    const double m = b.d;
    // log2(m) by a degree-5 fit on [1,2)
    const double t = m - 1.0;
    const double l2 = t*(1.4425449 + t*(-0.7181452 + t*(0.4575485 + t*(-0.2779042 + t*(0.1217970 + t*(-0.0258411))))));
    return (e + l2) * 0.30102999566398120;
}

static inline int bin_of(double x, double lo, double inv_d, int n)
{
    if (!(x > 0.0)) return 0;
    const double u = (fast_log10(x) - lo) * inv_d;
    if (u < 0.0) return 0;
    if (u >= n) return n + 1;
    return 1 + (int)u;
}

}

static long passed = 0, failed = 0;

static uint64_t bits(double x) { uint64_t u; std::memcpy(&u, &x, sizeof u); return u; }
static double from_bits(uint64_t u) { double x; std::memcpy(&x, &u, sizeof x); return x; }

struct Axis
{
    const char *name;
    double lo, inv_d;   // as ContactTally::configure_histogram computes them
    int n;
    Iceshear::LogBins bins;
    long checked;
    int64_t window;     // ulps either side of each edge
    Axis(const char *nm, double vmin, double vmax, int n_, double thickness = 0.0, int64_t window_ = 65536)
        : name(nm), n(n_), checked(0), window(window_)
    {
        const double l0 = std::log10(vmin), l1 = std::log10(vmax);
        lo = l0 + (thickness > 0.0 ? std::log10(thickness) : 0.0);
        inv_d = n / (l1 - l0);
        bins.configure(lo, inv_d, n);
    }
    int old(double x) const { return old_31ea499::bin_of(x, lo, inv_d, n); }
    bool same(double x)
    {
        checked++;
        const int a = old(x), b = bins(x);
        if (a == b) return true;
        if (failed < 20)
            std::printf("FAIL %s: x = %.17g (bits %016llx): old bin %d, table bin %d\n", name, x,
                        (unsigned long long)bits(x), a, b);
        return false;
    }
};

static void check(bool ok, const char *what)
{
    if (ok) passed++;
    else { failed++; std::printf("FAIL %s\n", what); }
}

static uint64_t rng_state = 0x9E3779B97F4A7C15ULL;
static uint64_t rnd()
{
    rng_state ^= rng_state << 13; rng_state ^= rng_state >> 7; rng_state ^= rng_state << 17;
    return rng_state;
}

static void test_axis(Axis &a)
{
    bool ok = true;
    // the thresholds: the least double of each bin >= 1, the old binning monotone around each
    bool mono = true;
    for (int k = 1; k <= a.n + 1; k++)
    {
        const double t = a.bins.thr[k-1];
        if (!(a.old(t) >= k)) ok = false;
        if (t > 0.0 && !(a.old(std::nextafter(t, 0.0)) < k)) ok = false;
        if (!std::isfinite(t)) continue;
        const uint64_t tb = bits(t);
        int prev = -1;
        for (int64_t d = -a.window; d <= a.window; d++)
        {
            const uint64_t xb = tb + d;
            if ((int64_t)xb <= 0 || xb >= 0x7ff0000000000000ULL) continue;
            const double x = from_bits(xb);
            const int b = a.old(x);
            if (b < prev) mono = false;
            prev = b;
            if (!a.same(x)) ok = false;
        }
    }
    char what[200];
    std::snprintf(what, sizeof what, "%s: old binning monotone within %lld ulps of every edge", a.name, (long long)a.window);
    check(mono, what);
    std::snprintf(what, sizeof what, "%s: every edge +-%lld ulps in the same bin", a.name, (long long)a.window);
    check(ok, what);

    // the nominal decimal edges and their neighbours
    ok = true;
    for (int k = -1; k <= a.n + 1; k++)
    {
        const double e = std::pow(10.0, a.lo + k / a.inv_d);
        double x = e;
        for (int j = 0; j < 8; j++) x = std::nextafter(x, 0.0);
        for (int j = 0; j < 17; j++) { if (!a.same(x)) ok = false; x = std::nextafter(x, INFINITY); }
    }
    std::snprintf(what, sizeof what, "%s: decimal edges 10^(lo + k d) +-8 ulps in the same bin", a.name);
    check(ok, what);

    // special values
    ok = true;
    const double specials[] = { 0.0, -0.0, -1.0, -1e-300, -INFINITY, INFINITY,
                                std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::quiet_NaN(),
                                std::numeric_limits<double>::denorm_min(), 2.0 * std::numeric_limits<double>::denorm_min(),
                                std::nextafter(DBL_MIN, 0.0), DBL_MIN, std::nextafter(DBL_MIN, 1.0),
                                DBL_MAX, std::nextafter(DBL_MAX, 0.0), 1.0, 2.0, 0.5, 10.0, 0.1 };
    for (size_t i = 0; i < sizeof specials / sizeof specials[0]; i++)
        if (!a.same(specials[i])) ok = false;
    std::snprintf(what, sizeof what, "%s: zero, negatives, denormals, DBL_MIN/MAX, inf, NaN in the same bin", a.name);
    check(ok, what);
    check(a.bins(0.0) == 0 && a.bins(-1.0) == 0 && a.bins(INFINITY) == a.n + 1, "underflow/overflow bins 0 and n+1");

    // random: log-uniform over 1e-320 .. 1e300, and raw bit patterns (any sign, NaNs included)
    ok = true;
    for (int i = 0; i < 2000000; i++)
    {
        const double u = (rnd() >> 11) * (1.0 / 9007199254740992.0);
        if (!a.same(std::pow(10.0, -320.0 + 620.0 * u))) ok = false;
        if (!a.same(from_bits(rnd()))) ok = false;
    }
    std::snprintf(what, sizeof what, "%s: 4e6 random doubles in the same bin", a.name);
    check(ok, what);
    std::printf("%s: %d bins, cells of %d mantissa bits, %d thresholds per cell at most, %ld doubles compared\n",
                a.name, a.n, a.bins.mbits, a.bins.K, a.checked);
}

int main()
{
    // fix contact/energy's defaults (vbins 1e-9 1 90, fbins 1e-3 1e4 70), with the thicknesses of the
    // small and large blocks, the scaling configurations' shifted force bins, and odd ranges
    Axis axes[] = {
        Axis("v 1e-9 1 90", 1e-9, 1.0, 90),
        Axis("F 1e-3 1e4 70", 1e-3, 1e4, 70),
        Axis("F 1e-3 1e4 70 thickness 0.0133333", 1e-3, 1e4, 70, 0.0133333),
        Axis("F 1e-3 1e4 70 thickness 0.0266667", 1e-3, 1e4, 70, 0.0266667),
        Axis("F 1e-2 1e5 70", 1e-2, 1e5, 70),
        Axis("F 1e-1 1e6 70 thickness 0.0266667", 1e-1, 1e6, 70, 0.0266667),
        Axis("v 1e-12 10 13", 1e-12, 10.0, 13),
        Axis("v 3e-7 2.5 7", 3e-7, 2.5, 7),
        Axis("F 1e-3 1e4 700", 1e-3, 1e4, 700),
        Axis("F 8.11 16.55 7131 (tests/test_block_pairs.py's fine bins)", 8.112693095065458, 16.551516452552548, 7131,
             0.0, 2048),
        Axis("v 1e-300 1e300 1", 1e-300, 1e300, 1),
    };
    for (size_t i = 0; i < sizeof axes / sizeof axes[0]; i++) test_axis(axes[i]);

    // ContactTally's 2D index of the default bins equals the old (iv, jf)
    Iceshear::ContactTally t;
    t.configure_histogram(1e-9, 1.0, 90, 1e-3, 1e4, 70, true, true, 0.0133333);
    bool ok = true;
    for (int i = 0; i < 200000; i++)
    {
        const double v = std::pow(10.0, -11.0 + 12.0 * ((rnd() >> 11) * (1.0 / 9007199254740992.0)));
        const double f = std::pow(10.0, -6.0 + 12.0 * ((rnd() >> 11) * (1.0 / 9007199254740992.0)));
        const size_t want = (size_t)old_31ea499::bin_of(v, t.lv0, t.inv_dlv, t.nv) * (t.nf + 2) +
                            old_31ea499::bin_of(f, t.lf0_N, t.inv_dlf, t.nf);
        if (t.bin_index(v, f) != want) ok = false;
    }
    check(ok, "ContactTally::bin_index = the old (iv, jf) index");

    std::printf("%ld passed, %ld failed\n", passed, failed);
    return failed ? 1 : 0;
}
