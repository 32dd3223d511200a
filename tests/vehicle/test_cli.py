"""``rigidring vehicle ...``: JSON summaries, files, and clear errors on bad input."""

import json

import pytest

from rigidring.cli import main


def test_multipass_cli_json_and_files(tmp_path, capsys):
    """One pass on clayey loam: exit 0, the JSON summary has the per-pass lists, and the CSV,
    PNG and JSON files are written (PNG needs matplotlib, the 'plot' extra)."""
    pytest.importorskip("matplotlib")
    code = main(["vehicle", "multipass", "--passes", "1", "--json", "--out", str(tmp_path)])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["pass"] == [1]
    assert 0.0 < summary["rrc_front"][0] < 1.0
    for name in ("multipass.csv", "multipass.png", "multipass.json"):
        assert (tmp_path / name).stat().st_size > 0
    header = (tmp_path / "multipass.csv").read_text().splitlines()[0]
    assert "rut_depth_m" in header and "rrc_front" in header


@pytest.mark.parametrize("argv, needle", [
    (["vehicle", "multipass", "--pressure-kPa", "500"], "pressure"),
    (["vehicle", "drawbar", "--slips", "0.2,1.5"], "slips"),
    (["vehicle", "cornering", "--lateral-accelerations", "-1"], "lateral accelerations"),
])
def test_bad_input_exit_2(argv, needle, tmp_path, capsys):
    """Out-of-table pressure, a slip outside (0, 1), a negative acceleration: exit code 2 and
    a message naming the input."""
    assert main(argv + ["--out", str(tmp_path)]) == 2
    assert needle in capsys.readouterr().err


def test_help_explains_units(capsys):
    with pytest.raises(SystemExit):
        main(["vehicle", "drawbar", "--help"])
    out = capsys.readouterr().out
    assert "kPa" in out and "m/s" in out and "default" in out


def test_cli_part_imports_no_heavy_module():
    """Registering the vehicle subcommands imports neither mujoco nor numba (instant --help)."""
    import subprocess
    import sys

    code = ("import sys, argparse; import vehicle.studies._cli as c; "
            "c.register(argparse.ArgumentParser().add_subparsers()); "
            "print(sorted(m for m in ('mujoco', 'numba', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"
