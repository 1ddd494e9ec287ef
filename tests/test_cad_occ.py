"""delvor.mesh on raw OCP shapes and real STEP files (runs in both CAD environments: OCP 7.9 and 8)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

OCP = pytest.importorskip("OCP")

from OCP.BRep import BRep_Builder  # noqa: E402
from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut  # noqa: E402
from OCP.BRepBuilderAPI import (  # noqa: E402
    BRepBuilderAPI_MakeEdge,
    BRepBuilderAPI_MakeFace,
    BRepBuilderAPI_MakePolygon,
    BRepBuilderAPI_MakeWire,
)
from OCP.BRepGProp import BRepGProp  # noqa: E402
from OCP.BRepPrimAPI import (  # noqa: E402
    BRepPrimAPI_MakeBox,
    BRepPrimAPI_MakeCylinder,
    BRepPrimAPI_MakePrism,
    BRepPrimAPI_MakeSphere,
)
from OCP.BRepTools import BRepTools  # noqa: E402
from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt, gp_Vec  # noqa: E402
from OCP.GProp import GProp_GProps  # noqa: E402
from OCP.TopoDS import TopoDS_Compound  # noqa: E402

import delvor  # noqa: E402
from delvor.cad import (  # noqa: E402
    NonManifold,
    occ,
)
from delvor.mesh2d import triangle_quality  # noqa: E402

CAD = Path("/work/shared/cad")
STEP_DIR = Path(__file__).parent / "fixtures" / "cad"


def step_file(name: str) -> Path:
    for d in (STEP_DIR, CAD):
        if (d / name).is_file():
            return d / name
    pytest.skip(f"{name} not available")


# ---------------------------------------------------------------------------------------------------------
# models and measures
# ---------------------------------------------------------------------------------------------------------


def box(x, y, z, dx, dy, dz):
    return BRepPrimAPI_MakeBox(gp_Pnt(x, y, z), dx, dy, dz).Shape()


def cut(a, *tools):
    for b in tools:
        op = BRepAlgoAPI_Cut(a, b)
        op.Build()
        a = op.Shape()
    return a


def prism(points, z0, height):
    poly = BRepBuilderAPI_MakePolygon()
    for x, y in points:
        poly.Add(gp_Pnt(x, y, z0))
    poly.Close()
    face = BRepBuilderAPI_MakeFace(poly.Wire(), True).Face()
    return BRepPrimAPI_MakePrism(face, gp_Vec(0, 0, height)).Shape()


def hexagon(cx, cy, r):
    return [(cx + r * math.cos(k * math.pi / 3), cy + r * math.sin(k * math.pi / 3)) for k in range(6)]


def pocketed_block():
    """A 40 x 30 x 10 block with a blind rectangular pocket, a hexagonal through hole and a notch."""
    return cut(
        box(0, 0, 0, 40, 30, 10),
        box(5, 5, 6, 12, 8, 5),
        prism(hexagon(28, 15, 5), -1, 12),
        box(-1, 22, -1, 10, 9, 5),
    )


def volume(shape) -> float:
    g = GProp_GProps()
    BRepGProp.VolumeProperties_s(shape, g)
    return g.Mass()


def face_area(face) -> float:
    g = GProp_GProps()
    BRepGProp.SurfaceProperties_s(face, g)
    return g.Mass()


def straight_edged(face) -> bool:
    maps = occ.ShapeMaps(face)
    return all(occ.Curve(e).kind == "line" for e in maps.edges)


def check_conforming(sm, *, watertight=False):
    sm.check(watertight=watertight)
    # nodes are never merged by tolerance: distinct ids are distinct positions
    scale = float(np.ptp(sm.points, axis=0).max())
    q = np.round(sm.points / (1e-9 * scale)).astype(np.int64)
    assert len(np.unique(q, axis=0)) == sm.n_points
    # every node is used by a triangle or lies on a sampled edge
    used = np.zeros(sm.n_points, dtype=bool)
    used[sm.triangles.ravel()] = True
    used[sm.edges.ravel()] = True
    assert used.all()
    try:
        import trimesh
    except ImportError:
        return
    tm = trimesh.Trimesh(sm.points, sm.triangles, process=False)
    assert tm.is_winding_consistent
    if watertight:
        assert tm.is_watertight
        assert tm.volume > 0


def segment_turning(sm, e):
    """Angle (radians) between consecutive segments along CAD edge e."""
    p = sm.points[sm.edge_nodes(e)]
    d = np.diff(p, axis=0)
    d /= np.linalg.norm(d, axis=1)[:, None]
    return np.arccos(np.clip(np.einsum("ij,ij->i", d[1:], d[:-1]), -1, 1))


# ---------------------------------------------------------------------------------------------------------
# closed all-planar solids
# ---------------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def block_mesh():
    shape = pocketed_block()
    return shape, delvor.mesh(shape, 2.5)


def test_all_planar_solid_is_watertight_with_the_cad_volume(block_mesh):
    shape, sm = block_mesh
    check_conforming(sm, watertight=True)
    assert sm.skipped_faces == ()
    assert sm.volume() == pytest.approx(volume(shape), rel=1e-9)


def test_straight_edged_faces_have_exactly_their_cad_area(block_mesh):
    shape, sm = block_mesh
    areas = sm.face_areas()
    maps = occ.ShapeMaps(shape)
    assert sorted(areas) == list(range(len(maps.faces)))
    for i, f in enumerate(maps.faces):
        assert areas[i] == pytest.approx(face_area(f), rel=1e-9, abs=1e-9)


def test_face_ids_are_topexp_indices_and_triangles_face_outwards(block_mesh):
    shape, sm = block_mesh
    maps = occ.ShapeMaps(shape)
    p = sm.points
    t = sm.triangles
    n = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    n /= np.linalg.norm(n, axis=1)[:, None]
    for i, f in enumerate(maps.faces):
        fr = occ.face_frame(f)
        mine = sm.face_ids == i
        # on the plane of face i of TopExp.MapShapes, with the outward normal
        assert np.abs((p[t[mine].ravel()] - fr.origin) @ fr.normal).max() < 1e-9
        assert np.allclose(n[mine], fr.normal, atol=1e-9)
    # outward normals and a positive volume agree for a closed solid
    assert sm.volume() > 0


def test_quality_on_an_all_planar_block(block_mesh):
    _, sm = block_mesh
    q = sm.quality()
    assert q.gamma_mean >= 0.9
    assert q.min_angle > 20


def test_each_face_mesh_maps_to_the_global_nodes(block_mesh):
    _, sm = block_mesh
    for i, m in sm.face_meshes.items():
        origin, x, y, normal = sm.face_frames[i]
        ids = sm.face_nodes[i]
        assert len(ids) == m.n_points
        back = origin + m.points[:, :1] * x + m.points[:, 1:] * y
        assert np.allclose(back, sm.points[ids], atol=1e-9)
        assert np.allclose(np.cross(x, y), normal)
        assert sm.face(i) is m
    with pytest.raises(delvor.MeshError):
        sm.face(10_000)


# ---------------------------------------------------------------------------------------------------------
# edges: sampled once, graded, refined by curvature
# ---------------------------------------------------------------------------------------------------------


def test_segments_grow_by_at_most_the_grading_along_each_edge():
    shape = cut(box(0, 0, 0, 80, 40, 6), box(30, 10, -1, 0.6, 20, 8))  # a narrow slot: strong grading
    for grading in (1.2, 1.5):
        sm = delvor.mesh(shape, 4.0, grading=grading)
        check_conforming(sm, watertight=True)
        for e in np.unique(sm.edge_ids):
            p = sm.points[sm.edge_nodes(e)]
            seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
            if len(seg) > 1:
                r = seg[1:] / seg[:-1]
                assert np.all(r <= grading * 1.02) and np.all(r >= 1 / (grading * 1.02))


def test_a_long_edge_near_a_fine_hole_is_graded_across_the_face():
    """The boundary sizes of a face are graded across it (h(p) <= h(q) + alpha |p - q| for boundary points
    p, q): the long edge passing 3 below a small hole takes the hole's fine size, graded, not the size its
    own vertices 100 apart give it."""
    cyl = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(50, 4, -1), gp_Dir(0, 0, 1)), 1.0, 8).Shape()
    shape = cut(box(0, 0, 0, 100, 40, 5), cyl)
    alpha = math.log(1.25)
    sm = delvor.mesh(shape, 4.0, feature=0)  # no feature-size rule: only the grading across the face
    check_conforming(sm)  # open at the hole: its cylindrical face is not meshed
    maps = occ.ShapeMaps(shape)
    top = [i for i, f in enumerate(maps.faces) if abs(face_area(f) - (4000 - math.pi)) < 1e-6]
    assert len(top) == 2  # the top and bottom faces
    for f in top:
        edges = {e: sm.points[sm.edge_nodes(e)] for e in maps.face_edges(f)}
        hole = np.vstack([p for p in edges.values() if np.allclose(np.hypot(p[:, 0] - 50, p[:, 1] - 4), 1.0)])
        h_hole = float(np.median(np.linalg.norm(np.diff(hole, axis=0), axis=1)))
        (near,) = [p for p in edges.values() if np.allclose(p[:, 1], 0.0) and np.ptp(p[:, 0]) > 99]
        seg = np.linalg.norm(np.diff(near, axis=0), axis=1)
        mid = 0.5 * (near[1:] + near[:-1])
        limit = (h_hole + alpha * np.linalg.norm(mid[:, None, :2] - hole[None, :, :2], axis=2)).min(axis=1)
        assert np.all(seg <= 1.05 * limit)
        assert seg.min() < 1.2  # near the hole: about 0.26 + 0.22 * 3, not 4
        assert seg.max() > 3.0  # far from it the edge keeps its own size


def test_thin_wall_refines_the_edges_along_it():
    # a channel whose side walls are 0.6 thick: the 40 x 0.6 top faces of the walls are narrow strips
    shape = cut(box(0, 0, 0, 40, 20, 10), box(-1, 0.6, 2, 42, 18.8, 10))
    sm = delvor.mesh(shape, 4.0)
    check_conforming(sm, watertight=True)
    assert sm.quality().gamma_mean >= 0.9
    maps = occ.ShapeMaps(shape)
    strips = [i for i, f in enumerate(maps.faces) if abs(face_area(f) - 40 * 0.6) < 1e-9]
    assert len(strips) == 2
    for f in strips:
        for e in maps.face_edges(f):
            seg = np.linalg.norm(np.diff(sm.points[sm.edge_nodes(e)], axis=0), axis=1)
            if seg.sum() > 39:  # the long edges: no segment longer than the width
                assert seg.max() <= 0.6 * 1.001
        g = triangle_quality(sm.face(f).points, sm.face(f).triangles)["gamma"]
        assert g.mean() >= 0.8  # one layer of right isosceles triangles (0.83) or better
    # without the feature rule the strips get long thin triangles
    coarse = delvor.mesh(shape, 4.0, feature=0)
    g0 = triangle_quality(coarse.face(strips[0]).points, coarse.face(strips[0]).triangles)["gamma"]
    assert g0.mean() < 0.6


def test_circle_edges_turn_at_most_the_curvature_angle():
    cyl = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(15, 15, -1), gp_Dir(0, 0, 1)), 4.0, 12).Shape()
    shape = cut(box(0, 0, 0, 30, 30, 10), cyl)
    for angle in (10.0, 20.0):
        sm = delvor.mesh(shape, 3.0, curvature=angle)
        circles = [
            e
            for e, g in sm.info["edge_faces"].items()
            if occ.Curve(occ.ShapeMaps(shape).edges[e]).kind == "circle"
        ]
        assert circles
        for e in circles:
            assert segment_turning(sm, e).max() <= math.radians(angle) * 1.001
        assert {s.surface_type for s in sm.skipped_faces} == {"cylinder"}
        check_conforming(sm)


def test_chord_deviation_criterion_bounds_the_sagitta():
    cyl = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(15, 15, -1), gp_Dir(0, 0, 1)), 6.0, 12).Shape()
    shape = cut(box(0, 0, 0, 30, 30, 10), cyl)
    sm = delvor.mesh(shape, 5.0, curvature={"deviation": 0.01})
    maps = occ.ShapeMaps(shape)
    for e in sm.info["edge_faces"]:
        if occ.Curve(maps.edges[e]).kind != "circle":
            continue
        p = sm.points[sm.edge_nodes(e)]
        chord = np.linalg.norm(np.diff(p, axis=0), axis=1)
        sagitta = 6.0 - np.sqrt(6.0**2 - (chord / 2) ** 2)
        assert sagitta.max() <= 0.01 * 1.001


def test_edges_of_skipped_faces_are_still_shared():
    cyl = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(15, 15, -1), gp_Dir(0, 0, 1)), 4.0, 12).Shape()
    shape = cut(box(0, 0, 0, 30, 30, 10), cyl)
    sm = delvor.mesh(shape, 3.0)
    maps = occ.ShapeMaps(shape)
    (skipped,) = [s.face_id for s in sm.skipped_faces]
    shared = [e for e in maps.face_edges(skipped) if any(f in sm.face_meshes for f in maps.edge_faces[e])]
    assert shared
    for e in shared:
        nodes = sm.edge_nodes(e)
        assert np.all(np.isin(nodes, sm.triangles))  # used by the planar face next to it


def test_reversed_face_gives_the_same_nodes_and_flipped_triangles():
    shape = pocketed_block()
    face = occ.ShapeMaps(shape).faces[0]
    a = delvor.mesh(face, 2.0)
    b = delvor.mesh(face.Reversed(), 2.0)
    nb = a.face(0).n_boundary_nodes
    assert b.face(0).n_boundary_nodes == nb
    assert np.array_equal(a.points[:nb], b.points[:nb])  # vertices and edge nodes: identical
    assert a.area() == pytest.approx(b.area(), rel=1e-12)
    na = np.cross(*(a.points[a.triangles[:, 1:]] - a.points[a.triangles[:, :1]]).transpose(1, 0, 2))
    nb = np.cross(*(b.points[b.triangles[:, 1:]] - b.points[b.triangles[:, :1]]).transpose(1, 0, 2))
    assert np.allclose(na.sum(axis=0), -nb.sum(axis=0))
    assert np.allclose(a.face_frames[0][3], -b.face_frames[0][3])


def test_sizes_override_a_face_and_an_edge():
    shape = box(0, 0, 0, 20, 20, 20)
    maps = occ.ShapeMaps(shape)
    base = delvor.mesh(shape, 4.0)
    sm = delvor.mesh(shape, 4.0, sizes={("face", 0): 1.0, "edge:5": 0.5})
    check_conforming(sm, watertight=True)
    assert np.sum(sm.face_ids == 0) > 8 * np.sum(base.face_ids == 0)
    assert len(sm.edge_nodes(5)) - 1 >= 40
    # objects work as keys too
    sm2 = delvor.mesh(shape, 4.0, sizes={"faces": {maps.faces[0]: 1.0}})
    assert np.sum(sm2.face_ids == 0) == np.sum(sm.face_ids == 0) or np.sum(sm2.face_ids == 0) > 8 * np.sum(
        base.face_ids == 0
    )


def test_face_selection_by_index():
    shape = pocketed_block()
    sm = delvor.mesh(shape, 3.0, faces=[0, 2])
    assert sm.face_id_list == [0, 2]
    check_conforming(sm)


# ---------------------------------------------------------------------------------------------------------
# real STEP files
# ---------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "name, size, planar",
    [("trimesh_featuretype.step", 4.0, 49), ("b123d_M6-1x12-countersunk-screw.step", 1.0, 8)],
)
def test_step_files(name, size, planar):
    path = step_file(name)
    sm = delvor.mesh(str(path), size)
    assert len(sm.face_meshes) == planar
    assert len(sm.skipped_faces) == sm.info["n_cad_faces"] - planar
    assert all(s.reason.startswith("not planar") for s in sm.skipped_faces)
    check_conforming(sm)
    assert sm.quality().gamma_mean >= 0.9
    areas = sm.face_areas()
    for i, a in areas.items():
        f = occ.as_face(sm.faces[i]) if occ.is_topods(sm.faces[i]) else occ.as_face(sm.faces[i].wrapped)
        exact = face_area(f)
        tol = 1e-9 if straight_edged(f) else 0.015  # polygons inscribed in 15-degree arcs
        assert a == pytest.approx(exact, rel=tol, abs=1e-9)


def test_step_file_with_ten_solids():
    sm = delvor.mesh(str(step_file("trimesh_box_sides.step")), 8.0)
    assert len(sm.face_meshes) == 390
    check_conforming(sm)
    assert sm.quality().gamma_mean >= 0.9


def test_brep_file_gives_the_same_mesh(tmp_path):
    shape = pocketed_block()
    path = tmp_path / "block.brep"
    assert BRepTools.Write_s(shape, str(path))
    a = delvor.mesh(shape, 3.0)
    b = delvor.mesh(path, 3.0)
    assert a.face_id_list == b.face_id_list
    for e in a.info["edge_nodes"]:  # the same edge samples (the file keeps 17 digits)
        assert np.allclose(a.points[a.edge_nodes(e)], b.points[b.edge_nodes(e)], rtol=0, atol=1e-9)
    assert b.n_triangles == pytest.approx(a.n_triangles, rel=0.02)
    check_conforming(b, watertight=True)


# ---------------------------------------------------------------------------------------------------------
# bad input
# ---------------------------------------------------------------------------------------------------------


def test_missing_and_corrupt_files(tmp_path):
    with pytest.raises(delvor.CADFileError, match="not found"):
        delvor.mesh(tmp_path / "nope.step", 1.0)
    bad = tmp_path / "bad.step"
    bad.write_text("ISO-10303-21;\nthis is not a STEP file\n")
    with pytest.raises(delvor.CADFileError):
        delvor.mesh(bad, 1.0)
    bad_brep = tmp_path / "bad.brep"
    bad_brep.write_bytes(b"\x00\x01garbage")
    with pytest.raises(delvor.CADFileError):
        delvor.mesh(bad_brep, 1.0)
    other = tmp_path / "part.iges"
    other.write_text("x")
    with pytest.raises(delvor.CADFileError, match="unknown CAD file type"):
        delvor.mesh(other, 1.0)


def test_no_planar_face_names_what_there_is():
    sphere = BRepPrimAPI_MakeSphere(5.0).Shape()
    with pytest.raises(delvor.NoPlanarFaces, match="sphere"):
        delvor.mesh(sphere, 1.0)


def test_bad_options_and_inputs():
    shape = box(0, 0, 0, 1, 1, 1)
    for kw in (
        dict(size=0),
        dict(size=-1),
        dict(size=float("nan")),
        dict(size=1, grading=1.0),
        dict(size=1, min_size=2),
        dict(size=1, curvature=200),
        dict(size=1, sizes={("face", 0): -1}),
    ):
        with pytest.raises(delvor.InvalidSize):
            delvor.mesh(shape, **kw)
    with pytest.raises(delvor.InvalidInput):
        delvor.mesh(object(), 1.0)
    with pytest.raises(delvor.InvalidInput):
        delvor.mesh(shape, 1.0, faces=[99])
    with pytest.raises(delvor.InvalidInput):
        delvor.mesh(OCP.TopoDS.TopoDS_Shape(), 1.0)


def _face_from_edges(edges):
    w = BRepBuilderAPI_MakeWire()
    for e in edges:
        w.Add(e)
    return w


def test_self_intersecting_wire_names_the_face():
    poly = BRepBuilderAPI_MakePolygon()
    for x, y in ((0, 0), (10, 10), (10, 0), (0, 10)):  # a bow tie
        poly.Add(gp_Pnt(x, y, 0))
    poly.Close()
    face = BRepBuilderAPI_MakeFace(poly.Wire(), True).Face()
    with pytest.raises(delvor.InvalidFace, match=r"face 0 at \("):
        delvor.mesh(face, 1.0)


def test_open_wire_names_the_face():
    from OCP.BRep import BRep_Builder
    from OCP.Geom import Geom_Plane
    from OCP.gp import gp_Pln
    from OCP.TopoDS import TopoDS_Face

    e1 = BRepBuilderAPI_MakeEdge(gp_Pnt(0, 0, 0), gp_Pnt(10, 0, 0)).Edge()
    e2 = BRepBuilderAPI_MakeEdge(gp_Pnt(10, 0, 0), gp_Pnt(10, 10, 0)).Edge()
    wire = BRepBuilderAPI_MakeWire(e1, e2).Wire()  # open: two edges of a square
    face = TopoDS_Face()
    b = BRep_Builder()
    b.MakeFace(face, Geom_Plane(gp_Pln()), 1e-7)
    b.Add(face, wire)
    with pytest.raises(delvor.InvalidFace, match=r"face 0: wire 0 is open"):
        delvor.mesh(face, 1.0)


def _t_junction():
    """Three square faces sharing one edge (a T-junction of sheets)."""
    shared = BRepBuilderAPI_MakeEdge(gp_Pnt(0, 0, 0), gp_Pnt(0, 10, 0)).Edge()
    faces = []
    for dx, dz in ((10, 0), (-10, 0), (0, 10)):
        a, b = gp_Pnt(0, 0, 0), gp_Pnt(0, 10, 0)
        c, d = gp_Pnt(dx, 10, dz), gp_Pnt(dx, 0, dz)
        w = BRepBuilderAPI_MakeWire()
        w.Add(shared)
        w.Add(BRepBuilderAPI_MakeEdge(b, c).Edge())
        w.Add(BRepBuilderAPI_MakeEdge(c, d).Edge())
        w.Add(BRepBuilderAPI_MakeEdge(d, a).Edge())
        faces.append(BRepBuilderAPI_MakeFace(w.Wire(), True).Face())
    comp = TopoDS_Compound()
    bb = BRep_Builder()
    bb.MakeCompound(comp)
    for f in faces:
        bb.Add(comp, f)
    return comp


def test_non_manifold_compound_names_the_edge():
    comp = _t_junction()
    with pytest.raises(NonManifold, match=r"edge \d+ at \(0, 5, 0\) is shared by 3 faces"):
        delvor.mesh(comp, 2.0)
    assert issubclass(NonManifold, delvor.MeshError)
    sm = delvor.mesh(comp, 2.0, non_manifold="allow")
    sm.check()
    (e,) = [e for e, fs in sm.info["edge_faces"].items() if len(fs) == 3]
    nodes = sm.edge_nodes(e)
    # the same node ids in all three faces
    for f in range(3):
        assert np.all(np.isin(nodes, sm.triangles[sm.face_ids == f]))


def test_tiny_edges_are_handled():
    # an edge of 1e-5 (collapsed: its two vertices become one node) and one of 1e-3 (kept, one segment)
    for tiny in (1e-5, 1e-3):
        pts = [(0, 0), (20, 0), (20, 10), (10, 10), (10 - tiny, 10), (0, 10)]
        shape = prism(pts, 0, 5)
        sm = delvor.mesh(shape, 2.0)
        check_conforming(sm, watertight=True)
        assert sm.volume() == pytest.approx(volume(shape), rel=1e-6)
        if tiny < sm.info["min_size"] * 1e-3:
            assert len(sm.info["collapsed_edges"]) >= 1
        else:
            assert sm.info["collapsed_edges"] == []


def test_kernel_options_are_passed_on():
    shape = box(0, 0, 0, 10, 10, 10)
    sm = delvor.mesh(shape, 2.0, min_angle=20, smooth=False)
    check_conforming(sm, watertight=True)
    with pytest.raises(delvor.TooManyPoints, match="face"):
        delvor.mesh(shape, 0.05, max_points=200)


def test_a_bad_kernel_option_is_the_calls_error_not_a_faces():
    shape = box(0, 0, 0, 10, 10, 10)
    for kw, what in (({"threads": "x"}, "threads must be a number"), ({"threads": 0}, r"threads must be in \[1"),
                     ({"min_angle": 80}, "min_angle"), ({"placement": ["eq4"]}, "placement"),
                     ({"max_points": 1}, "max_points")):
        with pytest.raises(delvor.InvalidInput, match=what) as err:
            delvor.mesh(shape, 2.0, **kw)
        assert not isinstance(err.value, delvor.InvalidFace) and "face" not in str(err.value)
    with pytest.raises(TypeError, match="no_such_option"):
        delvor.mesh(shape, 2.0, no_such_option=1)


def test_the_box_bound_on_face_areas_holds_and_a_large_size_needs_no_face_area():
    from delvor.cad import assemble

    shape = box(0, 0, 0, 10, 20, 30)
    maps = occ.ShapeMaps(shape)
    bound = assemble._largest_section(shape)
    assert bound >= max(assemble._face_area(f) for f in maps.faces)
    assert bound == pytest.approx(math.sqrt(200.0**2 + 600.0**2 + 300.0**2), rel=1e-6)
    # within the bound the faces' areas are never asked for; beyond it they decide
    assemble._check_node_estimate(maps, list(range(6)), {}, 2.0, 10_000)
    with pytest.raises(delvor.TooManyPoints, match="face"):
        assemble._check_node_estimate(maps, list(range(6)), {}, 0.5, 10_000)


def test_surface_mesh_is_immutable(block_mesh):
    _, sm = block_mesh
    with pytest.raises(ValueError):
        sm.points[0, 0] = 1.0
    with pytest.raises(AttributeError):  # a frozen dataclass
        sm.points = None


def test_quality_per_triangle_is_consistent(block_mesh):
    _, sm = block_mesh
    q = sm.quality()
    for m in sm.face_meshes.values():
        g = triangle_quality(m.points, m.triangles)["gamma"]
        assert np.all(g > 0)
    assert q.n_triangles == sm.n_triangles


def test_importing_delvor_does_not_import_the_cad_libraries():
    import subprocess
    import sys

    code = (
        "import sys, delvor\n"
        "assert not any(m.split('.')[0] in ('OCP', 'build123d', 'cadquery') for m in sys.modules), 'eager'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
