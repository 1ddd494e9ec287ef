r"""delvor's numba kernel: plain arrays in, plain arrays out; never imports anything above it.

Array conventions
-----------------
====================  =================  ==========================  =====================================
paper                 code               shape / dtype               convention
====================  =================  ==========================  =====================================
node coordinates      ``P``              (capacity, 2) float64       input boundary nodes first, unmoved;
                                                                     then the 4 fictitious nodes; then
                                                                     the nodes made by refinement
KLM(k, j)             ``T[j, k]``        (capacity, 3) int32         corners counter-clockwise;
                                                                     ``T[j, 0] == -1``: a free slot
NEXT(i, j)            ``N[j, i]``        (capacity, 3) int32         element across side i; -1 = none
--                    ``C[j, i]``        (capacity, 3) uint8         1 = side i is a boundary segment
--                    ``VT[v]``          (capacity,) int32           some element with corner v
d_P (eq. 5)           ``H[v]``           (capacity,) float64         spacing of node v
====================  =================  ==========================  =====================================

``T`` and ``N`` are the two halves of one (capacity, 6) array (``topology.klm_next``): an element's corners
and neighbours share a cache line. The paper writes (side, element); the code writes (element, side), so
that an (n, 3) array goes straight to meshio, trimesh and pyvista. Side i of element j runs from corner i to corner i + 1 (Table 1)::

                 corner 2
                   /\
        side 2    /  \    side 1
                 /    \
       corner 0 /______\ corner 1
                 side 0

    N[j, 0] is the element beyond side 0 (corner 0 -> corner 1), and so on.

Arrays carry spare capacity and grow geometrically in the Python layer (``state.Workspace``) when a
kernel returns ``FULL_POINTS`` / ``FULL_TRIANGLES``; kernels never allocate per insertion.

Paper <-> code
--------------
=============================================  ==============================================
seed paper                                     kernel function
=============================================  ==============================================
logic (3): T_{k+1} = (T_k - B_{k+1}) U {x, S_j}  ``insert.insert_node`` (block, chain, fan)
section 4: boundary triangulation, rectangle   ``insert.boundary_triangulation``
section 4: removal of exterior triangles       ``constrain.remove_exterior``
section 5.1: location test, eq. (4)            ``refine.prospective_node``, ``refine.try_node``
section 5.2: spacing test, eqs. (5)-(8)        ``refine.try_node``, ``sizing_kernel.size_at``
section 5.3: shape test, rho lower limit       ``refine.try_node``
section 5.4: remeshing block, levelwise NEXT   ``insert.remeshing_block``
section 5.4: boundary chain algorithm          ``insert.boundary_chain``
section 5.5: new elements, element numbering   ``insert.fan``, ``refine.refine`` (the ring)
section 6: smoothing, eqs. (9)-(10)            ``smooth.smooth_pass``
(not in the paper) exact predicates            ``predicates.orient2d``, ``predicates.incircle``
(not in the paper) point location              ``locate.walk``, ``locate.insertion_order``
(not in the paper) segment recovery            ``constrain.recover_segments``
(not in the paper) Delaunay restoration        ``constrain.lawson``
(not in the paper) frontal placement           ``refine.frontal_node``
(not in the paper) smoothing's repair sweep    ``smooth.repair_nodes``, ``smooth.smooth_pass``
(not in the paper) coloured node blocks        ``smooth.block_adjacency`` (``delvor._sweeps``)
=============================================  ==============================================

``docs/paper_map.md`` lists the test that checks each row.

References
----------
- Y. J. Song, "A simple algorithm for maintaining adjacency and remeshing process in Delaunay-Voronoi
  triangulation" (the seed paper).
- A. Bowyer, "Computing Dirichlet tessellations", Comput. J. 24 (1981); D. F. Watson, "Computing the
  n-dimensional Delaunay tessellation with application to Voronoi polytopes", Comput. J. 24 (1981).
- J. R. Shewchuk, "Adaptive precision floating-point arithmetic and fast robust geometric predicates",
  Discrete Comput. Geom. 18 (1997).
- S. W. Sloan, "A fast algorithm for generating constrained Delaunay triangulations", Comput. Struct. 47
  (1993) (segment recovery by flips).
- C. L. Lawson, "Software for C1 surface interpolation", Mathematical Software III (1977) (flips).
- N. Amenta, S. Choi, G. Rote, "Incremental constructions con BRIO", SoCG 2003 (insertion order).
- S. Rebay, "Efficient unstructured mesh generation by means of Delaunay triangulation and
  Bowyer-Watson algorithm", J. Comput. Phys. 106 (1993) (frontal placement).
- W. H. Frey, "Selective refinement: a new strategy for automatic node placement in graded triangular
  meshes", Int. J. Numer. Meth. Eng. 24 (1987) (the paper's ref. 25, eqs. 4 and 8).
"""
