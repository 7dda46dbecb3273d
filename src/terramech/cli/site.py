"""``terramech site synth --size SIZE --spacing DX --seed S --out DIR``: write a SYNTHETIC site map."""

from __future__ import annotations

from pathlib import Path

__all__ = ["register"]


def register(subparsers):
    parser = subparsers.add_parser("site", help="site maps: make a synthetic one (site synth)",
                                   description="Site maps for terramech route.")
    actions = parser.add_subparsers(dest="action", metavar="ACTION", parser_class=type(parser))
    synth = actions.add_parser(
        "synth", help="write a deterministic SYNTHETIC lunar site (elevation, soil classes, site.toml)",
        description="Write a SYNTHETIC site (not a measurement of any place): fractal relief with Hurst exponent "
                    "0.9 (Cai & Fa 2020), craters from the equilibrium size-frequency distribution, four soil classes "
                    "with stated uncertainty; GeoTIFF layers with the maps extra, else .npz.",
        epilog="example: terramech site synth --size 2km --spacing 1m --seed 1 --out my-site")
    synth.add_argument("--size", required=True, metavar="SIZE", help='side of the square site, e.g. "2 km"')
    synth.add_argument("--spacing", required=True, metavar="DX", help='pixel size, e.g. "1 m"')
    synth.add_argument("--seed", required=True, metavar="S", help="seed (the same seed gives the same site)")
    synth.add_argument("--out", required=True, metavar="DIR", help="directory to write (must not hold a site)")
    synth.add_argument("--format", choices=("auto", "geotiff", "npz"), default="auto",
                       help="layer files: geotiff (needs terramech[maps]), npz, or auto (geotiff when rasterio is "
                            "installed)")
    synth.set_defaults(handler=handle)
    parser.set_defaults(handler=lambda args: _no_action(parser))


def _no_action(parser):
    from . import UsageError

    raise UsageError("terramech site: error: give an action: terramech site synth --size 2km --spacing 1m --seed 1 "
                     "--out DIR")


def handle(args) -> int:
    from ..errors import ParameterError
    from ..maps.synth import write_site
    from ..study.montecarlo import check_seed
    from ..units import to_si
    from . import UsageError

    try:
        size = to_si(args.size, "m", field="--size")
        spacing = to_si(args.spacing, "m", field="--spacing")
    except ParameterError as error:
        raise UsageError(f"terramech site synth: error: {error}") from None
    seed = check_seed(args.seed)
    if not (spacing > 0 and size >= 20 * spacing):
        raise UsageError("terramech site synth: error: --size must be at least 20 pixels of --spacing, both positive")
    if (size / spacing) ** 2 > 1.2e8:
        raise UsageError(f"terramech site synth: error: {size / spacing:.0f} pixels a side is too large (at most "
                         "about 11 000); use a coarser --spacing")
    fmt = args.format
    if fmt == "auto":
        try:
            import rasterio  # noqa: F401

            fmt = "geotiff"
        except ImportError:
            fmt = "npz"
    out = Path(args.out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise UsageError(f"terramech site synth: error: --out {out} exists and is not empty; choose a new directory")
    path = write_site(out, size, spacing, seed, fmt=fmt, name=out.name)
    print(f"wrote a SYNTHETIC site ({size:g} m square at {spacing:g} m, seed {seed}, {fmt}): {path}")
    return 0
