/* ----------------------------------------------------------------------
   iceshear: per-run energy tally of our contact sub-models.

   One ContactTally per LAMMPS instance. The sub-models (normal evp,
   tangential rate_dependent) add to it inside the force loop; fix
   contact/energy configures the histograms, resets the "stored now" sums
   before every force evaluation, reduces over MPI ranks, writes files and
   restarts. Without the fix the scalar totals still accumulate (cheap) and
   no histogram is binned.

   Index 0 = particle-particle contacts, 1 = particle-wall contacts.
------------------------------------------------------------------------- */

#ifndef ICESHEAR_CONTACT_TALLY_H
#define ICESHEAR_CONTACT_TALLY_H

#include <cmath>
#include <cstring>
#include <stdint.h>
#include <vector>

namespace LAMMPS_NS { class LAMMPS; }

namespace Iceshear {

// log10 to ~1e-4 decades from the exponent bits plus a polynomial in the mantissa:
// good enough for 10 bins/decade and ~10x cheaper than std::log10 in the force loop.
inline double fast_log10(double x)
{
    union { double d; uint64_t u; } b;
    b.d = x;
    const int e = (int)((b.u >> 52) & 0x7ff) - 1023;
    b.u = (b.u & 0x000fffffffffffffULL) | 0x3ff0000000000000ULL;   // mantissa m in [1,2)
    const double m = b.d;
    // log2(m) by a degree-5 fit on [1,2), max error ~2e-5 (in log2)
    const double t = m - 1.0;
    const double l2 = t*(1.4425449 + t*(-0.7181452 + t*(0.4575485 + t*(-0.2779042 + t*(0.1217970 + t*(-0.0258411))))));
    return (e + l2) * 0.30102999566398120;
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

struct ContactTally
{
    enum { PP = 0, PW = 1 };

    // cumulative since reset [J]
    double friction[2];   // work of Ft over the slipped part of the tangential displacement
    double paper[2];      // paper's measure: sum of |Ft| v dt over every contact and step
    double viscous[2];    // normal + tangential dashpots
    double plastic[2];    // normal force above the plastic limit
    double wall_work;     // work done by (moving) walls on particles: sum F_on_particle . v_wall dt
    double plastic_events;// contact-steps in which the plastic limit was active (cumulative)
    double slip_events;   // contact-steps at the Coulomb limit (cumulative)
    double contact_steps; // contact-steps counted (cumulative)

    // state now, rebuilt in every force evaluation (reset by fix contact/energy)
    double elastic_n[2];
    double elastic_t[2];
    double n_contacts[2];
    double n_sliding;
    double n_plastic;

    // histograms over (log10 v, log10 |Ft|) per kind; the two measures of a bin are adjacent
    // (index 2*bin + 0 = paper, 2*bin + 1 = friction) so one binning touches one cache line
    bool hist_on;
    int nv, nf;                 // interior bins; arrays hold (nv+2)*(nf+2) with under/overflow
    double lv0, lv1, lf0, lf1;  // log10 ranges
    double inv_dlv, inv_dlf;
    std::vector<double> hist[2];

    ContactTally() : hist_on(false), nv(0), nf(0), lv0(0), lv1(0), lf0(0), lf1(0), inv_dlv(0), inv_dlf(0)
    { reset(); }

    void reset()
    {
        for (int k = 0; k < 2; k++)
        {
            friction[k] = paper[k] = viscous[k] = plastic[k] = 0.0;
            std::fill(hist[k].begin(), hist[k].end(), 0.0);
            queue[k].clear();
        }
        wall_work = plastic_events = slip_events = contact_steps = 0.0;
        begin_step();
    }

    void begin_step()
    {
        for (int k = 0; k < 2; k++) elastic_n[k] = elastic_t[k] = n_contacts[k] = 0.0;
        n_sliding = n_plastic = 0.0;
    }

    void configure_histogram(double vmin, double vmax, int nv_, double fmin, double fmax, int nf_)
    {
        nv = nv_; nf = nf_;
        lv0 = std::log10(vmin); lv1 = std::log10(vmax);
        lf0 = std::log10(fmin); lf1 = std::log10(fmax);
        inv_dlv = nv / (lv1 - lv0);
        inv_dlf = nf / (lf1 - lf0);
        for (int k = 0; k < 2; k++)
            hist[k].assign(2*nbins(), 0.0);
        hist_on = true;
    }

    size_t nbins() const { return (size_t)(nv+2)*(nf+2); }

    // bin index with 0 = underflow, n+1 = overflow
    static inline int bin_of(double x, double lo, double inv_d, int n)
    {
        if (!(x > 0.0)) return 0;
        const double u = (fast_log10(x) - lo) * inv_d;
        if (u < 0.0) return 0;
        if (u >= n) return n + 1;
        return 1 + (int)u;
    }

    // Contacts are queued in the force loop and binned in flush() (end of every step, and before
    // any output): the force loop only appends, and the binning loop, free of the contact
    // computation's dependencies, runs several contacts' logs and scatter-adds in parallel.
    struct Event { double v, ft, e_paper, e_friction; };
    std::vector<Event> queue[2];

    inline void bin(int kind, double v, double ft, double e_paper, double e_friction)
    {
        if (!hist_on || (e_paper == 0.0 && e_friction == 0.0)) return;
        Event ev = { v, ft, e_paper, e_friction };
        queue[kind].push_back(ev);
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
                const int iv = bin_of(q[k].v, lv0, inv_dlv, nv);
                const int jf = bin_of(q[k].ft, lf0, inv_dlf, nf);
                double * const b = h + 2*((size_t)iv*(nf+2) + jf);
                b[0] += q[k].e_paper;
                b[1] += q[k].e_friction;
            }
            queue[kind].clear();
        }
    }

    // the tally of one LAMMPS instance (created on first use)
    static ContactTally & of(LAMMPS_NS::LAMMPS *lmp);
};

} // namespace Iceshear

#endif
