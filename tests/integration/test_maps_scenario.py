"""A scenario on a site map: a straight route over a flat two-class map is today's two-zone run, bit for bit."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from terramech import run_batch
from terramech.config import load_scenario, read_toml, scenario_path, validate
from terramech.errors import ConfigError

SITE_TOML = """
[site]
name = "flat two-class test site"
description = "synthetic: a flat plane, class 1 west of x = 500 m and class 2 east of it"
crs = "LOCAL"

[grid]
spacing = "1 m"
origin = ["0.5 m", "2 m"]

[layers.elevation]
file = "site.npz"
array = "elevation"
units = "m"

[layers.soil_class]
file = "site.npz"
array = "soil_class"

[[classes]]
id = 1
name = "lunar"
preset = "lunar-white-paper"

[[classes]]
id = 2
name = "soft patch"
n = 1.2
k_c = "1000 N/m^2.2"
k_phi = "80000 N/m^3.2"
cohesion = "50 Pa"
friction_angle = "24 deg"
unit_weight = "2470 N/m^3"
shear_modulus = "2.5 cm"
"""

SOFT = {"n": 1.2, "k_c": "1000 N/m^2.2", "k_phi": "80000 N/m^3.2", "cohesion": "50 Pa", "friction_angle": "24 deg",
        "unit_weight": "2470 N/m^3", "shear_modulus": "2.5 cm"}


@pytest.fixture
def two_class_site(tmp_path):
    classes = np.ones((4, 1200), dtype=np.int16)
    classes[:, 500:] = 2               # pixel 500 has its centre at x = 500.5 m and spans 500 to 501 m
    np.savez(tmp_path / "site.npz", elevation=np.zeros((4, 1200)), soil_class=classes)
    (tmp_path / "site.toml").write_text(SITE_TOML)
    return tmp_path / "site.toml"


def _base():
    return copy.deepcopy(read_toml(scenario_path("apollo15-traverse")))


def test_a_straight_route_over_a_two_class_map_is_the_two_zone_run(two_class_site):
    zones = _base()
    zones["terrain"] = {"segments": [{"length": "1000 m", "slope": "0 deg"}],
                        "soil": [{"start": "0 m", "preset": "lunar-white-paper"}, {"start": "400 m", **SOFT}]}
    mapped = _base()
    # from x = 100 m to 1100 m at y = 0: the class edge at x = 500 m is 400 m along the route
    mapped["terrain"] = {"site": str(two_class_site), "route": {"name": "east", "waypoints": [[100, 0], [1100, 0]]}}
    a, b = run_batch([validate(zones, "zones"), validate(mapped, "mapped")], record=True)
    terrain = b["result"].terrain
    assert terrain.zone_start.tolist() == [0.0, 400.0]
    assert terrain.distance.tolist() == [0.0, 1000.0]
    assert a["summary"] == b["summary"]          # every figure, bit for bit
    for name, series in a["result"].timeseries.items():
        assert np.array_equal(series, b["result"].timeseries[name], equal_nan=True), name
    assert a["summary"]["termination"] == "stuck"      # the soft patch stops the LRV: the zones mattered
    assert math.isclose(a["summary"]["stuck_position"], 400.0, abs_tol=10.0)  # within a wheelbase of the edge


def test_a_scenario_file_finds_its_site_and_route_beside_it(two_class_site, tmp_path):
    import tomli_w

    data = _base()
    data["terrain"] = {"site": "site.toml", "route": [{"name": "A", "file": "a.csv"},
                                                      {"name": "B", "waypoints": [[100, 1], [900, 1]]}],
                       "drive": "B"}
    (tmp_path / "a.csv").write_text("x [m],y [m]\n100,0\n1100,0\n")
    (tmp_path / "scenario.toml").write_text(tomli_w.dumps(data))
    config, _ = load_scenario(str(tmp_path / "scenario.toml"))
    assert config.terrain.site == str(two_class_site.resolve())
    (out,) = run_batch([config])
    assert out["result"].terrain.length == 800.0


def test_bad_site_configs_are_refused_naming_the_key(two_class_site):
    data = _base()
    data["terrain"] = {"site": str(two_class_site), "route": {"waypoints": [[100, 0], [1300, 0]]}}
    # samples every metre from x = 100 m: 1200 m, 1100 m along, is the first past the last centre, 1199.5 m
    with pytest.raises(ConfigError, match=r"\[terrain\] .*leaves the map at about 1100.0 m along it"):
        run_batch([validate(data, "s")])
    data["terrain"] = {"site": str(two_class_site)}
    with pytest.raises(ConfigError, match="a site map needs a route"):
        validate(data, "s")
    data["terrain"] = {"site": str(two_class_site), "route": {"waypoints": [[100, 0], [900, 0]]},
                       "soil": [{"preset": "lunar-white-paper"}]}
    with pytest.raises(ConfigError, match="remove soil"):
        validate(data, "s")
