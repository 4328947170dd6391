"""Jams: whether a shear run ends locked, and which contacts hold the energy it stores (issue 29, 4).

A rubble that shears stores little elastic energy at the end; a chain of rigid blocks locked between
the box's walls holds its springs (af7c740's large seed 2 at mu = 0.7 stored 24 J of 42 J of work).
A run is **jammed** when the elastic energy stored in its contacts at the end exceeds ``JAM_SHARE`` of
the work put in (the books: ``elastic`` of timeseries.csv; the work its energy budget has, ``work_in``:
the walls' work, the lid load's and gravity's).

*Where* comes from the deck's last output, the contacts at the end (``contacts/pairs_final.dump``:
sphere pairs, ``contacts/walls_final.dump``: sphere-wall contacts, both with the force on the sphere; see
inputs/shear.in). A contact's stored energy is that of its springs, F_n^2/(2 k_n) + F_t^2/(2 k_t) with
k = stiffness x thickness (normal_model_evp.h: the books' elastic energy is the same with the elastic
force alone, so the dashpots' share of the dumped force makes this an estimate; ``proxy_over_books``
says how close its sum is to the books'). Contacts are grouped by where they are:

- block-block at the shear plane (contact point within ``band`` of y_split), in the lower or the upper
  half; block-lid;
- a wall contact by the face it touches (the nearest face of its mesh to the sphere's centre): the
  lower box's floor, sides, flange; the upper box's sides (``at the shear plane`` when the sphere's
  centre is within ``band`` of y_split: the moving wall's bottom corner) and flange.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

JAM_SHARE = 0.05   # [-] stored elastic energy at the end / work put in, above which a run is jammed
STORED = ("the elastic energy stored in the contacts' springs at the end of the shear (the books' `elastic`, "
          "last row of timeseries.csv)")
WORK = ("the work put in over the run, the energy budget's `work in` (the walls' work, the lid load's "
        "-F_lid Δy_lid, gravity's -ΔPE; analysis/tables/energy_books.py `add_external_work`, `budget_terms`)")
PLACE = ("the contacts at the end (contacts/pairs_final.dump, contacts/walls_final.dump) grouped by place, "
         "each contact's spring energy F_n²/(2 k_n) + F_t²/(2 k_t); the place holding most and its share; "
         "proxy/books = the contacts' sum over the books' stored energy (the dumped forces include the dashpots)")


def criterion_text() -> str:
    """The jam criterion in words, with its threshold (the reports and findings.json quote it)."""
    return (f"a run is jammed when the stored energy at the end exceeds {JAM_SHARE * 100:g} % (JAM_SHARE = "
            f"{JAM_SHARE:g}) of the work put in; stored energy: {STORED}; work: {WORK}")

PAIR_COLS = ["x1", "y1", "z1", "x2", "y2", "z2", "id1", "id2", "periodic", "fx", "fy", "fz"]
WALL_COLS = ["xc", "yc", "zc", "xs", "ys", "zs", "mesh", "tri", "id", "fx", "fy", "fz"]   # contact point, sphere centre


def stored_share(elastic_end: float, work_in: float) -> float:
    """Elastic energy stored at the end as a share of the work put in (nan without work)."""
    return elastic_end / work_in if work_in > 0 else float("nan")


def is_jammed(elastic_end: float, work_in: float, share: float = JAM_SHARE) -> bool:
    return stored_share(elastic_end, work_in) > share


def read_local_dump(path: str | Path, columns: list[str]) -> pd.DataFrame:
    """The last snapshot of a LAMMPS ``dump local`` file, its columns named ``columns``."""
    lines = Path(path).read_text().splitlines()
    starts = [i for i, s in enumerate(lines) if s.startswith("ITEM: NUMBER OF ENTRIES")]
    if not starts:
        raise ValueError(f"{path}: no 'ITEM: NUMBER OF ENTRIES' (not a dump local file)")
    i = starts[-1]
    n = int(lines[i + 1])
    j = next(k for k in range(i, len(lines)) if lines[k].startswith("ITEM: ENTRIES"))
    rows = [s.split() for s in lines[j + 1:j + 1 + n]]
    if len(rows) != n or any(len(r) != len(columns) for r in rows):
        raise ValueError(f"{path}: {n} entries of {len(columns)} columns expected, the file has "
                         f"{len(rows)} rows of {sorted({len(r) for r in rows})} columns")
    return pd.DataFrame(np.array(rows, dtype=float).reshape(n, len(columns)), columns=columns)


def spring_energy(fn: np.ndarray, ft: np.ndarray, kn: float, kt: float) -> np.ndarray:
    """Energy of a contact's normal and tangential springs holding forces fn, ft [J]."""
    return fn * fn / (2.0 * kn) + ft * ft / (2.0 * kt)


def pair_force_components(d: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """Normal and tangential force magnitudes of sphere pairs (normal along the line of centres)."""
    n = d[["x2", "y2", "z2"]].to_numpy() - d[["x1", "y1", "z1"]].to_numpy()
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    f = d[["fx", "fy", "fz"]].to_numpy()
    fn = np.einsum("ij,ij->i", f, n)
    ft = np.linalg.norm(f - fn[:, None] * n, axis=1)
    return np.abs(fn), ft


def box_faces(L: float, y_split: float, y_top: float, flange: float, dx: float) -> dict[int, dict]:
    """The box's faces per mesh (0 lower, 1 upper; inputs/lib/walls.in) as 2D segments, the upper
    half displaced by dx along x."""
    return {
        0: {"floor": ((0.0, 0.0), (L, 0.0)),
            "side left": ((0.0, 0.0), (0.0, y_split)),
            "side right": ((L, 0.0), (L, y_split)),
            "flange": ((L, y_split), (L + flange, y_split))},
        1: {"side left": ((dx, y_split), (dx, y_top)),
            "side right": ((L + dx, y_split), (L + dx, y_top)),
            "flange": ((dx - flange, y_split), (dx, y_split))},
    }


def distance_to_segment(px: np.ndarray, py: np.ndarray, seg) -> np.ndarray:
    (x0, y0), (x1, y1) = seg
    ex, ey = x1 - x0, y1 - y0
    s = np.clip(((px - x0) * ex + (py - y0) * ey) / (ex * ex + ey * ey), 0.0, 1.0)
    return np.hypot(px - (x0 + s * ex), py - (y0 + s * ey))


def wall_face(mesh: np.ndarray, x: np.ndarray, y: np.ndarray, faces: dict[int, dict]) -> list[str]:
    """The face of its mesh nearest to each sphere centre (the face the contact is on)."""
    out = []
    for m, px, py in zip(mesh.astype(int), x, y):
        names = list(faces[m])
        dist = [float(distance_to_segment(np.array(px), np.array(py), faces[m][k])) for k in names]
        out.append(names[int(np.argmin(dist))])
    return out


def contact_classes(pairs: pd.DataFrame, walls: pd.DataFrame, spheres: pd.DataFrame, *, y_split: float,
                    band: float, faces: dict[int, dict]) -> tuple[list[str], list[str]]:
    """Where each pair and each wall contact is (the groups of the module's docstring). ``spheres``:
    the final sphere dump (id, type, x, y); the lid's spheres are atom type 2 (lib/block_clump.in)."""
    by_id = spheres.set_index("id")
    lid = set(by_id.index[by_id["type"] == 2])
    pc = []
    for i1, i2, y1, y2 in zip(pairs["id1"], pairs["id2"], pairs["y1"], pairs["y2"]):
        if int(i1) in lid or int(i2) in lid:
            pc.append("block-lid")
            continue
        yc = 0.5 * (y1 + y2)
        pc.append("block-block at the shear plane" if abs(yc - y_split) <= band
                  else "block-block, lower half" if yc < y_split else "block-block, upper half")
    sx, sy = walls["xs"].to_numpy(), walls["ys"].to_numpy()
    wc = []
    for m, face, y in zip(walls["mesh"].astype(int), wall_face(walls["mesh"].to_numpy(), sx, sy, faces), sy):
        half = "lower box" if m == 0 else "upper box"
        at_plane = " at the shear plane" if (m == 1 and face.startswith("side") and abs(y - y_split) <= band) else ""
        wc.append(f"{half}: {face}{at_plane}")
    return pc, wc


def stored_by_place(rundir: str | Path, *, kn: float, kt: float, y_split: float, band: float,
                    faces: dict[int, dict], spheres: pd.DataFrame) -> pd.DataFrame:
    """Per place (contact_classes): contacts, their stored energy [J] (spring_energy of the dumped
    forces), its share, and the largest single contact's energy [J], largest first."""
    rundir = Path(rundir)
    pairs = read_local_dump(rundir / "contacts" / "pairs_final.dump", PAIR_COLS)
    walls = read_local_dump(rundir / "contacts" / "walls_final.dump", WALL_COLS)
    fn_p, ft_p = pair_force_components(pairs)
    pc, wc = contact_classes(pairs, walls, spheres, y_split=y_split, band=band, faces=faces)
    normal = {"floor": (0, 1), "flange": (0, 1), "side left": (1, 0), "side right": (1, 0)}
    nw = np.array([normal[c.split(": ")[1].replace(" at the shear plane", "")] for c in wc], dtype=float).reshape(-1, 2)
    fw = walls[["fx", "fy"]].to_numpy()
    fn_w = np.abs(np.einsum("ij,ij->i", fw, nw))     # the faces are axis-aligned: their normal is x or y
    ft_w = np.sqrt(np.maximum(np.linalg.norm(walls[["fx", "fy", "fz"]].to_numpy(), axis=1) ** 2 - fn_w ** 2, 0.0))
    e = np.concatenate([spring_energy(fn_p, ft_p, kn, kt), spring_energy(fn_w, ft_w, kn, kt)])
    d = pd.DataFrame({"place": pc + wc, "energy": e})
    total = float(d["energy"].sum())
    g = d.groupby("place")["energy"].agg(contacts="size", energy="sum", largest="max").reset_index()
    g["share"] = g["energy"] / total if total > 0 else math.nan
    return g.sort_values("energy", ascending=False).reset_index(drop=True)


def run_geometry(rundir: str | Path) -> dict:
    """The box, the springs and the band of a shear run, from its run_state.json and template: L, y_split,
    y_top, flange [m], dx (the upper half's offset at the end: the last displacement of timeseries.csv) [m],
    band (the block's long side) [m], kn, kt [N/m]."""
    import json

    from ..readers.io import read_timeseries
    from ..setup.deck_registry import param
    from .energy_books import read_deck_info
    from .per_run import run_state

    rundir = Path(rundir)
    state = run_state(rundir)
    v = json.loads((rundir / "run_state.json").read_text())["variables"]

    def num(k):
        return float(v[k]) if k in v else float(param(k).default)

    H = num("H")
    y_split = float(v["y_split"]) if "y_split" in v else H / 2.0            # lib/vars.in: H/2 unless given
    info = read_deck_info(state["tdir"] / "info.in")
    t = state["thickness"]
    ts = read_timeseries(rundir / "timeseries.csv")
    return {"L": num("L"), "y_split": y_split, "y_top": H * num("ins_factor") + 0.05,   # shear.in's y_top
            "flange": num("flange"), "dx": float(ts["displacement"].iloc[-1]),
            "band": max(info["blk_a"], info["blk_b"]), "kn": num("kn_pa") * t, "kt": num("kt_pa") * t}


def jam_summary(rundir: str | Path) -> tuple[dict, pd.DataFrame]:
    """A run's jam verdict and where its stored energy sits: ({stored_end [J], work [J], stored_share,
    jammed, place (the place holding most), place_share, proxy_over_books}, stored_by_place table)."""
    from ..readers.io import read_dump_snapshots, read_timeseries
    from .energy_books import add_external_work, budget_terms
    from .per_run import run_state

    rundir = Path(rundir)
    st = run_state(rundir)
    # the work terms the run's energy budget has (per_run.run_tables): the deck's plus the lid's load
    ts, _ = add_external_work(read_timeseries(rundir / "timeseries.csv"), rundir, st["tdir"], st["pack_dir"],
                              st["g"], st["dt"])
    work_terms, stored_terms, _, _ = budget_terms(ts)
    # a run without the books (energy 0) has no stored energy to judge: its places are still told
    books = "elastic" in stored_terms and bool(work_terms)
    stored = float(stored_terms["elastic"][-1]) if books else math.nan
    work = float(sum(w[-1] - w[0] for w in work_terms.values())) if books else math.nan   # the budget's work_in
    g = run_geometry(rundir)
    spheres = read_dump_snapshots(rundir / "dump" / "shear_final.dump")[-1][1]
    places = stored_by_place(rundir, kn=g["kn"], kt=g["kt"], y_split=g["y_split"], band=g["band"],
                             faces=box_faces(g["L"], g["y_split"], g["y_top"], g["flange"], g["dx"]),
                             spheres=spheres)
    top = places.iloc[0] if len(places) else None
    out = {"stored_end": stored, "work": work, "stored_share": stored_share(stored, work),
           "jammed": is_jammed(stored, work), "place": None if top is None else top["place"],
           "place_share": math.nan if top is None else float(top["share"]),
           "proxy_over_books": float(places["energy"].sum()) / stored if books and stored > 0 else math.nan}
    return out, places
