"""Speed of site maps, random fields and route studies.

Not a test (the machine is shared and noisy): run it by hand,

    python benchmarks/bench_maps.py [--realisations 100] [--json benchmarks/results/bench_maps.json]

What it measures (CPU time is ``time.process_time`` of this process, wall time
``time.perf_counter``; medians of repeated rounds where a figure is cheap):

1. **sampling**: ``Route.profile`` of a 10 km polyline (5 km + 5 km + 5 m legs, 1 m samples) on a
   3200 x 3200 map at 5 m, in a local frame and in IAU_2015:30135 (pyproj's scale factor
   at every sample); the baseline in the same run is ``scipy.ndimage.map_coordinates``
   (order 1) of the same points, elevation only;
2. **fields**: one realisation of four soil parameters over a 10 km x 1 km corridor at 5 m
   (four latent fields of 200 x 2000 cells from their circulant embeddings), first with the
   embeddings computed (a new study) and then with them cached (every later realisation);
   the baseline is gstools' default generator (``gstools.SRF``, randomisation method) on a
   100 x 1000 grid, the same model, scaled to the corridor's 400 000 cells;
3. **route study**: ``terramech.study.route.route_study`` of a 10 km route over a gently
   rough synthetic strip with four uncertain parameters, ``--realisations`` realisations on
   the local pool (every core), wall time extrapolated to 1000 realisations (the runs are
   independent: the cost grows linearly); the CPU time of a fifth of them in this process
   on one numba thread (what a realisation costs a core, whatever else runs) and that
   process's peak resident memory (``ru_maxrss``, one worker's worth; the pool holds one
   such process per core and the parent); and a quarter of the realisations on a Dask
   LocalCluster with 1 and then 2 workers;
4. **synth**: ``terramech.maps.synth.synth_site`` of the 4 km^2 site at 1 m (2000 x 2000).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_study import machine  # noqa: E402


def _median_cpu(function, rounds=5):
    times = []
    for _ in range(rounds):
        start = time.process_time()
        function()
        times.append(time.process_time() - start)
    return statistics.median(times), min(times)


def sampling() -> dict:
    from scipy.ndimage import map_coordinates

    from terramech.maps import Route, SiteMap, SoilClass
    from terramech.soil import SoilParameter

    rng = np.random.default_rng(1)
    n, dx = 3200, 5.0
    z = np.cumsum(rng.standard_normal((n, n)), axis=1) * 0.01
    lunar = SoilParameter.from_preset("lunar-white-paper")
    values = {k: getattr(lunar, k) for k in ("k_c", "k_phi", "n", "cohesion", "friction_angle", "unit_weight",
                                              "shear_modulus")}
    classes = {1: SoilClass(1, "lunar", values)}
    points = [[1000.0, -1000.0], [5000.0, -4000.0], [8000.0, -8000.0], [8000.0 + 3.0, -8000.0 - 4.0]]  # 10 km + 5 m
    out = {}
    for crs, origin in (("LOCAL", (0.0, 0.0)), ("IAU_2015:30135", (0.0, 130000.0))):
        site = SiteMap.from_arrays(z, dx, origin=origin, crs=crs, soil_class=np.ones((n, n), np.int8),
                                   classes=classes)
        offset = np.array(origin)
        route = Route.from_points(np.array(points) + offset)
        profile = route.profile(site, 1.0)
        median, low = _median_cpu(lambda route=route, site=site: route.profile(site, 1.0))
        out[crs] = {"samples": int(profile.x.size), "length_m": profile.length, "cpu_median_s": median,
                    "cpu_min_s": low}
    x, y, _, _ = Route.from_points(points).sample_points(1.0)
    coords = np.vstack([(0.0 - y) / dx, x / dx])
    base, _ = _median_cpu(lambda: map_coordinates(z, coords, order=1))
    out["baseline_map_coordinates_cpu_s"] = base
    return out


def fields() -> dict:
    from terramech.fields import circulant_embedding, field_rng, standard_fields

    shape, dx = (200, 2000), 5.0
    models = [30.0, 20.0, 40.0, 25.0]     # four parameters, four correlation lengths [m]

    def realisation(index):
        return [standard_fields(circulant_embedding(shape, dx, ell), 1, field_rng(1, index, 1, j))[0]
                for j, ell in enumerate(models)]

    circulant_embedding.cache_clear()
    start = time.process_time()
    realisation(0)
    first = time.process_time() - start
    median, low = _median_cpu(lambda: realisation(1), rounds=7)
    import gstools

    model = gstools.Exponential(dim=2, var=1.0, len_scale=30.0)
    srf = gstools.SRF(model, seed=1)
    gx, gy = np.arange(1000) * dx, np.arange(100) * dx
    start = time.process_time()
    srf.structured([gy, gx])
    gstools_cpu = time.process_time() - start
    cells = shape[0] * shape[1]
    return {"shape": list(shape), "spacing_m": dx, "parameters": len(models), "first_cpu_s": first,
            "cached_cpu_median_s": median, "cached_cpu_min_s": low,
            "gstools_cpu_s_100x1000": gstools_cpu, "gstools_cpu_s_scaled": gstools_cpu * cells / 1e5 * len(models)}


def _strip(folder: Path) -> Path:
    """A 10.1 km x 400 m strip of gentle fractal relief, one soil class with four uncertain parameters."""
    import tomli_w

    from terramech.config import read_toml, scenario_path
    from terramech.maps import synth

    rng = np.random.default_rng(7)
    dx = 5.0
    z = synth._fractal((80, 2048), dx, rng) * 0.3          # about a 1 deg RMS slope
    np.savez(folder / "site.npz", elevation=z, soil_class=np.ones(z.shape, np.int8))
    def block(distribution, spread, length):
        return {"distribution": distribution, **spread, "correlation": "exponential", "length": length}

    site = {"site": {"name": "benchmark strip", "crs": "LOCAL", "synthetic": True},
            "grid": {"spacing": "5 m", "origin": ["0 m", "395 m"]},
            "layers": {"elevation": {"file": "site.npz", "array": "elevation", "units": "m"},
                       "soil_class": {"file": "site.npz", "array": "soil_class"}},
            "classes": [{"id": 1, "name": "uncertain regolith", "preset": "lunar-white-paper", "uncertainty": {
                "cohesion": block("lognormal", {"cov": 0.2}, "30 m"),
                "friction_angle": block("truncnorm", {"sd": "1 deg", "low": "28 deg", "high": "40 deg"}, "30 m"),
                "k_phi": block("lognormal", {"cov": 0.2}, "40 m"),
                "shear_modulus": block("lognormal", {"cov": 0.2}, "25 m")}}]}
    (folder / "site.toml").write_text(tomli_w.dumps(site))
    data = read_toml(scenario_path("apollo15-traverse"))
    data["terrain"] = {"site": "site.toml", "spacing": "5 m",
                       "route": {"name": "10 km", "waypoints": [[20.0, 200.0], [10020.0, 200.0]]}}
    data["simulation"]["time_limit"] = "3 h"
    (folder / "scenario.toml").write_text(tomli_w.dumps(data))
    return folder / "scenario.toml"


def route_studies(realisations: int) -> dict:
    import logging

    import distributed

    from terramech.study.execution import default_workers
    from terramech.study.route import route_study

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        scenario = _strip(Path(tmp))
        # in this process, one numba thread: what a realisation costs a core, and a worker's memory
        route_study(str(scenario), samples=1, seed=99, workers=1, plots=False)     # the kernel loaded
        inproc = max(2, realisations // 5)
        start, cpu = time.perf_counter(), time.process_time()
        route_study(str(scenario), samples=inproc, seed=3, workers=1, plots=False)
        in_wall, in_cpu = time.perf_counter() - start, time.process_time() - cpu
        worker_peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
        cores = default_workers()
        start = time.perf_counter()
        study = route_study(str(scenario), samples=realisations, seed=1, out=Path(tmp) / "out")
        wall = time.perf_counter() - start
        route = study.summary["routes"][0]
        per = in_cpu / inproc
        out["pool"] = {"realisations": realisations, "workers": study.summary["execution"]["workers"],
                       "wall_s": wall, "extrapolated_1000_wall_s": wall / realisations * 1000.0,
                       "in_process_realisations": inproc, "in_process_wall_s": in_wall,
                       "cpu_per_realisation_s": per, "cpu_1000_on_all_cores_s": per * 1000.0 / cores,
                       "peak_rss_one_process_mb": worker_peak,
                       "peak_rss_estimate_mb": worker_peak * (cores + 1),
                       "route_length_m": route["length"], "termination_counts": route["termination_counts"],
                       "p_stuck": route["p_stuck"]}
        quarter = max(4, realisations // 4)
        scaling = []
        for workers in (1, 2):
            with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                          dashboard_address=":0", silence_logs=logging.CRITICAL) as cluster:
                route_study(str(scenario), samples=2, seed=99, scheduler=cluster.scheduler_address, plots=False)
                start = time.perf_counter()
                route_study(str(scenario), samples=quarter, seed=2, scheduler=cluster.scheduler_address,
                            plots=False)
                scaling.append({"workers": workers, "realisations": quarter, "wall_s": time.perf_counter() - start})
        out["dask"] = scaling
        out["dask_speedup_2_over_1"] = scaling[0]["wall_s"] / scaling[1]["wall_s"]
    return out


def synth() -> dict:
    from terramech.maps.synth import synth_site

    start, wall = time.process_time(), time.perf_counter()
    z, soil, _ = synth_site(2000.0, 1.0, 1)
    return {"shape": list(z.shape), "cpu_s": time.process_time() - start, "wall_s": time.perf_counter() - wall}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--realisations", type=int, default=100)
    parser.add_argument("--json", default=str(Path(__file__).parent / "results" / "bench_maps.json"))
    args = parser.parse_args()
    report = {"machine": machine(), "load_average_start": os.getloadavg(), "date": time.strftime("%Y-%m-%d")}
    report["sampling"] = sampling()
    report["fields"] = fields()
    report["synth"] = synth()
    report["route_study"] = route_studies(args.realisations)
    report["load_average_end"] = os.getloadavg()
    print(json.dumps(report, indent=2))
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
