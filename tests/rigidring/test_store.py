"""The results store: one entry per input hash, atomic, verified on read, claims and failures."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from rigidring.store import Store, StoreError, canonical_json, code_fingerprint, input_hash

INPUTS = {"tire": "hlfs", "condition": {"load_N": 6000.0, "pressure_Pa": 193e3},
          "rig": {"dt_s": 1e-4}, "code": "x"}


def _produce(folder):
    (folder / "a.csv").write_text("t_s,y_m\n0.0,1.0\n1.0,2.0\n")
    (folder / "a.json").write_text('{"k": 1}')


def test_key_is_hash_of_canonical_inputs():
    """The key is the SHA-256 of canonical JSON: key order and numpy scalar types do not matter,
    a changed value does."""
    a = input_hash(INPUTS)
    b = input_hash({"code": "x", "rig": {"dt_s": np.float64(1e-4)},
                    "condition": {"pressure_Pa": 193000.0, "load_N": 6000.0}, "tire": "hlfs"})
    assert a == b and len(a) == 64
    assert input_hash({**INPUTS, "code": "y"}) != a
    with pytest.raises(StoreError, match=r"inputs.rig.dt_s: must be finite"):
        canonical_json({"rig": {"dt_s": float("nan")}})
    with pytest.raises(StoreError, match="not JSON-able"):
        canonical_json({"x": object()})


def test_code_fingerprint_is_stable_hex():
    """The fingerprint hashes the package sources; it is a 64-digit hex string, the same twice."""
    f = code_fingerprint(("rigidring",))
    assert len(f) == 64 and f == code_fingerprint(["rigidring"])


def test_put_get_round_trip_and_status(tmp_path):
    store = Store(tmp_path)
    key = input_hash(INPUTS)
    assert store.status([key])[0].state == "missing"
    d = store.put(INPUTS, _produce)
    assert d == store.entry_dir(key)
    assert store.verify(key) == (True, "")
    assert store.inputs(key) == json.loads(canonical_json(INPUTS))
    assert sorted(store.files(key)) == ["a.csv", "a.json"]
    assert store.status() [0].state == "done"
    # nothing left in tmp
    assert list((tmp_path / "tmp").iterdir()) == []


@pytest.mark.parametrize("tamper", ["truncate", "edit_hash", "edit_inputs", "no_manifest",
                                    "delete_file", "flip_byte"])
def test_tampered_entry_is_corrupt_and_replaced(tmp_path, tamper):
    """Any change to a stored entry makes verification fail (never used), and a new put
    replaces it with a valid one."""
    store = Store(tmp_path)
    key = input_hash(INPUTS)
    d = store.put(INPUTS, _produce)
    csv = d / "a.csv"
    if tamper == "truncate":
        csv.write_bytes(csv.read_bytes()[:10])
    elif tamper == "edit_hash":
        man = json.loads((d / "manifest.json").read_text())
        man["input_hash"] = "0" * 64
        (d / "manifest.json").write_text(json.dumps(man))
    elif tamper == "edit_inputs":
        (d / "inputs.json").write_text((d / "inputs.json").read_text().replace("6000", "9000"))
    elif tamper == "no_manifest":
        (d / "manifest.json").unlink()
    elif tamper == "delete_file":
        (d / "a.json").unlink()
    else:
        b = bytearray(csv.read_bytes())
        b[5] ^= 1
        csv.write_bytes(bytes(b))
    ok, reason = store.verify(key)
    assert not ok and reason
    assert store.get(key) is None
    assert store.status([key])[0].state == "corrupt"
    store.put(INPUTS, _produce)
    assert store.verify(key) == (True, "")


def test_failed_produce_commits_nothing_and_failure_is_kept(tmp_path):
    store = Store(tmp_path)
    key = input_hash(INPUTS)

    def boom(folder):
        (folder / "half.csv").write_text("t_s\n")
        raise RuntimeError("solver diverged at t = 0.3 s")

    with pytest.raises(RuntimeError):
        store.put(INPUTS, boom)
    assert not store.entry_dir(key).exists()
    assert list((tmp_path / "tmp").iterdir()) == []
    try:
        boom(tmp_path / "tmp")
    except RuntimeError as exc:
        store.fail(key, exc)
    st = store.status([key])[0]
    assert st.state == "failed" and "solver diverged at t = 0.3 s" in st.detail["error"]
    store.put(INPUTS, _produce)
    assert store.status([key])[0].state == "done"


def test_claims_live_and_stale(tmp_path):
    """A live claim blocks a second claim and shows as running; a claim by a dead pid on this
    host is stale and taken over."""
    store = Store(tmp_path)
    key = input_hash(INPUTS)
    assert store.claim(key)
    assert not store.claim(key)  # our own live claim
    st = store.status([key])[0]
    assert st.state == "running" and st.detail["pid"] == os.getpid()
    store.release(key)
    assert store.status([key])[0].state == "missing"
    # a claim written by a process that has exited
    code = ("import sys; from rigidring.store import Store; "
            f"Store(sys.argv[1]).claim({key!r})")
    subprocess.run([sys.executable, "-c", code, str(tmp_path)], check=True)
    st = store.status([key])[0]
    assert st.state == "missing" and "stale_claim" in st.detail
    assert store.claim(key)
    store.release(key)


def test_bad_key_is_refused(tmp_path):
    with pytest.raises(StoreError, match="SHA-256 hex digest"):
        Store(tmp_path).entry_dir("../etc")


def test_partial_write_of_a_killed_writer_is_cleaned(tmp_path):
    """A writer SIGKILLed inside put() leaves its temporary folder and no entry: the key is
    missing (never half-visible), and clean_tmp() removes the folder of the dead pid only."""
    key = input_hash(INPUTS)
    code = ("import os, sys, signal; from rigidring.store import Store\n"
            "def produce(d):\n"
            "    (d / 'a.csv').write_text('t_s\\n0\\n')\n"
            "    os.kill(os.getpid(), signal.SIGKILL)\n"
            f"Store(sys.argv[1]).put({INPUTS!r}, produce)\n")
    res = subprocess.run([sys.executable, "-c", code, str(tmp_path)])
    assert res.returncode == -9
    store = Store(tmp_path)
    assert store.status([key])[0].state == "missing"
    left = list((tmp_path / "tmp").iterdir())
    assert len(left) == 1
    live = tmp_path / "tmp" / f"{key}.{store.host}.{os.getpid()}.abc"
    live.mkdir()
    assert store.clean_tmp() == [left[0].name]
    assert [p.name for p in (tmp_path / "tmp").iterdir()] == [live.name]
