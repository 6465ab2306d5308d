"""Start-up, Monte-Carlo scaling of the whole CLI path, and workers (issue 15 items 1, 4–6).

Run from ``benchmarks/run.py`` (its parts "0 start-up" and "5 CLI scaling"), or alone::

    python benchmarks/bench_speed.py                 # start-up, scaling 10³…10⁸, workers at 10⁷
    python benchmarks/bench_speed.py --quick         # start-up (3 rounds), scaling 10³…10⁴
    python benchmarks/bench_speed.py --startup       # the start-up part only
    python benchmarks/bench_speed.py --scaling --max-seconds 600

Every command runs as its own process, timed from outside (``os.wait4`` gives its
wall time and its own peak RSS). Start-up commands run paired and interleaved —
round after round, each round running every command once in a rotated order —
so that the ratios to ``python -c "import numpy"`` hold while the machine is
loaded; the load average is printed with them. Nothing here is a test.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
SRC = REPO / "src"

#: ``crashrecon`` as the console script runs it, from this checkout
CLI = [sys.executable, "-c", "import sys; from crashrecon.cli import main; sys.exit(main())"]

STARTUP_COMMANDS: dict[str, list[str]] = {
    'python -c "import numpy"': [sys.executable, "-c", "import numpy"],
    "crashrecon --help": [*CLI, "--help"],
    "crashrecon examples": [*CLI, "examples"],
    "crashrecon solve --example seed-s7-two-cars": [
        *CLI,
        "solve",
        "--example",
        "seed-s7-two-cars",
    ],
    # for reference: a solve whose checks need no SciPy
    "crashrecon solve --example seed-s2-rear-end": [
        *CLI,
        "solve",
        "--example",
        "seed-s2-rear-end",
    ],
    # for reference: what a solve's stack costs before any of crashrecon runs (numpy,
    # PyYAML and pydantic for the case file, click and rich for the CLI; typer itself
    # imports click, rich and, when it runs a command, pydantic)
    "the stack alone: import numpy, yaml, pydantic, click, rich": [
        sys.executable,
        "-c",
        "import numpy, yaml, pydantic, click; from pydantic import BaseModel; "
        "from rich.console import Console; from rich.table import Table",
    ],
}
#: Rows of STARTUP_COMMANDS shown for reference, without a verdict.
STARTUP_REFERENCES = ("seed-s2", "the stack alone")
WORKERS_TARGET = 1.6
STARTUP_TARGET = 2.0  # × python -c "import numpy"

SCALING_SIZES = (10**3, 10**4, 10**5, 10**6, 10**7, 10**8)
QUICK_SIZES = (10**3,)


def _env(extra: dict[str, str] | None = None) -> dict[str, str]:
    path = str(SRC) + os.pathsep + os.environ.get("PYTHONPATH", "")
    return {**os.environ, "PYTHONPATH": path, **(extra or {})}


def load() -> float:
    try:
        return os.getloadavg()[0]
    except OSError:
        return math.nan


def timed(
    cmd: list[str], timeout: float | None = None, env: dict[str, str] | None = None
) -> dict[str, Any]:
    """Wall time, peak RSS and exit code of one process running ``cmd`` (``env``: extra
    environment variables)."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=_env(env), cwd=REPO
    )
    deadline = None if timeout is None else t0 + timeout
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            break
        if deadline is not None and time.perf_counter() > deadline:
            proc.kill()
            pid, status, usage = os.wait4(proc.pid, 0)
            return {"seconds": math.inf, "peak_rss": 0, "code": "timeout"}
        time.sleep(0.002)
    seconds = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    err = proc.stderr.read().decode(errors="replace").strip().splitlines() if proc.stderr else []
    scale = 1 if sys.platform == "darwin" else 1024
    return {
        "seconds": seconds,
        "peak_rss": usage.ru_maxrss * scale,
        "code": proc.returncode,
        "stderr": err[-1] if err else "",
    }


def startup(rounds: int = 7, warm: bool = True) -> dict[str, Any]:
    """Paired, interleaved whole-process times of the start-up commands."""
    names = list(STARTUP_COMMANDS)
    # as an installed package has them: without byte code (PYTHONDONTWRITEBYTECODE, a
    # fresh checkout) every run would compile crashrecon's sources, and numpy's not
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(SRC / "crashrecon")], check=True)
    for name in names if warm else ():  # warm the OS file cache once, untimed
        timed(STARTUP_COMMANDS[name])
    times: dict[str, list[float]] = {n: [] for n in names}
    load_start = load()
    for r in range(rounds):
        for k in range(len(names)):
            name = names[(r + k) % len(names)]
            out = timed(STARTUP_COMMANDS[name])
            if out["code"] != 0:
                raise RuntimeError(f"{name}: exit {out['code']}: {out['stderr']}")
            times[name].append(out["seconds"])
    load_end = load()
    ref = names[0]
    rows = []
    for name in names:
        best, median = min(times[name]), statistics.median(times[name])
        rows.append(
            {
                "command": name,
                "best_s": best,
                "median_s": median,
                "best_ratio": best / min(times[ref]),
                "median_ratio": median / statistics.median(times[ref]),
                "all_s": times[name],
            }
        )
    return {"rounds": rounds, "load_start": load_start, "load_end": load_end, "rows": rows}


def mc_case_file(folder: Path) -> Path:
    """The §9 + §12 case of benchmarks/run.py (15 inputs drawn) as a file."""
    sys.path.insert(0, str(HERE))
    import run as bench

    path = folder / "mc-s9-s12.yaml"
    path.write_text(bench.BUILTIN_MC_CASE, encoding="utf-8")
    return path


def cli_mc(
    case: Path,
    n: int,
    folder: Path,
    workers: int = 1,
    timeout=None,
    threads: int | None = None,
) -> dict[str, Any]:
    """``crashrecon solve CASE --samples n --json …``: the whole CLI path (``threads``:
    the process's CRASHRECON_THREADS, else its default)."""
    tag = f"{workers}" if threads is None else f"{workers}-t{threads}"
    out = folder / f"mc-{n}-{tag}.json"
    out.unlink(missing_ok=True)
    cmd = [*CLI, "solve", str(case), "--samples", str(n), "--seed", "1", "--quiet"]
    cmd += ["--json", str(out), "--workers", str(workers)]
    env = None if threads is None else {"CRASHRECON_THREADS": str(threads)}
    res = timed(cmd, timeout, env)
    res.update(n=n, workers=workers, threads=threads, load=load(), json=out)
    if res["code"] != 0 and res["code"] != 3:  # 3: a check failed, the output is still written
        raise RuntimeError(f"N={n}: exit {res['code']}: {res.get('stderr', '')}")
    return res


def fit(points: list[dict[str, Any]], key: str, n_min: int = 10**4) -> float | None:
    """Least-squares exponent p of ``key ∝ N^p`` over the points with N ≥ n_min."""
    pts = [(math.log(p["n"]), math.log(p[key])) for p in points if p["n"] >= n_min and p[key] > 0]
    if len(pts) < 2:
        return None
    mx = sum(x for x, _ in pts) / len(pts)
    my = sum(y for _, y in pts) / len(pts)
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    return sum((x - mx) * (y - my) for x, y in pts) / sxx if sxx else None


def scaling(sizes=SCALING_SIZES, max_seconds: float = 1800.0) -> dict[str, Any]:
    """Time and peak memory of the CLI Monte Carlo from 10³ to 10⁸ samples."""
    points: list[dict[str, Any]] = []
    skipped: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="crashrecon-bench-") as tmp:
        folder = Path(tmp)
        case = mc_case_file(folder)
        for n in sizes:
            if len(points) >= 2:
                # extrapolate from the last two points (linear beyond 10⁵ samples)
                a, b = points[-2], points[-1]
                p = math.log(b["seconds"] / a["seconds"]) / math.log(b["n"] / a["n"])
                estimate = b["seconds"] * (n / b["n"]) ** max(p, 1.0)
                if estimate > max_seconds:
                    skipped.append({"n": n, "estimated_seconds": estimate})
                    continue
            try:
                points.append(cli_mc(case, n, folder, timeout=max(2 * max_seconds, 60)))
            except RuntimeError as exc:  # e.g. the CLI refuses N for the memory it has
                skipped.append({"n": n, "error": str(exc)})
                break
    return {
        "points": points,
        "skipped": skipped,
        "time_exponent": fit(points, "seconds"),
        # beyond the fixed costs (imports, the nominal solve, the sensitivity study)
        "time_exponent_large": fit(points, "seconds", n_min=10**6),
        "memory_exponent": fit(points, "peak_rss", n_min=10**6),
    }


#: The --workers comparison's runs: (label, --workers, CRASHRECON_THREADS or None).
WORKER_RUNS = (
    ("one worker on one core (--workers 1, CRASHRECON_THREADS=1)", 1, 1),
    ("one worker, the default (--workers 1: one process, the core's 2 threads)", 1, None),
    ("--workers 2 (two worker processes of one thread each)", 2, None),
)


def workers(n: int = 10**7, rounds: int = 1, max_seconds: float = 1800.0) -> dict[str, Any]:
    """The runs of :data:`WORKER_RUNS` at ``n``, interleaved; whether their JSON agree.

    The target (issue 15: ``--workers 2`` ≥ 1.6× one worker on 2 cores) is judged
    against one worker on one core: the default one-process run already uses both
    cores with its threads, and is printed beside it.
    """
    runs: list[list[dict[str, Any]]] = [[] for _ in WORKER_RUNS]
    with tempfile.TemporaryDirectory(prefix="crashrecon-bench-") as tmp:
        folder = Path(tmp)
        case = mc_case_file(folder)
        order = list(range(len(WORKER_RUNS)))
        for r in range(rounds):
            for k in order if r % 2 == 0 else order[::-1]:
                _, w, t = WORKER_RUNS[k]
                runs[k].append(cli_mc(case, n, folder, workers=w, timeout=max_seconds, threads=t))
        docs = [json.loads(rs[-1]["json"].read_text()) for rs in runs]
        same = (
            all(d["monte_carlo"] == docs[0]["monte_carlo"] for d in docs)
            if all("monte_carlo" in d for d in docs)
            else None
        )
    for rs in runs:
        for r in rs:
            r["json"] = str(r["json"])
    best = [min(r["seconds"] for r in rs) for rs in runs]
    return {
        "n": n,
        "labels": [label for label, _, _ in WORKER_RUNS],
        "runs": runs,
        "speedup": best[0] / best[2],
        "speedup_over_default": best[1] / best[2],
        "identical_statistics": same,
        "cpus": os.cpu_count(),
    }


def _fmt_bytes(b: float) -> str:
    return f"{b / 2**30:.2f} GiB" if b >= 2**30 else f"{b / 2**20:.0f} MiB"


def print_startup(res: dict[str, Any]) -> None:
    print(
        f"start-up: {res['rounds']} paired, interleaved rounds; load average "
        f"{res['load_start']:.2f} → {res['load_end']:.2f} on {os.cpu_count()} CPUs"
    )
    for row in res["rows"]:
        ok = (
            ""
            if row is res["rows"][0] or any(r in row["command"] for r in STARTUP_REFERENCES)
            else ("  met" if row["best_ratio"] <= STARTUP_TARGET else "  NOT met")
        )
        print(
            f"  {row['command']:<48} best {row['best_s']:.3f} s ({row['best_ratio']:.2f}×)  "
            f"median {row['median_s']:.3f} s ({row['median_ratio']:.2f}×){ok}"
        )


def print_scaling(res: dict[str, Any]) -> None:
    print("CLI Monte Carlo (solve CASE --samples N --json), §9 + §12 case, one worker:")
    for p in res["points"]:
        print(
            f"  N = {p['n']:>11,}  {p['seconds']:9.2f} s  peak {_fmt_bytes(p['peak_rss']):>9}"
            f"  (load {p['load']:.1f})"
        )
    for s in res["skipped"]:
        print(
            f"  N = {s['n']:>11,}  skipped: would take ~{s['estimated_seconds'] / 60:.0f} min "
            "(extrapolated from the two largest N run)"
        )
    te, tl, me = res["time_exponent"], res["time_exponent_large"], res["memory_exponent"]
    print(
        f"  fitted exponents: time ∝ N^{te:.2f} (N ≥ 10⁴)" if te is not None else "  no fit",
        f", N^{tl:.2f} (N ≥ 10⁶)" if tl is not None else "",
        f"; peak memory ∝ N^{me:.2f} (N ≥ 10⁶)" if me is not None else "",
    )


def print_workers(res: dict[str, Any]) -> None:
    print(f"--workers at N = {res['n']:,} on {res['cpus']} CPUs (§9 + §12 case, whole CLI):")
    for label, rs in zip(res["labels"], res["runs"], strict=True):
        times = ", ".join(
            f"{r['seconds']:.1f} s (peak {_fmt_bytes(r['peak_rss'])}, load {r['load']:.1f})"
            for r in rs
        )
        print(f"  {label}: {times}")
    ok = "met" if res["speedup"] >= WORKERS_TARGET else "NOT met"
    print(
        f"  --workers 2 is {res['speedup']:.2f}× one worker on one core (target ≥ "
        f"{WORKERS_TARGET:g}× on an idle 2-core machine: {ok}); "
        f"{res['speedup_over_default']:.2f}× the default one-process run; "
        f"statistics identical: {res['identical_statistics']}"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--startup", action="store_true", help="only the start-up part")
    parser.add_argument("--scaling", action="store_true", help="only the scaling table")
    parser.add_argument("--workers", action="store_true", help="only --workers 1 vs 2")
    parser.add_argument("--max-seconds", type=float, default=1800.0)
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--json", metavar="PATH")
    args = parser.parse_args(argv)
    every = not (args.startup or args.scaling or args.workers)
    data: dict[str, Any] = {}
    if args.startup or every:
        data["startup"] = startup(3 if args.quick else args.rounds)
        print_startup(data["startup"])
    if args.scaling or every:
        sizes = QUICK_SIZES if args.quick else SCALING_SIZES
        data["scaling"] = scaling(sizes, args.max_seconds)
        print_scaling(data["scaling"])
    if (args.workers or every) and not args.quick:
        data["workers"] = workers(max_seconds=args.max_seconds)
        print_workers(data["workers"])
    if args.json:
        Path(args.json).write_text(json.dumps(data, indent=2, default=str), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
