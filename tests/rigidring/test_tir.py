""".tir files: lossless round trip, MF-Swift meaning of the structural keys, malformed files.

The written file is read back by a second parser written here (section headers, KEY = value,
``$`` comments), independent of :mod:`rigidring.tir`.
"""

import json
import math
import warnings

import pytest

from rigidring.cli import main
from rigidring.errors import DataFileError
from rigidring.reference import ReferenceDataWarning, hlfs
from rigidring.tir import read_tir, write_tir


@pytest.fixture(scope="module")
def params():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ReferenceDataWarning)
        return hlfs().params(6000.0, 193e3)


def _independent_parse(path):
    """configparser-style reading: {SECTION: {KEY: text}}; refuses duplicate keys."""
    sections, current = {}, None
    for raw in path.read_text().splitlines():
        line = raw.split("$", 1)[0].strip()
        if not line:
            continue
        if line.startswith("[") and line.endswith("]"):
            current = line[1:-1]
            assert current not in sections
            sections[current] = {}
        else:
            key, value = (s.strip() for s in line.split("=", 1))
            assert key not in sections[current]
            sections[current][key] = value
    return sections


def test_round_trip_lossless(tmp_path, params):
    """write -> read gives the same TireParams, every field bit for bit."""
    path = write_tir(tmp_path / "hlfs.tir", params, width_m=0.22, rim_radius_m=0.203)
    back = read_tir(path).params()
    assert back == params
    for name, v in {**params.in_plane.as_dict(), **params.out_of_plane.as_dict()}.items():
        got = getattr(back.in_plane, name, None)
        if got is None and hasattr(back.out_of_plane, name):
            got = getattr(back.out_of_plane, name)
        assert got == v, name


def test_independent_parser_sees_mf_swift_meaning(tmp_path, params):
    """Theory (MF-Swift, rim fixed, tire free of the ground): f = sqrt(k/m)/(2 pi) per mode,
    DAMP = c / (2 sqrt(k m)). Checked from the file text, to 1e-12 relative."""
    path = write_tir(tmp_path / "hlfs.tir", params)
    s = _independent_parse(path)
    ip, op = params.in_plane, params.out_of_plane
    assert set(s) >= {"UNITS", "MODEL", "DIMENSION", "OPERATING_CONDITIONS", "INERTIA",
                      "VERTICAL", "STRUCTURAL", "RIGID_RING"}
    num = {sec: {k: float(v) for k, v in kv.items() if not v.startswith("'")}
           for sec, kv in s.items()}
    ine, st = num["INERTIA"], num["STRUCTURAL"]
    assert ine["BELT_MASS"] == 37.2 and ine["BELT_IXX"] == 5.586 and ine["BELT_IYY"] == 5.586
    two_pi = 2 * math.pi
    rel = dict(rel=1e-12)
    assert ine["BELT_MASS"] * (two_pi * st["FREQ_LONG"]) ** 2 == pytest.approx(ip.k_bz, **rel)
    assert ine["BELT_MASS"] * (two_pi * st["FREQ_LAT"]) ** 2 == pytest.approx(op.k_by, **rel)
    assert ine["BELT_IYY"] * (two_pi * st["FREQ_WINDUP"]) ** 2 == pytest.approx(ip.k_btheta,
                                                                                 **rel)
    assert ine["BELT_IXX"] * (two_pi * st["FREQ_YAW"]) ** 2 == pytest.approx(op.k_bgamma, **rel)
    assert 2 * st["DAMP_LONG"] * math.sqrt(ip.k_bz * ip.m_b) == pytest.approx(ip.c_bz, **rel)
    assert 2 * st["DAMP_LAT"] * math.sqrt(op.k_by * op.m_b) == pytest.approx(op.c_by, **rel)
    assert 2 * st["DAMP_WINDUP"] * math.sqrt(ip.k_btheta * ip.I_by) == pytest.approx(
        ip.c_btheta, **rel)
    assert 2 * st["DAMP_YAW"] * math.sqrt(op.k_bgamma * op.I_bx) == pytest.approx(
        op.c_bgamma, **rel)
    assert st["DAMP_RESIDUAL"] * ip.k_vr == pytest.approx(ip.c_vr, **rel)
    assert st["LATERAL_STIFFNESS"] == op.k_l
    # total vertical stiffness: sidewall and residual springs in series
    assert num["VERTICAL"]["VERTICAL_STIFFNESS"] == pytest.approx(
        1 / (1 / ip.k_bz + 1 / ip.k_vr), **rel)
    assert num["VERTICAL"]["FNOMIN"] == 6000.0
    assert num["OPERATING_CONDITIONS"]["INFLPRES"] == 193e3
    assert num["DIMENSION"]["UNLOADED_RADIUS"] == 0.42
    # the exact values are repeated in [RIGID_RING] as repr floats
    assert num["RIGID_RING"]["K_BZ"] == ip.k_bz and num["RIGID_RING"]["M_A"] == 30.0


def test_foreign_file_without_rigid_ring_section(tmp_path):
    """A plain MF-Swift file: k = BELT_MASS (2 pi FREQ)^2 etc.; params() names what is
    missing (the rim is not part of an MF-Swift file)."""
    f = tmp_path / "foreign.tir"
    f.write_text("""$ a foreign file
[UNITS]
LENGTH = 'meter'
[INERTIA]
BELT_MASS = 10.0
BELT_IXX = 0.5
BELT_IYY = 1.0
[STRUCTURAL]
FREQ_LONG = 80.0   $ Hz
FREQ_LAT = 40.0
FREQ_YAW = 50.0
FREQ_WINDUP = 70.0
DAMP_LONG = 0.04
[VERTICAL]
VERTICAL_STIFFNESS = 200000.0
""")
    tf = read_tir(f)
    v = tf.rigid_ring()
    w = 2 * math.pi
    assert v["k_bz"] == pytest.approx(10.0 * (w * 80.0) ** 2, rel=1e-15)
    assert v["k_bx"] == v["k_bz"]
    assert v["k_by"] == pytest.approx(10.0 * (w * 40.0) ** 2, rel=1e-15)
    assert v["k_bgamma"] == pytest.approx(0.5 * (w * 50.0) ** 2, rel=1e-15)
    assert v["k_btheta"] == pytest.approx(1.0 * (w * 70.0) ** 2, rel=1e-15)
    assert v["c_bz"] == pytest.approx(2 * 0.04 * math.sqrt(v["k_bz"] * 10.0), rel=1e-15)
    assert 1 / v["k_vr"] == pytest.approx(1 / 200000.0 - 1 / v["k_bz"], rel=1e-12)
    with pytest.raises(ValueError, match="m_a"):
        tf.params()


def _written(tmp_path, params):
    return write_tir(tmp_path / "w.tir", params).read_text().splitlines()


def _line_of(lines, key):
    return next(i for i, s in enumerate(lines, start=1)
                if s.split("=")[0].split("$")[0].strip() == key)


@pytest.mark.parametrize("edit,match,key", [
    (lambda L, n: L[:n] + [L[n - 1]] + L[n:], "duplicate key", "K_BZ"),
    (lambda L, n: L[:n - 1] + ["K_BZ = twelve"] + L[n:], "expected a number", "K_BZ"),
    (lambda L, n: L[:n - 1] + ["K_BZ = nan"] + L[n:], "finite", "K_BZ"),
    (lambda L, n: L[:n - 1] + ["K_BZ 12.0"] + L[n:], "KEY = value", None),
])
def test_malformed_names_file_and_line(tmp_path, params, edit, match, key):
    lines = _written(tmp_path, params)
    n = _line_of(lines, "K_BZ")
    p = tmp_path / "bad.tir"
    p.write_text("\n".join(edit(lines, n)) + "\n")
    with pytest.raises(DataFileError, match=match) as err:
        read_tir(p).params()
    e = err.value
    assert e.path == str(p) and e.row in (n, n + 1)
    assert f"row {e.row}" in str(e)
    if key:
        assert e.column == key


def test_edit_in_one_place_only_is_caught(tmp_path, params):
    """Changing K_BZ in [RIGID_RING] without FREQ_LONG (or FREQ_LONG alone) contradicts
    k_bz = BELT_MASS (2 pi FREQ_LONG)^2: refused, naming the MF-Swift key's line and K_BZ."""
    lines = _written(tmp_path, params)
    n = _line_of(lines, "K_BZ")
    f = _line_of(lines, "FREQ_LONG")
    for i, new in ((n, "K_BZ = 1.0e7"), (f, "FREQ_LONG = 80.0")):
        p = tmp_path / "edited.tir"
        p.write_text("\n".join(lines[:i - 1] + [new] + lines[i:]) + "\n")
        with pytest.raises(DataFileError, match="edited in one place") as err:
            read_tir(p).rigid_ring()
        assert err.value.row == f and err.value.column == "FREQ_LONG"
        assert f"K_BZ (line {n})" in str(err.value)


def test_k_bx_different_from_k_bz_round_trips(tmp_path, params):
    """FREQ_LONG carries k_bz; a k_bx != k_bz lives in [RIGID_RING] and survives the trip."""
    p = params.__class__(params.in_plane.replace(k_bx=9.0e6, c_bx=1200.0),
                         params.out_of_plane, params.condition)
    back = read_tir(write_tir(tmp_path / "kbx.tir", p)).params()
    assert back == p and back.in_plane.k_bx == 9.0e6


def test_missing_section_and_key(tmp_path, params):
    """A file without FREQ_LONG, or without the [INERTIA] section, is refused, naming the file
    and (for a key) the line where its section starts."""
    lines = _written(tmp_path, params)
    p = tmp_path / "nokey.tir"
    p.write_text("\n".join(s for s in lines if not s.startswith("FREQ_LONG")) + "\n")
    with pytest.raises(DataFileError, match="missing key FREQ_LONG in section") as err:
        read_tir(p).rigid_ring()
    assert err.value.row == _line_of(lines, "[STRUCTURAL]") and str(p) in str(err.value)
    start = lines.index("[INERTIA]")
    end = lines.index("[VERTICAL]") - 1
    q = tmp_path / "nosec.tir"
    q.write_text("\n".join(lines[:start] + lines[end:]) + "\n")
    with pytest.raises(DataFileError, match="missing section \\[INERTIA\\]"):
        read_tir(q).params()
    r = tmp_path / "empty.tir"
    r.write_text("$ nothing\n")
    with pytest.raises(DataFileError, match="no \\[SECTION\\]"):
        read_tir(r)
    d = tmp_path / "dupsec.tir"
    d.write_text("\n".join(lines + ["[INERTIA]", "MASS = 1.0"]) + "\n")
    with pytest.raises(DataFileError, match="duplicate section") as err:
        read_tir(d)
    assert err.value.row == len(lines) + 1


def test_non_si_units_refused(tmp_path, params):
    text = write_tir(tmp_path / "u.tir", params).read_text().replace("'meter'", "'mm'")
    p = tmp_path / "mm.tir"
    p.write_text(text)
    with pytest.raises(DataFileError, match="only SI") as err:
        read_tir(p).rigid_ring()
    assert err.value.column == "LENGTH"


def test_cli_write_then_read_json(tmp_path, capsys):
    """`rigidring tir write` then `tir read --json` prints the symbols at 6 kN / 193 kPa."""
    out = tmp_path / "c.tir"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ReferenceDataWarning)
        assert main(["tir", "write", "--load-N", "6000", "--pressure-kPa", "193",
                     "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["tir", "read", str(out), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for sym in ("m_b", "I_bx", "I_by", "k_bx", "k_bz", "k_by", "k_btheta", "k_bgamma", "c_bx",
                "c_by", "c_btheta", "c_bgamma"):
        assert sym in data
    assert data["k_bz"] == 11776600.0 and data["m_b"] == 37.2


def test_cli_out_of_grid_is_exit_2(tmp_path, capsys):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ReferenceDataWarning)
        rc = main(["tir", "write", "--load-N", "12000", "--pressure-kPa", "193",
                   "--out", str(tmp_path / "x.tir")])
    assert rc == 2 and "outside the grid" in capsys.readouterr().err
    assert not (tmp_path / "x.tir").exists()


def test_cli_tables_show_json(capsys):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ReferenceDataWarning)
        assert main(["tables", "show", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    syms = {d["symbol"]: d for d in data["in-plane"]["symbols"]}
    assert syms["k_bz"]["unit"] == "N_per_m" and syms["k_bz"]["values"][1][1] == 11776600.0
    assert data["in-plane"]["pressures_Pa"] == [103e3, 193e3, 275e3]
