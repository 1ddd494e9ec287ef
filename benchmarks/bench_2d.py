#!/usr/bin/env python
"""Benchmark of delvor's 2D mesher against Triangle and Gmsh on the same domains, in one run.

Every mesher gets the same boundary nodes and segments and must keep them (no node added on the
boundary). Each (case, mesher) pair runs in a fresh subprocess: wall time is the median of ``--repeat``
calls; peak memory is that process's ``ru_maxrss`` minus the peak of a baseline process that does the
same imports (and, for delvor, the same warm-up call) without meshing (read from ``VmHWM`` on Linux,
where ``ru_maxrss`` would include the parent's size; see :func:`maxrss_bytes`). Quality is measured afterwards, in
the parent, with one piece of code for all meshers.

    python benchmarks/bench_2d.py                 # shared cases + plate with holes at ~80k triangles
    python benchmarks/bench_2d.py --sizes all     # + ~300k and ~1M triangles
    python benchmarks/bench_2d.py --meshers triangle,gmsh-frontal --repeat 5

Not part of the test suite. See benchmarks/README.md.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import resource
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
DEFAULT_CASES = REPO / ".." / "shared" / "bench" / "cases"
MESHERS = ("delvor", "delvor-1t", "triangle", "gmsh-frontal", "gmsh-delaunay")
GMSH_ALGORITHM = {"gmsh-frontal": 6, "gmsh-delaunay": 5}
EQUILATERAL = math.sqrt(3) / 4  # area of the equilateral triangle of unit side

# ----------------------------------------------------------------------------------------------------------
# cases


def _polyline(corners, h):
    """Closed polygon through ``corners``, each side split evenly at spacing <= h (last node not repeated)."""
    out = []
    for i in range(len(corners)):
        a = np.asarray(corners[i], float)
        b = np.asarray(corners[(i + 1) % len(corners)], float)
        k = max(1, math.ceil(np.linalg.norm(b - a) / h))
        out.extend((a + (b - a) * s / k).tolist() for s in range(k))
    return out


def _circle(cx, cy, r, h, clockwise):
    k = max(8, math.ceil(2 * math.pi * r / h))
    t = 2 * math.pi * np.arange(k) / k
    if clockwise:
        t = -t
    return np.c_[cx + r * np.cos(t), cy + r * np.sin(t)].tolist()


PLATE_HOLES = [(0.3, 0.3, 0.12), (0.7, 0.3, 0.10), (0.3, 0.7, 0.10), (0.7, 0.7, 0.12), (0.5, 0.5, 0.06)]
PLATE_TARGETS = {"80k": 80_000, "300k": 300_000, "1M": 1_000_000}


def plate_case(label: str) -> dict:
    """Unit plate with five circular holes; h chosen so that area / (sqrt(3)/4 h^2) = the target count."""
    area = 1.0 - sum(math.pi * r * r for _, _, r in PLATE_HOLES)
    h = math.sqrt(area / (EQUILATERAL * PLATE_TARGETS[label]))
    loops = [_polyline([(0, 0), (1, 0), (1, 1), (0, 1)], h)]
    loops += [_circle(cx, cy, r, h, clockwise=True) for cx, cy, r in PLATE_HOLES]
    return dict(
        name=f"plate_holes_{label}",
        description=f"unit plate with {len(PLATE_HOLES)} circular holes, h={h:.5f} (about {label} equilateral triangles)",
        loops=loops,
        size=h,
    )


def load_cases(cases_dir: Path, sizes: str) -> list[dict]:
    cases = []
    if cases_dir.is_dir():
        for f in sorted(cases_dir.glob("*.json")):
            c = json.loads(f.read_text())
            c.setdefault("name", f.stem)
            cases.append(c)
    else:
        print(f"warning: no case directory {cases_dir}", file=sys.stderr)
    labels = ["80k"] if sizes == "small" else list(PLATE_TARGETS)
    cases += [plate_case(lab) for lab in labels]
    return cases


def polygon_area(loop) -> float:
    q = np.asarray(loop, float)
    return 0.5 * float(np.sum(q[:, 0] * np.roll(q[:, 1], -1) - np.roll(q[:, 0], -1) * q[:, 1]))


def domain_area(loops) -> float:
    return abs(polygon_area(loops[0])) - sum(abs(polygon_area(lp)) for lp in loops[1:])


def segments_of(loops) -> tuple[np.ndarray, np.ndarray]:
    """All boundary nodes (loops concatenated) and the segments joining consecutive nodes of each loop."""
    pts, seg, base = [], [], 0
    for lp in loops:
        k = len(lp)
        pts.append(np.asarray(lp, float))
        seg.append(base + np.c_[np.arange(k), (np.arange(k) + 1) % k])
        base += k
    return np.concatenate(pts), np.concatenate(seg)


def boundary_spacing(loops) -> np.ndarray:
    """At each boundary node, the mean length of its two segments (the implicit size of the seed paper)."""
    out = []
    for lp in loops:
        q = np.asarray(lp, float)
        d = np.linalg.norm(np.roll(q, -1, axis=0) - q, axis=1)  # segment i: node i -> i + 1
        out.append(0.5 * (d + np.roll(d, 1)))
    return np.concatenate(out)


def expected_triangles(case) -> float:
    h = case["size"]
    if h is None:
        h = float(np.mean(boundary_spacing(case["loops"])))
    return domain_area(case["loops"]) / (EQUILATERAL * h * h)


# ----------------------------------------------------------------------------------------------------------
# meshers (run inside the worker subprocess)


def _triangle_area_switch(area: float) -> str:
    # Triangle misreads exponents ("a4.3e-05"): fixed decimals, with at least 6 significant digits
    decimals = max(8, 6 - math.floor(math.log10(area)))
    return f"a{area:.{decimals}f}"


def _point_inside(loop) -> list[float]:
    """A point strictly inside a simple polygon: the centroid of the largest triangle of its triangulation."""
    import triangle

    pts, seg = segments_of([loop])
    r = triangle.triangulate(dict(vertices=pts, segments=seg), "pQ")
    t = r["triangles"]
    v = r["vertices"]
    a, b, c = v[t[:, 0]], v[t[:, 1]], v[t[:, 2]]
    area = np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    j = int(np.argmax(area))
    return ((a[j] + b[j] + c[j]) / 3).tolist()


def prepare_triangle(case):
    import triangle

    pts, seg = segments_of(case["loops"])
    data = dict(vertices=pts, segments=seg)
    holes = [_point_inside(lp) for lp in case["loops"][1:]]
    if holes:
        data["holes"] = np.asarray(holes)
    h = case["size"]
    opts = "pq30" + ("" if h is None else _triangle_area_switch(EQUILATERAL * h * h)) + "YYQ"

    def run():
        r = triangle.triangulate(data, opts)
        return r["vertices"], r["triangles"]

    return run, dict(switches=opts)


def prepare_gmsh(case, algorithm: int):
    import gmsh

    gmsh.initialize(["-noenv"], readConfigFiles=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("General.NumThreads", 1)
    loops = case["loops"]
    h = case["size"]
    spacing = boundary_spacing(loops)

    def build():
        gmsh.clear()
        gmsh.model.add("case")
        geo = gmsh.model.geo
        tag, curve_loops = 1, []
        for lp in loops:
            first = tag
            k = len(lp)
            for i, (x, y) in enumerate(lp):
                lc = h if h is not None else float(spacing[first - 1 + i])
                geo.addPoint(x, y, 0.0, lc, first + i)
            lines = []
            for i in range(k):
                lines.append(geo.addLine(first + i, first + (i + 1) % k, first + i))
            curve_loops.append(geo.addCurveLoop(lines))
            tag += k
        geo.addPlaneSurface(curve_loops, 1)
        # every input segment is one mesh edge: no node added on the boundary
        for c in range(1, tag):
            geo.mesh.setTransfiniteCurve(c, 2)
        geo.synchronize()
        opt = gmsh.option.setNumber
        opt("Mesh.Algorithm", algorithm)
        opt("Mesh.MeshSizeFromCurvature", 0)
        if h is not None:
            opt("Mesh.CharacteristicLengthMin", h)
            opt("Mesh.CharacteristicLengthMax", h)
            opt("Mesh.MeshSizeFromPoints", 0)
            opt("Mesh.MeshSizeExtendFromBoundary", 0)
        else:
            # size from the boundary: the spacing at each boundary node, extended inside
            opt("Mesh.MeshSizeFromPoints", 1)
            opt("Mesh.MeshSizeExtendFromBoundary", 1)

    phase = {}

    def run():
        build()
        t0 = time.perf_counter()
        gmsh.model.mesh.generate(2)
        phase.setdefault("generate_s", []).append(time.perf_counter() - t0)
        tags, xyz, _ = gmsh.model.mesh.getNodes()
        _, enodes = gmsh.model.mesh.getElementsByType(2)  # 3-node triangles
        tri = np.asarray(enodes, dtype=np.int64).reshape(-1, 3)
        index = np.empty(int(tags.max()) + 1, dtype=np.int64)
        index[tags.astype(np.int64)] = np.arange(len(tags))
        pts = np.asarray(xyz).reshape(-1, 3)[:, :2]
        return pts, index[tri]

    def finish(points, triangles):
        """Boundary nodes first, in input order (matched by their exact coordinates), like the others."""
        on_curves = len(gmsh.model.mesh.getNodes(1, -1, includeBoundary=False)[0])
        if on_curves:
            return points, triangles, f"Gmsh added {on_curves} nodes on the boundary lines"
        bnd, _ = segments_of(loops)
        key = points[:, 0] + 1j * points[:, 1]
        order = np.argsort(key)
        want = bnd[:, 0] + 1j * bnd[:, 1]
        pos = np.minimum(np.searchsorted(key[order], want), len(key) - 1)
        hit = order[pos]
        if not np.array_equal(key[hit], want):
            return points, triangles, "boundary nodes moved or missing"
        rest = np.setdiff1d(np.arange(len(points)), hit)
        perm = np.concatenate([hit, rest])
        inv = np.empty_like(perm)
        inv[perm] = np.arange(len(perm))
        tri = inv[triangles]
        # Gmsh orients by the surface normal; make the triangles counter-clockwise in the plane
        p = points[perm]
        a, b, c = p[tri[:, 0]], p[tri[:, 1]], p[tri[:, 2]]
        cw = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]) < 0
        tri[cw] = tri[cw][:, [0, 2, 1]]
        return p, tri, None

    return run, dict(finish=finish, phase=phase)


def prepare_delvor(case, threads=None):
    import delvor

    square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    t0 = time.perf_counter()
    warm_error = None
    try:
        delvor.triangulate([square], size=0.25)
    except Exception as e:  # the timed call reports it again
        warm_error = f"{type(e).__name__}: {e}"
    compile_s = time.perf_counter() - t0
    loops = [np.asarray(lp, dtype=np.float64) for lp in case["loops"]]
    h = case["size"]

    def run():
        m = delvor.triangulate(loops, size=h, threads=threads)
        return m.points, m.triangles

    return run, dict(compile_s=compile_s, warm_error=warm_error)


def prepare(mesher, case):
    if mesher == "delvor":
        return prepare_delvor(case)
    if mesher == "delvor-1t":
        return prepare_delvor(case, threads=1)
    if mesher == "triangle":
        return prepare_triangle(case)
    if mesher in GMSH_ALGORITHM:
        return prepare_gmsh(case, GMSH_ALGORITHM[mesher])
    raise ValueError(f"unknown mesher {mesher!r}")


def fill_numba_cache(timeout: float) -> None:
    """Every delvor kernel into numba's cache (``delvor.precompile.compile_kernels``, in a fresh process),
    so that no timed worker compiles."""
    subprocess.run([sys.executable, "-c", "from delvor.precompile import compile_kernels; compile_kernels(0)"],
                   check=True, timeout=timeout)


def maxrss_bytes() -> int:
    """Peak resident memory of this process.

    On Linux ``ru_maxrss`` is carried across ``exec`` from the forking parent (it is at least the
    parent's resident size at fork time), so a worker started by a large parent would report the
    parent's size. ``VmHWM`` in ``/proc/self/status`` is the same high-water mark restricted to the
    worker's own address space; ``ru_maxrss`` is the fallback elsewhere.
    """
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    scale = 1 if sys.platform == "darwin" else 1024  # bytes on macOS, KiB on Linux
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * scale


def machine_probe(repeat: int = 5) -> float:
    """Seconds to sort one fixed array of 2**20 doubles (median of ``repeat``), taken in every worker just
    before its timed calls: the same work each time, so a worker that ran in a slower spell of the machine
    (a shared virtual machine's speed changes over minutes) shows it in the table."""
    a = np.random.default_rng(12345).random(2**20)
    times = []
    for _ in range(repeat):
        b = a.copy()
        t0 = time.perf_counter()
        b.sort()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


#: the report line that explains the probe column (both benchmarks' tables have one)
PROBE_NOTE = ("- probe: the worker's time to sort a fixed array of 2^20 doubles just before its timed calls (the same "
              "work in every row: rows with a higher probe ran while the machine was slower)")


def probe_cell(r: dict) -> str:
    """The probe column of a result row, in ms (the lowest and highest over the rounds, if several)."""
    probes = r.get("probes") or ([r["probe_s"]] if r.get("probe_s") is not None else [])
    if not probes:
        return fmt(None, ".1f")
    lo, hi = 1e3 * min(probes), 1e3 * max(probes)
    return f"{lo:.1f}" if f"{lo:.1f}" == f"{hi:.1f}" else f"{lo:.1f} to {hi:.1f}"


def worker(mesher: str, case_path: str, out_path: str, repeat: int, baseline: bool) -> None:
    case = json.loads(Path(case_path).read_text())
    res: dict = dict(mesher=mesher, case=case["name"])
    try:
        run, info = prepare(mesher, case)
        finish = info.pop("finish", None)
        res.update({k: v for k, v in info.items()})
        if baseline:
            res["maxrss"] = maxrss_bytes()
        else:
            res["probe_s"] = machine_probe()
            times, out = [], None
            for _ in range(repeat):
                out = None  # free the previous mesh before the next call
                t0 = time.perf_counter()
                out = run()
                times.append(time.perf_counter() - t0)
            res["maxrss"] = maxrss_bytes()
            res["times"] = times
            phase = res.pop("phase", None)
            if phase:
                res["generate_s"] = float(np.median(phase["generate_s"]))
            points, triangles = (np.asarray(a) for a in out)
            if finish is not None:
                points, triangles, warning = finish(points, triangles)
                if warning:
                    res["warning"] = warning
            np.savez(out_path, points=np.asarray(points, np.float64), triangles=np.asarray(triangles, np.int64))
    except BaseException as e:  # noqa: BLE001 - reported in the table
        res["error"] = f"{type(e).__name__}: {e}".strip().rstrip(":")
    Path(out_path + ".json").write_text(json.dumps(res))


# ----------------------------------------------------------------------------------------------------------
# measuring (parent process)


def quality(points, triangles, node_size) -> dict:
    p = np.asarray(points, float)
    t = np.asarray(triangles, np.int64)
    a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
    la = np.linalg.norm(c - b, axis=1)  # opposite corner 0
    lb = np.linalg.norm(a - c, axis=1)
    lc = np.linalg.norm(b - a, axis=1)
    area = 0.5 * np.abs((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    s = 0.5 * (la + lb + lc)
    with np.errstate(divide="ignore", invalid="ignore"):
        gamma = np.where(area > 0, 2 * (area / s) / (la * lb * lc / (4 * area)), 0.0)
        cosines = [
            (lb**2 + lc**2 - la**2) / (2 * lb * lc),
            (la**2 + lc**2 - lb**2) / (2 * la * lc),
            (la**2 + lb**2 - lc**2) / (2 * la * lb),
        ]
    min_angle = min(float(np.degrees(np.arccos(np.clip(np.nan_to_num(x, nan=1.0), -1, 1))).min()) for x in cosines)
    e = np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]])
    e = np.unique(np.sort(e, axis=1), axis=0)
    length = np.linalg.norm(p[e[:, 0]] - p[e[:, 1]], axis=1)
    r = length / (0.5 * (node_size[e[:, 0]] + node_size[e[:, 1]]))
    return dict(
        gamma_mean=float(gamma.mean()),
        gamma_p05=float(np.percentile(gamma, 5)),
        min_angle=min_angle,
        in_band=float(np.mean((r >= 2**-0.5) & (r <= 2**0.5))),
        area=float(area.sum()),
    )


def reference_size(case, points) -> np.ndarray:
    """Target edge length at each node: the given size, or (size None) the boundary spacing interpolated
    inside by inverse squared distance weighting (the same reference for every mesher)."""
    n = len(points)
    if case["size"] is not None:
        return np.full(n, float(case["size"]))
    bnd, _ = segments_of(case["loops"])
    sp = boundary_spacing(case["loops"])
    out = np.empty(n)
    for i in range(0, n, 4096):
        q = points[i : i + 4096]
        d2 = ((q[:, None, :] - bnd[None, :, :]) ** 2).sum(axis=2)
        with np.errstate(divide="ignore"):
            w = 1.0 / d2
        exact = ~np.isfinite(w)
        w[exact.any(axis=1)] = np.where(exact[exact.any(axis=1)], 1.0, 0.0)
        out[i : i + 4096] = (w @ sp) / w.sum(axis=1)
    return out


def boundary_kept(case, points, triangles) -> str:
    """'yes' if the first K nodes are the input boundary nodes, unmoved, and the mesh boundary edges are
    exactly the input segments (so no node was added on the boundary)."""
    bnd, seg = segments_of(case["loops"])
    k = len(bnd)
    if len(points) < k or not np.array_equal(points[:k], bnd):
        return "no: boundary nodes moved"
    t = np.asarray(triangles, np.int64)
    e = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    uniq, count = np.unique(e, axis=0, return_counts=True)
    mesh_bnd = uniq[count == 1]
    want = np.unique(np.sort(seg, axis=1), axis=0)
    if len(mesh_bnd) != len(want) or not np.array_equal(mesh_bnd, want):
        return f"no: {len(mesh_bnd)} boundary edges for {len(want)} segments"
    return "yes"


def run_worker(args, mesher, case_path, out_path, baseline=False) -> dict:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", mesher, case_path, out_path, str(args.repeat)]
    if baseline:
        cmd.append("--baseline")
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
    except subprocess.TimeoutExpired:
        return dict(error=f"timeout after {args.timeout:g} s")
    rpath = Path(out_path + ".json")
    if not rpath.exists():
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or [""]
        return dict(error=f"worker died (exit {proc.returncode}) {tail[0]}".strip())
    return json.loads(rpath.read_text())


def machine() -> str:
    model = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    logical = os.cpu_count()
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = logical
    try:
        mem = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30
        mem_s = f", {mem:.0f} GiB RAM"
    except (ValueError, OSError):
        mem_s = ""
    return f"{model}, {logical} logical cores ({usable} usable){mem_s}, {platform.system()} {platform.release()}"


def versions() -> str:
    from importlib.metadata import PackageNotFoundError, version

    out = [f"Python {platform.python_version()}"]
    for pkg in ("delvor", "numba", "numpy", "triangle", "gmsh"):
        try:
            out.append(f"{pkg} {version(pkg)}")
        except PackageNotFoundError:
            out.append(f"{pkg} (not installed)")
    return ", ".join(out)


def source_state() -> str:
    """The repository commit and whether the package sources differ from it (delvor is measured as is)."""
    try:
        head = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, timeout=30).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--", "src"], capture_output=True,
                               text=True, timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown (no git)"
    if not head:
        return "unknown (not a git checkout)"
    return f"commit {head}" + (" with uncommitted changes under src/" if dirty else "")


def _loadavg() -> str:
    try:
        return "/".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "n/a"


def load_note(loads) -> str:
    """Whether the 1-minute loads (strings "a/b/c" of ``_loadavg``) went above the machine's core count."""
    try:
        peak = max(float(v.split("/")[0]) for v in loads)
    except ValueError:
        return "load unknown"
    if peak > (os.cpu_count() or 1):
        return "above the core count: other work shared the CPUs and the times are inflated"
    return "at most the core count"


def fmt(x, spec, missing="–"):
    return missing if x is None else format(x, spec)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", type=Path, default=DEFAULT_CASES, help="directory of case JSON files")
    ap.add_argument("--sizes", choices=("small", "all"), default="small",
                    help="plate with holes at ~80k triangles (small) or also ~300k and ~1M (all)")
    ap.add_argument("--repeat", type=int, default=3, help="timed calls per mesher and case (median reported)")
    ap.add_argument("--rounds", type=int, default=1,
                    help="rounds of workers per case, the meshers taking turns: each reported time is the median "
                         "of the rounds' medians and each ratio the median of the rounds' ratios (a round's "
                         "workers run within seconds of each other, so a slower spell of the machine is shared)")
    ap.add_argument("--meshers", default=",".join(MESHERS), help=f"comma-separated subset of {','.join(MESHERS)}")
    ap.add_argument("--only", default=None, help="comma-separated case names to run")
    ap.add_argument("--gmsh-max", type=int, default=400_000, help="skip Gmsh above this many triangles")
    ap.add_argument("--timeout", type=float, default=3600.0, help="seconds allowed per worker process")
    ap.add_argument("--out", type=Path, default=HERE / "results_2d.md", help="markdown file written")
    ap.add_argument("--worker", nargs=4, metavar=("MESHER", "CASE", "OUT", "REPEAT"), help=argparse.SUPPRESS)
    ap.add_argument("--baseline", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)

    if args.worker:
        m, c, o, r = args.worker
        worker(m, c, o, int(r), args.baseline)
        return 0

    meshers = [m.strip() for m in args.meshers.split(",") if m.strip()]
    unknown = set(meshers) - set(MESHERS)
    if unknown:
        ap.error(f"unknown mesher(s): {', '.join(sorted(unknown))}")
    cases = load_cases(args.cases.resolve(), args.sizes)
    if args.only:
        keep = set(args.only.split(","))
        cases = [c for c in cases if c["name"] in keep]

    load_start = _loadavg()
    args.source = source_state()
    tmp = Path(tempfile.mkdtemp(prefix="delvor-bench-"))
    if any(m.startswith("delvor") for m in meshers):
        # with the cache empty, the baseline's warm-up call and the first worker of each kind of domain
        # would compile, and their peak memory be the compilation's
        fill_numba_cache(args.timeout)
    # baselines: the same imports and preparation on a tiny case, no timed meshing
    tiny = dict(name="tiny", loops=[[[0, 0], [1, 0], [1, 1], [0, 1]]], size=0.5)
    (tmp / "tiny.json").write_text(json.dumps(tiny))
    base = {}
    for m in meshers:
        b = run_worker(args, m, str(tmp / "tiny.json"), str(tmp / f"base-{m}"), baseline=True)
        base[m] = b.get("maxrss")
        print(f"baseline {m}: {fmt(None if base[m] is None else base[m] / 2**20, '.1f')} MiB {b.get('error', '')}",
              file=sys.stderr)

    rows = []
    for case in cases:
        cpath = tmp / f"{case['name']}.json"
        cpath.write_text(json.dumps(case))
        est = expected_triangles(case)
        results: dict = {}
        samples: dict = {m: [] for m in meshers}  # each round's median time
        for rnd in range(args.rounds):
            for m in meshers:
                if m in GMSH_ALGORITHM and est > args.gmsh_max:
                    # Gmsh's count is close to the equilateral estimate (Triangle's area bound gives more)
                    results[m] = dict(skipped=f"skipped: ~{est:,.0f} triangles expected > --gmsh-max {args.gmsh_max:,}")
                    continue
                if "error" in results.get(m, {}):
                    continue
                label = f" (round {rnd + 1} of {args.rounds})" if args.rounds > 1 else ""
                print(f"{case['name']} / {m}{label} ...", file=sys.stderr, flush=True)
                opath = str(tmp / f"{case['name']}-{m}")
                r = run_worker(args, m, str(cpath), opath)
                if "error" in r or not Path(opath + ".npz").exists():
                    results[m] = r if "error" in r else dict(r, error="the worker wrote no mesh")
                    continue
                samples[m].append(float(np.median(r["times"])))
                if m not in results:  # the mesh and its quality from the first round (the same in every round)
                    with np.load(opath + ".npz") as z:
                        pts, tri = z["points"], z["triangles"]
                    r["n_tri"] = len(tri)
                    r["n_pts"] = len(pts)
                    r.update(quality(pts, tri, reference_size(case, pts)))
                    r["boundary"] = boundary_kept(case, pts, tri)
                    r["area_err"] = abs(r["area"] - domain_area(case["loops"])) / domain_area(case["loops"])
                    r["probes"] = []
                    results[m] = r
                first = results[m]
                first["maxrss"] = max(first.get("maxrss") or 0, r.get("maxrss") or 0)
                first["probes"].append(r.get("probe_s"))
                os.remove(opath + ".npz")
        for m in meshers:
            r = results[m]
            if samples[m] and "error" not in r:
                r["time"] = float(np.median(samples[m]))
                if base.get(m) is not None:
                    r["mem"] = max(0, r["maxrss"] - base[m])
                r["probes"] = [p for p in r["probes"] if p is not None]
        ref = samples.get("triangle", [])
        for m in meshers:
            r = results[m]
            ratio = per_tri = None
            if len(ref) == len(samples[m]) and ref:  # each round's time over Triangle's in the same round
                ratio = float(np.median([t / t_ref for t, t_ref in zip(samples[m], ref)]))
                per_tri = ratio * results["triangle"]["n_tri"] / max(r["n_tri"], 1)
            rows.append((case, m, r, (ratio, per_tri)))

    shutil.rmtree(tmp, ignore_errors=True)
    args.load = (load_start, _loadavg())
    text = report(args, argv, cases, rows, base)
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(f"written {args.out}", file=sys.stderr)
    return 0


def report(args, argv, cases, rows, base) -> str:
    cmd = " ".join(shlex.quote(x) for x in ["bench_2d.py", *(sys.argv[1:] if argv is None else argv)])
    out = [
        "# delvor 2D benchmark",
        "",
        f"- date: {time.strftime('%Y-%m-%d %H:%M %Z')}",
        f"- machine: {machine()}",
        f"- software: {versions()}; delvor sources: {args.source}",
        f"- command: `python benchmarks/{cmd}`",
        f"- load average (1/5/15 min) at start {args.load[0]}, at end {args.load[1]} "
        f"({load_note(args.load)})",
        f"- time: median of {args.repeat} calls in one fresh process per mesher and case"
        + (f", {args.rounds} rounds with the meshers taking turns (the median of the rounds' medians; vs Triangle: "
           "the median of the rounds' ratios)" if args.rounds > 1 else "") + "; Gmsh single-threaded",
        "- delvor: `threads=None`, every usable core: the smoothing sweeps of a mesh with 20,000 interior nodes "
        "or more by coloured node blocks, and a domain of 60,000 expected nodes or more refined in two halves at "
        "the same time (four pieces from 120,000, joined along chords); delvor-1t: `threads=1`, one thread, the domain in one piece",
        "- memory: peak RSS of that process minus the peak of a process with the same imports and warm-up "
        "but no meshing (" + ", ".join(f"{m} {fmt(None if b is None else b / 2**20, '.0f')} MiB" for m, b in base.items()) + ")",
        "- gamma = 2 r_in / R (1 for an equilateral triangle); band: fraction of edges whose length over the "
        "target size is in [1/sqrt2, sqrt2] (size null: boundary spacing interpolated by inverse squared distance)",
        PROBE_NOTE,
        "",
        "## cases",
        "",
        "| case | boundary nodes | holes | size | description |",
        "|---|---:|---:|---:|---|",
    ]
    for c in cases:
        out.append(
            f"| {c['name']} | {sum(len(lp) for lp in c['loops'])} | {len(c['loops']) - 1} | "
            f"{'null' if c['size'] is None else format(c['size'], '.5g')} | {c.get('description', '')} |"
        )
    out += [
        "",
        "## results",
        "",
        "| case | mesher | time (ms) | triangles | ns / triangle | vs Triangle | per triangle vs Triangle | "
        "gamma mean | gamma p5 | min angle | edges in band | peak mem (MiB) | boundary kept | notes | probe (ms) |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|---:|",
    ]
    for case, m, r, (ratio, per_tri) in rows:
        notes = []
        if "compile_s" in r:
            notes.append(f"JIT compile / cache load {r['compile_s']:.2f} s")
        if "switches" in r:
            notes.append(f"`{r['switches']}`")
        if "generate_s" in r:
            notes.append(f"generate() alone {1e3 * r['generate_s']:.1f} ms")
        if r.get("warning"):
            notes.append(r["warning"])
        if r.get("area_err") is not None and r["area_err"] > 1e-9:
            notes.append(f"area error {r['area_err']:.1e}")
        if "error" in r or "skipped" in r:
            msg = r.get("error") or r.get("skipped")
            msg = msg.replace("|", "\\|").replace("\n", " ")
            if len(msg) > 160:
                msg = msg[:157] + "..."
            out.append(f"| {case['name']} | {m} | " + " | ".join(["–"] * 11) + f" | {msg}{'; ' if notes else ''}{'; '.join(notes)} | – |")
            continue
        t = r["time"]
        out.append(
            f"| {case['name']} | {m} | {1e3 * t:.1f} | {r['n_tri']:,} | {1e9 * t / max(r['n_tri'], 1):.0f} | "
            f"{fmt(ratio, '.2f')} | {fmt(per_tri, '.2f')} | {r['gamma_mean']:.4f} | {r['gamma_p05']:.4f} | {r['min_angle']:.2f} | "
            f"{100 * r['in_band']:.1f} % | {fmt(None if r.get('mem') is None else r['mem'] / 2**20, '.1f')} | {r['boundary']} | "
            f"{'; '.join(notes)} | {probe_cell(r)} |"
        )
    out.append("")
    return "\n".join(out)


if __name__ == "__main__":
    sys.exit(main())
