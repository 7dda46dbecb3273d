"""``terramech soils``: the preset table and its JSON."""

from __future__ import annotations

import json
import math

import pytest

from terramech.cli import main
from terramech.soil import soil_presets

RECORD_KEYS = {"name", "n", "k_c", "k_phi", "cohesion", "friction_angle", "friction_angle_deg",
               "unit_weight", "shear_modulus", "source"}


def test_table_lists_every_preset_with_units_and_sources(capsys):
    assert main(["soils"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    lines = out.splitlines()
    assert lines[0].split() == ["name", "n", "k_c", "k_phi", "c", "phi", "gamma", "K"]
    assert lines[1].split() == ["[-]", "[N/m^(n+1)]", "[N/m^(n+2)]", "[Pa]", "[deg]", "[N/m^3]", "[m]"]
    for name, preset in soil_presets().items():
        row = next(line for line in lines if line.startswith(name + " "))
        assert row.split()[0] == name
        assert f"  {name}: {preset.source}" in lines


def test_table_values_of_the_white_paper_preset(capsys):
    assert main(["soils"]) == 0
    out, _ = capsys.readouterr()
    row = next(line for line in out.splitlines() if line.startswith("lunar-white-paper "))
    # white paper Table 1 (decision D1: k_phi = 820 000 N/m^3; #2: phi = 33 deg)
    assert row.split() == ["lunar-white-paper", "1", "1400", "820000", "170", "33", "2470", "0.018"]


def test_missing_values_are_a_dash_with_a_note(capsys):
    assert main(["soils"]) == 0
    out, _ = capsys.readouterr()
    row = next(line for line in out.splitlines() if line.startswith("dry-sand-lll "))
    # Wong (2008) Table 2.3 gives no unit weight and no K for dry sand
    assert row.split()[-2:] == ["-", "-"]
    assert "- : the source gives no value" in out


def test_json_is_a_list_of_presets(capsys):
    assert main(["soils", "--json"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    records = json.loads(out)
    presets = soil_presets()
    assert [r["name"] for r in records] == list(presets)
    for record in records:
        assert set(record) == RECORD_KEYS
        preset = presets[record["name"]]
        assert record["friction_angle"] == preset.friction_angle
        # degrees are the catalogue's own numbers; conversion back loses at most a few ulp
        assert math.radians(record["friction_angle_deg"]) == pytest.approx(preset.friction_angle, rel=1e-12)
    dry_sand = next(r for r in records if r["name"] == "dry-sand-lll")
    assert dry_sand["unit_weight"] is None and dry_sand["shear_modulus"] is None
    lunar = records[0]
    assert lunar["name"] == "lunar-white-paper"
    assert (lunar["n"], lunar["k_c"], lunar["k_phi"], lunar["cohesion"], lunar["friction_angle_deg"],
            lunar["unit_weight"], lunar["shear_modulus"]) == (1.0, 1400.0, 820000.0, 170.0, 33.0, 2470.0, 0.018)


def test_soils_rejects_unknown_option_in_one_line(capsys):
    assert main(["soils", "--jsn"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1 and "--jsn" in err
