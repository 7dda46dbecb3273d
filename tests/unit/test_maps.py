"""Site maps and routes: georeferencing against analytic planes and the sphere, refusals with file and key."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from terramech.maps import MapError, Route, SiteMap, SoilClass
from terramech.soil import SoilParameter

MOON_RADIUS = 1737400.0  # m, IAU 2015 sphere


def _classes():
    lunar = SoilParameter.from_preset("lunar-white-paper")
    values = {k: getattr(lunar, k) for k in ("k_c", "k_phi", "n", "cohesion", "friction_angle", "unit_weight",
                                              "shear_modulus")}
    return {1: SoilClass(1, "lunar", values)}


def _plane_site(a, b, c, *, origin=(100.0, 900.0), spacing=2.0, shape=(300, 400), crs="LOCAL"):
    rows, cols = shape
    x = origin[0] + np.arange(cols) * spacing
    y = origin[1] - np.arange(rows) * spacing
    z = a * x[None, :] + b * y[:, None] + c
    return SiteMap.from_arrays(z, spacing, origin=origin, crs=crs, soil_class=np.ones(shape, int),
                               classes=_classes())


def test_plane_in_a_local_frame_gives_the_analytic_slopes():
    a, b = 0.05, -0.03
    site = _plane_site(a, b, 10.0)
    route = Route.from_points([[150.0, 850.0], [700.0, 700.0], [720.0, 400.0], [300.0, 500.0]])
    profile = route.profile(site, spacing=1.0)
    # along-track slope atan(grad . u), cross slope atan(-(grad . right)) with right = (u_y, -u_x)
    p = route.points
    for leg in range(3):
        u = (p[leg + 1] - p[leg]) / np.hypot(*(p[leg + 1] - p[leg]))
        on_leg = np.array([_on_segment(px, py, p[leg], p[leg + 1]) for px, py in zip(profile.x, profile.y)])
        on_leg[-1] = leg == 2  # the end point carries the last leg's direction
        start_of_next = np.isclose(profile.x, p[leg + 1][0]) & np.isclose(profile.y, p[leg + 1][1])
        on_leg &= ~start_of_next | (leg == 2)
        assert_allclose(profile.slope[on_leg], math.atan(a * u[0] + b * u[1]), atol=1e-6)  # the 1e-6 rad
        assert_allclose(profile.cross_slope[on_leg], math.atan(-(a * u[1] - b * u[0])), atol=1e-6)
    # a local frame has no scale factor: the ground length is the polyline's length
    assert_allclose(profile.length, route.length, rtol=1e-12)  # sums of the same steps
    assert_allclose(profile.elevation, a * profile.x + b * profile.y + 10.0, atol=1e-9)  # bilinear holds a plane


def _on_segment(x, y, a, b):
    ab, ap = b - a, np.array([x, y]) - a
    t = float(ap @ ab / (ab @ ab))
    return -1e-12 <= t <= 1 + 1e-12 and abs(ab[0] * ap[1] - ab[1] * ap[0]) < 1e-6


def test_cross_slope_sign_by_hand():
    # heading north over z = 0.1 x: the ground rises to the east, the right: it falls to the left, so the
    # cross slope is negative, atan(-0.1) = -0.0996687 rad; along-track it is flat
    site = _plane_site(0.1, 0.0, 0.0)
    profile = Route.from_points([[300.0, 400.0], [300.0, 800.0]]).profile(site, spacing=10.0)
    assert_allclose(profile.cross_slope, -0.0996687, atol=1e-7)  # rounding of the written value
    assert_allclose(profile.slope, 0.0, atol=1e-12)  # exact zero up to rounding
    slope, azimuth = site.slope_at(300.0, 400.0)
    assert_allclose(slope, math.atan(0.1), atol=1e-12)
    assert_allclose(azimuth, 1.5 * math.pi, atol=1e-12)  # downhill is west: 270 deg clockwise from north


def test_a_one_pixel_spike_is_found_at_the_pixel_centre():
    z = np.zeros((50, 80))
    z[20, 37] = 5.0
    site = SiteMap.from_arrays(z, 4.0, origin=(0.0, 0.0), soil_class=np.ones(z.shape, int), classes=_classes())
    # row 20 lies at y = -80 m; column 37 at x = 148 m
    profile = Route.from_points([[10.0, -80.0], [300.0, -80.0]]).profile(site, spacing=0.5)
    k = int(np.argmax(profile.elevation))
    assert profile.elevation[k] == 5.0
    assert (profile.x[k], profile.y[k]) == (148.0, -80.0)
    assert_allclose(profile.distance[k], 138.0, atol=1e-9)  # 148 - 10 m
    assert site.elevation_at(148.0, -80.0) == 5.0
    assert_allclose(site.elevation_at(150.0, -80.0), 2.5, atol=1e-12)  # halfway to the next centre


def _stereo_k(x, y):
    # south polar stereographic, k0 = 1 at the pole: colatitude chi = 2 atan(r / 2R), k = 1 / cos^2(chi / 2)
    chi = 2.0 * np.arctan(np.hypot(x, y) / (2.0 * MOON_RADIUS))
    return 1.0 / np.cos(chi / 2.0) ** 2, chi


def _great_circle(x0, y0, x1, y1):
    # longitudes from x = r sin(lon), y = r cos(lon); latitude -90 deg + chi; haversine on the sphere
    (_, c0), (_, c1) = _stereo_k(x0, y0), _stereo_k(x1, y1)
    lat0, lat1 = -math.pi / 2 + c0, -math.pi / 2 + c1
    lon0, lon1 = math.atan2(x0, y0), math.atan2(x1, y1)
    h = math.sin((lat1 - lat0) / 2) ** 2 + math.cos(lat0) * math.cos(lat1) * math.sin((lon1 - lon0) / 2) ** 2
    return 2.0 * MOON_RADIUS * math.asin(math.sqrt(h))


def test_iau_2015_south_polar_stereographic_near_85_south():
    # r = 2 R tan(5 deg / 2) = 151713.04 m is 85 deg S on the reference meridian
    a, b = 0.02, 0.04
    site = _plane_site(a, b, -1000.0, origin=(-6000.0, 158000.0), spacing=20.0, shape=(700, 601),
                       crs="IAU_2015:30135")
    route = Route.from_points([[-5000.0, 151713.0], [5000.0, 151713.0]])
    profile = route.profile(site, spacing=5.0)
    k, _ = _stereo_k(profile.x, profile.y)
    # the scale factor is 1.0019 here: without it slopes and lengths are off by 0.19 %
    assert_allclose(profile.slope, np.arctan(k * a), atol=1e-6)   # heading east, u = (1, 0)
    assert_allclose(profile.cross_slope, np.arctan(k * b), atol=1e-6)   # right is south: -(a*0 - b*1)
    geodesic = _great_circle(-5000.0, 151713.0, 5000.0, 151713.0)
    assert abs(profile.length / geodesic - 1.0) < 5e-4   # the 0.05 %
    assert abs(route.length / geodesic - 1.0) > 1.5e-3   # map length is off by about 0.19 %


def test_geographic_systems_are_refused_with_the_fix():
    with pytest.raises(MapError, match="geographic.*gdalwarp -t_srs IAU_2015:30135"):
        _plane_site(0, 0, 0, crs="IAU_2015:30100")


def test_routes_from_geojson_csv_and_toml(tmp_path):
    points = [[150.0, 850.0], [700.0, 700.0]]
    (tmp_path / "r.geojson").write_text(json.dumps({"type": "Feature", "properties": {},
                                                    "geometry": {"type": "LineString", "coordinates": points}}))
    (tmp_path / "r.csv").write_text("x [m],y [m]\n150,850\n700,700\n")
    (tmp_path / "r.toml").write_text("waypoints = [[150.0, 850.0], [700.0, 700.0]]\n")
    for name in ("r.geojson", "r.csv", "r.toml"):
        assert Route.read(tmp_path / name).points.tolist() == points
    # sqrt(550^2 + 150^2) = 570.0877 m
    assert_allclose(Route.read(tmp_path / "r.csv").length, 570.0877, atol=1e-4)  # rounding of the written value
    (tmp_path / "bad.csv").write_text("east,north\n1,2\n3,4\n")
    with pytest.raises(MapError, match=r"bad.csv \[x \[m\]\].*no column 'x \[m\]'"):
        Route.read(tmp_path / "bad.csv")
    (tmp_path / "poly.geojson").write_text(json.dumps({"type": "Polygon", "coordinates": [points]}))
    with pytest.raises(MapError, match="must be a GeoJSON LineString"):
        Route.read(tmp_path / "poly.geojson")


def test_routes_off_the_map_or_over_missing_data_name_the_distance():
    site = _plane_site(0.0, 0.0, 0.0)
    with pytest.raises(MapError, match=r"leaves the map at about 699.0 m along it"):
        # the centres end at 100 + 399 * 2 = 898 m: the sample at 899 m, 699 m along, is off
        Route.from_points([[200.0, 500.0], [1000.0, 500.0]]).profile(site)
    z = site.elevation.copy()
    z[200, 150] = np.nan      # x = 400, y = 500
    holed = SiteMap.from_arrays(z, 2.0, origin=(100.0, 900.0), soil_class=np.ones(z.shape, int), classes=_classes())
    with pytest.raises(MapError, match=r"missing elevation .* at 198.0 m along it"):
        Route.from_points([[200.0, 500.0], [800.0, 500.0]]).profile(holed)  # first sample touching x = 398 m
    classes = np.ones(z.shape, int)
    classes[200, 200] = 0     # x = 500
    gap = SiteMap.from_arrays(site.elevation, 2.0, origin=(100.0, 900.0), soil_class=classes, classes=_classes())
    with pytest.raises(MapError, match=r"soil class 0 \(no data\) at 299.0 m"):
        Route.from_points([[200.0, 500.0], [800.0, 500.0]]).profile(gap)   # the pixel spans x 499 to 501 m


def test_layers_on_different_grids_are_refused():
    with pytest.raises(MapError, match="layers must share one grid"):
        SiteMap.from_arrays(np.zeros((10, 10)), 1.0, soil_class=np.ones((10, 11), int), classes=_classes())


def test_two_class_boundary_is_exact():
    classes = _classes()
    classes[2] = SoilClass(2, "other", dict(classes[1].values, cohesion=500.0))
    soil = np.ones((5, 1200), int)
    soil[:, 400:] = 2                              # pixel 400 spans x 399.5 to 400.5 with origin 0: edge 399.5
    site = SiteMap.from_arrays(np.zeros((5, 1200)), 1.0, origin=(0.5, 0.0), soil_class=soil, classes=classes)
    terrain = Route.from_points([[0.5, -2.0], [1000.5, -2.0]]).profile(site).terrain()
    # origin 0.5: pixel 399 spans 399 to 400 m, pixel 400 from 400 m; the route starts at x = 0.5 m: 399.5 m along
    assert terrain.zone_start.tolist() == [0.0, 399.5]
    assert terrain.distance.tolist() == [0.0, 1000.0]       # flat: two profile points


def test_lunar_polar_stereographic_needs_no_pyproj(monkeypatch):
    import sys

    from terramech.maps import crs

    x, y = np.array([-5000.0, 0.0, 6000.0]), np.array([151713.0, 121187.3, -90000.0])
    with_pyproj = crs.scale_factor("IAU_2015:30135", x, y)
    lon_p, lat_p = crs.to_lonlat("IAU_2015:30135", x, y)
    monkeypatch.setitem(sys.modules, "pyproj", None)          # as after pip install terramech (no extra)
    assert crs._pyproj_or_none() is None
    # two paths agree; pyproj's Tissot factors are numerical derivatives, good to about 1e-11
    assert_allclose(crs.scale_factor("IAU_2015:30135", x, y), with_pyproj, rtol=1e-9)
    lon, lat = crs.to_lonlat("IAU_2015:30135", x, y)
    assert_allclose(lon, lon_p, atol=1e-9)    # degrees; both are closed forms on the sphere
    assert_allclose(lat, lat_p, atol=1e-9)
    assert crs.check_projected("IAU_2015:30135", "test") == "IAU_2015:30135"
    with pytest.raises(MapError, match=r'needs pyproj: pip install "terramech\[maps\]"'):
        crs.check_projected("EPSG:32633", "test")


# ----------------------------------------------------------------------------- site files


def _write_site(folder, layers, grid=True, crs="LOCAL", extra=""):
    grid_text = '[grid]\nspacing = "2 m"\norigin = ["0 m", "0 m"]\n' if grid else ""
    text = (f'[site]\nname = "t"\ncrs = "{crs}"\n{grid_text}{layers}\n'
            '[[classes]]\nid = 1\npreset = "lunar-white-paper"\n')
    (folder / "site.toml").write_text(text + extra)
    return folder / "site.toml"


NPZ_LAYERS = ('[layers.elevation]\nfile = "a.npz"\narray = "z"\nunits = "cm"\n'
              '[layers.soil_class]\nfile = "a.npz"\narray = "c"\n')


def test_npz_site_file_reads_with_units_and_grid(tmp_path):
    np.savez(tmp_path / "a.npz", z=np.full((4, 5), 250, np.int16), c=np.ones((4, 5), np.int8))
    site = SiteMap.read(_write_site(tmp_path, NPZ_LAYERS))
    assert site.elevation[0, 0] == 2.5          # 250 cm
    assert site.bounds == (0.0, -6.0, 8.0, 0.0)  # 5 columns and 4 rows of 2 m pixels from the NW centre
    assert site.soil_class_at(3.0, -1.0) == 1


@pytest.mark.parametrize("layers, grid, key, message", [
    ('[layers.elevation]\nfile = "a.npz"\narray = "z"\n', True, "layers.elevation", "elevation has no unit"),
    (NPZ_LAYERS.replace('array = "c"', 'array = "wide"'), True, "layers.soil_class", "on another grid"),
    (NPZ_LAYERS, False, "grid", "array layers need \\[grid\\]"),
    (NPZ_LAYERS.replace('file = "a.npz"\narray = "z"', 'file = "missing.npz"\narray = "z"'), True,
     "layers.elevation", "not found"),
])
def test_bad_site_files_name_the_file_and_key(tmp_path, layers, grid, key, message):
    np.savez(tmp_path / "a.npz", z=np.zeros((4, 5)), c=np.ones((4, 5), np.int8), wide=np.ones((4, 6), np.int8))
    path = _write_site(tmp_path, layers, grid=grid)
    with pytest.raises(MapError, match=rf"site.toml \[{key}\]: .*{message}"):
        SiteMap.read(path)


def test_geotiff_layers_in_iau_2015_30135(tmp_path):
    from terramech.maps.geotiff import write_geotiff

    z = np.arange(20.0).reshape(4, 5)
    write_geotiff(tmp_path / "z.tif", z, (5.0, 5.0), (1000.0, 150000.0), "IAU_2015:30135", unit="metre")
    write_geotiff(tmp_path / "c.tif", np.ones((4, 5), np.uint8), (5.0, 5.0), (1000.0, 150000.0), "IAU_2015:30135",
                  nodata=0)
    layers = '[layers.elevation]\nfile = "z.tif"\n[layers.soil_class]\nfile = "c.tif"\n'
    site = SiteMap.read(_write_site(tmp_path, layers, grid=False, crs="IAU_2015:30135"))
    assert site.origin == (1000.0, 150000.0) and site.spacing == (5.0, 5.0)   # the pixel centre, not its corner
    assert site.elevation_at(1005.0, 150000.0) == 1.0                           # row 0, column 1
    write_geotiff(tmp_path / "g.tif", z, (0.01, 0.01), (10.0, -85.0), "IAU_2015:30100")   # longitude/latitude
    layers = '[layers.elevation]\nfile = "g.tif"\nunits = "m"\n'
    with pytest.raises(MapError, match="geographic .*gdalwarp"):
        SiteMap.read(_write_site(tmp_path, layers, grid=False, crs="IAU_2015:30135"))


def test_rotated_geotiff_is_refused(tmp_path):
    import rasterio
    from rasterio.transform import Affine

    with rasterio.open(tmp_path / "r.tif", "w", driver="GTiff", height=4, width=5, count=1, dtype="float64",
                       crs="EPSG:32633", transform=Affine(5.0, 1.0, 0.0, 0.5, -5.0, 0.0)) as dst:
        dst.write(np.zeros((4, 5)), 1)
    layers = '[layers.elevation]\nfile = "r.tif"\nunits = "m"\n'
    with pytest.raises(MapError, match=r"\[layers.elevation\]: r.tif is a rotated grid"):
        SiteMap.read(_write_site(tmp_path, layers, grid=False, crs="EPSG:32633"))


def test_synthetic_site_is_deterministic_and_labelled(tmp_path):
    from terramech.maps.synth import HURST, synth_site, write_site

    a = synth_site(200.0, 2.0, 5)
    b = synth_site(200.0, 2.0, 5)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
    assert set(np.unique(a[1]).tolist()) <= {1, 2, 3, 4}
    path = write_site(tmp_path / "s", 200.0, 2.0, 5, fmt="npz")
    assert path.read_text().startswith("# SYNTHETIC site")
    site = SiteMap.read(path)
    assert site.synthetic and HURST == 0.9 and "SYNTHETIC" in site.description
    assert np.abs(site.elevation - a[0]).max() <= 0.005    # stored in whole centimetres: half a centimetre


def test_synthetic_relief_has_the_hurst_exponent():
    # the structure function of a self-affine surface grows as lag^(2H): fit its slope over 4 to 64 m
    from terramech.maps.synth import HURST, RMS_AT_10M, _fractal

    z = _fractal((512, 512), 2.0, np.random.default_rng(3))
    lags = np.array([2, 4, 8, 16, 32])
    s = [np.mean((z[:, k:] - z[:, :-k]) ** 2) for k in lags]
    slope = np.polyfit(np.log(lags * 2.0), np.log(s), 1)[0]
    assert abs(slope / 2 - HURST) < 0.1      # one realisation of a 1 km square: the fitted H scatters by a few 0.01
    rms10 = math.sqrt(0.5 * (np.mean((z[:, 5:] - z[:, :-5]) ** 2) + np.mean((z[5:] - z[:-5]) ** 2)))
    assert abs(rms10 - RMS_AT_10M) < 1e-9    # scaled to it exactly
