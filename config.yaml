# iceshear campaign configuration (validated against workflow/schemas/config.schema.yaml
# and analysis/setup/checks.py before any job starts). Units are SI unless stated.
# Adding a friction case, a seed or a block size is an edit of this file only.

# --- friction cases (ice-ice; ice-wall friction is the same, as in the paper's Table 1) ---
friction_cases:
  mu0.1:
    law: constant
    mu: 0.1                  # [-] friction coefficient
    style: {color: red, marker: o, label: "μ = 0.1"}
  mu0.4:
    law: constant
    mu: 0.4                  # [-]
    style: {color: green, marker: s, label: "μ = 0.4"}
  mu0.7:
    law: constant
    mu: 0.7                  # [-]
    style: {color: blue, marker: D, label: "μ = 0.7"}
  ratedep:
    law: rate_dependent      # eq. 1 of the paper: log-linear in v between v_low and v_high
    mu_slow: 0.7             # [-]   mu for v <= v_low
    mu_fast: 0.1             # [-]   mu for v >= v_high
    v_low: 1.0e-6            # [m/s]
    v_high: 1.0e-2           # [m/s]
    allow_mu_fast_above_slow: false   # velocity-strengthening law must be asked for explicitly
    style: {color: black, marker: "^", label: "rate-dependent"}
  ratestate:
    law: rate_state          # rate-and-state with memory (docs/commands/tangential_model_rate_state.md)
    mu0: 0.872               # [-]   Lishman, Sammonds & Feltham 2011 (JGR 116, C05011)
    A: 0.310                 # [-]   direct effect, same source
    B: 0.382                 # [-]   evolution effect, same source
    V0: 1.0e-3               # [m/s] reference speed: not in the sources we read, our choice
    Dc: 1.0e-5               # [m]   critical slip: our choice (small: relaxation time ~ t_c above 1e-6 m/s)
    t_c: 10.0                # [s]   critical slip time, Lishman et al. 2013 (CRST 90-91): memory ~10 s
    evolution: slip_time     # aging | slip_time (Lishman et al. 2013: constant slip time for ice)
    mu_max: 5.0              # [-]   upper bound of mu (a safeguard; our choice)
    v_init_min: 1.0e-6       # [m/s] floor of a new contact's first slip speed for its initial state (our choice)
    style: {color: darkorange, marker: v, label: "rate-and-state"}

# --- block sizes (rectangular ice blocks built as rigid sphere clumps) ---
block_sizes:
  small:
    width: 0.02              # [m] short side
    height: 0.03             # [m] long side
    resolution: 2            # [-] clump resolution: spheres along the block's short side (tools/make_templates.py --n)
    ratio: 2                 # [-] sphere diameter / sphere spacing of the clump (make_templates.py --ratio)
    orientations: 12         # [-] pre-rotated templates, 180/N deg apart (1..12; make_templates.py --orientations)
    dt: 5.0e-6               # [s] time step (stable dt <= 7e-6 s measured for small blocks; the check
                             #     accepts <= 6.9e-6 s = dt_safety x dt_c, see docs/pipeline.md)
  large:
    width: 0.04              # [m]
    height: 0.06             # [m]
    resolution: 2            # [-]
    ratio: 2                 # [-]
    orientations: 12         # [-]
    dt: 4.0e-6               # [s] (stable dt <= 1e-5 s measured for large blocks; the check accepts <= 1.38e-5 s).
                             #     Halved from 8e-6 s (issue 21 1b): the dt-convergence study (results/dt_convergence/
                             #     report.md, commit 89be803) found mu0.1's mean force, sawtooth index and the ratios
                             #     against mu0.1 moved beyond their seed scatter from 8e-6 to 4e-6 s; from 4e-6 to
                             #     2e-6 s (mu0.1, the same 3 packings) none of them did.

# --- what runs: the campaign is cases x sizes x seeds (names must be defined above) ---
cases: [mu0.1, mu0.4, mu0.7, ratedep, ratestate]
sizes: [large, small]
seeds: [1, 2]                # random seeds of the packing (initial block arrangement)

# --- shear box ---
box:
  length: 0.6                # [m] rubble length L
  target_height: 0.4         # [m] target rubble height H after settling
  thickness: 0.0             # [m] out-of-plane thickness of blocks and lid; 0 = the clump's sphere diameter
                             #     (make_templates.py default). Forces are per this thickness.
  flange: 0.08               # [m] flange width of the box halves (inputs/lib/walls.in); must exceed loading.displacement

# --- loading ---
loading:
  sigma_n: 5760.0            # [Pa] confining pressure on the lid
  shear_velocity: 0.02       # [m/s] velocity of the upper half of the box
  displacement: 0.06         # [m] total shear displacement (3 s at 0.02 m/s)
  ramp_time: 0.05            # [s] the upper box's speed ramps linearly 0 -> shear_velocity over this time
                             #     (0 = a step); the run is ramp_time/2 longer so the displacement is reached

# --- contact / material (paper's Table 1) ---
material:
  density: 917.0             # [kg/m^3] ice
  normal_stiffness: 4.0e+8   # [Pa]
  tangential_stiffness: 1.5e+8 # [Pa]
  plastic_limit: 2.0e+8      # [Pa]
  damping_ratio: 0.3         # [-] fraction of critical damping (normal and tangential)
  tangential_damping: true   # tangential dashpot of sticking contacts (false: none; the shear only,
                             #   the packing keeps it; docs/pipeline.md, Diagnostics)
  mu_pack: 0.4               # [-] ice-ice and ice-wall friction while packing (all cases share the packing)
  gravity: 9.81              # [m/s^2]

# --- numerics ---
numerics:
  settle_time: 1.0           # [s] settling time of the packing under gravity + lid
  reconsolidation:           # each case's specimen brought to rest under the lid with its own friction
    enabled: true            #   before the shear (the packing is made with mu_pack; docs/decks.md)
    min_time: 0.1            # [s] at least this long
    max_time: 2.0            # [s] at most this long (stops earlier once KE < the packing's KE criterion)
  timeseries_interval: 1.0e-3  # [s] timeseries.csv output interval (>= 1 kHz)
  dump_interval: 0.1         # [s] sphere dump interval
  checkpoint_interval: 0.25  # [s] restart file interval (resume point of a killed run)
  progress_interval: 0.05    # [s] simulated time between progress lines (time, %, ETA) in the log
  histogram_interval: 0.1    # [s] interval at which the engine rewrites histogram.csv (it also writes at the end)
                             #     (bins: the engine's defaults of fix contact/energy)
  dt_safety: 0.5             # [-] block_sizes.*.dt must be <= dt_safety x the contact's critical step dt_c
                             #     (dt_c from stiffness, damping and sphere mass: docs/pipeline.md)

# --- analysis ---
analysis:
  # the paper's findings compare the reference (rate-dependent) case with constant-friction cases;
  # every name here must be defined under friction_cases (a case not run: "cannot be tested")
  reference_case: ratedep      # the case the three findings are about
  finding1:                    # force magnitude: F(reference)/F(comparable_to) within 1 +- comparable_tolerance
    comparable_to: mu0.1       #   and F(reference)/F(each of well_below) <= well_below_ratio
    comparable_tolerance: 0.3  # [-]
    well_below: [mu0.4, mu0.7]
    well_below_ratio: 0.75     # [-]
  finding2: {baseline: mu0.1}  # sawtooth: index(reference) > index(baseline)
  finding3:                    # two clouds in the (log v, log F per metre) energy map (analysis/measures/two_clouds.py; the
    baseline: mu0.1            #   criteria's reasons: docs/pipeline.md, Metrics): found for the reference and
    similar: mu0.7             #   not for baseline at both bin widths; similar reported alongside
    sigma: 0.3                 # [decades] Gaussian smoothing of the map in log v and log F
    min_lobe_ratio: 0.01       # [-] a cloud's smoothed density >= this x the map's maximum
    max_saddle_ratio: 0.8      # [-] the saddle to the higher cloud <= this x the cloud's density
    min_separation: 0.5        # [decades] of log v between the two clouds
    rebin: 2                   # [-] the verdict is asked again on bins this many times wider
    low_speed: 1.0e-3          # [m/s] the paper's "low-speed" band: energy share below this speed
  fig5_window: [0.004, null]   # [m] shear displacement window of Fig. 5 and finding 3 (null = end of run):
                               #   leaves out the start-up collapse (0.2 s at 0.02 m/s; docs/measured/fig5-diagnostics.md)
  bootstrap:                   # 95 % intervals over seeds of each finding's metric (analysis/measures/stats.py)
    n_resamples: 10000         # [-]
    level: 0.95                # [-]
    rng_seed: 2015             # [-] the resampling is reproducible
    min_seeds: 3               # [-] fewer seeds: intervals reported, no verdict "with confidence"
  diagnostics:                 # "why the fast energy is where it is" (analysis/measures/diagnostics.py)
    fast_speed: 0.1            # [m/s] share of the paper measure at v >= this
    spectrum_segment: 0.03     # [m] Welch segment of the shear-force spectrum (cycles per metre)
    bump_band: 0.2             # [-] relative half-width of the band around the clump bump wavenumber
  fig4_panels: [[large, 1], [large, 2], [small, 1], [small, 2]]   # Fig. 4 (size, seed) panels as in the paper;
                               #   any other size x seed that runs is added after these
  force_window: [0.01, 0.06]   # [m] displacement window of the mean shear force (finding 1)
  sawtooth:
    drop_threshold: 0.05       # [-] a force drop counts if larger than this fraction of the mean force
    smooth_window: 0.002       # [m] displacement window of the moving average for the high-pass part
  bimodality:                  # secondary (old 1D test over log v, whole run, sphere contacts; not a verdict)
    min_prominence: 0.1        # [-] second peak must reach this fraction of the main peak
    max_gap_ratio: 0.5         # [-] gap energy must be below this fraction of the smaller peak
  fig5_size: large             # block size shown in Fig. 5
  fig5_seed: 1                 # seed shown in Fig. 5
  specimen_seed: 1             # seed shown in Fig. 2
  specimen_case: ratedep       # friction case shown in Fig. 2
  budget_tolerance: 0.01       # [-] |closure error| / work in that counts as closed (issue 6)
  budget_windows: 10           # [-] number of windows for the windowed closure error

# --- engine ---
engine:
  binary: bin/liggghts         # built/linked by `bash engine/build.sh`
  normal_model: evp            # pair gran normal model: evp (ours) | hooke/stiffness (stock)
  tangential_model: rate_dependent   # tangential model: rate_dependent (ours) | history (stock; constant mu only)
  energy: true                 # define fix contact/energy (energy budget + Fig. 5 histogram; needs our engine)
  integrator: planar           # rigid-body integrator: planar (fix multisphere/planar, our engine; serial) | multisphere (stock)
  mpi_ranks: 1                 # [-] serial runs; run several at once with --cores N

# --- where every output goes (a study sets its own, config/studies/; a study variant is <results>/<variant>/) ---
results: results

# --- job resources: the one place they are set (rules read them; the SLURM profile does not repeat them) ---
# runtime [min] is the wall-time limit a scheduler gets; mem_mb [MB]. Measured run times of this
# machine come from Snakemake's own benchmark files (results/benchmarks/), see docs/pipeline.md.
resources:
  default: {runtime: 10, mem_mb: 2000}
  engine: {runtime: 60, mem_mb: 4000}
  templates: {runtime: 5, mem_mb: 1000}
  pack: {runtime: 30, mem_mb: 2000}
  shear: {runtime: 60, mem_mb: 2000}
  aggregate: {runtime: 10, mem_mb: 4000}
  figures: {runtime: 15, mem_mb: 4000}
