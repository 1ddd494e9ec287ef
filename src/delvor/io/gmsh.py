"""Gmsh ``.msh`` files: MSH 4.1 ASCII (default) and MSH 2.2 ASCII, written directly.

What the files hold
-------------------
* One physical group per CAD face (dimension 2, named ``face_<id>``, physical tag ``id + 1``) holding the
  triangles of that face, and one per CAD edge (dimension 1, ``edge_<id>``, tag ``id + 1``) holding the
  2-node line elements on that edge. A :class:`delvor.Mesh2D` gives ``face_0`` and one ``loop_<id>`` per
  input loop.
* MSH 4.1 has a ``$Entities`` section, so Gmsh's reader rebuilds the model: a surface entity per CAD face
  (tag ``face id + 1``, as Gmsh numbers the faces of an imported BREP), a curve per CAD edge (tag
  ``edge id + 1``) bounded by point entities at the mesh nodes where CAD edges meet, and each surface bounded
  by the curves along it. Each node is classified on the lowest-dimensional entity it lies on (vertex, edge
  interior, face interior), as Gmsh does itself.
* Node tags are delvor's node indices + 1 and element tags follow the triangle order, then the segment
  order. Entity blocks follow runs of the node (element) order, so the file lists nodes in tag order and any
  reader that ignores tags still gets delvor's numbering.

Everything is formatted from plain Python numbers (:func:`write_rows`), never from the ``repr`` of a
numpy scalar (which writes ``np.int64(7)`` with numpy 2, meshio issue 1499).
"""

from __future__ import annotations

import io as _io
from pathlib import Path

import numpy as np

from ..errors import ExportError
from ._common import Tagged, atomic_output, runs, tagged, write_rows

__all__ = ["classify_nodes", "read_msh", "write_msh"]

_TRIANGLE, _LINE = 2, 1  # Gmsh element types: 3-node triangle, 2-node line


def write_msh(mesh, path, *, version: str | float = "4.1", binary: bool = False) -> None:
    """Write ``mesh`` (SurfaceMesh or Mesh2D) as a Gmsh file, atomically.

    ``version`` is ``"4.1"`` (default) or ``"2.2"``; only ASCII is written (``binary=True`` is refused).
    """
    t = tagged(mesh)
    v = str(version).strip()
    if v in ("4", "4.1"):
        writer = _write_41
    elif v in ("2", "2.2"):
        writer = _write_22
    else:
        raise ExportError(f"unsupported .msh version {version!r}: use '4.1' or '2.2'")
    if binary:
        raise ExportError("binary .msh is not supported: use the default ASCII (binary=False)")
    with atomic_output(path) as tmp, open(tmp, "w", encoding="ascii", newline="\n") as f:
        writer(t, f)


# --------------------------------------------------------------------------------------------------------
# classification of nodes on entities


def classify_nodes(t: Tagged) -> dict:
    """Put each node on one entity: a vertex (0), an edge interior (1), a face interior (2).

    Returns a dict with ``dim`` (N,), ``tag`` (N,) (Gmsh entity tags), ``vertices`` (node index of each
    point entity, tag = position + 1), ``curve_ends`` {curve tag: [signed point tags]} and ``face_curves``
    {surface tag: [curve tags]}.

    A vertex node is one where segments of two or more CAD edges meet, where an edge's chain ends, or where
    it branches. A closed edge that meets no other edge (a lone circle) has no vertex, as in Gmsh.
    """
    n = len(t.points)
    dim = np.full(n, -1, dtype=np.int64)
    tag = np.zeros(n, dtype=np.int64)

    seg = t.segments
    sid = t.segment_ids
    vertex_nodes = np.zeros(0, dtype=np.int64)
    curve_ends: dict[int, list[int]] = {}
    if len(seg):
        # (node, edge) incidences with multiplicity = the node's degree inside that edge's chain
        inc_node = seg.reshape(-1)
        inc_edge = np.repeat(sid, 2)
        pair = np.unique(np.stack([inc_node, inc_edge], axis=1), axis=0, return_counts=True)
        pairs, degree = pair
        n_edges_at = np.bincount(pairs[:, 0], minlength=n)
        odd_or_branch = np.zeros(n, dtype=bool)
        odd_or_branch[pairs[degree != 2, 0]] = True
        is_vertex = (n_edges_at >= 2) | odd_or_branch
        vertex_nodes = np.flatnonzero(is_vertex)
        point_tag = np.zeros(n, dtype=np.int64)
        point_tag[vertex_nodes] = np.arange(1, len(vertex_nodes) + 1)
        dim[vertex_nodes] = 0
        tag[vertex_nodes] = point_tag[vertex_nodes]
        on_edge = (~is_vertex[pairs[:, 0]]) & (dim[pairs[:, 0]] < 0)
        # a node interior to an edge belongs to exactly one edge (else it would be a vertex)
        dim[pairs[on_edge, 0]] = 1
        tag[pairs[on_edge, 0]] = pairs[on_edge, 1] + 1
        # curve bounding points: chain ends (start +, end -); a closed chain through a vertex: [+v, -v]
        starts = {}
        for (node, edge), d in zip(pairs.tolist(), degree.tolist()):
            if not is_vertex[node]:
                continue
            if d == 1:
                starts.setdefault(edge, []).append(node)
            elif d == 2:
                curve_ends.setdefault(edge + 1, []).extend([int(point_tag[node]), -int(point_tag[node])])
        first = {}
        for s, e in zip(seg[:, 0].tolist(), sid.tolist()):
            first.setdefault(e, set()).add(s)
        for edge, ends in starts.items():
            ends = sorted(ends, key=lambda v: v not in first.get(edge, ()))
            lst = curve_ends.setdefault(edge + 1, [])
            for k, v in enumerate(ends):
                lst.append(int(point_tag[v]) if k == 0 else -int(point_tag[v]))

    # face interiors: the lowest face id among the node's triangles
    free = dim < 0
    if len(t.triangles):
        owner = np.full(n, np.iinfo(np.int64).max, dtype=np.int64)
        for k in range(3):
            np.minimum.at(owner, t.triangles[:, k], t.face_ids)
        face_nodes = free & (owner != np.iinfo(np.int64).max)
        dim[face_nodes] = 2
        tag[face_nodes] = owner[face_nodes] + 1
    # nodes used by nothing: one point entity each, so that every node still belongs to an entity
    orphans = np.flatnonzero(dim < 0)
    if len(orphans):
        tag[orphans] = np.arange(len(vertex_nodes) + 1, len(vertex_nodes) + 1 + len(orphans))
        dim[orphans] = 0
        vertex_nodes = np.concatenate([vertex_nodes, orphans])

    # surface boundaries: the curves whose segments are sides of the face's triangles
    face_curves: dict[int, list[int]] = {}
    if len(seg) and len(t.triangles):
        tri = t.triangles
        sides = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
        side_face = np.tile(t.face_ids, 3)
        side_key = np.sort(sides, axis=1) @ np.array([n, 1], dtype=np.int64)
        seg_key = np.sort(seg, axis=1) @ np.array([n, 1], dtype=np.int64)
        order = np.argsort(side_key, kind="stable")
        sk = side_key[order]
        lo = np.searchsorted(sk, seg_key, side="left")
        hi = np.searchsorted(sk, seg_key, side="right")
        counts = hi - lo
        seg_rep = np.repeat(np.arange(len(seg)), counts)
        offs = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        faces = side_face[order[np.repeat(lo, counts) + offs]]
        fc = np.unique(np.stack([faces, sid[seg_rep]], axis=1), axis=0)
        for f, e in fc.tolist():
            face_curves.setdefault(f + 1, []).append(e + 1)
    return {
        "dim": dim,
        "tag": tag,
        "vertices": vertex_nodes,
        "curve_ends": curve_ends,
        "face_curves": face_curves,
    }


def _bbox(points: np.ndarray, node_lists: np.ndarray, groups: np.ndarray, keys: list[int]) -> dict:
    """Bounding box of the nodes of each group (rows of ``node_lists`` labelled by ``groups``)."""
    out = {}
    if not len(keys):
        return out
    lo = np.full((max(keys) + 1, 3), np.inf)
    hi = np.full((max(keys) + 1, 3), -np.inf)
    for k in range(node_lists.shape[1]):
        np.minimum.at(lo, groups, points[node_lists[:, k]])
        np.maximum.at(hi, groups, points[node_lists[:, k]])
    for key in keys:
        out[key] = (lo[key], hi[key])
    return out


def _fmt_floats(a) -> str:
    return " ".join(repr(float(x)) for x in a)


def _write_41(t: Tagged, f) -> None:
    c = classify_nodes(t)
    faces = t.face_list
    edges = t.segment_list
    n, m, k = len(t.points), len(t.triangles), len(t.segments)

    f.write("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n")
    names = [(1, e + 1, t.segment_name(e)) for e in edges] + [(2, i + 1, t.face_name(i)) for i in faces]
    f.write(f"$PhysicalNames\n{len(names)}\n")
    for d, p, name in names:
        f.write(f'{d} {p} "{name}"\n')
    f.write("$EndPhysicalNames\n")

    # $Entities
    curve_box = _bbox(t.points, t.segments, t.segment_ids, edges)
    face_box = _bbox(t.points, t.triangles, t.face_ids, faces)
    vertices = c["vertices"]
    f.write("$Entities\n")
    f.write(f"{len(vertices)} {len(edges)} {len(faces)} 0\n")
    for j, node in enumerate(vertices.tolist()):
        f.write(f"{j + 1} {_fmt_floats(t.points[node])} 0\n")
    for e in edges:
        lo, hi = curve_box[e]
        ends = c["curve_ends"].get(e + 1, [])
        f.write(f"{e + 1} {_fmt_floats(lo)} {_fmt_floats(hi)} 1 {e + 1} {len(ends)}")
        f.write("".join(f" {v}" for v in ends) + "\n")
    for i in faces:
        lo, hi = face_box[i]
        bc = c["face_curves"].get(i + 1, [])
        f.write(f"{i + 1} {_fmt_floats(lo)} {_fmt_floats(hi)} 1 {i + 1} {len(bc)}")
        f.write("".join(f" {v}" for v in bc) + "\n")
    f.write("$EndEntities\n")

    # $Nodes: one block per run of equal entity along the node order, so tags stay in file order
    key = np.stack([c["dim"], c["tag"]], axis=1)
    blocks = runs(key)
    f.write("$Nodes\n")
    f.write(f"{len(blocks)} {n} {1 if n else 0} {n}\n")
    tags = np.arange(1, n + 1, dtype=np.int64)
    for a, b in blocks:
        f.write(f"{int(key[a, 0])} {int(key[a, 1])} 0 {b - a}\n")
        write_rows(f, tags[a:b], "%d\n")
        write_rows(f, t.points[a:b], "%.17g %.17g %.17g\n")
    f.write("$EndNodes\n")

    # $Elements: triangle runs per face, then segment runs per edge
    tri_blocks = [(2, int(t.face_ids[a]) + 1, _TRIANGLE, a, b) for a, b in runs(t.face_ids)]
    seg_blocks = [(1, int(t.segment_ids[a]) + 1, _LINE, a, b) for a, b in runs(t.segment_ids)]
    total = m + k
    f.write("$Elements\n")
    f.write(f"{len(tri_blocks) + len(seg_blocks)} {total} {1 if total else 0} {total}\n")
    for d, etag, etype, a, b in tri_blocks:
        f.write(f"{d} {etag} {etype} {b - a}\n")
        rows = np.column_stack([np.arange(a + 1, b + 1), t.triangles[a:b] + 1])
        write_rows(f, rows, "%d %d %d %d\n")
    for d, etag, etype, a, b in seg_blocks:
        f.write(f"{d} {etag} {etype} {b - a}\n")
        rows = np.column_stack([np.arange(m + a + 1, m + b + 1), t.segments[a:b] + 1])
        write_rows(f, rows, "%d %d %d\n")
    f.write("$EndElements\n")


def _write_22(t: Tagged, f) -> None:
    faces = t.face_list
    edges = t.segment_list
    n, m, k = len(t.points), len(t.triangles), len(t.segments)
    f.write("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n")
    names = [(1, e + 1, t.segment_name(e)) for e in edges] + [(2, i + 1, t.face_name(i)) for i in faces]
    f.write(f"$PhysicalNames\n{len(names)}\n")
    for d, p, name in names:
        f.write(f'{d} {p} "{name}"\n')
    f.write("$EndPhysicalNames\n")
    f.write(f"$Nodes\n{n}\n")
    write_rows(f, np.column_stack([np.arange(1, n + 1), t.points]), "%d %.17g %.17g %.17g\n")
    f.write("$EndNodes\n")
    f.write(f"$Elements\n{m + k}\n")
    # elm-number elm-type number-of-tags physical elementary node-list
    if m:
        tag = t.face_ids + 1
        rows = np.column_stack(
            [np.arange(1, m + 1), np.full(m, _TRIANGLE), np.full(m, 2), tag, tag, t.triangles + 1]
        )
        write_rows(f, rows, "%d %d %d %d %d %d %d %d\n")
    if k:
        tag = t.segment_ids + 1
        rows = np.column_stack(
            [np.arange(m + 1, m + k + 1), np.full(k, _LINE), np.full(k, 2), tag, tag, t.segments + 1]
        )
        write_rows(f, rows, "%d %d %d %d %d %d %d\n")
    f.write("$EndElements\n")


# --------------------------------------------------------------------------------------------------------
# reading (ASCII MSH 4.1 and 2.2; anything else goes through meshio)


class _NotHandled(Exception):
    pass


def read_msh(path) -> dict:
    """Parse an ASCII MSH 4.1 or 2.2 file into arrays (nodes in tag order).

    Returns ``points`` (N, 3), ``triangles`` / ``segments`` (0-based), their physical tags
    ``triangle_physical`` / ``segment_physical`` (entity physical tag, or the elementary tag where there is
    none), and ``names`` {(dim, physical tag): name}. Raises ``_NotHandled`` for a binary file or for element
    types other than points, lines and triangles, which the caller reads with meshio instead.
    """
    text = Path(path).read_bytes()
    try:
        lines = text.decode("ascii").splitlines()
    except UnicodeDecodeError:
        raise _NotHandled("binary") from None
    sections: dict[str, list[str]] = {}
    i = 0
    while i < len(lines):
        s = lines[i].strip()
        if s.startswith("$") and not s.startswith("$End"):
            name = s[1:]
            j = i + 1
            while j < len(lines) and lines[j].strip() != f"$End{name}":
                j += 1
            sections[name] = lines[i + 1 : j]
            i = j + 1
        else:
            i += 1
    if "MeshFormat" not in sections:
        raise ExportError(f"{path}: not a Gmsh file (no $MeshFormat)")
    head = sections["MeshFormat"][0].split()
    version, filetype = head[0], int(head[1])
    if filetype != 0:
        raise _NotHandled("binary")
    names: dict[tuple[int, int], str] = {}
    for line in sections.get("PhysicalNames", [])[1:]:
        parts = line.split(maxsplit=2)
        if len(parts) == 3:
            names[(int(parts[0]), int(parts[1]))] = parts[2].strip().strip('"')
    if version.startswith("4"):
        out = _read_41(sections)
    elif version.startswith("2"):
        out = _read_22(sections)
    else:
        raise _NotHandled(version)
    out["names"] = names
    out["version"] = version
    return out


def _tokens(lines: list[str]) -> np.ndarray:
    return np.array(" ".join(lines).split(), dtype=np.float64) if lines else np.zeros(0)


def _read_41(sections) -> dict:
    ent_phys: dict[tuple[int, int], int] = {}
    ent = sections.get("Entities")
    if ent:
        counts = [int(x) for x in ent[0].split()]
        row = 1
        for d, cnt in enumerate(counts):
            for _ in range(cnt):
                p = ent[row].split()
                row += 1
                etag = int(p[0])
                at = 4 if d == 0 else 7
                nphys = int(p[at])
                if nphys:
                    ent_phys[(d, etag)] = abs(int(p[at + 1]))
    node_lines = sections["Nodes"]
    nb, nn = (int(x) for x in node_lines[0].split()[:2])
    tags = np.empty(nn, dtype=np.int64)
    xyz = np.empty((nn, 3))
    row, at = 1, 0
    for _ in range(nb):
        h = node_lines[row].split()
        row += 1
        cnt, parametric = int(h[3]), int(h[2])
        if parametric:
            raise _NotHandled("parametric nodes")
        tags[at : at + cnt] = [int(x) for x in node_lines[row : row + cnt]]
        row += cnt
        if cnt:
            xyz[at : at + cnt] = _tokens(node_lines[row : row + cnt]).reshape(cnt, 3)
        row += cnt
        at += cnt
    order = np.argsort(tags, kind="stable")
    points = xyz[order]
    index = np.full(int(tags.max()) + 1 if nn else 1, -1, dtype=np.int64)
    index[tags[order]] = np.arange(nn)

    el = sections["Elements"]
    nb = int(el[0].split()[0])
    tri, tri_tag, seg, seg_tag, tri_no, seg_no = [], [], [], [], [], []
    row = 1
    for _ in range(nb):
        d, etag, etype, cnt = (int(x) for x in el[row].split())
        row += 1
        if etype not in (1, 2, 15):
            raise _NotHandled(f"element type {etype}")
        if etype == 15 or cnt == 0:
            row += cnt
            continue
        a = _tokens(el[row : row + cnt]).astype(np.int64).reshape(cnt, -1)
        row += cnt
        phys = ent_phys.get((d, etag), etag)
        if etype == 2:
            tri.append(index[a[:, 1:4]])
            tri_tag.append(np.full(cnt, phys))
            tri_no.append(a[:, 0])
        else:
            seg.append(index[a[:, 1:3]])
            seg_tag.append(np.full(cnt, phys))
            seg_no.append(a[:, 0])
    return _assemble(points, tri, tri_tag, tri_no, seg, seg_tag, seg_no)


def _read_22(sections) -> dict:
    node_lines = sections["Nodes"]
    nn = int(node_lines[0])
    a = _tokens(node_lines[1 : nn + 1]).reshape(nn, 4)
    tags = a[:, 0].astype(np.int64)
    order = np.argsort(tags, kind="stable")
    points = a[order, 1:4]
    index = np.full(int(tags.max()) + 1 if nn else 1, -1, dtype=np.int64)
    index[tags[order]] = np.arange(nn)
    el = sections["Elements"]
    ne = int(el[0])
    tri, tri_tag, seg, seg_tag, tri_no, seg_no = [], [], [], [], [], []
    for line in el[1 : ne + 1]:
        p = [int(x) for x in line.split()]
        etype, ntags = p[1], p[2]
        tg = p[3 : 3 + ntags]
        nodes = p[3 + ntags :]
        phys = tg[0] if tg else 0
        if etype == 2:
            tri.append(index[np.array([nodes[:3]])])
            tri_tag.append(np.array([phys]))
            tri_no.append(np.array([p[0]]))
        elif etype == 1:
            seg.append(index[np.array([nodes[:2]])])
            seg_tag.append(np.array([phys]))
            seg_no.append(np.array([p[0]]))
        elif etype != 15:
            raise _NotHandled(f"element type {etype}")
    return _assemble(points, tri, tri_tag, tri_no, seg, seg_tag, seg_no)


def _assemble(points, tri, tri_tag, tri_no, seg, seg_tag, seg_no) -> dict:
    def cat(parts, shape):
        return np.concatenate(parts) if parts else np.zeros(shape, dtype=np.int64)

    triangles, t_tag, t_no = cat(tri, (0, 3)), cat(tri_tag, (0,)), cat(tri_no, (0,))
    segments, s_tag, s_no = cat(seg, (0, 2)), cat(seg_tag, (0,)), cat(seg_no, (0,))
    to = np.argsort(t_no, kind="stable")
    so = np.argsort(s_no, kind="stable")
    if (triangles < 0).any() or (segments < 0).any():
        raise ExportError("an element refers to a node that is not in $Nodes")
    return {
        "points": points,
        "triangles": triangles[to],
        "triangle_physical": t_tag[to],
        "segments": segments[so],
        "segment_physical": s_tag[so],
    }


def _text(t: Tagged, version: str = "4.1") -> str:
    """The file contents as a string (for tests and debugging)."""
    buf = _io.StringIO()
    (_write_41 if version.startswith("4") else _write_22)(t, buf)
    return buf.getvalue()
