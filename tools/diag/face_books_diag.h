// iceshear diagnostic, NOT part of any build (tools/diag/README.md): per contact and step, the
// velocity-Verlet work of the whole contact (normal + tangential + face moment) against the energy
// tally's increments of the same contact (stored now and dissipated), by category.
#include <cstdio>
#include <cstdlib>
namespace FaceDiag {
  struct Acc { double sum[8]; double cnt[8]; double last_step; double snap[3]; long printed; double thr; bool on;
    long from, every, next_print; double fsum;
    Acc() { for (int k=0;k<8;k++) sum[k]=cnt[k]=0; last_step=-1; for(int k=0;k<3;k++) snap[k]=0; printed=0; fsum=0;
      const char *e = getenv("FACEDIAG"); on = e != 0; thr = e ? atof(e) : 0;
      const char *f = getenv("FACEDIAG_FROM"); from = f ? atol(f) : 0;
      const char *v = getenv("FACEDIAG_EVERY"); every = v ? atol(v) : 0; next_print = 0; }
    void report(long step) { static const char *nm[8] = {"steady","sjump","face_on","face_off","new","nonface","close","total"};
      fprintf(stderr, "FACEDIAG_SUM step %ld", step);
      for (int k=0;k<8;k++) fprintf(stderr, " %s %.0f %.6e", nm[k], cnt[k], sum[k]);
      fprintf(stderr, " face_own %.6e\n", fsum); }
    ~Acc() { if (on) report(-1); }
  };
  inline Acc & acc() { static Acc a; return a; }
}
