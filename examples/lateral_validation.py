"""Both wheel models' sideways force against measured slip-angle runs: writes docs/lateral-validation.md.

    python examples/lateral_validation.py            compute; write the page and its figure
    python examples/lateral_validation.py --check    compute and compare with the page; exit 1 if it drifted
    python examples/lateral_validation.py --print    compute and print the page

The data are 189 measured runs of a rigid smooth wheel in dry sand (CMU Robomechanics
Lab, Pavlov & Johnson 2022, MIT licence), bundled in terramech/data/experiments/.  Every
prediction uses the soil and wheel the data's authors report; nothing is fitted here.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from importlib import resources
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT / "src") not in sys.path:
    sys.path.insert(0, str(ROOT / "src"))

import terramech as tm  # noqa: E402

PAGE = ROOT / "docs" / "lateral-validation.md"
FIGURE = ROOT / "docs" / "img" / "lateral-validation.png"
DATA = "cmu-smooth-wheel-sand.csv"

# the authors' wheel and soil (the data's README): radius 58 mm, width 50 mm, smooth; lumped sinkage modulus
# 8000 kN/m^(n+2) (k_c = 0 here, k_phi = the lumped modulus), n = 1.46 + 0.01 s, c = 1 kPa, K = 21 mm,
# bulk density 1330 kg/m^3; the angle of repose 29 deg stands in for the friction angle (none is reported)
RADIUS, WIDTH = 0.058, 0.050
SOIL = dict(k_c=0.0, k_phi=8.0e6, n=1.46, cohesion=1000.0, friction_angle=math.radians(29.0),
            unit_weight=1330.0 * 9.81, shear_modulus=0.021)
N_SLOPE = 0.01
MODELS = ("white paper", "Wong–Reece")


def load_runs() -> dict:
    """The bundled runs as arrays by column name (units dropped from the header)."""
    text = resources.files("terramech.data").joinpath("experiments", DATA).read_text(encoding="utf-8")
    rows = list(csv.reader(text.splitlines()))
    names = [h.split(" ")[0] for h in rows[0]]
    values = np.array([[float(v) for v in row] for row in rows[1:]])
    return {name: values[:, i] for i, name in enumerate(names)}


def predict(runs: dict) -> dict:
    """Each model's drawbar pull, lateral force (against the lateral travel, as measured) and sinkage per run."""
    soil = tm.SoilParameter(**SOIL)
    contact = tm.WheelSoilContact(soil, tm.WheelParameter(diameter=2.0 * RADIUS, width=WIDTH))
    load, slip, beta = runs["normal_load"], runs["slip"], np.radians(runs["slip_angle"])
    paper = tm.WheelResistance(contact).evaluate(load, slip=slip, slip_angle=beta)
    wong = tm.WongReeceResistance(contact, sinkage_exponent_slope=N_SLOPE).evaluate(load, slip=slip, slip_angle=beta)
    # the sensor's lateral force is positive against the lateral travel; terramech's is positive to the left
    return {name: dict(drawbar_pull=f.drawbar_pull, lateral_force=-f.lateral_force, sinkage=f.sinkage)
            for name, f in zip(MODELS, (paper, wong))}


def compute() -> dict:
    runs = load_runs()
    predictions = predict(runs)
    angles = sorted(set(runs["slip_angle"].tolist()))
    table = []
    for angle in angles:
        rows = runs["slip_angle"] == angle
        load = runs["normal_load"][rows]
        entry = dict(angle=angle, runs=int(rows.sum()), load=float(load.mean()))
        for quantity in ("lateral_force", "drawbar_pull", "sinkage"):
            measured = runs[quantity][rows]
            entry[quantity] = float(measured.mean() / (1.0 if quantity == "sinkage" else load.mean()))
            for name in MODELS:
                predicted = predictions[name][quantity][rows]
                error = predicted - measured
                entry[(name, quantity)] = float(predicted.mean() / (1.0 if quantity == "sinkage" else load.mean()))
                entry[(name, quantity, "rmse")] = float(np.sqrt(np.mean(error * error)))
                entry[(name, quantity, "bias")] = float(np.mean(error / (1.0 if quantity == "sinkage" else load)))
        table.append(entry)
    overall = {}
    for name in MODELS:
        for quantity in ("lateral_force", "drawbar_pull"):
            error = predictions[name][quantity] - runs[quantity]
            overall[(name, quantity)] = float(np.sqrt(np.mean(error * error)))
    return dict(runs=runs, predictions=predictions, table=table, overall=overall)


def _g(x, digits=3):
    return f"{x:.{digits}g}" if abs(x) >= 1e-3 else f"{x:.1e}" if x else "0"


def _fails(figures: dict, name: str) -> str:
    """Where the model misses, with its numbers, from the table."""
    t = figures["table"]
    lat = [(e[(name, "lateral_force", "bias")], e["angle"]) for e in t if e["angle"] > 0.0]
    worst_lat = max(lat, key=lambda p: abs(p[0]))
    dp_bias = [e[(name, "drawbar_pull", "bias")] for e in t]
    z = [(e[(name, "sinkage")] / e["sinkage"], e["angle"]) for e in t]
    low_z = min(z)
    e90 = t[-1]
    parts = [
        f"Lateral force off by {worst_lat[0]:+.2f} W on average at {worst_lat[1]:.0f}° (its worst slip angle); "
        f"at 90° it predicts {e90[(name, 'lateral_force')]:.2f} W against the measured {e90['lateral_force']:.2f} W",
        f"drawbar pull off by {min(dp_bias):+.2f} W to {max(dp_bias):+.2f} W on average across the slip angles",
        f"sinkage {low_z[0]:.2f}× the measured at {low_z[1]:.0f}° (the lowest ratio)",
    ]
    return "; ".join(parts) + "."


def render(figures: dict) -> str:
    w = []
    w.append("# Sideways force against measured slip-angle runs\n")
    w.append("<!-- Generated by examples/lateral_validation.py; do not edit by hand. -->\n")
    w.append("Both wheel models' sideways extension ([model.md](model.md#beyond-the-paper-sideways-force)) "
             "against 189 measured steady-state runs of one rigid smooth wheel in dry sand, at slip angles 0–90° "
             "and slips from −1 (locked) to 0.9, three trials each. **Source:** Carnegie Mellon University "
             "Robomechanics Lab, C. Pavlov and A. M. Johnson (2022), data published with their Journal of "
             "Terramechanics model of high slip angle and skid, repository `robomechanics/3d-terramechanics` "
             "(MIT licence, Copyright 2022 Catherine Pavlov, Carnegie Mellon University); bundled as "
             "`terramech/data/experiments/cmu-smooth-wheel-sand.csv`.\n")
    w.append("**Parameters, all as the data's authors report them** (none fitted here): wheel radius 58 mm, "
             "width 50 mm, smooth; sinkage modulus 8000 kN/m^(n+2) lumped (k_c = 0, k_phi = 8000 kN/m^(n+2)), "
             "n = 1.46 (Wong–Reece: n = 1.46 + 0.01 |s|), cohesion 1 kPa, K = 21 mm, unit weight "
             "1330 kg/m³ × 9.81 m/s² = 13.0 kN/m³, friction angle 29° (their angle of repose: no friction angle "
             "is reported). The authors tuned the modulus, cohesion, K and n by hand to these same runs, for their "
             "own model. Slip is the data's (and terramech's, decision D24): (rω − |v|) / max(rω, |v|) with |v| "
             "the carriage speed along the travel. Loads were not controlled (16–26 N).\n")
    w.append("Forces are shown over the run's load W (mean over the runs of each slip angle); the measured lateral "
             "force is the force against the lateral travel. RMSE is over the runs, in newtons.\n")
    w.append("| slip angle | runs | mean W | lateral: measured | white paper | Wong–Reece | RMSE wp / WR | "
             "drawbar pull: measured | white paper | Wong–Reece | RMSE wp / WR | sinkage: measured | wp | WR |")
    w.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for e in figures["table"]:
        a, b = MODELS
        w.append(
            f"| {e['angle']:.0f}° | {e['runs']} | {e['load']:.1f} N "
            f"| {e['lateral_force']:.2f} W | {e[(a, 'lateral_force')]:.2f} W | {e[(b, 'lateral_force')]:.2f} W "
            f"| {_g(e[(a, 'lateral_force', 'rmse')])} / {_g(e[(b, 'lateral_force', 'rmse')])} N "
            f"| {e['drawbar_pull']:.2f} W | {e[(a, 'drawbar_pull')]:.2f} W | {e[(b, 'drawbar_pull')]:.2f} W "
            f"| {_g(e[(a, 'drawbar_pull', 'rmse')])} / {_g(e[(b, 'drawbar_pull', 'rmse')])} N "
            f"| {1000 * e['sinkage']:.1f} mm | {1000 * e[(a, 'sinkage')]:.1f} mm | {1000 * e[(b, 'sinkage')]:.1f} mm |")
    o = figures["overall"]
    w.append("")
    w.append(f"Over all 189 runs: lateral force RMSE {o[('white paper', 'lateral_force')]:.2f} N (white paper) and "
             f"{o[('Wong–Reece', 'lateral_force')]:.2f} N (Wong–Reece); drawbar pull RMSE "
             f"{o[('white paper', 'drawbar_pull')]:.2f} N and {o[('Wong–Reece', 'drawbar_pull')]:.2f} N.\n")
    w.append("![Measured and predicted lateral force and drawbar pull over load against slip, one column per slip "
             "angle](img/lateral-validation.png)\n")
    w.append("## Where each model fails\n")
    t = figures["table"]
    a, b = MODELS
    upto = [e for e in t if e["angle"] <= 30.0 and e["angle"] > 0.0]
    wr_dp = max(abs(e[(b, "drawbar_pull")] - e["drawbar_pull"]) for e in t if e["angle"] < 90.0)
    w.append(f"**White paper model.** {_fails(figures, a)} Its drawbar pull is far too low at every slip "
             f"angle (about {np.mean([e[(a, 'drawbar_pull')] for e in t]):.1f} W against "
             f"{np.mean([e['drawbar_pull'] for e in t]):.1f} W measured): on this small wheel eq. (17)'s "
             "bulldozing, whose edge terms do not shrink with the wheel, dominates the resistance, as it does "
             "for the LRV wheel ([model.md](model.md#known-limits-of-the-papers-model)). Its lateral force "
             "grows with the slip angle through the shared limit and the side's eq. (17) and is within "
             f"{max(abs(e[(a, 'lateral_force')] - e['lateral_force']) for e in t if e['angle'] < 90.0):.2f} W of "
             "the measured mean up to 75°, but eq. (8)'s sinkage stays near the static value while the measured "
             "wheel digs in at high slip angles, so at 90° it falls short.\n")
    w.append(f"**Wong–Reece model.** {_fails(figures, b)} Its mean drawbar pull is within {wr_dp:.2f} W of the "
             f"measured up to 75°; at 90° it predicts {t[-1][(b, 'drawbar_pull')]:.2f} W against "
             f"{t[-1]['drawbar_pull']:.2f} W. Its lateral force is within "
             f"{max(abs(e[(b, 'lateral_force')] - e['lateral_force']) for e in upto):.2f} W up to 30° and falls "
             "increasingly short beyond: the lateral shear saturates at the soil's strength and the sidewall term "
             "of Ishigami et al. acts only down to the sinkage of the planar solve, while the measured wheel "
             "sinks to 1.5–2.3× that depth at 60–90° and ploughs sand sideways; neither model has a "
             "slip-angle sinkage.\n")
    return "\n".join(w) + "\n"


def draw(figures: dict, path: Path = FIGURE) -> Path:
    from matplotlib.figure import Figure  # no pyplot: nothing global, headless (Agg) by construction

    runs, pred = figures["runs"], figures["predictions"]
    angles = [e["angle"] for e in figures["table"]]
    fig = Figure(figsize=(2.2 * len(angles), 5.2), layout="constrained")
    axes = fig.subplots(2, len(angles), sharey="row", sharex=True)
    for j, angle in enumerate(angles):
        rows = runs["slip_angle"] == angle
        order = np.argsort(runs["slip"][rows])
        s = runs["slip"][rows][order]
        load = runs["normal_load"][rows][order]
        for i, quantity in enumerate(("lateral_force", "drawbar_pull")):
            ax = axes[i, j]
            ax.plot(s, runs[quantity][rows][order] / load, "ko", ms=3, label="measured")
            for name, style in zip(MODELS, ("C0-", "C3--")):
                ax.plot(s, pred[name][quantity][rows][order] / load, style, lw=1.2, label=name)
            ax.grid(alpha=0.3)
            if i == 0:
                ax.set_title(f"{angle:.0f}°")
            if j == 0:
                ax.set_ylabel("lateral force / W" if i == 0 else "drawbar pull / W")
            if i == 1:
                ax.set_xlabel("slip")
    axes[0, 0].legend(fontsize=7)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    return path


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare with the page; exit 1 on drift")
    parser.add_argument("--print", action="store_true", help="print the page")
    parser.add_argument("--figure", type=Path, default=FIGURE, help="where to draw the figure")
    args = parser.parse_args(argv)
    figures = compute()
    page = render(figures)
    draw(figures, args.figure)
    if args.print:
        print(page, end="")
        return 0
    if args.check:
        if PAGE.read_text(encoding="utf-8") != page:
            print(f"{PAGE} is stale: run python examples/lateral_validation.py")
            return 1
        return 0
    PAGE.write_text(page, encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
