"""Imports point one way: the folder list is the architecture (see README).

Four rules, each read off the source with `ast` (imports under `if TYPE_CHECKING:` are for the
type checker only and never count):

1. Rooms: what each top-level package may import of ours and of a few third-party libraries.
2. Layers inside `executive`: a module imports only from its own layer or a lower one.
3. No import cycles among our modules, counting the imports that run when a module is imported
   (module level; an import inside a function runs later and breaks no start-up).
4. pydrake only in `sim` and `skills/sim`, but for the named exceptions.
5. `__all__`: every package declares it, and every name in any `__all__` exists.
"""

from __future__ import annotations

import ast
import importlib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
OURS = {"eventstore", "bt", "skills", "sim", "executive", "executive_pb", "migrations"}
PACKAGES = ("eventstore", "bt", "skills", "sim", "executive", "migrations")

# What each room may import of ours.
ALLOWED = {
    "eventstore": {"eventstore"},
    "migrations": {"migrations", "eventstore"},
    "bt": {"bt", "executive_pb"},
    "skills": {"skills", "executive_pb", "sim", "bt"},
    "sim": {"sim", "executive_pb"},
    "executive": OURS,
}
FORBIDDEN_THIRD_PARTY = {
    "bt": {"grpc", "sqlalchemy", "aiosqlite"},
    "eventstore": {"grpc", "google"},
    "sim": {"grpc", "sqlalchemy"},
}


@dataclass(frozen=True)
class Import:
    module: str  # what is imported, absolute ("executive.codec", "grpc")
    top_level: bool  # runs when the importing module is imported (not inside a function)
    line: int


@dataclass(frozen=True)
class Module:
    name: str  # "executive.cli.run"
    path: Path

    @property
    def is_package(self) -> bool:
        return self.path.name == "__init__.py"


def _modules() -> dict[str, Module]:
    found: dict[str, Module] = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            found[".".join(parts)] = Module(".".join(parts), path)
    return found


MODULES = _modules()


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(module: Module) -> Iterator[Import]:
    """Every import of `module` but the TYPE_CHECKING ones; `from P import m` of a module m of
    ours counts as importing P.m."""

    def absolute(node: ast.ImportFrom) -> str:
        if not node.level:
            return node.module or ""
        base = module.name.split(".")
        base = base if module.is_package else base[:-1]
        base = base[: len(base) - (node.level - 1)]
        return ".".join([*base, *([node.module] if node.module else [])])

    def visit(body: list[ast.stmt], top_level: bool) -> Iterator[Import]:
        for node in body:
            if isinstance(node, ast.If) and _is_type_checking(node.test):
                yield from visit(node.orelse, top_level)
                continue
            if isinstance(node, ast.Import):
                for alias in node.names:
                    yield Import(alias.name, top_level, node.lineno)
            elif isinstance(node, ast.ImportFrom):
                source = absolute(node)
                submodules = [f"{source}.{a.name}" for a in node.names]
                named = [name for name in submodules if name in MODULES]
                for name in named or [source]:
                    yield Import(name, top_level, node.lineno)
            inner = isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
            for field in ("body", "orelse", "finalbody", "handlers"):
                for child in getattr(node, field, []) or []:
                    if isinstance(child, ast.ExceptHandler):
                        yield from visit(child.body, top_level and not inner)
                    elif isinstance(child, ast.stmt):
                        yield from visit([child], top_level and not inner)

    yield from visit(ast.parse(module.path.read_text()).body, True)


IMPORTS = {name: list(_imports(module)) for name, module in MODULES.items()}


def _ours(name: str) -> str | None:
    """The module of ours `name` is (or is inside), if any."""
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


# -- 1. rooms -----------------------------------------------------------------------------------


@pytest.mark.parametrize("room", sorted(ALLOWED))
def test_room_imports_only_what_it_may(room: str) -> None:
    wrong: list[str] = []
    for path in sorted((ROOT / room).rglob("*.py")):
        imported = {top.split(".")[0] for top in _raw_imports(path)}
        for name in (imported & OURS) - ALLOWED[room]:
            wrong.append(f"{path.relative_to(ROOT)} imports {name}")
        for name in imported & FORBIDDEN_THIRD_PARTY.get(room, set()):
            wrong.append(f"{path.relative_to(ROOT)} imports {name}")
    assert not wrong, "\n".join(wrong)


def _raw_imports(path: Path) -> set[str]:
    """Every import in the file, TYPE_CHECKING ones included (a room's rule is about names)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
    return found


# -- 2. layers inside executive -----------------------------------------------------------------

# Top to bottom. A module imports from its own layer or any lower one, never from a higher one.
# Each entry is a module or a package (all its modules). Every module of `executive` is in
# exactly one layer: a new module must be placed here.
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    (
        "entry points: the command line, the process, gRPC clients",
        ("executive.cli", "executive.runtime", "executive.rerun", "executive.client"),
    ),
    (
        "service: gRPC servicers and the server; the skill server (serves one Skill)",
        ("executive.service", "executive.skill_server"),
    ),
    (
        "application: commands across operations, the executive's lifetime",
        ("executive.application", "executive.ownership"),
    ),
    (
        "operation: one operation's command loop, effects and views; reads of the log",
        (
            "executive.operation",
            "executive.run_step",
            "executive.run_world",
            "executive.skill_runner",
            "executive.committed_view",
            "executive.at_rest",
            "executive.blackboard",
            "executive.controls",
            "executive.history",
            "executive.recovery",
            "executive.snapshots",
            "executive.store_health",
            "executive.views",
            "executive.world",
            "executive.recording",
            "executive.audit",
            "executive.integrity",
            "executive.runs",
            "executive.timetravel",
        ),
    ),
    (
        "aggregate: state, lifecycle, events and their encoding, errors",
        (
            "executive",
            "executive.aggregate",
            "executive.streams",
            "executive.lifecycle",
            "executive.codec",
            "executive.any_types",
            "executive.errors",
            "executive.error_reports",
            "executive.log_context",
            "executive.resources",
            "executive.world_ids",
        ),
    ),
)

# Known upward imports, each with the reason it is allowed for now.
LAYER_EXCEPTIONS: dict[tuple[str, str], str] = {}


def _layer_of(module: str) -> int | None:
    best: tuple[int, int] | None = None  # (length of the matching entry, layer)
    for layer, (_, entries) in enumerate(LAYERS):
        for entry in entries:
            inside = module == entry or module.startswith(entry + ".")
            if inside and (best is None or len(entry) > best[0]):
                best = (len(entry), layer)
    return None if best is None else best[1]


def test_layers_are_found_by_the_longest_entry() -> None:
    assert _layer_of("executive.service.server") == 1
    assert _layer_of("executive.codec") == len(LAYERS) - 1
    assert _layer_of("executive.cli.run") == 0
    assert _layer_of("executive_pb.x") is None


def test_every_executive_module_has_a_layer() -> None:
    missing = [m for m in MODULES if m.split(".")[0] == "executive" and _layer_of(m) is None]
    assert not missing, f"place these in LAYERS: {missing}"


def test_executive_layers_import_only_downwards() -> None:
    def short(layer: int) -> str:
        return LAYERS[layer][0].split(":")[0]

    wrong: list[str] = []
    for name, imports in IMPORTS.items():
        layer = _layer_of(name)
        for imp in imports:
            target = _ours(imp.module)
            above = None if target is None else _layer_of(target)
            if layer is None or above is None or above >= layer:
                continue
            if (name, str(target)) not in LAYER_EXCEPTIONS:
                wrong.append(
                    f"{name} ({short(layer)}) imports {target} ({short(above)}), line {imp.line}"
                )
    assert not wrong, "\n".join(wrong)


# -- 3. no cycles -------------------------------------------------------------------------------


def _start_up_graph() -> dict[str, set[str]]:
    """Module -> our modules it imports at module level. An import of a module's own package
    is no edge: the package is initialised before any of its modules."""
    graph: dict[str, set[str]] = {}
    for name, imports in IMPORTS.items():
        edges = set()
        for imp in imports:
            target = _ours(imp.module)
            if imp.top_level and target and target != name and not name.startswith(target + "."):
                edges.add(target)
        graph[name] = edges
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan, iteratively)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for start in sorted(graph):
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, edges = work[-1]
            advanced = False
            for nxt in edges:
                if nxt not in index:
                    index[nxt] = low[nxt] = len(index)
                    stack.append(nxt)
                    on_stack.add(nxt)
                    work.append((nxt, iter(sorted(graph[nxt]))))
                    advanced = True
                    break
                if nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
            if advanced:
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return found


def test_no_import_cycles() -> None:
    assert _cycles(_start_up_graph()) == []


def test_the_cycle_finder_finds_a_cycle() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert _cycles(graph) == [["a", "b", "c"]]


# -- 4. pydrake ---------------------------------------------------------------------------------

DRAKE_ROOMS = ("sim", "skills.sim")
# Modules outside those rooms that import pydrake themselves, and why.
DRAKE_EXCEPTIONS = {
    # The executive's host of the Drake world: it reads an object's yaw off its pose (until
    # sim's World reports a plain state, issue 11).
    "executive.world": "RollPitchYaw for WorldState.objects[].yaw",
}


def test_pydrake_is_imported_only_in_sim_and_skills_sim() -> None:
    importers = {
        name
        for name, imports in IMPORTS.items()
        if any(imp.module.split(".")[0] == "pydrake" for imp in imports)
    }
    inside = {m for m in importers if any(m == r or m.startswith(r + ".") for r in DRAKE_ROOMS)}
    assert importers - inside == set(DRAKE_EXCEPTIONS)  # no new one, and none listed in vain


# -- 5. __all__ ---------------------------------------------------------------------------------


def _declared_all(module: Module) -> list[str] | None:
    for node in ast.parse(module.path.read_text()).body:
        targets = node.targets if isinstance(node, ast.Assign) else []
        if isinstance(node, ast.AnnAssign):
            targets = [node.target]
        if any(isinstance(t, ast.Name) and t.id == "__all__" for t in targets):
            return list(ast.literal_eval(node.value))  # type: ignore[arg-type]
    return None


def test_every_package_declares_all() -> None:
    folders = {m.path.parent for m in MODULES.values()}
    assert not [f for f in folders if not (f / "__init__.py").exists()]  # no namespace packages
    missing = [m.name for m in MODULES.values() if m.is_package and _declared_all(m) is None]
    assert not missing


def _public_submodules(package: Module) -> list[str]:
    here = package.path.parent
    names = [p.stem for p in here.glob("*.py") if p.stem != "__init__"]
    names += [p.name for p in here.iterdir() if (p / "__init__.py").exists()]
    return sorted(n for n in names if n.isidentifier() and not n.startswith("_"))


def _defines_anything(package: Module) -> bool:
    """Whether the package's __init__ binds a public name besides __all__."""
    for node in ast.parse(package.path.read_text()).body:
        if isinstance(node, ast.Import | ast.ImportFrom | ast.FunctionDef | ast.ClassDef):
            return True
        if isinstance(node, ast.Assign | ast.AnnAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if any(isinstance(t, ast.Name) and t.id not in ("__all__",) for t in targets):
                return True
    return False


@pytest.mark.parametrize("name", sorted(n for n, m in MODULES.items() if m.is_package))
def test_a_package_that_defines_nothing_lists_its_modules(name: str) -> None:
    package = MODULES[name]
    if _defines_anything(package):
        return
    assert _declared_all(package) == _public_submodules(package)


# migrations/env.py runs only inside Alembic (it reads alembic.context at import).
NOT_IMPORTABLE = {"migrations.env"}


@pytest.mark.parametrize(
    "name", sorted(n for n, m in MODULES.items() if _declared_all(m) and n not in NOT_IMPORTABLE)
)
def test_every_name_in_all_exists(name: str) -> None:
    module = importlib.import_module(name)
    missing = []
    for exported in _declared_all(MODULES[name]) or []:
        if hasattr(module, exported):
            continue
        if MODULES[name].is_package and f"{name}.{exported}" in MODULES:
            continue
        missing.append(exported)
    assert not missing, f"{name}.__all__ names what it lacks: {missing}"


def test_generated_code_claims_no_reserved_top_level_name() -> None:
    tops = {p.name for p in (ROOT / "proto").iterdir() if p.is_dir()}
    assert tops == {"executive_pb"}
    assert not (ROOT / "intrinsic").exists() and not (ROOT / "google").exists()
