"""Shipped data and data-path resolution: beside the case file > working directory >
$CRASHRECON_DATA > shipped data, for case files and ``crashrecon pulse`` alike."""

from __future__ import annotations

import gzip
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from crashrecon.case import load_case, resolve_data_path
from crashrecon.cli import app
from crashrecon.data import SHIPPED_DATA, data_candidates, resolve_data, shipped_data
from crashrecon.errors import CaseFileError, DataFileError
from crashrecon.io import read_nhtsa, read_test

runner = CliRunner()


@pytest.fixture
def no_env(monkeypatch, tmp_path):
    monkeypatch.delenv("CRASHRECON_DATA", raising=False)
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    monkeypatch.chdir(cwd)
    return cwd


def _pulse_csv(folder: Path, peak_g: float) -> Path:
    """A half-sine pulse (peak ``peak_g`` g, 100 ms) as time [s], acceleration [g]."""
    folder.mkdir(parents=True, exist_ok=True)
    t = np.arange(0.0, 0.1, 1e-4)
    a = -peak_g * np.sin(np.pi * t / 0.1)
    path = folder / "p.csv"
    path.write_text(
        "time,acc\n" + "".join(f"{x:.4f},{y:.6f}\n" for x, y in zip(t, a, strict=True))
    )
    return path


def _case(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "case.yaml"
    path.write_text(
        "title: t\nreference: r\nanalyses:\n"
        "  - {type: cfc_filter, data: p.csv, unit: g, cfc: 60}\n"
    )
    return path


def test_order_beside_case_then_cwd_then_env_then_shipped(no_env, tmp_path, monkeypatch):
    case_dir, env_a, env_b = tmp_path / "case", tmp_path / "a", tmp_path / "b"
    case = load_case(_case(case_dir))
    for folder in (env_a, env_b):
        _pulse_csv(folder, 10.0)
    monkeypatch.setenv("CRASHRECON_DATA", f"{env_a}{os.pathsep}{env_b}")
    places = [where for _, where in data_candidates("p.csv", case_dir)]
    assert places == [
        "beside the case file",
        "working directory",
        "$CRASHRECON_DATA",
        "$CRASHRECON_DATA",
        "shipped data",
    ]
    assert resolve_data_path("p.csv", case, "x") == (env_a / "p.csv").resolve()
    _pulse_csv(no_env, 10.0)
    assert resolve_data_path("p.csv", case, "x") == (no_env / "p.csv").resolve()
    _pulse_csv(case_dir, 10.0)
    assert resolve_data_path("p.csv", case, "x") == (case_dir / "p.csv").resolve()
    # absolute paths are taken as they are
    assert data_candidates(env_b / "p.csv", case_dir) == [(env_b / "p.csv", "as given")]


def test_shipped_data_comes_last(no_env, tmp_path, monkeypatch):
    # the shipped example resolves `nhtsa/v10146` from the package with nothing set...
    res = runner.invoke(app, ["solve", "--example", "nhtsa-10146-cfc-filter", "-q"])
    assert res.exit_code == 0, res.output
    assert resolve_data("nhtsa/v10146") == SHIPPED_DATA / "nhtsa" / "v10146"
    # ...and a folder of the same name in $CRASHRECON_DATA shadows it (here a broken one)
    fake = tmp_path / "env" / "nhtsa" / "v10146"
    fake.mkdir(parents=True)
    (fake / "v10146.EV5").write_text("not an EV5 file\n")
    monkeypatch.setenv("CRASHRECON_DATA", str(tmp_path / "env"))
    res = runner.invoke(app, ["solve", "--example", "nhtsa-10146-cfc-filter", "-q"])
    assert res.exit_code == 2 and str(fake) in res.output, res.output
    res = runner.invoke(app, ["pulse", "nhtsa/v10146"])
    assert res.exit_code == 2 and str(fake) in res.output, res.output


def test_pulse_resolves_like_case_files(no_env, tmp_path, monkeypatch):
    env = tmp_path / "env"
    _pulse_csv(env, 10.0)
    monkeypatch.setenv("CRASHRECON_DATA", str(env))
    out = tmp_path / "r.json"

    def source_used() -> str:
        res = runner.invoke(
            app, ["pulse", "p.csv", "--unit", "g", "--speed", "20 km/h", "--json", str(out)]
        )
        assert res.exit_code == 0, res.output
        return json.loads(out.read_text())["source"]

    assert source_used() == str((env / "p.csv").resolve())  # $CRASHRECON_DATA used
    out.unlink()
    _pulse_csv(no_env, 12.0)
    assert source_used() == str((no_env / "p.csv").resolve())  # the working directory first
    # shipped data need no path: the README's command
    res = runner.invoke(app, ["pulse", "nhtsa/v10146", "--cfc", "60"])
    assert res.exit_code == 0, res.output
    assert "Crash pulse of test 10146" in res.output


def test_missing_data_lists_every_place_looked_in(no_env, tmp_path, monkeypatch):
    monkeypatch.setenv("CRASHRECON_DATA", str(tmp_path / "env"))
    case_dir = tmp_path / "case"
    with pytest.raises(CaseFileError) as info:
        resolve_data_path("p.csv", load_case(_case(case_dir)), "analyses[0].data")
    msg = str(info.value)
    for place in (case_dir, no_env, tmp_path / "env", SHIPPED_DATA):
        assert str(place / "p.csv") in msg
    assert "analyses[0].data" in msg
    monkeypatch.delenv("CRASHRECON_DATA")
    res = runner.invoke(app, ["pulse", "nowhere/v1"])
    assert res.exit_code == 2
    assert "working directory" in res.output and "shipped data" in res.output
    assert "CRASHRECON_DATA is not set" in res.output
    assert "Traceback" not in res.output
    with pytest.raises(DataFileError, match="not in the shipped data"):
        shipped_data("nhtsa/v00000")


def test_nothing_outside_the_checkout_is_searched(no_env, tmp_path):
    # a data folder beside the working directory (where an old fallback looked) is not searched
    beside = no_env.parent / "beside" / "data"
    _pulse_csv(beside, 10.0)
    places = [p for p, _ in data_candidates("p.csv")]
    assert places == [no_env / "p.csv", SHIPPED_DATA / "p.csv"]
    with pytest.raises(DataFileError, match="not found"):
        resolve_data("p.csv")


# --- the compressed shipped files read as the plain ones ---------------------------------


def test_gzipped_channel_files_read_as_plain_ones(tmp_path):
    # Decompress the shipped test into a folder of plain files: the reader must give
    # the same channels, bit for bit (parsing the same text), and the same metadata.
    plain = tmp_path / "v07292"
    shutil.copytree(shipped_data("nhtsa/v07292"), plain)
    for gz in plain.glob("*.gz"):
        gz.with_suffix("").write_bytes(gzip.decompress(gz.read_bytes()))
        gz.unlink()
    a, b = read_nhtsa(shipped_data("nhtsa/v07292")), read_nhtsa(plain)
    assert [c.number for c in a.all_channels] == [c.number for c in b.all_channels] == [149, 275]
    for ca, cb in zip(a.all_channels, b.all_channels, strict=True):
        np.testing.assert_array_equal(ca.values, cb.values)
        np.testing.assert_array_equal(ca.time, cb.time)
    assert a.vehicles == b.vehicles and a.info == b.info


def test_gzipped_csv_pulse(tmp_path):
    plain = _pulse_csv(tmp_path, 10.0)
    gz = tmp_path / "q.csv.gz"
    gz.write_bytes(gzip.compress(plain.read_bytes()))
    a = read_test(plain, unit="g").all_channels[0]
    b = read_test(gz, unit="g").all_channels[0]
    np.testing.assert_array_equal(a.values, b.values)
    bad = tmp_path / "r.csv.gz"
    bad.write_bytes(b"not gzip")
    with pytest.raises(DataFileError, match="not a valid gzip file"):
        read_test(bad, unit="g")


def test_broken_gzipped_channel_file_is_a_data_error(tmp_path):
    folder = tmp_path / "v07292"
    shutil.copytree(shipped_data("nhtsa/v07292"), folder)
    (folder / "v07292.149.gz").write_bytes(gzip.compress(b"0.0 1.0\n0.1\n"))
    with pytest.raises(DataFileError, match=r"v07292\.149\.gz:2: 1 value"):
        read_nhtsa(folder)
    (folder / "v07292.149.gz").write_bytes(b"\x1f\x8b truncated")
    with pytest.raises(DataFileError, match="not a valid gzip file"):
        read_nhtsa(folder)


def test_shipped_data_is_small():
    # the repository ships only the channels used; the data stay well under 5 MB
    size = sum(p.stat().st_size for p in SHIPPED_DATA.rglob("*") if p.is_file())
    assert size < 5_000_000
    assert (SHIPPED_DATA / "README.md").is_file()


def test_a_data_name_too_long_for_the_file_system_is_not_found(no_env, tmp_path):
    # hypothesis found it: Path.exists raises OSError (ENAMETOOLONG) for such a name
    name = "1" * 600 + " kg"
    with pytest.raises(CaseFileError, match="not found; looked in") as info:
        resolve_data_path(name, load_case(_case(tmp_path / "case")), "analyses[0].data")
    assert "analyses[0].data" in str(info.value) and len(str(info.value)) < 2000
    res = runner.invoke(app, ["pulse", name])
    assert res.exit_code == 2 and "Traceback" not in res.output
