"""The harness of the tests and benchmarks stays out of the product: no package of the suite imports it."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PRODUCT = ["dexter_model", "dexter_common", "dexter_driver", "dexter_planner", "dexter_control", "dexter_cli"]


def imported_modules(path):
    """Top-level names of every module ``path`` imports."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("package", PRODUCT)
def test_no_product_package_imports_dexter_testing(package):
    files = sorted((ROOT / package).rglob("*.py"))
    assert files, f"{package} has no Python files"
    offenders = [str(f.relative_to(ROOT)) for f in files if "dexter_testing" in imported_modules(f)]
    assert offenders == []
