"""The kernel signatures that the mesher calls from Python, with their compilation time (callees
included) from an empty cache.

Written by ``python -m delvor.precompile --record`` (do not edit by hand); read by
:func:`delvor.precompile.compile_kernels`, checked against the calls by ``tests/test_precompile.py``.
"""

SIGNATURES = {
    'delvor.cad._field:_propagate': {
        'seconds': 1.58,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, float64, float64, float64, float64, int64, int64, float64)",
        ],
    },
    'delvor.cad._nurbs:_interval_lengths': {
        'seconds': 0.77,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 3, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._nurbs:_parameters_at': {
        'seconds': 0.34,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 3, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, int64, Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._nurbs:_pieces': {
        'seconds': 0.32,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 3, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.cad._nurbs:_taylor_pieces': {
        'seconds': 2.64,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.cad._sizing:cap_edges_at': {
        'seconds': 0.58,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:cross_face_all': {
        'seconds': 3.53,
        'signatures': [
            "(Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, float64)",
        ],
    },
    'delvor.cad._sizing:feature_apply': {
        'seconds': 5.99,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:feature_samples': {
        'seconds': 0.52,
        'signatures': [
            "(Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:fine_edge_grids': {
        'seconds': 2.84,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, Array(float64, 1, 'C', False, aligned=True), float64, float64)",
        ],
    },
    'delvor.cad._sizing:grade_edges': {
        'seconds': 0.22,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, float64, Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:grade_edges_at': {
        'seconds': 0.22,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, float64, Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:interp_pieces': {
        'seconds': 0.29,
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
        'seconds': 0.77,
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
        'seconds': 0.18,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True), float64, Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad.copies:_doubled_areas': {
        'seconds': 0.13,
        'signatures': [
            "(Array(float64, 2, 'C', True, aligned=True), Array(int64, 2, 'C', True, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad.copies:_keeps_areas': {
        'seconds': 0.15,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 2, 'C', True, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64)",
        ],
    },
    'delvor.kernel.adapt:refine_candidates': {
        'seconds': 0.87,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), int64, int64, Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), bool)",
        ],
    },
    'delvor.kernel.adapt:split_boundary_side': {
        'seconds': 0.89,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), int64, int64, float64, float64, float64, bool)",
        ],
    },
    'delvor.kernel.constrain:flag_segments': {
        'seconds': 0.61,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.constrain:lawson': {
        'seconds': 1.34,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), int64, int64, Array(int32, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.constrain:recover_segments': {
        'seconds': 2.85,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.constrain:remove_exterior': {
        'seconds': 0.53,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64)",
        ],
    },
    'delvor.kernel.insert:boundary_triangulation': {
        'seconds': 4.15,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), int64, Array(int64, 1, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.intersect:check_coordinates': {
        'seconds': 0.26,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, float64, Array(int64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:find_duplicate': {
        'seconds': 0.70,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True),)",
        ],
    },
    'delvor.kernel.intersect:find_duplicate_pairwise': {
        'seconds': 0.09,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True),)",
        ],
    },
    'delvor.kernel.intersect:find_intersection': {
        'seconds': 3.67,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:find_intersection_pairwise': {
        'seconds': 0.96,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:first_collinear_loop': {
        'seconds': 0.21,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:locate_points': {
        'seconds': 0.83,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:loop_areas': {
        'seconds': 0.29,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:loop_orientations': {
        'seconds': 0.37,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.locate:hilbert_keys': {
        'seconds': 0.45,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.locate:spatial_renumber': {
        'seconds': 2.35,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), int64, int64, int64, Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.refine:refine': {
        'seconds': 4.83,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.refine:seed_bad_shapes': {
        'seconds': 0.19,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), int64, float64, Array(uint8, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.refine:seed_queue': {
        'seconds': 0.20,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.sizing_kernel:grid_sizes': {
        'seconds': 0.58,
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
        'seconds': 0.39,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), int64, Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.smooth:cache_star_shapes': {
        'seconds': 0.30,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64, Array(int64, 1, 'C', False, aligned=True), int64, Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.smooth:repair_nodes': {
        'seconds': 0.21,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), int64, Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), int64, int64, float64, float64, Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.smooth:smooth_pass': {
        'seconds': 1.29,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64, Array(int64, 1, 'C', False, aligned=True), int64, float64, float64, float64, Array(int64, 1, 'C', False, aligned=True), int64, Array(int32, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.topology:append_mesh': {
        'seconds': 0.46,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64, Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.topology:compact_elements': {
        'seconds': 0.36,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), int64, int64, int64)",
        ],
    },
    'delvor.kernel.topology:find_edge': {
        'seconds': 0.42,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64, int64)",
        ],
    },
}
