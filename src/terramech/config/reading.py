"""Reading scenarios: built-in names and paths, TOML files, ``--set`` overrides, then validation."""

from __future__ import annotations

import copy
import functools
import tomllib
from importlib import resources
from pathlib import Path

from ..errors import ConfigError, suggest
from .checks import validate
from .schema import ScenarioConfig


def builtin_scenarios() -> dict[str, Path]:
    """Built-in scenario names and their TOML files."""
    return dict(_builtin_scenarios())


@functools.cache
def _builtin_scenarios() -> dict[str, Path]:
    folder = resources.files("terramech.data") / "scenarios"
    return {Path(p.name).stem: Path(str(p)) for p in sorted(folder.iterdir(), key=lambda p: p.name)
            if p.name.endswith(".toml")}


def scenario_path(name_or_path: str) -> Path:
    """The TOML file of a built-in scenario name or a path."""
    builtin = builtin_scenarios()
    if name_or_path in builtin:
        return builtin[name_or_path]
    path = Path(name_or_path)
    if path.is_dir() and (path / "config.toml").is_file():
        return path / "config.toml"
    if path.is_file():
        return path
    known = f"built-in: {', '.join(builtin)}"
    if path.suffix == ".toml" or len(path.parts) > 1:
        message = f"no such file ({known})" if not path.is_dir() else \
            f"a directory without config.toml, not a scenario ({known})"
    else:
        message = f"no built-in scenario or file of this name{suggest(name_or_path, builtin)} ({known})"
    raise ConfigError([message], source=name_or_path)


def apply_overrides(data: dict, overrides: list[str], source: str = "command line") -> dict:
    """Apply ``KEY=VALUE`` overrides (dotted keys, list indices as numbers) to a raw config dict.

    VALUE is read as a TOML value (``"5 ms"``, ``3``, ``true``, ``[1, 2]``), or taken as a
    string if it is not one (``5 ms``, as the shell passes ``--set k="5 ms"``).  Missing
    tables are created; unknown keys are left for :func:`validate` to report.
    """
    errors = []
    for item in overrides:
        key, sep, text = item.partition("=")
        if not sep or not key.strip():
            errors.append(f"--set {item!r}: expected KEY=VALUE, e.g. simulation.time_step=\"5 ms\"")
            continue
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text.strip()
        parts = key.strip().split(".")
        node = data
        for i, part in enumerate(parts):
            where = ".".join(parts[:i]) or "top level"
            last = i == len(parts) - 1
            if isinstance(node, list):
                if not (part.isdigit() and int(part) < len(node)):
                    errors.append(f"--set {key}: [{where}] is a list of {len(node)}; "
                                  f"'{part}' is not an index 0 to {len(node) - 1}")
                    break
                part = int(part)
            elif not isinstance(node, dict):
                errors.append(f"--set {key}: [{where}] is a value ({node!r}), not a table")
                break
            if last:
                if parts == ["model", "wheel"] and isinstance(node, dict) and node.get("wheel", "white-paper") != value:
                    _drop_other_models_options(node, value)
                node[part] = value
            else:
                node = node.setdefault(part, {}) if isinstance(node, dict) else node[part]
    if errors:
        raise ConfigError(errors, source=source)
    return data


def _drop_other_models_options(model_table: dict, wheel) -> None:
    """A ``--set model.wheel=...`` that changes the model drops the options of the model it leaves.

    A resolved ``config.toml`` lists every option of its model (``bulldozing = true`` for
    the white paper's); switching the model must not carry them over, where they would be
    refused as options of the other model.  Options set by later ``--set`` items stay.
    """
    from ..models import WONG_REECE, WONG_REECE_OPTIONS

    leaving = ("bulldozing",) if wheel == WONG_REECE else WONG_REECE_OPTIONS
    for key in leaving:
        model_table.pop(key, None)


def load_scenario(name_or_path: str, overrides: list[str] = ()) -> tuple[ScenarioConfig, str]:
    """Read, override and validate a scenario; returns (config, label used in messages)."""
    path = scenario_path(name_or_path)
    label = path.name if path.parent.name == "scenarios" else str(path)
    try:
        stamp = _stamp(path)
    except OSError as error:
        raise ConfigError([f"cannot read: {error.strerror or error}"], source=label) from None
    data = copy.deepcopy(_parsed_toml(path, *stamp, label))
    _paths_beside(data, path.parent)
    data = apply_overrides(data, list(overrides), source=label)
    return validate(data, label), label


def _paths_beside(data: dict, folder: Path) -> None:
    """A site map's and route files' relative paths are relative to the scenario file that names them."""
    terrain = data.get("terrain")
    if not isinstance(terrain, dict):
        return
    if isinstance(terrain.get("site"), str):
        terrain["site"] = str(folder / Path(terrain["site"]).expanduser())
    routes = terrain.get("route")
    if isinstance(routes, str):
        terrain["route"] = str(folder / Path(routes).expanduser())
    for route in routes if isinstance(routes, list) else [routes] if isinstance(routes, dict) else []:
        if isinstance(route, dict) and isinstance(route.get("file"), str):
            route["file"] = str(folder / Path(route["file"]).expanduser())


def _stamp(path: Path) -> tuple:
    """What identifies a file's content for the parse cache: modification time and size."""
    stat = path.stat()
    return stat.st_mtime_ns, stat.st_size


@functools.lru_cache(maxsize=64)
def _parsed_toml(path: Path, mtime_ns: int, size: int, label: str) -> dict:
    """The parsed TOML of ``path`` (cached by content stamp: a batch reads one scenario a thousand times)."""
    return read_toml(path, label)


def read_toml(path: Path, label: str | None = None) -> dict:
    """A TOML file as a dict; UTF-8 with or without a byte-order mark, else a ConfigError naming the byte."""
    label = str(path) if label is None else label
    try:
        raw = Path(path).read_bytes()
    except OSError as error:
        raise ConfigError([f"cannot read: {error.strerror or error}"], source=label) from None
    try:
        text = raw.decode("utf-8-sig")  # a BOM (as some Windows editors write) is not part of the TOML
    except UnicodeDecodeError as error:
        before = raw[:error.start]
        line = before.count(b"\n") + 1
        column = error.start - (before.rfind(b"\n") + 1) + 1
        raise ConfigError([f"not UTF-8 text: byte 0x{raw[error.start]:02x} at byte offset {error.start} "
                           f"(line {line}, column {column}); save the file as UTF-8"], source=label) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError([f"not valid TOML: {error}"], source=label) from None

