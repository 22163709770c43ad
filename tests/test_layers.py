"""The imports between ibjps modules point one way and form no cycle.

Every ``import`` / ``from ... import`` of an ibjps module is read with ``ast``, wherever it is: at the top,
inside functions and classes, under ``if TYPE_CHECKING`` or ``try`` (a lazy import of ibjps is still a
dependency). Lazy imports of optional third-party packages are not looked at. An edge goes to the module
named, or to the submodule for ``from package import submodule``; the parent packages Python imports on the
way are not edges (else everything would depend on ``ibjps/__init__``).

Layers, low to high; a module may import its own layer and those below:

0. ``ibjps.errors``, ``ibjps._version``, ``ibjps._numba_cache``
1. ``ibjps.grid`` (formats, bundled data)
2. ``ibjps.search`` (the compiled search; imports nothing of ``path``)
3. ``ibjps.path`` (line of sight, pruning, smoothing, metrics, validity; imports nothing of ``search``)
4. ``ibjps.planner`` and ``ibjps.result`` (a query = search + path: ``PlanResult`` reports both)
5. ``ibjps.local``
6. ``ibjps.sim``
7. ``ibjps.integrations``, ``ibjps.experiments``, ``ibjps.viz``, ``ibjps.ros`` (and ``ibjps.ros1``)
8. ``ibjps.cli`` (and ``ibjps.__main__``)

Checked against the code: ``path`` and ``search`` do not import each other (``PlanResult``, which needs
both, moved from ``search/result.py`` to ``ibjps/result.py``); ``grid`` registers the bag loader of the ros
layer instead of importing it. ``search`` sits below ``path`` as the issue's order has it, though neither
needs the other today. The two facades ``ibjps/__init__.py`` and ``ibjps/maps.py`` may import whatever they
expose; a module importing a facade is placed as high as the highest module the facade imports (importing
``ibjps`` pulls in the ros layer's bag loader).

Imports of ibjps inside functions are listed too: each belongs at the top of its file unless it is in
``LAZY_IBJPS_IMPORTS`` with the reason it stays lazy (today: the CLI's subcommands, whose implementations
load scipy or multiprocessing, so that ``ibjps --help`` does not).
"""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"

LAYERS = (
    ("errors", "_version", "_numba_cache"),
    ("grid",),
    ("search",),
    ("path",),
    ("planner", "result"),
    ("local",),
    ("sim",),
    ("integrations", "experiments", "viz", "ros", "ros1"),
    ("cli", "__main__"),
)
#: modules allowed to import what they expose (their own layer is computed from what they import)
FACADES = ("ibjps", "ibjps.maps")
#: upward imports tolerated for now, as (importer, imported) -> why. Empty: the local and sim packages
#: (maintained separately) import nothing above them today. An entry here must name a real edge.
KNOWN_VIOLATIONS: dict[tuple[str, str], str] = {}


def module_files(root: Path, package: str = "ibjps") -> dict[str, Path]:
    """Module name -> file, for every ``.py`` under ``root/package`` (a package is its ``__init__``)."""
    out = {}
    for f in sorted((root / package).rglob("*.py")):
        parts = list(f.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = f
    return out


def _resolve(name: str, modules) -> str | None:
    """The module that ``import name`` runs last: ``name`` itself, or the closest enclosing module."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def _import_targets(node, module: str, is_pkg: bool, modules, package: str) -> list[str]:
    """The modules of ``package`` one ``import`` / ``from ... import`` statement of ``module`` names."""
    names = []
    if isinstance(node, ast.Import):
        names = [a.name for a in node.names]
    elif isinstance(node, ast.ImportFrom):
        base = node.module or ""
        if node.level:  # relative: from the module's package, one level up per extra dot
            anchor = module.split(".") if is_pkg else module.split(".")[:-1]
            anchor = anchor[:len(anchor) - (node.level - 1)]
            base = ".".join(anchor + ([base] if base else []))
        names = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
    out = []
    for name in names:
        if name.split(".")[0] != package:
            continue
        target = _resolve(name, modules)
        if target and target != module:
            out.append(target)
    return out


def imports_of(module: str, path: Path, modules, package: str = "ibjps") -> dict[str, int]:
    """The modules of ``package`` that ``module`` imports anywhere in its file -> first line number."""
    is_pkg = path.name == "__init__.py"
    out: dict[str, int] = {}
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        for target in _import_targets(node, module, is_pkg, modules, package):
            out.setdefault(target, node.lineno)
    return out


def function_imports(module: str, path: Path, modules, package: str = "ibjps") -> dict[str, int]:
    """The modules of ``package`` that ``module`` imports inside a function body -> first line number."""
    is_pkg = path.name == "__init__.py"
    out: dict[str, int] = {}
    for fn in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda):
            for node in ast.walk(fn):
                for target in _import_targets(node, module, is_pkg, modules, package):
                    out.setdefault(target, node.lineno)
    return out


def import_graph(root: Path = SRC, package: str = "ibjps") -> dict[str, dict[str, int]]:
    modules = module_files(root, package)
    return {m: imports_of(m, f, modules, package) for m, f in modules.items()}


def cycles(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    out = []
    counter = 0
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            v, children = work[-1]
            for w in children:
                if w not in graph:
                    continue
                if w not in index:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack.add(w)
                    work.append((w, iter(sorted(graph[w]))))
                    break
                if w in on_stack:
                    low[v] = min(low[v], index[w])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[v])
                if low[v] == index[v]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == v:
                            break
                    if len(comp) > 1:
                        out.append(sorted(comp))
    return out


def layer_of(module: str, graph, layers=LAYERS, facades=FACADES, package: str = "ibjps") -> int:
    if module in facades:
        below = [layer_of(t, graph, layers, facades, package) for t in graph.get(module, ()) if t not in facades]
        return max(below, default=0)
    top = module.split(".")[1] if module.count(".") else module
    for i, names in enumerate(layers):
        if top in names:
            return i
    raise LookupError(f"{module} is in no layer: add {package}.{top} to LAYERS in tests/test_layers.py")


def upward_imports(graph, layers=LAYERS, facades=FACADES, package: str = "ibjps") -> dict[tuple[str, str], str]:
    """(importer, imported) -> description, for every import from a lower layer into a higher one."""
    out = {}
    for a, targets in sorted(graph.items()):
        if a in facades:
            continue
        la = layer_of(a, graph, layers, facades, package)
        for b, line in sorted(targets.items()):
            lb = layer_of(b, graph, layers, facades, package)
            if lb > la:
                out[(a, b)] = f"{a} (layer {la}) imports {b} (layer {lb}) at line {line}"
    return out


# ----------------------------------------------------------------------------- the checks on ibjps
def test_every_module_is_in_a_layer():
    graph = import_graph()
    assert len(graph) > 50  # the walk found the package
    for m in graph:
        layer_of(m, graph)


def test_no_import_cycle():
    found = cycles(import_graph())
    assert not found, "import cycles: " + "; ".join(" <-> ".join(c) for c in found)


def test_no_import_from_a_lower_layer_into_a_higher_one():
    found = upward_imports(import_graph())
    new = {k: v for k, v in found.items() if k not in KNOWN_VIOLATIONS}
    assert not new, "upward imports:\n" + "\n".join(new.values())
    stale = set(KNOWN_VIOLATIONS) - set(found)
    assert not stale, f"KNOWN_VIOLATIONS lists imports that are gone (remove them): {sorted(stale)}"


# ----------------------------------------------------------------------------- imports inside functions
#: ibjps imports inside functions that stay there, as (importer, imported module) -> why. Every other import of
#: an ibjps module belongs at the top of the file (a lazy one hides the dependency and runs on every call). An
#: entry here must name a real in-function import. Lazy imports of third-party packages are not checked here;
#: where they stay lazy, the code says why (``# lazy: ...`` or a note at the top of the module).
_CLI_START_UP = "a subcommand's implementation loads scipy (ibjps.local, ibjps.sim); ibjps --help need not"
LAZY_IBJPS_IMPORTS: dict[tuple[str, str], str] = {
    ("ibjps.cli.bench_cmd", "ibjps.experiments.bench"): "its executors load multiprocessing and concurrent.futures, "
                                                        "~8 % of ibjps --help",
    ("ibjps.cli.paper_cmds", "ibjps.experiments.fig12"): _CLI_START_UP,
    ("ibjps.cli.paper_cmds", "ibjps.experiments.paper"): "its any-angle bound loads scipy.sparse; start-up",
    ("ibjps.cli.ros_cmd", "ibjps.ros.node"): _CLI_START_UP,
    ("ibjps.cli.params_cmd", "ibjps.local.params"): _CLI_START_UP,
    ("ibjps.cli.params_cmd", "ibjps.local.paramspec"): _CLI_START_UP,
    ("ibjps.cli.params_cmd", "ibjps.ros.node"): _CLI_START_UP,
    ("ibjps.cli.simulate_cmd", "ibjps.local.params"): _CLI_START_UP,
    ("ibjps.cli.simulate_cmd", "ibjps.integrations.irsim"): "IR-SIM is optional; and " + _CLI_START_UP,
    ("ibjps.cli.simulate_cmd", "ibjps.sim.runner"): _CLI_START_UP,
    ("ibjps.cli.simulate_cmd", "ibjps.sim.scenarios"): _CLI_START_UP,
    ("ibjps.cli.simulate_cmd", "ibjps.sim.suite"): _CLI_START_UP,
}


def test_no_ibjps_import_inside_a_function_without_a_reason():
    modules = module_files(SRC)
    found = {(m, t): line for m, f in modules.items() for t, line in function_imports(m, f, modules).items()}
    new = {k: v for k, v in found.items() if k not in LAZY_IBJPS_IMPORTS}
    assert not new, "ibjps imported inside a function (move it to the top of the file, or list it in " \
                    "LAZY_IBJPS_IMPORTS with the reason):\n" + "\n".join(f"{a} imports {b} at line {n}"
                                                                      for (a, b), n in sorted(new.items()))
    stale = set(LAZY_IBJPS_IMPORTS) - set(found)
    assert not stale, f"LAZY_IBJPS_IMPORTS lists imports that are gone (remove them): {sorted(stale)}"
    assert all(why.strip() for why in LAZY_IBJPS_IMPORTS.values())


# ----------------------------------------------------------------------------- the checker itself
def _package(tmp_path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        p = tmp_path / "pkg" / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return tmp_path


def test_checker_finds_lazy_cycles_and_upward_imports(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "from pkg.low import f\n",
        "low/__init__.py": "",
        "low/a.py": "def f():\n    from pkg.high import g  # lazy, still an edge\n    return g\n",
        "low/b.py": "from . import a\n",  # relative import of a sibling
        "high/__init__.py": "",
        "high/c.py": "import pkg.high.d as d\n",
        "high/d.py": "if True:\n    from pkg.high import c\n",
        "high/e.py": "from pkg.low.a import f\nimport numpy\n",
    })
    graph = import_graph(root, "pkg")
    assert graph["pkg.low.a"] == {"pkg.high": 2}
    assert graph["pkg.low.b"] == {"pkg.low.a": 1}
    assert graph["pkg.high.e"] == {"pkg.low.a": 1}
    assert cycles(graph) == [["pkg.high.c", "pkg.high.d"]]
    layers = (("low",), ("high",))
    assert list(upward_imports(graph, layers, ("pkg",), "pkg")) == [("pkg.low.a", "pkg.high")]
    # a module importing the facade is as high as what the facade imports
    assert layer_of("pkg", graph, layers, ("pkg",), "pkg") == 0


def test_checker_finds_imports_inside_functions(tmp_path):
    root = _package(tmp_path, {
        "__init__.py": "",
        "a.py": "import pkg.b\n\n\ndef f():\n    from . import c  # lazy\n    import numpy\n    return c\n",
        "b.py": "class K:\n    from pkg import c  # a class body runs at import: not lazy\n\n    def m(self):\n"
                "        if True:\n            import pkg.a\n",
        "c.py": "",
    })
    modules = module_files(root, "pkg")
    assert function_imports("pkg.a", modules["pkg.a"], modules, "pkg") == {"pkg.c": 5}
    assert function_imports("pkg.b", modules["pkg.b"], modules, "pkg") == {"pkg.a": 6}
    assert function_imports("pkg.c", modules["pkg.c"], modules, "pkg") == {}
