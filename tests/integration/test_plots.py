"""The figures of a run (``dashboard.png``, ``profile.png``), drawn headless and checked artist by artist.

Two short runs serve every test: a straight 40 m path (20 m level, 20 m at 8 deg) with a
second soil zone from 30 m and a 3 s stop at 10 m, which completes; and the built-in
slope-climb, which gets stuck.  Both are saved to disk, and the figures are drawn from
the saved directory, as ``terramech plot DIR`` draws them.
"""

from __future__ import annotations

import math
import re
import sys

import matplotlib
import numpy as np
import pytest
from numpy.testing import assert_allclose

import terramech
from terramech.cli import main
from terramech.plotting import rover as plots

matplotlib.use("Agg")  # no display in tests; the figures draw on the Agg canvas anyway

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
STOP_RUN = [
    'simulation.time_step="20 ms"', "simulation.record_every=1", 'controller.target_speed="2 m/s"',
    'terrain.segments=[{length = "20 m", slope = "0 deg"}, {length = "20 m", slope = "8 deg"}]',
    'terrain.soil=[{preset = "lunar-white-paper"}, {start = "30 m", preset = "lunar-sourcebook"}]',
    'controller.stops=[{position = "10 m", duration = "3 s"}]',
]
STUCK_RUN = ['simulation.time_step="20 ms"', "simulation.record_every=1"]
UNIT = re.compile(r"\[[^\]]+\]")     # "speed [m/s]", "slip [-]"


@pytest.fixture(scope="module")
def stop_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("plots") / "stop"
    outcome = terramech.run_scenario("apollo15-traverse", STOP_RUN, out, plots=False)
    assert outcome["summary"]["termination"] == "completed"
    return terramech.load_result(out), outcome


@pytest.fixture(scope="module")
def stuck_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("plots") / "stuck"
    outcome = terramech.run_scenario("slope-climb", STUCK_RUN, out, plots=False)
    assert outcome["summary"]["termination"] == "stuck"
    return terramech.load_result(out), outcome


def drawn(figure):
    """Draw a figure on the Agg canvas (layout and aspect are applied at draw time)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(figure).draw()
    return figure


def labelled_lines(ax):
    return [line for line in ax.get_lines() if not line.get_label().startswith("_")]


def legend_texts(ax):
    legend = ax.get_legend()
    return [text.get_text() for text in legend.get_texts()] if legend else []


def first_time_at(saved, position):
    """The first recorded time the rover's position reached ``position`` (read from the CSV columns)."""
    return float(saved["time"][np.argmax(saved["position"] >= position)])


# --------------------------------------------------------------------------- dashboard


@pytest.fixture(scope="module")
def dashboard(stop_run):
    saved, _ = stop_run
    return drawn(plots.dashboard_figure(plots.RunData.from_saved(saved)))


def test_dashboard_has_five_panels_every_axis_with_a_unit(dashboard):
    axes = dashboard.axes
    assert len(axes) == 5
    for ax in axes[:4]:
        assert UNIT.search(ax.get_ylabel()), ax.get_ylabel()
    assert [ax.get_ylabel() for ax in axes[:4]] == ["speed [m/s]", "slip [-]", "sinkage [mm]",
                                                    "torque at the wheel [N m]"]
    assert axes[-1].get_xlabel() == "time [s]"


def test_every_data_line_is_in_its_legend_and_every_legend_is_outside_the_axes(dashboard):
    renderer = dashboard.canvas.get_renderer()
    for ax in dashboard.axes:
        legend = ax.get_legend()
        assert legend is not None, ax.get_ylabel()
        texts = legend_texts(ax)
        for line in ax.get_lines():
            if len(line.get_xdata()) > 2:        # data, not a 2-point reference line
                assert line.get_label() in texts, (ax.get_ylabel(), line.get_label())
        # outside: the legend's box does not overlap the axes' box on the page
        assert not legend.get_window_extent(renderer).overlaps(ax.get_window_extent(renderer)), ax.get_ylabel()


def test_identical_left_and_right_wheels_are_one_line_named_so(dashboard, stop_run):
    saved, _ = stop_run
    # on a straight path both wheels of an axle see the same load: the CSV columns are equal
    assert np.array_equal(saved["axle1_left.slip"], saved["axle1_right.slip"])
    for ax in dashboard.axes[1:3]:
        labels = [line.get_label() for line in labelled_lines(ax)]
        assert labels == ["axle 2 (rear), left = right", "axle 1 (front), left = right"], ax.get_ylabel()


def test_wheels_that_differ_get_a_line_each_told_apart_by_style():
    values = np.array([[0.1, 0.2, 0.3, 0.3], [0.1, 0.25, 0.3, 0.3]])     # axle 2 differs, axle 1 agrees
    groups = plots._wheel_groups(["axle2_left", "axle2_right", "axle1_left", "axle1_right"], values)
    assert [(label, style) for label, _, style, _ in groups] == [
        ("axle 2 (rear) left", "-"), ("axle 2 (rear) right", "--"), ("axle 1 (front), left = right", "-")]
    assert groups[0][1] == groups[1][1] != groups[2][1]        # colour: the axle; style: the side
    same = np.array([[0.1, 0.1, 0.1, 0.1], [0.2, 0.2, 0.2, 0.2]])   # a braked rover: every wheel alike
    assert [g[0] for g in plots._wheel_groups(["axle2_left", "axle2_right", "axle1_left", "axle1_right"], same)] == \
        ["all wheels"]


def test_torque_panel_draws_the_motor_limit_of_the_torque_speed_line(dashboard, stop_run):
    saved, _ = stop_run
    ax = dashboard.axes[3]
    limit = next(line for line in ax.get_lines() if line.get_label() == "axle 1 (front), left = right: motor limit "
                                                                        "(torque-speed line, rated power)")
    # LRV drive: stall torque at the wheel 1.9 N m * 80 = 152 N m; no-load wheel speed
    # 10000 rpm / 80 = 10000 * 2 pi / 60 / 80 = 13.0900 rad/s; line = 152 (1 - omega / 13.09), clipped to
    # [0, 152]; the rated 186 W caps it at 186 W / omega where the wheel turns forward
    omega = saved["axle1_left.angular_speed"]
    line = 152.0 * np.clip(1.0 - omega / (10000 * 2 * math.pi / 60 / 80), 0.0, 1.0)
    expected = np.where(omega > 0.0, np.minimum(line, 186.0 / np.where(omega > 0.0, omega, 1.0)), line)
    assert_allclose(limit.get_ydata(), expected, rtol=1e-12)   # same arithmetic, rounding only
    assert np.any(expected < line)                             # the power cap is on the plot, not only the line


def test_torque_limits_ignore_the_start_transient_and_mark_it(stuck_run):
    saved, _ = stuck_run
    ax = drawn(plots.dashboard_figure(plots.RunData.from_saved(saved))).axes[3]
    low, high = ax.get_ylim()
    motor = saved["axle1_left.motor_torque"]
    later = saved["time"] >= saved["time"][0] + plots.START_TRANSIENT
    assert motor.max() > high                      # the standing start asks for more than the axis shows ...
    assert low <= motor[later].min() and motor[later].max() <= high      # ... everything after it is on scale
    assert "start transient (first 1 s, off scale)" in [str(p.get_label()) for p in ax.patches]
    assert "start transient (first 1 s, off scale)" in legend_texts(ax)


def test_a_start_within_the_scale_is_not_marked(dashboard, stop_run):
    # the stop run brakes with 150 N m and holds the stall torque at rest: the start spike fits the axis
    saved, _ = stop_run
    ax = dashboard.axes[3]
    low, high = ax.get_ylim()
    assert low <= -saved["axle1_left.brake_torque"].max() and saved["axle1_left.motor_torque"].max() <= high
    assert not any("start transient" in str(p.get_label()) for p in ax.patches)


def test_segment_and_soil_boundaries_and_the_stop_are_marked_on_every_time_plot(dashboard, stop_run):
    saved, _ = stop_run
    segment = first_time_at(saved, 20.0)            # 20 m level: the climb starts at x = 20 m
    zone = first_time_at(saved, 30.0)               # the second soil zone starts at 30 m
    halted = saved["time"][saved["target_speed"] == 0.0]
    for ax in dashboard.axes:
        verticals = {round(float(line.get_xdata()[0]), 9) for line in ax.get_lines()
                     if len(line.get_xdata()) == 2 and line.get_xdata()[0] == line.get_xdata()[1]}
        assert round(segment, 9) in verticals and round(zone, 9) in verticals, ax.get_ylabel()
        spans = [p for p in ax.patches if p.get_facecolor()[:3] == matplotlib.colors.to_rgb("0.85")]
        assert len(spans) == 1
        x0, x1 = spans[0].get_x(), spans[0].get_x() + spans[0].get_width()
        assert (x0, x1) == (halted[0], halted[-1])
    top = legend_texts(dashboard.axes[0])
    assert {"terrain segment boundary", "soil zone boundary", "stop (target speed 0)"} <= set(top)
    assert {"0°", "+8.0°"} <= {text.get_text() for text in dashboard.axes[0].texts}


def test_regime_legend_lists_the_four_regimes_with_their_share(dashboard, stop_run):
    saved, _ = stop_run
    texts = legend_texts(dashboard.axes[4])
    share = saved.summary["regime_fraction"]
    assert texts == [f"{name} ({100 * share[name]:.1f} % of wheel-time)" for name in ("roll", "stall", "slip", "spin")]


def test_the_live_and_the_saved_result_draw_the_same_lines(stop_run):
    saved, outcome = stop_run
    live = drawn(plots.dashboard_figure(plots.RunData.from_batch(outcome["result"], 0, outcome["config"])))
    again = drawn(plots.dashboard_figure(plots.RunData.from_saved(saved)))
    for a, b in zip(live.axes, again.axes):
        assert [line.get_label() for line in a.get_lines()] == [line.get_label() for line in b.get_lines()]
        for la, lb in zip(a.get_lines(), b.get_lines()):
            # the CSV keeps 10 significant digits
            assert_allclose(np.asarray(la.get_ydata(), float), np.asarray(lb.get_ydata(), float), rtol=1e-9,
                            atol=1e-12)


def test_a_stuck_run_marks_where_it_got_stuck(stuck_run):
    saved, _ = stuck_run
    figure = drawn(plots.dashboard_figure(plots.RunData.from_saved(saved)))
    label = f"stuck at {saved.summary['stuck_position']:.1f} m"
    assert label in legend_texts(figure.axes[0])
    stuck_line = next(line for line in figure.axes[0].get_lines() if line.get_label() == label)
    assert stuck_line.get_xdata()[0] == saved["time"][-1]


# --------------------------------------------------------------------------- profile


def measured_exaggeration(ax):
    """How much longer one metre of elevation is drawn than one metre of distance, on the page."""
    (x0, y0), (x1, y1) = ax.transData.transform([(0.0, 0.0), (1.0, 1.0)])
    return (y1 - y0) / (x1 - x0)


def test_profile_states_its_true_vertical_exaggeration(stop_run):
    saved, _ = stop_run
    figure = drawn(plots.profile_figure(plots.RunData.from_saved(saved)))
    ax = figure.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("horizontal distance [m]", "elevation [m]")
    note = next(text.get_text() for text in ax.texts if text.get_gid() == "exaggeration-note")
    stated = int(re.match(r"vertical exaggeration (\d+)×", note).group(1))
    assert stated in plots.NICE_EXAGGERATIONS
    # the aspect is exact up to the axes box snapping to whole pixels: 1 px in a ~500 px box is 2e-3
    assert_allclose(measured_exaggeration(ax), stated, rtol=3e-3)
    # an 8 deg slope drawn at atan(E tan 8 deg)
    assert f"is drawn at {math.degrees(math.atan(stated * math.tan(math.radians(8)))):.0f}°" in note
    # the whole path is in view
    assert ax.get_xlim()[0] <= 0.0 and ax.get_xlim()[1] >= saved["position"][-1]


def test_profile_marks_stops_soil_zones_and_the_end(stop_run):
    saved, _ = stop_run
    figure = drawn(plots.profile_figure(plots.RunData.from_saved(saved)))
    ax = figure.axes[0]
    texts = legend_texts(ax)
    assert {"terrain", "rover track", "stop", "soil: lunar-white-paper", "soil: lunar-sourcebook"} <= set(texts)
    assert f"end (completed, {saved.summary['distance']:.1f} m)" in texts
    stop = next(line for line in ax.get_lines() if line.get_label() == "stop")
    assert stop.get_xdata()[0] == 10.0
    assert "stop 3 s" in {text.get_text() for text in ax.texts}
    renderer = figure.canvas.get_renderer()
    assert not ax.get_legend().get_window_extent(renderer).overlaps(ax.get_window_extent(renderer))


def test_profile_marks_the_stuck_point(stuck_run):
    saved, _ = stuck_run
    ax = drawn(plots.profile_figure(plots.RunData.from_saved(saved))).axes[0]
    where = saved.summary["stuck_position"]
    marker = next(line for line in ax.get_lines() if line.get_label() == f"stuck at {where:.1f} m")
    assert marker.get_xdata()[0] == where


def test_a_level_path_is_not_blown_up():
    # 300 m of level path in a box 0.44 as high as wide: with the 1 m floor the natural
    # exaggeration is 0.44 * 300 / 1 = 133, so 100 (the largest nice value below it)
    assert plots.exaggeration_for(300.0, 0.0, 0.44) == 100
    # 1000 m with 28 m of relief (an 8 deg climb of 200 m): 0.44 * 1000 / 28 = 15.7 -> 10
    assert plots.exaggeration_for(1000.0, 28.0, 0.44) == 10
    # steeper than the box: no exaggeration at all
    assert plots.exaggeration_for(100.0, 300.0, 0.44) == 1


# --------------------------------------------------------------------------- redraw from a saved result


def test_plot_result_redraws_both_figures_into_a_directory(stop_run, tmp_path):
    saved, _ = stop_run
    written = terramech.plot_result(saved, tmp_path / "figures")
    assert [p.name for p in written] == ["dashboard.png", "profile.png"]
    for path in written:
        assert path.read_bytes().startswith(PNG_SIGNATURE)
    assert terramech.plot_result(str(saved.path), tmp_path / "by-path")[0].is_file()


def test_terramech_plot_command(stop_run, tmp_path, capsys):
    saved, _ = stop_run
    assert main(["plot", str(saved.path), "--out", str(tmp_path / "f")]) == 0
    out = capsys.readouterr().out.split()
    assert out == [str(tmp_path / "f" / "dashboard.png"), str(tmp_path / "f" / "profile.png")]


def test_terramech_plot_refuses_what_is_not_a_result_in_one_line(tmp_path, capsys):
    assert main(["plot", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "terramech plot: error: DIR" in err and "Traceback" not in err
    (tmp_path / "empty").mkdir()
    assert main(["plot", str(tmp_path / "empty")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no summary.json" in err


def test_the_run_command_draws_with_the_config_beside_the_figure(stop_run, tmp_path, monkeypatch):
    # write_run writes config.toml before the plots; plot_dashboard(result, index, path) reads it
    _, outcome = stop_run
    seen = {}
    monkeypatch.setattr(plots, "draw_dashboard", lambda data, path: seen.setdefault("data", data))
    (tmp_path / "config.toml").write_text(terramech.config.resolved_toml(outcome["config"]), encoding="utf-8")
    plots.plot_dashboard(outcome["result"], 0, tmp_path / "dashboard.png")
    assert_allclose(seen["data"].stall_torque, [152.0] * 4, rtol=1e-12)    # 1.9 N m * 80
    assert list(seen["data"].rated_power) == [186.0] * 4                     # the scenario's "186 W", exactly
    assert seen["data"].stops == [(10.0, 3.0)]


def test_terramech_plot_without_matplotlib_says_how_to_install_it(stop_run, tmp_path, capsys, monkeypatch):
    saved, _ = stop_run
    for name in ("matplotlib", "matplotlib.figure", "matplotlib.backends.backend_agg"):
        monkeypatch.setitem(sys.modules, name, None)
    assert main(["plot", str(saved.path), "--out", str(tmp_path / "f")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and 'pip install "terramech[plot]"' in err
    assert not (tmp_path / "f").exists()


def test_a_result_with_numerical_settings_of_another_version_still_draws(stop_run, tmp_path):
    import shutil

    saved, _ = stop_run
    copy = tmp_path / "other-version"
    shutil.copytree(saved.path, copy)
    config = (copy / "config.toml").read_text(encoding="utf-8")
    (copy / "config.toml").write_text(config.replace("[simulation]\n", "[simulation]\nsome_future_key = 3\n"),
                                      encoding="utf-8")
    assert [p.name for p in terramech.plot_result(copy)] == ["dashboard.png", "profile.png"]
