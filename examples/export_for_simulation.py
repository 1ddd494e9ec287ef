"""Mesh a build123d part and export it for a solver: Gmsh .msh and Abaqus / CalculiX .inp with named groups.

Each CAD face becomes a group ``face_<id>`` (a physical surface in .msh, an *ELSET in .inp) and each CAD
edge a group ``edge_<id>`` (physical line elements in .msh, an *NSET in .inp). The ids are the CAD
model's own face / edge indices, so a boundary condition can be put on "the bottom face" found by geometry.

Run:  python examples/export_for_simulation.py     (writes bracket.msh, bracket_v22.msh, bracket.inp here)
"""

from __future__ import annotations

import numpy as np
from build123d import Align, Box, Cylinder, Pos

import delvor

low = (Align.MIN, Align.MIN, Align.MIN)
# an L bracket: a 60 x 40 x 5 base with two bolt holes and a 5 mm thick upright 30 mm high
part = Box(60, 40, 5, align=low) + Box(5, 40, 30, align=low)
for y in (12, 28):
    part -= Pos(40, y, 0) * Cylinder(3.5, 5, align=(Align.CENTER, Align.CENTER, Align.MIN))

sm = delvor.mesh(part, 3.0)
print(sm)
print(sm.quality())

# Find the faces the analysis needs by geometry: sm.faces maps each face id to the build123d Face.
centres = {i: f.center() for i, f in sm.faces.items() if i in sm.face_id_list}
bottom = min(centres, key=lambda i: centres[i].Z)  # fixed support
back = min(centres, key=lambda i: centres[i].X)  # pressure load on the upright's back
print(f"support: face_{bottom} (z = {centres[bottom].Z:g}), load: face_{back} (x = {centres[back].X:g})")

sm.write("bracket.msh")  # Gmsh 4.1: physical groups with entities
sm.write("bracket_v22.msh", version="2.2")  # for readers that want MSH 2.2 (FreeFEM, older tools)
sm.write("bracket.inp")  # Abaqus / CalculiX: S3 shells, *ELSET per face, *NSET per edge

# What a solver will see: read the files back with the tools users use.
try:
    import gmsh
except ImportError:
    gmsh = None
if gmsh is not None:
    gmsh.initialize(interruptible=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.open("bracket.msh")
    groups = gmsh.model.getPhysicalGroups()
    print(f"Gmsh reads bracket.msh: {len(groups)} physical groups, e.g.")
    for dim, tag in groups[-3:]:
        ents = gmsh.model.getEntitiesForPhysicalGroup(dim, tag)
        n = sum(len(t) for e in ents for t in gmsh.model.mesh.getElements(dim, int(e))[1])
        print(f"  dim {dim}  {gmsh.model.getPhysicalName(dim, tag):<8} {n} elements")
    gmsh.finalize()

import meshio

inp = meshio.read("bracket.inp")
n_support = sum(len(c) for c in inp.cell_sets[f"face_{bottom}"] if c is not None)
print(
    f"bracket.inp: {len(inp.cell_sets) - 1} element sets (+ all_faces), {len(inp.point_sets)} node sets; "
    f"face_{bottom} has {n_support} elements"
)
assert n_support == int(np.sum(sm.face_ids == bottom))
