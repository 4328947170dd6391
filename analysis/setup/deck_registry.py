"""The run interface of the decks, declared once: one row per deck variable (issue 22, section 2).

Each row says what a ``-var NAME VALUE`` of ``inputs/pack.in`` / ``inputs/shear.in`` is: its deck
default, unit, the values the decks allow, the config key the pipeline takes it from, and one line of
documentation. From this table are generated (``tools/make_deck_interface.py``, ``make deck-interface``;
``--check`` in the tests):

* the defaults of ``inputs/lib/vars.in``,
* the names ``inputs/lib/checks.in`` passes to ``checks.sh``,
* the allowed values of ``inputs/lib/checks.sh`` (the numbers > 0, >= 0, integers >= 1 and the
  enumerated values, with the text of their error messages),
* the names of the records in ``checks.sh``: what a packing records (``pack_vars.in``) and its shear
  must have the same of (``pack``), what a checkpoint records (``run_vars.in``) and its resume must have
  the same of (``resume``); :data:`RECORDED` adds the recorded values that are not deck variables,
* the variables table and the records table of ``docs/decks.md``,

and ``analysis.setup.jobs.pack_vars``/``shear_vars`` are a loop over it (:func:`deck_vars`). A new deck
variable is one row; its checks and docs follow. Checks that relate variables or read files (seed
range, templates, contact-model combinations, ``y_split < H``, the time step, ...) stay hand-written in
``checks.sh`` (``check=None``, or a generated check with ``placed=True``: checks.sh calls it at its place).

Row order is the order of vars.in and of the docs table, and the order in which the pipeline's
variables are given (``json.dumps`` of them is a Snakemake param: reordering them reruns every job).
"""
from __future__ import annotations

from typing import Callable

from .deck_param import BOTH, PACK, SHEAR, Ctx, Param, Recorded


def _g(x) -> str:
    return f"{x:.10g}" if isinstance(x, float) else str(x)


def _num(*path: str) -> Callable[[Ctx], str]:
    """The config value at path (dotted under the config root), as the decks get numbers."""
    def f(c: Ctx) -> str:
        node = c.config
        for k in path:
            node = node[k]
        return _g(float(node))
    return f


def _opt_num(*path: str) -> Callable[[Ctx], str | None]:
    """As _num, but omitted (the deck's default) when the key is absent or null."""
    def f(c: Ctx) -> str | None:
        node = c.config
        for k in path:
            node = node.get(k) if isinstance(node, dict) else None
        return None if node is None else _g(float(node))
    return f


def _schema(c: Ctx, section: str, key: str):
    from .schema import schema_default
    return c.config[section].get(key, schema_default(section, key))


def _dt_safety(c: Ctx) -> str | None:
    """Given to the decks only when it is not their default, so default runs keep their variables."""
    f = float(_schema(c, "numerics", "dt_safety"))
    return None if f == float(param("dt_safety").default) else _g(f)


def _block_model(c: Ctx) -> str | None:
    from .config import block_model
    return "superquadric" if block_model(c.config, c.size) == "superquadric" else None


def _flange(c: Ctx) -> str:
    from .config import box_flange
    return _g(box_flange(c.config))


def _hist_win(c: Ctx) -> str:
    from .specs import fig5_window
    return _g(float(fig5_window(c.config)[0] or 0.0))


def _recon(key: str, conv: Callable) -> Callable[[Ctx], str]:
    def f(c: Ctx):
        from .schema import schema_default
        rc = {**schema_default("numerics", "reconsolidation"), **c.config["numerics"].get("reconsolidation", {})}
        return conv(rc[key])
    return f


def _force_range(i: int) -> Callable[[Ctx], str | None]:
    def f(c: Ctx):
        r = c.config["numerics"].get("histogram_force_range")
        return None if r is None else _g(float(r[i]))
    return f


def _case(key: str) -> Callable[[Ctx], str]:
    return lambda c: _g(c.case_params[key])


def _rs(key: str) -> Callable[[Ctx], str | None]:
    """A rate_state parameter of the case; omitted for the other laws."""
    def f(c: Ctx):
        p = c.case_params
        return (p["rs"][key] if key == "law" else _g(p["rs"][key])) if p["law"] == "rate_state" else None
    return f


ON_OFF = (("on", "tangential dashpot of sticking contacts"), ("off", "none"))

PARAMS: list[Param] = [
    # ---- paths, templates, seed
    Param("root", ".", "path", "repository root (paths below are relative to it)",
          decks=BOTH, value=lambda c: "."),
    Param("size", "small", "–", "block size: a template family in `inputs/templates/`: `small` (0.02×0.03 m) or "
          "`large` (0.04×0.06 m); any name with `-var tdir`", allowed="a family in `inputs/templates/`",
          config="block_sizes.<size>", decks=BOTH, value=lambda c: c.size, pack="match", resume=True),
    Param("nres", "2", "–", "template resolution: spheres along the short side", check="int1",
          message="an integer >= 1: spheres along the short side", placed=True,
          config="block_sizes.<size>.resolution", decks=BOTH,
          value=lambda c: c.config["block_sizes"][c.size]["resolution"], pack="match", resume=True),
    Param("ratio", "2", "–", "sphere diameter / sphere spacing in the template", check="gt0",
          message="a number > 0: sphere diameter / spacing", placed=True, config="block_sizes.<size>.ratio",
          decks=BOTH, value=lambda c: _g(float(c.config["block_sizes"][c.size]["ratio"])), pack="match", resume=True),
    Param("tdir", "${root}/inputs/templates/${size}_n${nres}_r${ratio}", "path",
          "template directory (with `info.in` and `templates.in`, made by `tools/make_templates.py`)",
          allowed="has `info.in`, `templates.in`", config="(the templates rule)", decks=BOTH,
          value=lambda c: c.tdir, pack="record"),
    Param("seed", "1", "–", "run seed: insertion positions, template choice (orientation), lid insertion",
          allowed="integer 1..500 (`lib/seeds.in`)", config="(the job)", decks=BOTH, value=lambda c: c.seed,
          pack="match", resume=True),
    # ---- box and specimen
    Param("L", "0.6", "m", "box inner length (specimen length)", check="gt0", config="box.length",
          decks=BOTH, value=_num("box", "length"), pack="match", resume=True),
    Param("H", "0.4", "m", "nominal specimen height (sets the split and the block count)", check="gt0",
          config="box.target_height", decks=BOTH, value=_num("box", "target_height"), pack="match", resume=True),
    Param("y_split", "$(v_H/2.0)", "m", "height of the split between the lower and the upper half", check="gt0",
          allowed="+ < H", doc_default="H/2", pack="match", resume=True),
    Param("phi_est", "0.87", "–", "expected solid area fraction; sets the default block count", check="gt0",
          allowed="+ ≤ 1"),
    Param("nblocks", None, "–", "number of blocks (full size: 348 small, 87 large; CI: 37 small)",
          doc_default="floor(phi_est L H / (a b))", where="lib/derived.in"),
    Param("ins_factor", "3.0", "–", "insertion region height / H", check="gt0", pack="match", resume=True),
    Param("flange", "0.08", "m", "flange width (> the shear displacement)", check="gt0",
          allowed="+ > d_shear (shear)", config="box.flange", decks=BOTH, value=_flange, pack="match", resume=True),
    # ---- material and contact
    Param("sigma_n", "5760", "Pa", "confining pressure; lid load F = sigma_n L t", check="gt0",
          config="loading.sigma_n", decks=BOTH, value=_num("loading", "sigma_n"), resume=True),
    Param("rho", "917", "kg/m³", "ice density (blocks and lid)", check="gt0", config="material.density",
          decks=BOTH, value=_num("material", "density"), resume=True),
    Param("g", "9.81", "m/s²", "gravity (−y)", check="gt0", config="material.gravity", decks=BOTH,
          value=_num("material", "gravity"), resume=True),
    Param("dt", "5e-6", "s", "time step", check="gt0", allowed="+ ≤ dt_safety · dt_c",
          config="block_sizes.<size>.dt", decks=BOTH, value=lambda c: _g(c.dt), resume=True),
    Param("zeta", "0.3", "–", "damping ratio (fraction of critical), normal and tangential", check="ge0",
          config="material.damping_ratio", decks=BOTH, value=_num("material", "damping_ratio"), resume=True),
    Param("kn_pa", "4e8", "Pa", "normal contact stiffness per unit thickness (paper Table 1); stock "
          "hooke/stiffness uses kn = kn_pa·t in N/m", check="gt0", config="material.normal_stiffness",
          decks=BOTH, value=_num("material", "normal_stiffness"), resume=True),
    Param("kt_pa", "1.5e8", "Pa", "tangential contact stiffness per unit thickness; stock hooke/stiffness "
          "uses kt = kt_pa·t in N/m", check="gt0", config="material.tangential_stiffness", decks=BOTH,
          value=_num("material", "tangential_stiffness"), resume=True),
    Param("plastic_pa", "2e8", "Pa", "plastic limit (evp only)", check="gt0", config="material.plastic_limit",
          decks=BOTH, value=_num("material", "plastic_limit"), resume=True),
    Param("normal_model", "evp", "–", "`pair_style gran model ...`: `evp` (ours), stock `hooke/stiffness`",
          allowed="a combination we build (`engine/user.whitelist`)", config="engine.normal_model",
          decks=BOTH, value=lambda c: c.config["engine"]["normal_model"], pack="match", resume=True),
    Param("tangential_model", "rate_dependent", "–", "tangential model of the packing: `rate_dependent` "
          "(ours), stock `history` (uses mu_slow)", allowed="a combination we build",
          config="engine.tangential_model", decks=BOTH, value=lambda c: c.config["engine"]["tangential_model"],
          pack="match", resume=True),
    Param("energy", "1", "–", "shear: `fix contact/energy budget yes histogram yes` (our engine; the energy "
          "columns and `histogram.csv`) or none (energy columns 0; our sub-models then book nothing, as in "
          "the packing)",
          check=(("0", "no fix contact/energy"), ("1", "fix contact/energy")), config="engine.energy",
          decks=BOTH, value=lambda c: int(bool(c.config["engine"]["energy"])), resume=True),
    Param("integrator", "planar", "–", "rigid-body integrator of the blocks and the lid: `planar` = "
          "[`fix multisphere/planar`](commands/fix_multisphere_planar.md) (our engine; serial; bitwise the stock "
          "result, so packings and checkpoints of either integrator continue with the other and are not "
          "checked for it), `multisphere` = stock `fix multisphere` (needed with Debian's binary)",
          check=(("planar", "fix multisphere/planar"), ("multisphere", "stock fix multisphere")), placed=True,
          config="engine.integrator", decks=BOTH, value=lambda c: _schema(c, "engine", "integrator")),
    Param("lid_gap", "0.001", "m", "clearance between the lid ends and the walls (lid length L − 2·lid_gap)",
          check="ge0", allowed="+ < L/2", pack="match", resume=True),
    Param("zwall", "0.04", "m", "half extent of the wall panels in z", check="gt0",
          config="box.wall_half_depth", decks=BOTH, value=_opt_num("box", "wall_half_depth"),
          pack="match", resume=True),
    Param("dt_safety", "0.5", "–", "the checks accept dt ≤ dt_safety · dt_c, the contact's stability "
          "estimate (given by the pipeline when it differs)", allowed="0 < dt_safety ≤ 1",
          config="numerics.dt_safety", decks=BOTH, value=_dt_safety),
    Param("block_model", "clump", "–", "`clump` (multisphere templates) or `superquadric` (flat-faced blocks; "
          "`bin/liggghts-superquadric`, a `tdir` of `make_templates.py --block-model superquadric`): "
          "[Block models](#design)",
          check=(("clump", "multisphere clumps"), ("superquadric", "flat-faced superquadric blocks")),
          message="clump = multisphere clumps, superquadric = flat-faced superquadric blocks; "
                  "inputs/lib/block_<model>.in", placed=True,
          config="block_sizes.<size>.block_model", decks=BOTH, value=_block_model),
    Param("sq_spin", "10", "rad/s", "pack, superquadric: each block starts spinning about z at a uniform "
          "random rate in ±sq_spin (its landing angle)", check="ge0", message="a number >= 0 (rad/s)",
          placed=True),
    Param("sq_rolling", "face", "–", "superquadric: contact moment model, `face` "
          "([rolling model face](commands/rolling_model_face.md)) or `off` (a single contact point: rocks)",
          check=(("face", "the flat face's moment"), ("off", "a single contact point")), placed=True,
          pack="match", resume=True, only="superquadric"),
    # ---- packing
    Param("mu_pack", "0.4", "–", "friction (slow = fast) during packing: all cases shear the same packing",
          check="ge0", config="material.mu_pack", decks=PACK, value=_num("material", "mu_pack")),
    Param("settle_max", "4.0", "s", "settling (before the lid) ends when KE < 100·ke_tol (t ≥ 0.2 s) or at "
          "settle_max", check="gt0", config="numerics.settle_time", decks=PACK,
          value=_num("numerics", "settle_time")),
    Param("t_ramp", "0.2", "s", "lid load ramp (linear 0 → F)", check="gt0"),
    Param("t_consol", "0.3", "s", "minimum consolidation time under full load", check="ge0"),
    Param("consol_max", "3.0", "s", "maximum consolidation time under full load", check="gt0"),
    Param("check_every", "10000", "steps", "KE checks while packing", check="int1",
          message="an integer >= 1 (steps)"),
    Param("pack_dir", "${root}/results/pack/${size}/seed${seed}", "path",
          "packing directory (shear: the packing it reads)",
          allowed="shear: has `pack.restart`, `pack_vars.in`", config="(the job)", decks=SHEAR,
          value=lambda c: c.pack_dir, resume=True),
    # ---- friction case
    Param("mu", "0.4", "–", "friction case of shear.in: `0.1`, `0.4`, `0.7`, `ratedep` (0.7 slow / 0.1 fast), "
          "`custom` (the pipeline: always `custom` with the case's four numbers)",
          allowed="a case `lib/friction_<mu>.in`", config="friction_cases.<case>", decks=SHEAR,
          value=lambda c: "custom", resume=True),
    Param("mu_slow", None, "–", "slow friction coefficient: overrides the case (`custom`: 0.4)",
          allowed="≥ 0", config="friction_cases.<case>.mu_slow", decks=SHEAR, value=_case("mu_slow"),
          doc_default="from case", where="lib/friction_<mu>.in", resume=True),
    Param("mu_fast", None, "–", "fast friction coefficient: overrides the case (`custom`: 0.4)",
          allowed="≥ 0", config="friction_cases.<case>.mu_fast", decks=SHEAR, value=_case("mu_fast"),
          doc_default="from case", where="lib/friction_<mu>.in", resume=True),
    Param("v_low", "1e-6", "m/s", "rate-dependent friction: speed below which mu = mu_slow (log-linear to v_high)",
          check="gt0", config="friction_cases.<case>.v_low", decks=SHEAR, value=_case("v_low"), resume=True),
    Param("v_high", "1e-2", "m/s", "rate-dependent friction: speed above which mu = mu_fast", check="gt0",
          allowed="+ > v_low", config="friction_cases.<case>.v_high", decks=SHEAR, value=_case("v_high"),
          resume=True),
    # ---- shear
    Param("run_dir", "${root}/results/shear/${size}/seed${seed}/${mu}", "path", "shear output directory",
          config="(the job)"),
    Param("v_shear", "0.02", "m/s", "upper half velocity (+x)", check="gt0", config="loading.shear_velocity",
          decks=SHEAR, value=_num("loading", "shear_velocity"), resume=True),
    Param("d_shear", "0.06", "m", "shear displacement (3 s)", check="gt0", config="loading.displacement",
          decks=SHEAR, value=_num("loading", "displacement")),
    Param("ts_dt", "1e-3", "s", "time-series interval (1 kHz); forces are averaged over it", check="gt0",
          allowed="+ ≥ dt", config="numerics.timeseries_interval", decks=SHEAR,
          value=_num("numerics", "timeseries_interval"), resume=True),
    Param("dump_dt", "0.1", "s", "sphere dump interval", check="gt0", config="numerics.dump_interval",
          decks=SHEAR, value=_num("numerics", "dump_interval")),
    Param("ckpt_dt", "0.25", "s", "checkpoint interval", check="gt0", config="numerics.checkpoint_interval",
          decks=SHEAR, value=_num("numerics", "checkpoint_interval")),
    Param("thermo_dt", "0.05", "s", "progress line interval", check="gt0", config="numerics.progress_interval",
          decks=SHEAR, value=_num("numerics", "progress_interval")),
    Param("hist_every", "20000", "steps", "contact/energy histogram write interval", check="int1",
          message="an integer >= 1 (steps)", config="numerics.histogram_interval (÷ dt)", decks=SHEAR,
          value=lambda c: max(1, int(round(float(c.config["numerics"]["histogram_interval"]) / c.dt))), resume=True),
    Param("t_vramp", "0.05", "s", "the upper box's speed ramps linearly 0 → v_shear over t_vramp (0 = a step); "
          "the run is t_vramp/2 longer, so the displacement reaches d_shear", check="ge0",
          config="loading.ramp_time", decks=SHEAR, value=lambda c: _g(float(_schema(c, "loading", "ramp_time"))),
          resume=True),
    Param("hist_win", "0.004", "m", "displacement at which `histogram*.csv` are copied to "
          "`hist/<name>.<step>.csv` (start of Fig. 5's steady window; 0 = no snapshot)", check="ge0",
          config="analysis.fig5_window", decks=SHEAR, value=_hist_win),
    Param("tdamp", "on", "–", "tangential dashpot of sticking contacts (`pair_style gran ... "
          "tangential_damping`, [normal_model_evp.md](commands/normal_model_evp.md)); the pipeline sets it "
          "in the shear deck only", check=ON_OFF, config="material.tangential_damping", decks=SHEAR,
          value=lambda c: "on" if _schema(c, "material", "tangential_damping") else "off", resume=True),
    Param("ke_block", "1e-8", "J", "consolidation (and re-consolidation) ends when KE < ke_block·nblocks "
          "(and t ≥ t_consol)", check="gt0", config="numerics.ke_block", decks=BOTH,
          value=_opt_num("numerics", "ke_block")),
    Param("hist_pairs", "yes", "–", "`fix contact/energy ... pairs`: also the block-pair histogram "
          "`histogram_pairs.csv` (with energy 1; `no`: its grouping of the contacts is not computed)",
          check=(("yes", "also the block-pair histogram"), ("no", "sphere contacts only"))),
    Param("hist_fmin", "1e-3", "N", "`fix contact/energy ... fbins`: lower force bound of both histograms "
          "(the engine's default; the scaling configurations shift the bins, [scaling.md](scaling.md))",
          config="numerics.histogram_force_range[0]", decks=SHEAR, value=_force_range(0)),
    Param("hist_fmax", "1e4", "N", "`fix contact/energy ... fbins`: upper force bound (the engine's default)",
          config="numerics.histogram_force_range[1]", decks=SHEAR, value=_force_range(1)),
    Param("hist_fn", "70", "–", "`fix contact/energy ... fbins`: number of log10 bins (the engine's default: "
          "10 per decade)"),
    Param("recon", "1", "–", "1 = before the shear, re-consolidate the packing under the lid with this case's "
          "friction (upper box still) until KE < ke_tol (`lib/reconsolidate.in`, writes `recon.csv`); 0 = shear "
          "the packing as made with `mu_pack`",
          check=(("0", "shear the packing as it is"), ("1", "re-consolidate it with this case's friction first")),
          config="numerics.reconsolidation.enabled", decks=SHEAR,
          value=_recon("enabled", lambda x: int(bool(x))), resume=True),
    Param("recon_min", "0.1", "s", "minimum re-consolidation time", check="ge0",
          config="numerics.reconsolidation.min_time", decks=SHEAR,
          value=_recon("min_time", lambda x: _g(float(x))), resume=True),
    Param("recon_max", "2.0", "s", "maximum re-consolidation time (it stops at KE < ke_tol or here)",
          allowed="> 0, ≥ recon_min", config="numerics.reconsolidation.max_time", decks=SHEAR,
          value=_recon("max_time", lambda x: _g(float(x))), resume=True),
    # ---- tangential rate_state (docs/commands/tangential_model_rate_state.md); ice-ice and ice-wall
    Param("tangential_shear", "${tangential_model}", "–", "tangential model of the shear; if it differs from "
          "the packing's (`rate_state` on a `rate_dependent` packing), shear.in first converts the packing "
          "(`lib/convert_pack.in`: positions, velocities and bodies kept, tangential springs start at zero)",
          allowed="a combination we build", doc_default="= `tangential_model`",
          config="friction_cases.<case>.law = rate_state", decks=SHEAR,
          value=lambda c: "rate_state" if c.case_params["law"] == "rate_state" else None, resume=True),
    Param("rs_mu0", "0.872", "–", "`rate_state`: μ0 (Lishman et al. 2011)", config="friction_cases.<case>.mu0",
          decks=SHEAR, value=_rs("mu0"), resume=True),
    Param("rs_A", "0.310", "–", "`rate_state`: direct effect A (Lishman et al. 2011)",
          config="friction_cases.<case>.A", decks=SHEAR, value=_rs("A"), resume=True),
    Param("rs_B", "0.382", "–", "`rate_state`: evolution effect B (Lishman et al. 2011)",
          config="friction_cases.<case>.B", decks=SHEAR, value=_rs("B"), resume=True),
    Param("rs_V0", "1e-3", "m/s", "`rate_state`: reference speed V0", config="friction_cases.<case>.V0",
          decks=SHEAR, value=_rs("V0"), resume=True),
    Param("rs_Dc", "1e-5", "m", "`rate_state`: critical slip Dc", config="friction_cases.<case>.Dc",
          decks=SHEAR, value=_rs("Dc"), resume=True),
    Param("rs_tc", "10", "s", "`rate_state`: critical slip time t_c (Lishman et al. 2013), law 1",
          config="friction_cases.<case>.t_c", decks=SHEAR, value=_rs("t_c"), resume=True),
    Param("rs_law", "1", "–", "`rate_state`: state evolution, 0 aging, 1 critical slip time",
          config="friction_cases.<case>.evolution", decks=SHEAR, value=_rs("law"), resume=True),
    Param("rs_mu_max", "5", "–", "`rate_state`: upper bound of μ", config="friction_cases.<case>.mu_max",
          decks=SHEAR, value=_rs("mu_max"), resume=True),
    Param("rs_v_init", "1e-6", "m/s", "`rate_state`: floor of a new contact's first slip speed",
          config="friction_cases.<case>.v_init_min", decks=SHEAR, value=_rs("v_init_min"), resume=True),
]


RECORDED: list[Recorded] = [
    Recorded("blk_a", "template", "block short side"),
    Recorded("blk_b", "template", "block long side"),
    Recorded("blk_d", "template", "sphere diameter"),
    Recorded("blk_t", "template", "out-of-plane thickness"),
    Recorded("blk_nsph", "template", "spheres per block"),
    Recorded("blk_mass", "template", "block mass (read back by the shear's time-step check)", pack="record",
             resume=False),
    Recorded("engine_key", "engine", "build key of the engine (`ENGINE_KEY` next to the binary)"),
]


def records(params: list[Param] | None = None, recorded: list[Recorded] | None = None) -> dict[str, list[str]]:
    """The names of the records, in row order (the deck variables, then the RECORDED values):

    * ``pack_record``: what a packing writes to pack_vars.in (pack "match" or "record"),
    * ``pack_match``: what its shear must have the same of,
    * ``resume_match``: what a checkpoint writes to run_vars.in and its resume must have the same of,
    * ``superquadric``: recorded and compared in all three only with superquadric templates,
    * ``template``: the names read from the template's info.in.
    """
    params = PARAMS if params is None else params
    recorded = RECORDED if recorded is None else recorded
    plain = [p for p in params if not p.only] + recorded
    return {
        "pack_record": [r.name for r in plain if r.pack in ("match", "record")],
        "pack_match": [r.name for r in plain if r.pack == "match"],
        "resume_match": [r.name for r in plain if r.resume],
        "superquadric": [p.name for p in params if p.only == "superquadric"],
        "template": [r.name for r in recorded if r.source == "template"],
    }


def param(name: str, params: list[Param] | None = None) -> Param:
    for p in (PARAMS if params is None else params):
        if p.name == name:
            return p
    raise KeyError(name)


def deck_vars(deck: str, ctx: Ctx, params: list[Param] | None = None) -> dict:
    """The variables the pipeline gives a deck ("pack" or "shear"): every row for that deck whose value is
    not None, in row order (inputs/pack.in, inputs/shear.in; run_dir/pack_dir are added by run_deck)."""
    out = {}
    for p in (PARAMS if params is None else params):
        if deck in p.decks and p.value is not None:
            v = p.value(ctx)
            if v is not None:
                out[p.name] = v
    return out
