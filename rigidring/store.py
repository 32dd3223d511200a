"""A content-addressed store of test results: each result is kept once, verified on every read.

Key
    A task's *inputs* are a JSON-able dict holding everything that determines its result (tire,
    soil, condition, rig settings, preset, the simulating function, the package version and a
    code fingerprint, :func:`code_fingerprint`). Its key is the SHA-256 of the canonical JSON
    of those inputs (:func:`canonical_json`: sorted keys, no spaces, floats by ``repr``), so
    two tasks with the same inputs share one entry and any change makes a new entry.

Layout (under the store's root)::

    entries/<key>/inputs.json     the canonical inputs (their SHA-256 is the key)
    entries/<key>/<files>         the result files (e.g. a record's CSV and JSON sidecar)
    entries/<key>/manifest.json   {"format", "input_hash", "files": {name: {"sha256", "bytes"}},
                                   "status": "done", "created", "host", "pid", "seconds"}
    claims/<key>.json             a running task: {"pid", "host", "start"} (exclusive create)
    failed/<key>.json             a failed task: {"error", "traceback", "host", "pid", "time"}
    events.jsonl                  one line per task start / finish / failure (for audits)

Writes are atomic: an entry is built in ``tmp/<key>.<host>.<pid>.<random>/`` and renamed into
``entries/`` in one ``os.replace``; the manifest is written last inside it. Folders left in
``tmp/`` by a killed writer are removed by :meth:`Store.clean_tmp`. An entry is *used* only if
:meth:`Store.verify` passes: the manifest parses, its ``input_hash`` is the key, the stored
inputs hash to the key, and every listed file exists with the listed size and SHA-256. Anything
else (a truncated or edited file, an edited hash, a missing manifest) makes the entry *corrupt*:
it is reported, never read, and the task runs again and replaces it.

Claims: :meth:`Store.claim` creates ``claims/<key>.json`` exclusively. A claim whose process is
dead (same host, pid gone) is stale and taken over; a claim from another host is trusted unless
older than ``stale_after_s``.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import socket
import time
import traceback as _tb
import uuid
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Mapping

__all__ = ["Store", "StoreError", "EntryStatus", "canonical_json", "input_hash",
           "code_fingerprint", "STORE_FORMAT"]

STORE_FORMAT = "rigidring-store/1"


class StoreError(ValueError):
    """Bad store input: inputs that are not JSON-able, an unknown key, a bad root."""


def _canon(obj, where="inputs"):
    if isinstance(obj, Mapping):
        out = {}
        for k, v in obj.items():
            if not isinstance(k, str):
                raise StoreError(f"{where}: keys must be strings, got {k!r}")
            out[k] = _canon(v, f"{where}.{k}")
        return out
    if isinstance(obj, (list, tuple)):
        return [_canon(v, f"{where}[{i}]") for i, v in enumerate(obj)]
    if isinstance(obj, bool) or obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, int):
        return int(obj)
    try:
        x = float(obj)
    except (TypeError, ValueError):
        raise StoreError(f"{where}: not JSON-able ({type(obj).__name__}: {obj!r})") from None
    if not math.isfinite(x):
        raise StoreError(f"{where}: must be finite, got {x!r}")
    return x


def canonical_json(obj) -> bytes:
    """Canonical UTF-8 JSON of ``obj``: sorted keys, ``(",", ":")`` separators, numpy scalars
    as Python numbers, NaN and inf refused (:class:`StoreError`)."""
    return json.dumps(_canon(obj), sort_keys=True, separators=(",", ":"),
                      ensure_ascii=False, allow_nan=False).encode("utf-8")


def input_hash(inputs) -> str:
    """SHA-256 (hex) of :func:`canonical_json` of ``inputs``: the store key."""
    return hashlib.sha256(canonical_json(inputs)).hexdigest()


_FINGERPRINTS: dict = {}


def code_fingerprint(packages: Iterable[str] = ("rigidring",)) -> str:
    """SHA-256 over the Python sources of the given top-level packages.

    Every ``*.py`` file under each package folder (found by import, ``__pycache__`` skipped)
    contributes its path relative to the package's parent and its bytes, in sorted order; so
    any edit of the code that could change a result changes the fingerprint (and with it every
    key that includes it). Command-line modules (``cli.py``, ``_cli*.py``: argument parsing
    only) are left out, so that wiring a new subcommand does not invalidate stored results.
    Computed once per process and package set.
    """
    import importlib.util

    names = tuple(sorted(set(packages)))
    if names in _FINGERPRINTS:
        return _FINGERPRINTS[names]
    h = hashlib.sha256()
    for name in names:
        spec = importlib.util.find_spec(name)
        if spec is None or not spec.submodule_search_locations:
            raise StoreError(f"code_fingerprint: {name!r} is not an importable package")
        root = Path(list(spec.submodule_search_locations)[0])
        for path in sorted(root.rglob("*.py")):
            if "__pycache__" in path.parts or path.name == "cli.py" \
                    or path.name.startswith("_cli"):
                continue
            h.update(str(path.relative_to(root.parent)).encode())
            h.update(b"\0")
            h.update(path.read_bytes())
            h.update(b"\0")
    _FINGERPRINTS[names] = h.hexdigest()
    return _FINGERPRINTS[names]


def _sha256_file(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _write_atomic(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    # a zombie (killed, not yet reaped) is dead for our purpose
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return True


@dataclass(frozen=True)
class EntryStatus:
    """State of one key: ``state`` is ``done``, ``running``, ``missing``, ``failed`` or
    ``corrupt``; ``detail`` is the claim (running), the error (failed) or the reason
    (corrupt)."""

    key: str
    state: str
    detail: dict = field(default_factory=dict)


class Store:
    """A results store rooted at a folder (created if missing).

    Parameters
    ----------
    root : str or Path
        Store folder.
    stale_after_s : float or None
        A claim from another host older than this (s) is treated as stale (default None:
        trusted until released). Claims from this host are checked by pid.
    """

    def __init__(self, root, *, stale_after_s: float | None = None):
        self.root = Path(root)
        for sub in ("entries", "claims", "failed", "tmp"):
            (self.root / sub).mkdir(parents=True, exist_ok=True)
        self.stale_after_s = stale_after_s
        self.host = socket.gethostname()

    # ------------------------------------------------------------------ paths
    def entry_dir(self, key: str) -> Path:
        """Folder of the entry of ``key`` (it may not exist)."""
        _check_key(key)
        return self.root / "entries" / key

    def _claim_path(self, key: str) -> Path:
        return self.root / "claims" / f"{key}.json"

    def _failed_path(self, key: str) -> Path:
        return self.root / "failed" / f"{key}.json"

    # ------------------------------------------------------------------ events
    def log_event(self, event: str, key: str, **info) -> None:
        """Append one line to ``events.jsonl`` (a single ``write`` on an O_APPEND file)."""
        line = json.dumps({"event": event, "key": key, "time": time.time(), "host": self.host,
                           "pid": os.getpid(), **info}, sort_keys=True, default=str) + "\n"
        fd = os.open(self.root / "events.jsonl", os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        try:
            os.write(fd, line.encode())
        finally:
            os.close(fd)

    def events(self) -> list[dict]:
        """All events logged so far (a torn last line from a killed writer is skipped)."""
        path = self.root / "events.jsonl"
        if not path.is_file():
            return []
        out = []
        for line in path.read_text().splitlines():
            try:
                out.append(json.loads(line))
            except json.JSONDecodeError:
                continue
        return out

    # ------------------------------------------------------------------ verify / read
    def verify(self, key: str) -> tuple[bool, str]:
        """Check the entry of ``key``; returns ``(ok, reason)`` (reason ``""`` when ok,
        ``"missing"`` when there is no entry)."""
        d = self.entry_dir(key)
        if not d.is_dir():
            return False, "missing"
        man_path = d / "manifest.json"
        if not man_path.is_file():
            return False, "no manifest (partial entry)"
        try:
            man = json.loads(man_path.read_text())
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            return False, f"manifest is not valid JSON ({exc})"
        if not isinstance(man, dict) or man.get("format") != STORE_FORMAT:
            return False, f"manifest format is not {STORE_FORMAT!r}"
        if man.get("input_hash") != key:
            return False, f"manifest input_hash {man.get('input_hash')!r} is not the key"
        if man.get("status") != "done":
            return False, f"manifest status {man.get('status')!r}"
        inputs = d / "inputs.json"
        if not inputs.is_file() or _sha256_file(inputs) != key:
            return False, "inputs.json does not hash to the key"
        files = man.get("files")
        if not isinstance(files, dict):
            return False, "manifest has no files table"
        for name, info in files.items():
            p = d / name
            if not p.is_file():
                return False, f"file {name!r} is missing"
            if p.stat().st_size != info.get("bytes"):
                return False, (f"file {name!r} has {p.stat().st_size} bytes, manifest says "
                               f"{info.get('bytes')} (truncated or edited)")
            if _sha256_file(p) != info.get("sha256"):
                return False, f"file {name!r}: content hash mismatch"
        return True, ""

    def get(self, key: str) -> Path | None:
        """The verified entry folder of ``key``, or None if missing or corrupt."""
        ok, _ = self.verify(key)
        return self.entry_dir(key) if ok else None

    def inputs(self, key: str) -> dict:
        """The stored inputs of a verified entry."""
        d = self.get(key)
        if d is None:
            raise StoreError(f"no verified entry for key {key}")
        return json.loads((d / "inputs.json").read_text())

    def manifest(self, key: str) -> dict:
        """The manifest of a verified entry (``files`` holds each file's SHA-256 and size)."""
        d = self.get(key)
        if d is None:
            raise StoreError(f"no verified entry for key {key}")
        return json.loads((d / "manifest.json").read_text())

    def files(self, key: str) -> dict[str, Path]:
        """``{name: path}`` of the result files of a verified entry."""
        d = self.get(key)
        if d is None:
            raise StoreError(f"no verified entry for key {key}")
        man = json.loads((d / "manifest.json").read_text())
        return {name: d / name for name in sorted(man["files"])}

    # ------------------------------------------------------------------ write
    def put(self, inputs: Mapping, produce: Callable[[Path], object], *,
            key: str | None = None) -> Path:
        """Run ``produce(folder)`` to write the result files into a fresh temporary folder,
        then commit them as the entry of ``inputs`` (atomically, replacing a corrupt one).

        Returns the entry folder. On an exception in ``produce`` nothing is committed and the
        temporary folder is removed.
        """
        data = canonical_json(inputs)
        k = hashlib.sha256(data).hexdigest()
        if key is not None and key != k:
            raise StoreError(f"key {key} is not the hash of the inputs ({k})")
        t0 = time.perf_counter()
        tmp = self.root / "tmp" / f"{k}.{self.host}.{os.getpid()}.{uuid.uuid4().hex}"
        tmp.mkdir()
        try:
            produce(tmp)
            files = {}
            for p in sorted(tmp.rglob("*")):
                if p.is_file():
                    rel = str(p.relative_to(tmp))
                    files[rel] = {"sha256": _sha256_file(p), "bytes": p.stat().st_size}
            if "inputs.json" in files or "manifest.json" in files:
                raise StoreError("result files may not be named inputs.json or manifest.json")
            _write_atomic(tmp / "inputs.json", data)
            man = {"format": STORE_FORMAT, "input_hash": k, "files": files, "status": "done",
                   "created": time.time(), "host": self.host, "pid": os.getpid(),
                   "seconds": time.perf_counter() - t0}
            _write_atomic(tmp / "manifest.json", json.dumps(man, indent=1, sort_keys=True).encode())
            final = self.entry_dir(k)
            if final.exists():
                trash = self.root / "tmp" / f"trash.{k}.{uuid.uuid4().hex}"
                os.replace(final, trash)
                shutil.rmtree(trash, ignore_errors=True)
            os.replace(tmp, final)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        self._failed_path(k).unlink(missing_ok=True)
        return final

    def clean_tmp(self) -> list[str]:
        """Remove the temporary folders left by writers that died (this host, pid gone);
        returns their names. Folders of live writers and of other hosts are kept."""
        removed = []
        for p in (self.root / "tmp").iterdir():
            parts = p.name.split(".")
            if p.name.startswith("trash."):
                owner_dead = True
            elif len(parts) >= 4 and parts[-2].isdigit():
                host, pid = ".".join(parts[1:-2]), int(parts[-2])
                owner_dead = host == self.host and not _pid_alive(pid)
            else:
                owner_dead = False
            if owner_dead:
                shutil.rmtree(p, ignore_errors=True) if p.is_dir() else p.unlink(missing_ok=True)
                removed.append(p.name)
        return removed

    # ------------------------------------------------------------------ claims
    def claim(self, key: str) -> bool:
        """Claim ``key`` for this process; False if a live claim exists (a stale one is taken
        over)."""
        path = self._claim_path(key)
        doc = json.dumps({"pid": os.getpid(), "host": self.host, "start": time.time()}).encode()
        for _ in range(3):
            try:
                fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                if self._claim_is_stale(path):
                    path.unlink(missing_ok=True)
                    continue
                return False
            try:
                os.write(fd, doc)
            finally:
                os.close(fd)
            return True
        return False

    def _read_claim(self, path: Path) -> dict | None:
        try:
            return json.loads(path.read_text())
        except (OSError, json.JSONDecodeError, UnicodeDecodeError):
            return None

    def _claim_is_stale(self, path: Path) -> bool:
        c = self._read_claim(path)
        if c is None:
            # unreadable: a writer killed between create and write, or one writing right now
            try:
                return time.time() - path.stat().st_mtime > 5.0
            except OSError:
                return True
        if c.get("host") == self.host:
            return not _pid_alive(int(c.get("pid", -1)))
        if self.stale_after_s is not None:
            return time.time() - float(c.get("start", 0.0)) > self.stale_after_s
        return False

    def release(self, key: str) -> None:
        """Remove this process's claim of ``key`` (another process's claim is left alone)."""
        path = self._claim_path(key)
        c = self._read_claim(path)
        if c is not None and c.get("pid") == os.getpid() and c.get("host") == self.host:
            path.unlink(missing_ok=True)

    def fail(self, key: str, error: BaseException | str) -> None:
        """Record a failure of ``key`` (message and traceback kept in ``failed/<key>.json``)."""
        tb = "".join(_tb.format_exception(error)) if isinstance(error, BaseException) else ""
        msg = f"{type(error).__name__}: {error}" if isinstance(error, BaseException) else error
        _write_atomic(self._failed_path(key), json.dumps(
            {"error": msg, "traceback": tb, "host": self.host, "pid": os.getpid(),
             "time": time.time()}, indent=1).encode())

    # ------------------------------------------------------------------ status
    def status(self, keys: Iterable[str] | None = None) -> list[EntryStatus]:
        """State of each key (default: every key with an entry, claim or failure).

        Order of precedence: a verified entry is ``done``; else a live claim is ``running``
        (stale claims are reported as ``missing`` with ``{"stale_claim": ...}``); else a
        recorded failure is ``failed``; else an entry that fails verification is ``corrupt``;
        else ``missing``.
        """
        if keys is None:
            found = {p.name for p in (self.root / "entries").iterdir() if p.is_dir()}
            found |= {p.stem for p in (self.root / "claims").glob("*.json")}
            found |= {p.stem for p in (self.root / "failed").glob("*.json")}
            keys = sorted(found)
        out = []
        for key in keys:
            ok, reason = self.verify(key)
            if ok:
                out.append(EntryStatus(key, "done"))
                continue
            cp = self._claim_path(key)
            detail: dict = {}
            if cp.is_file():
                c = self._read_claim(cp) or {}
                if not self._claim_is_stale(cp):
                    out.append(EntryStatus(key, "running", c))
                    continue
                detail["stale_claim"] = c
            fp = self._failed_path(key)
            if fp.is_file():
                try:
                    f = json.loads(fp.read_text())
                except (json.JSONDecodeError, UnicodeDecodeError):
                    f = {"error": "unreadable failure record"}
                out.append(EntryStatus(key, "failed", {**detail, **f}))
            elif reason != "missing":
                out.append(EntryStatus(key, "corrupt", {**detail, "reason": reason}))
            else:
                out.append(EntryStatus(key, "missing", detail))
        return out


def _check_key(key: str) -> None:
    if not (isinstance(key, str) and len(key) == 64 and all(c in "0123456789abcdef" for c in key)):
        raise StoreError(f"key must be a SHA-256 hex digest (64 lowercase hex digits), got {key!r}")
