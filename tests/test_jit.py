"""The numba options of the kernel (``delvor.kernel._jit``): no reference counting in the functions that do
not allocate, and the helpers on the insertion path inlined.

numba's reference counting is visible in the generated LLVM IR as calls of ``NRT_incref`` and
``NRT_decref``; a kernel function compiled with delvor's options must contain none in its own body (its
callees that allocate, such as the exact predicates' fallbacks, keep theirs). The functions are compiled
afresh here, without the cache, from their Python source and their options.
"""

from __future__ import annotations

import re

import numba
import numpy as np
import pytest

from delvor.kernel import constrain, insert, locate, predicates, refine, sizing_kernel, topology
from delvor.kernel._jit import python_callable


def _own_body(ir: str, name: str) -> str:
    """The body of the compiled function ``name`` (numba mangles it as ``_ZN6delvor...<len><name>B...``, its
    Python wrapper as ``_ZN7cpython...``) in a module's LLVM IR."""
    tag = f"{len(name)}{name}B"
    blocks = re.findall(r"^define [^\n]*?@(_ZN6delvor[^(\s]*)\([^\n]*\n(.*?)^}", ir, flags=re.DOTALL | re.MULTILINE)
    own = [body for mangled, body in blocks if tag in mangled]
    assert own, f"no definition of {name} in the IR"
    return "\n".join(own)


def _fresh(dispatcher):
    """The same function compiled by a new dispatcher with the same options, without the cache (and with a
    Python entry point, which the internal helpers do not have)."""
    return python_callable(dispatcher)


def _mesh_arrays():
    P = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    T = np.array([[0, 1, 2], [1, 3, 2]], dtype=np.int64)
    N = np.array([[-1, 1, -1], [-1, -1, 0]], dtype=np.int64)
    C = np.zeros((2, 3), dtype=np.uint8)
    return P, T, N, C


@pytest.mark.parametrize("dispatcher", [locate.walk, insert.remeshing_block], ids=lambda d: d.__name__)
def test_non_allocating_kernel_has_no_reference_counting(dispatcher):
    assert dispatcher.targetoptions["_nrt"] is False
    fresh = _fresh(dispatcher)
    P, T, N, C = _mesh_arrays()
    if dispatcher is locate.walk:
        t, code = fresh(P, T, N, C, np.int64(0), 0.9, 0.9, np.int64(10), np.bool_(False))
        assert (t, code) == (1, 0)
        name = "walk"
    else:
        MARK = np.zeros(2, dtype=np.int64)
        BLK = np.zeros(10, dtype=np.int64)
        cnt = np.zeros(8, dtype=np.int64)
        n = fresh(P, T, N, C, MARK, BLK, cnt, np.int64(0), 0.5, 0.45, np.int64(8))
        assert n == 2  # (0.5, 0.45) lies in the common circumcircle of both triangles
        name = "remeshing_block"
    body = _own_body(fresh.inspect_llvm(fresh.signatures[0]), name)
    assert "NRT_incref" not in body and "NRT_decref" not in body


def test_exact_predicate_stages_are_called_by_name_not_compiled_into_each_kernel():
    """The exact stages are C functions called by symbol: a kernel that uses ``orient2d`` links only the
    filter. numba would otherwise copy the expansion arithmetic into every such kernel."""
    fresh = _fresh(locate.walk)
    P, T, N, C = _mesh_arrays()
    # collinear with a side: the filter cannot decide, the exact stage answers
    assert fresh(P, T, N, C, np.int64(0), 0.5, 0.0, np.int64(10), np.bool_(False)) == (0, 0)
    ir = fresh.inspect_llvm(fresh.signatures[0])
    assert re.search(r"^declare [^\n]*@delvor_orient2d_exact\(", ir, flags=re.MULTILINE)
    defined = re.findall(r"^define [^\n]*?@([^(\s]*)\(", ir, flags=re.MULTILINE)
    assert not [f for f in defined if "_orient2d_exact" in f or "_mul_acc" in f or "_two_diff" in f], defined


def test_allocating_kernels_keep_reference_counting():
    for dispatcher in (locate.hilbert_keys, locate.spatial_renumber, predicates._orient2d_exact):
        assert dispatcher.targetoptions["_nrt"] is True, dispatcher.__name__


def test_insertion_helpers_are_inlined():
    for dispatcher in (refine.try_node, sizing_kernel.target_size, constrain.is_locally_delaunay, topology.flip):
        assert dispatcher.targetoptions.get("inline") == "always", dispatcher.__name__


def test_internal_helpers_refuse_a_call_from_python():
    """Compiled without a Python entry point: a call from Python would jump into nothing, so it raises."""
    P, T, N, C = _mesh_arrays()
    args = (P, T, N, C, np.int64(0), 0.9, 0.9, np.int64(10), np.bool_(False))
    assert locate.walk.targetoptions["no_cpython_wrapper"] is True
    locate.walk.compile(tuple(numba.typeof(a) for a in args))  # compiled, as when a kernel calls it
    with pytest.raises(TypeError, match="called from compiled kernels only"):
        locate.walk(*args)
    assert python_callable(locate.walk)(*args) == (1, 0)


def test_no_function_without_reference_counting_holds_an_array_made_by_an_allocating_one():
    """A function compiled without reference counting that received an array from an allocating callee
    would never free it. Only the exact predicates' fallbacks (which return floats) may be called from one."""
    import ast
    from pathlib import Path

    import delvor

    scalar_results = {"_orient2d_exact", "_incircle_exact"}
    root = Path(delvor.__file__).parent
    sources = [*sorted((root / "kernel").glob("*.py")), *sorted((root / "cad").glob("_*.py"))]
    functions = {}
    for path in sources:
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.FunctionDef):
                decorators = [ast.unparse(d) for d in node.decorator_list]
                if any(d.startswith("jit") for d in decorators):
                    functions[node.name] = (path.name, node, any("allocates=True" in d for d in decorators))
    allocating = {name for name, (_, _, alloc) in functions.items() if alloc}
    assert {"hilbert_keys", "spatial_renumber", "_orient2d_exact"} <= allocating
    offending = []
    for name, (file, node, alloc) in functions.items():
        if alloc:
            continue
        for sub in ast.walk(node):
            if isinstance(sub, ast.Call):
                callee = sub.func.attr if isinstance(sub.func, ast.Attribute) else getattr(sub.func, "id", None)
                if callee in allocating and callee not in scalar_results:
                    offending.append(f"{file}:{name} calls {callee}")
    assert offending == []


def test_the_refinement_sweep_asks_for_the_rows_it_will_pop():
    """``prefetch_row`` puts LLVM's prefetch instruction into a kernel and changes nothing else (every mesh
    test checks that the meshes stay what they were), or is left out with an LLVM older than the one it
    was measured with; the refinement sweep calls it."""
    import llvmlite.binding

    from delvor.kernel import prefetch

    @numba.njit(nogil=True)
    def gather(P, T, order):
        s = 0.0
        for k in range(order.shape[0]):
            if k + 4 < order.shape[0]:
                prefetch.prefetch_row(T, order[k + 4])
                prefetch.prefetch_row(P, T[order[k + 4], 1])
            s += P[T[order[k], 0], 0]
        return s

    rng = np.random.default_rng(3)
    P = rng.random((500, 2))
    T = rng.integers(0, 500, (800, 6)).astype(np.int32)[:, :3]  # a KLM-like view of (n, 6) rows
    order = rng.integers(0, 800, 300).astype(np.int32)
    assert gather(P, T, order) == sum(P[T[k, 0], 0] for k in order)
    asm = gather.inspect_asm(gather.signatures[0])
    if llvmlite.binding.llvm_version_info >= (20,):
        assert prefetch._INTRINSIC == "llvm.prefetch.p0"
        assert re.search(r"\bprefetcht0\b", asm), "no prefetch instruction"
    else:
        assert prefetch._INTRINSIC is None
    assert "prefetch_row" in refine.refine.py_func.__code__.co_names


def test_no_compiled_callee_is_given_an_integer_constant_and_something_else_at_one_argument():
    """numba types an integer constant passed from compiled code as a literal (``Literal[int](16)``), so a
    callee called with ``16`` at one place and ``8`` (or a variable) at another is compiled twice, and both
    copies are linked into the caller (``delvor.kernel._jit``: such values go as ``np.int64(...)``). Checked
    on the sources: for every compiled function that is not inlined, the arguments at each position over
    all its call sites from compiled code are either one and the same constant or no constant at all."""
    import ast
    import operator
    from pathlib import Path

    import delvor

    root = Path(delvor.__file__).parent
    sources = [*sorted((root / "kernel").glob("*.py")), *sorted((root / "cad").glob("_*.py"))]
    functions, constants = {}, {}
    trees = []
    for path in sources:
        tree = ast.parse(path.read_text())
        trees.append((path.name, tree))
        for node in tree.body:
            if isinstance(node, ast.FunctionDef):
                decorators = [ast.unparse(d) for d in node.decorator_list]
                if any(d.startswith("jit") for d in decorators):
                    functions[node.name] = not any("inline=" in d and "always" in d for d in decorators)
            elif isinstance(node, ast.Assign) and type(getattr(node.value, "value", None)) is int:
                for t in node.targets:
                    if isinstance(t, ast.Name):
                        constants[t.id] = node.value.value

    def constant(expr):
        """The integer an argument expression always has (a literal, a module constant, arithmetic of
        them), or None."""
        if isinstance(expr, ast.Constant) and type(expr.value) is int:
            return expr.value
        if isinstance(expr, ast.Name) and expr.id in constants:
            return constants[expr.id]
        if isinstance(expr, ast.BinOp):
            a, b = constant(expr.left), constant(expr.right)
            ops = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul}
            ops[ast.FloorDiv] = operator.floordiv
            if a is not None and b is not None and type(expr.op) in ops:
                return ops[type(expr.op)](a, b)
        return None

    seen: dict[tuple[str, int], set] = {}
    where: dict[tuple[str, int], list] = {}
    for file, tree in trees:
        for node in tree.body:
            if not (isinstance(node, ast.FunctionDef) and node.name in functions):
                continue
            for sub in ast.walk(node):
                if not isinstance(sub, ast.Call):
                    continue
                func = sub.func
                callee = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
                if not functions.get(callee):
                    continue
                for k, arg in enumerate(sub.args):
                    value = constant(arg)
                    kind = ("constant", value) if value is not None else "variable"
                    seen.setdefault((callee, k), set()).add(kind)
                    where.setdefault((callee, k), []).append(f"{file}:{node.name}")
    twice = {key: sorted(map(str, kinds)) for key, kinds in seen.items()
             if len(kinds) > 1 and any(kind != "variable" for kind in kinds)}
    assert twice == {}, {key: (kinds, where[key]) for key, kinds in twice.items()}
    assert ("_queued", 2) in seen  # the check sees the refinement sweep's calls
