"""The kernel's package: rooms of readable size, dependencies that point one way, a cache keyed by all of it."""

from __future__ import annotations

import ast
from pathlib import Path

import terramech
from terramech.kernel import _cache

SRC = Path(terramech.__file__).parent
KERNEL = SRC / "kernel"


def imported_modules(path: Path) -> set[str]:
    """The modules a file imports, relative imports resolved against its package."""
    package = ("terramech." + ".".join(path.relative_to(SRC).with_suffix("").parts)).removesuffix(".__init__")
    here = package.split(".") if path.name == "__init__.py" else package.split(".")[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = here[:len(here) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            out.add(module)
            out.update(f"{module}.{alias.name}" for alias in node.names)
    return out


def test_every_kernel_module_is_small_enough_to_read_in_one_sitting():
    for path in KERNEL.glob("*.py"):
        assert len(path.read_text(encoding="utf-8").splitlines()) < 600, path.name


def test_the_kernel_reads_only_itself():
    # formulas <- models <- kernel <- sim: the compiled core imports no simulator, config or model class
    for path in KERNEL.glob("*.py"):
        outside = {m for m in imported_modules(path) if m.startswith("terramech") and
                   not m.startswith("terramech.kernel")}
        assert not outside, (path.name, outside)


def test_the_cache_is_keyed_by_every_kernel_module():
    # the files the cache's stamp hashes are the kernel's own (it imports nothing else from terramech)
    assert set(_cache.kernel_sources()) == set(KERNEL.glob("*.py"))
    assert len(_cache.kernel_stamp()) == 64


def test_the_cache_follows_imports_out_of_the_kernel(tmp_path, monkeypatch):
    # were a kernel module to import a constant from another terramech module, that module's text would join the
    # key: a copy of the package where the kernel's layout imports one from terramech.units
    site = tmp_path / "terramech"
    (site / "kernel").mkdir(parents=True)
    (site / "units.py").write_text("G = 9.81\n", encoding="utf-8")
    (site / "__init__.py").write_text("", encoding="utf-8")
    (site / "kernel" / "layout.py").write_text("from ..units import G\n", encoding="utf-8")
    (site / "kernel" / "step.py").write_text("from . import layout as L\n", encoding="utf-8")
    monkeypatch.setattr(_cache, "_PACKAGE_ROOT", site)
    monkeypatch.setattr(_cache, "_KERNEL", site / "kernel")
    _cache.kernel_sources.cache_clear()
    try:
        found = set(_cache.kernel_sources())
    finally:
        _cache.kernel_sources.cache_clear()
    assert found == {site / "kernel" / "layout.py", site / "kernel" / "step.py", site / "units.py"}


def test_batch_packing_does_not_import_the_simulation_loop():
    # sim.simulation runs sim.batch; sim.batch needs nothing of sim.simulation (the names both use live in
    # sim.channels): no import circle
    batch = imported_modules(SRC / "sim" / "batch.py")
    assert not any(m.startswith("terramech.sim.simulation") for m in batch)
    assert "terramech.sim.channels.ENERGY_TERMS" in batch
