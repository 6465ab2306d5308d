"""Bounded resources (issue 16.4): size limits, device files, Monte-Carlo memory.

The limits themselves are tested here in-process; ``tests/test_corpus.py``
runs the console script against ``/dev/zero``, FIFOs and over-size files.
"""

from __future__ import annotations

import gzip
import os

import pytest

from crashrecon._limits import (
    CASE_SIZE_ENV,
    DATA_SIZE_ENV,
    decompress_bounded,
    memory_available,
    monte_carlo_bytes,
    read_bounded,
    size_limit,
)
from crashrecon.case import load_case
from crashrecon.errors import CaseFileError, CrashReconError, DataFileError


def _fail(why):
    return DataFileError(f"f: {why}")


@pytest.mark.parametrize(
    ("text", "expected"),
    [(None, 10 * 10**6), ("2048", 2048), ("20MB", 20 * 10**6), ("1.5 GiB", 3 * 2**29)],
)
def test_size_limit_reads_the_environment(monkeypatch, text, expected):
    if text is None:
        monkeypatch.delenv(CASE_SIZE_ENV, raising=False)
    else:
        monkeypatch.setenv(CASE_SIZE_ENV, text)
    assert size_limit(CASE_SIZE_ENV) == expected


@pytest.mark.parametrize("text", ["lots", "-5", "0", "12 parsecs", "nan"])
def test_a_bad_limit_is_a_one_line_error_naming_the_variable(monkeypatch, text):
    monkeypatch.setenv(DATA_SIZE_ENV, text)
    with pytest.raises(CrashReconError, match=f"{DATA_SIZE_ENV}=.* is not a size"):
        size_limit(DATA_SIZE_ENV)


def test_read_bounded_reads_up_to_the_limit_and_no_further(tmp_path, monkeypatch):
    path = tmp_path / "d.csv"
    path.write_bytes(b"x" * 1000)
    monkeypatch.setenv(DATA_SIZE_ENV, "1000")
    assert read_bounded(path, DATA_SIZE_ENV, _fail) == b"x" * 1000
    monkeypatch.setenv(DATA_SIZE_ENV, "999")
    with pytest.raises(DataFileError, match="holds 1 kB, more than the 999 bytes"):
        read_bounded(path, DATA_SIZE_ENV, _fail)


def test_a_proc_file_claiming_size_zero_is_still_bounded(monkeypatch):
    # /proc files say st_size 0 whatever they hold: the limit holds on what is read
    monkeypatch.setenv(DATA_SIZE_ENV, "100")
    with pytest.raises(DataFileError, match="holds more than the 100 bytes"):
        read_bounded(__import__("pathlib").Path("/proc/self/maps"), DATA_SIZE_ENV, _fail)


@pytest.mark.parametrize("kind", ["device", "fifo", "folder"])
def test_device_fifo_and_folder_are_refused_without_blocking(tmp_path, kind):
    path = tmp_path / "x.yaml"
    if kind == "device":
        path.symlink_to("/dev/zero")
    elif kind == "fifo":
        os.mkfifo(path)  # no writer: a plain open() would wait forever
    else:
        path.mkdir()
    with pytest.raises(CaseFileError) as err:
        load_case(path)
    what = {"device": "a character device", "fifo": "a FIFO", "folder": "a folder"}[kind]
    assert f"{path}: the file is {what}" in str(err.value)


def test_a_gzip_bomb_stops_at_the_limit(monkeypatch):
    bomb = gzip.compress(b"\0" * 5_000_000)  # ~5 kB that inflate to 5 MB
    monkeypatch.setenv(DATA_SIZE_ENV, "1MB")
    with pytest.raises(DataFileError, match="decompresses to more than 1 MB"):
        decompress_bounded(bomb, DATA_SIZE_ENV, _fail)
    monkeypatch.setenv(DATA_SIZE_ENV, "5MB")
    assert len(decompress_bounded(bomb, DATA_SIZE_ENV, _fail)) == 5_000_000
    with pytest.raises(DataFileError, match="truncated"):
        decompress_bounded(bomb[:-20], DATA_SIZE_ENV, _fail)


def test_memory_available_reads_meminfo_and_falls_back_to_none(tmp_path):
    info = tmp_path / "meminfo"
    info.write_text("MemTotal:  16000000 kB\nMemAvailable:   2048 kB\n")
    got = memory_available(info)
    assert got is not None and got <= 2048 * 1024
    import resource

    if resource.getrlimit(resource.RLIMIT_AS)[0] == resource.RLIM_INFINITY:
        assert memory_available(tmp_path / "absent") is None  # unknown, never guessed


def test_monte_carlo_estimate_counts_inputs_flags_and_kept_outputs():
    from crashrecon._mc_stream import NARROW_AT

    # one input, one analysis of 3 outputs, none named, chunk 10, 1 worker, 10**6 samples:
    # 1 B flag per sample; the 8 MB of input and 3 outputs x 8 B = 24 MB fit the budget:
    # all kept; three windows of at most 2 x NARROW_AT values per output (each window
    # ±6 σ of a rank, σ <= √N/2, is narrower); in flight 3 x 8 B x 10 x (1 + 3)
    n = 10**6
    windows = 3 * 8 * 3 * 2 * NARROW_AT
    expected = n + 8 * n + 24 * n + windows + 3 * 8 * 10 * 4
    assert monte_carlo_bytes(n, 1, [(3, 0)], 10) == pytest.approx(expected, rel=1e-12)
    # past the budget only the named outputs are kept, and the inputs are not
    small = monte_carlo_bytes(n, 1, [(3, 1)], 10, keep_budget=1)
    assert small == pytest.approx(n + 8 * n + windows + 960, rel=1e-12)
    # streamed: past the budget the estimate grows by the flags (1 B per sample and
    # analysis) and the windows (~√N) only: 10⁸ samples of 15 inputs and 100 outputs
    # under 1 GiB, where keeping the inputs alone would take 12 GB
    big = [monte_carlo_bytes(m, 15, [(100, 0)], 131_072) for m in (10**7, 10**8)]
    assert big[0] < big[1] < 2**30


def test_a_monte_carlo_run_that_does_not_fit_is_refused_with_the_estimate(monkeypatch):
    import crashrecon._limits as limits
    from crashrecon.jobs import check_monte_carlo_memory, example_case

    case = example_case("pedestrian-wrap-throw")
    need = check_monte_carlo_memory(case, 10_000)
    assert need > 10_000 * 8  # at least the drawn inputs
    monkeypatch.setattr(limits, "memory_available", lambda: int(need / 2))
    with pytest.raises(CrashReconError) as err:
        check_monte_carlo_memory(case, 10_000)
    msg = str(err.value)
    assert "samples: a Monte-Carlo run of 10,000 samples needs about" in msg, msg
    assert "samples fit" in msg and "\n" not in msg
    monkeypatch.setattr(limits, "memory_available", lambda: None)  # unknown: not refused
    assert check_monte_carlo_memory(case, 10_000) == need
