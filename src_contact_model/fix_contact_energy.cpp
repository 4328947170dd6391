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
   iceshear: fix contact/energy (see fix_contact_energy.h and
   docs/commands/fix_contact_energy.md)
------------------------------------------------------------------------- */

#include "fix_contact_energy.h"
#include "contact_tally.h"
#include "atom.h"
#include "neighbor.h"
#include "comm.h"
#include "error.h"
#include "fix_multisphere.h"
#include "force.h"
#include "modify.h"
#include "update.h"
#include <mpi.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

enum { NSCALAR = 24 };
// 2: measures of a bin interleaved; 3: stick/slip split of the paper measure, interaction
// histogram, thickness; 4: the springs held at the last step (e_t_last), so that contacts which end
// in the first step after a restart are booked (3 is still read, without them); 5: the budget and
// histogram switches (the contact histogram is stored only with `histogram yes`; 3 and 4 are read
// as budget yes, histogram yes)
static const int RESTART_VERSION = 5;
enum { NTOT = 18 };   // cumulative totals in a restart

FixContactEnergy::FixContactEnergy(LAMMPS *lmp, int narg, char **arg) :
  Fix(lmp, narg, arg),
  tally(Iceshear::ContactTally::of(lmp)),
  every(0), path("contact_energy_histogram.csv"),
  vmin(1e-9), vmax(1.0), fmin(1e-3), fmax(1e4), nv(90), nf(70),
  budget(true), contacts(true), pairs(false), thickness(0.0), fix_ms(NULL),
  reduced(NSCALAR, 0.0), reduced_valid(false), in_step(false)
{
  // one account per run: the tally is one per LAMMPS instance, so a second fix would book every
  // ended spring twice and reset the first's totals
  for (int i = 0; i < modify->nfix; i++)
    if (modify->fix[i] && strcmp(modify->fix[i]->style, "contact/energy") == 0) {
      char buf[256];
      snprintf(buf, sizeof(buf), "fix contact/energy: fix %s already keeps the books of this run "
               "(one contact/energy fix per run; unfix %s first or give this one its ID)",
               modify->fix[i]->id, modify->fix[i]->id);
      error->all(FLERR, buf);
    }

  bool every_given = false, file_given = false;
  int iarg = 3;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "every") == 0) {
      if (iarg+2 > narg) error->all(FLERR, "fix contact/energy: 'every' needs a value (steps >= 0)");
      every = force->inumeric(FLERR, arg[iarg+1]);
      if (every < 0) error->all(FLERR, "fix contact/energy: 'every' must be >= 0 steps (0 = end of run only)");
      every_given = every > 0;
      iarg += 2;
    } else if (strcmp(arg[iarg], "file") == 0) {
      if (iarg+2 > narg) error->all(FLERR, "fix contact/energy: 'file' needs a path");
      path = arg[iarg+1];
      file_given = true;
      iarg += 2;
    } else if (strcmp(arg[iarg], "vbins") == 0 || strcmp(arg[iarg], "fbins") == 0) {
      const bool isv = arg[iarg][0] == 'v';
      if (iarg+4 > narg) error->all(FLERR, isv ? "fix contact/energy: 'vbins' needs VMIN VMAX NV (m/s, m/s, count)"
                                               : "fix contact/energy: 'fbins' needs FMIN FMAX NF (N, N, count)");
      const double lo = force->numeric(FLERR, arg[iarg+1]);
      const double hi = force->numeric(FLERR, arg[iarg+2]);
      const int n = force->inumeric(FLERR, arg[iarg+3]);
      if (!(lo > 0.0) || !(hi > lo) || n < 1) {
        char buf[256];
        snprintf(buf, sizeof(buf), "fix contact/energy: %s %g %g %d is invalid: need 0 < min < max and count >= 1",
                 arg[iarg], lo, hi, n);
        error->all(FLERR, buf);
      }
      if (isv) { vmin = lo; vmax = hi; nv = n; } else { fmin = lo; fmax = hi; nf = n; }
      iarg += 4;
    } else if (strcmp(arg[iarg], "pairs") == 0 || strcmp(arg[iarg], "budget") == 0 ||
               strcmp(arg[iarg], "histogram") == 0) {
      if (iarg+2 > narg || (strcmp(arg[iarg+1], "yes") != 0 && strcmp(arg[iarg+1], "no") != 0)) {
        char buf[128];
        snprintf(buf, sizeof(buf), "fix contact/energy: '%s' needs yes or no", arg[iarg]);
        error->all(FLERR, buf);
      }
      const bool on = strcmp(arg[iarg+1], "yes") == 0;
      if (arg[iarg][0] == 'p') pairs = on;
      else if (arg[iarg][0] == 'b') budget = on;
      else contacts = on;
      iarg += 2;
    } else if (strcmp(arg[iarg], "pairfile") == 0) {
      if (iarg+2 > narg) error->all(FLERR, "fix contact/energy: 'pairfile' needs a path");
      pairpath = arg[iarg+1];
      pairs = true;
      iarg += 2;
    } else if (strcmp(arg[iarg], "thickness") == 0) {
      if (iarg+2 > narg) error->all(FLERR, "fix contact/energy: 'thickness' needs a value (m, > 0)");
      thickness = force->numeric(FLERR, arg[iarg+1]);
      if (!(thickness > 0.0)) {
        char buf[256];
        snprintf(buf, sizeof(buf), "fix contact/energy: thickness %g is invalid: need > 0 m", thickness);
        error->all(FLERR, buf);
      }
      iarg += 2;
    } else {
      char buf[256];
      snprintf(buf, sizeof(buf), "fix contact/energy: unknown keyword '%s' "
               "(allowed: budget, histogram, pairs, every, file, vbins, fbins, pairfile, thickness)", arg[iarg]);
      error->all(FLERR, buf);
    }
  }
  if (pairs && pairpath.empty()) {
    // histogram.csv -> histogram_pairs.csv; other names get _pairs.csv appended
    const size_t n = path.size();
    if (n >= 4 && path.compare(n-4, 4, ".csv") == 0) pairpath = path.substr(0, n-4) + "_pairs.csv";
    else pairpath = path + "_pairs.csv";
  }
  if (pairs && pairpath == path && contacts)
    error->all(FLERR, "fix contact/energy: 'pairfile' must differ from 'file'");
  // what is not asked for is not computed; a keyword that only serves it is a mistake in the deck
  if (file_given && !contacts)
    error->all(FLERR, "fix contact/energy: 'file' names the contact histogram, which 'histogram no' turns off "
               "(drop 'file', or give 'histogram yes')");
  if (every_given && !contacts && !pairs)
    error->all(FLERR, "fix contact/energy: 'every' writes the histograms, and 'histogram no' with 'pairs no' "
               "keeps none (drop 'every', or ask for a histogram)");

  vector_flag = 1;
  size_vector = NSCALAR;
  global_freq = 1;
  extvector = 0;
  restart_global = 1;

  // a new fix starts a new account (a restart overwrites it in restart())
  tally.configure_histogram(vmin, vmax, nv, fmin, fmax, nf, contacts, pairs, thickness);
  tally.switches(budget, contacts, pairs);
  tally.reset();
}

FixContactEnergy::~FixContactEnergy()
{
  tally.flush();
  tally.switches(false, false, false);
  tally.body = NULL;
  tally.tag = NULL;
}

int FixContactEnergy::setmask()
{
  int mask = 0;
  mask |= PRE_FORCE;
  mask |= END_OF_STEP;
  mask |= POST_RUN;
  return mask;
}

void FixContactEnergy::init()
{
  if (force->newton_pair)
    error->all(FLERR, "fix contact/energy assumes 'newton off' (pair contacts with ghosts are halved)");
  // bodies: FixMultisphere's per-atom body tag (every clump, the lid included); atoms outside
  // a clump are bodies of their own
  fix_ms = pairs ? static_cast<FixMultisphere*>(modify->find_fix_style("multisphere", 0)) : NULL;
  if (pairs && comm->nprocs > 1 && comm->me == 0)
    error->warning(FLERR, "fix contact/energy: with 'pairs yes' on several MPI ranks an interaction whose "
                   "contacts are computed on different ranks is binned as several partial interactions");
}

void FixContactEnergy::refresh_atom_pointers(bool setup)
{
  tally.dt = update->dt;
  if (!pairs) return;
  // per-atom arrays move only when atoms are exchanged or arrays grow, i.e. on re-neighbouring
  // steps (pre_force runs after the neighbour build); extract("body") costs a loop over the
  // atoms and an MPI_Allreduce (Atom::tag_max), so it is not fetched on the other steps
  if (!setup && neighbor->ago != 0 && tally.tag == atom->tag) return;
  tally.tag = atom->tag;
  int l1 = 0, l2 = 0;
  tally.body = fix_ms ? static_cast<const int*>(fix_ms->extract("body", l1, l2)) : NULL;
}

// "stored now" sums are rebuilt by every force evaluation. From here to this fix's end_of_step the
// sub-models (pair and wall fixes) add to the tally, so compute_vector() reduces afresh on every
// call (in_step); the set-up step too, whose readers may run between the fixes' setup().
void FixContactEnergy::setup_pre_force(int)
{
  tally.begin_step(); refresh_atom_pointers(true);
  in_step = true; reduced_valid = false;
}
void FixContactEnergy::pre_force(int)
{
  tally.begin_step(); refresh_atom_pointers(false);
  in_step = true; reduced_valid = false;
}

void FixContactEnergy::end_of_step()
{
  if (budget) tally.close_springs();
  tally.flush();
  in_step = false; reduced_valid = false;
  if (every > 0 && update->ntimestep % every == 0) write_histogram();
}

void FixContactEnergy::post_run()
{
  write_histogram();
}

void FixContactEnergy::reduce_scalars()
{
  double local[NSCALAR] = {
    tally.friction[0], tally.friction[1], tally.paper[0], tally.paper[1],
    tally.viscous[0] + tally.viscous[1], tally.plastic[0] + tally.plastic[1],
    tally.elastic_n[0] + tally.elastic_n[1], tally.elastic_t[0] + tally.elastic_t[1],
    tally.wall_work, tally.n_contacts[0], tally.n_contacts[1], tally.n_sliding, tally.n_plastic,
    tally.slip_events, tally.plastic_events, tally.contact_steps,
    tally.paper_slip[0], tally.paper_slip[1], tally.ipaper[0], tally.ipaper[1],
    tally.ipaper_slip[0], tally.ipaper_slip[1], tally.n_interactions, tally.interaction_steps };
  MPI_Allreduce(local, &reduced[0], NSCALAR, MPI_DOUBLE, MPI_SUM, world);
}

// k = 0-based index into the global vector: 0..17 the budget, 18..23 the interactions
static const char *const VECTOR_NAMES[NSCALAR] = {
  "friction_pp", "friction_pw", "paper_pp", "paper_pw", "viscous", "plastic", "elastic_n", "elastic_t",
  "wall_work", "contacts_pp", "contacts_pw", "sliding", "plastic_now", "slip_events", "plastic_events",
  "contact_steps", "paper_slip_pp", "paper_slip_pw", "ipaper_pp", "ipaper_pw", "ipaper_slip_pp",
  "ipaper_slip_pw", "interactions", "interaction_steps" };

double FixContactEnergy::compute_vector(int i)
{
  if ((i < 18 && !budget) || (i >= 18 && !pairs)) {
    char buf[256];
    snprintf(buf, sizeof(buf), "fix contact/energy: f_%s[%d] (%s) is not computed: this fix was given '%s no' "
             "(give '%s yes' to book it)", id, i+1, VECTOR_NAMES[i], i < 18 ? "budget" : "pairs",
             i < 18 ? "budget" : "pairs");
    error->all(FLERR, buf);
  }
  // one MPI reduction per output step, not one per element read (a deck reads several): the
  // reduction stays valid until the tally can change again (the next force evaluation)
  if (in_step || !reduced_valid) {
    reduce_scalars();
    reduced_valid = !in_step;
  }
  return reduced[i];
}

static double edge(double lo, double hi, int n, int k)
{
  // edge k of n log bins; k = 0 .. n; outside: -inf / inf
  if (k < 0) return -INFINITY;
  if (k > n) return INFINITY;
  return lo + (hi - lo) * k / n;
}

void FixContactEnergy::write_histogram()
{
  tally.flush();
  if (contacts) write_file(path, tally.hist, Iceshear::ContactTally::C_N, false);
  if (pairs) write_file(pairpath, tally.ihist, Iceshear::ContactTally::I_N, true);
}

void FixContactEnergy::write_file(const std::string &fname, const std::vector<double> *h, int nmeas, bool pairfile)
{
  typedef Iceshear::ContactTally T;
  const size_t nval = (size_t)nmeas*(nv+2)*(nf+2);
  std::vector<double> sum[2];
  for (int k = 0; k < 2; k++) {
    sum[k].assign(nval, 0.0);
    MPI_Reduce(const_cast<double*>(&h[k][0]), &sum[k][0], (int)nval, MPI_DOUBLE, MPI_SUM, 0, world);
  }
  if (comm->me != 0) return;

  const std::string tmp = fname + ".tmp";
  FILE *fp = fopen(tmp.c_str(), "w");
  if (!fp) {
    char buf[512];
    snprintf(buf, sizeof(buf), "fix contact/energy: cannot write histogram file %s (does its directory exist?)", tmp.c_str());
    error->one(FLERR, buf);
  }
  // per metre of thickness: energies J/m (the F edges already are in N/m)
  const double es = thickness > 0.0 ? 1.0 / thickness : 1.0;
  const double lv0 = tally.lv0, lv1 = tally.lv1, lf0 = tally.lf0, lf1 = tally.lf1;
  fprintf(fp, "contact,iv,if,logv_lo,logv_hi,logf_lo,logf_hi,e_paper,e_friction,e_paper_slip,e_paper_stick%s\n",
          pairfile ? ",n_interactions,n_contacts" : "");
  const char *names[2] = {"pp", "pw"};
  for (int k = 0; k < 2; k++)
    for (int iv = 0; iv < nv+2; iv++)
      for (int jf = 0; jf < nf+2; jf++) {
        const double *b = &sum[k][(size_t)nmeas*((size_t)iv*(nf+2) + jf)];
        // same slot order in both layouts: stick, slip, friction
        const double stick = b[T::C_STICK] * es, slip = b[T::C_SLIP] * es, fr = b[T::C_FRICTION] * es;
        // iv = 0 is underflow (-inf, lv0), iv = nv+1 overflow (lv1, inf)
        fprintf(fp, "%s,%d,%d,%.6g,%.6g,%.6g,%.6g,%.10e,%.10e,%.10e,%.10e", names[k], iv, jf,
                edge(lv0, lv1, nv, iv-1), edge(lv0, lv1, nv, iv) , edge(lf0, lf1, nf, jf-1), edge(lf0, lf1, nf, jf),
                stick + slip, fr, slip, stick);
        if (pairfile) fprintf(fp, ",%.10g,%.10g", b[T::I_COUNT], b[T::I_CONTACTS]);
        fputc('\n', fp);
      }
  fclose(fp);
  if (rename(tmp.c_str(), fname.c_str()) != 0)
    error->one(FLERR, "fix contact/energy: could not rename histogram file into place");
}

/* restart: version, settings, cumulative scalars and histograms (summed over ranks) */

void FixContactEnergy::write_restart(FILE *fp)
{
  tally.flush();
  std::vector<double> buf;
  buf.push_back(RESTART_VERSION);
  buf.push_back(vmin); buf.push_back(vmax); buf.push_back(nv);
  buf.push_back(fmin); buf.push_back(fmax); buf.push_back(nf);
  buf.push_back(pairs ? 1.0 : 0.0); buf.push_back(thickness);
  buf.push_back(contacts ? 1.0 : 0.0); buf.push_back(budget ? 1.0 : 0.0);
  double loc[NTOT] = { tally.friction[0], tally.friction[1], tally.paper[0], tally.paper[1],
                       tally.viscous[0], tally.viscous[1], tally.plastic[0], tally.plastic[1],
                       tally.wall_work, tally.slip_events, tally.plastic_events, tally.contact_steps,
                       tally.paper_slip[0], tally.paper_slip[1], tally.ipaper[0], tally.ipaper[1],
                       tally.ipaper_slip[0], tally.ipaper_slip[1] };
  double glob[NTOT];
  MPI_Allreduce(loc, glob, NTOT, MPI_DOUBLE, MPI_SUM, world);
  double is = tally.interaction_steps, is_g;
  MPI_Allreduce(&is, &is_g, 1, MPI_DOUBLE, MPI_SUM, world);
  for (int i = 0; i < NTOT; i++) buf.push_back(glob[i]);
  buf.push_back(is_g);
  const std::vector<double> *hs[2] = { tally.hist, tally.ihist };
  for (int set = 0; set < 2; set++)
    for (int k = 0; k < 2; k++) {
      if (set == 0 ? !contacts : !pairs) continue;
      const std::vector<double> &h = hs[set][k];
      std::vector<double> s(h.size(), 0.0);
      MPI_Allreduce(const_cast<double*>(&h[0]), &s[0], (int)h.size(), MPI_DOUBLE, MPI_SUM, world);
      buf.insert(buf.end(), s.begin(), s.end());
    }
  // the springs of the last step's contacts, against which the first step after a restart finds
  // the contacts that ended (ContactTally::close_springs)
  double et[2] = { tally.e_t_last[0], tally.e_t_last[1] }, et_g[2];
  MPI_Allreduce(et, et_g, 2, MPI_DOUBLE, MPI_SUM, world);
  buf.push_back(tally.have_last ? 1.0 : 0.0);
  buf.push_back(et_g[0]); buf.push_back(et_g[1]);
  if (comm->me == 0) {
    int size = (int)(buf.size() * sizeof(double));
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(&buf[0], sizeof(double), buf.size(), fp);
  }
}

void FixContactEnergy::restart(char *raw)
{
  double *b = (double *) raw;
  const int version = (int)b[0];
  reduced_valid = false;
  if (version != RESTART_VERSION && version != 4 && version != 3)
    error->all(FLERR, "fix contact/energy: restart file written by another version of this fix");
  // versions 3 and 4 always kept the budget and the contact histogram
  const bool r_contacts = version >= 5 ? b[9] != 0.0 : true;
  const bool r_budget = version >= 5 ? b[10] != 0.0 : true;
  if (b[1] != vmin || b[2] != vmax || (int)b[3] != nv || b[4] != fmin || b[5] != fmax || (int)b[6] != nf
      || (b[7] != 0.0) != pairs || b[8] != thickness || r_contacts != contacts || r_budget != budget) {
    char buf[512];
    snprintf(buf, sizeof(buf), "fix contact/energy: the restart was written with budget %s histogram %s "
             "vbins %g %g %d fbins %g %g %d pairs %s thickness %g; use the same settings to continue its books",
             r_budget ? "yes" : "no", r_contacts ? "yes" : "no",
             b[1], b[2], (int)b[3], b[4], b[5], (int)b[6], b[7] != 0.0 ? "yes" : "no", b[8]);
    error->all(FLERR, buf);
  }
  // totals live on rank 0 only, so sums over ranks stay right
  const double m = comm->me == 0 ? 1.0 : 0.0;
  double *s = b + (version >= 5 ? 11 : 9);
  tally.friction[0] = m*s[0];   tally.friction[1] = m*s[1];
  tally.paper[0] = m*s[2];      tally.paper[1] = m*s[3];
  tally.viscous[0] = m*s[4];    tally.viscous[1] = m*s[5];
  tally.plastic[0] = m*s[6];    tally.plastic[1] = m*s[7];
  tally.wall_work = m*s[8];
  tally.slip_events = m*s[9];
  tally.plastic_events = m*s[10];
  tally.contact_steps = m*s[11];
  tally.paper_slip[0] = m*s[12]; tally.paper_slip[1] = m*s[13];
  tally.ipaper[0] = m*s[14];     tally.ipaper[1] = m*s[15];
  tally.ipaper_slip[0] = m*s[16]; tally.ipaper_slip[1] = m*s[17];
  tally.interaction_steps = m*s[18];
  double *h = s + NTOT + 1;
  std::vector<double> *hs[2] = { tally.hist, tally.ihist };
  for (int set = 0; set < 2; set++)
    for (int k = 0; k < 2; k++) {
      if (set == 0 ? !contacts : !pairs) continue;
      std::vector<double> &dst = hs[set][k];
      for (size_t i = 0; i < dst.size(); i++) dst[i] = m*h[i];
      h += dst.size();
    }
  if (version >= 4)
  {
    tally.have_last = h[0] != 0.0;
    tally.e_t_last[0] = m*h[1];
    tally.e_t_last[1] = m*h[2];
  }
  else if (comm->me == 0)
    error->warning(FLERR, "fix contact/energy: a restart of version 3 does not hold the last step's "
                   "springs: those of contacts that end in the first step are not booked");
}
