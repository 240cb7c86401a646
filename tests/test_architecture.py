"""The layer order of docs/architecture.md, read off the imports of ``src/sacoplan``: a module
may import its own package and packages of lower layers only, never a peer or a higher layer
(imports inside functions and under ``TYPE_CHECKING`` count too). Parsing, not importing, so
the test is fast and sees every import, run or not."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "sacoplan"

# lowest first; the packages of one layer do not import each other (docs/architecture.md)
LAYERS: tuple[tuple[str, ...], ...] = (
    ("errors", "timefmt", "atomic", "progress", "sealed", "collector"),
    ("execute",),
    ("model",),
    ("parse",),
    ("reduce",),
    ("rules",),
    ("instance",),
    ("plan", "optimize"),
    ("validate",),
    ("solve",),
    ("pddl", "report", "replan", "whatif", "energy"),
    ("planners", "sweep"),
    ("commands",),
    ("cli",),
)
LAYER = {unit: i for i, layer in enumerate(LAYERS) for unit in layer}


def _unit(module: str) -> str:
    """``sacoplan.model.joints`` -> ``model``; a top-level module is its own unit."""
    return module.split(".")[1]


def _imports(path: Path, src: Path = SRC) -> list[tuple[int, str]]:
    """(line, absolute module) of every ``sacoplan`` import in one file under ``src``."""
    package = list(path.relative_to(src.parent).parts[:-1])
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.append((node.lineno, target))
        elif isinstance(node, ast.Import):
            found.extend((node.lineno, a.name) for a in node.names)
    return sorted((line, t) for line, t in found
                  if t == "sacoplan" or t.startswith("sacoplan."))


def _modules() -> list[Path]:
    return sorted(p for p in SRC.rglob("*.py"))


def test_every_unit_has_a_layer():
    units = {_unit(".".join(p.relative_to(SRC.parent).with_suffix("").parts))
             for p in _modules() if p.parent != SRC or p.name != "__init__.py"}
    assert units - set(LAYER) == set(), "add the new package to LAYERS and docs/architecture.md"
    assert set(LAYER) - units == set(), "a package in LAYERS no longer exists"


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_imports_go_down(path: Path):
    module = ".".join(path.relative_to(SRC.parent).with_suffix("").parts)
    if module == "sacoplan.__init__":
        return
    here = _unit(module)
    wrong = []
    for line, target in _imports(path):
        if target == "sacoplan":
            wrong.append(f"line {line}: imports the sacoplan package itself")
            continue
        there = _unit(target)
        if there != here and LAYER[there] >= LAYER[here]:
            wrong.append(f"line {line}: {here} (layer {LAYER[here]}) imports {target} "
                         f"(layer {LAYER[there]})")
    assert wrong == []


def test_the_check_sees_an_upward_import(tmp_path: Path):
    """The parser the test relies on finds relative, function-local and TYPE_CHECKING imports."""
    probe = tmp_path / "sacoplan" / "model" / "probe.py"
    probe.parent.mkdir(parents=True)
    probe.write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                     "    from ..solve import x\ndef f():\n    import sacoplan.report.page\n")
    found = [t for _, t in _imports(probe, tmp_path / "sacoplan")]
    assert found == ["sacoplan.solve", "sacoplan.report.page"]
    assert LAYER[_unit(found[0])] > LAYER["model"]


def test_public_names_say_why_they_exist():
    """Every public function, class and method of ``src/sacoplan`` has a docstring (the
    project's standard: docstrings say why)."""
    missing = []
    for path in _modules():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in tree.body:
            public_class = isinstance(node, ast.ClassDef) and not node.name.startswith("_")
            for n in [node, *(node.body if public_class else [])]:
                if (isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef)
                        and not n.name.startswith("_") and ast.get_docstring(n) is None):
                    missing.append(f"{path.relative_to(SRC)}:{n.lineno} {n.name}")
    assert missing == []
