#!/usr/bin/env python
"""Benchmark of ``delvor.mesh`` on CAD parts against Gmsh meshing the same planar faces at the same size.

Cases: bd_warehouse's OpenBuilds router spindle mount (115 planar faces of 167), a polyhedral block made in
build123d (chamfered corners, pockets and through slots, every face planar), a STEP file made by another
CAD system and bd_warehouse's blind flange (4 planar faces of 16, a rim around eight bolt holes). Each
(case, mesher) pair runs in a fresh subprocess that builds (or reads) the part first, untimed.

- delvor: the first ``delvor.mesh`` call of the process is reported apart (numba compilation or cache load);
  then ``--repeat`` calls, median wall time, split with ``SurfaceMesh.info["timings"]`` of the median call.
  The rows ``delvor-threads`` and ``delvor-processes`` pass an executor of one worker per usable CPU.
- Gmsh: the shape is written to a BREP file with OCP's ``BRepTools`` and read with
  ``gmsh.model.occ.importShapes``; only surfaces whose ``gmsh.model.getType`` is ``"Plane"`` (and their
  curves and points) stay visible and ``Mesh.MeshOnlyVisible = 1`` meshes only those;
  ``Mesh.MeshSizeMin = Max = size``, ``Mesh.Algorithm = 6`` (Frontal-Delaunay), one thread; median time of
  ``generate(2)`` over ``--repeat`` calls (``mesh.clear()`` in between).

Quality is computed afterwards, in the parent, by one piece of code for every mesher.

    python benchmarks/bench_cad.py
    python benchmarks/bench_cad.py --repeat 5 --only router_spindle_mount
    python benchmarks/bench_cad.py --scale 0.5          # every size halved (about 4x the triangles)

Not part of the test suite. See benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_2d import (
    PROBE_NOTE,
    fill_numba_cache,
    fmt,
    load_note,
    machine,
    machine_probe,
    maxrss_bytes,
    probe_cell,
    source_state,
)

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
DEFAULT_STEP = REPO / ".." / "shared" / "cad" / "trimesh_featuretype.step"
EQUILATERAL = math.sqrt(3) / 4

# delvor variants: the defaults, the defaults with every face meshed on its own (no face takes the mesh of
# a face it is a translated copy of), a uniform sizing closer to what Gmsh is asked for (no local feature
# size, no curvature refinement beyond 45 degrees a segment), and the defaults with the faces meshed through
# an executor of one worker per usable CPU (threads; processes, started once by the first call)
DELVOR = {
    "delvor": {},
    "delvor-alone": {"copies": False},
    "delvor-uniform": {"feature": 0.0, "curvature": None},
    "delvor-threads": {"executor": "threads"},
    "delvor-processes": {"executor": "processes"},
}
MESHERS = (*DELVOR, "gmsh")

# the timing keys of delvor.cad.assemble.mesh, in pipeline order ("kernel" is inside "faces")
STEP_KEYS = ("topology", "edge_geometry", "loops", "edge_sizing", "edge_sampling", "faces")

# ----------------------------------------------------------------------------------------------------------
# cases (built inside the worker)


def _spindle_mount():
    from bd_warehouse.open_builds import RouterSpindleMount

    return RouterSpindleMount()


def _pocketed_block():
    """120 x 80 x 16 block, vertical edges chamfered, 4 x 3 rectangular pockets 6 deep and two rows of three
    through slots: 94 faces, all planar."""
    from build123d import (
        Axis,
        Box,
        BuildPart,
        BuildSketch,
        GridLocations,
        Locations,
        Mode,
        Rectangle,
        chamfer,
        extrude,
    )

    with BuildPart() as bp:
        Box(120, 80, 16)
        chamfer(bp.edges().filter_by(Axis.Z), 4)
        top = bp.faces().sort_by(Axis.Z)[-1]
        with BuildSketch(top), GridLocations(24, 22, 4, 3):
            Rectangle(16, 14)
        extrude(amount=-6, mode=Mode.SUBTRACT)
        for x in (-52, 52):
            with BuildSketch(top), GridLocations(0, 22, 1, 3), Locations((x, 0)):
                Rectangle(6, 14)
            extrude(amount=-16, mode=Mode.SUBTRACT)
    return bp.part


def _blind_flange():
    from bd_warehouse.flange import BlindFlange

    return BlindFlange(nps="3", flange_class=300)


def _step(path):
    def build():
        from build123d import import_step

        return import_step(str(path))

    return build


def case_list(step_path: Path) -> list[dict]:
    return [
        dict(name="router_spindle_mount", size=2.0, source="bd_warehouse.open_builds.RouterSpindleMount()",
             build=_spindle_mount),
        dict(name="pocketed_block", size=1.5, source="build123d: chamfered block, 12 pockets, 6 through slots",
             build=_pocketed_block),
        dict(name="trimesh_featuretype", size=2.0, source=f"STEP `{step_path.name}` (build123d import_step)",
             build=_step(step_path)),
        dict(name="blind_flange", size=1.0, source='bd_warehouse.flange.BlindFlange(nps="3", flange_class=300)',
             build=_blind_flange),
    ]


def cad_facts(part) -> dict:
    """Face counts and the CAD area of every planar face (TopExp.MapShapes order, 0-based)."""
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    from delvor.cad import occ

    maps = occ.ShapeMaps(part.wrapped)
    kinds = [occ.surface_type(f) for f in maps.faces]
    planar = [i for i, k in enumerate(kinds) if k == "plane"]
    area = 0.0
    for i in planar:
        props = GProp_GProps()
        BRepGProp.SurfaceProperties_s(maps.faces[i], props)
        area += props.Mass()
    return dict(n_faces=len(kinds), planar=planar, cad_area=area, n_edges=len(maps.edges))


# ----------------------------------------------------------------------------------------------------------
# meshers (inside the worker)


def _executor(kind: str | None):
    """The executor of a ``delvor-threads`` / ``delvor-processes`` row (None for the others): one worker per
    usable CPU; processes started with ``spawn`` (each imports delvor and loads its kernels at its first
    task, in the first call)."""
    if kind is None:
        return contextlib.nullcontext()
    import concurrent.futures as cf
    import multiprocessing

    from delvor.precompile import usable_cpus

    if kind == "threads":
        return cf.ThreadPoolExecutor(usable_cpus())
    return cf.ProcessPoolExecutor(usable_cpus(), mp_context=multiprocessing.get_context("spawn"))


def run_delvor(part, size, repeat, kw) -> dict:
    with _executor(kw.get("executor")) as pool:
        return _run_delvor(part, size, repeat, {**kw, "executor": pool})


def _run_delvor(part, size, repeat, kw) -> dict:
    import delvor

    t0 = time.perf_counter()
    sm = delvor.mesh(part, size, **kw)
    first = time.perf_counter() - t0
    first_timings = dict(sm.info["timings"])
    walls, splits = [], []
    for _ in range(repeat):
        sm = None  # free the previous mesh before the next call
        t0 = time.perf_counter()
        sm = delvor.mesh(part, size, **kw)
        walls.append(time.perf_counter() - t0)
        splits.append(dict(sm.info["timings"]))
    mid = int(np.argsort(walls)[len(walls) // 2])  # the median call (upper median for an even count)
    return dict(
        first_s=first,
        first_timings=first_timings,
        times=walls,
        time=float(np.median(walls)),
        split=splits[mid],
        split_wall=walls[mid],
        meshed_faces=sorted(int(f) for f in np.unique(sm.face_ids)),
        skipped=[(s.face_id, s.reason) for s in sm.skipped_faces],
        points=np.asarray(sm.points, np.float64),
        triangles=np.asarray(sm.triangles, np.int64),
    )


def run_gmsh(part, size, repeat, brep_path) -> dict:
    import gmsh
    from OCP.BRepTools import BRepTools

    if not BRepTools.Write_s(part.wrapped, str(brep_path)):
        raise RuntimeError("BRepTools.Write failed")
    gmsh.initialize(["-noenv"], readConfigFiles=False)
    try:
        opt = gmsh.option.setNumber
        opt("General.Terminal", 0)
        opt("General.NumThreads", 1)
        t0 = time.perf_counter()
        gmsh.model.add("part")
        gmsh.model.occ.importShapes(str(brep_path))
        gmsh.model.occ.synchronize()
        import_s = time.perf_counter() - t0
        surfaces = [t for _, t in gmsh.model.getEntities(2)]
        planar = sorted(t for t in surfaces if gmsh.model.getType(2, t) == "Plane")
        # only the planar surfaces, with their curves and points, are meshed
        gmsh.model.setVisibility(gmsh.model.getEntities(), 0)
        gmsh.model.setVisibility([(2, t) for t in planar], 1, recursive=True)
        opt("Mesh.MeshOnlyVisible", 1)
        opt("Mesh.Algorithm", 6)
        opt("Mesh.MeshSizeMin", size)
        opt("Mesh.MeshSizeMax", size)
        opt("Mesh.MeshSizeFromCurvature", 0)
        times = []
        for i in range(repeat):
            if i:
                gmsh.model.mesh.clear()
            t0 = time.perf_counter()
            gmsh.model.mesh.generate(2)
            times.append(time.perf_counter() - t0)
        tags, xyz, _ = gmsh.model.mesh.getNodes()
        index = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
        index[tags.astype(np.int64)] = np.arange(len(tags))
        tris, meshed, stray = [], [], []
        for t in surfaces:
            etypes, _, enodes = gmsh.model.mesh.getElements(2, t)
            n = 0
            for et, nodes in zip(etypes, enodes):
                if et == 2:  # 3-node triangle
                    tri = np.asarray(nodes, dtype=np.int64).reshape(-1, 3)
                    n += len(tri)
                    if t in planar:
                        tris.append(index[tri])
            if n and t in planar:
                meshed.append(t - 1)
            elif n:
                stray.append(t)
        return dict(
            times=times,
            time=float(np.median(times)),
            import_s=import_s,
            n_surfaces=len(surfaces),
            gmsh_planar=[t - 1 for t in planar],  # as 0-based face ids (tag i = i-th face of MapShapes)
            meshed_faces=meshed,
            stray_surfaces=stray,
            points=np.asarray(xyz, np.float64).reshape(-1, 3),
            triangles=np.concatenate(tris) if tris else np.empty((0, 3), np.int64),
        )
    finally:
        gmsh.finalize()


def worker(mesher: str, case_name: str, out_path: str, repeat: int, scale: float, step: str) -> None:
    res: dict = dict(mesher=mesher, case=case_name, load_at_start=_loadavg())
    try:
        case = next(c for c in case_list(Path(step)) if c["name"] == case_name)
        size = case["size"] * scale
        t0 = time.perf_counter()
        import delvor  # noqa: F401 - imported before timing, like the CAD library

        res["import_s"] = time.perf_counter() - t0
        t0 = time.perf_counter()
        part = case["build"]()
        res["build_s"] = time.perf_counter() - t0
        res.update(cad_facts(part))
        res["size"] = size
        res["probe_s"] = machine_probe()
        if mesher in DELVOR:
            out = run_delvor(part, size, repeat, DELVOR[mesher])
        elif mesher == "gmsh":
            out = run_gmsh(part, size, repeat, Path(out_path + ".brep"))
        else:
            raise ValueError(f"unknown mesher {mesher!r}")
        res["maxrss"] = maxrss_bytes()
        points, triangles = out.pop("points"), out.pop("triangles")
        res.update(out)
        np.savez(out_path, points=points, triangles=triangles)
    except BaseException as e:  # noqa: BLE001 - reported in the table
        res["error"] = f"{type(e).__name__}: {e}".strip().rstrip(":")
    Path(out_path + ".json").write_text(json.dumps(res))


# ----------------------------------------------------------------------------------------------------------
# measuring (parent process)


def quality(points, triangles) -> dict:
    """gamma = 2 r_in / R and the angles of 3D triangles; total area."""
    p = np.asarray(points, float)
    t = np.asarray(triangles, np.int64)
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    la = np.linalg.norm(c - b, axis=1)  # opposite corner 0
    lb = np.linalg.norm(a - c, axis=1)
    lc = np.linalg.norm(b - a, axis=1)
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    s = 0.5 * (la + lb + lc)
    with np.errstate(divide="ignore", invalid="ignore"):
        gamma = np.where(area > 0, 2 * (area / s) / (la * lb * lc / (4 * area)), 0.0)
        cosines = [
            (lb**2 + lc**2 - la**2) / (2 * lb * lc),
            (la**2 + lc**2 - lb**2) / (2 * la * lc),
            (la**2 + lb**2 - lc**2) / (2 * la * lb),
        ]
    min_angle = min(float(np.degrees(np.arccos(np.clip(np.nan_to_num(x, nan=1.0), -1, 1))).min()) for x in cosines)
    return dict(
        gamma_mean=float(gamma.mean()),
        gamma_p05=float(np.percentile(gamma, 5)),
        min_angle=min_angle,
        area=float(area.sum()),
        n_tri=len(t),
        n_pts=len(np.unique(t)),
    )


def split_of(r: dict) -> dict:
    """delvor's time split (seconds) of the median call: edges, faces, kernel, assembly, glue share."""
    s, wall = r["split"], r["split_wall"]
    edges = s["edge_geometry"] + s["edge_sizing"] + s["edge_sampling"]
    steps = sum(s[k] for k in STEP_KEYS)
    return dict(
        wall=wall,
        topology=s["topology"] + s["loops"],
        edges=edges,
        edge_sizing=s["edge_sizing"],
        faces=s["faces"],
        kernel=s["kernel"],
        face_glue=s["faces"] - s["kernel"],
        # after the faces: concatenation, info, SurfaceMesh and the wrapped faces, the call itself
        assembly=wall - steps,
        glue=wall - s["kernel"],
    )


def run_worker(args, mesher, case_name, out_path) -> dict:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", mesher, case_name, out_path,
           str(args.repeat), repr(args.scale), str(args.step)]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout, check=False)
    except subprocess.TimeoutExpired:
        return dict(error=f"timeout after {args.timeout:g} s")
    rpath = Path(out_path + ".json")
    if not rpath.exists():
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or [""]
        return dict(error=f"worker died (exit {proc.returncode}) {tail[0]}".strip())
    return json.loads(rpath.read_text())


def versions() -> str:
    import platform
    from importlib.metadata import PackageNotFoundError, version

    out = [f"Python {platform.python_version()}"]
    for pkg in ("delvor", "numba", "numpy", "build123d", "bd_warehouse", "cadquery-ocp-novtk", "gmsh"):
        try:
            out.append(f"{pkg} {version(pkg)}")
        except PackageNotFoundError:
            pass
    return ", ".join(out)


def _loadavg() -> str:
    try:
        return "/".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="timed calls per mesher and case (median reported)")
    ap.add_argument("--rounds", type=int, default=1,
                    help="rounds of workers per case, the meshers taking turns: each reported time is the median "
                         "of the rounds' medians and each Gmsh ratio the median of the rounds' ratios (a round's "
                         "workers run within seconds of each other, so a slower spell of the machine is shared)")
    ap.add_argument("--meshers", default=",".join(MESHERS), help=f"comma-separated subset of {','.join(MESHERS)}")
    ap.add_argument("--only", default=None, help="comma-separated case names to run")
    ap.add_argument("--scale", type=float, default=1.0, help="factor applied to every case's size")
    ap.add_argument("--step", type=Path, default=DEFAULT_STEP, help="STEP file of the third case")
    ap.add_argument("--timeout", type=float, default=3600.0, help="seconds allowed per worker process")
    ap.add_argument("--out", type=Path, default=HERE / "results_cad.md", help="markdown file written")
    ap.add_argument("--worker", nargs=6, help=argparse.SUPPRESS)
    args = ap.parse_args(argv)

    if args.worker:
        m, c, o, r, s, st = args.worker
        worker(m, c, o, int(r), float(s), st)
        return 0

    args.step = args.step.resolve()
    meshers = [m.strip() for m in args.meshers.split(",") if m.strip()]
    unknown = set(meshers) - set(MESHERS)
    if unknown:
        ap.error(f"unknown mesher(s): {', '.join(sorted(unknown))}")
    cases = case_list(args.step)
    if args.only:
        keep = set(args.only.split(","))
        cases = [c for c in cases if c["name"] in keep]

    load_start = _loadavg()
    args.source = source_state()
    tmp = Path(tempfile.mkdtemp(prefix="delvor-bench-cad-"))
    if any(m.startswith("delvor") for m in meshers):
        fill_numba_cache(args.timeout)  # a first call is then a cache load, not a compilation
    rows = []
    for case in cases:
        results: dict = {}
        samples: dict = {m: [] for m in meshers}  # each round's median time
        for rnd in range(args.rounds):
            for m in meshers:
                if "error" in results.get(m, {}):
                    continue
                label = f" (round {rnd + 1} of {args.rounds})" if args.rounds > 1 else ""
                print(f"{case['name']} / {m}{label} ...", file=sys.stderr, flush=True)
                opath = str(tmp / f"{case['name']}-{m}")
                r = run_worker(args, m, case["name"], opath)
                print(f"  {r.get('error') or fmt(r.get('time'), '.3f') + ' s'}", file=sys.stderr, flush=True)
                if "error" in r:
                    results[m] = r
                    continue
                samples[m].append(r["time"])
                if m not in results:  # the mesh, its quality and the time split from the first round
                    if Path(opath + ".npz").exists():
                        with np.load(opath + ".npz") as z:
                            r.update(quality(z["points"], z["triangles"]))
                    r["area_err"] = (r["area"] - r["cad_area"]) / r["cad_area"]
                    r["equilateral"] = r["cad_area"] / (EQUILATERAL * r["size"] ** 2)
                    r["probes"] = []
                    results[m] = r
                results[m]["probes"].append(r.get("probe_s"))
                if Path(opath + ".npz").exists():
                    os.remove(opath + ".npz")
        gmsh = samples.get("gmsh", [])
        for m in meshers:
            r = results[m]
            if "error" in r:
                continue
            r["time"] = float(np.median(samples[m]))
            r["probes"] = [x for x in r["probes"] if x is not None]
            if m != "gmsh" and gmsh and len(gmsh) == len(samples[m]):  # each round's Gmsh time over this one's
                r["gmsh_ratio"] = float(np.median([g / t for g, t in zip(gmsh, samples[m])]))
        rows.append((case, results))
    shutil.rmtree(tmp, ignore_errors=True)
    args.load = (load_start, _loadavg())
    text = report(args, argv, meshers, rows)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(f"written {args.out}", file=sys.stderr)
    return 0


def _ms(x):
    return fmt(None if x is None else 1e3 * x, ".0f")


def report(args, argv, meshers, rows) -> str:
    cmd = " ".join(shlex.quote(x) for x in ["bench_cad.py", *(sys.argv[1:] if argv is None else argv)])
    out = [
        "# delvor CAD benchmark",
        "",
        f"- date: {time.strftime('%Y-%m-%d %H:%M %Z')}",
        f"- machine: {machine()}",
        f"- software: {versions()}; delvor sources: {args.source}",
        f"- command: `python benchmarks/{cmd}`",
        f"- load average (1/5/15 min) at start {args.load[0]}, at end {args.load[1]} "
        f"({load_note(args.load)}); the 1-minute load "
        "when each worker started is in the last column",
        PROBE_NOTE,
        f"- time: one fresh process per mesher and case, the part built (or read) before timing; median of "
        f"{args.repeat} calls"
        + (f", {args.rounds} rounds with the meshers taking turns (the median of the rounds' medians; Gmsh / this: "
           "the median of the rounds' ratios; the quality and the time split from the first round)"
           if args.rounds > 1 else "")
        + ". delvor: wall time of `delvor.mesh(part, size)`, after a first call reported apart "
        "(loading the kernels from numba's cache, which the driver fills first with "
        "`delvor.precompile.compile_kernels`). Gmsh: `generate(2)` alone, Frontal-Delaunay, one thread, "
        "`Mesh.MeshSizeMin = Max = size`, only the surfaces of type `Plane` visible with `Mesh.MeshOnlyVisible`",
        "- `delvor` uses the defaults (curvature 15°, local feature size, grading 1.25 from short edges); "
        "`delvor-alone` passes `copies=False` (every face meshed on its own; by default a face that is a "
        "translated copy of another in its plane frame gets that face's mesh, moved); "
        "`delvor-uniform` passes `feature=0, curvature=None`; `delvor-threads` and `delvor-processes` are the "
        "defaults with `executor=` a `ThreadPoolExecutor` / `ProcessPoolExecutor` (spawn) of one worker per "
        "usable CPU, made before the first call and kept for the timed ones (the processes start in the first "
        "call)",
        "- gamma = 2 r_in / R (1 for an equilateral triangle), over all triangles of the part; "
        "equilateral estimate: planar CAD area / (sqrt(3)/4 size²); area: mesh area vs the planar faces' CAD area",
        "",
        "## cases",
        "",
        "| case | source | faces | planar | edges | size | equilateral estimate | build / read (s) |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for case, results in rows:
        r = next((x for x in results.values() if "n_faces" in x), {})
        out.append(
            f"| {case['name']} | {case['source']} | {fmt(r.get('n_faces'), 'd')} | "
            f"{fmt(None if 'planar' not in r else len(r['planar']), 'd')} | {fmt(r.get('n_edges'), 'd')} | "
            f"{case['size'] * args.scale:g} | {fmt(r.get('equilateral'), ',.0f')} | {fmt(r.get('build_s'), '.2f')} |"
        )
    out += [
        "",
        "## results",
        "",
        "| case | mesher | time (ms) | first call (s) | triangles | µs / triangle | Gmsh / this | gamma mean | "
        "gamma p5 | min angle | faces meshed | area | notes | load | probe (ms) |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|",
    ]
    for case, results in rows:
        for m in meshers:
            r = results[m]
            load1 = r.get("load_at_start", "").split("/")[0] or "–"
            if "error" in r:
                msg = r["error"].replace("|", "\\|").replace("\n", " ")[:200]
                out.append(f"| {case['name']} | {m} | " + " | ".join(["–"] * 10) + f" | {msg} | {load1} | – |")
                continue
            notes = []
            planar = set(r["planar"])
            if m == "gmsh":
                notes.append(f"import {1e3 * r['import_s']:.0f} ms")
                same = set(r["gmsh_planar"]) == planar
                notes.append("Plane surfaces = OCP planar faces" if same else
                             f"Plane surfaces differ from OCP's: {sorted(set(r['gmsh_planar']) ^ planar)[:10]}")
                if r["stray_surfaces"]:
                    notes.append(f"{len(r['stray_surfaces'])} non-planar surfaces meshed too")
            else:
                if set(r["meshed_faces"]) != planar:
                    notes.append(f"meshed faces differ from the planar ones: {sorted(set(r['meshed_faces']) ^ planar)[:10]}")
                if r["skipped"] and len(r["skipped"]) != r["n_faces"] - len(planar):
                    notes.append(f"{len(r['skipped'])} skipped")
            t = r["time"]
            ratio = fmt(r.get("gmsh_ratio"), ".2f")
            out.append(
                f"| {case['name']} | {m} | {1e3 * t:.0f} | {fmt(r.get('first_s'), '.2f')} | {r['n_tri']:,} | "
                f"{1e6 * t / max(r['n_tri'], 1):.1f} | {ratio} | {r['gamma_mean']:.4f} | {r['gamma_p05']:.4f} | "
                f"{r['min_angle']:.2f} | {len(r['meshed_faces'])} | {100 * r['area_err']:+.3f} % | {'; '.join(notes)} | {load1} | "
                f"{probe_cell(r)} |"
            )
    out += [
        "",
        "## delvor's time split",
        "",
        "Of the median call, in ms, from `SurfaceMesh.info[\"timings\"]`: topology = `topology` + `loops` (input "
        "conversion, shape maps, face wires); edges = `edge_geometry` + `edge_sizing` + `edge_sampling`; faces = "
        "`faces`, of which kernel = `kernel` (the calls of `mesh_face`: the face's size field and "
        "`delvor.triangulate`; a larger face meshed on a thread beside counts the time the calling thread "
        "waited for it); assembly = the wall time minus every step (concatenation, `info`, the "
        "`SurfaceMesh` and its wrapped faces). Python glue = wall − kernel, its share of the wall time is the "
        "last column (the issue's target is under 25 %).",
        "",
        "| case | mesher | wall | topology | edges | of which edge_sizing | faces | kernel | face glue | assembly | "
        "first call: faces / kernel | glue share |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for case, results in rows:
        for m in meshers:
            r = results[m]
            if m not in DELVOR or "error" in r:
                continue
            s = split_of(r)
            ft = r["first_timings"]
            if DELVOR[m].get("executor"):  # the face calls overlap: their sum is not a part of the wall time
                kernel = face_glue = first_kernel = share = "–"
            else:
                kernel, face_glue, first_kernel = _ms(s["kernel"]), _ms(s["face_glue"]), _ms(ft["kernel"])
                share = f"{100 * s['glue'] / s['wall']:.0f} %"
            out.append(
                f"| {case['name']} | {m} | {_ms(s['wall'])} | {_ms(s['topology'])} | {_ms(s['edges'])} | "
                f"{_ms(s['edge_sizing'])} | {_ms(s['faces'])} | {kernel} | {face_glue} | "
                f"{_ms(s['assembly'])} | {_ms(ft['faces'])} / {first_kernel} | {share} |"
            )
    out.append("")
    return "\n".join(out)


if __name__ == "__main__":
    sys.exit(main())
