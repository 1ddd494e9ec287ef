"""The kernel signatures that the mesher calls from Python, with their compilation time (callees
included) from an empty cache.

Written by ``python -m delvor.precompile --record`` (do not edit by hand); read by
:func:`delvor.precompile.compile_kernels`, checked against the calls by ``tests/test_precompile.py``.
"""

SIGNATURES = {
    'delvor.cad._field:_propagate': {
        'seconds': 1.46,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, float64, float64, float64, float64, int64, int64, float64)",
        ],
    },
    'delvor.cad._nurbs:_interval_lengths': {
        'seconds': 0.72,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 3, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._nurbs:_parameters_at': {
        'seconds': 0.36,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 3, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, int64, Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._nurbs:_pieces': {
        'seconds': 0.60,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 3, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.cad._nurbs:_taylor_pieces': {
        'seconds': 2.01,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.cad._sizing:cap_edges_at': {
        'seconds': 0.52,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:cross_face_all': {
        'seconds': 3.17,
        'signatures': [
            "(Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, float64)",
        ],
    },
    'delvor.cad._sizing:feature_apply': {
        'seconds': 6.72,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:feature_samples': {
        'seconds': 0.53,
        'signatures': [
            "(Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:fine_edge_grids': {
        'seconds': 3.08,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, Array(float64, 1, 'C', False, aligned=True), float64, float64)",
        ],
    },
    'delvor.cad._sizing:grade_edges': {
        'seconds': 0.20,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, float64, Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:grade_edges_at': {
        'seconds': 0.21,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, float64, Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:interp_pieces': {
        'seconds': 0.28,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:loop_node_sizes': {
        'seconds': 0.15,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:match_vertices': {
        'seconds': 0.69,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True), float64, float64, Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:place_pieces': {
        'seconds': 0.41,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:vertex_sizes': {
        'seconds': 0.16,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True), float64, Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.adapt:refine_candidates': {
        'seconds': 0.88,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), int64, int64, Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), bool)",
        ],
    },
    'delvor.kernel.adapt:split_boundary_side': {
        'seconds': 0.92,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), int64, int64, float64, float64, float64, bool)",
        ],
    },
    'delvor.kernel.constrain:flag_segments': {
        'seconds': 0.70,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.constrain:lawson': {
        'seconds': 1.24,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), int64, int64, Array(int32, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.constrain:recover_segments': {
        'seconds': 2.92,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.constrain:remove_exterior': {
        'seconds': 0.55,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64)",
        ],
    },
    'delvor.kernel.insert:boundary_triangulation': {
        'seconds': 4.73,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), int64, Array(int64, 1, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.intersect:check_coordinates': {
        'seconds': 0.29,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, float64, Array(int64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:find_duplicate': {
        'seconds': 0.64,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True),)",
        ],
    },
    'delvor.kernel.intersect:find_duplicate_pairwise': {
        'seconds': 0.10,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True),)",
        ],
    },
    'delvor.kernel.intersect:find_intersection': {
        'seconds': 3.24,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:find_intersection_pairwise': {
        'seconds': 0.98,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:first_collinear_loop': {
        'seconds': 0.25,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:locate_points': {
        'seconds': 0.85,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:loop_areas': {
        'seconds': 0.34,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:loop_orientations': {
        'seconds': 0.41,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.locate:hilbert_keys': {
        'seconds': 0.50,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.locate:spatial_renumber': {
        'seconds': 1.97,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), int64, int64, int64, Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.refine:refine': {
        'seconds': 4.54,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.refine:seed_bad_shapes': {
        'seconds': 0.17,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), int64, float64, Array(uint8, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.refine:seed_queue': {
        'seconds': 0.21,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.sizing_kernel:grid_sizes': {
        'seconds': 0.63,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.smooth:block_adjacency': {
        'seconds': 0.16,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), int64, int64, int64, int64, Array(uint8, 2, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.smooth:cache_shapes': {
        'seconds': 0.35,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), int64, Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.smooth:cache_star_shapes': {
        'seconds': 0.32,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64, Array(int64, 1, 'C', False, aligned=True), int64, Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.smooth:repair_nodes': {
        'seconds': 0.18,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), int64, Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), int64, int64, float64, float64, Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.smooth:smooth_pass': {
        'seconds': 1.19,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64, Array(int64, 1, 'C', False, aligned=True), int64, float64, float64, float64, Array(int64, 1, 'C', False, aligned=True), int64, Array(int32, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.topology:append_mesh': {
        'seconds': 0.44,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64, Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.topology:compact_elements': {
        'seconds': 0.32,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), int64, int64, int64)",
        ],
    },
    'delvor.kernel.topology:find_edge': {
        'seconds': 0.46,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64, int64)",
        ],
    },
}
