"""The package's face: a version, a curated API that resolves, and no import cycles."""

import ast
import importlib
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import windpath


def test_version_is_the_installed_distributions():
    from importlib import metadata

    assert windpath.__version__ == metadata.version("windpath")


@pytest.mark.parametrize("name", [n for n in windpath.__all__ if n != "__version__"])
def test_every_public_name_resolves(name):
    assert getattr(windpath, name) is not None


def test_unknown_names_are_attribute_errors():
    with pytest.raises(AttributeError, match="no attribute 'nothing_here'"):
        windpath.nothing_here  # noqa: B018


#: the stages in dependency order: a module may import only from its own stage or earlier ones
STAGES = (
    ("_version", "errors", "angles", "progress"),
    ("wind",),
    ("vehicle",),
    ("mdp",),
    ("solvers",),
    ("objectives",),
    ("evaluation",),
    ("paths",),
    ("inputs",),
    ("workflows",),
    ("outputs",),
    ("cli",),
)
RANK = {name: k for k, names in enumerate(STAGES) for name in names}


def _windpath_imports():
    """{module: {imported windpath module}} from every module's top-level import statements."""
    root = Path(windpath.__file__).parent
    graph = {}
    for path in root.rglob("*.py"):
        parts = path.relative_to(root.parent).with_suffix("").parts
        module = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        targets = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and node.level:
                raise AssertionError(f"{module}: relative import (absolute imports only)")
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("windpath"):
                targets.add(node.module)
            elif isinstance(node, ast.Import):
                targets |= {a.name for a in node.names if a.name.startswith("windpath")}
        graph[module] = targets
    return graph


def _stage(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def test_every_stage_imports_only_earlier_stages():
    graph = _windpath_imports()
    assert len(graph) > 60
    upward = sorted(
        f"{a} -> {b}"
        for a, targets in graph.items()
        for b in targets
        if _stage(a) and _stage(b) and RANK[_stage(b)] > RANK[_stage(a)]
    )
    assert upward == []


def test_no_module_imports_windpath_inside_a_function():
    root = Path(windpath.__file__).parent
    hidden = []
    for path in root.rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for fn in ast.walk(tree):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for node in ast.walk(fn):
                    if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("windpath"):
                        hidden.append(f"{path.name}:{node.lineno}")
    assert hidden == []


def test_every_module_imports():
    for info in pkgutil.walk_packages(windpath.__path__, "windpath."):
        importlib.import_module(info.name)


def test_importing_windpath_loads_no_heavy_library():
    code = "import sys, windpath; print(sorted(m for m in ('numpy', 'numba', 'xarray', 'matplotlib') if m in sys.modules))"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


def test_the_plan_step_is_the_public_plan():
    assert windpath.plan is importlib.import_module("windpath.workflows.plan").plan
