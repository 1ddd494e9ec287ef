"""delvor.refine on CAD surface meshes: CAD edges split on their true curves, shared by their faces
(runs in both CAD environments: OCP 7.9 and 8)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

OCP = pytest.importorskip("OCP")

from OCP.BOPAlgo import BOPAlgo_Builder
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeWire
from OCP.gp import gp_Ax2, gp_Circ, gp_Dir, gp_Elips, gp_Pnt
from test_cad_occ import box, check_conforming, cut, face_area, prism

import delvor

AXIS = gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1))


def _face_of(*edges):
    wire = BRepBuilderAPI_MakeWire()
    for e in edges:
        wire.Add(BRepBuilderAPI_MakeEdge(e).Edge())
    return BRepBuilderAPI_MakeFace(wire.Wire(), True).Face()


def _fragments(*shapes):
    """The shapes split against each other, sharing the edges where they meet (a general fuse)."""
    b = BOPAlgo_Builder()
    for s in shapes:
        b.AddArgument(s)
    b.Perform()
    return b.Shape()


def _square(half):
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakePolygon

    poly = BRepBuilderAPI_MakePolygon()
    for x, y in ((-half, -half), (half, -half), (half, half), (-half, half)):
        poly.Add(gp_Pnt(x, y, 0))
    poly.Close()
    return BRepBuilderAPI_MakeFace(poly.Wire(), True).Face()


@pytest.fixture(scope="module")
def plate_and_disk():
    """An 8 x 8 square split by a circle of radius 2: the disk and the plate with a hole share the circle,
    which is convex seen from the disk (new nodes lie outside its chords) and concave from the plate."""
    shape = _fragments(_square(4.0), _face_of(gp_Circ(AXIS, 2.0)))
    return shape, delvor.mesh(shape, 1.0)


def _edge_of_kind(sm, kind):
    from delvor.cad import occ

    return [e for e, edge in sm.cad_edges.items() if occ.Curve(getattr(edge, "wrapped", edge)).kind == kind]


def test_cad_edge_nodes_go_on_the_true_curve_and_are_shared_by_both_faces(plate_and_disk):
    _, sm = plate_and_disk
    (circle,) = _edge_of_kind(sm, "circle")
    assert len(sm.info["edge_faces"][circle]) == 2
    r = delvor.refine(sm, 0.15)
    check_conforming(r)
    nodes = r.edge_nodes(circle)
    assert len(nodes) > 3 * len(sm.edge_nodes(circle))
    radius = np.hypot(r.points[nodes, 0], r.points[nodes, 1])
    assert np.abs(radius - 2.0).max() < 1e-12, "new edge nodes lie on the circle, not on its chords"
    # every segment of the circle is a side of a triangle of each face: the faces share the nodes
    sides = {}
    for t, f in zip(r.triangles.tolist(), r.face_ids.tolist()):
        for k in range(3):
            sides.setdefault(frozenset((t[k], t[(k + 1) % 3])), set()).add(f)
    for a, b in itertools.pairwise(nodes):
        assert sides[frozenset((int(a), int(b)))] == set(sm.info["edge_faces"][circle])
    # the tags carry over: the segments of each CAD edge follow its nodes
    for e in sm.info["edge_nodes"]:
        seg = r.edges[r.edge_ids == e]
        assert np.array_equal(seg[:, 0], r.edge_nodes(e)[:-1]) and np.array_equal(seg[:, 1], r.edge_nodes(e)[1:])
    assert set(r.face_ids.tolist()) == set(sm.face_ids.tolist())
    # closer to the CAD areas than before: the disk's polygon grows towards 4 pi, the total stays 64
    disk = min(r.face_areas(), key=lambda f: r.face_areas()[f])
    assert abs(r.area(disk) - 4 * math.pi) < 0.2 * abs(sm.area(disk) - 4 * math.pi)
    assert r.area() == pytest.approx(64.0, rel=1e-12)
    assert r.quality().min_angle > 28.0


def test_the_face_meshes_of_a_refined_surface_mesh_stay_valid_2d_meshes(plate_and_disk):
    from delvor.kernel.checks import check_mesh

    _, sm = plate_and_disk
    r = delvor.refine(sm, lambda x, y, z: 0.1 + 0.1 * np.abs(x))
    for f, m2 in r.face_meshes.items():
        check_mesh(m2.points, m2.triangles, m2.neighbors, m2.boundary, delaunay=False)
        origin, xd, yd, _ = (np.asarray(v) for v in r.face_frames[f])
        p3 = origin + m2.points[:, :1] * xd + m2.points[:, 1:2] * yd
        assert np.abs(p3 - r.points[r.face_nodes[f]]).max() < 1e-12


def test_ellipse_edges_are_split_on_the_ellipse():
    hole = _face_of(gp_Elips(AXIS, 3.0, 1.5))
    shape = cut(_square(5.0), hole)
    sm = delvor.mesh(shape, 1.5)
    (ell,) = _edge_of_kind(sm, "ellipse")
    r = delvor.refine(sm, 0.2)
    check_conforming(r)
    nodes = r.edge_nodes(ell)
    assert len(nodes) > 2 * len(sm.edge_nodes(ell))
    x, y = r.points[nodes, 0], r.points[nodes, 1]
    assert np.abs((x / 3.0) ** 2 + (y / 1.5) ** 2 - 1.0).max() < 1e-9
    # the nodes run along the edge in order of arc length
    s = r.info["edge_s"][ell]
    assert np.all(np.diff(s) > 0)


def test_a_refined_solid_stays_watertight_with_its_volume():
    solid = cut(box(0, 0, 0, 10, 10, 10), box(3, 3, -1, 4, 4, 12), prism([(8, 8), (12, 8), (12, 12)], 5, 6))
    sm = delvor.mesh(solid, 2.5)
    check_conforming(sm, watertight=True)
    r = delvor.refine(sm, lambda x, y, z: 0.35 + 0.15 * np.abs(x - 5))
    check_conforming(r, watertight=True)
    assert r.n_points > 5 * sm.n_points
    assert r.volume() == pytest.approx(sm.volume(), rel=1e-12)
    from delvor.cad import occ

    maps = occ.ShapeMaps(solid)
    for f, a in r.face_areas().items():
        assert a == pytest.approx(face_area(maps.faces[f]), rel=1e-9)
    assert r.info["warnings"] == sm.info["warnings"]
    assert r.quality().min_angle > 25.0


def test_refining_a_cad_mesh_for_a_larger_size_changes_nothing(plate_and_disk):
    _, sm = plate_and_disk
    r = delvor.refine(sm, 5.0)
    assert r.n_points == sm.n_points
    assert np.array_equal(r.edges, sm.edges) and np.array_equal(r.edge_ids, sm.edge_ids)
    assert np.array_equal(np.sort(np.sort(r.triangles, 1), 0), np.sort(np.sort(sm.triangles, 1), 0))


def test_split_boundary_false_keeps_the_cad_edge_nodes(plate_and_disk):
    _, sm = plate_and_disk
    r = delvor.refine(sm, 0.3, split_boundary=False)
    check_conforming(r)
    assert np.array_equal(r.edges, sm.edges)
    assert r.n_points > sm.n_points


def test_a_size_far_too_small_fails_at_once(plate_and_disk):
    import time

    _, sm = plate_and_disk
    t0 = time.perf_counter()
    with pytest.raises(delvor.TooManyPoints, match="max_points"):
        delvor.refine(sm, 1e-4)
    assert time.perf_counter() - t0 < 1.0


def test_bad_sizes_for_a_surface_mesh_are_typed_errors(plate_and_disk):
    _, sm = plate_and_disk
    with pytest.raises(delvor.InvalidSize, match="size callable raised ZeroDivisionError"):
        delvor.refine(sm, lambda x, y, z: 1 / 0)
    with pytest.raises(delvor.InvalidSize, match="positive finite"):
        delvor.refine(sm, lambda x, y, z: 0 * x - 1)
    with pytest.raises(delvor.InvalidSize, match="one value per node"):
        delvor.refine(sm, np.ones(5))
