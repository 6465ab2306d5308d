"""crashrecon performance benchmark, side by side with pycrash (issue 7).

Run from the repository root::

    python benchmarks/run.py               # full run (~5 min on 2 cores)
    python benchmarks/run.py --quick       # small N, no pycrash venv (seconds)
    python benchmarks/run.py --no-pycrash  # full N, skip the pycrash comparison
    python benchmarks/run.py --json out.json

It prints ONE table with four parts (see ``benchmarks/README.md``):

1. throughput of the vectorised core solvers at N = 10⁶ samples, and the
   time of one scalar call;
2. wall time and peak memory of a Monte-Carlo run of the §9 + §12
   reconstruction (``crashrecon.uncertainty.run_monte_carlo``) with 10⁶
   samples, in a fresh subprocess;
3. pycrash on the same physical cases: per-solve time ratios and agreement
   of the ΔVs (pycrash runs in its own venv, ``benchmarks/.venv-pycrash``,
   through ``benchmarks/pycrash_side.py``);
4. time against N = 10³ … 10⁷ and the fitted exponent of ``t ∝ N^p``.

Timings are wall-clock ``time.perf_counter`` values, the best of several
repeats (the least disturbed by other processes); every timed call includes
building the solver's input objects from arrays (``PlanarBody``, crush laws,
path segments) with their input checks, as a Monte-Carlo chunk does. The
measurements of part 1 and 4 run in one subprocess per solver so that peak
memory (``ru_maxrss``) is the solver's own. No result of this script is an
assertion: it measures and reports.
"""

from __future__ import annotations

import argparse
import importlib
import itertools
import json
import math
import os
import platform
import resource
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
VENV = HERE / ".venv-pycrash"
PYCRASH_SIDE = HERE / "pycrash_side.py"
EXAMPLES = REPO / "src" / "crashrecon" / "examples"

# Exact unit definitions (NIST SP 811).
FT = 0.3048  # m
LB = 0.45359237  # kg (avoirdupois pound mass)
LBF = 4.4482216152605  # N
SLUG = LBF / FT  # kg (lbf·s²/ft)
SLUG_FT2 = SLUG * FT**2  # kg·m²
MPH = 0.44704  # m/s
KMH = 1.0 / 3.6  # m/s
KP = 9.80665  # N (kilopond)
TECH_MASS = 9.80665  # kg per kp·s²/m

# pycrash's own rounded constants (pycrash 0.0.18 source).
PYCRASH_G = 32.2  # ft/s², mass = weight/32.2
PYCRASH_FPS_TO_MPH = 0.681818
PYCRASH_MPH_TO_FPS = 1.46667

TARGET_MC_SECONDS = 2.0
TARGET_MC_BYTES = 2 * 1024**3
TARGET_MC_STATS_SHARE = 0.25
TARGET_RATIO = {"planar": 100.0, "springs": 50.0}
#: Issue 15 item 2: one solve against pycrash's IMPC (ratio pycrash / crashrecon at least),
#: and the single collinear and spring solves (seconds at most).
TARGET_SINGLE_RATIO = {"planar": 1.0, "planar_velocities": 3.0}
TARGET_SINGLE_SECONDS = 20e-6
#: Issue 15 item 3: time per sample at most this many times the bandwidth bound.
TARGET_BOUND = {"collinear": 2.0, "planar_velocities": 3.0, "planar": 5.0}
#: Bytes a solver must read and write per sample of the throughput workloads: its
#: per-sample input arrays once and its output arrays once (outputs that restate an
#: input are views, not written; flags and statuses 1 byte, clock hours 8).
BYTES_PER_SAMPLE = {
    "collinear": (120, "reads m1, v1, m2, v2, k (40 B); writes 10 outputs (80 B)"),
    "planar_velocities": (
        210,
        "reads m, J of both, both velocities, vehicle 2's position, the impact point, the "
        "plane angle, k, μ (120 B); writes 11 outputs, sliding and a status (90 B)",
    ),
    "planar": (
        714,
        "reads the same 120 B; writes 72 outputs, 2 clock hours, sliding and a status (594 B)",
    ),
}
#: Of those, the bytes read (the rest are written to the fresh output arrays).
BYTES_READ = {"collinear": 40, "planar_velocities": 120, "planar": 120}
BYTES_READ["planar_velocities_1t"] = BYTES_READ["planar_velocities"]
BYTES_READ["planar_1t"] = BYTES_READ["planar"]
BYTES_PER_SAMPLE["planar_velocities_1t"] = BYTES_PER_SAMPLE["planar_velocities"]
BYTES_PER_SAMPLE["planar_1t"] = BYTES_PER_SAMPLE["planar"]

# Agreement tolerances of the side-by-side ΔV checks (relative to |ΔV|).
# IMPC: both tools solve the same algebraic impulse equations in double
# precision with exactly converted inputs, so only rounding remains.
IMPC_RTOL = 1e-12
# SDOF: pycrash integrates with explicit Euler steps of 1e-4 s, a first-order
# error; after Richardson extrapolation over its step size the remainder is
# second order (measured ~1e-5), against crashrecon's closed form.
SDOF_RTOL_EXTRAPOLATED = 1e-4


# ---------------------------------------------------------------------------
# Table rows


@dataclass
class Row:
    """One line of the output table."""

    part: str
    what: str
    n: str = ""
    result: str = ""
    target: str = ""
    verdict: str = ""
    note: str = ""


@dataclass
class Report:
    rows: list[Row] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    raw: dict[str, Any] = field(default_factory=dict)

    def add(self, *args: Any, **kwargs: Any) -> Row:
        row = Row(*args, **kwargs)
        self.rows.append(row)
        return row

    def note(self, text: str) -> str:
        """Register a footnote and return its marker."""
        if text not in self.notes:
            self.notes.append(text)
        return f"[{self.notes.index(text) + 1}]"


def fmt_time(s: float) -> str:
    """Seconds with an SI prefix."""
    if not math.isfinite(s):
        return "n/a"
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6), ("ns", 1e-9)):
        if s >= scale or unit == "ns":
            return f"{s / scale:.3g} {unit}"
    return f"{s:g} s"


def fmt_bytes(b: float) -> str:
    if b >= 1024**3:
        return f"{b / 1024**3:.2f} GiB"
    return f"{b / 1024**2:.0f} MiB"


def fmt_n(n: int) -> str:
    exp = round(math.log10(n)) if n > 0 else 0
    if n == 10**exp:
        sup = str(exp).translate(str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹"))
        return f"10{sup}"
    return f"{n:,}"


def verdict(ok: bool | None) -> str:
    return "—" if ok is None else ("yes" if ok else "NO")


# ---------------------------------------------------------------------------
# Workloads: each builds its inputs (outside the timing) and returns the timed call


def _u(rng: np.random.Generator, low: float, high: float, n: int | None) -> Any:
    return rng.uniform(low, high, n)


def _vec(x: Any, y: Any) -> np.ndarray:
    return np.stack(np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float)), axis=-1)


def make_collinear(rng: np.random.Generator, n: int | None) -> Callable[[], Any]:
    from crashrecon.core import collinear

    m1, m2 = _u(rng, 1000, 2000, n), _u(rng, 1000, 2000, n)
    v1, v2 = _u(rng, 15, 25, n), _u(rng, 0, 10, n)
    k = _u(rng, 0.0, 0.4, n)
    return lambda: collinear.impact(m1, v1, m2, v2, k)


def make_springs(rng: np.random.Generator, n: int | None) -> Callable[[], Any]:
    from crashrecon.core import springs

    m1, m2 = _u(rng, 1000, 2000, n), _u(rng, 1000, 2000, n)
    v1, v2 = _u(rng, 15, 25, n), _u(rng, 0, 10, n)
    c1, c2 = _u(rng, 0.8e6, 1.5e6, n), _u(rng, 0.8e6, 1.5e6, n)
    k1, k2 = _u(rng, 0.1, 0.3, n), _u(rng, 0.1, 0.3, n)

    def call() -> Any:
        law1 = springs.LinearLaw(c1, k1)
        law2 = springs.LinearLaw(c2, k2)
        return springs.two_vehicles(m1, v1, m2, v2, law1, law2)

    return call


def make_planar(
    rng: np.random.Generator, n: int | None, solver: str = "impact", prebuilt: bool = False
) -> Callable[[], Any]:
    """The §9 right-angle collision with scattered inputs (sticking and sliding samples).

    ``prebuilt``: the bodies are built outside the timed call, which is then the
    solve alone (as pycrash's IMPC call is timed, on vehicle objects built before).
    """
    from crashrecon.core import planar

    solve = getattr(planar, solver)

    m1, m2 = _u(rng, 900, 1100, n), _u(rng, 900, 1100, n)
    i1, i2 = _u(rng, 1.2, 1.4, n), _u(rng, 1.2, 1.4, n)
    v1, v2 = _u(rng, 10, 14, n), _u(rng, 6, 10, n)
    cy = _u(rng, -0.3, 0.3, n)
    plane = math.pi / 2 + _u(rng, -0.1, 0.1, n)
    k = _u(rng, 0.0, 0.2, n)
    mu = _u(rng, 0.3, 0.7, n)
    d = np.array([6.0, 1.8293]) / math.hypot(6.0, 1.8293)
    point = _vec(2.0, cy)
    pos2 = point + 0.9 * d
    zero = np.zeros_like(v1)

    def bodies() -> tuple[Any, Any]:
        b1 = planar.PlanarBody.from_radius_of_gyration(m1, i1, (0.0, 0.0), 0.0, _vec(v1, zero))
        b2 = planar.PlanarBody.from_radius_of_gyration(m2, i2, pos2, -math.pi / 2, _vec(zero, -v2))
        return b1, b2

    if prebuilt:
        body1, body2 = bodies()
        return lambda: solve(body1, body2, point, plane, restitution=k, friction=mu)

    def call() -> Any:
        b1, b2 = bodies()
        return solve(b1, b2, point, plane, restitution=k, friction=mu)

    return call


def make_planar_velocities(
    rng: np.random.Generator, n: int | None, prebuilt: bool = False
) -> Callable[[], Any]:
    """As :func:`make_planar`, with ``planar.impact_velocities`` (IMPC's set of outputs)."""
    return make_planar(rng, n, solver="impact_velocities", prebuilt=prebuilt)


def _runout_segment(rng: np.random.Generator, n: int | None, friction: Any) -> Any:
    from crashrecon.core import runout

    # §12, car 1: 8.8 m rolling, 2.9 m sideslip, tyres sweeping a 3.5 m arc.
    return runout.PathSegment.from_components(
        _u(rng, 8.4, 9.2, n),
        _u(rng, 2.6, 3.2, n),
        friction,
        rolling_resistance=_u(rng, 0.01, 0.02, n),
        rotation_arc=_u(rng, 3.2, 3.8, n),
    )


def make_runout(rng: np.random.Generator, n: int | None) -> Callable[[], Any]:
    from crashrecon.core import runout

    m = _u(rng, 900, 1100, n)
    mu = _u(rng, 0.30, 0.40, n)
    lengths = (_u(rng, 8.4, 9.2, n), _u(rng, 2.6, 3.2, n))
    mur, arc = _u(rng, 0.01, 0.02, n), _u(rng, 3.2, 3.8, n)
    yaw, gyr = _u(rng, 1.9, 2.4, n), _u(rng, 1.2, 1.4, n)

    def call() -> Any:
        seg = runout.PathSegment.from_components(
            *lengths, mu, rolling_resistance=mur, rotation_arc=arc
        )
        return runout.speed_from_runout(m, [seg], yaw_rate=yaw, radius_of_gyration=gyr)

    return call


def make_runout_mu_v(rng: np.random.Generator, n: int | None) -> Callable[[], Any]:
    from crashrecon.core import runout

    m = _u(rng, 900, 1100, n)
    lengths = (_u(rng, 8.4, 9.2, n), _u(rng, 2.6, 3.2, n))
    mur, arc = _u(rng, 0.01, 0.02, n), _u(rng, 3.2, 3.8, n)
    friction = runout.wet_asphalt()

    def call() -> Any:
        seg = runout.PathSegment.from_components(
            *lengths, friction, rolling_resistance=mur, rotation_arc=arc
        )
        return runout.speed_from_runout(m, [seg])

    return call


@dataclass(frozen=True)
class Workload:
    key: str
    label: str
    module: str
    needs: tuple[str, ...]
    make: Callable[..., Callable[[], Any]]
    description: str
    #: threads of the core's block loop (crashrecon.core._threads); None = its default
    threads: int | None = None


WORKLOADS: tuple[Workload, ...] = (
    Workload(
        "collinear",
        "collinear.impact",
        "crashrecon.core.collinear",
        ("impact",),
        make_collinear,
        "§2–4 collinear impact, restitution",
    ),
    Workload(
        "springs",
        "springs.two_vehicles",
        "crashrecon.core.springs",
        ("two_vehicles", "LinearLaw"),
        make_springs,
        "§7 two cars, linear crush springs in series, closed form",
    ),
    Workload(
        "planar",
        "planar.impact",
        "crashrecon.core.planar",
        ("impact", "PlanarBody"),
        make_planar,
        "§9 planar impact with rotation, restitution and friction",
    ),
    Workload(
        "planar_1t",
        "planar.impact, 1 thread",
        "crashrecon.core.planar",
        ("impact", "PlanarBody"),
        make_planar,
        "the same on one thread (CRASHRECON_THREADS=1)",
        threads=1,
    ),
    Workload(
        "planar_velocities",
        "planar.impact_velocities",
        "crashrecon.core.planar",
        ("impact_velocities", "PlanarBody"),
        make_planar_velocities,
        "the same impacts, the outputs IMPC computes (velocities, yaw rates, ΔV, impulse, "
        "energy loss)",
    ),
    Workload(
        "planar_velocities_1t",
        "planar.impact_velocities, 1 thread",
        "crashrecon.core.planar",
        ("impact_velocities", "PlanarBody"),
        make_planar_velocities,
        "the same on one thread",
        threads=1,
    ),
    Workload(
        "runout",
        "runout.speed_from_runout",
        "crashrecon.core.runout",
        ("speed_from_runout", "PathSegment"),
        make_runout,
        "§11–12 run-out inverse, constant μ",
    ),
    Workload(
        "runout_mu_v",
        "runout.speed_from_runout μ(v)",
        "crashrecon.core.runout",
        ("speed_from_runout", "PathSegment", "wet_asphalt"),
        make_runout_mu_v,
        "§11–13 run-out inverse, speed-dependent μ(v) (quadrature per sample)",
    ),
)
WORKLOAD = {w.key: w for w in WORKLOADS}
#: Workloads timed over all N of part 4 (the others only at the throughput N).
SCALED = frozenset({"collinear", "springs", "planar", "runout"})


def availability(w: Workload) -> str | None:
    """None if the workload can run, else why not (for the table)."""
    try:
        mod = importlib.import_module(w.module)
    except ImportError:
        return "n/a (module not available)"
    missing = [a for a in w.needs if not hasattr(mod, a)]
    if missing:
        return f"n/a (API not available: {', '.join(missing)})"
    return None


# ---------------------------------------------------------------------------
# Timing helpers


def best_time(
    fn: Callable[[], Any], repeats: int, min_batch_s: float = 0.05
) -> tuple[float, int, int]:
    """Best mean time per call over ``repeats`` batches (each >= ``min_batch_s``).

    Returns (seconds per call, calls per batch, calls made). The first call is a warm-up,
    unless it takes longer than a second: then it counts as the first batch
    (at N = 10⁷ a warm-up would only double the run time).
    """
    t0 = time.perf_counter()
    fn()
    first = time.perf_counter() - t0
    if first > 1.0:
        best, remaining, calls = first, repeats - 1, 1
    else:
        best, remaining = math.inf, repeats
        calls = max(1, math.ceil(min_batch_s / max(first, 1e-9)))
    for _ in range(remaining):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - t0) / calls)
    return best, calls, 1 + remaining * calls


def maxrss_bytes() -> int:
    # Linux reports kilobytes (macOS bytes); the benchmark machines are Linux.
    scale = 1 if sys.platform == "darwin" else 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * scale


def mem_available_bytes() -> float:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024
    except OSError:
        pass
    return math.inf


def _child(args: list[str], timeout: float) -> dict[str, Any]:
    """Run this script in a child mode and parse the JSON it prints last."""
    cmd = [sys.executable, str(Path(__file__).resolve()), *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=REPO)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("{")]
    if proc.returncode != 0 or not lines:
        tail = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"child {args[0]} failed (exit {proc.returncode}): {tail}")
    return json.loads(lines[-1])


# ---------------------------------------------------------------------------
# Child: scaling of one solver (parts 1 and 4)


def child_scaling(key: str, sizes: Sequence[int], repeats: int, seed: int) -> dict[str, Any]:
    w = WORKLOAD[key]
    reason = availability(w)
    if reason:
        return {"key": key, "error": reason}
    if w.threads is not None:
        from crashrecon.core._threads import set_threads

        set_threads(w.threads)
    # Build and run one tiny call first so imports and caches are not timed.
    w.make(np.random.default_rng(seed), 8)()
    bandwidth = [copy_bandwidth()]
    first_touch = [first_touch_bandwidth()]
    base = maxrss_bytes()
    points: list[dict[str, Any]] = []
    prev: tuple[int, float] | None = None
    for n in sizes:
        if prev is not None and prev[1] > 0:
            need = prev[1] * n / prev[0]
            avail = mem_available_bytes()
            if need > 0.6 * avail:
                points.append(
                    {
                        "n": n,
                        "skipped": f"needs ~{fmt_bytes(need)}, {fmt_bytes(avail)} available",
                    }
                )
                continue
        call = w.make(np.random.default_rng(seed), n)
        reps = repeats
        faults0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        t, calls, made = best_time(call, reps)
        faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - faults0
        peak = maxrss_bytes() - base
        points.append(
            {
                "n": n,
                "seconds": t,
                "calls_per_batch": calls,
                "peak_rss_increase": peak,
                # minor page faults per timed call (warm-up included in the count)
                "page_faults_per_call": faults / made,
            }
        )
        prev = (n, float(peak))
        del call
    # The bandwidth now, again: the best of before and after the timings is the bound's.
    bandwidth.append(copy_bandwidth())
    first_touch.append(first_touch_bandwidth())
    return {
        "key": key,
        "baseline_rss": base,
        "points": points,
        "copy_bandwidth": bandwidth,
        "first_touch_bandwidth": first_touch,
    }


def scalar_call_time(w: Workload, repeats: int, prebuilt: bool = False) -> float:
    """Best time of one call with scalar inputs, s (``prebuilt``: input objects built before)."""
    rng = np.random.default_rng(1)
    call = w.make(rng, None, prebuilt=True) if prebuilt else w.make(rng, None)
    t, _, _ = best_time(call, repeats, min_batch_s=0.1 if repeats > 1 else 0.01)
    return t


def copy_bandwidth(nbytes: int = 2**26, repeats: int = 7) -> float:
    """The machine's copy bandwidth now, bytes read + written per second.

    Best of ``repeats`` ``np.copyto`` of ``nbytes`` between two arrays touched
    before (no page faults), far larger than the caches.
    """
    src = np.ones(nbytes // 8)
    dst = np.zeros_like(src)
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        np.copyto(dst, src)
        best = min(best, time.perf_counter() - t0)
    return 2 * nbytes / best


def first_touch_bandwidth(nbytes: int = 80 * 2**20, repeats: int = 7) -> float:
    """Bytes per second written into fresh memory: ``np.empty`` then a fill, best of ``repeats``.

    What a solver pays for each output byte it returns in a new array: the page
    faults and the kernel's zeroing of the pages come before the write itself.
    """
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        a = np.empty(nbytes // 8)
        a.fill(1.0)
        best = min(best, time.perf_counter() - t0)
        del a
    return nbytes / best


def numpy_reference(sizes: Sequence[int]) -> list[dict[str, float]]:
    """Time per element of ``2·x`` into a preallocated and into a fresh array, s."""
    out = []
    for n in sizes:
        x = np.random.default_rng(0).uniform(size=n)
        y = np.empty(n)
        reps = max(3, min(50, 10**8 // n))

        def pre(x: np.ndarray = x, y: np.ndarray = y) -> None:
            np.multiply(x, 2.0, out=y)

        def fresh(x: np.ndarray = x) -> None:
            np.multiply(x, 2.0)

        t_pre, _, _ = best_time(pre, reps, min_batch_s=0.0)
        t_fresh, _, _ = best_time(fresh, reps, min_batch_s=0.0)
        out.append({"n": n, "preallocated": t_pre / n, "fresh": t_fresh / n})
        del x, y
    return out


def fit_exponent(points: Sequence[dict[str, Any]], n_min: int) -> float | None:
    """Least-squares slope of log t against log N over points with N >= n_min."""
    xs = [math.log(p["n"]) for p in points if "seconds" in p and p["n"] >= n_min]
    ys = [math.log(p["seconds"]) for p in points if "seconds" in p and p["n"] >= n_min]
    if len(xs) < 2:
        return None
    return float(np.polyfit(xs, ys, 1)[0])


# ---------------------------------------------------------------------------
# Child: Monte Carlo of the §9 + §12 reconstruction (part 2)


#: Analysis types a §9 + §12 reconstruction needs.
MC_TYPES = ("planar_impact", "runout_energy_balance")

#: Built from the §9 example (the right-angle crash) and the §12 example
#: (``examples/seed-s12-energy-balance.yaml``) with a few distributions; used
#: when no shipped example case has ``samples:`` and both analyses.
BUILTIN_MC_CASE = """\
title: "§9 + §12 reconstruction with uncertain inputs (benchmark)"
reference: "Source paper §9 and §11–12"
units: technical
samples: 1000000
seed: 1
vehicles:
  car1:
    mass: {normal: {mean: "100 kp*s^2/m", sd: "3 kp*s^2/m"}}
    radius_of_gyration: {uniform: {low: "1.2 m", high: "1.4 m"}}
  car2:
    mass: {normal: {mean: "100 kp*s^2/m", sd: "3 kp*s^2/m"}}
    radius_of_gyration: {uniform: {low: "1.2 m", high: "1.4 m"}}
analyses:
  - type: planar_impact
    name: s9-impact
    vehicle_1: car1
    vehicle_2: car2
    state_1:
      position: ["0 m", "0 m"]
      heading: "0 deg"
      speed: {uniform: {low: "11 m/s", high: "13 m/s"}}
    state_2:
      position: ["2.8608 m", "0.2628 m"]
      heading: "-90 deg"
      speed: {uniform: {low: "7 m/s", high: "9 m/s"}}
    impact_point: ["2.0 m", {uniform: {low: "-0.2 m", high: "0.2 m"}}]
    contact_plane: "90 deg"
    restitution: {uniform: {low: 0.0, high: 0.1}}
    friction: {uniform: {low: 0.4, high: 0.7}}
  - type: runout_energy_balance
    name: s12-energy-balance
    rotation_work_model: additive_paper
    runouts:
      - vehicle: car1
        speed_before: "12 m/s"
        velocity_after: ["6.0 m/s", "1.83 m/s"]
        yaw_rate_after: "2.17 rad/s"
        weight: "1000 kp"
        segments:
          - label: damp asphalt
            rolling_distance: "8.8 m"
            sideslip_distance: {uniform: {low: "2.6 m", high: "3.2 m"}}
            friction: {uniform: {low: 0.30, high: 0.40}}
            rolling_resistance: {uniform: {low: 0.01, high: 0.02}}
            locked_fraction: 0
            rotation_arc: "3.5 m"
      - vehicle: car2
        speed_before: "8 m/s"
        velocity_after: ["6.0 m/s", "6.17 m/s"]
        weight: "1000 kp"
        segments:
          - label: asphalt and sidewalk
            rolling_distance: "7.2 m"
            sideslip_distance: {uniform: {low: "6.8 m", high: "7.4 m"}}
            friction: {uniform: {low: 0.33, high: 0.43}}
            rolling_resistance: {uniform: {low: 0.01, high: 0.02}}
            locked_fraction: 0
            rotation_arc: "1.95 m"
            kerb_height: "0.15 m"
"""


def child_mc(case_ref: str, samples: int, seed: int, variant: str) -> dict[str, Any]:
    """Time and peak memory of one ``run_monte_carlo`` call (run in a fresh process)."""
    t_start = time.perf_counter()
    from crashrecon.case import load_case, load_case_text
    from crashrecon.uncertainty import run_monte_carlo

    if case_ref == "builtin":
        case = load_case_text(BUILTIN_MC_CASE, "yaml", source="benchmarks/run.py")
    else:
        case = load_case(case_ref)
    stats_clock = _time_statistics()
    base = maxrss_bytes()
    t0 = time.perf_counter()
    mc = run_monte_carlo(case, samples, seed, **MC_VARIANTS[variant])
    t_call = time.perf_counter() - t0
    peak = maxrss_bytes()
    scale = 1 if sys.platform == "darwin" else 1024
    worker_peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * scale
    invalid = sum(getattr(i, "count", 0) for i in getattr(mc, "invalid", ()))
    return {
        "variant": variant,
        "seconds": t_call,
        "process_seconds": time.perf_counter() - t_start,
        "peak_rss": peak,
        "peak_rss_increase": peak - base,
        "largest_worker_peak_rss": worker_peak,
        "samples_done": int(getattr(mc, "samples_done", samples)),
        "statistics_seconds": stats_clock[0],
        "invalid": int(invalid),
        "analyses": [a.type for a in case.analyses],
    }


def _time_statistics() -> list[float]:
    """Wrap the Monte-Carlo statistics' entry points to add up their wall time here.

    Returns a one-element list that the wrappers add to: the time spent, in this
    process, reducing outputs and inputs to partials (pilot, reduction, merging,
    the final selection), counted once where the calls nest. Reductions done in
    worker processes are not in it (the default variant has none).
    """
    from crashrecon import _mc_stream, uncertainty

    total = [0.0]
    depth = [0]

    main = threading.main_thread()

    def timed(fn: Callable[..., Any]) -> Callable[..., Any]:
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            # the main thread's wall time only: the core's threads reduce outputs while
            # the main thread waits inside a call that is timed already
            if threading.current_thread() is not main:
                return fn(*args, **kwargs)
            depth[0] += 1
            t = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                depth[0] -= 1
                if depth[0] == 0:
                    total[0] += time.perf_counter() - t

        return wrapper

    # module-level names are looked up at call time, so wrapping them here counts
    # every call; the methods are wrapped on their classes
    uncertainty._reduce_pieces = timed(uncertainty._reduce_pieces)
    for cls, names in (
        (uncertainty._Tracker, ("add", "merge", "finish")),
        (_mc_stream._Stream, ("add", "merge", "start", "stats")),
        (_mc_stream._Plan, ("reduce",)),
    ):
        for name in names:
            setattr(cls, name, timed(getattr(cls, name)))
    return total


#: Runs of the default Monte-Carlo variant (the best is reported, with the spread).
MC_REPEATS = 3

#: run_monte_carlo keyword arguments of each measured variant (the first is the default call).
MC_VARIANTS: dict[str, dict[str, Any]] = {
    "default": {},
    "sensitivity=None": {"sensitivity": None},
    "workers=2": {"workers": 2},
}


def _has_samples(text: str) -> bool:
    return any(line.startswith("samples:") for line in text.splitlines())


def find_mc_case() -> tuple[str, str] | None:
    """The case of part 2: (reference for the child, description), or None.

    A shipped example with ``samples:`` and both §9 and §12 analyses
    (:data:`MC_TYPES`) if there is one; else :data:`BUILTIN_MC_CASE` if those
    analysis types are registered; else None.
    """
    paths = sorted(EXAMPLES.glob("*.yaml")) + sorted(EXAMPLES.glob("*.yml"))
    for path in paths if EXAMPLES.is_dir() else []:
        text = path.read_text(encoding="utf-8")
        if _has_samples(text) and all(f"type: {t}" in text for t in MC_TYPES):
            return str(path), f"examples/{path.name}"
    try:
        from crashrecon.case import analysis_types
    except ImportError:
        return None
    if all(t in analysis_types() for t in MC_TYPES):
        return (
            "builtin",
            "BUILTIN_MC_CASE in benchmarks/run.py (§9 + §12 examples, 15 inputs drawn)",
        )
    return None


def part_mc(report: Report, samples: int, seed: int, variants: Sequence[str]) -> None:
    label = f"run_monte_carlo, §9 + §12 case, {fmt_n(samples)} samples"
    try:
        importlib.import_module("crashrecon.uncertainty").run_monte_carlo  # noqa: B018
    except (ImportError, AttributeError):
        report.add("2 MC", label, fmt_n(samples), "n/a (crashrecon.uncertainty not available)")
        return
    found = find_mc_case()
    if found is None:
        report.add(
            "2 MC",
            label,
            fmt_n(samples),
            "n/a (no example case with samples: and analysis types "
            f"{' + '.join(MC_TYPES)} not registered)",
        )
        return
    ref, name = found
    results = []
    for variant in variants:
        runs = []
        # the default call is timed best of MC_REPEATS (as part 1 times best of 3): on a
        # shared VM one run can take 20 % longer than the next; the spread is shown
        for _ in range(MC_REPEATS if variant == "default" else 1):
            try:
                load = _load()
                runs.append(
                    _child(["--child-mc", ref, str(samples), str(seed), variant], timeout=1800)
                )
                runs[-1]["load"] = load
            except (RuntimeError, subprocess.TimeoutExpired) as exc:
                report.add("2 MC", f"{label}, {variant}", fmt_n(samples), f"error: {exc}")
                break
        if not runs:
            continue
        best = min(runs, key=lambda r: r["seconds"])
        best["all_seconds"] = [r["seconds"] for r in runs]
        best["all_peak_rss"] = [r["peak_rss"] for r in runs]
        results.append(best)
    if not results:
        return
    report.raw["monte_carlo"] = {"case": name, "runs": results}
    first = results[0]
    marker = report.note(
        f"Monte Carlo: {name}; analyses {', '.join(first['analyses'])}; seed {seed}; each "
        "variant in a fresh subprocess; time of the run_monte_carlo call alone (the process "
        "adds imports and the case); peak RSS of the whole process (interpreter and imports "
        "included). 'default' = default arguments: one worker, chunks of 131 072 samples, "
        "one-at-a-time sensitivity study."
    )
    for r in results:
        # The targets are for 10⁶ samples; a --quick run shows the numbers without a verdict.
        default = r["variant"] == "default" and samples >= 10**6
        workers = "workers=" in r["variant"]
        spread = r["all_seconds"]
        time_text = (
            f"{r['seconds']:.2f} s (process {r['process_seconds']:.2f} s); "
            f"{r['invalid']} invalid samples"
        )
        if len(spread) > 1:
            time_text = (
                f"best of {len(spread)}: {time_text}; all runs "
                + ", ".join(f"{x:.2f}" for x in spread)
                + " s"
            )
        report.add(
            "2 MC",
            f"wall time, {r['variant']}" + (f" {marker}" if r is first else ""),
            fmt_n(samples),
            time_text + f"; load average {r['load']:.2f}",
            f"≤ {TARGET_MC_SECONDS:g} s" if default else "",
            verdict(r["seconds"] <= TARGET_MC_SECONDS) if default else "",
        )
        if not workers and r.get("statistics_seconds") is not None:
            share = r["statistics_seconds"] / r["seconds"]
            report.add(
                "2 MC",
                f"statistics' share, {r['variant']}",
                fmt_n(samples),
                f"{r['statistics_seconds']:.2f} s of {r['seconds']:.2f} s = {share:.0%} (reducing, "
                "merging and selecting the outputs' and inputs' statistics, in this process)",
                f"≤ {TARGET_MC_STATS_SHARE:.0%}" if default else "",
                verdict(share <= TARGET_MC_STATS_SHARE) if default else "",
            )
        mem_text = (
            f"{fmt_bytes(max(r['all_peak_rss']))} (+{fmt_bytes(r['peak_rss_increase'])} over "
            "the loaded case; the largest of the runs)"
        )
        if workers:
            mem_text += f"; largest worker {fmt_bytes(r['largest_worker_peak_rss'])}"
        report.add(
            "2 MC",
            f"peak memory, {r['variant']}",
            fmt_n(samples),
            mem_text,
            f"≤ {fmt_bytes(TARGET_MC_BYTES)}" if default else "",
            verdict(max(r["all_peak_rss"]) <= TARGET_MC_BYTES) if default else "",
        )


# ---------------------------------------------------------------------------
# Parts 1 and 4


def _bound_row(
    report: Report,
    w: Workload,
    n: int,
    per_sample: float,
    bandwidth: list[float],
    first_touch: Sequence[float] = (),
) -> None:
    """Time per sample next to the bandwidth bound: bytes per sample / copy bandwidth.

    With ``first_touch`` (bytes/s into fresh memory, measured in the same process)
    also the bound of a call that returns its outputs in new arrays: the reads at
    the copy bandwidth, the writes at the first-touch rate. The target is judged
    on the copy bandwidth, as issue 15 defines it.
    """
    if w.key not in BYTES_PER_SAMPLE or not bandwidth:
        return
    nbytes, what = BYTES_PER_SAMPLE[w.key]
    bw = max(bandwidth)
    bound = nbytes / bw
    ratio = per_sample / bound
    fresh_text = ""
    if first_touch and w.key in BYTES_READ:
        ft = max(first_touch)
        read = BYTES_READ[w.key]
        fresh = read / bw + (nbytes - read) / ft
        fresh_text = (
            f"; into fresh output arrays (first touch {ft / 1e9:.3g} GB/s here: page faults "
            f"and zeroing) the bound is {fmt_time(fresh)} → {per_sample / fresh:.3g}×"
        )
    target = TARGET_BOUND.get(w.key.removesuffix("_1t"))
    marker = report.note(
        "Bandwidth bound = bytes the solver must read and write per sample / the copy bandwidth "
        "measured in the same process (np.copyto of 64 MiB between touched arrays, best of 7, "
        "before and after its timings, the better kept; read + written bytes per second). "
        "The time per sample includes the input objects' construction and checks, as in part 1."
    )
    report.add(
        "1 bandwidth",
        f"{w.label} {marker}",
        fmt_n(n),
        f"{fmt_time(per_sample)}/sample; bound {nbytes} B ({what}) / "
        f"{bw / 1e9:.3g} GB/s = {fmt_time(bound)} → {ratio:.3g}× the bound "
        f"(copy bandwidth {', '.join(f'{b / 1e9:.3g}' for b in bandwidth)} GB/s){fresh_text}",
        f"≤ {target:g}× the bound" if target else "",
        verdict(ratio <= target) if target else "",
    )


def part_throughput_and_scaling(
    report: Report,
    sizes: Sequence[int],
    n_throughput: int,
    repeats: int,
    seed: int,
    scalar_repeats: int,
) -> dict[str, dict[str, float]]:
    """Run the scaling children; add the rows of part 1 and part 4.

    Returns per-solver {"vector": s/sample at n_throughput, "scalar": s/call}.
    """
    per_solve: dict[str, dict[str, float]] = {}
    scaling_rows: list[Row] = []
    for w in WORKLOADS:
        reason = availability(w)
        if reason:
            report.add("1 throughput", w.label, fmt_n(n_throughput), reason)
            continue
        scaled = w.key in SCALED
        # An unscaled workload still gets a small probe first: the memory guard extrapolates it.
        probe = {max(n_throughput // 100, sizes[0])}
        all_sizes = sorted(set(sizes if scaled else probe) | {n_throughput})
        try:
            res = _child(
                ["--child-scaling", w.key, ",".join(map(str, all_sizes)), str(repeats), str(seed)],
                timeout=3600,
            )
        except (RuntimeError, subprocess.TimeoutExpired) as exc:
            report.add("1 throughput", w.label, fmt_n(n_throughput), f"error: {exc}")
            continue
        if "error" in res:
            report.add("1 throughput", w.label, fmt_n(n_throughput), res["error"])
            continue
        report.raw.setdefault("scaling", {})[w.key] = res
        points = {p["n"]: p for p in res["points"]}
        tp = points.get(n_throughput, {})
        try:
            scalar = scalar_call_time(w, scalar_repeats)
        except Exception as exc:  # report, don't hide: a broken solver is a finding
            scalar = math.nan
            report.notes.append(f"{w.label}: scalar call failed: {exc}")
        solve_only = math.nan
        if w.key in TARGET_SINGLE_RATIO:
            try:
                solve_only = scalar_call_time(w, scalar_repeats, prebuilt=True)
            except Exception as exc:
                report.notes.append(f"{w.label}: scalar solve failed: {exc}")
        if "seconds" in tp:
            t = tp["seconds"]
            per_solve[w.key] = {"vector": t / n_throughput, "scalar": scalar, "solve": solve_only}
            report.add(
                "1 throughput",
                w.label,
                fmt_n(n_throughput),
                f"{t:.3g} s/call = {n_throughput / t / 1e6:.3g} M samples/s "
                f"({fmt_time(t / n_throughput)}/sample); scalar call {fmt_time(scalar)}; "
                f"peak +{fmt_bytes(tp['peak_rss_increase'])}",
                note=w.description,
            )
            _bound_row(
                report,
                w,
                n_throughput,
                t / n_throughput,
                res.get("copy_bandwidth", []),
                res.get("first_touch_bandwidth", ()),
            )
        else:
            text = f"skipped: {tp['skipped']}" if "skipped" in tp else "not measured"
            done = [p for p in res["points"] if "seconds" in p]
            if done:  # say what the probe measured
                p = done[-1]
                text += (
                    f"; at {fmt_n(p['n'])}: {fmt_time(p['seconds'] / p['n'])}/sample, "
                    f"peak +{fmt_bytes(p['peak_rss_increase'])}"
                )
            report.add("1 throughput", w.label, fmt_n(n_throughput), text, note=w.description)
        if w.key in ("collinear", "springs") and math.isfinite(scalar):
            report.add(
                "1 single solve",
                f"{w.label}, scalar inputs",
                "1",
                f"{fmt_time(scalar)} per call (input objects built in the call)",
                f"≤ {fmt_time(TARGET_SINGLE_SECONDS)}",
                verdict(scalar <= TARGET_SINGLE_SECONDS),
            )
        if not scaled:
            continue
        cells = []
        for n in sizes:
            p = points.get(n, {})
            if "seconds" in p:
                cells.append(f"{fmt_n(n)}: {fmt_time(p['seconds'])}")
            else:
                cells.append(f"{fmt_n(n)}: skipped ({p.get('skipped', '?')})")
        lo = sizes[1] if len(sizes) > 2 else sizes[0]
        p_fit = fit_exponent(res["points"], lo)
        p_all = fit_exponent(res["points"], sizes[0])
        measured = [p for p in res["points"] if "seconds" in p]
        local = [
            math.log(b["seconds"] / a["seconds"]) / math.log(b["n"] / a["n"])
            for a, b in itertools.pairwise(measured)
            if a["n"] >= lo
        ]
        # Below 10⁶ fixed per-call costs still show; judge only a full run.
        judged = p_fit is not None and sizes[-1] >= 10**6
        ok = (0.9 <= p_fit <= 1.1) if judged and p_fit is not None else None
        scaling_rows.append(
            Row(
                "4 scaling",
                f"{w.label}: t(N)",
                f"{fmt_n(sizes[0])}–{fmt_n(sizes[-1])}",
                "; ".join(cells),
            )
        )
        scaling_rows.append(
            Row(
                "4 scaling",
                f"{w.label}: exponent p of t ∝ N^p",
                f"{fmt_n(lo)}–{fmt_n(sizes[-1])}",
                "n/a"
                if p_fit is None
                else f"p = {p_fit:.3f}; per step of N: {', '.join(f'{x:.2f}' for x in local)} "
                f"(fit over all N from {fmt_n(sizes[0])}: {p_all:.3f})",
                "≈ 1.0 (0.9–1.1)",
                verdict(ok),
            )
        )
    if scaling_rows:
        ref = numpy_reference(sizes)
        report.raw["numpy_reference"] = ref
        cells = "; ".join(
            f"{fmt_n(n)}: {r['preallocated'] * 1e9:.2f} / {r['fresh'] * 1e9:.2f} ns"
            for n, r in zip(sizes, ref, strict=True)
        )
        marker = report.note(
            "numpy reference: one multiplication y = 2·x per element, into a preallocated "
            "output / into a fresh array. Its growth with N is the machine's, not crashrecon's: "
            "beyond ~10⁶ the arrays leave the CPU caches, and a fresh array above glibc's largest "
            "mmap threshold (32 MiB, i.e. N > 4·10⁶) is new memory the kernel must fault in and "
            "zero on every call. run_monte_carlo's chunks of 131 072 samples avoid both."
        )
        scaling_rows.append(
            Row(
                "4 scaling",
                f"numpy reference y = 2·x, per element {marker}",
                f"{fmt_n(sizes[0])}–{fmt_n(sizes[-1])}",
                cells,
            )
        )
    report.raw["per_solve"] = per_solve
    report.raw["_scaling_rows"] = scaling_rows
    return per_solve


# ---------------------------------------------------------------------------
# Part 3: pycrash side by side


@dataclass(frozen=True)
class Car:
    """A vehicle at the instant of impact in crashrecon's frame (ISO 8855), SI."""

    mass: float
    yaw_inertia: float
    position: tuple[float, float]
    heading: float
    velocity: tuple[float, float]
    yaw_rate: float = 0.0


@dataclass(frozen=True)
class PlanarCase:
    """A planar impact (global frame: y left, yaw counter-clockwise), SI."""

    name: str
    car1: Car
    car2: Car
    impact_point: tuple[float, float]
    contact_plane_angle: float
    restitution: float
    friction: float


def planar_cases() -> list[PlanarCase]:
    m = 100 * TECH_MASS  # §9: M1 = M2 = 100 kp·s²/m, i = 1.3 m, p = 2.0 m
    j = m * 1.3**2
    d = np.array([6.0, 1.8293]) / math.hypot(6.0, 1.8293)  # car 2 hit through its c.g.
    p2 = (2.0 + 0.9 * float(d[0]), 0.9 * float(d[1]))
    s9_car1 = Car(m, j, (0.0, 0.0), 0.0, (12.0, 0.0))
    s9_car2 = Car(m, j, p2, -math.pi / 2, (0.0, -8.0))
    return [
        PlanarCase(
            "§9 right angle (k=0, μ=0.5: sticking)",
            s9_car1,
            s9_car2,
            (2.0, 0.0),
            math.pi / 2,
            restitution=0.0,
            friction=0.5,
        ),
        PlanarCase(
            "§9 right angle (k=0.1, μ=0.2: sliding)",
            s9_car1,
            s9_car2,
            (2.0, 0.0),
            math.pi / 2,
            restitution=0.1,
            friction=0.2,
        ),
        PlanarCase(
            "oblique, both yawing (k=0.15, μ=0.1: sliding)",
            Car(1450.0, 2300.0, (0.0, 0.0), 0.0, (16.0, 0.4), 0.15),
            Car(1150.0, 1650.0, (3.1, 1.9), math.radians(120), (-5.5, 9.5), -0.3),
            (2.2, 0.55),
            math.radians(100),
            restitution=0.15,
            friction=0.1,
        ),
        PlanarCase(
            "offset frontal, yawing (k=0.3, μ=0.8: sticking)",
            Car(1700.0, 3100.0, (0.0, 0.0), 0.0, (18.0, 0.0), 0.2),
            Car(1300.0, 1900.0, (4.3, 0.9), math.radians(185), (-12.0, -1.0)),
            (2.1, 0.6),
            math.radians(95),
            restitution=0.3,
            friction=0.8,
        ),
    ]


def _rot(angle: float, vec: Sequence[float]) -> tuple[float, float]:
    c, s = math.cos(angle), math.sin(angle)
    return (c * vec[0] - s * vec[1], s * vec[0] + c * vec[1])


def to_pycrash_impc(case: PlanarCase, matched_mass: bool) -> dict[str, Any]:
    """The case in pycrash's inputs: SAE axes (mirror y), ft, ft/s, deg, lb, slug·ft².

    ``matched_mass`` gives the weight for which pycrash's ``weight/32.2`` is
    the case's mass exactly; otherwise the nominal weight ``m g`` in lbf
    (what a user copies from a spec sheet).
    """

    def mirror(v: Sequence[float]) -> tuple[float, float]:
        return (v[0], -v[1])

    c = mirror(case.impact_point)

    def veh(car: Car) -> dict[str, float]:
        h_sae = -car.heading
        pos = mirror(car.position)
        r_local = _rot(-h_sae, (c[0] - pos[0], c[1] - pos[1]))
        v_local = _rot(-h_sae, mirror(car.velocity))
        weight = car.mass / SLUG * PYCRASH_G if matched_mass else car.mass / LB
        return {
            "head_angle": math.degrees(h_sae),
            "pimpact_x": r_local[0] / FT,
            "pimpact_y": r_local[1] / FT,
            "vx_initial": v_local[0] / FT,
            "vy_initial": v_local[1] / FT,
            "omega_z": math.degrees(-car.yaw_rate),
            "weight": weight,
            "izz": car.yaw_inertia / SLUG_FT2,
        }

    v1, v2 = veh(case.car1), veh(case.car2)
    theta_c_sae = -case.contact_plane_angle  # pycrash: tangent = heading1 + normal + 90°
    return {
        "name": case.name,
        "veh1": v1,
        "veh2": v2,
        "poi_veh2": [v2["pimpact_x"], v2["pimpact_y"]],
        "sim_inputs": {
            "cor": case.restitution,
            "cof": case.friction,
            "impact_norm_deg": math.degrees(theta_c_sae) - v1["head_angle"] - 90.0,
        },
    }


def crashrecon_planar(case: PlanarCase) -> dict[str, Any]:
    """ΔV (vehicle frame, ISO) and Δω of both vehicles from crashrecon.core.planar.impact."""
    from crashrecon.core import planar

    def body(car: Car) -> Any:
        return planar.PlanarBody(
            car.mass, car.yaw_inertia, car.position, car.heading, car.velocity, car.yaw_rate
        )

    r = planar.impact(
        body(case.car1),
        body(case.car2),
        case.impact_point,
        case.contact_plane_angle,
        case.restitution,
        case.friction,
    )
    out: dict[str, Any] = {"sliding": bool(r.sliding)}
    for i, (veh, car) in enumerate(((r.vehicle1, case.car1), (r.vehicle2, case.car2)), 1):
        dv = _rot(-car.heading, tuple(float(x) for x in veh.delta_v))
        out[f"veh{i}"] = {"dvx": dv[0], "dvy": dv[1], "dyaw": float(veh.delta_yaw_rate)}
    return out


def pycrash_planar_result(res: dict[str, Any], case: PlanarCase) -> dict[str, Any]:
    """pycrash's result back in crashrecon's frame and SI (undoing its 0.681818 factor)."""
    out = {}
    for i, car in ((1, case.car1), (2, case.car2)):
        v = res[f"veh{i}"]
        to_si = FT / PYCRASH_FPS_TO_MPH  # pycrash mph -> its ft/s -> m/s
        out[f"veh{i}"] = {
            "dvx": v["dvx"] * to_si,
            "dvy": -v["dvy"] * to_si,
            "dyaw": -math.radians(v["oz_deg"]) - car.yaw_rate,
        }
    return out


def impc_difference(a: dict[str, Any], b: dict[str, Any]) -> float:
    """Largest difference of ΔV components and Δω·(yaw lever 1 m), relative to the larger |ΔV|."""
    scale = max(math.hypot(a[f"veh{i}"]["dvx"], a[f"veh{i}"]["dvy"]) for i in (1, 2))
    diffs = [
        abs(a[f"veh{i}"][k] - b[f"veh{i}"][k]) for i in (1, 2) for k in ("dvx", "dvy", "dyaw")
    ]
    return max(diffs) / scale


@dataclass(frozen=True)
class SpringCase:
    """Two vehicles on one line with linear crush springs (SI)."""

    name: str
    m1: float
    v1: float
    m2: float
    v2: float
    stiffness1: float
    stiffness2: float
    restitution: float

    @property
    def mutual_stiffness(self) -> float:
        return self.stiffness1 * self.stiffness2 / (self.stiffness1 + self.stiffness2)


def spring_cases() -> list[SpringCase]:
    m7 = 200 * TECH_MASS
    c7 = 140_000 * KP  # N/m per car
    return [
        SpringCase("§7 two equal cars (k=0.2)", m7, 40 * KMH, m7, 20 * KMH, c7, c7, 0.2),
        SpringCase(
            "unequal cars, struck at rest (k=0.15)",
            m1=1500.0,
            v1=50 * KMH,
            m2=1200.0,
            v2=0.0,
            stiffness1=2.5e6,
            stiffness2=2.5e6 / 1.5,
            restitution=0.15,
        ),
    ]


def to_pycrash_sdof(case: SpringCase) -> dict[str, Any]:
    def weight(m: float) -> float:
        return m / SLUG * PYCRASH_G

    return {
        "name": case.name,
        "veh1": {"weight": weight(case.m1), "vx_initial": case.v1 / MPH},
        "veh2": {"weight": weight(case.m2), "vx_initial": case.v2 / MPH},
        "k": case.mutual_stiffness * FT / LBF,  # lb/ft
        "cor": case.restitution,
    }


def crashrecon_springs(case: SpringCase) -> dict[str, float]:
    """crashrecon.core.springs with the speeds pycrash actually integrates (mph · 1.46667 ft/s)."""
    from crashrecon.core import springs

    scale = PYCRASH_MPH_TO_FPS * FT / MPH  # = 1 + 2.3e-6: pycrash's rounded mph factor
    r = springs.two_vehicles(
        case.m1,
        case.v1 * scale,
        case.m2,
        case.v2 * scale,
        springs.LinearLaw(case.stiffness1, case.restitution),
        springs.LinearLaw(case.stiffness2, case.restitution),
    )
    return {
        "delta_v1": float(r.delta_v1),
        "delta_v2": float(r.delta_v2),
        "max_crush": float(r.max_crush),
        "peak_force": float(r.peak_force),
        "permanent_crush": float(r.permanent_crush),
        "contact_duration": float(r.contact_duration),
    }


def pycrash_sdof_si(run: dict[str, Any]) -> dict[str, float]:
    return {
        "delta_v1": run["delta_v1_fps"] * FT,
        "delta_v2": run["delta_v2_fps"] * FT,
        "max_crush": run["max_mutual_crush_ft"] * FT,
        "peak_force": run["peak_force_lb"] * LBF,
        "permanent_crush": run["final_mutual_crush_ft"] * FT,
        "contact_duration": run["duration_s"],
    }


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(a), abs(b), 1e-300)


def ensure_pycrash_venv(report: Report) -> Path | None:
    """The venv's python with pycrash importable, creating the venv if missing."""
    py = VENV / ("Scripts/python.exe" if os.name == "nt" else "bin/python")

    def has_pycrash() -> bool:
        if not py.exists():
            return False
        probe = subprocess.run(
            [str(py), "-c", "import importlib.metadata as m; print(m.version('pycrash'))"],
            capture_output=True,
            text=True,
        )
        return probe.returncode == 0

    if has_pycrash():
        return py
    print(f"creating {VENV} and installing pycrash into it ...", file=sys.stderr)
    steps = [
        [sys.executable, "-m", "venv", str(VENV)],
        [str(py), "-m", "pip", "install", "--quiet", "pycrash"],
    ]
    for cmd in steps:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=1800)
        if proc.returncode != 0:
            tail = (proc.stderr.strip().splitlines() or ["?"])[-1]
            report.add(
                "3 pycrash",
                "pycrash install",
                "",
                f"n/a: pycrash could not be installed here ({' '.join(cmd[-3:])}: {tail})",
            )
            return None
    return py if has_pycrash() else None


def part_pycrash(report: Report, per_solve: dict[str, dict[str, float]], quick: bool) -> None:
    py = ensure_pycrash_venv(report)
    if py is None:
        return
    pcases = planar_cases()
    scases = spring_cases()
    dts = [1e-4, 5e-5, 2.5e-5]
    request = {
        "impc": [to_pycrash_impc(c, matched_mass=True) for c in pcases]
        + [to_pycrash_impc(c, matched_mass=False) for c in pcases],
        "sdof": [to_pycrash_sdof(c) for c in scases],
        "impc_calls": 500 if quick else 2000,
        "impc_batches": 5,
        "sdof_repeats": 3,
        "sdof_dt": dts,
    }
    proc = subprocess.run(
        [str(py), str(PYCRASH_SIDE)],
        input=json.dumps(request),
        capture_output=True,
        text=True,
        timeout=1800,
        cwd=HERE,
    )
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        report.add("3 pycrash", "pycrash_side.py", "", f"error: {tail}")
        return
    res = json.loads(proc.stdout.strip().splitlines()[-1])
    report.raw["pycrash"] = {"request": request, "response": res}
    report.note(
        f"pycrash {res['pycrash_version']} (numpy {res['numpy_version']}, pandas "
        f"{res['pandas_version']}) in benchmarks/.venv-pycrash, python {res['python']}; its "
        "prints go to /dev/null during timing."
    )
    ratio_note = report.note(
        "ratio = pycrash time per solve / crashrecon time per solve; 'vectorised' divides one "
        "call on 10⁶ samples by 10⁶ (the Monte-Carlo use, and what the target refers to), "
        "'scalar' is one call with scalar inputs."
    )

    # --- impulse–momentum: pycrash.impc.impc_calcs vs crashrecon.core.planar.impact
    n = len(pcases)
    matched, nominal = res["impc"][:n], res["impc"][n:]
    worst, worst_nominal = 0.0, 0.0
    for case, pm, pn in zip(pcases, matched, nominal, strict=True):
        mine = crashrecon_planar(case)
        d_m = impc_difference(mine, pycrash_planar_result(pm, case))
        d_n = impc_difference(mine, pycrash_planar_result(pn, case))
        worst, worst_nominal = max(worst, d_m), max(worst_nominal, d_n)
        dv1 = math.hypot(mine["veh1"]["dvx"], mine["veh1"]["dvy"])
        dv2 = math.hypot(mine["veh2"]["dvx"], mine["veh2"]["dvy"])
        report.add(
            "3 pycrash",
            f"IMPC ΔV: {case.name}",
            "1",
            f"|ΔV1| {dv1:.4f}, |ΔV2| {dv2:.4f} m/s ({'sliding' if mine['sliding'] else 'sticking'}); "
            f"max rel. diff {d_m:.1e} (nominal weight: {d_n:.1e})",
            f"≤ {IMPC_RTOL:g}",
            verdict(d_m <= IMPC_RTOL),
        )
    report.raw["impc_agreement"] = {"matched_mass": worst, "nominal_weight": worst_nominal}
    report.note(
        "IMPC cases: crashrecon's ISO frame mirrored (y → −y, angles and yaw rates negated) into "
        "pycrash's SAE frame (y right), inputs converted exactly (ft, ft/s, slug·ft²); pycrash's "
        "mph outputs converted back by its own factor 0.681818. The weight given to pycrash is "
        "m·32.2 ft/s² so that its weight/32.2 is the case's mass; with the nominal weight m·g "
        f"(g = 32.174 ft/s²) its masses are 0.08 % low and the ΔVs differ by up to "
        f"{worst_nominal:.1e} (relative)."
    )
    t_pc = min(r["per_solve_s"] for r in matched)
    eq = report.note(
        "IMPC returns the post-impact velocities and yaw rates, the ΔVs and three energy terms; "
        "planar.impact_velocities returns the same physical outputs (velocities, yaw rates, "
        "|ΔV|s, impulse, energy loss) from the same model, and is the equivalent the target is "
        "judged on. planar.impact computes some 74 outputs (PDOF and clock, the energy split, "
        "the state at maximum compression, momentum residuals ...) and is shown for reference. "
        "Both run the core's blocks on 2 threads by default (CRASHRECON_THREADS); the 1-thread "
        "ratios are beside them."
    )
    _ratio_rows(
        report,
        "IMPC vs planar.impact_velocities",
        t_pc,
        per_solve.get("planar_velocities"),
        TARGET_RATIO["planar"],
        f"{ratio_note}{eq}",
        TARGET_SINGLE_RATIO["planar_velocities"],
    )
    for key, label in (
        ("planar_velocities_1t", "IMPC vs planar.impact_velocities, 1 thread"),
        ("planar", "IMPC vs planar.impact (all outputs)"),
        ("planar_1t", "IMPC vs planar.impact (all outputs), 1 thread"),
    ):
        _ratio_rows(
            report, label, t_pc, per_solve.get(key), None, ratio_note, TARGET_SINGLE_RATIO.get(key)
        )

    # --- SDOF: pycrash.SDOF_Model vs crashrecon.core.springs.two_vehicles
    worst_default, worst_rich = 0.0, 0.0
    for case, r in zip(scases, res["sdof"], strict=True):
        mine = crashrecon_springs(case)
        runs = [pycrash_sdof_si(x) for x in r["runs"]]
        keys = list(mine)
        d_default = max(_rel(mine[k], runs[0][k]) for k in ("delta_v1", "delta_v2"))
        d_all = max(_rel(mine[k], runs[0][k]) for k in keys)
        # Richardson extrapolation of the first-order Euler error over the last two steps.
        extrap = {k: 2 * runs[-1][k] - runs[-2][k] for k in keys}
        d_rich = max(_rel(mine[k], extrap[k]) for k in ("delta_v1", "delta_v2"))
        e1 = abs(runs[-2]["delta_v1"] - mine["delta_v1"])
        e2 = abs(runs[-1]["delta_v1"] - mine["delta_v1"])
        order = math.log2(e1 / e2) if e1 > 0 and e2 > 0 else math.nan
        worst_default, worst_rich = max(worst_default, d_default), max(worst_rich, d_rich)
        report.add(
            "3 pycrash",
            f"SDOF ΔV: {case.name}",
            "1",
            f"ΔV1 {mine['delta_v1']:.4f}, ΔV2 {mine['delta_v2']:.4f} m/s; rel. diff at pycrash's "
            f"dt = 1e-4 s: {d_default:.1e} (all outputs {d_all:.1e}); error order in dt "
            f"{order:.2f}; extrapolated to dt → 0: {d_rich:.1e}",
            f"≤ {SDOF_RTOL_EXTRAPOLATED:g} (extrap.)",
            verdict(d_rich <= SDOF_RTOL_EXTRAPOLATED),
        )
        report.raw.setdefault("sdof_agreement", []).append(
            {"case": case.name, "crashrecon": mine, "pycrash": runs, "extrapolated": extrap}
        )
    report.note(
        "SDOF cases: crashrecon's LinearLaw (unloading slope c/k², permanent set x_max(1 − k²)) is "
        "pycrash's SDOF spring; pycrash's mutual stiffness is the series stiffness c1c2/(c1 + c2). "
        "pycrash integrates with explicit Euler steps (dt = 1e-4 s) and stops on a step; its "
        "error is first order in dt (halving dt halves it), so the values are compared also "
        "after Richardson extrapolation over dt = 5e-5 and 2.5e-5 s. All outputs = ΔV1, ΔV2, "
        "max. and permanent mutual crush, peak force, contact duration."
    )
    t_pc = min(r["per_solve_s"] for r in res["sdof"])
    _ratio_rows(
        report,
        "SDOF vs springs.two_vehicles",
        t_pc,
        per_solve.get("springs"),
        TARGET_RATIO["springs"],
        ratio_note,
    )


def _ratio_rows(
    report: Report,
    label: str,
    t_pycrash: float,
    mine: dict[str, float] | None,
    target: float | None,
    marker: str,
    single: float | None = None,
) -> None:
    if mine is None:
        report.add(
            "3 pycrash",
            f"speed {label} {marker}",
            "",
            f"pycrash {fmt_time(t_pycrash)}/solve; crashrecon n/a (not measured)",
        )
        return
    r_vec = t_pycrash / mine["vector"]
    r_sca = t_pycrash / mine["scalar"]
    if single is not None and math.isfinite(mine.get("solve", math.nan)):
        r_one = t_pycrash / mine["solve"]
        report.add(
            "3 pycrash",
            f"one solve {label} {marker}",
            "1",
            f"pycrash {fmt_time(t_pycrash)}/solve; crashrecon {fmt_time(mine['solve'])} per "
            f"solve (bodies built before, as pycrash's vehicles), {fmt_time(mine['scalar'])} "
            f"with the bodies built in the call → ratio {r_one:.3g}× ({r_sca:.3g}× with the "
            "bodies)",
            f"≥ {single:g}×",
            verdict(r_one >= single),
        )
    report.add(
        "3 pycrash",
        f"speed {label} {marker}",
        "10⁶ / 1",
        f"pycrash {fmt_time(t_pycrash)}/solve; crashrecon {fmt_time(mine['vector'])}/sample "
        f"vectorised, {fmt_time(mine['scalar'])} scalar → ratio {r_vec:,.3g}× vectorised, "
        f"{r_sca:,.3g}× scalar",
        f"≥ {target:g}× (vectorised)" if target else "",
        verdict(r_vec >= target) if target else "",
    )


# ---------------------------------------------------------------------------
# Output


def render(report: Report, title: str) -> None:
    try:
        from rich import box
        from rich.console import Console
        from rich.table import Table
    except ImportError:  # plain text fallback
        print(title)
        for r in report.rows:
            print(" | ".join((r.part, r.what, r.n, r.result, r.target, r.verdict)))
        for i, n in enumerate(report.notes, 1):
            print(f"[{i}] {n}")
        return
    width = None if sys.stdout.isatty() else 160
    console = Console(width=width, soft_wrap=False)
    table = Table(title=title, box=box.SIMPLE_HEAVY, show_lines=False, title_justify="left")
    table.add_column("part", no_wrap=True)
    table.add_column("measurement", ratio=3)
    table.add_column("N", no_wrap=True)
    table.add_column("result", ratio=6)
    table.add_column("target", ratio=1)
    table.add_column("met", no_wrap=True)
    last = None
    for r in report.rows:
        if last is not None and r.part != last:
            table.add_section()
        last = r.part
        table.add_row(r.part, r.what, r.n, r.result, r.target, r.verdict)
    console.print(table)
    for i, n in enumerate(report.notes, 1):
        console.print(f"[{i}] {n}", highlight=False, markup=False)


@dataclass(frozen=True)
class Config:
    quick: bool
    pycrash: bool
    sizes: tuple[int, ...]
    n_throughput: int
    mc_samples: int
    repeats: int
    scalar_repeats: int = 5
    mc_variants: tuple[str, ...] = ("default",)
    seed: int = 20240607
    cli_max_seconds: float = 1200.0  # part 5: an N that would take longer is skipped


def make_config(quick: bool, no_pycrash: bool) -> Config:
    if quick:
        return Config(
            quick=True,
            pycrash=False,
            sizes=(10**3, 10**4, 10**5),
            n_throughput=10**4,
            mc_samples=20_000,
            repeats=2,
        )
    return Config(
        quick=False,
        pycrash=not no_pycrash,
        sizes=(10**3, 10**4, 10**5, 10**6, 10**7),
        n_throughput=10**6,
        mc_samples=10**6,
        repeats=3,
        mc_variants=tuple(MC_VARIANTS),
    )


def _load() -> float:
    try:
        return os.getloadavg()[0]
    except OSError:
        return math.nan


def part_startup(report: Report, quick: bool) -> None:
    """Part 0: whole-process start-up against ``python -c "import numpy"`` (bench_speed.py)."""
    sys.path.insert(0, str(HERE))
    import bench_speed

    res = bench_speed.startup(1 if quick else 7, warm=not quick)
    report.raw["startup"] = res
    marker = report.note(
        f"Start-up: whole processes, {res['rounds']} paired interleaved rounds (each round runs "
        'every command once, in a rotated order); ratio to python -c "import numpy" in the '
        f"same run; load average {res['load_start']:.2f} → {res['load_end']:.2f} on "
        f"{os.cpu_count()} CPUs."
    )
    for i, row in enumerate(res["rows"]):
        judged = i > 0 and not any(r in row["command"] for r in bench_speed.STARTUP_REFERENCES)
        report.add(
            "0 start-up",
            row["command"] + (f" {marker}" if i == 0 else ""),
            "",
            f"best {row['best_s']:.3f} s ({row['best_ratio']:.2f}×), "
            f"median {row['median_s']:.3f} s ({row['median_ratio']:.2f}×)",
            f"≤ {bench_speed.STARTUP_TARGET:g}× numpy" if judged else "",
            verdict(row["best_ratio"] <= bench_speed.STARTUP_TARGET) if judged else "",
        )


def part_cli_scaling(report: Report, quick: bool, max_seconds: float) -> None:
    """Part 5: the CLI Monte Carlo from 10³ to 10⁸ samples: time, peak memory, exponents."""
    sys.path.insert(0, str(HERE))
    import bench_speed

    sizes = bench_speed.QUICK_SIZES if quick else bench_speed.SCALING_SIZES
    res = bench_speed.scaling(sizes, max_seconds)
    report.raw["cli_scaling"] = res
    marker = report.note(
        "CLI scaling: `crashrecon solve CASE --samples N --json …` (one worker, the §9 + §12 "
        "case of part 2), each N one whole process timed from outside; peak RSS of that "
        "process; exponents fitted by least squares (time over N ≥ 10⁴, memory over N ≥ 10⁶)."
    )
    for i, p in enumerate(res["points"]):
        report.add(
            "5 CLI scaling",
            "time, peak memory" + (f" {marker}" if i == 0 else ""),
            fmt_n(p["n"]),
            f"{p['seconds']:.2f} s, {fmt_bytes(p['peak_rss'])} (load {p['load']:.1f})",
            "≤ 1.5 GiB" if p["n"] == 10**7 else "",
            verdict(p["peak_rss"] <= 1.5 * 2**30) if p["n"] == 10**7 else "",
        )
    for sk in res["skipped"]:
        why = (
            f"not run: {sk['error']}"
            if "error" in sk
            else f"skipped: would take ~{sk['estimated_seconds'] / 60:.0f} min (over "
            f"--max-seconds {max_seconds:g})"
        )
        report.add("5 CLI scaling", "time, peak memory", fmt_n(sk["n"]), why)
    te, tl, me = res["time_exponent"], res["time_exponent_large"], res["memory_exponent"]
    report.add(
        "5 CLI scaling",
        "fitted exponents",
        "",
        ("time ∝ N^" + (f"{te:.2f} (N ≥ 10⁴)" if te is not None else "?"))
        + (f", N^{tl:.2f} (N ≥ 10⁶)" if tl is not None else "")
        + (f"; memory ∝ N^{me:.2f} (N ≥ 10⁶)" if me is not None else ""),
    )


def part_workers(report: Report, samples: int = 10**7) -> None:
    """Part 6: ``--workers 2`` against one worker at 10⁷ samples (bench_speed.workers)."""
    sys.path.insert(0, str(HERE))
    import bench_speed

    res = bench_speed.workers(samples)
    report.raw["workers"] = res
    marker = report.note(
        "Workers: `crashrecon solve CASE --samples 10⁷ --json …` on the §9 + §12 case of part 2, "
        "each run one whole process timed from outside, the three runs interleaved. The target "
        "is judged against one worker on one core (CRASHRECON_THREADS=1): the default one-process "
        "run's block loops already use both cores."
    )
    for i, (label, runs) in enumerate(zip(res["labels"], res["runs"], strict=True)):
        best = min(runs, key=lambda r: r["seconds"])
        report.add(
            "6 workers",
            label + (f" {marker}" if i == 0 else ""),
            fmt_n(res["n"]),
            f"{best['seconds']:.2f} s, {fmt_bytes(best['peak_rss'])} (load {best['load']:.1f})",
        )
    report.add(
        "6 workers",
        "--workers 2 against one worker on one core",
        fmt_n(res["n"]),
        f"{res['speedup']:.2f}× ({res['speedup_over_default']:.2f}× the default one-process run); "
        f"statistics identical: {res['identical_statistics']}",
        f"≥ {bench_speed.WORKERS_TARGET:g}×" if samples >= 10**7 else "",
        verdict(res["speedup"] >= bench_speed.WORKERS_TARGET and bool(res["identical_statistics"]))
        if samples >= 10**7
        else "",
    )


def run(config: Config) -> Report:
    report = Report()
    load_start = _load()
    part_startup(report, config.quick)
    per_solve = part_throughput_and_scaling(
        report,
        config.sizes,
        config.n_throughput,
        config.repeats,
        config.seed,
        config.scalar_repeats,
    )
    part_mc(report, config.mc_samples, config.seed, config.mc_variants)
    if config.pycrash:
        part_pycrash(report, per_solve, config.quick)
    else:
        report.add(
            "3 pycrash", "side by side with pycrash", "", "skipped (--quick / --no-pycrash)"
        )
    report.rows.extend(report.raw.pop("_scaling_rows", []))
    part_cli_scaling(report, config.quick, config.cli_max_seconds)
    if not config.quick:
        part_workers(report)
    report.note(
        "Throughput and scaling run in one fresh subprocess per solver; time = best of "
        f"{config.repeats} including the construction of the input objects; "
        "'peak +' = growth of the process's peak RSS over its state after imports."
    )
    load_end = _load()
    report.note(
        f"Load average (1 min) {load_start:.2f} at the start, {load_end:.2f} at the end, on "
        f"{os.cpu_count()} CPUs: other processes compete for the CPUs and memory bandwidth, and "
        "the best-of-repeats times are then pessimistic. Compare runs on an idle machine."
    )
    report.raw["config"] = asdict(config)
    report.raw["load_average"] = {"start": load_start, "end": load_end}
    return report


def environment() -> str:
    try:
        from importlib.metadata import version

        cr = version("crashrecon")
    except Exception:
        cr = "?"
    return (
        f"crashrecon {cr} · python {platform.python_version()} · numpy {np.__version__} · "
        f"{os.cpu_count()} CPUs · {platform.machine()} · {time.strftime('%Y-%m-%d %H:%M')}"
    )


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small N, no pycrash venv")
    parser.add_argument("--no-pycrash", action="store_true", help="skip the pycrash comparison")
    parser.add_argument("--json", metavar="PATH", help="also write all measurements as JSON")
    parser.add_argument("--startup", action="store_true", help="only the start-up part (0)")
    parser.add_argument("--child-scaling", nargs=4, metavar=("KEY", "SIZES", "REPEATS", "SEED"),
                        help=argparse.SUPPRESS)  # fmt: skip
    parser.add_argument("--child-mc", nargs=4, metavar=("CASE", "SAMPLES", "SEED", "VARIANT"),
                        help=argparse.SUPPRESS)  # fmt: skip
    args = parser.parse_args(argv)
    if args.child_scaling:
        key, sizes, repeats, seed = args.child_scaling
        out = child_scaling(key, [int(s) for s in sizes.split(",")], int(repeats), int(seed))
        print(json.dumps(out))
        return 0
    if args.child_mc:
        ref, samples, seed, variant = args.child_mc
        print(json.dumps(child_mc(ref, int(samples), int(seed), variant)))
        return 0
    if args.startup:
        report = Report()
        part_startup(report, args.quick)
        render(report, f"crashrecon start-up — {environment()}")
        return 0
    config = make_config(args.quick, args.no_pycrash)
    t0 = time.perf_counter()
    report = run(config)
    title = f"crashrecon benchmark{' (--quick)' if config.quick else ''} — {environment()}"
    render(report, title)
    # issue 14: vehicle motion to rest against pycrash's (benchmarks/bench_trajectory.py)
    sys.path.insert(0, str(HERE))
    import bench_trajectory

    trajectory = bench_trajectory.run(quick=config.quick, pycrash=config.pycrash)
    print(f"(benchmark took {time.perf_counter() - t0:.0f} s)")
    if args.json:
        data = {"rows": [asdict(r) for r in report.rows], "notes": report.notes, **report.raw}
        data["trajectory"] = trajectory
        Path(args.json).write_text(json.dumps(data, indent=2, default=str), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
