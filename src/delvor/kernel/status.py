"""Status codes of the kernel's entry points and the slots of its statistics array, as plain integers.

A module without numba, so that the Python layer can name them without importing the compiled kernel
(``import delvor`` imports neither numba nor a kernel module; the first mesh does).
"""

from __future__ import annotations

# Status codes shared by the kernel entry points (turned into typed errors by the Python layer).
OK = 0
FULL_POINTS = 1  # point arrays need more capacity
FULL_TRIANGLES = 2  # triangle arrays need more capacity
MAX_POINTS = 3  # the max_points guard was reached
WALK_FAILED = 4  # point location did not terminate within its bound
CHAIN_FAILED = 5  # the boundary chain did not close within its bound
RECOVER_FAILED = 6  # a boundary segment could not be recovered
OUTSIDE = 7  # a point lies outside the triangulation
ROTATE_FAILED = 8  # rotation around a node did not close
FLIP_FAILED = 9  # flip loop exceeded its bound
DUPLICATE = 10  # a point coincides with an existing node
INVALID_STATE = 11  # an inconsistency was detected

# refinement statistics (the RS array of ``refine.refine``)
RS_TESTED = 0
RS_INSERTED = 1
RS_REJECT_LOCATION = 2
RS_REJECT_SPACING = 3
RS_REJECT_SHAPE = 4
RS_REJECT_STAR = 5
RS_SIZE = 8
