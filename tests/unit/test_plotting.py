"""``terramech.plotting``: slip curves written atomically as PNG; matplotlib stays optional."""

from __future__ import annotations

import sys

import matplotlib
import pytest

from terramech import SoilParameter, WheelParameter, WheelResistance, WheelSoilContact, plotting

matplotlib.use("Agg")  # no display in tests; plotting draws on the Agg canvas anyway

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def resistance():
    soil = SoilParameter.from_preset("lunar-white-paper")
    wheel = WheelParameter(diameter=0.818, width=0.23, rolling_coefficient=0.05, braked_rolling_coefficient=0.2)
    return WheelResistance(WheelSoilContact(soil, wheel))


def test_plot_slip_curves_writes_png_and_returns_path(resistance, tmp_path):
    path = tmp_path / "curves.png"
    returned = plotting.plot_slip_curves(resistance, 283.5, path, slip=0.2)
    assert returned == path
    data = path.read_bytes()
    assert len(data) > 0 and data.startswith(PNG_SIGNATURE)
    assert [p.name for p in tmp_path.iterdir()] == ["curves.png"]


def test_plot_with_grousers_braked_and_no_bulldozing(tmp_path):
    soil = SoilParameter.from_preset("lunar-white-paper")
    wheel = WheelParameter(0.818, 0.23, 0.05, 0.2, grouser_count=16, grouser_height=0.02)
    resistance = WheelResistance(WheelSoilContact(soil, wheel))
    path = plotting.plot_slip_curves(resistance, 283.5, str(tmp_path / "g.png"), bulldozing=False, braked=True,
                                     title="grousers", points=21)
    assert path.read_bytes().startswith(PNG_SIGNATURE)


def test_format_follows_suffix(resistance, tmp_path):
    path = plotting.plot_slip_curves(resistance, 283.5, tmp_path / "curves.svg", points=11)
    assert b"<svg" in path.read_bytes()[:2000]


def test_unknown_suffix_is_a_value_error_and_writes_nothing(resistance, tmp_path):
    with pytest.raises(ValueError, match="'xyz'"):
        plotting.plot_slip_curves(resistance, 283.5, tmp_path / "curves.xyz", points=11)
    assert list(tmp_path.iterdir()) == []


def test_failed_write_leaves_the_old_file_and_no_temporary(resistance, tmp_path, monkeypatch):
    path = tmp_path / "curves.png"
    path.write_bytes(b"old")

    def broken_savefig(self, stream, **kwargs):
        stream.write(b"\x89PNG half")
        raise RuntimeError("disk full")

    from matplotlib.figure import Figure

    monkeypatch.setattr(Figure, "savefig", broken_savefig)
    with pytest.raises(RuntimeError, match="disk full"):
        plotting.plot_slip_curves(resistance, 283.5, path, points=11)
    assert path.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["curves.png"]


def test_missing_matplotlib_is_an_import_error_naming_the_extra(resistance, tmp_path, monkeypatch):
    for name in ("matplotlib", "matplotlib.figure", "matplotlib.backends.backend_agg"):
        monkeypatch.setitem(sys.modules, name, None)
    with pytest.raises(ImportError, match=r'pip install "terramech\[plot\]"'):
        plotting.plot_slip_curves(resistance, 283.5, tmp_path / "curves.png")
    assert list(tmp_path.iterdir()) == []


def test_importing_terramech_does_not_import_matplotlib():
    import subprocess

    code = "import sys, terramech, terramech.plotting, terramech.cli.wheel; print('matplotlib' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True)
    assert done.stdout.strip() == "False"


def test_several_loads_draw_one_set_of_curves_each_with_a_legend_entry_per_line(resistance, tmp_path):
    figure = plotting.slip_curves_figure(resistance, [150.0, 283.5, 450.0], slip=0.2, points=41)
    axes = figure.axes[0]
    curves = [line for line in axes.get_lines() if len(line.get_xdata()) == 41]
    assert len(curves) == 9                                  # 3 quantities x 3 loads
    texts = [text.get_text() for text in axes.get_legend().get_texts()]
    assert texts == [line.get_label() for line in curves]
    assert "drawbar pull $DP = H - R$, W = 450 N" in texts
    assert len({(line.get_color(), line.get_linestyle()) for line in curves}) == 9   # no two lines alike
    # the sinkage (and so every resistance) grows with the load: the curves of different loads differ
    resistance_lines = [line for line in curves if line.get_label().startswith("total resistance")]
    assert resistance_lines[0].get_ydata()[0] < resistance_lines[1].get_ydata()[0] < resistance_lines[2].get_ydata()[0]
    assert (axes.get_xlabel().endswith("(negative: braking, positive: driving)")
            and axes.get_ylabel() == "force per wheel [N]")
    assert "W = 150, 283.5, 450 N" in axes.get_title()
    assert plotting.plot_slip_curves(resistance, (150.0, 450.0), tmp_path / "two.png").read_bytes()[:8] == \
        PNG_SIGNATURE


def test_the_legend_is_outside_the_axes(resistance):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    figure = plotting.slip_curves_figure(resistance, 283.5, slip=0.2, points=41)
    FigureCanvasAgg(figure).draw()
    axes, renderer = figure.axes[0], figure.canvas.get_renderer()
    assert not axes.get_legend().get_window_extent(renderer).overlaps(axes.get_window_extent(renderer))
    assert len(axes.get_legend().get_texts()) == 3
