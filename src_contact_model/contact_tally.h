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
   iceshear: per-run energy tally of our contact sub-models.

   One ContactTally per LAMMPS instance. The sub-models (normal evp,
   tangential rate_dependent / rate_state) add to it inside the force loop;
   fix contact/energy switches on what its line asks for (budget_on: the
   scalar books; hist_on: the contact histogram; pairs_on: the interaction
   histogram), resets the "stored now" sums before every force evaluation,
   reduces over MPI ranks, writes files and restarts. Without the fix every
   switch is off and the sub-models book nothing: what a run does not ask
   for is not computed. The contact history the books read back (dashpot
   forces of the last step, evp's last elastic force) is kept regardless,
   so a fix defined later books the same as one defined from the start.

   Index 0 = particle-particle contacts, 1 = particle-wall contacts.

   Two histograms over (log10 v, log10 |Ft|):
     contacts      every sphere-sphere / sphere-wall contact of every step
     interactions  (optional, `pairs yes`) the contacts between the same two
                   bodies in one step form one interaction (block-block,
                   block-wall, block-lid); see docs/commands/fix_contact_energy.md
------------------------------------------------------------------------- */

#ifndef ICESHEAR_CONTACT_TALLY_H
#define ICESHEAR_CONTACT_TALLY_H

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdint.h>
#include <vector>
#ifdef NONSPHERICAL_ACTIVE_FLAG
#include "vector_liggghts.h"
#endif

namespace LAMMPS_NS { class LAMMPS; }

namespace Iceshear {

// log10 from the exponent bits plus a polynomial in the mantissa; its accuracy is stated in
// docs/commands/fix_contact_energy.md. It defines the histograms' bins (LogBins::reference), but
// the binning itself uses LogBins' threshold table and evaluates no log.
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

// A pair that parts must start its next contact from zero history (tangential spring, dashpot,
// rate-and-state theta, espring, evp's plastic offset). LIGGGHTS zeroes a pair's history only in
// surfacesClose, which its pair loop calls for pairs between radsum and contact_distance_factor *
// radsum -- never at the default factor 1, so a pair that separated kept its old spring until the
// next re-neighbouring and a re-contact within that interval continued it. Mesh and primitive walls
// already clear the history of a sphere that leaves (cleanUpContacts / vectorZeroizeN). Our
// sub-models ask for the band in connectToProperties, as hooke/stiffness does for its elastic
// potential: 1 % of radsum (>= 1 % of the smallest diameter) is crossed in one step only above a
// normal speed of 0.01 radsum / dt (a wall: 0.01 r / dt, 40 m/s for a 4 mm sphere at dt 1e-6 s),
// so every pair that parts spends a step inside it.
const double CONTACT_DISTANCE_FACTOR = 1.01;

template <class Neighbor>
inline void request_surfaces_close(Neighbor *neighbor)
{
    neighbor->register_contact_dist_factor(CONTACT_DISTANCE_FACTOR);
}

// Weight of one contact's energy in the tally: a pair whose partner is a ghost atom is computed
// on both ranks (newton off), so each counts half; wall contacts also scale by their area ratio.
// Returns the count weight w; wa = w times the area ratio.
inline double contact_weight(bool is_wall, int j, int nlocal, double area_ratio, double & wa)
{
    const double w = (is_wall || j < nlocal) ? 1.0 : 0.5;
    wa = is_wall ? w * area_ratio : w;
    return w;
}

// The log bins of one histogram axis: 0 = underflow (and x <= 0, NaN), 1..n the interior bins,
// n+1 = overflow. reference() is the definition (fast_log10 against the edges, as 31ea499
// binned); operator() gives the same bin for every double from a table: thr[k-1] is the least
// double whose reference bin is >= k (found once by bisection over the bit patterns of the
// positive doubles, which sort as integers), and a double's bin is the number of thresholds <= it.
// The positive doubles are cut into cells by their top bits (exponent and the first `mbits`
// mantissa bits, each cell an interval); base[cell] counts the thresholds below the cell and at
// most K fall in one cell, so a bin costs a shift, a load and K compares. mbits is the fewest
// (<= 4) that give K = 1: 2 for 10 bins per decade (a quarter octave, a factor <= 1.25, is
// narrower than a bin, 10^0.1 = 1.26). This needs reference() to be non-decreasing in x, which
// tests/cpp/test_contact_bins.cpp checks around every edge (the only place it could fail).
struct LogBins
{
    int n;
    double lo, inv_d;           // log10 of the lower edge, 1 / bin width in decades
    int mbits, shift, K;        // mantissa bits of a cell, 52 - mbits, thresholds per cell at most
    std::vector<int> base;      // one per cell: 2048 << mbits
    std::vector<double> thr;    // n+1 thresholds, then >= 4 NaN (compare false) as padding

    LogBins() : n(0), lo(0), inv_d(0), mbits(0), shift(52), K(0) {}

    static inline int reference(double x, double lo, double inv_d, int n)
    {
        if (!(x > 0.0)) return 0;
        const double u = (fast_log10(x) - lo) * inv_d;
        if (u < 0.0) return 0;
        if (u >= n) return n + 1;
        return 1 + (int)u;
    }
    int reference(double x) const { return reference(x, lo, inv_d, n); }

    static inline uint64_t bits(double x) { uint64_t u; std::memcpy(&u, &x, sizeof u); return u; }
    static inline double from_bits(uint64_t u) { double x; std::memcpy(&x, &u, sizeof x); return x; }

    void configure(double lo_, double inv_d_, int n_)
    {
        n = n_; lo = lo_; inv_d = inv_d_;
        const uint64_t INF = 0x7ff0000000000000ULL;
        thr.assign(n + 1, 0.0);
        for (int k = 1; k <= n + 1; k++)
        {
            // reference(+0) = 0 < k <= n+1 = reference(+inf)
            uint64_t a = 0, b = INF;
            while (b - a > 1)
            {
                const uint64_t m = a + (b - a) / 2;
                if (reference(from_bits(m)) >= k) b = m; else a = m;
            }
            thr[k-1] = from_bits(b);
        }
        for (mbits = 0; ; mbits++)
        {
            shift = 52 - mbits;
            const size_t ncell = (size_t)2048 << mbits;
            std::vector<int> count(ncell, 0);
            for (int k = 0; k <= n; k++) count[(size_t)(bits(thr[k]) >> shift)]++;
            base.assign(ncell, 0);
            K = 0;
            int below = 0;
            for (size_t c = 0; c < ncell; c++)
            {
                base[c] = below;
                below += count[c];
                K = std::max(K, count[c]);
            }
            if (K <= 1 || mbits == 4) break;
        }
        thr.resize(n + 1 + std::max(K, 4), std::numeric_limits<double>::quiet_NaN());
    }

    inline int operator()(double x) const
    {
        if (!(x > 0.0)) return 0;
        const int b = base[(size_t)(bits(x) >> shift)];
        const double * const t = &thr[b];
        if (K <= 1) return b + (x >= t[0]);
        if (K <= 4) return b + (x >= t[0]) + (x >= t[1]) + (x >= t[2]) + (x >= t[3]);
        // very fine bins (> 4 per sixteenth of an octave): the cell's thresholds by bisection
        return b + (int)(std::upper_bound(t, &thr[std::min(b + K, n + 1)], x) - t);
    }
};

struct ContactTally
{
    enum { PP = 0, PW = 1 };
    // measures of one bin of the contact histogram, adjacent so one binning touches one line
    enum { C_STICK = 0, C_SLIP = 1, C_FRICTION = 2, C_N = 3 };
    // measures of one bin of the interaction histogram
    enum { I_STICK = 0, I_SLIP = 1, I_FRICTION = 2, I_COUNT = 3, I_CONTACTS = 4, I_N = 5 };

    // cumulative since reset [J]
    double friction[2];   // work of Ft over the slipped part of the tangential displacement
    double paper[2];      // paper's measure: sum of |Ft| v dt over every contact and step
    double paper_slip[2]; // the part of paper[] from contact-steps at the Coulomb limit
    double viscous[2];    // normal + tangential dashpots
    double plastic[2];    // normal force above the plastic limit
    double wall_work;     // work done by (moving) walls on particles: sum F_on_particle . v_wall dt
    double plastic_events;// contact-steps in which the plastic limit was active (cumulative)
    double slip_events;   // contact-steps at the Coulomb limit (cumulative)
    double contact_steps; // contact-steps counted (cumulative)
    // interactions (pairs_on only)
    double ipaper[2];     // sum over interactions and steps of |sum Ft| v_I dt
    double ipaper_slip[2];// its slip part (share of |Ft| carried by contacts at the Coulomb limit)
    double interaction_steps;

    // state now, rebuilt in every force evaluation (reset by fix contact/energy)
    double elastic_n[2];
    double elastic_t[2];
    double n_contacts[2];
    double n_sliding;
    double n_plastic;
    double n_interactions;   // interactions of the last step (pairs_on only)

    // tangential springs of contacts that end: a contact's spring energy at its last step is kept
    // in its history (slot espring); a step's force evaluation sums, over the contacts it
    // advances, that slot before (e_t_kept) and after (e_t_upd) the step. Whatever the last
    // step held and this step did not keep belongs to contacts that ended -- separated within
    // one step, left the neighbour list, or a wall's history cleared -- and is booked as viscous
    // dissipation in close_springs() (fix contact/energy, end of every step).
    double e_t_upd[2], e_t_kept[2], e_t_last[2];
    bool have_last;

    // what the fix asks for (all off without it)
    bool budget_on;             // the scalar books above (friction ... elastic_t, counts)
    bool any_on;                // budget_on || hist_on || pairs_on: one test per contact when all off
    // histograms over (log10 v, log10 |Ft|) per kind
    bool hist_on;
    bool pairs_on;
    int nv, nf;                 // interior bins; arrays hold (nv+2)*(nf+2) with under/overflow
    double lv0, lv1, lf0, lf1;  // log10 ranges (F in the output unit: N, or N/m with a thickness)
    double inv_dlv, inv_dlf;
    double lf0_N;               // lf0 in log10 N: lf0 + log10(thickness), used for binning
    LogBins vbin, fbin;         // v and |Ft| [N] axes
    double dt;                  // time step [s] (set by the fix every step)
    std::vector<double> hist[2];    // C_N per bin
    std::vector<double> ihist[2];   // I_N per bin

    // body of each atom (FixMultisphere's per-atom body tag, -1 if none; NULL without
    // fix multisphere) and atom tags, refreshed by the fix before every force evaluation
    const int *body;
    const int *tag;

    ContactTally() : budget_on(false), any_on(false), hist_on(false), pairs_on(false), nv(0), nf(0), lv0(0), lv1(0), lf0(0), lf1(0),
                     inv_dlv(0), inv_dlf(0), lf0_N(0), dt(0), body(0), tag(0), npacc(0), hmask(0)
    { reset(); }

    void reset()
    {
        for (int k = 0; k < 2; k++)
        {
            friction[k] = paper[k] = paper_slip[k] = viscous[k] = plastic[k] = 0.0;
            ipaper[k] = ipaper_slip[k] = 0.0;
            std::fill(hist[k].begin(), hist[k].end(), 0.0);
            std::fill(ihist[k].begin(), ihist[k].end(), 0.0);
            queue[k].clear();
        }
        wall_work = plastic_events = slip_events = contact_steps = interaction_steps = 0.0;
        n_interactions = 0.0;
        for (int k = 0; k < 2; k++) e_t_upd[k] = e_t_kept[k] = e_t_last[k] = 0.0;
        have_last = false;
        clear_pairs();
        begin_step();
    }

    void begin_step()
    {
        for (int k = 0; k < 2; k++) elastic_n[k] = elastic_t[k] = n_contacts[k] = e_t_upd[k] = e_t_kept[k] = 0.0;
        n_sliding = n_plastic = 0.0;
    }

    // end of a step: book the springs of contacts that ended (see e_t_upd); the first step of a
    // process has no previous step to compare with
    void close_springs()
    {
        for (int k = 0; k < 2; k++)
        {
            if (have_last) viscous[k] += e_t_last[k] - e_t_kept[k];
            e_t_last[k] = e_t_upd[k];
        }
        have_last = true;
    }

    // fmin/fmax in the output unit; thickness > 0 makes it N/m (binning |Ft| / thickness);
    // contacts / pairs: which of the two histograms to keep
    void configure_histogram(double vmin, double vmax, int nv_, double fmin, double fmax, int nf_,
                             bool contacts, bool pairs, double thickness)
    {
        nv = nv_; nf = nf_;
        lv0 = std::log10(vmin); lv1 = std::log10(vmax);
        lf0 = std::log10(fmin); lf1 = std::log10(fmax);
        lf0_N = lf0 + (thickness > 0.0 ? std::log10(thickness) : 0.0);
        inv_dlv = nv / (lv1 - lv0);
        inv_dlf = nf / (lf1 - lf0);
        vbin.configure(lv0, inv_dlv, nv);
        fbin.configure(lf0_N, inv_dlf, nf);
        for (int k = 0; k < 2; k++)
        {
            hist[k].assign(contacts ? C_N*nbins() : 0, 0.0);
            ihist[k].assign(pairs ? I_N*nbins() : 0, 0.0);
        }
        switches(budget_on, contacts, pairs);
        if (pairs && hidx.empty()) resize_index(1024);
    }

    size_t nbins() const { return (size_t)(nv+2)*(nf+2); }

    void switches(bool budget, bool contacts, bool pairs)
    {
        budget_on = budget; hist_on = contacts; pairs_on = pairs;
        any_on = budget || contacts || pairs;
    }

    inline size_t bin_index(double v, double ft) const
    {
        return (size_t)vbin(v)*(nf+2) + fbin(ft);
    }

    // Contacts are queued in the force loop and binned in flush() (end of every step, and before
    // any output): the force loop only appends, and the binning loop, free of the contact
    // computation's dependencies, runs several contacts' bin look-ups and scatter-adds in parallel.
    struct Event { double v, ft, e_paper, e_friction, slip; };
    std::vector<Event> queue[2];

    inline void bin(int kind, double v, double ft, double e_paper, double e_friction, bool sliding)
    {
        if (!hist_on || (e_paper == 0.0 && e_friction == 0.0)) return;
        Event ev = { v, ft, e_paper, e_friction, sliding ? 1.0 : 0.0 };
        queue[kind].push_back(ev);
    }

    // ------------------------------------------------------------------------------------
    // interactions: contacts of one step grouped by (body, body) in an open-addressing hash
    // table that lives across steps (no allocation once grown); cleared in flush()
    // ------------------------------------------------------------------------------------
    struct PairAcc
    {
        uint64_t a, b;      // body keys, a < b; forces are on a, velocities of a relative to b
        double ft[3];       // sum of wa Ft_k (vector)
        double u[3];        // sum of wa |Fn_k| u_k, u_k = relative velocity at contact k
        double n[3];        // sum of wa |Fn_k| en_k
        double wfn;         // sum of wa |Fn_k|
        double ft_abs;      // sum of wa |Ft_k|
        double ft_slip;     // the same over contacts at the Coulomb limit
        double e_friction;  // sum of wa e_friction_k
        double count;       // sum of w (contacts)
        int kind;
        int hpos;           // its slot in the index
    };
    std::vector<PairAcc> pacc;
    size_t npacc;
    std::vector<int> hidx;          // slot -> index into pacc, -1 empty
    std::vector<uint64_t> hkey;     // 2 keys per slot
    size_t hmask;
    std::vector<const void*> walls; // one key per wall (mesh or primitive wall fix)

    // key of a partner: bit 0-1 kind (0 multisphere body, 1 lone atom, 2 wall)
    inline uint64_t body_key(int i) const
    {
        const int bd = body ? body[i] : -1;
        return bd >= 0 ? ((uint64_t)bd << 2) : (((uint64_t)(tag ? tag[i] : i) << 2) | 1u);
    }

    inline uint64_t wall_key(const void *w)
    {
        for (size_t k = 0; k < walls.size(); k++)
            if (walls[k] == w) return ((uint64_t)k << 2) | 2u;
        walls.push_back(w);
        return ((uint64_t)(walls.size()-1) << 2) | 2u;
    }

    static inline size_t hash2(uint64_t a, uint64_t b)
    {
        uint64_t h = a * 0x9E3779B97F4A7C15ULL ^ (b + 0x632BE59BD9B4E019ULL) * 0xC2B2AE3D27D4EB4FULL;
        return (size_t)(h ^ (h >> 29));
    }

    void resize_index(size_t cap)
    {
        hidx.assign(cap, -1);
        hkey.assign(2*cap, 0);
        hmask = cap - 1;
        for (size_t k = 0; k < npacc; k++)
        {
            size_t h = hash2(pacc[k].a, pacc[k].b) & hmask;
            while (hidx[h] >= 0) h = (h + 1) & hmask;
            hidx[h] = (int)k; hkey[2*h] = pacc[k].a; hkey[2*h+1] = pacc[k].b;
            pacc[k].hpos = (int)h;
        }
    }

    void clear_pairs()
    {
        for (size_t k = 0; k < npacc; k++) hidx[pacc[k].hpos] = -1;
        npacc = 0;
    }

    // one contact: ft = force on i [N] (area ratio applied), u = relative velocity of i to j at
    // the contact, en its normal; w count weight, wa energy/force weight (ghost half, area ratio)
    inline void add_pair_contact(int kind, uint64_t ki, uint64_t kj, double w, double wa,
                                 const double *ft, double fn_abs, const double *u, const double *en,
                                 double ft_abs, bool sliding, double e_friction)
    {
        double s = wa;
        if (ki > kj) { uint64_t t = ki; ki = kj; kj = t; s = -wa; }
        size_t h = hash2(ki, kj) & hmask;
        PairAcc *p;
        for (;;)
        {
            const int idx = hidx[h];
            if (idx < 0)
            {
                if (2*(npacc+1) > hidx.size()) { resize_index(2*hidx.size()); h = hash2(ki, kj) & hmask; continue; }
                if (npacc == pacc.size()) pacc.push_back(PairAcc());
                p = &pacc[npacc];
                std::memset(p, 0, sizeof(PairAcc));
                p->a = ki; p->b = kj; p->kind = kind; p->hpos = (int)h;
                hidx[h] = (int)npacc; hkey[2*h] = ki; hkey[2*h+1] = kj;
                npacc++;
                break;
            }
            if (hkey[2*h] == ki && hkey[2*h+1] == kj) { p = &pacc[idx]; break; }
            h = (h + 1) & hmask;
        }
        const double sf = s * fn_abs;
        p->ft[0] += s*ft[0]; p->ft[1] += s*ft[1]; p->ft[2] += s*ft[2];
        p->u[0] += sf*u[0];  p->u[1] += sf*u[1];  p->u[2] += sf*u[2];
        p->n[0] += sf*en[0]; p->n[1] += sf*en[1]; p->n[2] += sf*en[2];
        p->wfn += wa * fn_abs;
        p->ft_abs += wa * ft_abs;
        if (sliding) p->ft_slip += wa * ft_abs;
        p->e_friction += wa * e_friction;
        p->count += w;
    }

    // the step's interactions into the interaction histogram
    void flush_pairs()
    {
        n_interactions = (double)npacc;
        for (size_t k = 0; k < npacc; k++)
        {
            const PairAcc & p = pacc[k];
            double v = 0.0;
            if (p.wfn > 0.0)
            {
                const double inv = 1.0 / p.wfn;
                const double U[3] = { p.u[0]*inv, p.u[1]*inv, p.u[2]*inv };
                const double nn = std::sqrt(p.n[0]*p.n[0] + p.n[1]*p.n[1] + p.n[2]*p.n[2]);
                double un = 0.0, N[3] = { 0.0, 0.0, 0.0 };
                if (nn > 0.0)
                {
                    N[0] = p.n[0]/nn; N[1] = p.n[1]/nn; N[2] = p.n[2]/nn;
                    un = U[0]*N[0] + U[1]*N[1] + U[2]*N[2];
                }
                const double t0 = U[0] - un*N[0], t1 = U[1] - un*N[1], t2 = U[2] - un*N[2];
                v = std::sqrt(t0*t0 + t1*t1 + t2*t2);
            }
            const double F = std::sqrt(p.ft[0]*p.ft[0] + p.ft[1]*p.ft[1] + p.ft[2]*p.ft[2]);
            const double e = F * v * dt;
            const double phi = p.ft_abs > 0.0 ? p.ft_slip / p.ft_abs : 0.0;
            const double e_slip = e * phi;
            ipaper[p.kind] += e;
            ipaper_slip[p.kind] += e_slip;
            interaction_steps += 1.0;
            if (e == 0.0 && p.e_friction == 0.0) continue;
            double * const b = &ihist[p.kind][I_N * bin_index(v, F)];
            b[I_STICK] += e - e_slip;
            b[I_SLIP] += e_slip;
            b[I_FRICTION] += p.e_friction;
            b[I_COUNT] += 1.0;
            b[I_CONTACTS] += p.count;
        }
        clear_pairs();
    }

    void flush()
    {
        for (int kind = 0; kind < 2; kind++)
        {
            const size_t n = queue[kind].size();
            const Event * const q = n ? &queue[kind][0] : 0;
            double * const h = hist[kind].empty() ? 0 : &hist[kind][0];
            for (size_t k = 0; k < n; k++)
            {
                double * const b = h + C_N * bin_index(q[k].v, q[k].ft);
                const double es = q[k].e_paper * q[k].slip;
                b[C_STICK] += q[k].e_paper - es;
                b[C_SLIP] += es;
                b[C_FRICTION] += q[k].e_friction;
            }
            queue[kind].clear();
        }
        if (pairs_on) flush_pairs();
    }

    // the tally of one LAMMPS instance (created on first use)
    static ContactTally & of(LAMMPS_NS::LAMMPS *lmp);
};

// The incremental Mohr-Coulomb step shared by tangential rate_dependent and rate_state, once the
// friction coefficient xmu of this contact and step is known: the spring force -kt*shear, capped at
// xmu*|Fn| (the spring is shortened to the cap and the slipped work counted), else the dashpot added.
struct CoulombStep
{
    double Ft[3];          // tangential force on i
    double Ft_spring;      // spring force magnitude after the cap
    double Ft_friction;    // the Coulomb limit xmu |Fn|
    double e_friction;     // slip work of this step (update_history only)
    double Fdamp[3];       // dashpot force (0 while sliding)
    double vdamp[3];       // velocity across the dashpot (its work is Fdamp . vdamp dt): vtr here
    double vrel;           // |vtr|: the speed of mu(v), the paper's measure and the histogram
    bool sliding;
};

// Constants of a tangential sub-model that the tally needs: which books (PP/PW), the contact
// history slots of the previous dashpot force and of the spring energy, the spring stiffness,
// and the key of a primitive wall (the sub-model object itself).
struct TangentialSite
{
    int kind;
    int damp_offset;
    int espring_offset;
    const void *self;
};

// The shear-history increment of tangential history (identical arithmetic): add vtr dt and
// rotate the spring into the contact's tangent plane.
template <class SurfacesIntersectData>
inline void increment_shear(const SurfacesIntersectData &sidata, double *shear, double dt)
{
    const double enx = sidata.en[0], eny = sidata.en[1], enz = sidata.en[2];
    shear[0] += sidata.vtr1 * dt;
    shear[1] += sidata.vtr2 * dt;
    shear[2] += sidata.vtr3 * dt;
    const double rsht = shear[0]*enx + shear[1]*eny + shear[2]*enz;
    shear[0] -= rsht * enx;
    shear[1] -= rsht * eny;
    shear[2] -= rsht * enz;
}

// mu_of_v(v) is the friction coefficient at slip speed v = |vtr|, with mu_of_v >= mu_floor at every
// v: it is called only when the spring force exceeds mu_floor |Fn|, because below that the contact
// sticks whatever mu(v) is -- the branch and the force are those of always evaluating it.
template <class SurfacesIntersectData, class MuOfV>
inline CoulombStep coulomb_step(const SurfacesIntersectData &sidata, double *shear, double shrmag_old_sq,
                                double kt, double mu_floor, const MuOfV &mu_of_v, bool update_history)
{
    CoulombStep s;
    s.vrel = sqrt(sidata.vtr1*sidata.vtr1 + sidata.vtr2*sidata.vtr2 + sidata.vtr3*sidata.vtr3);
    const double shrmag = sqrt(shear[0]*shear[0] + shear[1]*shear[1] + shear[2]*shear[2]);
    double Ft1 = -(kt * shear[0]);
    double Ft2 = -(kt * shear[1]);
    double Ft3 = -(kt * shear[2]);

    const double Ft_shear = kt * shrmag;
    const double fn_abs = fabs(sidata.Fn);
    const double xmu = Ft_shear <= mu_floor * fn_abs ? mu_floor : mu_of_v(s.vrel);
    const double Ft_friction = xmu * fn_abs;

    double e_friction = 0.0, Ft_spring = Ft_shear;
    double Fdamp[3] = {0.0, 0.0, 0.0};
    bool sliding = false;
    if (Ft_shear > Ft_friction) {
      if (shrmag != 0.0) {
        const double ratio = Ft_friction / Ft_shear;
        Ft1 *= ratio;
        Ft2 *= ratio;
        Ft3 *= ratio;
        if (update_history)
        {
            shear[0] = -Ft1/kt;
            shear[1] = -Ft2/kt;
            shear[2] = -Ft3/kt;
            // work of the mean force over this step, (|Ft_old| + |Ft|)/2, along the
            // slipped displacement (|Ft_trial| - |Ft|)/kt: consistent with the
            // trapezoidal work of velocity Verlet, so the energy books close
            e_friction = 0.5 * (kt * sqrt(shrmag_old_sq) + Ft_friction) * (Ft_shear - Ft_friction) / kt;
        }
        Ft_spring = Ft_friction;
        sliding = true;
      }
      else Ft1 = Ft2 = Ft3 = 0.0;
    }
    else
    {
      const double gammat = sidata.gammat;
      Ft1 -= (gammat*sidata.vtr1);
      Ft2 -= (gammat*sidata.vtr2);
      Ft3 -= (gammat*sidata.vtr3);
      Fdamp[0] = -gammat*sidata.vtr1;
      Fdamp[1] = -gammat*sidata.vtr2;
      Fdamp[2] = -gammat*sidata.vtr3;
    }
    s.Ft[0] = Ft1; s.Ft[1] = Ft2; s.Ft[2] = Ft3;
    s.Ft_spring = Ft_spring; s.Ft_friction = Ft_friction; s.e_friction = e_friction;
    s.Fdamp[0] = Fdamp[0]; s.Fdamp[1] = Fdamp[1]; s.Fdamp[2] = Fdamp[2];
    s.vdamp[0] = sidata.vtr1; s.vdamp[1] = sidata.vtr2; s.vdamp[2] = sidata.vtr3;
    s.sliding = sliding;
    return s;
}

// The end of a tangential sub-model's surfacesIntersect shared by rate_dependent and rate_state:
// the energy tally of the contact (spring energy, slip, dashpot and paper work, the histograms, the
// block-pair interaction) and the force/torque application to the particles (and the wall work).
// cs: the step's tangential force on i and its parts; kt the spring stiffness; x the atom positions
// (the torque arm of non-spherical particles).
template <class SurfacesIntersectData, class ForceData>
inline void tally_and_apply_tangential(ContactTally &tally, SurfacesIntersectData &sidata,
                                       ForceData &i_forces, ForceData &j_forces, const CoulombStep &cs,
                                       const TangentialSite &site, double kt, int nlocal, double dt,
                                       bool update_history, double *const *x)
{
    const int kind = site.kind;
    const double Ft1 = cs.Ft[0], Ft2 = cs.Ft[1], Ft3 = cs.Ft[2];
    const double enx = sidata.en[0], eny = sidata.en[1], enz = sidata.en[2];
    const bool sliding = cs.sliding;
    const double e_friction = cs.e_friction;
    // energy tally: "stored now" on force evaluations of the run (computeflag: not in a pass of
    // compute pair/gran/local), the cumulative books only on real steps; each part only if the
    // fix asks for it (ContactTally: budget_on, hist_on, pairs_on)
    if (sidata.computeflag && tally.any_on)
    {
        double wa;
        const double w = contact_weight(sidata.is_wall, sidata.j, nlocal, sidata.area_ratio, wa);
        const double area = sidata.is_wall ? sidata.area_ratio : 1.0;
        // |Ft| is the Coulomb limit when sliding (no dashpot then)
        const double Ftmag = sliding ? cs.Ft_friction : sqrt(Ft1*Ft1 + Ft2*Ft2 + Ft3*Ft3);
        const double vrel = cs.vrel;
        const double e_paper = Ftmag * vrel * dt;
        double * const damp_old = &sidata.contact_history[site.damp_offset];
        if (tally.budget_on)
        {
            const double e_spring = kt > 0.0 ? 0.5 * cs.Ft_spring * cs.Ft_spring / kt : 0.0;   // kt = 0: no spring (stock models allow it)
            tally.elastic_t[kind] += wa * e_spring;
            if (update_history)
            {
                double & e_slot = sidata.contact_history[site.espring_offset];
                tally.e_t_kept[kind] += wa * e_slot;
                tally.e_t_upd[kind] += wa * e_spring;
                e_slot = e_spring;
                // trapezoidal work of the dashpot over the displacement vdamp dt
                const double e_viscous = -0.5 * ((damp_old[0] + cs.Fdamp[0]) * cs.vdamp[0] +
                                                 (damp_old[1] + cs.Fdamp[1]) * cs.vdamp[1] +
                                                 (damp_old[2] + cs.Fdamp[2]) * cs.vdamp[2]) * dt;
                tally.friction[kind] += wa * e_friction;
                tally.paper[kind] += wa * e_paper;
                tally.viscous[kind] += wa * e_viscous;
                tally.contact_steps += w;
                if (sliding) { tally.slip_events += w; tally.n_sliding += w; tally.paper_slip[kind] += wa * e_paper; }
            }
        }
        if (update_history)
        {
            // the last dashpot force is history whether booked or not (rate_state's force reads
            // it, and a fix defined later books its first step as one defined from the start)
            damp_old[0] = cs.Fdamp[0]; damp_old[1] = cs.Fdamp[1]; damp_old[2] = cs.Fdamp[2];
            tally.bin(kind, vrel, Ftmag * area, wa * e_paper, wa * e_friction, sliding);
            if (tally.pairs_on)
            {
                // one contact of the interaction of the two bodies (see contact_tally.h):
                // force on i, relative velocity of i to j at the contact point (vtr has the
                // spin terms; vn en adds the normal part), the wall keyed by its mesh/fix
                const double ft[3] = { Ft1, Ft2, Ft3 };
                const double u[3] = { sidata.vtr1 + sidata.vn*enx, sidata.vtr2 + sidata.vn*eny,
                                      sidata.vtr3 + sidata.vn*enz };
                const uint64_t ki = tally.body_key(sidata.i);
                const uint64_t kj = sidata.is_wall
                    ? tally.wall_key(sidata.fix_mesh ? (const void*)sidata.fix_mesh : site.self)
                    : tally.body_key(sidata.j);
                // wa carries the area ratio: ft, |Fn| and |Ft| become the applied forces
                tally.add_pair_contact(kind, ki, kj, w, wa, ft, fabs(sidata.Fn), u, sidata.en,
                                       Ftmag, sliding, e_friction);
            }
        }
    }
    else if (sidata.computeflag && update_history)
    {
        // no books asked for: only the history above
        double * const damp_old = &sidata.contact_history[site.damp_offset];
        damp_old[0] = cs.Fdamp[0]; damp_old[1] = cs.Fdamp[1]; damp_old[2] = cs.Fdamp[2];
    }

    // forces & torques
    const double tor1 = eny * Ft3 - enz * Ft2;
    const double tor2 = enz * Ft1 - enx * Ft3;
    const double tor3 = enx * Ft2 - eny * Ft1;

    double torque_i[3];
    double torque_j[3];
#ifdef NONSPHERICAL_ACTIVE_FLAG
    // the force acts at the contact point: arm (contact point - centre), as LIGGGHTS'
    // tangential_model_history.h; -r (n x Ft) holds for spheres only
    if (sidata.is_non_spherical)
    {
        const double Ft_i[3] = { Ft1, Ft2, Ft3 };
        double xci[3];
        LAMMPS_NS::vectorSubtract3D(sidata.contact_point, x[sidata.i], xci);
        LAMMPS_NS::vectorCross3D(xci, Ft_i, torque_i);
        if (!sidata.is_wall)
        {
            const double Ft_j[3] = { -Ft1, -Ft2, -Ft3 };
            double xcj[3];
            LAMMPS_NS::vectorSubtract3D(sidata.contact_point, x[sidata.j], xcj);
            LAMMPS_NS::vectorCross3D(xcj, Ft_j, torque_j);
        }
    }
    else
#endif
    {
        torque_i[0] = -sidata.cri * tor1;
        torque_i[1] = -sidata.cri * tor2;
        torque_i[2] = -sidata.cri * tor3;
        if (!sidata.is_wall)
        {
            torque_j[0] = -sidata.crj * tor1;
            torque_j[1] = -sidata.crj * tor2;
            torque_j[2] = -sidata.crj * tor3;
        }
    }

    if(sidata.is_wall)
    {
        const double area_ratio = sidata.area_ratio;
        i_forces.delta_F[0] += Ft1 * area_ratio;
        i_forces.delta_F[1] += Ft2 * area_ratio;
        i_forces.delta_F[2] += Ft3 * area_ratio;
        i_forces.delta_torque[0] += torque_i[0] * area_ratio;
        i_forces.delta_torque[1] += torque_i[1] * area_ratio;
        i_forces.delta_torque[2] += torque_i[2] * area_ratio;
        // work done by the wall on the particle this step (normal + tangential force so far)
        if (update_history && sidata.v_j && tally.budget_on)
            tally.wall_work += (i_forces.delta_F[0]*sidata.v_j[0] + i_forces.delta_F[1]*sidata.v_j[1] +
                                i_forces.delta_F[2]*sidata.v_j[2]) * dt;
    }
    else
    {
        i_forces.delta_F[0] += Ft1;
        i_forces.delta_F[1] += Ft2;
        i_forces.delta_F[2] += Ft3;
        j_forces.delta_F[0] += -Ft1;
        j_forces.delta_F[1] += -Ft2;
        j_forces.delta_F[2] += -Ft3;
        i_forces.delta_torque[0] += torque_i[0];
        i_forces.delta_torque[1] += torque_i[1];
        i_forces.delta_torque[2] += torque_i[2];

        j_forces.delta_torque[0] += torque_j[0];
        j_forces.delta_torque[1] += torque_j[1];
        j_forces.delta_torque[2] += torque_j[2];
    }
}

} // namespace Iceshear

#endif
