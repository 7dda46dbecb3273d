"""A corpus of broken inputs, as a careless user would give them: each one a clean error.

Every case must exit with status 2, print nothing on stdout and exactly one line on
stderr that names the TOML key or the command-line option (never Python call syntax),
show no traceback, and leave nothing behind: no results directory and no hidden
``.NAME.partial-*`` directory.  The cases are made in the test from the built-in
scenario's text (files) or given as ``--set`` values and options; none runs a
simulation longer than 0.1 s should it wrongly pass.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

from terramech import ConfigError
from terramech.cli import main
from terramech.config import builtin_scenarios, load_scenario

SHORT = ["--set", 'simulation.time_limit="0.1 s"']  # 10 steps of 10 ms, should a broken case pass
APOLLO = builtin_scenarios()["apollo15-traverse"].read_text(encoding="utf-8")
FIRST_LINE = "# The default scenario"
assert APOLLO.startswith(FIRST_LINE)  # the file cases below edit this line


def listing(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def assert_clean_error(capsys, tmp_path, argv, needle):
    """Run ``terramech ARGV``; check the contract; return the error line."""
    before = listing(tmp_path)
    status = main(argv)
    out, err = capsys.readouterr()
    assert status == 2, err
    assert out == ""
    assert "Traceback" not in err
    assert err.endswith("\n") and err.count("\n") == 1, err
    line = err.rstrip("\n")
    assert line.startswith(f"terramech {argv[0]}: error: "), line
    assert needle in line, line
    # API terms must not reach the command line (terramech wheel names the library's field after the
    # option on purpose, "--diameter '-1 m' ... WheelParameter.diameter", see test_cli_wheel.py)
    api_terms = ["record=False", "from_preset(", "=...", "Rover.", "Settings."]
    for api in api_terms + (["Parameter."] if argv[0] != "wheel" else []):
        assert api not in line, line
    assert listing(tmp_path) == before  # nothing written, nothing hidden left behind
    return line


# ----------------------------------------------------------------------------- file encodings

FILE_CASES = {
    # "# Caf" is 5 bytes, so the Latin-1 e-acute (0xe9) is byte offset 5: line 1, column 6
    "latin-1 comment": (APOLLO.replace(FIRST_LINE, "# Café: the default scenario", 1).encode("latin-1"),
                        "not UTF-8 text: byte 0xe9 at byte offset 5 (line 1, column 6)"),
    # UTF-16 starts with its byte-order mark FF FE: not UTF-8 at the very first byte
    "utf-16 file": (APOLLO.encode("utf-16"), "not UTF-8 text: byte 0xff at byte offset 0 (line 1, column 1)"),
    # a bad byte on line 3: offset = the two first lines and their line ends, column 1
    "latin-1 on line 3": (
        ("\n".join(APOLLO.splitlines()[:2]) + "\n\xe9" + APOLLO.split("\n", 2)[2]).encode("latin-1"),
        "line 3, column 1"),
    "not TOML": (b"[rover\nmass = 1\n", "not valid TOML"),
}


@pytest.mark.parametrize("case", FILE_CASES, ids=list(FILE_CASES))
def test_broken_file(capsys, tmp_path, case):
    data, needle = FILE_CASES[case]
    path = tmp_path / "scenario.toml"
    path.write_bytes(data)
    line = assert_clean_error(capsys, tmp_path, ["run", str(path), "--out", str(tmp_path / "out"), "--quiet",
                                                 "--no-plots", *SHORT], needle)
    assert str(path) in line  # the file is named


def test_latin1_offset_is_where_the_byte_is(tmp_path):
    # independent of the message: the offset reported is the position of 0xe9 in the bytes
    data, needle = FILE_CASES["latin-1 on line 3"]
    offset = data.index(b"\xe9")
    with pytest.raises(ConfigError) as error:
        load_scenario(_write(tmp_path, data))
    assert f"byte offset {offset} " in str(error.value)


def _write(tmp_path, data):
    path = tmp_path / "s.toml"
    path.write_bytes(data)
    return str(path)


def test_utf8_with_bom_is_accepted(capsys, tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + APOLLO.encode("utf-8"))  # as Windows Notepad saves UTF-8
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet", "--no-plots", "--json", *SHORT]) == 0
    assert (tmp_path / "out" / "summary.json").is_file()


def test_fractional_sinkage_exponent_keeps_its_own_unit(tmp_path):
    # n = 1.234567: k_c is in N/m^2.234567 and k_phi in N/m^3.234567, written with all digits
    zone = ('[[terrain.soil]]\nstart = "0 m"\npreset = "lunar-white-paper"\nn = 1.234567\n'
            'k_c = "1.4 kN/m^2.234567"\nk_phi = "820000 N/m^3.234567"\n')
    text = APOLLO.replace('[[terrain.soil]]\nstart = "0 m"\npreset = "lunar-white-paper"\n', zone)
    assert text != APOLLO
    path = tmp_path / "n.toml"
    path.write_text(text, encoding="utf-8")
    config, _ = load_scenario(str(path))
    values = config.terrain.soil[0].soil_values()
    # 1.4 kN = 1400 N, same length unit: the SI value is 1400 exactly up to pint's one multiplication
    assert values["k_c"] == pytest.approx(1400.0, rel=1e-12)
    assert values["k_phi"] == 820000.0


# ----------------------------------------------------------------------------- --set values

SET_CASES = {
    "time step 1e-320 s (step count overflows)": (['simulation.time_step="1e-320 s"'],
                                                 "[simulation] time_limit / time_step"),
    "time limit 1e308 s (step count overflows)": (['simulation.time_limit="1e308 s"'],
                                                 "more than 1e308 steps"),
    # 1800 s / 1 us = 1.8e9 steps, 18 times the budget of 1e8
    "time step 1 us (above the step budget)": (['simulation.time_step="1 us"', 'simulation.time_limit="30 min"'],
                                               "is 1.8e+09 steps, above the budget"),
    "time step longer than the time limit": (['simulation.time_limit="5 ms"'],
                                             "[simulation] time_step = 0.01 s is longer than time_limit = 0.005 s"),
    "time step NaN": (['simulation.time_step="nan s"'], "[simulation] time_step = 'nan s'"),
    "mass 1e30 kg": (['rover.mass="1e30 kg"'], "[rover] mass = 1e+30 kg: above 1e+06 kg"),
    "mass -inf": (['rover.mass="-inf kg"'], "[rover] mass = '-inf kg'"),
    "k_phi 1e-300": (['terrain.soil.0.k_phi="1e-300 N/m^3"'],
                     "[terrain.soil.0] k_phi = '1e-300 N/m^3' is outside [1e3, 1e10] N/m^(n+2)"),
    "k_c 1e30": (['terrain.soil.0.k_c="1e30 N/m^2"'], "[terrain.soil.0] k_c = '1e30 N/m^2' is outside [0, 1e8]"),
    "5 m wheel on a 2.29 m wheelbase": (['rover.wheel.diameter="5 m"'],
                                        "[rover.axles] axles 0 and 1 are 2.29 m apart"),
    # both axles under the centre of mass (1.143 m), 1 nm apart
    "wheel 1e300 m wide": (['rover.wheel.width="1e300 m"'],
                           "[rover.wheel] width = '1e+300 m' is outside [0.001, 10] m"),
    "axles 1 nm apart": (['rover.axles.0.position="1.143 m"', 'rover.axles.1.position="1143.000001 mm"'],
                         "apart, less than their wheels' radii together (0.818 m"),
    "CoM 100 m high": (['rover.com_height="100 m"'], "[rover] com_height = 100 m: above 10 m"),
    "CoM ahead of the front axle": (['rover.com_position="5 m"'],
                                    "[rover] com_position = 5 m is outside the wheelbase"),
    "no driven axle": (["rover.axles.0.driven=false", "rover.axles.1.driven=false"],
                       "[rover.axles] no axle is driven (every axle has driven = false)"),
    # 9000 s / 0.1 ms = 9e7 steps (within the budget), every one recorded: 9e7 rows x 43 channels x 8 B
    # = 3.1e10 B = 28.8 GiB, above the 4 GiB limit
    "recording too big": (['simulation.time_step="0.1 ms"', 'simulation.time_limit="9000 s"',
                           "simulation.record_every=1"],
                          "[simulation] record_every = 1: recording 90000000 rows would take about 28.8 GiB"),
    "preset without unit_weight": (['terrain.soil.0.preset="hit-lss1-simulant"'],
                                   "[terrain.soil.0] preset 'hit-lss1-simulant' has no unit_weight"),
    "grousers without a count": (['rover.wheel.grouser_height="2 cm"'],
                                 "[rover.wheel] grouser_height = 0.02 m needs grouser_count > 0"),
    "grousers as tall as the wheel": (["rover.wheel.grouser_count=8", 'rover.wheel.grouser_height="50 cm"'],
                                      "[rover.wheel] grouser_height = 0.5 m must be below half the diameter"),
    # values the simulation multiplies together: 1e300 overflowed to NaN within a step
    "gravity 1e300": (['rover.gravity="1e300 m/s^2"'], "[rover] gravity = 1e+300 m/s^2 is outside the plausible range"),
    "gear ratio 1e300": (["rover.drive.gear_ratio=1e300"], "[rover.drive] gear_ratio = 1e+300 is outside"),
    "suspension 1e300": (['rover.axles.0.suspension_stiffness="1e300 N/m"'],
                         "[rover.axles.0] suspension_stiffness = 1e+300 N/m is outside"),
    "motor torque 1e30": (['rover.drive.motor_torque="1e30 N m"'], "[rover.drive] motor_torque = 1e+30 N m"),
    "wheel inertia 1e-300": (['rover.wheel.inertia="1e-300 kg m^2"'], "[rover.wheel] inertia = 1e-300 kg m^2"),
    "cohesion 1e300": (['terrain.soil.0.cohesion="1e300 Pa"'], "[terrain.soil.0] cohesion = '1e+300 Pa' is outside"),
    # values without a bound of their own that ran to a meaningless answer (bounds in config/checks.py)
    "mass 1e-30 kg": (['rover.mass="1e-30 kg"'], "[rover] mass = 1e-30 kg: below 0.1 kg"),
    "target speed 1e300 m/s": (['controller.target_speed="1e300 m/s"'],
                               "[controller] target_speed = 1e+300 m/s: above 100 m/s"),
    "segment 1e300 m": (['terrain.segments.0.length="1e300 m"'],
                        "[terrain.segments.0] length = 1e+300 m: above 1e+06 m"),
    "1e9 grousers": (["rover.wheel.grouser_count=1000000000"], "[rover.wheel] grouser_count = 1000000000: above 1000"),
    "stuck time below the step": (['simulation.stuck_time="1 ms"'],
                                  "[simulation] stuck_time = 0.001 s is shorter than time_step = 0.01 s"),
    # SHORT's 0.1 s limit with the 10 ms step is 10 steps; the default target speed is 3 m/s
    "stuck speed above the target": (['simulation.stuck_speed="10 m/s"'],
                                     "[simulation] stuck_speed = 10 m/s is not below the fastest speed asked for"),
    "recording stride 2^63-1": (["simulation.record_every=9223372036854775807"],
                                "[simulation] record_every = 9223372036854775807 is more than the run's 10 steps"),
    "misspelt key": (['rover.mas="700 kg"'], "did you mean 'mass'?"),
    "not KEY=VALUE": (["rover.mass"], "--set 'rover.mass': expected KEY=VALUE"),
    "angle without unit": (["terrain.segments.1.slope=8"], "[terrain.segments.1] slope = 8"),
}


@pytest.mark.parametrize("case", SET_CASES, ids=list(SET_CASES))
def test_broken_set_value(capsys, tmp_path, case):
    values, needle = SET_CASES[case]
    argv = ["run", "--out", str(tmp_path / "out"), "--quiet", "--no-plots", *SHORT]
    for value in values:  # after SHORT: a case's own time_limit wins
        argv += ["--set", value]
    assert_clean_error(capsys, tmp_path, argv, needle)


# ----------------------------------------------------------------------------- --out

def test_empty_out(capsys, tmp_path):
    assert_clean_error(capsys, tmp_path, ["run", "--out", "", "--quiet", *SHORT], "--out '' is an empty path")


def test_out_below_a_file(capsys, tmp_path):
    (tmp_path / "file").write_text("x", encoding="utf-8")
    out = tmp_path / "file" / "res"
    assert_clean_error(capsys, tmp_path, ["run", "--out", str(out), "--quiet", *SHORT],
                       f"--out {str(out)!r}: cannot write {out}: {tmp_path / 'file'} is a file, not a directory")


def test_out_name_too_long(capsys, tmp_path):
    out = tmp_path / ("r" * 300)  # above the 255-byte limit of a file name on Linux file systems
    assert_clean_error(capsys, tmp_path, ["run", "--out", str(out), "--quiet", *SHORT], "File name too long")


def test_out_in_proc(capsys, tmp_path):
    assert_clean_error(capsys, tmp_path, ["run", "--out", "/proc/terramech-no-such/res", "--quiet", *SHORT],
                       "--out '/proc/terramech-no-such/res': cannot write")


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root may write into a read-only directory")
def test_out_in_a_read_only_directory(capsys, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        assert_clean_error(capsys, tmp_path, ["run", "--out", str(locked / "res"), "--quiet", *SHORT],
                           "Permission denied")
    finally:
        locked.chmod(0o755)


def test_out_check_leaves_no_directories(capsys, tmp_path):
    # the probe creates the missing parents and removes them again; a config error then stops the run
    out = tmp_path / "a" / "b" / "res"
    assert_clean_error(capsys, tmp_path, ["run", "--out", str(out), "--quiet", "--set", 'rover.mass="1e30 kg"'],
                       "[rover] mass")


# ----------------------------------------------------------------------------- other commands

WHEEL_CASES = {
    "load 1e300 N (overflowed)": (["--load", "1e300 N"], "--load '1e300 N'"),
    "load 1e308 N as JSON (printed Infinity)": (["--load", "1e308 N", "--json"], "--load '1e308 N'"),
    "load 1e400 N (not finite)": (["--load", "1e400 N"], "--load"),
    "k_phi 1e-300": (["--k-phi", "1e-300 N/m^3"], "--k-phi '1e-300 N/m^3'"),
    "diameter 1e300 m": (["--diameter", "1e300 m"], "--diameter '1e300 m'"),
    "width 1e-300 m": (["--width", "1e-300 m"], "--width '1e-300 m'"),
}


@pytest.mark.parametrize("case", WHEEL_CASES, ids=list(WHEEL_CASES))
def test_broken_wheel_option(capsys, tmp_path, case):
    argv, needle = WHEEL_CASES[case]
    assert_clean_error(capsys, tmp_path, ["wheel", *argv], needle)


@pytest.mark.parametrize("argv", [["wheel", "--plot", ""], ["rig", "--csv", ""], ["rig", "--plot", " "],
                                  ["gradeability", "--plot", ""]], ids=lambda argv: " ".join(argv[:2]))
def test_empty_file_option(capsys, tmp_path, argv):
    assert_clean_error(capsys, tmp_path, argv, f"{argv[1]} {argv[2]!r} is an empty path")


@pytest.mark.parametrize("argv", [["rig", "--load", "1e300 N"], ["rig", "--load", "283.5 N", "--load", "1e308 N"],
                                  ["gradeability", "--set", 'rover.gravity="1e300 m/s^2"']],
                         ids=["rig load 1e300 N", "rig second load 1e308 N", "gradeability gravity 1e300"])
def test_other_commands_refuse_absurd_values(capsys, tmp_path, argv):
    assert_clean_error(capsys, tmp_path, argv, "--load '1e" if argv[0] == "rig" else "[rover] gravity")


def test_scenarios_show_unknown(capsys, tmp_path):
    assert_clean_error(capsys, tmp_path, ["scenarios", "--show", "apollo15-travers"],
                       "--show 'apollo15-travers' is not a built-in scenario; did you mean 'apollo15-traverse'?")


def test_scenarios_show_prints_the_file(capsys):
    assert main(["scenarios", "--show", "soft-soil"]) == 0
    out, _ = capsys.readouterr()
    assert out == builtin_scenarios()["soft-soil"].read_text(encoding="utf-8")


# ----------------------------------------------------------------------------- as a real process

@pytest.mark.parametrize("argv", [
    ["run", "BAD", "--set", 'simulation.time_step="1e-320 s"'],
    ["wheel", "--load", "1e300 N"],
], ids=["latin-1 file with an overflowing time step", "wheel load 1e300 N"])
def test_real_process_prints_one_line(tmp_path, argv):
    bad = tmp_path / "bad.toml"
    bad.write_bytes(FILE_CASES["latin-1 comment"][0])
    argv = [str(bad) if a == "BAD" else a for a in argv]
    done = subprocess.run([sys.executable, "-m", "terramech", *argv, "--quiet"] if argv[0] == "run" else
                          [sys.executable, "-m", "terramech", *argv], capture_output=True, text=True, timeout=120,
                          cwd=tmp_path, env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert done.returncode == 2, done.stderr
    assert done.stdout == "" and "Traceback" not in done.stderr
    assert len(done.stderr.splitlines()) == 1, done.stderr
    assert re.match(r"terramech (run|wheel): error: ", done.stderr)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]
