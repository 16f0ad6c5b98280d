"""The shape of the code, checked by parsing every module's imports with ``ast``:

* imports go one way between packages: kinematics -> figures / face -> dynamics -> kinetoscope
  (figures and face never import each other);
* no import cycles between modules (a lazy import inside a function counts: it only hides one);
* no module imports another module's private (underscore) names;
* no adapter layer that swallows an import failure, and no test that turns the project's own
  breakage into a skip.
"""

import ast
import functools
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("kinematics", "figures", "face", "dynamics", "kinetoscope")
#: What each package may import from the project (besides itself).
ALLOWED = {
    "kinematics": set(),
    "figures": {"kinematics"},
    "face": {"kinematics"},
    "dynamics": {"kinematics", "figures"},
    "kinetoscope": {"kinematics", "figures", "face", "dynamics"},
}
#: Private names imported across modules; nothing may be added here (the last one,
#: figures.geometry's segment_arrays, is public now).
KNOWN_PRIVATE: set = set()


def _modules():
    out = {}
    for pkg in PACKAGES:
        for p in sorted((ROOT / pkg).rglob("*.py")):
            parts = list(p.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = p
    return out


MODULES = _modules()


@functools.cache
def _statements(path: Path) -> tuple:
    """Every statement of the module, nested ones too (in functions, classes, if / try / with /
    for bodies and handlers), parsed once. Imports and try blocks are statements, so the checks
    below need not visit the expressions (most of a tree's nodes: ast.walk took seconds)."""
    out, todo = [], list(ast.parse(path.read_text(encoding="utf-8")).body)
    while todo:
        node = todo.pop()
        out.append(node)
        for field in ("body", "orelse", "finalbody", "handlers", "cases"):
            # handlers and match cases hold statement bodies as well
            todo.extend(getattr(node, field, ()))
    return tuple(out)


@functools.cache
def _imports(name: str) -> tuple:
    """(line, imported module, names) of every import in module ``name``, relative ones resolved."""
    return tuple(_walk_imports(name))


def _walk_imports(name: str):
    path = MODULES[name]
    is_pkg = path.name == "__init__.py"
    for node in _statements(path):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name, ()
        elif isinstance(node, ast.ImportFrom) and node.module != "__future__":
            if node.level:
                base = name.split(".")
                base = base[:len(base) - node.level + (1 if is_pkg else 0)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            yield node.lineno, mod, tuple(a.name for a in node.names)


def _targets(name: str):
    """Project modules ``name`` imports (a ``from pkg import mod`` names the module)."""
    for line, mod, names in _imports(name):
        cands = [f"{mod}.{n}" for n in names if f"{mod}.{n}" in MODULES] or [mod]
        for c in cands:
            while c and c not in MODULES:
                c = c.rpartition(".")[0]
            if c and c != name:
                yield line, c


def test_the_walk_sees_the_project():
    assert len(MODULES) > 80 and "kinematics.ik.solvers" in MODULES and "kinetoscope.scene" in MODULES


def test_imports_go_one_way_between_packages():
    bad = []
    for name in MODULES:
        pkg = name.split(".")[0]
        for line, target in _targets(name):
            other = target.split(".")[0]
            if other != pkg and other not in ALLOWED[pkg]:
                bad.append(f"{MODULES[name].relative_to(ROOT)}:{line}: {pkg} imports {target}")
    assert not bad, "imports against the layering:\n" + "\n".join(bad)


def test_no_import_cycles():
    graph = {m: {t for _, t in _targets(m)} for m in MODULES}
    index, low, stack, on, cycles = {}, {}, [], set(), []

    def visit(v):   # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for m in MODULES:
        if m not in index:
            visit(m)
    assert not cycles, f"import cycles: {cycles}"


def test_no_private_names_imported_across_modules():
    found = set()
    for name in MODULES:
        for _, mod, names in _imports(name):
            for n in names:
                if n.startswith("_") and mod.split(".")[0] in PACKAGES:
                    found.add((name, mod, n))
    assert found <= KNOWN_PRIVATE, sorted(found - KNOWN_PRIVATE)


def test_no_adapter_layer_swallows_imports():
    assert not (ROOT / "kinetoscope" / "parts.py").exists()
    for path in MODULES.values():
        for node in _statements(path):
            if isinstance(node, ast.Try) and any(isinstance(s, (ast.Import, ast.ImportFrom)) for s in node.body):
                for h in node.handlers:
                    # an import guarded by a catch-all hides a broken sibling
                    assert h.type is not None and not (isinstance(h.type, ast.Name) and h.type.id in
                                                       ("Exception", "BaseException")), \
                        f"{path.relative_to(ROOT)}:{node.lineno}: an import failure is swallowed"


@pytest.mark.parametrize("path", sorted((ROOT / "tests").rglob("test_*.py")), ids=lambda p: p.name)
def test_tests_do_not_skip_on_the_project_itself(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
                and node.func.attr == "importorskip" and node.args
                and isinstance(node.args[0], ast.Constant)):
            assert str(node.args[0].value).split(".")[0] not in PACKAGES + ("mujoco",), \
                f"{path.name}:{node.lineno}: importorskip of the project's own {node.args[0].value}"
        if isinstance(node, ast.ExceptHandler) and (node.type is None or (
                isinstance(node.type, ast.Name) and node.type.id in ("Exception", "BaseException"))):
            skips = [c for c in ast.walk(node) if isinstance(c, ast.Call)
                     and isinstance(c.func, ast.Attribute) and c.func.attr == "skip"]
            assert not skips, f"{path.name}:{node.lineno}: a failure turned into a skip"
