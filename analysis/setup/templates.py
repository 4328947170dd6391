"""Write multisphere templates for rectangular ice blocks (planar clumps, one layer at z = 0).

For each block size and resolution this writes, into ``inputs/templates/<size>_n<n>_r<ratio>/``:

* ``rot00.txt`` ... ``rot11.txt`` -- sphere files (``x y z r`` per line, metres) of the block
  pre-rotated about z by 0, 15, ..., 165 degrees (rectangle symmetry is 180 degrees; with
  ``--orientations N`` there are N files at 180/N degree steps, N <= 12: multisphere types 1..12
  are the blocks', 13 is the lid's, and inputs/lib/seeds.in has 12 block template seeds);
* ``templates.in`` -- a LIGGGHTS include that defines the N ``fix particletemplate/multisphere``
  (explicit mass and inertia tensor of the *true* rectangle, ``fflag on on off tflag off off on``)
  and one ``fix particledistribution/discrete`` (equal weights) named ``pdd_blocks``;
* ``info.in`` -- deck variables describing the template (sphere diameter, thickness, mass, ...);
* ``shape.txt`` -- the shape error of this resolution (also printed).

Geometry of a template (long side along x at 0 degrees): ``n`` spheres along the short side ``a``
and ``m`` along the long side ``b``, on a regular grid, all of diameter ``d``; the grid is placed so
that the sphere union's bounding box is exactly ``b x a``.  With ``ratio = d / spacing`` (1 =
touching, 2 = each sphere reaches its neighbour's centre):

    s_a = a / (n - 1 + ratio),   d = ratio * s_a,
    m   = max(2, ceil((b - d) / s_a) + 1),   s_b = (b - d) / (m - 1).

Smoother clumps (``--layout perimeter``): spheres on the block's perimeter only (mass and inertia
are given explicitly, so the interior need not be filled), of diameter ``d = 2 x --corner-radius``
(default: the grid's ``d`` for ``n`` and ``ratio``) at a spacing of at most ``d / ratio`` along each
side, the end spheres tangent to the rectangle's corners.  With ``n = 2`` and no corner radius the
perimeter layout is the grid layout, sphere for sphere.  A higher ``--ratio`` lowers the bumps, a
smaller ``--corner-radius`` sharpens the corners; both add spheres.

Shape of a template (analytic, :func:`analysis.setup.geometry.shape_metrics`; printed and written to
``shape.txt``): area of the outline (the sphere union with its interior filled) against the rectangle, corner radius and
rounding, scallop (notch) depth of the faces, the **bump height** and **nesting angle** a sphere of
the same diameter meets sliding along a face (centre-line excursion ``d - sqrt(d^2 - s^2/4)`` and
contact-normal tilt ``asin(s / 2d)`` for sphere spacing ``s``; tan of the angle is the peak of the
Ft/Fn modulation of one sphere pair), and the sphere count.

The out-of-plane thickness defaults to ``d`` (the sphere diameter), so mass = rho * a * b * d
(rho = 917 kg/m3 unless ``--density``).

Flat-faced blocks (``--block-model superquadric``, docs/superquadric.md): one superquadric per block,
|x/(b/2)|^n + |y/(a/2)|^n + |z/(t/2)|^n = 1 with blockiness ``n`` (``--blockiness``, default 8), long
side on x. ``templates.in`` then defines one ``fix particletemplate/superquadric`` (the deck turns each
block about z after insertion) and ``pdd_blocks``; ``info.in`` the same variables as for a clump plus
``blk_n``, ``blk_rho``, ``blk_top`` and ``blk_vfac`` (V / product of the half-axes). The density is chosen so that the mass is rho * A * t, A the
superellipse area 4 (a/2)(b/2) G(1+1/n)^2 / G(1+2/n) (the block a prism of its section, as the
contacts see it: line contacts of thickness t); LIGGGHTS computes the mass from the 3D volume,
V = 2 (a/2)(b/2)(t/2) e^2 B(e/2, e+1) B(e/2, e/2+1), e = 2/n. ``blk_d`` stays the grid's sphere diameter
(the thickness default, the lid's thickness and the neighbour skin are those of the clumps).

Sizes: ``small`` (0.02 x 0.03 m) and ``large`` (0.04 x 0.06 m) are presets (the committed
inputs/templates/ are their output with the defaults); any other name needs ``--width`` (short side)
and ``--height`` (long side), which also override a preset. The pipeline passes every value from
config.yaml (block_sizes.<name>, material.density, box.thickness).

Usage::

    .venv/bin/python tools/make_templates.py                      # small and large, n = 2, ratio 2 (defaults)
    .venv/bin/python tools/make_templates.py --size small --n 2 3 4 --ratio 1.5
    .venv/bin/python tools/make_templates.py --size tiny --width 0.01 --height 0.015 --orientations 6
    .venv/bin/python tools/make_templates.py --report             # print shape-error table only
    .venv/bin/python tools/make_templates.py --size large --layout perimeter --corner-radius 0.005 --ratio 4
"""
from __future__ import annotations

import argparse
import math
import os
import sys

from .geometry import (BLOCK_MODELS, BLOCKINESS_DEFAULT, BLOCKINESS_RANGE, LAYOUTS, RHO_ICE, block_props, inertia,
                       shape_error, shape_metrics, superquadric_props, superquadric_volume)

SIZES = {"small": (0.02, 0.03), "large": (0.04, 0.06)}   # presets: (short side a, long side b) [m]
NROT = 12            # default number of orientations (also the maximum: see the module docstring)
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))   # the repository


def write_superquadric(size, thickness, outroot, width=None, height=None, rho=RHO_ICE, blockiness=BLOCKINESS_DEFAULT,
                       n=2, ratio=2.0, quiet=False):
    """Write the template folder ``<outroot>/<size>_sq<blockiness>`` of a superquadric block."""
    a, b = block_sides(size, width, height)
    try:
        sp = superquadric_props(a, b, thickness, rho, blockiness, n, ratio)
    except ValueError as e:
        raise SystemExit(f"make_templates: {e}")
    name = f"{size}_sq{blockiness:g}"
    out = os.path.join(outroot, name)
    os.makedirs(out, exist_ok=True)
    t = sp["t"]
    flags = f"--size {size} --block-model superquadric --blockiness {blockiness:g}" + \
        (f" --thickness {thickness:g}" if thickness else "") + f" --width {a:g} --height {b:g}" + \
        (f" --density {rho:g}" if rho != RHO_ICE else "")
    lines = [
        f"# generated by tools/make_templates.py {flags}",
        f"# superquadric block {b:g} x {a:g} x {t:.6g} m (long side on x), blockiness {blockiness:g}; mass "
        f"{sp['mass']:.6g} kg = rho {rho:g} x superellipse area {sp['area']:.6g} m2 x thickness;",
        f"# particle density {sp['density']:.10g} kg/m3 gives that mass from the 3D volume {sp['volume']:.6g} m3.",
        "# needs: variables tmpl_seed_1, dist_seed (inputs/lib/seeds.in); atom type 1. Orientation: the deck.",
        f"fix pts1 all particletemplate/superquadric ${{tmpl_seed_1}} atom_type 1 density constant {sp['density']:.10g} "
        f"shape constant {b / 2:.10g} {a / 2:.10g} {t / 2:.10g} blockiness constant {blockiness:g} {blockiness:g}",
        "fix pdd_blocks all particledistribution/discrete/numberbased ${dist_seed} 1 pts1 1.0",
    ]
    _write_template_files(
        out, name, lines, a, b, sp["d"], t, sp["mass"], 1, sp["rbound"], sp["area"],
        d_comment="length scale [m]: the grid clump's sphere diameter (lid thickness, skin)",
        nsph_comment="particles per block", area_comment="true area [m2] (superellipse)",
        extra_info=(f"variable blk_n equal {blockiness:g}    # blockiness [-]",
                    f"variable blk_rho equal {sp['density']:.10g}  # particle density [kg/m3] (mass = rho A t)",
                    f"variable blk_top equal {sp['top']:.10g}  # largest reach of the block from its centre [m]",
                    f"variable blk_vfac equal {superquadric_volume(1.0, 1.0, 1.0, blockiness):.12g}  "
                    "# superquadric volume / product of the half-axes (blockiness blk_n) [-]"))
    txt = (f"{name}: superquadric, blockiness {blockiness:g}, t={t * 1e3:.3f} mm, mass={sp['mass'] * 1e3:.4f} g; "
           f"area {sp['area'] * 1e4:.4f} cm2 vs {a * b * 1e4:.4f} cm2 ({100 * (sp['area'] / (a * b) - 1):+.2f} %), "
           "flat faces (no bumps)")
    with open(os.path.join(out, "shape.txt"), "w") as f:
        f.write(txt + "\n")
    if not quiet:
        print(txt)
    return dict(name=name, **{k: v for k, v in sp.items() if k != "pts"})


def shape_line(name, bp, sm):
    """The second line of shape.txt: the analytic shape of a template (:func:`shape_metrics`)."""
    return (f"{name}: layout {bp['layout']}, {bp['nsph']} spheres ({bp['n']} x {bp['m']} rows), corner radius "
            f"{sm['corner_radius'] * 1e3:.3f} mm; analytic outline area error {100 * sm['area_error']:+.2f} %; "
            f"bump height long/short side {sm['bump_long'] * 1e3:.3f}/{sm['bump_short'] * 1e3:.3f} mm "
            f"(spacing {sm['spacing_long'] * 1e3:.3f}/{sm['spacing_short'] * 1e3:.3f} mm, notch "
            f"{sm['notch_long'] * 1e3:.3f}/{sm['notch_short'] * 1e3:.3f} mm); nesting angle "
            f"{sm['nesting_deg_long']:.2f}/{sm['nesting_deg_short']:.2f} deg "
            f"(tan {math.tan(math.radians(sm['nesting_deg_long'])):.3f}/"
            f"{math.tan(math.radians(sm['nesting_deg_short'])):.3f})")


def block_sides(size, width=None, height=None):
    """(short side a, long side b) [m] of a block size: ``width``/``height``, or the preset of ``size``
    where they are not given; SystemExit if neither gives them or a > b."""
    if width is None or height is None:
        if size not in SIZES:
            raise SystemExit(f"make_templates: size {size!r} is not a preset ({sorted(SIZES)}): "
                             "give --width and --height")
        a0, b0 = SIZES[size]
        width = a0 if width is None else width
        height = b0 if height is None else height
    a, b = float(width), float(height)
    if not 0 < a <= b:
        raise SystemExit(f"make_templates: need 0 < width (short side, {a:g}) <= height (long side, {b:g})")
    return a, b


def _write_template_files(out, name, template_lines, a, b, d, t, mass, nsph, rbound, area,
                          d_comment="sphere diameter [m]", nsph_comment="spheres per block", area_comment="true area [m2]",
                          extra_info=()):
    """templates.in (``template_lines``) and info.in (the block variables every deck reads, then
    ``extra_info`` lines) of one template folder."""
    with open(os.path.join(out, "templates.in"), "w") as f:
        f.write("\n".join(template_lines) + "\n")
    with open(os.path.join(out, "info.in"), "w") as f:
        f.write(f"# generated by tools/make_templates.py: template info for {name}\n")
        f.write(f"variable blk_a equal {a:.10g}     # short side [m]\n")
        f.write(f"variable blk_b equal {b:.10g}     # long side [m]\n")
        f.write(f"variable blk_d equal {d:.10g}     # {d_comment}\n")
        f.write(f"variable blk_t equal {t:.10g}     # out-of-plane thickness [m]\n")
        f.write(f"variable blk_mass equal {mass:.10g}  # block mass [kg]\n")
        f.write(f"variable blk_nsph equal {nsph}    # {nsph_comment}\n")
        f.write(f"variable blk_rbound equal {rbound:.10g}  # bounding radius [m]\n")
        f.write(f"variable blk_area equal {area:.10g}  # {area_comment}\n")
        for line in extra_info:
            f.write(line + "\n")


def write_block(size, n, ratio, thickness, outroot, quiet=False, width=None, height=None, rho=RHO_ICE,
                orientations=NROT, layout="grid", corner_radius=0.0):
    """Write one template folder ``<outroot>/<size>_n<n>_r<ratio>``. ``width``/``height`` (short/long
    side [m]) default to the preset of ``size``; ``orientations`` N <= 12 at 180/N degree steps."""
    a, b = block_sides(size, width, height)
    nrot = int(orientations)
    if not 1 <= nrot <= NROT:
        raise SystemExit(f"make_templates: orientations = {nrot} not allowed; allowed: 1..{NROT}")
    drot = 180.0 / nrot
    try:
        bp = block_props(a, b, n, ratio, thickness, rho, layout, corner_radius)
    except ValueError as e:
        raise SystemExit(f"make_templates: {e}")
    pts, d, t, mass, nsph = bp["pts"], bp["d"], bp["t"], bp["mass"], bp["nsph"]
    _, corner, notch = shape_error(a, b, pts, d, res=200)   # corner rounding and deepest notch (exact)
    sm = shape_metrics(a, b, d, bp["n"], bp["m"], bp["s_a"], bp["s_b"])
    sm["nsph"] = nsph
    if layout == "grid":
        name = f"{size}_n{n}_r{ratio:g}"
        m = bp["m"]
    else:
        name = f"{size}_p" + (f"c{corner_radius * 1e3:g}mm" if corner_radius else f"{n}") + f"_r{ratio:g}"
    out = os.path.join(outroot, name)
    os.makedirs(out, exist_ok=True)
    rbound = bp["rbound"]
    # the command line that reproduces this folder (flags at their defaults are left out, so the
    # committed small/large templates keep their header)
    flags = f"--size {size} --n {n} --ratio {ratio:g}" + (f" --thickness {thickness:g}" if thickness else "")
    if SIZES.get(size) != (a, b):
        flags += f" --width {a:g} --height {b:g}"
    if rho != RHO_ICE:
        flags += f" --density {rho:g}"
    if nrot != NROT:
        flags += f" --orientations {nrot}"
    if layout != "grid":
        flags += f" --layout {layout}" + (f" --corner-radius {corner_radius:g}" if corner_radius else "")
    lines_in = [
        f"# generated by tools/make_templates.py {flags}",
        (f"# block {b:g} x {a:g} m, {n} x {m} = {n * m} spheres of d = {d:.6g} m, thickness {t:.6g} m," if layout == "grid"
         else f"# block {b:g} x {a:g} m, {nsph} spheres of d = {d:.6g} m on the perimeter ({bp['n']} x {bp['m']} rows), "
              f"thickness {t:.6g} m,"),
        f"# mass {mass:.6g} kg (rho {rho:g} x area x thickness), {nrot} orientations at {drot:g} deg.",
        f"# needs: variables tdir (this directory), tmpl_seed_1..{nrot}, dist_seed (inputs/lib/seeds.in) (run seed: orientations); atom type 1.",
    ]
    for k in range(nrot):
        th = math.radians(drot * k)
        c, s = math.cos(th), math.sin(th)
        fn = os.path.join(out, f"rot{k:02d}.txt")
        with open(fn, "w") as f:
            f.write(f"# {size} block rotated {drot * k:g} deg: x y z r [m]\n")
            for (px, py) in pts:
                f.write(f"{c * px - s * py:.10e} {s * px + c * py:.10e} 0.0 {d / 2:.10e}\n")
        I = inertia(a, b, t, mass, th)
        lines_in.append(
            f"fix pts{k + 1} all particletemplate/multisphere ${{tmpl_seed_{k + 1}}} atom_type 1 "
            f"density constant {rho:g} nspheres {nsph} ntry 100000 "
            f"spheres file ${{tdir}}/rot{k:02d}.txt scale 1.0 type {k + 1} "
            f"mass {mass:.10e} inertia_tensor {I[0, 0]:.10e} {I[0, 1]:.10e} {I[0, 2]:.10e} "
            f"{I[1, 1]:.10e} {I[1, 2]:.10e} {I[2, 2]:.10e} use_density "
            f"fflag on on off tflag off off on")
    w = 1.0 / nrot
    dist = " ".join(f"pts{k + 1} {w:.10f}" for k in range(nrot))
    lines_in.append(f"fix pdd_blocks all particledistribution/discrete/numberbased ${{dist_seed}} {nrot} {dist}")
    _write_template_files(out, name, lines_in, a, b, d, t, mass, nsph, rbound, a * b)
    txt = (f"{name}: {bp['n']}x{bp['m']}={bp['n'] * bp['m']} spheres," if layout == "grid" else
           f"{name}: {nsph} spheres on the perimeter,") + (f" d={d * 1e3:.3f} mm, t={t * 1e3:.3f} mm, mass={mass * 1e3:.4f} g; "
           f"outline area {sm['area_outline'] * 1e4:.4f} cm2 vs {a * b * 1e4:.4f} cm2 ({100 * sm['area_error']:+.2f} %), "
           f"corner rounding {corner * 1e3:.3f} mm, edge notch depth {notch * 1e3:.3f} mm")
    txt2 = shape_line(name, bp, sm)   # the analytic shape
    with open(os.path.join(out, "shape.txt"), "w") as f:
        f.write(txt + "\n" + txt2 + "\n")
    if not quiet:
        print(txt)
        print(txt2)
    return dict(name=name, n=bp["n"], m=bp["m"], d=d, t=t, mass=mass, area_union=sm["area_outline"], area=a * b,
                corner=corner, notch=notch, nsph=nsph, shape=sm)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--size", nargs="+", default=["small", "large"],
                   help=f"size name(s); presets {sorted(SIZES)}, any other name needs --width and --height")
    p.add_argument("--width", type=float, default=None, help="short side a [m] (default: the preset's)")
    p.add_argument("--height", type=float, default=None, help="long side b [m] (default: the preset's)")
    p.add_argument("--density", type=float, default=RHO_ICE, help=f"block density [kg/m3] (default {RHO_ICE:g})")
    p.add_argument("--orientations", type=int, default=NROT,
                   help=f"number of pre-rotated templates, 180/N degrees apart, 1..{NROT} (default {NROT})")
    p.add_argument("--n", nargs="+", type=int, default=[2], help="spheres along the short side")
    p.add_argument("--ratio", type=float, default=2.0, help="sphere diameter / spacing (>= 1)")
    p.add_argument("--thickness", type=float, default=0.0, help="out-of-plane thickness [m] (0 = d)")
    p.add_argument("--layout", choices=LAYOUTS, default="grid",
                   help="grid: n x m spheres filling the block; perimeter: spheres on the perimeter only")
    p.add_argument("--corner-radius", type=float, default=0.0,
                   help="perimeter layout: sphere radius = corner radius [m] (0 = the grid's d / 2)")
    p.add_argument("--block-model", choices=BLOCK_MODELS, default="clump",
                   help="clump: multisphere templates (the layouts above); superquadric: one flat-faced body")
    p.add_argument("--blockiness", type=float, default=BLOCKINESS_DEFAULT,
                   help=f"superquadric blockiness n, {BLOCKINESS_RANGE[0]:g}..{BLOCKINESS_RANGE[1]:g} (default {BLOCKINESS_DEFAULT:g})")
    p.add_argument("--out", default=os.path.join(ROOT, "inputs", "templates"))
    p.add_argument("--report", action="store_true", help="print the shape table, write nothing")
    args = p.parse_args(argv)
    if (args.width is not None or args.height is not None) and len(args.size) != 1:
        p.error("--width/--height describe one size: give exactly one --size")
    kw = dict(width=args.width, height=args.height, rho=args.density, orientations=args.orientations,
              layout=args.layout, corner_radius=args.corner_radius)

    def write_all(outroot):
        if args.block_model == "superquadric":
            for s in args.size:
                write_superquadric(s, args.thickness, outroot, args.width, args.height, args.density,
                                   args.blockiness, args.n[0], args.ratio)
            return
        for s in args.size:
            for n in args.n:
                write_block(s, n, args.ratio, args.thickness, outroot, **kw)

    if args.report:
        import tempfile
        with tempfile.TemporaryDirectory() as tmp:
            write_all(tmp)
        return 0
    write_all(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
