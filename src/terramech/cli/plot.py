"""``terramech plot DIR [--out OUTDIR]``: redraw the figures of a saved run without running it again."""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["register"]


def register(subparsers):
    parser = subparsers.add_parser(
        "plot", help="redraw dashboard.png and profile.png of a saved results directory",
        description="Redraw every figure (dashboard.png, profile.png) of a results directory written by "
                    "'terramech run', from its summary.json, config.toml and timeseries.csv.")
    parser.add_argument("directory", metavar="DIR", help="results directory written by 'terramech run'")
    parser.add_argument("--out", metavar="OUTDIR", help="directory to write the figures into (default: DIR)")
    parser.set_defaults(handler=handle)


def handle(args) -> int:
    from ..cli import UsageError
    from ..errors import TerramechError
    from ..plotting import MISSING_MATPLOTLIB, plot_result
    from ..sim.results import load_result

    directory = Path(args.directory)
    if not directory.is_dir():
        raise UsageError(f"terramech plot: error: DIR {args.directory!r} is not a directory; give a results "
                         "directory written by 'terramech run'")
    result = load_result(directory)            # TerramechError (exit 2) if it is not a complete result
    try:
        written = plot_result(result, args.out)
    except ImportError as error:
        if str(error) != MISSING_MATPLOTLIB:
            raise
        raise UsageError(f"terramech plot: error: {MISSING_MATPLOTLIB}") from None
    except TerramechError:
        raise
    except ValueError as error:                # an empty timeseries, or a config.toml that is not valid
        raise TerramechError(f"{directory}: {error}") from None
    except OSError as error:
        print(f"terramech plot: error: cannot write {args.out or directory}: {error.strerror or error}",
              file=sys.stderr)
        return 1
    for path in written:
        print(path)
    return 0
