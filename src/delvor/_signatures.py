"""The kernel signatures that the mesher calls from Python, with their compilation time (callees
included) from an empty cache.

Written by ``python -m delvor.precompile --record`` (do not edit by hand); read by
:func:`delvor.precompile.compile_kernels`, checked against the calls by ``tests/test_precompile.py``.
"""

SIGNATURES = {
    'delvor.cad._field:_propagate': {
        'seconds': 2.18,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, float64, float64, float64, float64, int64, int64, float64)",
        ],
    },
    'delvor.cad._nurbs:_interval_lengths': {
        'seconds': 2.55,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 3, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._nurbs:_parameters_at': {
        'seconds': 0.77,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 3, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, int64, Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._nurbs:_pieces': {
        'seconds': 0.57,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 3, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.cad._nurbs:_taylor_pieces': {
        'seconds': 3.40,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.cad._sizing:cross_face_pass': {
        'seconds': 4.05,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, float64)",
        ],
    },
    'delvor.cad._sizing:feature_apply': {
        'seconds': 2.45,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), float64, Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:feature_samples': {
        'seconds': 0.82,
        'signatures': [
            "(Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:fine_edge_grids': {
        'seconds': 2.91,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, Array(float64, 1, 'C', False, aligned=True), float64, float64)",
        ],
    },
    'delvor.cad._sizing:grade_edges': {
        'seconds': 0.21,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, float64, Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:interp_pieces': {
        'seconds': 0.31,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:loop_node_sizes': {
        'seconds': 0.17,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:match_vertices': {
        'seconds': 0.31,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(bool, 1, 'C', False, aligned=True), float64, float64, Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.cad._sizing:place_pieces': {
        'seconds': 0.47,
        'signatures': [
            "(Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.adapt:refine_candidates': {
        'seconds': 0.77,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), int64, int64, Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), bool)",
        ],
    },
    'delvor.kernel.adapt:split_boundary_side': {
        'seconds': 1.47,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), int64, int64, float64, float64, float64, bool)",
        ],
    },
    'delvor.kernel.constrain:flag_segments': {
        'seconds': 1.06,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.constrain:lawson': {
        'seconds': 1.70,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), int64, int64, Array(int32, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.constrain:recover_segments': {
        'seconds': 3.19,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.constrain:remove_exterior': {
        'seconds': 1.08,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64)",
        ],
    },
    'delvor.kernel.insert:boundary_triangulation': {
        'seconds': 4.45,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), int64, Array(int64, 1, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.intersect:check_coordinates': {
        'seconds': 0.39,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), float64, float64, Array(int64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:find_duplicate': {
        'seconds': 1.12,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True),)",
        ],
    },
    'delvor.kernel.intersect:find_duplicate_pairwise': {
        'seconds': 0.14,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True),)",
        ],
    },
    'delvor.kernel.intersect:find_intersection': {
        'seconds': 4.85,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:find_intersection_pairwise': {
        'seconds': 1.41,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:first_collinear_loop': {
        'seconds': 0.35,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:locate_points': {
        'seconds': 1.08,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.intersect:loop_areas': {
        'seconds': 0.33,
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
        'seconds': 3.33,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), int64, int64, int64, Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.refine:refine': {
        'seconds': 7.13,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.refine:seed_bad_shapes': {
        'seconds': 0.21,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), int64, float64, Array(uint8, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.refine:seed_queue': {
        'seconds': 0.37,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.sizing_kernel:grid_sizes': {
        'seconds': 0.42,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.smooth:block_adjacency': {
        'seconds': 0.43,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), int64, int64, int64, int64, Array(uint8, 2, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.smooth:cache_shapes': {
        'seconds': 0.62,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), int64, Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.smooth:cache_star_shapes': {
        'seconds': 0.53,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64, Array(int64, 1, 'C', False, aligned=True), int64, Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.smooth:repair_nodes': {
        'seconds': 0.57,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), int64, Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), int64, int64, float64, float64, Array(uint8, 1, 'C', False, aligned=True), Array(int64, 1, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.smooth:smooth_pass': {
        'seconds': 1.46,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64, Array(int64, 1, 'C', False, aligned=True), int64, float64, float64, float64, Array(int64, 1, 'C', False, aligned=True), int64, Array(int32, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(float64, 2, 'C', False, aligned=True))",
        ],
    },
    'delvor.kernel.topology:append_mesh': {
        'seconds': 0.45,
        'signatures': [
            "(Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64, Array(int32, 1, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, Array(float64, 2, 'C', False, aligned=True), Array(float64, 1, 'C', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(uint8, 2, 'C', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), Array(int64, 2, 'C', False, aligned=True), int64)",
        ],
    },
    'delvor.kernel.topology:compact_elements': {
        'seconds': 0.56,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), int64, int64, int64)",
        ],
    },
    'delvor.kernel.topology:find_edge': {
        'seconds': 0.71,
        'signatures': [
            "(Array(int32, 2, 'A', False, aligned=True), Array(int32, 2, 'A', False, aligned=True), Array(int32, 1, 'C', False, aligned=True), int64, int64, int64)",
        ],
    },
}
