"""The package's layers, read from the import statements of every module (``ast``, nothing imported).

Data flows scenario -> scene -> problem -> algorithm -> result -> exports/figures, never back up: a
module may import its own room (sub-package) and the rooms of lower floors, never a room beside it
or above it.  Each heavy dependency has one home.  The checker is tested on made-up violations too,
so that it can fail.
"""
import ast
import functools
import os
from pathlib import Path
import subprocess
import sys

import pytest

import wmr_pymoo

PACKAGE = Path(wmr_pymoo.__file__).resolve().parent
DOCS = PACKAGE.parent / "docs"

#: Floors bottom up; the rooms of a floor may not import each other.  (docs/architecture.md)
FLOORS = (
    ("validation", "extras"),                 # plain utilities: checks of user numbers, extras
    ("model", "memory"),                      # the physics of one path; the memory model of a run
    ("world",),                               # scenes, scenario files, geometry, clearance
    ("trajectory",),                          # one trajectory: model, samples, the dense re-check
    ("problems", "operators", "indicators", "output"),  # pymoo adapters; operators; measures; files
    ("algorithms", "refine"),                 # HMODE, presets, the registry; re-timing and polishing
    ("viz",),                                 # figures and animation
    ("planner", "experiments"),               # one plan; many runs (executor, benchmark, reproduction)
    ("queries",),                             # many plans on one map (planner + executor)
    ("cli",),                                 # wmr-plan
    ("__init__",),                            # the package's re-exports
)
FLOOR = {room: k for k, rooms in enumerate(FLOORS) for room in rooms}

#: Third-party packages that may be imported only by the modules listed (module paths relative to
#: the package, directories ending in "/").
HOMES = {
    "matplotlib": ("viz/",),
    "fcl": ("world/clearance.py",),
    "trimesh": ("world/meshes.py",),
    "shapely": ("world/polygons.py",),
    "PIL": ("world/maps.py",),
    "yaml": ("world/maps.py",),
    "dask": ("experiments/executor.py",),
    "casadi": ("refine/nlp/",),
    "bokeh": ("viz/viewer.py",),
    "distributed": ("experiments/executor.py",),
    "rosbags": ("output/rosbag.py", "world/bags.py"),  # writes bags; reads obstacle tracks from them
}
#: Rooms that stay plain NumPy/SciPy: no pymoo there.
NO_PYMOO = ("model", "world", "trajectory", "output", "validation", "extras", "memory")


def package_sources() -> dict:
    """Relative path (``world/scene.py``) -> source text of every module of the package."""
    return {p.relative_to(PACKAGE).as_posix(): p.read_text() for p in sorted(PACKAGE.rglob("*.py"))}


@functools.lru_cache(maxsize=None)
def parsed(source: str, relpath: str) -> ast.Module:
    """``ast.parse(source, relpath)``, once per source text in a process: the checks below read every
    module's tree (about 0.2 s of CPU for the package each time); nothing changes a tree."""
    return ast.parse(source, relpath)


def room_of(relpath: str) -> str:
    first = relpath.split("/")[0]
    return first[:-3] if first.endswith(".py") else first


def imported_modules(relpath: str, source: str) -> list:
    """Absolute names of every module imported anywhere in a module (function-level imports too)."""
    package = ["wmr_pymoo"] + relpath.split("/")[:-1]
    names = []
    for node in ast.walk(parsed(source, relpath)):
        if isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                names.append(".".join(base + ([node.module] if node.module else [])))
            else:
                names.append(node.module)
    return names


def violations(sources: dict) -> list:
    """Every import that breaks the layer order or a dependency's home, one line each."""
    found = []
    for relpath, source in sources.items():
        room = room_of(relpath)
        for name in imported_modules(relpath, source):
            top = name.split(".")[0]
            if top == "wmr_pymoo":
                parts = name.split(".")
                target = parts[1] if len(parts) > 1 else "__init__"
                if target == "scenarios":
                    continue  # package data
                if target not in FLOOR:
                    found.append(f"{relpath}: imports {name}, which is in no floor")
                elif target != room and FLOOR[target] >= FLOOR[room]:
                    found.append(f"{relpath} ({room}, floor {FLOOR[room]}) imports {name} "
                                 f"({target}, floor {FLOOR[target]})")
            elif top in HOMES and not any(relpath == h or relpath.startswith(h) for h in HOMES[top]):
                found.append(f"{relpath}: imports {top}, whose only home is {', '.join(HOMES[top])}")
            elif top == "pymoo" and room in NO_PYMOO:
                found.append(f"{relpath}: imports pymoo in {room}/, which stays plain NumPy")
    return found


def module_of(name: str, sources: dict) -> str | None:
    """The relative path of the package's module called ``name`` (``wmr_pymoo.refine.nlp`` ->
    ``refine/nlp.py``, a package -> its ``__init__.py``), or None."""
    parts = name.split(".")[1:]
    for rel in ("/".join(parts) + ".py", "/".join(parts + ["__init__.py"])):
        if rel in sources:
            return rel
    return None


def module_edges(relpath: str, source: str, sources: dict) -> set:
    """The package's modules that a module imports (function-level imports too): ``from pkg import
    mod`` names the module ``pkg/mod.py`` where there is one, else ``pkg/__init__.py``."""
    package = ["wmr_pymoo"] + relpath.split("/")[:-1]
    edges = set()
    for node in ast.walk(parsed(source, relpath)):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = ".".join(package[:len(package) - node.level + 1] + ([node.module] if node.module else [])) \
                if node.level else node.module
            names = [f"{base}.{a.name}" if module_of(f"{base}.{a.name}", sources) else base for a in node.names]
        else:
            continue
        edges |= {m for m in (module_of(n, sources) for n in names if n.split(".")[0] == "wmr_pymoo") if m}
    edges.discard(relpath)
    return edges


def import_cycles(sources: dict) -> list:
    """Every cycle of imports among the modules of one room (``operators/a.py -> operators/b.py ->
    operators/a.py``), one line each; a package's ``__init__`` importing its own modules is no cycle
    unless one of them imports the package back."""
    graph = {r: {m for m in module_edges(r, s, sources) if room_of(m) == room_of(r)} for r, s in sources.items()}
    found, state = [], {}

    def visit(node, path):
        state[node] = "open"
        for nxt in sorted(graph[node]):
            if state.get(nxt) == "open":
                cycle = path[path.index(nxt):]
                k = cycle.index(min(cycle))  # told from its first module by name, wherever found
                found.append(" -> ".join(cycle[k:] + cycle[:k] + [cycle[k]]))
            elif nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    return found


def test_no_import_cycles_inside_a_room():
    assert import_cycles(package_sources()) == []


def test_the_cycle_check_finds_a_cycle_inside_a_folder():
    sources = {"operators/__init__.py": "",
               "operators/sampling.py": "def f():\n    from wmr_pymoo.operators.routes import RouteSampling\n",
               "operators/routes.py": "from wmr_pymoo.operators.sampling import encode_paths\n",
               "operators/crossover.py": "from wmr_pymoo.operators import sampling\n",
               "refine/__init__.py": "from wmr_pymoo.refine.sweep import refine\n",
               "refine/sweep.py": "from wmr_pymoo.refine import nlp\n",
               "refine/nlp.py": "import numpy\n"}
    assert import_cycles(sources) == ["operators/routes.py -> operators/sampling.py -> operators/routes.py"]
    sources["refine/nlp.py"] = "from wmr_pymoo.refine import refine\n"  # the package, back
    assert "refine/__init__.py -> refine/sweep.py -> refine/nlp.py -> refine/__init__.py" in import_cycles(sources)


def test_every_room_has_a_floor():
    rooms = {room_of(r) for r in package_sources()}
    assert rooms <= set(FLOOR), rooms - set(FLOOR)
    assert set(FLOOR) <= rooms, set(FLOOR) - rooms  # no floor for a room that does not exist


def test_imports_respect_the_layers_and_the_homes_of_the_heavy_dependencies():
    assert violations(package_sources()) == []


@pytest.mark.parametrize("relpath,source,expected", [
    ("model/robot.py", "from wmr_pymoo.world.scene import Scene", "model/robot.py (model, floor 1) imports wmr_pymoo.world"),
    ("world/scene.py", "def f():\n    from wmr_pymoo.problems.wmr import WMRProblem\n", "imports wmr_pymoo.problems"),
    ("problems/wmr.py", "from ..operators import sampling", "imports wmr_pymoo.operators"),  # a room beside it
    ("viz/figures.py", "from ..experiments.fronts import REF_FACTOR", "imports wmr_pymoo.experiments"),
    ("experiments/fronts.py", "import wmr_pymoo.planner", "imports wmr_pymoo.planner"),
    ("planner.py", "from .cli import main", "imports wmr_pymoo.cli"),
    ("indicators/hv.py", "import matplotlib.pyplot as plt", "imports matplotlib, whose only home is viz/"),
    ("trajectory/model.py", "import fcl", "imports fcl"),
    ("world/scenario.py", "import trimesh", "imports trimesh"),
    ("problems/distributed.py", "from distributed import Client", "imports distributed"),
    ("model/nurbs.py", "from pymoo.core.problem import Problem", "imports pymoo in model/"),
    ("model/physics.py", "import casadi as ca", "imports casadi, whose only home is refine/nlp/"),
    ("refine/sweep.py", "def f():\n    import casadi\n", "imports casadi, whose only home is refine/nlp/"),
    ("algorithms/registry.py", "from wmr_pymoo.nowhere import x", "which is in no floor"),
])
def test_the_checker_finds_each_kind_of_violation(relpath, source, expected):
    found = violations({relpath: source})
    assert len(found) == 1 and expected in found[0], found


def test_casadi_is_at_home_in_the_nlp_folder_and_the_shared_physics_is_plain_numpy():
    assert violations({"refine/nlp/backend.py": "import casadi as ca", "refine/nlp/solver.py": "import casadi"}) == []
    sources = package_sources()
    homes = sorted(r for r, src in sources.items() if "casadi" in {n.split(".")[0] for n in imported_modules(r, src)})
    assert homes and all(r.startswith("refine/nlp/") for r in homes), homes
    for relpath in ("model/physics.py", "model/ops.py"):  # both backends' physics: NumPy and the standard library
        tops = {n.split(".")[0] for n in imported_modules(relpath, sources[relpath])}
        assert tops <= {"__future__", "math", "typing", "numpy"}, (relpath, tops)


def test_importing_the_nlp_has_no_side_effect():
    # CasADi's BLAS is set to one thread when the first solver is built, not at import
    code = ("import wmr_pymoo.refine.nlp as n, wmr_pymoo.refine.nlp.solver as s, wmr_pymoo.refine as r; "
            "print(s._BLAS_SET)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, "PYTHONPATH": os.pathsep.join([str(PACKAGE.parent), os.environ.get("PYTHONPATH", "")])})
    assert out.stdout.strip() == "False", out.stdout + out.stderr


def test_relative_imports_are_resolved():
    assert imported_modules("experiments/benchmark/suite.py", "from ..fronts import x\nfrom . import runner") == \
        ["wmr_pymoo.experiments.fronts", "wmr_pymoo.experiments.benchmark"]


def test_architecture_page_lists_every_module():
    text = (DOCS / "architecture.md").read_text()
    missing = [r for r in package_sources() if not r.endswith("__init__.py") and f"`{r}`" not in text]
    assert not missing, f"docs/architecture.md does not list {missing}"


def test_api_page_lists_every_exported_name():
    text = (DOCS / "api.md").read_text()
    missing = []
    for relpath, source in package_sources().items():
        for node in parsed(source, relpath).body:
            if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "__all__" for t in node.targets):
                missing += [f"{relpath}: {e.value}" for e in node.value.elts
                            if f"`{e.value}`" not in text and f"`{e.value}(" not in text]
    assert not missing, f"docs/api.md does not list {missing}"
