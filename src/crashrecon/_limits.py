"""Bounded resources: size limits on the files read, no device files, Monte-Carlo memory.

Nothing a case file names can exhaust memory or hang without a clear message
(issue 16.4):

- A case file is read up to ``CRASHRECON_MAX_CASE_SIZE`` bytes (default
  10 MB; a real case is a few kB), a data file up to
  ``CRASHRECON_MAX_DATA_SIZE`` bytes (default 500 MB; an NHTSA channel is
  ~100 kB), the decompressed size of a ``.gz`` file included (a "zip bomb"
  stops at the limit). The file is read in blocks and reading stops at the
  limit, so a file that grows while it is read, or a ``/proc`` file that
  claims to be empty, is bounded too. Values: bytes, or with a unit
  (``20MB``, ``1.5 GiB``).
- Only regular files are read: a character or block device (``/dev/zero``,
  ``/dev/urandom``), a FIFO (a read would wait for a writer forever) or a
  socket is refused, also behind a symbolic link.
- A Monte-Carlo run estimates the memory it holds for all its samples and
  is refused, with the estimate, when that exceeds the memory available
  (``MemAvailable`` of ``/proc/meminfo``; where that cannot be read, the
  check is skipped, never guessed). The chunks themselves are bounded by
  ``--chunk-size``.
"""

from __future__ import annotations

import math
import os
import re
import stat
import zlib
from collections.abc import Callable
from pathlib import Path

from crashrecon.errors import CrashReconError

__all__ = [
    "CASE_SIZE_ENV",
    "DATA_SIZE_ENV",
    "decompress_bounded",
    "file_kind",
    "format_bytes",
    "memory_available",
    "monte_carlo_bytes",
    "open_checked",
    "read_bounded",
    "size_limit",
]

CASE_SIZE_ENV = "CRASHRECON_MAX_CASE_SIZE"
DATA_SIZE_ENV = "CRASHRECON_MAX_DATA_SIZE"
#: Default limits, bytes.
DEFAULT_LIMITS = {CASE_SIZE_ENV: 10 * 10**6, DATA_SIZE_ENV: 500 * 10**6}

_UNITS = {
    "": 1,
    "b": 1,
    "k": 10**3,
    "kb": 10**3,
    "m": 10**6,
    "mb": 10**6,
    "g": 10**9,
    "gb": 10**9,
    "kib": 2**10,
    "mib": 2**20,
    "gib": 2**30,
}
_SIZE = re.compile(r"^\s*([0-9]+(?:\.[0-9]*)?(?:e[0-9]+)?)\s*([a-z]*)\s*$", re.IGNORECASE)
_BLOCK = 1 << 20


def size_limit(env: str) -> int:
    """The byte limit set by environment variable ``env``, else its default.

    Raises
    ------
    CrashReconError
        The variable holds no positive size.
    """
    text = os.environ.get(env)
    if text is None or not text.strip():
        return DEFAULT_LIMITS[env]
    m = _SIZE.match(text)
    factor = _UNITS.get(m.group(2).lower()) if m else None
    value = float(m.group(1)) * factor if m and factor else math.nan
    if not (math.isfinite(value) and value >= 1):
        raise CrashReconError(
            f"environment variable {env}={text[:40]!r} is not a size; give bytes, e.g. "
            f"{DEFAULT_LIMITS[env]} or '{DEFAULT_LIMITS[env] // 10**6}MB'",
            field=env,
        )
    return int(value)


def format_bytes(n: float) -> str:
    """``n`` bytes as a short text: ``'12 MB'``, ``'3.4 GB'``."""
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} bytes"


def file_kind(mode: int) -> str | None:
    """What a non-regular file is, or ``None`` for a regular file."""
    for test, what in (
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISFIFO, "a FIFO (named pipe)"),
        (stat.S_ISSOCK, "a socket"),
        (stat.S_ISDIR, "a folder"),
    ):
        if test(mode):
            return what
    return None if stat.S_ISREG(mode) else "not a regular file"


def open_checked(path: Path, env: str, fail: Callable[[str], Exception], what: str = "file"):
    """``path`` opened for binary reading, once it is known to be a regular file within
    the limit set by ``env``.

    ``fail(reason)`` makes the exception raised (the caller's error class,
    naming the file its way). The file is opened without blocking (a FIFO
    would otherwise wait for a writer) and checked with ``fstat`` on the open
    descriptor (no race with a file swapped in between).

    Raises
    ------
    Exception
        ``fail(...)``: cannot be opened, not a regular file, or larger than
        the limit; :class:`CrashReconError` for a bad limit variable.
    """
    limit = size_limit(env)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except OSError as exc:
        raise fail(f"cannot read the file ({exc.strerror or exc})") from None
    try:
        st = os.fstat(fd)
        kind = file_kind(st.st_mode)
        if kind is not None:
            raise fail(
                f"is {kind}, not a {what}; crashrecon reads regular files only "
                "(an endless or blocking input is refused)"
            )
        if st.st_size > limit:
            raise fail(_too_big(st.st_size, limit, env, what))
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_bounded(
    path: Path, env: str, fail: Callable[[str], Exception], what: str = "file"
) -> bytes:
    """The bytes of the regular file ``path``, at most the limit set by ``env``.

    Opened by :func:`open_checked`, then read in 1 MB blocks until the end or
    the limit (a file that grows while it is read, or a ``/proc`` file whose
    size says 0, stops there).

    Raises
    ------
    Exception
        ``fail(...)`` as :func:`open_checked`, or the file grew past the limit.
    """
    limit = size_limit(env)
    with open_checked(path, env, fail, what) as f:
        chunks, total = [], 0
        while True:
            try:
                block = f.read(min(_BLOCK, limit + 1 - total))
            except OSError as exc:
                raise fail(f"cannot read the file ({exc.strerror or exc})") from None
            if not block:
                break
            chunks.append(block)
            total += len(block)
            if total > limit:
                raise fail(_too_big(None, limit, env, what))
    return b"".join(chunks)


def _too_big(size: int | None, limit: int, env: str, what: str) -> str:
    held = f"holds {format_bytes(size)}, more" if size is not None else "holds more"
    return (
        f"{held} than the {format_bytes(limit)} a {what} may hold; set {env} "
        "(e.g. 2GB) to read larger files"
    )


def decompress_bounded(data: bytes, env: str, fail: Callable[[str], Exception]) -> bytes:
    """Gzip ``data`` decompressed, at most the limit set by ``env`` (a bomb stops there).

    Raises
    ------
    Exception
        ``fail(reason)``: not valid gzip data, truncated, or too large.
    """
    limit = size_limit(env)
    d = zlib.decompressobj(wbits=16 + zlib.MAX_WBITS)
    out, total = [], 0
    try:
        chunk = d.decompress(data, _BLOCK)
        while True:
            out.append(chunk)
            total += len(chunk)
            if total > limit:
                raise fail(
                    f"decompresses to more than {format_bytes(limit)}; set {env} "
                    "(e.g. 2GB) to read larger files"
                )
            if not d.unconsumed_tail:
                break
            chunk = d.decompress(d.unconsumed_tail, _BLOCK)
        out.append(d.flush())
    except zlib.error as exc:
        raise fail(f"not a valid gzip file ({exc})") from None
    if not d.eof:
        raise fail("not a valid gzip file (truncated: the compressed stream does not end)")
    return b"".join(out)


def memory_available(meminfo: str | Path = "/proc/meminfo") -> int | None:
    """Bytes of memory available to a new computation, or ``None`` if unknown.

    Linux's ``MemAvailable`` (free memory plus what the page cache can give
    back), lowered to an address-space limit (``ulimit -v``) if one is set;
    elsewhere ``None`` (the caller then does not refuse on a guess).
    """
    available = None
    try:
        text = Path(meminfo).read_text(encoding="ascii", errors="replace")
    except OSError:
        text = ""
    m = re.search(r"^MemAvailable:\s+(\d+)\s*kB", text, re.MULTILINE)
    if m:
        available = int(m.group(1)) * 1024
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    except (ImportError, OSError, ValueError):
        soft = -1
    if soft not in (-1, getattr(resource, "RLIM_INFINITY", -1)) and soft > 0:
        # an address-space limit counts what this process has mapped already
        try:
            status = Path("/proc/self/status").read_text(encoding="ascii", errors="replace")
            m = re.search(r"^VmSize:\s+(\d+)\s*kB", status, re.MULTILINE)
            used = int(m.group(1)) * 1024 if m else 0
        except OSError:
            used = 0
        room = max(soft - used, 0)
        available = room if available is None else min(available, room)
    return available


def monte_carlo_bytes(
    samples: int,
    inputs: int,
    outputs: list[tuple[int, int]],
    chunk_size: int,
    workers: int = 1,
    keep_budget: int = 64 * 2**20,
) -> float:
    """Estimated peak memory of a Monte-Carlo run, bytes (a planning figure, not a bound).

    Parameters
    ----------
    samples, chunk_size, workers
        As given to the run.
    inputs
        Number of uncertain inputs.
    outputs
        Per analysis: (numbers it outputs, how many of them the case names).
    keep_budget
        Bytes below which every output's samples (and the drawn inputs) are
        kept (``uncertainty.KEEP_BUDGET``, ``keep_samples="auto"``).

    Notes
    -----
    As :func:`crashrecon.uncertainty.run_monte_carlo` streams its statistics,
    held for the whole run are: one validity flag per analysis and sample; the
    drawn inputs (8 bytes a sample each) while they fit in ``keep_budget``;
    the samples of kept outputs (all of an analysis's while they fit in
    ``keep_budget``, else the named ones); and each output's three percentile
    windows, which are narrowed to ±6 binomial deviations whenever they pass
    twice what that needs (at least :data:`~crashrecon._mc_stream.NARROW_AT`
    values), so they grow like √N. In flight: each worker's chunk, counted
    three times over for the temporaries of the formulas.
    """
    from crashrecon._mc_stream import NARROW_AT, WINDOW_SIGMAS

    drawn = 8.0 * inputs * samples
    total = samples * float(len(outputs)) + (drawn if drawn <= keep_budget else 0.0)
    # the widest window (the median's): 2 × 6 σ of its rank, σ = √(N/4); kept up to twice that
    window = 8.0 * 3 * 2 * max(NARROW_AT, 2 * WINDOW_SIGMAS * 0.5 * math.sqrt(samples))
    for n_out, n_named in outputs:
        every = 8.0 * n_out * samples
        total += every if every <= keep_budget else 8.0 * n_named * samples
        total += n_out * min(window, every)
    in_flight = min(chunk_size, samples) * max(workers, 1)
    total += 3 * 8.0 * in_flight * (inputs + sum(n for n, _ in outputs))
    return total
