"""The package's shape: no import circles, no module reaching into another's private names.

Read from the source with ``ast`` (nothing is imported), over every module in ``src/sslcombo``
but the generated protobuf code. Every import counts, also one inside a function: a lazy import
is still a dependency, it only hides the circle until run time.

- Modules: the graph "module -> module it imports" has no circle.
- Packages: the graph between the top-level parts (``sslcombo.runner``, ``sslcombo.world``,
  ``sslcombo.scenario``...) has no circle either, so ``runner`` and ``experiments`` (or ``world``
  and ``motion``) cannot lean on each other through different modules.
- Errors: the package raises its own error types (``sslcombo.errors``), never a bare
  ``ValueError`` or ``TypeError``; only ``SystemExit`` (command lines), ``NotImplementedError``
  (abstract methods) and ``AssertionError`` (a broken invariant of our own code) are built-ins.
- Private names: a ``_name`` belongs to its module. No ``from x import _name`` from another
  module, no ``module._name``, and no ``obj._name`` unless this module defines ``_name`` itself
  (a method, a field or a ``self._name``), which is how an object of another module's class
  would be reached into. A private *module* (``motion._kernels``) is private to its package:
  only modules inside that package import it.
"""

from __future__ import annotations

import ast
import builtins
from dataclasses import dataclass
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "sslcombo"
#: ``obj._name`` accesses that are not reaching into our code (the standard library's public API)
PUBLIC_UNDERSCORE = frozenset({"_replace", "_asdict", "_fields", "_make"})
#: built-in exceptions the package may raise (see the module docstring)
BUILTIN_RAISES = frozenset({"SystemExit", "NotImplementedError", "AssertionError"})


@dataclass(frozen=True, slots=True)
class Module:
    name: str  #: dotted name, e.g. "sslcombo.runner.episode"
    path: Path
    is_package: bool
    tree: ast.Module

    @property
    def package(self) -> str:
        """The package whose relative imports this module's ``.`` means."""
        return self.name if self.is_package else self.name.rpartition(".")[0]


def _modules() -> dict[str, Module]:
    found = {}
    for p in sorted((SRC / PACKAGE).rglob("*.py")):
        if p.name.endswith("_pb2.py") or p.name.endswith("_pb2_grpc.py"):
            continue
        parts = list(p.relative_to(SRC).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        name = ".".join(parts[:-1] if is_package else parts)
        found[name] = Module(name, p, is_package, ast.parse(p.read_text(encoding="utf-8"), str(p)))
    return found


MODULES = _modules()


def _absolute(mod: Module, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    base = mod.package
    for _ in range(node.level - 1):
        base = base.rpartition(".")[0]
    return f"{base}.{node.module}" if node.module else base


def _known(name: str, modules: dict[str, Module]) -> str:
    """The module of ours that ``name`` (a module or a name inside one) resolves to."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name


def _imports(mod: Module, modules: dict[str, Module]):
    """(imported module of ours, imported name or None, line) for every import in ``mod``."""
    for node in ast.walk(mod.tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == PACKAGE:
                    yield _known(a.name, modules), None, node.lineno
        elif isinstance(node, ast.ImportFrom):
            target = _absolute(mod, node)
            if target.split(".")[0] != PACKAGE:
                continue
            for a in node.names:
                sub = f"{target}.{a.name}"
                yield (sub, None, node.lineno) if sub in modules else (_known(target, modules), a.name, node.lineno)


def _graph(key, modules: dict[str, Module]) -> dict[str, set[str]]:
    edges: dict[str, set[str]] = {}
    for mod in modules.values():
        for target, _name, _line in _imports(mod, modules):
            a, b = key(mod.name), key(target)
            if a != b:
                edges.setdefault(a, set()).add(b)
    return edges


def _circles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one node (Tarjan, iterative)."""
    index, low, on_stack, stack, out = {}, {}, set(), [], []
    counter = 0
    for root in sorted(edges):
        if root in index:
            continue
        work = [(root, iter(sorted(edges.get(root, ()))))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = counter
                    counter += 1
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(edges.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                comp = []
                while True:
                    n = stack.pop()
                    on_stack.discard(n)
                    comp.append(n)
                    if n == node:
                        break
                if len(comp) > 1:
                    out.append(sorted(comp))
    return out


def _top(name: str) -> str:
    return ".".join(name.split(".")[:2])


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _defined_names(tree: ast.AST) -> set[str]:
    """Every name a module binds: functions, classes, variables, fields, arguments, attributes."""
    names = set()
    for n in ast.walk(tree):
        if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(n.name)
        elif isinstance(n, ast.Name) and isinstance(n.ctx, ast.Store):
            names.add(n.id)
        elif isinstance(n, ast.Attribute) and isinstance(n.ctx, ast.Store):
            names.add(n.attr)
        elif isinstance(n, ast.arg):
            names.add(n.arg)
    return names


def _module_aliases(mod: Module, modules: dict[str, Module]) -> set[str]:
    """Local names that ``mod`` binds to modules of ours (``import x.y as m``, ``from x import m``)."""
    aliases = set()
    for node in ast.walk(mod.tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == PACKAGE:
                    aliases.add(a.asname or a.name.split(".")[0])
        elif isinstance(node, ast.ImportFrom):
            target = _absolute(mod, node)
            for a in node.names:
                if f"{target}.{a.name}" in modules:
                    aliases.add(a.asname or a.name)
    return aliases


def private_uses(modules: dict[str, Module]) -> list[str]:
    """Every use of another module's private name in ``modules``, as "path:line: what"."""
    found = []
    for mod in modules.values():
        rel = mod.path.relative_to(SRC)
        for target, name, line in _imports(mod, modules):
            private_module = next((p for p in target.split(".") if _private(p)), None)
            if private_module is not None:
                owner = target[:target.index(private_module) - 1]
                if not (mod.name == owner or mod.name.startswith(owner + ".")):
                    found.append(f"{rel}:{line}: imports {target}, private to {owner}")
            if name is not None and _private(name) and target != mod.name:
                found.append(f"{rel}:{line}: from {target} import {name}")
        aliases = _module_aliases(mod, modules)
        defined = _defined_names(mod.tree)
        for node in ast.walk(mod.tree):
            if not (isinstance(node, ast.Attribute) and _private(node.attr)):
                continue
            owner = node.value
            if isinstance(owner, ast.Name) and owner.id in ("self", "cls"):
                continue
            if isinstance(owner, ast.Name) and owner.id in aliases:
                found.append(f"{rel}:{node.lineno}: {ast.unparse(node)} (a private name of module {owner.id})")
            elif node.attr not in defined and node.attr not in PUBLIC_UNDERSCORE:
                found.append(f"{rel}:{node.lineno}: {ast.unparse(node)} (an attribute private to another module)")
    return found


def test_the_scan_sees_the_package():
    assert len(MODULES) > 100
    assert "sslcombo.runner.episode" in MODULES and "sslcombo.scenario" in MODULES
    assert "sslcombo.scenario" in _graph(lambda name: name, MODULES)["sslcombo.runner.episode"]


def test_no_import_circle_between_modules():
    assert _circles(_graph(lambda name: name, MODULES)) == []


def test_no_import_circle_between_packages():
    circles = _circles(_graph(_top, MODULES))
    why = {}
    for mod in MODULES.values():
        for target, _name, line in _imports(mod, MODULES):
            why.setdefault((_top(mod.name), _top(target)), f"{mod.name}:{line} -> {target}")
    detail = [[why[(a, b)] for a in c for b in c if (a, b) in why] for c in circles]
    assert circles == [], detail


def test_no_use_of_another_modules_private_names():
    assert private_uses(MODULES) == []


def builtin_raises(modules: dict[str, Module]) -> list[str]:
    """Every ``raise`` of a built-in exception type outside ``BUILTIN_RAISES``, as "path:line: name"."""
    found = []
    for mod in modules.values():
        for node in ast.walk(mod.tree):
            if isinstance(node, ast.Raise) and node.exc is not None:
                exc = node.exc.func if isinstance(node.exc, ast.Call) else node.exc
                if (isinstance(exc, ast.Name) and isinstance(getattr(builtins, exc.id, None), type)
                        and exc.id not in BUILTIN_RAISES):
                    found.append(f"{mod.path.relative_to(SRC)}:{node.lineno}: {exc.id}")
    return found


def test_the_package_raises_its_own_error_types():
    assert builtin_raises(MODULES) == []


def _probe(sources: dict[str, str]) -> dict[str, Module]:
    return {name: Module(name, SRC / (name.replace(".", "/") + ".py"), False, ast.parse(text))
            for name, text in sources.items()}


def test_the_checks_catch_what_they_are_for():
    assert _circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _circles({"a": {"b"}, "b": set()}) == []
    mods = _probe({
        "sslcombo.p.a": "def _helper(): pass\nclass A:\n    def __init__(self):\n        self._n = 0\n"
                        "def same(other: A):\n    return other._n + len(self._x)\n",
        "sslcombo.p._k": "X = 1\n",
        "sslcombo.p.b": "from . import _k\nfrom .a import _helper\nfrom . import a\nimport sslcombo.p.a as m\n"
                        "a._helper()\nm._helper()\nobj._n\nt._replace()\n",
        "sslcombo.q.c": "from ..p import _k\nfrom ..p import b\n",
        "sslcombo.q.d": "from ..p import a\nfrom ..q import c\n",
    })
    uses = sorted(u.split(": ", 1)[1] for u in private_uses(mods))
    assert uses == sorted(["from sslcombo.p.a import _helper", "a._helper (a private name of module a)",
                    "m._helper (a private name of module m)", "obj._n (an attribute private to another module)",
                    "imports sslcombo.p._k, private to sslcombo.p"])
    assert _circles(_graph(_top, mods)) == []
    raising = _probe({"sslcombo.r": "def f(x):\n    if x:\n        raise ValueError(x)\n    raise NotImplementedError\n"
                                    "def g():\n    raise ConfigError('x')\n"})
    assert [r.split(": ", 1)[1] for r in builtin_raises(raising)] == ["ValueError"]
    mods["sslcombo.p.e"] = _probe({"sslcombo.p.e": "from ..q import d\n"})["sslcombo.p.e"]
    assert _circles(_graph(_top, mods)) == [["sslcombo.p", "sslcombo.q"]]
