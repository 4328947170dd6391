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
   iceshear: fix contact/energy — energy totals and dissipation histograms
   of the evp / rate_dependent contact sub-models.

   fix ID group contact/energy keyword value ...
     budget yes|no           the energy books, global vector 1-18 (default yes)
     histogram yes|no        the contact histogram, file PATH (default yes)
     pairs yes|no            the block-pair interaction histogram and vector 19-24 (default no)
     every N                 write the histogram file every N steps (default 0: end of run only)
     file PATH               histogram file (CSV; default contact_energy_histogram.csv)
     vbins VMIN VMAX NV      log10 bins of slip rate [m/s] (default 1e-9 1 90)
     fbins FMIN FMAX NF      log10 bins of |Ft| [N, or N/m with thickness] (default 1e-3 1e4 70)
     pairfile PATH           its file (default: PATH of `file` with _pairs before .csv; implies pairs yes)
     thickness T             histograms per metre of thickness T [m]: F in N/m, energies in J/m

   Global vector (see docs/commands/fix_contact_energy.md): 1 friction_pp, 2 friction_pw,
   3 paper_pp, 4 paper_pw, 5 viscous, 6 plastic, 7 elastic_n, 8 elastic_t,
   9 wall_work, 10 contacts_pp, 11 contacts_pw, 12 sliding, 13 plastic_now,
   14 slip_events, 15 plastic_events, 16 contact_steps, 17 paper_slip_pp, 18 paper_slip_pw,
   19 ipaper_pp, 20 ipaper_pw, 21 ipaper_slip_pp, 22 ipaper_slip_pw, 23 interactions,
   24 interaction_steps.
------------------------------------------------------------------------- */

#ifdef FIX_CLASS

FixStyle(contact/energy,FixContactEnergy)

#else

#ifndef LMP_FIX_CONTACT_ENERGY_H
#define LMP_FIX_CONTACT_ENERGY_H

#include "fix.h"
#include <string>
#include <vector>

namespace Iceshear { struct ContactTally; }

namespace LAMMPS_NS {

class FixContactEnergy : public Fix {
 public:
  FixContactEnergy(class LAMMPS *, int, char **);
  ~FixContactEnergy();
  int setmask();
  void init();
  void setup_pre_force(int);
  void pre_force(int);
  void end_of_step();
  void post_run();
  double compute_vector(int);
  void write_restart(FILE *);
  void restart(char *);

 private:
  Iceshear::ContactTally &tally;
  int every;
  std::string path, pairpath;
  double vmin, vmax, fmin, fmax;
  int nv, nf;
  bool budget, contacts, pairs; // what the run asks for: books, contact histogram, pair histogram
  double thickness;             // 0: histograms in N and J
  class FixMultisphere *fix_ms;
  std::vector<double> reduced;   // MPI-summed copy of the scalars
  bool reduced_valid;           // reduced holds the tally as it is (no force evaluation since)
  bool in_step;                 // between pre_force and end_of_step: the tally is changing

  void reduce_scalars();
  void write_histogram();
  void write_file(const std::string &, const std::vector<double> *, int nmeas, bool pairfile);
  void refresh_atom_pointers(bool setup);
};

}

#endif
#endif
