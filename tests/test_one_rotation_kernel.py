"""One rotation kernel (issue 21): quaternion -> matrix, the quaternion product, skew and
Rodrigues are written once, in :mod:`kinematics.rotations`, which is also the one place that
reorders quaternion components between (w, x, y, z) and scipy's / glTF's (x, y, z, w).

The issue found quaternion -> matrix four times, the product three times, skew and Rodrigues
twice each and ``dynamics`` reordering components by hand in four places. This test parses every
module and fails on a new definition of one of those kernels, or a hand-written component
reorder, outside ``kinematics/rotations.py``.
"""

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("kinematics", "figures", "face", "dynamics", "kinetoscope")
HOME = "kinematics/rotations.py"
KERNEL_NAME = re.compile(r"skew|rodrigues|quat_?mul|qmul|hamilton|matrix_from_(?:quat|wxyz|xyzw)|quat_?to_?mat"
                         r"|wxyz_?to|xyzw_?to|to_?xyzw|to_?wxyz", re.IGNORECASE)
REORDERS = ([1, 2, 3, 0], [3, 0, 1, 2])

#: Definitions left elsewhere, each with why; nothing may be added here.
KNOWN = {
    # a one-line wrapper: matrix_from_quat(quat_normalize(q)) for quaternions of any norm
    ("kinematics/ik/model.py", "matrix_from_wxyz"),
    # the whole-body controller's cross-product matrices, written out for (K, 3) and (3,):
    # kinematics.rotations.skew does both; dynamics/ is another work item's this session
    ("dynamics/wbc/controller.py", "skew_rows"),
    ("dynamics/wbc/controller.py", "skew3"),
}


def _modules():
    for pkg in PACKAGES:
        for p in sorted((ROOT / pkg).rglob("*.py")):
            yield p.relative_to(ROOT).as_posix(), ast.parse(p.read_text(encoding="utf-8"))


def _literal_list(node):
    if isinstance(node, ast.List) and all(isinstance(e, ast.Constant) for e in node.elts):
        return [e.value for e in node.elts]
    return None


def test_no_rotation_kernel_defined_outside_kinematics_rotations():
    found = set()
    for rel, tree in _modules():
        if rel == HOME:
            continue
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and KERNEL_NAME.search(node.name):
                found.add((rel, node.name))
    assert found <= KNOWN, sorted(found - KNOWN)
    assert KNOWN <= found, f"gone, remove from KNOWN: {sorted(KNOWN - found)}"


def test_no_quaternion_component_reorder_outside_kinematics_rotations():
    found = []
    for rel, tree in _modules():
        if rel == HOME:
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.Subscript):
                idx = node.slice
                parts = idx.elts if isinstance(idx, ast.Tuple) else [idx]
                if any(_literal_list(p) in REORDERS for p in parts):
                    found.append(f"{rel}:{node.lineno}")
    assert not found, "use kinematics.rotations' wxyz <-> xyzw boundary: " + ", ".join(found)


def test_the_home_has_each_kernel_once():
    tree = ast.parse((ROOT / HOME).read_text(encoding="utf-8"))
    names = [n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef)]
    for kernel in ("matrix_from_quat", "quat_multiply", "skew"):
        assert names.count(kernel) == 1, kernel
