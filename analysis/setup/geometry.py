"""Geometry of a block template: sphere layouts of a clump, superquadric blocks, analytic shape, inertia.

The one definition of a block's geometry and mass, used by the template writer
(:mod:`analysis.setup.templates`, ``tools/make_templates.py``) and by the config checks and the time step
(:func:`analysis.setup.config.block_geometry`, :func:`analysis.setup.config.stable_dt`).

Geometry of a template (long side along x at 0 degrees): ``n`` spheres along the short side ``a``
and ``m`` along the long side ``b``, on a regular grid, all of diameter ``d``; the grid is placed so
that the sphere union's bounding box is exactly ``b x a``.  With ``ratio = d / spacing`` (1 =
touching, 2 = each sphere reaches its neighbour's centre):

    s_a = a / (n - 1 + ratio),   d = ratio * s_a,
    m   = max(2, ceil((b - d) / s_a) + 1),   s_b = (b - d) / (m - 1).

Smoother clumps (layout ``perimeter``): spheres on the block's perimeter only, of diameter
``d = 2 x corner_radius`` (default: the grid's ``d`` for ``n`` and ``ratio``) at a spacing of at most
``d / ratio`` along each side, the end spheres tangent to the rectangle's corners.

Shape of a template (analytic, :func:`shape_metrics`): area of the outline (the sphere union with its
interior filled) against the rectangle, corner radius and rounding, scallop (notch) depth of the faces,
the **bump height** and **nesting angle** a sphere of the same diameter meets sliding along a face
(centre-line excursion ``d - sqrt(d^2 - s^2/4)`` and contact-normal tilt ``asin(s / 2d)`` for sphere
spacing ``s``).

Flat-faced blocks (block model ``superquadric``, docs/superquadric.md): one superquadric per block,
|x/(b/2)|^n + |y/(a/2)|^n + |z/(t/2)|^n = 1 with blockiness ``n``, long side on x; mass rho * A * t, A the
superellipse area 4 (a/2)(b/2) G(1+1/n)^2 / G(1+2/n); LIGGGHTS computes the mass from the 3D volume,
V = 2 (a/2)(b/2)(t/2) e^2 B(e/2, e+1) B(e/2, e/2+1), e = 2/n.
"""
from __future__ import annotations

import math

import numpy as np

RHO_ICE = 917.0      # default density [kg/m3]
LAYOUTS = ("grid", "perimeter")   # sphere layouts (module docstring)
BLOCK_MODELS = ("clump", "superquadric")   # block models (module docstring; config block_sizes.<size>.block_model)
BLOCKINESS_RANGE = (4.0, 10.0)   # allowed superquadric blockiness: >= 12 loses contacts (docs/superquadric.md)
BLOCKINESS_DEFAULT = 8.0


def grid(a, b, n, ratio):
    """Sphere centres (k x 2, block centred at origin, long side b along x) and diameter."""
    if n < 1:
        raise ValueError("n >= 1")
    s_a = a / (n - 1 + ratio)
    d = ratio * s_a
    if n == 1:
        d = a
    m = max(2, int(math.ceil((b - d) / s_a - 1e-9)) + 1)   # s_b <= s_a: no gaps
    s_b = (b - d) / (m - 1)
    xs = -b / 2 + d / 2 + s_b * np.arange(m)
    ys = -a / 2 + d / 2 + (s_a * np.arange(n) if n > 1 else np.zeros(1))
    X, Y = np.meshgrid(xs, ys)
    return np.column_stack([X.ravel(), Y.ravel()]), d, n, m


def side_spacing(length, d, ratio):
    """Sphere centres along one side of ``length`` for spheres of diameter ``d`` at a spacing of at most
    ``d / ratio``, the end spheres tangent to the side's ends: (centres, count, spacing)."""
    span = length - d
    if span <= 1e-12 * length:
        return np.zeros(1), 1, 0.0
    k = max(2, int(math.ceil(span / (d / ratio) - 1e-9)) + 1)
    sp = span / (k - 1)
    return -length / 2 + d / 2 + sp * np.arange(k), k, sp


def perimeter(a, b, d, ratio):
    """Sphere centres (k x 2) of the perimeter layout: the boundary nodes of the grid of
    :func:`side_spacing` rows (short side a along y) and columns (long side b along x), row by row."""
    if not 0 < d <= a * (1 + 1e-12):
        raise ValueError(f"sphere diameter {d:g} m is not allowed; allowed: 0 < d <= the short side {a:g} m "
                         "(corner radius <= half the short side)")
    xs, m, _ = side_spacing(b, d, ratio)
    ys, n, _ = side_spacing(a, d, ratio)
    pts = [(x, y) for i, y in enumerate(ys) for j, x in enumerate(xs)
           if i in (0, n - 1) or j in (0, m - 1)]
    return np.array(pts, dtype=float), n, m


def block_props(a, b, n, ratio, thickness=0.0, rho=RHO_ICE, layout="grid", corner_radius=0.0):
    """Geometry and mass of one block template: the one definition used here and by the config checks
    (analysis/setup/config.py). Returns dict(pts, d, n, m, nsph, t, mass, rbound, area, s_a, s_b, layout);
    n, m = spheres along the short / long side, s_a, s_b their spacings; ``thickness`` 0 = d.
    ``layout`` grid | perimeter; ``corner_radius`` [m] (perimeter only; 0 = the grid's d / 2)."""
    if layout not in LAYOUTS:
        raise ValueError(f"layout = {layout!r} is not allowed; allowed: {', '.join(LAYOUTS)}")
    if ratio < 1:
        raise ValueError(f"ratio = {ratio!r} is not allowed; allowed: ratio >= 1 (sphere diameter / spacing)")
    if corner_radius < 0 or (corner_radius and layout != "perimeter"):
        raise ValueError(f"corner_radius = {corner_radius!r} is not allowed; allowed: 0 (the grid's), or > 0 "
                         "with layout perimeter")
    pts, d, n, m = grid(a, b, n, ratio)
    if layout == "perimeter":
        d = 2.0 * corner_radius if corner_radius else d
        pts, n, m = perimeter(a, b, d, ratio)
    s_a = (a - d) / (n - 1) if n > 1 else 0.0
    s_b = (b - d) / (m - 1) if m > 1 else 0.0
    t = thickness if thickness else d
    return dict(pts=pts, d=d, n=n, m=m, nsph=len(pts), t=t, mass=rho * a * b * t,
                rbound=math.hypot(b / 2, a / 2), area=a * b, s_a=s_a, s_b=s_b, layout=layout)


def _beta(x: float, y: float) -> float:
    return math.gamma(x) * math.gamma(y) / math.gamma(x + y)


def superellipse_area(a: float, b: float, n: float) -> float:
    """Area [m2] of |x/(b/2)|^n + |y/(a/2)|^n <= 1 (a, b the short and long side)."""
    return a * b * math.gamma(1.0 + 1.0 / n) ** 2 / math.gamma(1.0 + 2.0 / n)


def superquadric_volume(hx: float, hy: float, hz: float, n: float) -> float:
    """Volume [m3] of the superquadric of half-axes hx, hy, hz and blockiness n (both exponents), as
    LIGGGHTS 3.8.0 computes it (math_extra_liggghts_superquadric.cpp, volume_superquadric)."""
    e = 2.0 / n
    return 2.0 * hx * hy * hz * e * e * _beta(0.5 * e, e + 1.0) * _beta(0.5 * e, 0.5 * e + 1.0)


def superquadric_props(a, b, thickness=0.0, rho=RHO_ICE, blockiness=BLOCKINESS_DEFAULT, n=2, ratio=2.0):
    """Geometry and mass of a superquadric block (module docstring): the keys of :func:`block_props`
    (nsph 1, d the grid's sphere diameter of ``n`` and ``ratio``, t = thickness or d, mass = rho A t)
    plus blockiness, density (the particle density that gives that mass from the 3D volume), top
    (the largest height of the block above its centre at any orientation about z) and volume."""
    lo, hi = BLOCKINESS_RANGE
    if not lo <= blockiness <= hi:
        raise ValueError(f"blockiness = {blockiness!r} is not allowed; allowed: {lo:g} <= blockiness <= {hi:g} "
                         "(>= 12 loses contacts, docs/superquadric.md)")
    _, d, _, _ = grid(a, b, n, ratio)
    t = thickness if thickness else d
    area = superellipse_area(a, b, blockiness)
    vol = superquadric_volume(b / 2, a / 2, t / 2, blockiness)
    mass = rho * area * t
    # the block's reach above its centre, over all angles: the superellipse's support function maximum
    th = np.linspace(0.0, 0.5 * math.pi, 2001)
    c, s_ = np.cos(th), np.sin(th)
    r = (np.abs(c / (b / 2)) ** blockiness + np.abs(s_ / (a / 2)) ** blockiness) ** (-1.0 / blockiness)
    top = float(np.max(r))     # the farthest boundary point from the centre (the corner's)
    return dict(pts=np.zeros((1, 2)), d=d, n=1, m=1, nsph=1, t=t, mass=mass, rbound=math.hypot(b / 2, a / 2),
                area=area, s_a=0.0, s_b=0.0, layout="superquadric", blockiness=float(blockiness),
                density=mass / vol, top=top, volume=vol)


def _gap_area(s, r):
    """Area between a face (the line tangent to a row of circles of radius r) and two neighbouring
    circles whose centres are s apart (s <= 2 r): s r - (s/2) sqrt(r^2 - s^2/4) - r^2 asin(s / 2r)."""
    return s * r - 0.5 * s * math.sqrt(max(r * r - s * s / 4.0, 0.0)) - r * r * math.asin(min(s / (2 * r), 1.0))


def shape_metrics(a, b, d, n, m, s_a, s_b):
    """Analytic shape of a template whose outline is a rectangle of sphere rows (n along the short side a,
    spacing s_a; m along the long side b, spacing s_b; diameter d; corner spheres tangent to two sides).

    area_outline = a b - (4 - pi) r^2 - 2 (m - 1) gap(s_b) - 2 (n - 1) gap(s_a), r = d / 2 (the sphere
    union with its interior filled; exact for s <= d); corner_rounding = (sqrt 2 - 1) r (rectangle
    corner to the outline along the diagonal); notch = r - sqrt(r^2 - s^2/4) (scallop depth of a face);
    bump = d - sqrt(d^2 - s^2/4) (excursion of a sphere of diameter d sliding over the face's spheres,
    centre line); nesting = asin(s / 2d) (tilt of that sphere's contact normal in a notch)."""
    r = d / 2.0
    area = a * b - (4.0 - math.pi) * r * r - 2 * (m - 1) * _gap_area(s_b, r) - 2 * (n - 1) * _gap_area(s_a, r)
    out = dict(area_outline=area, area_error=area / (a * b) - 1.0, corner_radius=r,
               corner_rounding=(math.sqrt(2.0) - 1.0) * r, nsph=None)
    for side, s in (("long", s_b), ("short", s_a)):
        out[f"spacing_{side}"] = s
        out[f"notch_{side}"] = r - math.sqrt(max(r * r - s * s / 4.0, 0.0))
        out[f"bump_{side}"] = d - math.sqrt(max(d * d - s * s / 4.0, 0.0))
        out[f"nesting_deg_{side}"] = math.degrees(math.asin(min(s / (2.0 * d), 1.0)))
    return out


def shape_error(a, b, pts, d, res=2000):
    """Area of the outline (sphere union, in-plane cross-section, with the interior between the sphere
    centres filled: a perimeter layout is hollow) vs the rectangle, by rasterising; corner rounding;
    the deepest edge notch. The analytic values are :func:`shape_metrics`'."""
    r = d / 2
    xs = np.linspace(-b / 2, b / 2, res)
    ys = np.linspace(-a / 2, a / 2, int(res * a / b))
    X, Y = np.meshgrid(xs, ys)
    inside = np.zeros_like(X, dtype=bool)
    for (px, py) in pts:
        inside |= (X - px) ** 2 + (Y - py) ** 2 <= r * r
    inside |= (np.abs(X) <= b / 2 - r) & (np.abs(Y) <= a / 2 - r)
    area_union = inside.mean() * a * b
    corner = (math.sqrt(2) - 1) * r       # corner to union boundary along the diagonal
    # scallop (notch) depth between two neighbours on an edge
    s_max = max(np.diff(np.unique(np.round(pts[:, 0], 12))).max() if len(np.unique(pts[:, 0])) > 1 else 0,
                np.diff(np.unique(np.round(pts[:, 1], 12))).max() if len(np.unique(pts[:, 1])) > 1 else 0)
    notch = r - math.sqrt(max(r * r - (s_max / 2) ** 2, 0.0))
    return area_union, corner, notch


def inertia(a, b, t, m, theta):
    """Inertia tensor (about the centroid) of a solid a x b x t box, long side b along x
    rotated by theta about z.  Physics convention (off-diagonal = -int x y dm)."""
    I0 = np.diag([m * (a * a + t * t) / 12.0, m * (b * b + t * t) / 12.0, m * (a * a + b * b) / 12.0])
    c, s = math.cos(theta), math.sin(theta)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    I = R @ I0 @ R.T
    I[np.abs(I) < 1e-30] = 0.0
    I[0, 2] = I[2, 0] = I[1, 2] = I[2, 1] = 0.0   # exactly planar principal axis
    return I
