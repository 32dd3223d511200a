"""The campaign report: Markdown and self-contained HTML with plots (matplotlib, headless).

:func:`write_report` reads a finished campaign folder and writes::

    <out>/report/report.md      Markdown, images beside it in report/img/
    <out>/report/report.html    one file, the same images embedded (base64 PNG)
    <out>/report/img/*.png

Contents:

1. each record with what identification picked from it: a ramp's force against deflection
   with the fitted line over the chosen linear range; a free decay or step release with the
   hold window, the release, the fitted equilibrium and the decay envelope
   ``offset +- A0 exp(-zeta omega_n (t - t_release))`` (``A0`` the amplitude at release), and
   the identified stiffness, frequency and damping ratio;
2. every identified parameter against load, one line per pressure, beside the tire's
   reference values (the study's tables for HLFS);
3. a table of differences identified vs reference, with the audit findings
   (:func:`identify.audit.audit_tables`) that concern the reference value marked;
4. the validation table against the study's measurements
   (:func:`identify.diagnose.validate.validation_cases`, as ``rigidring validate``), with the
   campaign's own results filled in where it has the measured case's condition (see
   :func:`campaign_validation`);
5. the preset's tests that are not available yet (``pending``), with the reason.

matplotlib is imported here only (optional extra ``plot``); :func:`report_available` tells
whether it is installed.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import re
from pathlib import Path

import numpy as np

__all__ = ["write_report", "report_available", "campaign_validation"]


def report_available() -> bool:
    """True if matplotlib is installed."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _fmt(x) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.5g}"


def _value(result: dict, sym: str):
    v = result["values"].get(sym)
    return None if v is None else v["value"]


def _record_figure(plt, rec, entry: dict, path: Path) -> str:
    """Plot one record with what was picked from it; returns a one-line caption."""
    res = entry["result"]
    kind = entry["kind"]
    fig, ax = plt.subplots(figsize=(6.4, 3.4), dpi=90)
    t = rec.t
    cap = ""
    if kind == "vertical_stiffness":
        d, f = rec.columns["deflection"], rec.columns["force"]
        ax.plot(d * 1e3, f / 1e3, ".", ms=2, label="record")
        k = _value(res, "k_tot")
        st = res["settings"]
        if "deflection_at_load_m" in st:  # Eq. 6-1: the secant at the applied load
            x_load = st["deflection_at_load_m"]
            ax.plot([0.0, x_load * 1e3], [0.0, k * x_load / 1e3], "r-", lw=2,
                    label="secant at the applied load (Eq. 6-1)")
            ax.plot([x_load * 1e3], [k * x_load / 1e3], "ro", ms=5)
            cap = (f"k_tot = {_fmt(k / 1e3)} kN/m: {st['at_load_N'] / 1e3:.3g} kN over "
                   f"{x_load * 1e3:.3g} mm")
        else:
            lo, hi = st["linear_range_m"]
            b = res["details"].get("intercept_N", 0.0) or 0.0
            xs = np.linspace(lo, hi, 20)
            ax.plot(xs * 1e3, (k * xs + b) / 1e3, "r-", lw=2, label="fit over the linear range")
            cap = f"k_tot = {_fmt(k / 1e3)} kN/m over {lo * 1e3:.3g} to {hi * 1e3:.3g} mm"
        ax.set_xlabel("deflection (mm)")
        ax.set_ylabel("force (kN)")
    elif kind == "drum_cleat" and "force" in rec.columns:
        from identify.spectra import amplitude_spectrum

        sp = amplitude_spectrum(t, rec.columns["force"])
        ax.semilogy(sp.freq, np.maximum(sp.amplitude, 1e-12), lw=0.8, label="spindle force")
        f = _value(res, "f")
        if f is not None:
            ax.axvline(f, color="r", lw=1, label=f"first mode {f:.4g} Hz")
        for lo, hi in res["details"].get("peak", {}).get("excluded_hz", []):
            ax.axvspan(max(lo, 0.0), hi, color="k", alpha=0.06)
        ax.set_xlim(0, min(float(sp.freq[-1]), 400.0))
        ax.set_xlabel("frequency (Hz), grey: rotation lines excluded")
        ax.set_ylabel("amplitude (N)")
        z = _value(res, "zeta")
        cap = f"f = {_fmt(f)} Hz" + (f", zeta (half power) = {_fmt(z)}" if z is not None else "")
    elif kind == "shear_box" and {"sigma", "j", "tau"} <= set(rec.columns):
        s, j, tau = rec.columns["sigma"], rec.columns["j"], rec.columns["tau"]
        for sv in sorted(set(s.tolist())):
            sel = s == sv
            k = int(np.argmax(tau[sel]))
            line, = ax.plot(j[sel] * 1e3, tau[sel] / 1e3, lw=0.9,
                            label=f"sigma {sv / 1e3:.3g} kPa")
            ax.plot(j[sel][k] * 1e3, tau[sel][k] / 1e3, "o", color=line.get_color(), ms=4)
        ax.set_xlabel("shear displacement (mm), dots: peaks")
        ax.set_ylabel("shear stress (kPa)")
        c, phi, K = _value(res, "c"), _value(res, "phi"), _value(res, "K")
        cap = (f"Mohr-Coulomb c = {_fmt(None if c is None else c / 1e3)} kPa, phi = "
               f"{_fmt(None if phi is None else math.degrees(phi))} deg from the peaks; "
               f"Janosi K = {_fmt(None if K is None else K * 1e3)} mm")
    elif kind in ("rolling_resistance", "rolling_resistance_multipass") and {
            "fx", "fz"} <= set(rec.columns):
        x = rec.columns.get("wheel_x", t)
        passes = rec.columns.get("pass", np.ones_like(t))
        for pv in sorted(set(passes.tolist())):
            sel = passes == pv
            ax.plot(x[sel], np.abs(rec.columns["fx"][sel]) / np.maximum(
                np.abs(rec.columns["fz"][sel]), 1e-9), lw=0.8, label=f"pass {pv:g}")
        ax.set_xlabel("wheel position (m)" if "wheel_x" in rec.columns else "time (s)")
        ax.set_ylabel("|F_x| / F_z (-)")
        ax.set_ylim(0.0, 1.0)
        picks = [f"{sym} = {_fmt(v['value'])}" for sym, v in sorted(res["values"].items())
                 if sym.startswith("rrc")]
        cap = "rolling resistance (steady mean): " + ", ".join(picks)
    elif kind == "lateral_step_release_soil" and {"force", "y"} <= set(rec.columns):
        y, f = rec.columns["y"], rec.columns["force"]
        ax.plot(y * 1e3, f / 1e3, lw=0.8, label="record (load, hold, release)")
        k = _value(res, "k_l_tot_soil")
        if k is not None:
            ys = np.linspace(0.0, float(np.max(y)), 10)
            ax.plot(ys * 1e3, k * ys / 1e3, "r--", lw=1.2, label="hold force / held displacement")
        ax.set_xlabel("lateral rim displacement (mm)")
        ax.set_ylabel("lateral force (kN)")
        kl, kls = rec.rig.get("k_l_N_per_m"), _value(res, "k_l_soil")
        cap = (f"k_l_tot_soil = {_fmt(None if k is None else k / 1e3)} kN/m on the soil, "
               f"k_l = {_fmt(None if kl is None else kl / 1e3)} kN/m on rigid ground (same "
               "procedure); series soil spring k_l_soil = "
               + (f"{_fmt(kls / 1e3)} kN/m" if kls is not None else
                  "not identified (1/k_l_tot_soil - 1/k_l is not positive)"))
    elif kind == "slip_sweep" and {"slip", "fx"} <= set(rec.columns):
        sl, fx = rec.columns["slip"], rec.columns["fx"]
        ax.plot(sl, fx / 1e3, ".", ms=2, label="record")
        k = _value(res, "k_k")
        if k is not None:
            xs = np.linspace(0.0, min(0.15, float(np.max(sl))), 10)
            b = float(np.interp(0.0, sl[::-1], fx[::-1]) if sl[0] > sl[-1] else
                      np.interp(0.0, sl, fx))
            ax.plot(xs, (b + k * xs) / 1e3, "r-", lw=2, label="slope at zero slip")
        ax.set_xlabel("slip 1 - v / (omega R) (-)")
        ax.set_ylabel("longitudinal soil force (kN)")
        line = res.get("details", {}).get("k_k_study_line")
        cap = (f"k_k = {_fmt(None if k is None else k / 1e3)} kN/unit slip (slope at zero); "
               f"the study's 0-10 % line {_fmt(None if line is None else line / 1e3)}")
    elif kind == "cornering_sweep" and {"alpha", "fy"} <= set(rec.columns):
        a, fy = np.degrees(rec.columns["alpha"]), rec.columns["fy"]
        ax.plot(a, fy / 1e3, "o-", label="F_y (steady mean)")
        k = _value(res, "k_f")
        if k is not None:
            xs = np.linspace(0.0, float(np.max(np.abs(a))), 10)
            sign = res.get("settings", {}).get("fy_sign", -1)
            ax.plot(xs, sign * k * np.radians(xs) / 1e3, "r--", lw=1, label="slope at zero")
        ax.set_xlabel("slip angle (deg)")
        ax.set_ylabel("lateral soil force (kN)")
        if "mz" in rec.columns:
            ax2 = ax.twinx()
            ax2.plot(a, rec.columns["mz"], "s:", color="C2", label="M_z")
            ax2.set_ylabel("aligning moment (N m)")
            ax2.legend(fontsize=7, loc="lower left")
        km = _value(res, "k_M")
        sig = [x for x in rec.meta.get("run", {}).get("relaxation_length_m", [])
               if x is not None]
        cap = (f"k_f = {_fmt(None if k is None else k / 1e3)} kN/rad, k_M = {_fmt(km)} N m/rad"
               + (f"; relaxation length (travel to 63 % of the steady F_y) "
                  f"{', '.join(f'{x * 1e3:.0f}' for x in sig)} mm" if sig else ""))
    else:
        names = [c for c in rec.columns if c != "t"]
        resp = names[-1]
        y = rec.columns[resp]
        ax.plot(t, y, lw=0.8, label=f"{resp} ({rec.units[resp] or '-'})")
        st = res.get("settings", {})
        det = res.get("details", {})
        zeta = _value(res, "zeta") if "zeta" in res["values"] else _value(res, "zeta_vertical")
        wn = _value(res, "omega_n")
        if wn is None and _value(res, "f") is not None:
            wn = 2 * math.pi * _value(res, "f")
        t_rel = st.get("t_release_s", float(t[0]))
        off = st.get("equilibrium_after_release", det.get("offset", float(np.median(y))))
        if zeta is not None and wn is not None:
            i0 = int(np.searchsorted(t, t_rel))
            a0 = float(np.max(np.abs(y[i0:i0 + 50] - off))) if i0 < t.size else 0.0
            te = t[i0:]
            env = a0 * np.exp(-zeta * wn * (te - t_rel))
            ax.plot(te, off + env, "r--", lw=1, label="fitted decay envelope")
            ax.plot(te, off - env, "r--", lw=1)
            ax.axhline(off, color="k", lw=0.6, label="fitted equilibrium")
        if "hold_window_s" in st:
            h0, h1 = st["hold_window_s"]
            ax.axvspan(h0, h1, color="g", alpha=0.15, label="hold window")
            ax.axvline(t_rel, color="g", lw=1)
        ax.set_xlabel("time (s)")
        ax.set_ylabel(f"{resp} ({rec.units[resp] or '-'})")
        picks = [f"{s} = {_fmt(v['value'])} {v['unit'] or ''}".strip()
                 for s, v in res["values"].items()
                 if s in ("k_tot", "k_btheta", "k_by", "k_bgamma", "k_l", "f", "zeta",
                          "zeta_vertical", "omega_n")]
        cap = ", ".join(picks)
    where = [f"{entry['load_N'] / 1e3:g} kN" if entry["load_N"] else "",
             f"{entry['pressure_Pa'] / 1e3:g} kPa" if entry["pressure_Pa"] else ""]
    where = ", ".join(w for w in where if w)
    ax.set_title(f"{kind} at {where}" if where else f"{kind} (once per soil)", fontsize=9)
    ax.legend(fontsize=7, loc="best")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, format="png")
    plt.close(fig)
    return cap


def _parameter_figure(plt, comparison: list, sym: str, unit: str, path: Path) -> None:
    ident, ref = {}, {}
    for c in comparison:
        if sym in c["parameters"]:
            cond = (c["load_N"], c["pressure_Pa"])
            ident[cond] = c["parameters"][sym]["identified"]
            ref[cond] = c["parameters"][sym]["reference"]
    _grid_figure(plt, ident, ref, sym, unit, path)


def _grid_figure(plt, ident: dict, ref: dict, sym: str, unit: str, path: Path) -> None:
    """``ident`` and ``ref``: ``{(load_N, pressure_Pa): value}`` (``ref`` values may be None);
    one colour per pressure, identified solid, reference dashed, against load (kN)."""
    fig, ax = plt.subplots(figsize=(5.0, 3.2), dpi=90)
    pressures = sorted({p for _, p in ident})
    for k, p in enumerate(pressures):
        conds = sorted(c for c in ident if c[1] == p)
        loads = [c[0] / 1e3 for c in conds]
        color = f"C{k}"
        ax.plot(loads, [ident[c] for c in conds], "o-", color=color,
                label=f"identified, {p / 1e3:g} kPa")
        r = [ref.get(c) for c in conds]
        if r and all(v is not None for v in r):
            ax.plot(loads, r, "s--", mfc="none", color=color,
                    label=f"reference, {p / 1e3:g} kPa")
    ax.set_xlabel("load (kN)")
    ax.set_ylabel(f"{sym} ({unit})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, format="png")
    plt.close(fig)


#: the campaign's table files whose columns :func:`grid_outputs` reads
TABLE_FILES = ("in_plane.csv", "out_of_plane.csv", "identified.csv")


def _study_tables(campaign: dict) -> dict:
    """``{symbol: ParameterTable}`` of the study's 3 x 3 tables for the campaign's tire
    (HLFS only; the symbols ending in ``_soil`` are the study's clayey loam and are left out
    on another soil)."""
    if campaign.get("tire") != "hlfs":
        return {}
    import warnings

    from ..reference import hlfs

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = hlfs()
    out = {}
    for table in (ref.in_plane, ref.out_of_plane):
        for sym in table.symbols:
            if sym.endswith("_soil") and campaign.get("soil") != "clayey_loam":
                continue
            out[sym] = table
    return out


def grid_outputs(out, campaign: dict, skip=()) -> list:
    """Every column of the campaign's tables (``tables/`` :data:`TABLE_FILES`) that the
    study tabulates or that the preset reports (``identified.csv``: soil, coupled and towed
    outputs), except the symbols in ``skip`` (those of the comparison section), beside the
    study's value at each condition of the grid.

    Returns ``[{"symbol", "unit", "file", "identified": {(load_N, pressure_Pa): value},
    "reference": {(load_N, pressure_Pa): value or None}}]``, in file then column order; a
    reference is None off the study's grid or for a symbol it does not print."""
    import csv

    from ..units import split_column

    tables = _study_tables(campaign)
    series = []
    for name in TABLE_FILES:
        path = Path(out) / "tables" / name
        if not path.is_file():
            continue
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(fh))
        cols = [c for c in (rows[0] if rows else {}) if c not in ("load_N", "pressure_Pa",
                                                                  "notes")]
        for col in cols:
            try:
                sym, unit = split_column(col)
            except ValueError:
                continue
            if sym in skip or (name != "identified.csv" and sym not in tables):
                continue
            ident, ref = {}, {}
            for r in rows:
                try:
                    v = float(r[col])
                except (TypeError, ValueError):
                    continue
                cond = (float(r["load_N"]), float(r["pressure_Pa"]))
                ident[cond] = v
                ref[cond] = _study_value(tables.get(sym), sym, *cond)
            if ident:
                series.append({"symbol": sym, "unit": unit, "file": name,
                               "identified": ident, "reference": ref})
    return series


def _study_value(table, sym: str, load_N: float, pressure_Pa: float):
    """The study's printed value of ``sym`` at a condition of its grid (None elsewhere: the
    report does not interpolate the reference)."""
    if table is None or not (np.isclose(table.loads_N, load_N).any()
                             and np.isclose(table.pressures_Pa, pressure_Pa).any()):
        return None
    v = table.at(load_N, pressure_Pa)[sym]
    return float(v) if math.isfinite(v) else None


def _audit_notes(campaign: dict, comparison: list) -> dict:
    """``{(symbol, load_N, pressure_Pa): [finding kind: message]}`` for the reference values
    that the audit of the study's tables flags (HLFS only)."""
    if campaign.get("tire") != "hlfs":
        return {}
    import warnings

    try:
        from identify.audit import audit_tables
    except ImportError:
        return {}
    from ..reference import hlfs

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = hlfs()
        report = audit_tables()
    notes = {}
    for c in comparison:
        for sym in c["parameters"]:
            m = re.match(r"'([^']+)' of Table (\S+)", ref.field_source(sym))
            if not m:
                continue
            found = report.covering(m.group(2), m.group(1), c["load_N"], c["pressure_Pa"] / 1e3)
            if found:
                notes[(sym, c["load_N"], c["pressure_Pa"])] = [
                    f"{f.kind} (Table {m.group(2)} {m.group(1)}): {f.message}" for f in found]
    return notes


def campaign_validation(campaign: dict, ident: list) -> dict:
    """The validation cases (:func:`identify.diagnose.validate.validation_cases`) with the
    campaign's results as the simulated values where it has the measured case's condition:

    * ``vertical_stiffness``: ``k_tot`` of the campaign's ``vertical_stiffness`` record at
      the measured inflation pressure (the load nearest the measured one, if several);
    * ``clayey_loam_sinkage_80kPa``: the sinkage at 80 kPa interpolated on the campaign's
      ``pressure_sinkage`` record, when the campaign's soil is clayey loam and the record
      reaches 80 kPa.

    Every other case keeps ``simulated: None`` with the reason. Returns ``{"cases": [...]}``,
    or ``{"cases": [], "error": "..."}`` if ``identify`` is not installed.
    """
    try:
        from identify.diagnose.validate import CASE_UNITS, _measured_tire, validation_cases
    except ImportError as exc:
        return {"cases": [], "error": f"identify is not installed ({exc})"}
    simulated = {}
    tag = f"campaign preset {campaign['preset']['name']}"
    measured = _measured_tire() if campaign.get("tire") == "hlfs" else {}
    if "vertical stiffness" in measured:
        row = measured["vertical stiffness"][1]
        p_meas = float(row["inflation_kPa"]) * 1e3
        cand = [e for e in ident if e["kind"] == "vertical_stiffness"
                and abs(e["pressure_Pa"] - p_meas) < 1.0 and "k_tot" in e["result"]["values"]]
        if cand:
            e = cand[0]
            simulated["vertical_stiffness"] = {
                "simulated": float(e["result"]["values"]["k_tot"]["value"]),
                "unit": CASE_UNITS["vertical_stiffness"],
                "source": f"{tag}: {e['record']} ({e['load_N'] / 1e3:g} kN ramp, "
                          f"{e['pressure_Pa'] / 1e3:g} kPa)"}
    if campaign.get("soil") == "clayey_loam":
        from ..records import read_record

        for e in ident:
            if e["kind"] != "pressure_sinkage":
                continue
            rec = read_record(Path(campaign["_out"]) / e["record"])
            z, pr = rec.columns.get("z"), rec.columns.get("p")
            if z is None or pr is None or pr.max() < 80e3:
                continue
            i = int(np.argmax(pr >= 80e3))
            z80 = float(np.interp(80e3, pr[:i + 1], z[:i + 1])) if i > 0 else float(z[0])
            simulated["clayey_loam_sinkage_80kPa"] = {
                "simulated": z80, "unit": CASE_UNITS["clayey_loam_sinkage_80kPa"],
                "source": f"{tag}: {e['record']} (plate sinkage at 80 kPa, interpolated)"}
            break
    report = validation_cases(simulated)
    have = {e["kind"] for e in ident}
    why = {"vertical_stiffness": ("vertical_stiffness", "a vertical_stiffness record at the "
                                  "measured pressure"),
           "clayey_loam_sinkage_80kPa": ("pressure_sinkage", "a pressure_sinkage record on "
                                         "clayey loam reaching 80 kPa")}
    for case in report["cases"]:
        if case["simulated"] is None and case["name"] in why:
            kind, need = why[case["name"]]
            if kind in have:  # the campaign ran the test, but not where the case was measured
                case["reason"] = f"{tag} has no {need}; " + case["reason"]
    return report


def write_report(out, *, force: bool = False) -> dict:
    """Write the report of the finished campaign in folder ``out``; returns the paths.

    The report is redrawn only when the campaign's results (``campaign.json``,
    ``identification.json``, ``comparison.json``) or this module changed since it was last
    written (``report/inputs.sha256``), or with ``force=True``.

    Raises
    ------
    ValueError
        ``out`` is not a finished campaign (no identification.json or comparison.json).
    ImportError
        matplotlib is not installed (``pip install 'rigidring[plot]'``).
    """
    from ..records import read_record

    out = Path(out)
    need = [out / n for n in ("campaign.json", "identification.json", "comparison.json")]
    missing = [p.name for p in need if not p.is_file()]
    if missing:
        raise ValueError(f"{out}: not a finished campaign (missing {', '.join(missing)}); run "
                         "`rigidring campaign run --out DIR` to the end first")
    rdir = out / "report"
    img = rdir / "img"
    # unchanged inputs and report code: the report on disk is current
    import hashlib

    h_in = hashlib.sha256(Path(__file__).read_bytes())
    for p in need:
        h_in.update(p.read_bytes())
    stamp = rdir / "inputs.sha256"
    if not force and stamp.is_file() and stamp.read_text().strip() == h_in.hexdigest() \
            and (rdir / "report.html").is_file() and (rdir / "report.md").is_file():
        return {"markdown": str(rdir / "report.md"), "html": str(rdir / "report.html"),
                "images": sorted(str(p) for p in img.glob("*.png")), "reused": True}
    stamp.unlink(missing_ok=True)
    campaign, ident, comparison = (json.loads(p.read_text()) for p in need)
    campaign["_out"] = str(out)
    validation = campaign_validation(campaign, ident)
    pending = campaign.get("pending", [])
    plt = _plt()
    img.mkdir(parents=True, exist_ok=True)
    figures = []  # (section, title, file, caption)
    for entry in ident:
        rec = read_record(out / entry["record"])
        name = Path(entry["record"]).stem + ".png"
        cap = _record_figure(plt, rec, entry, img / name)
        figures.append(("records", f"{entry['kind']}, {entry['load_N'] / 1e3:g} kN, "
                        f"{entry['pressure_Pa'] / 1e3:g} kPa", name, cap))
    symbols = {}
    for c in comparison:
        for s, v in c["parameters"].items():
            symbols.setdefault(s, v["unit"])
    for s, u in sorted(symbols.items()):
        name = f"param_{s}.png"
        _parameter_figure(plt, comparison, s, u, img / name)
        figures.append(("parameters", f"{s} ({u})", name, "identified (solid) and reference "
                        "(dashed) against load, one colour per pressure"))
    # a comparison symbol without a reference there (k_soil: the comparison is on rigid
    # ground) is drawn again beside the study's soil value
    grid = grid_outputs(out, campaign, skip={s for c in comparison for s, v in
                                             c["parameters"].items()
                                             if v["reference"] is not None})
    for g in grid:
        name = f"grid_{g['symbol']}.png"
        _grid_figure(plt, g["identified"], g["reference"], g["symbol"], g["unit"], img / name)
        src = ("reported (tables/identified.*)" if g["file"] == "identified.csv"
               else f"tables/{g['file']}")
        figures.append(("grid", f"{g['symbol']} ({g['unit']})", name,
                        f"{src}: identified (solid) and the study's value (dashed, where it "
                        "prints one) against load, one colour per pressure"))
    notes = _audit_notes(campaign, comparison)
    rows = []
    for c in comparison:
        for s, v in sorted(c["parameters"].items()):
            rows.append((c["load_N"], c["pressure_Pa"], s, v["unit"], v["identified"],
                         v["reference"], v["relative_difference"],
                         notes.get((s, c["load_N"], c["pressure_Pa"]), [])))
    title = (f"Campaign report: {campaign['tire']} on {campaign['soil']}, preset "
             f"{campaign['preset']['name']}")
    intro = (f"{len(campaign['tasks'])} tests over loads "
             f"{', '.join(f'{x / 1e3:g}' for x in campaign['loads_N'])} kN and pressures "
             f"{', '.join(f'{x / 1e3:g}' for x in campaign['pressures_Pa'])} kPa. "
             f"{campaign['preset']['description']}")
    md = [f"# {title}", "", intro, "", "## Records and picked values", ""]
    for sec, t, name, cap in figures:
        if sec == "records":
            md += [f"### {t}", "", f"![{t}](img/{name})", "", cap, ""]
    md += ["## Parameters against load and pressure", ""]
    for sec, t, name, cap in figures:
        if sec == "parameters":
            md += [f"### {t}", "", f"![{t}](img/{name})", "", cap, ""]
    md += ["## Table values and coupled outputs against load and pressure", "",
           "The tables' own columns that the study prints (e.g. k_tot, f, k_tot_soil) and "
           "every value the preset reports in tables/identified.* (soil, coupled and towed "
           "tests), beside the study's value where it prints one (its soil values are on "
           "clayey loam).", ""]
    for sec, t, name, cap in figures:
        if sec == "grid":
            md += [f"### {t}", "", f"![{t}](img/{name})", "", cap, ""]
    md += _grid_table_md(grid)
    md += ["## Identified vs reference", "",
           "Reference: the tire's reference data set (HLFS: the study's tables). A mark "
           "(audit) flags a reference value that the audit of the study's tables questions.", "",
           "| load (kN) | pressure (kPa) | symbol | unit | identified | reference | "
           "difference | audit |", "|---|---|---|---|---|---|---|---|"]
    for ld, p, s, u, a, b, d, n in rows:
        md.append(f"| {ld / 1e3:g} | {p / 1e3:g} | {s} | {u} | {_fmt(a)} | {_fmt(b)} | "
                  f"{'-' if d is None else f'{100 * d:+.2f} %'} | "
                  f"{'; '.join(n).replace('|', '/') if n else ''} |")
    vrows = []
    for c in validation.get("cases", []):
        sim = c.get("simulated")
        vrows.append((c["name"], c["unit"], _fmt(c["measured"]), _fmt(sim),
                      "-" if c.get("error_pct") is None else f"{c['error_pct']:+.1f} %",
                      c.get("source") or c.get("reason") or ""))
    tir_errors = [(c["load_N"], c["pressure_Pa"], c["tir_error"]) for c in comparison
                  if c.get("tir_error")]
    if tir_errors:
        md += ["", "No .tir file for these conditions: the identified parameters, completed "
               "with the reference values for the parameters the preset does not identify, "
               "are not a valid parameter set:", ""]
        md += [f"- {ld / 1e3:g} kN, {p / 1e3:g} kPa: {e}" for ld, p, e in tir_errors]
    md += ["", "## Validation against the study's measurements", "",
           "As `rigidring validate`; the campaign's own result is the simulated value where it "
           "has the measured case's condition, otherwise the case says why it is not simulated.",
           ""]
    if validation.get("error"):
        md += [f"Not available: {validation['error']}.", ""]
    else:
        md += ["| case | unit | measured | simulated | error | source or reason |",
               "|---|---|---|---|---|---|"]
        md += [f"| {' | '.join(str(x).replace('|', '/') for x in r)} |" for r in vrows]
    md += ["", "## Tests not yet available", ""]
    if pending:
        md += [f"- `{t['kind']}` ({t['ground']}, `{t['simulate']}`): {t['reason']}"
               for t in pending]
    else:
        md += ["None: the preset runs every test it names."]
    md_text = "\n".join(md) + "\n"
    _atomic(rdir / "report.md", md_text.encode())
    # HTML: the same content, images embedded
    h = ["<!DOCTYPE html>", "<html lang='en'><head><meta charset='utf-8'>",
         f"<title>{html.escape(title)}</title>",
         "<style>body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em}"
         "table{border-collapse:collapse;font-size:0.85em}td,th{border:1px solid #ccc;"
         "padding:0.2em 0.5em}td.audit{color:#a40}img{max-width:100%}</style></head><body>",
         f"<h1>{html.escape(title)}</h1>", f"<p>{html.escape(intro)}</p>"]
    for heading, sec in (("Records and picked values", "records"),
                         ("Parameters against load and pressure", "parameters"),
                         ("Table values and coupled outputs against load and pressure",
                          "grid")):
        h.append(f"<h2>{heading}</h2>")
        for s2, t, name, cap in figures:
            if s2 != sec:
                continue
            data = base64.b64encode((img / name).read_bytes()).decode()
            h += [f"<h3>{html.escape(t)}</h3>",
                  f"<img alt='{html.escape(t)}' src='data:image/png;base64,{data}'>",
                  f"<p>{html.escape(cap)}</p>"]
    h += _grid_table_html(grid)
    h += ["<h2>Identified vs reference</h2>", "<table><tr><th>load (kN)</th><th>pressure (kPa)"
          "</th><th>symbol</th><th>unit</th><th>identified</th><th>reference</th>"
          "<th>difference</th><th>audit</th></tr>"]
    for ld, p, s, u, a, b, d, n in rows:
        h.append(f"<tr><td>{ld / 1e3:g}</td><td>{p / 1e3:g}</td><td>{s}</td><td>{u}</td>"
                 f"<td>{_fmt(a)}</td><td>{_fmt(b)}</td>"
                 f"<td>{'-' if d is None else f'{100 * d:+.2f} %'}</td>"
                 f"<td class='audit'>{html.escape('; '.join(n))}</td></tr>")
    h.append("</table>")
    if tir_errors:
        h.append("<p>No .tir file for these conditions: the identified parameters, completed "
                 "with the reference values for the parameters the preset does not identify, "
                 "are not a valid parameter set:</p><ul>" + "".join(
                     f"<li>{ld / 1e3:g} kN, {p / 1e3:g} kPa: {html.escape(e)}</li>"
                     for ld, p, e in tir_errors) + "</ul>")
    h += ["<h2>Validation against the study's measurements</h2>"]
    if validation.get("error"):
        h.append(f"<p>Not available: {html.escape(validation['error'])}.</p>")
    else:
        h.append("<table><tr><th>case</th><th>unit</th><th>measured</th><th>simulated</th>"
                 "<th>error</th><th>source or reason</th></tr>")
        h += ["<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in r) + "</tr>"
              for r in vrows]
        h.append("</table>")
    h.append("<h2>Tests not yet available</h2>")
    h.append("<ul>" + "".join(f"<li><code>{html.escape(t['kind'])}</code> "
                              f"({html.escape(t['ground'])}, <code>"
                              f"{html.escape(t['simulate'])}</code>): "
                              f"{html.escape(t['reason'])}</li>" for t in pending) + "</ul>"
             if pending else "<p>None: the preset runs every test it names.</p>")
    # after load, the page records how many images decoded (read by the headless-browser test)
    h += [
          "<script>window.addEventListener('load',function(){var im=document.images,n=0;"
          "for(var i=0;i<im.length;i++){if(im[i].complete&&im[i].naturalWidth>0)n++;}"
          "document.body.setAttribute('data-images-loaded',n+'/'+im.length);});</script>",
          "</body></html>"]
    _atomic(rdir / "report.html", ("\n".join(h) + "\n").encode())
    _atomic(stamp, (h_in.hexdigest() + "\n").encode())
    return {"markdown": str(rdir / "report.md"), "html": str(rdir / "report.html"),
            "images": sorted(str(p) for p in img.glob("*.png")), "reused": False}


def _grid_rows(grid: list) -> list:
    """``(load_N, pressure_Pa, symbol, unit, identified, study, relative difference)``."""
    rows = []
    for g in grid:
        for cond in sorted(g["identified"]):
            a, b = g["identified"][cond], g["reference"].get(cond)
            rows.append((*cond, g["symbol"], g["unit"], a, b, (a / b - 1) if b else None))
    return rows


def _grid_table_md(grid: list) -> list:
    if not grid:
        return []
    md = ["| load (kN) | pressure (kPa) | symbol | unit | identified | study | difference |",
          "|---|---|---|---|---|---|---|"]
    for ld, p, s, u, a, b, d in _grid_rows(grid):
        md.append(f"| {ld / 1e3:g} | {p / 1e3:g} | {s} | {u} | {_fmt(a)} | {_fmt(b)} | "
                  f"{'-' if d is None else f'{100 * d:+.2f} %'} |")
    return md + [""]


def _grid_table_html(grid: list) -> list:
    if not grid:
        return []
    h = ["<table><tr><th>load (kN)</th><th>pressure (kPa)</th><th>symbol</th><th>unit</th>"
         "<th>identified</th><th>study</th><th>difference</th></tr>"]
    for ld, p, s, u, a, b, d in _grid_rows(grid):
        h.append(f"<tr><td>{ld / 1e3:g}</td><td>{p / 1e3:g}</td><td>{html.escape(s)}</td>"
                 f"<td>{html.escape(u)}</td><td>{_fmt(a)}</td><td>{_fmt(b)}</td>"
                 f"<td>{'-' if d is None else f'{100 * d:+.2f} %'}</td></tr>")
    return h + ["</table>"]


def _atomic(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)
