"""Only the kernel (``pvcurveinsert/core/trimesh.py``) writes the mesh tables.

An AST scan of every module of the package: outside the kernel, no statement
may assign to a table attribute (``mesh.cons = ...``), assign or delete an
item of one (``mesh.twin[e] = f``, also through a local alias such as
``twin = mesh.twin`` or a parameter named like a table), augment one
(``cons[e] |= CURVE``) or call a mutating list method on one
(``mesh.free.append(t)``).  Stages change the mesh by calling the kernel's
operations, which is where the constrained-edge rule lives.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from pvcurveinsert.core.trimesh import TABLES

PKG = Path(__file__).resolve().parents[1] / "pvcurveinsert"
KERNEL = {PKG / "core" / "trimesh.py"}
_MUTATORS = {"append", "extend", "insert", "pop", "remove", "clear", "sort", "reverse"}
_MUTATORS |= {"__setitem__", "__delitem__", "__iadd__", "fill", "put", "itemset"}


def _aliases(tree: ast.AST) -> set[str]:
    """Names bound, anywhere in the module, to a table attribute (``tv = mesh.tv``)."""
    names = set(TABLES)  # a parameter or local named like a table counts as one
    for node in ast.walk(tree):
        if not isinstance(node, ast.Assign):
            continue
        for target in node.targets:
            pairs = [(target, node.value)]
            if isinstance(target, ast.Tuple) and isinstance(node.value, ast.Tuple):
                pairs = list(zip(target.elts, node.value.elts, strict=False))
            for t, v in pairs:
                if isinstance(t, ast.Name) and _is_table(v, set()):
                    names.add(t.id)
    return names


def _is_table(node: ast.AST, aliases: set[str]) -> bool:
    """True for ``x.<table>`` (any x) or an alias name."""
    if isinstance(node, ast.Attribute):
        return node.attr in TABLES
    return isinstance(node, ast.Name) and node.id in aliases


def _written_base(target: ast.AST, aliases: set[str]) -> bool:
    """True when an assignment target writes into a table."""
    if isinstance(target, ast.Tuple | ast.List):
        return any(_written_base(t, aliases) for t in target.elts)
    if isinstance(target, ast.Starred):
        return _written_base(target.value, aliases)
    if isinstance(target, ast.Attribute):
        # Binding one's own attribute (``self.px = mesh.px``) writes nothing.
        own = isinstance(target.value, ast.Name) and target.value.id == "self"
        return target.attr in TABLES and not own
    if isinstance(target, ast.Subscript):
        base = target.value
        while isinstance(base, ast.Subscript):
            base = base.value
        return _is_table(base, aliases)
    return False


def table_writes(source: str) -> list[tuple[int, str]]:
    """(line, statement) of every write into a mesh table in ``source``."""
    tree = ast.parse(source)
    aliases = _aliases(tree)
    found = []
    for node in ast.walk(tree):
        targets: list[ast.AST] = []
        if isinstance(node, ast.Assign):
            targets = node.targets
        elif isinstance(node, ast.AugAssign | ast.AnnAssign):
            targets = [node.target]
        elif isinstance(node, ast.Delete):
            targets = node.targets
        elif isinstance(node, ast.For | ast.comprehension):
            targets = [node.target]
        if any(_written_base(t, aliases) for t in targets):
            found.append((node.lineno if hasattr(node, "lineno") else 0, ast.unparse(node)))
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and node.func.attr in _MUTATORS
            and _is_table(node.func.value, aliases)
        ):
            found.append((node.lineno, ast.unparse(node)))
    return found


def _modules() -> list[Path]:
    return sorted(p for p in PKG.rglob("*.py") if p not in KERNEL)


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(PKG)))
def test_only_the_kernel_writes_the_tables(path):
    writes = table_writes(path.read_text())
    assert not writes, f"{path.name} writes mesh tables: " + "; ".join(
        f"line {n}: {s.splitlines()[0]}" for n, s in writes
    )


@pytest.mark.parametrize(
    "source",
    [
        "def f(mesh):\n    mesh.twin[3] = 4\n",
        "def f(mesh):\n    twin, cons = mesh.twin, mesh.cons\n    cons[2] |= 1\n",
        "def f(mesh):\n    c = mesh.cons\n    c[2] = 1\n",
        "def f(mesh):\n    mesh.free.append(3)\n",
        "def f(mesh):\n    mesh.free += [3]\n",
        "def f(mesh):\n    mesh.cons = [0]\n",
        "def f(px, py, v):\n    px[v], py[v] = 1.0, 2.0\n",
        "def f(mesh):\n    del mesh.tv[0:3]\n",
    ],
)
def test_the_scan_sees_each_kind_of_write(source):
    assert table_writes(source)


@pytest.mark.parametrize(
    "source",
    [
        "def f(mesh):\n    twin = mesh.twin\n    return twin[3] + mesh.cons[2]\n",
        "class A:\n    def __init__(self, mesh):\n        self.px = mesh.px\n",
        "def f(mesh):\n    out = []\n    out.append(mesh.tv[0])\n    return out\n",
    ],
)
def test_the_scan_lets_reads_pass(source):
    assert not table_writes(source)


def test_the_kernel_itself_is_seen_writing():
    """The scan would catch the kernel's own writes, were it not exempt."""
    assert len(table_writes((PKG / "core" / "trimesh.py").read_text())) > 20
