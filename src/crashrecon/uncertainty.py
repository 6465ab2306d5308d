"""Uncertainty of every analysis: Monte Carlo and sensitivity.

Any case-file input may be a distribution (:mod:`crashrecon.distributions`);
correlated inputs are coupled through a Gaussian copula with the case's
``correlations:``. :func:`run_monte_carlo` draws ``N`` samples and calls each
analysis **once per chunk with arrays** — the same vectorised core as a single
solve, no Python loop over samples. Samples for which an analysis has no
solution (its core raises a :class:`~crashrecon.errors.CrashReconError`) are
found by bisection of the chunk, counted per reason and reported, never
silently dropped. Chunks draw from independent streams spawned from one seed
(:class:`numpy.random.SeedSequence`), so the result depends only on the seed
and the chunk size, not on how many workers ran the chunks, or where.

Each chunk is reduced as it arrives (:class:`_Tracker`): every output's
mean, standard deviation and 5/50/95 % percentiles are accumulated exactly
(:class:`_Stream`: the same numbers as numpy on all samples at once), and the
samples themselves are kept only for the outputs a case names (all of them
while they fit in ``KEEP_BUDGET``). A run of 10⁶ samples therefore holds its
inputs, the named outputs and the chunks in flight, not 10⁶ values of every
one of ~100 outputs.

Sensitivity: one-at-a-time elasticities ``∂ln y/∂ln x`` and swings of each
output between an input's 5 % and 95 % quantiles (the tornado chart), and the
global first-order and total Sobol indices (Saltelli sampling with the Jansen
estimators; Saltelli et al. 2010, *Comput. Phys. Commun.* 181, 259–270),
computed with numpy: SALib would add pandas and multiprocess for two
estimators of a dozen lines.

References
----------
Brach, Brach & Mason, *Vehicle Accident Analysis and Reconstruction Methods*,
3rd ed., ch. on uncertainty (differential, finite difference, Monte Carlo).
"""

from __future__ import annotations

import copy
import dataclasses
import math
import re
from collections import Counter
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from crashrecon._mc_stream import (  # noqa: F401 - OutputStats, circular_spread are public here
    _PILOT,
    _QUANTILES,
    NARROW_AT,
    WINDOW_SIGMAS,
    DrawMasks,
    OutputStats,
    _all_stats,
    _brackets,
    _DrawMask,
    _merge_into,
    _Partial,
    _Plan,
    _reduce_with,
    _Stream,
    _unwrap,
    _WindowMissError,
    circular_spread,
    stats_dict,
)
from crashrecon.case import Case, analysis_type, map_inputs, nominal_case, uncertain_inputs
from crashrecon.core._threads import block_map
from crashrecon.distributions import Distribution
from crashrecon.errors import CaseFileError, CrashReconError, InputError
from crashrecon.export import output_samples
from crashrecon.output import AnalysisOutput, Value

__all__ = [
    "MonteCarloResult",
    "OutputStats",
    "Sensitivity",
    "run_monte_carlo",
    "sample_inputs",
    "sensitivity_oat",
    "sobol_indices",
]

DEFAULT_CHUNK = 131_072  # 2¹⁷: the arrays of a chunk stay in the CPU caches


# ---------------------------------------------------------------------------
# Sampling


def correlation_matrix(case: Case, paths: Sequence[str]) -> np.ndarray:
    """Correlation matrix of the uncertain inputs ``paths`` (identity + case's ``correlations``)."""
    index = {p: i for i, p in enumerate(paths)}
    r = np.eye(len(paths))
    for c in case.correlations:
        i, j = index[c.inputs[0]], index[c.inputs[1]]
        r[i, j] = r[j, i] = c.coefficient
    return r


def _cholesky(r: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.cholesky(r)
    except np.linalg.LinAlgError:
        raise CaseFileError(
            "the correlation coefficients are inconsistent (the matrix is not positive definite); "
            "lower some of them",
            location="correlations",
        ) from None


def sample_inputs(case: Case, n: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Draw ``n`` samples of every uncertain input (SI).

    Inputs named in ``correlations:`` are coupled by a Gaussian copula
    (standard normals times the Cholesky factor, mapped through each
    marginal's quantile function); the others are drawn independently with
    NumPy's own samplers, which is several times faster for 10⁶ samples.
    """
    dists = uncertain_inputs(case)
    paths = list(dists)
    if not paths:
        return {}
    coupled = [p for p in paths if any(p in c.inputs for c in case.correlations)]
    out: dict[str, np.ndarray] = {}
    if coupled:
        r = correlation_matrix(case, coupled)
        # rows are inputs so that each marginal transforms a contiguous array
        z = _cholesky(r) @ rng.standard_normal((len(coupled), n))
        out.update({p: dists[p].from_standard_normal(z[j]) for j, p in enumerate(coupled)})
    for p in paths:
        if p not in out:
            out[p] = dists[p].sample(rng, n)
    return {p: out[p] for p in paths}


def substitute(case: Case, values: dict[str, Any]) -> Case:
    """``case`` with the inputs at ``values``' paths replaced (arrays or floats); the
    remaining distributions take their nominal value."""

    def sub(path: str, x: Any) -> Any:
        if path in values:
            return values[path]
        return x.nominal if isinstance(x, Distribution) else x

    return map_inputs(case, sub)


# ---------------------------------------------------------------------------
# Running one analysis on arrays, with invalid samples isolated


#: a number that stands alone (not the 2 of "car2"): what differs between chunks
_MEASURED = re.compile(r"(?<![\w.])[-+]?\d+(?:\.\d*)?(?:e[-+]?\d+)?")


def _reason_key(exc: CrashReconError) -> tuple[Any, ...]:
    """What groups the samples an error sets aside: its class and the ``field`` and
    ``check`` it was made with (an error without either is its own group)."""
    if exc.field is not None or exc.check is not None:
        return (type(exc).__name__, exc.field, exc.check)
    return (type(exc).__name__, str(exc))


def _reason_text(exc: CrashReconError) -> str:
    """How a group of set-aside samples is described (its first error's words)."""
    if isinstance(exc, InputError):
        tail = exc.reason if exc.reason is not None else f"outside {exc.valid}"
        return f"{exc.field}: {tail}"
    return str(exc)


class _Reasons:
    """Samples set aside, counted by :func:`_reason_key`, each group described by
    the error of its earliest sample (by chunk, then by position)."""

    def __init__(self) -> None:
        self.counts: Counter = Counter()
        self.texts: dict[tuple[Any, ...], tuple[int, str]] = {}

    def add(self, exc: CrashReconError, n: int, order: int = 0) -> None:
        key = _reason_key(exc)
        self.counts[key] += n
        here = (order, _reason_text(exc))
        self.texts[key] = min(self.texts.get(key, here), here)

    def add_text(self, text: str, n: int, order: int = 0) -> None:
        """Count ``n`` samples set aside for a reason that is no error (``text``)."""
        key = ("", text)
        self.counts[key] += n
        here = (order, text)
        self.texts[key] = min(self.texts.get(key, here), here)

    def update(self, other: _Reasons, order: int | None = None) -> None:
        """Add ``other``'s counts; ``order`` (a chunk's index) replaces its orders."""
        for key, n in other.counts.items():
            self.counts[key] += n
            theirs = other.texts[key]
            here = theirs if order is None else (order, theirs[1])
            self.texts[key] = min(self.texts.get(key, here), here)

    def total(self) -> int:
        return int(sum(self.counts.values()))

    def most_common(self) -> tuple[tuple[str, int], ...]:
        return tuple((self.texts[k][1], n) for k, n in self.counts.most_common())


def _take(values: dict[str, np.ndarray], idx: np.ndarray) -> dict[str, np.ndarray]:
    n = next(iter(values.values())).shape[0] if values else 0
    if idx.size == n and (n == 0 or (idx[0] == 0 and idx[-1] == n - 1)):
        return values  # idx is arange(n): every sample, no copy
    return {k: v[idx] for k, v in values.items()}


def _strip_figures(out: AnalysisOutput) -> AnalysisOutput:
    return dataclasses.replace(out, figures=())


def _sample_mask(mask: Any, n: int) -> np.ndarray | None:
    """The error's element mask reduced to one flag per sample, if it has the sample axis."""
    if mask is None:
        return None
    m = np.asarray(mask, dtype=bool)
    if m.ndim == 0:
        return np.full(n, bool(m))
    if m.shape[0] != n:
        return None
    return m.reshape(n, -1).any(axis=1)


def _run_vectorised(
    case: Case, name: str, values: dict[str, np.ndarray], idx: np.ndarray
) -> tuple[list[tuple[np.ndarray, AnalysisOutput]], _Reasons]:
    """Run analysis ``name`` on the samples ``idx``, setting aside those it cannot solve.

    An error that marks its offending elements (``mask``) removes exactly
    those samples (one retry per distinct check); any other error is narrowed
    down by bisection of the batch.
    """
    spec = next(a for a in case.analyses if a.name == name)
    kind = analysis_type(spec.type)
    reasons = _Reasons()
    if kind.adapter is not None:
        # (a) once on the nominal case, then (b) alone on the drawn arrays
        nominal = nominal_case(case)
        x0 = kind.adapter.inputs(next(a for a in nominal.analyses if a.name == name), nominal)
        kind.adapter.check_uncertain(spec, x0, set(values))

        def solve(samples: dict[str, np.ndarray]) -> AnalysisOutput:
            x = x0.with_samples(samples)
            result = kind.adapter.compute(x)
            checks = _draw_checks(kind.adapter, spec, nominal, x, result)
            return AnalysisOutput(
                name=name, type=spec.type, title=spec.title, result=result, checks=checks
            )
    else:
        # a plug-in registered as a plain run(spec, case): nothing to run on arrays
        raise CaseFileError(
            f"analysis type {spec.type!r} cannot run in Monte Carlo: it is registered as a "
            "plain function, not as a three-step crashrecon.adapter.Adapter "
            "(docs/dev/analysis-plugins.md)",
            location=f"analyses.{name}",
        )

    while idx.size:
        try:
            return [(idx, solve(_take(values, idx)))], reasons
        except CrashReconError as exc:
            bad = _sample_mask(exc.mask, idx.size) if idx.size > 1 else None
            if bad is not None and bad.any():
                reasons.add(exc, int(bad.sum()), int(idx[np.argmax(bad)]))
                idx = idx[~bad]
                continue
            if idx.size == 1:
                reasons.add(exc, 1, int(idx[0]))
                return [], reasons
            half = idx.size // 2
            a, ca = _run_vectorised(case, name, values, idx[:half])
            b, cb = _run_vectorised(case, name, values, idx[half:])
            reasons.update(ca)
            reasons.update(cb)
            return a + b, reasons
    return [], reasons


def _draw_checks(adapter: Any, spec: Any, case: Case, x: Any, result: Any) -> tuple:
    """The checks of a three-step analysis over drawn arrays (:meth:`Adapter.checks`,
    not its presentation), so that each check's failures are counted draw by draw;
    none if the adapter does not state them apart or they do not take arrays (the
    nominal case's checks are then judged)."""
    try:
        checks = adapter.checks(spec, case, x, result)
    except (CrashReconError, TypeError, ValueError):
        return ()
    if checks is None:
        return ()
    # only the verdicts: the sides' arrays would be summarised as outputs of their own
    return tuple(
        dataclasses.replace(c, measured=None, expected=None, residual=False) for c in checks
    )


#: Samples of every output are kept while they take at most this many bytes
#: (``keep_samples="auto"``); beyond, only those of the outputs a case names.
KEEP_BUDGET = 64 * 2**20


def _is_per_sample(x: Any, n: int) -> bool:
    return isinstance(x, np.ndarray) and x.ndim >= 1 and x.shape[0] == n


def _declared_kinds(obj: Any, prefix: str, out: dict[str, str | None] | None = None):
    """Kinds that result classes declare for their fields (``Result.field_kinds``)."""
    out = {} if out is None else out
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        declared = getattr(type(obj), "field_kinds", {})
        for f in dataclasses.fields(obj):
            if f.name in declared:
                out[f"{prefix}.{f.name}"] = declared[f.name]
            _declared_kinds(getattr(obj, f.name), f"{prefix}.{f.name}", out)
    elif isinstance(obj, dict):
        value_kind = getattr(obj, "value_kind", None)  # a ResultMap's
        for k, v in obj.items():
            if value_kind is not None and isinstance(v, (np.ndarray, float)):
                out[f"{prefix}.{k}"] = value_kind
            _declared_kinds(v, f"{prefix}.{k}", out)
    elif isinstance(obj, (tuple, list)):
        for i, v in enumerate(obj):
            _declared_kinds(v, f"{prefix}.{i}", out)
    return out


def _walk_arrays(
    obj: Any,
    prefix: str,
    found: dict[int, tuple[np.ndarray, str, tuple]],
    n: int,
    access: tuple = (),
):
    """Per-sample arrays in an output's result tree: their first path and how to
    reach them (``access``: attribute names, keys and indices from the root)."""
    if isinstance(obj, np.ndarray):
        if _is_per_sample(obj, n):
            found.setdefault(id(obj), (obj, prefix, access))
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for f in dataclasses.fields(obj):
            if f.init and not f.metadata.get("not_an_output"):  # e.g. a check's verdict per draw
                step = ("a", f.name)
                _walk_arrays(getattr(obj, f.name), f"{prefix}.{f.name}", found, n, (*access, step))
    elif isinstance(obj, dict):
        for k, v in obj.items():
            _walk_arrays(v, f"{prefix}.{k}", found, n, (*access, ("i", k)))
    elif isinstance(obj, (tuple, list)):
        for i, v in enumerate(obj):
            _walk_arrays(v, f"{prefix}.{i}", found, n, (*access, ("i", i)))


def _reach(obj: Any, access: tuple) -> Any:
    for how, key in access:
        obj = getattr(obj, key) if how == "a" else obj[key]
    return obj


def _all_passed(flags: Iterable[bool | None]) -> bool | None:
    """A check over all chunks: failed if it failed in any, informative if informative."""
    flags = list(flags)
    if any(f is None for f in flags):
        return None
    return all(flags)


@dataclass(frozen=True)
class _Entry:
    """One per-sample array of an analysis's output: where it is and how it is reduced."""

    key: str  # its first path in the result
    access: tuple
    trailing: tuple[int, ...]  # shape of one sample's value
    summarise: bool  # a 1-D numeric array: statistics
    keep: bool  # its samples are kept


@dataclass(frozen=True)
class _AnalysisPlan:
    """What a worker needs to reduce an analysis's pieces (picklable, small)."""

    name: str
    entries: tuple[_Entry, ...]
    plans: dict[str, _Plan | None]


def _arrays_of(plan: _AnalysisPlan, out: AnalysisOutput, n: int):
    """``(entry, array)`` of every per-sample array of ``out`` (constants broadcast)."""
    for e in plan.entries:
        try:
            v = _reach(out.result, e.access)
        except (AttributeError, KeyError, IndexError, TypeError):
            raise CrashReconError(f"{plan.name}: changes shape between chunks") from None
        if not _is_per_sample(v, n):
            if np.ndim(v) == 0 or np.shape(v) == e.trailing:
                v = np.broadcast_to(v, (n, *e.trailing))  # constant in this piece
            else:
                raise CrashReconError(f"{plan.name}: changes shape between chunks")
        yield e, v


@dataclass
class _Reduced:
    """One chunk of one analysis, reduced: what the main process merges."""

    count: int
    partials: dict[str, Any]  # key -> _Partial, or the values (no plan yet)
    kept: dict[str, np.ndarray]
    passed: list[
        tuple[tuple[bool | None, int, int | None], ...]
    ]  # per check: verdict, draws, failed
    warnings: list[tuple[int, str]]


def _reduce_pieces(
    plan: _AnalysisPlan, pieces: list[tuple[np.ndarray, AnalysisOutput]], memo: dict
) -> _Reduced:
    """Reduce the valid pieces of one chunk (in a worker or in the main process alike).

    ``memo`` maps (array identity, plan) to its partial: an input echoed as an
    output (the same array) is reduced once."""
    count = 0
    partials: dict[str, list] = {}
    kept: dict[str, list[np.ndarray]] = {}
    passed, warnings = [], []
    todo: list[tuple[Any, tuple[int, Any], np.ndarray]] = []  # (key, memo key, array)
    for idx, out in pieces:
        n = int(idx.size)
        for e, arr in _arrays_of(plan, out, n):
            if e.keep:
                kept.setdefault(e.key, []).append(arr)
            if e.summarise:
                todo.append((e.key, (id(arr), plan.plans.get(e.key)), arr))
        # each check's verdict and, per draw, how many of the piece's draws it failed
        passed.append(tuple((c.passed, n, _DrawCount.failed_in(c, n)) for c in out.checks))
        warnings += list(enumerate(out.warnings))
        count += n
    # the outputs are reduced independently (the kernel releases the GIL): on the
    # core's threads, each partial the same whichever thread makes it
    fresh = list({mk: arr for _, mk, arr in todo if mk not in memo}.items())
    done = block_map(lambda i: _reduce_with(fresh[i][0][1], fresh[i][1]), len(fresh))
    for (mk, arr), entry in zip(fresh, done, strict=True):
        ok, value = entry  # type: ignore[misc]
        if not ok:
            raise value
        memo[mk] = (arr, value)  # arr held: its id stays its own
    for key, mk, _ in todo:
        partials.setdefault(key, []).append(memo[mk][1])
    merged: dict[str, Any] = {}
    for key, parts in partials.items():
        if len(parts) == 1:
            merged[key] = parts[0]
        elif all(isinstance(p, _Partial) for p in parts):
            acc = _Partial()
            for p in parts:
                _merge_into(acc, p)
            merged[key] = acc
        else:  # no plan yet: the values of the pieces, in order
            merged[key] = np.concatenate(
                [p if isinstance(p, np.ndarray) else np.full(p.nonfinite, np.nan) for p in parts]
            )
    kept_arrays = {k: (v[0] if len(v) == 1 else np.concatenate(v)) for k, v in kept.items()}
    return _Reduced(count, merged, kept_arrays, passed, warnings)


def _stat_kind(arr: np.ndarray, path: str, declared) -> str:
    """The kind an output's statistics are shown in: a yes/no array is a ``flag``
    (a share of the draws, never mean ± sd); else the kind its result class declares
    (``field_kinds``, a ``ResultMap``'s ``value_kind``) or the one its name implies;
    ``"si"`` only if neither says (the presentation is never consulted)."""
    from crashrecon.units import kind_from_name

    if arr.dtype == bool:
        return "flag"
    leaf = path.rpartition(".")[2]
    return declared.get(path) or kind_from_name(leaf) or "si"


class _DrawCount:
    """How many draws a check saw and in how many it failed, chunk by chunk.

    A check that states its criterion per draw (:attr:`Check.passed_in_draws`)
    is counted draw by draw; one that states a single pass/fail for a piece of
    draws is counted only when it passed there (every draw held), else the
    number of failed draws is not known (``failed = None``).
    """

    def __init__(self) -> None:
        self.draws = 0
        self.failed: int | None = 0

    def add(self, check: Any, n: int) -> None:
        self.add_counts(n, self.failed_in(check, n))

    def add_counts(self, n: int, failed: int | None) -> None:
        """Add a piece of ``n`` draws of which ``failed`` failed (None: not known)."""
        self.draws += n
        self.failed = None if failed is None or self.failed is None else self.failed + failed

    @staticmethod
    def failed_in(check: Any, n: int) -> int | None:
        """The draws of a piece of ``n`` in which ``check`` failed (None: not known)."""
        per_draw = check.passed_in_draws
        if check.over_draws == "distribution":
            failed = 0 if check.passed is not False else None  # a test of the draws, not each
        elif per_draw is not None and per_draw.shape == (n,):
            failed = int(n - np.count_nonzero(per_draw))
        elif check.passed is False:
            failed = n if n == 1 else None
        else:
            failed = 0  # held in every draw (or an informative comparison)
        return failed

    def apply(self, check: Any) -> Any:
        """``check`` with the draws counted (not yet the verdict: :mod:`crashrecon.verdict`)."""
        if check.passed is None:
            return dataclasses.replace(check, passed_in_draws=None, draws=self.draws)
        return dataclasses.replace(
            check, passed_in_draws=None, draws=self.draws, failed_draws=self.failed
        )


class _Tracker:
    """The valid samples of one analysis, reduced chunk by chunk as they arrive.

    The first piece solved fixes the structure (result tree, tables, checks)
    and the :class:`_AnalysisPlan`: every per-sample numeric 1-D array gets a
    :class:`_Stream` (exact statistics, no samples kept); the arrays of the
    outputs to keep (all of them while they fit in ``KEEP_BUDGET``, else those
    the case names) are copied into one array for all samples at their
    chunk's offset. Later chunks are reduced with the plan — in the workers
    when there are several — and merged here: memory holds the kept samples
    and the chunks in flight, not every output of every sample, and the result
    is in chunk order whatever order the chunks finish in.
    """

    def __init__(self, name: str, capacity: int, keep: str, wanted: set[str]) -> None:
        self.name = name
        self.capacity = capacity
        self.keep_mode = keep
        self.wanted = wanted
        self.template: AnalysisOutput | None = None
        self.n_template = 0
        self.entries: tuple[_Entry, ...] = ()
        self.ids: dict[int, str] = {}  # template array identity -> key
        self.paths: dict[str, str] = {}
        self.kinds: dict[str, str] = {}
        self.streams: dict[str, _Stream] = {}
        self.raw: dict[str, list[tuple[int, np.ndarray]]] = {}  # no plan yet: (chunk, values)
        self.slots: dict[str, np.ndarray] = {}
        self.segments: dict[int, tuple[int, int]] = {}  # chunk -> (offset, count)
        self.passed: list[list[bool | None]] = []
        self.draw_counts: list[_DrawCount] = []  # per check: draws seen, draws failed
        # pattern (numbers masked) -> (chunk, position, text) of its earliest chunk
        self.warnings: dict[str, tuple[int, int, str]] = {}

    def _setup(self, out: AnalysisOutput, n: int) -> None:
        self.template, self.n_template = out, n
        found: dict[int, tuple[np.ndarray, str, tuple]] = {}
        _walk_arrays(out.result, self.name, found, n)
        declared = _declared_kinds(out.result, self.name)
        per_sample_bytes = sum(a[0].nbytes // max(n, 1) for a in found.values())
        keep_all = self.keep_mode == "all" or (
            self.keep_mode == "auto" and per_sample_bytes * self.capacity <= KEEP_BUDGET
        )
        entries = []
        for k, (arr, path, access) in found.items():
            self.ids[k] = path
            self.paths[path] = path
            summarise = False
            if not (path in declared and declared[path] is None):  # else not a quantity
                kind = _stat_kind(arr, path, declared)
                self.kinds[path] = kind
                if arr.ndim == 1 and arr.dtype.kind in "fiub":
                    self.streams[path] = _Stream(kind, total=self.capacity)
                    summarise = True
            keep = keep_all or path in self.wanted
            if keep:
                self.slots[path] = np.empty((self.capacity, *arr.shape[1:]), dtype=arr.dtype)
            entries.append(_Entry(path, access, arr.shape[1:], summarise, keep))
        self.entries = tuple(entries)

    def plan(self) -> _AnalysisPlan | None:
        """The plan the next chunks are reduced with (None before the first piece)."""
        if self.template is None:
            return None
        return _AnalysisPlan(self.name, self.entries, {k: s.plan for k, s in self.streams.items()})

    def add(self, chunk: int, offset: int, pieces: list[tuple[np.ndarray, AnalysisOutput]]):
        """Reduce here and take the valid pieces of chunk ``chunk`` (samples from ``offset``)."""
        if self.template is None:
            if not pieces:
                self.segments[chunk] = (offset, 0)
                return
            idx, out = pieces[0]
            self._setup(out, int(idx.size))
            first = dict(_arrays_of(self.plan(), out, int(idx.size)))
            # the first piece is the pilot: each stream's start is its own (threads)
            pilots = [(self.streams[e.key], arr) for e, arr in first.items() if e.summarise]
            for entry in block_map(lambda i: pilots[i][0].start(pilots[i][1]), len(pilots)):
                ok, value = entry  # type: ignore[misc]
                if not ok:
                    raise value
        self.merge(chunk, offset, _reduce_pieces(self.plan(), pieces, {}))

    def merge(self, chunk: int, offset: int, red: _Reduced) -> None:
        """Merge chunk ``chunk``, reduced (here or in a worker) with an earlier plan."""
        for key, arr in red.kept.items():
            self.slots[key][offset : offset + red.count] = arr
        for key, part in red.partials.items():
            stream = self.streams[key]
            if isinstance(part, np.ndarray):
                self.raw.setdefault(key, []).append((chunk, part))
            elif stream.plan is None:  # reduced before any finite value was seen
                stream.part.nonfinite += part.nonfinite
            else:
                stream.merge(part)
        for flags in red.passed:
            for i, (flag, n, failed) in enumerate(flags):
                if i >= len(self.passed):
                    self.passed.append([])
                    self.draw_counts.append(_DrawCount())
                self.passed[i].append(flag)
                self.draw_counts[i].add_counts(n, failed)
        for j, w in red.warnings:
            # the same warning with each chunk's own numbers is said once, as the
            # earliest chunk says it (whatever order the chunks finish in)
            key, here = _MEASURED.sub("#", w), (chunk, j, w)
            self.warnings[key] = min(self.warnings.get(key, here), here)
        self.segments[chunk] = (offset, red.count)

    def _compact(self) -> int:
        """Move the chunks' kept samples together, in chunk order; their number."""
        dst = 0
        for chunk in sorted(self.segments):
            off, count = self.segments[chunk]
            if off != dst:
                for slot in self.slots.values():
                    slot[dst : dst + count] = slot[off : off + count]
            dst += count
        return dst

    def finish(self) -> tuple[AnalysisOutput | None, dict[str, OutputStats]]:
        """The output over all valid samples and the statistics of its arrays.

        Result fields hold their samples where kept, else their
        :class:`OutputStats`; table and check cells hold the statistics."""
        if self.template is None:
            return None, {}
        for key, pieces in self.raw.items():  # outputs first finite after the pilot
            stream = self.streams[key]
            for _, values in sorted(pieces, key=lambda p: p[0]):
                stream.add(values)
        total = self._compact()
        kept = {k: slot[:total] for k, slot in self.slots.items()}
        summaries = _all_stats(self.streams, kept)

        def rebuild(obj: Any, arrays: dict[str, Any], memo: dict[int, Any]) -> Any:
            if isinstance(obj, np.ndarray):
                key = self.ids.get(id(obj))
                if key in arrays:
                    return arrays[key]
                return None if _is_per_sample(obj, self.n_template) else obj
            if isinstance(obj, (str, bytes, int, float, bool, type(None))):
                return obj
            if id(obj) in memo:
                return memo[id(obj)]
            if isinstance(obj, Value):
                new: Any = Value(rebuild(obj.si, arrays, memo), obj.kind)
            elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
                # a copy, not a new instance: its validation (__post_init__) would refuse
                # the statistics that now stand where the samples were
                new = copy.copy(obj)
                for f in dataclasses.fields(obj):
                    object.__setattr__(new, f.name, rebuild(getattr(obj, f.name), arrays, memo))
            elif isinstance(obj, dict):
                # a dict subclass (ResultMap, a read-only map) keeps its class and kind
                new = copy.copy(obj)
                dict.clear(new)
                dict.update(new, {k: rebuild(v, arrays, memo) for k, v in obj.items()})
            elif isinstance(obj, tuple):
                new = tuple(rebuild(v, arrays, memo) for v in obj)
            elif isinstance(obj, list):
                new = [rebuild(v, arrays, memo) for v in obj]
            else:
                new = obj
            memo[id(obj)] = new
            return new

        tmpl = self.template
        result = rebuild(tmpl.result, {**summaries, **kept}, {})
        cells = rebuild((tmpl.tables, tmpl.checks), summaries, {})
        tables, checks = cells
        checks = tuple(
            self.draw_counts[i].apply(dataclasses.replace(c, passed=_all_passed(self.passed[i])))
            for i, c in enumerate(checks)
        )
        out = dataclasses.replace(
            tmpl,
            result=result,
            tables=tables,
            checks=checks,
            warnings=tuple(w for _, _, w in sorted(self.warnings.values())),
        )
        return out, summaries


def _samplewise(value: Any, n: int) -> np.ndarray:
    """Broadcast a result value to one entry per sample (scalars repeat)."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        return np.full(n, float(arr))
    return arr


# ---------------------------------------------------------------------------
# Results


@dataclass(frozen=True)
class InvalidCount:
    """Samples an analysis could not solve, by reason."""

    analysis: str
    count: int
    reasons: tuple[tuple[str, int], ...]


@dataclass(frozen=True)
class ProbabilityAnswer:
    """P(output > threshold) or P(output < threshold) over the valid samples.

    ``standard_error`` is the binomial ``sqrt(p(1 − p)/n)``.
    """

    output: str
    relation: str
    threshold: float
    kind: str
    probability: float
    standard_error: float
    n_valid: int
    n_invalid: int


@dataclass(frozen=True)
class Sensitivity:
    """One-at-a-time sensitivity of ``output`` to each uncertain input.

    ``elasticity[i]`` is ``∂ln y/∂ln x_i`` at the nominal point (central
    difference, ±1 %); ``low[i]``/``high[i]`` are the output with input ``i`` at
    its 5 % / 95 % quantile and the others nominal (the tornado chart);
    ``sobol_first``/``sobol_total`` the global indices where computed.
    """

    output: str
    kind: str
    nominal: float
    inputs: tuple[str, ...]
    elasticity: tuple[float, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]
    sobol_first: tuple[float, ...] | None = None
    sobol_total: tuple[float, ...] | None = None


@dataclass(frozen=True)
class MonteCarloResult:
    """Everything a Monte-Carlo run produced.

    Attributes
    ----------
    samples_requested, samples_done
        ``samples_done < samples_requested`` only if the run was interrupted.
    outputs
        Per analysis, its output over the valid samples: a result field holds its
        samples (an array) where they were kept (see ``keep_samples`` of
        :func:`run_monte_carlo`), else its :class:`OutputStats`; table and check
        cells hold the :class:`OutputStats` of what they show.
    valid
        Per analysis, a boolean mask over the samples done (a :class:`DrawMasks`:
        kept one bit a draw, each mask a new array when read).
    inputs
        The sampled inputs by path (SI), where kept (``keep_inputs`` of
        :func:`run_monte_carlo`); ``input_stats`` has their statistics always.
    stats, invalid, probabilities, sensitivity
        Summaries (see the classes).
    """

    samples_requested: int
    samples_done: int
    seed: int | None
    chunk_size: int
    interrupted: bool
    inputs: dict[str, np.ndarray] = field(repr=False)
    outputs: list[AnalysisOutput] = field(repr=False)
    valid: Mapping[str, np.ndarray] = field(repr=False)
    stats: tuple[OutputStats, ...]
    invalid: tuple[InvalidCount, ...]
    probabilities: tuple[ProbabilityAnswer, ...] = ()
    sensitivity: tuple[Sensitivity, ...] = ()
    warnings: tuple[str, ...] = ()
    input_kinds: dict[str, str] = field(default_factory=dict)
    input_stats: dict[str, OutputStats] = field(default_factory=dict)

    def samples_of(self, path: str) -> np.ndarray:
        """The valid samples of an output ``<analysis>.<result field>`` (SI)."""
        return output_samples(self.outputs, path)

    def to_dict(self) -> dict[str, Any]:
        from crashrecon.core._result import to_builtin

        return {
            "samples_requested": self.samples_requested,
            "samples_done": self.samples_done,
            "seed": self.seed,
            "chunk_size": self.chunk_size,
            "interrupted": self.interrupted,
            "inputs": {p: to_builtin(s) for p, s in self.input_stats.items()},
            "stats": [stats_dict(s) for s in self.stats],
            "invalid": [to_builtin(i) for i in self.invalid],
            "probabilities": [to_builtin(p) for p in self.probabilities],
            "sensitivity": [to_builtin(s) for s in self.sensitivity],
            "warnings": list(self.warnings),
        }


def _stats_of(arr: np.ndarray, path: str, kind: str) -> OutputStats:
    """Statistics of all samples at once: a :class:`_Stream` fed in one piece (with
    every sample at hand, so a missed bracket falls back to numpy's selection)."""
    stream = _Stream(kind)
    stream.add(arr)
    return stream.stats(path, arr)


# ---------------------------------------------------------------------------
# The run


#: glibc's mallopt parameters (malloc.h) and the values the pool's workers set.
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
_WORKER_TRIM_BYTES, _WORKER_MMAP_BYTES = 256 << 20, 32 << 20


def _pool_worker_start() -> None:
    """Start-up of a local pool worker (``workers > 1``): keep freed chunk memory.

    A worker solves one chunk after another, each allocating the same arrays
    (about 150 MB at the default chunk size) and freeing them. A forked worker's
    heap has nothing allocated above a chunk's arrays, so glibc returned that
    memory to the kernel after every chunk and the next chunk took ~40 000 page
    faults again: 0.26 s a chunk instead of 0.16 s, so two workers were no
    faster than one thread. These processes are crashrecon's own, so here (and
    only here, never in the caller's process) glibc is told to keep up to
    256 MiB of freed memory and to serve arrays up to 32 MiB from that heap.
    Elsewhere than glibc nothing is changed; results do not depend on it.
    """
    import ctypes
    import platform

    if platform.libc_ver()[0] != "glibc":
        return
    try:
        libc = ctypes.CDLL(None)
        libc.mallopt(_M_MMAP_THRESHOLD, _WORKER_MMAP_BYTES)
        libc.mallopt(_M_TRIM_THRESHOLD, _WORKER_TRIM_BYTES)
    except (OSError, AttributeError):  # no mallopt: the default allocator's behaviour
        pass


def _chunk_job(
    case: Case,
    names: list[str],
    n: int,
    seed_seq: np.random.SeedSequence,
    n_threads: int | None = None,
):
    """One chunk: draw, run every analysis on arrays; the valid pieces and masks.

    ``n_threads=1`` in pool and cluster workers: several processes already share
    the cores, and threads of the core's block loop on top would oversubscribe them.
    """
    from crashrecon.core._threads import threads

    values = sample_inputs(case, n, np.random.default_rng(seed_seq))
    with threads(n_threads):
        results = _run_chain(case, names, values, n)
    return values, results


@dataclass
class _ChunkSummary:
    """One chunk reduced: the inputs' partials (or, for the pilot, their values),
    the inputs' samples if kept, and per analysis (reduced pieces or the pieces
    themselves for the pilot, valid mask, reasons)."""

    inputs: dict[str, Any]
    kept_inputs: dict[str, np.ndarray]
    analyses: dict[str, tuple[Any, np.ndarray, _Reasons]]


def _reduced_chunk_job(
    case: Case,
    names: list[str],
    n: int,
    seed_seq: np.random.SeedSequence,
    plans: tuple[dict[str, _Plan | None], dict[str, _AnalysisPlan | None]],
    keep_inputs: bool,
    n_threads: int | None = None,
) -> _ChunkSummary:
    """One chunk drawn, solved and reduced with ``plans`` — in a worker, this returns
    kilobytes of counts and sums instead of every output of every sample."""
    values, results = _chunk_job(case, names, n, seed_seq, n_threads)
    input_plans, analysis_plans = plans
    memo: dict = {}
    inputs: dict[str, Any] = {}
    planned = [(p, v, input_plans[p]) for p, v in values.items() if input_plans.get(p)]
    # each input's partial is its own: on the core's threads, as the outputs' are
    done = block_map(lambda i: planned[i][2].reduce(planned[i][1]), len(planned))
    reduced = {}
    for (p, v, plan), entry in zip(planned, done, strict=True):
        ok, value = entry  # type: ignore[misc]
        if not ok:
            raise value
        memo[(id(v), plan)] = (v, value)
        reduced[p] = value
    for p, v in values.items():
        inputs[p] = reduced.get(p, v)  # without a plan yet (the pilot): the values
    analyses: dict[str, tuple[Any, np.ndarray, _Reasons]] = {}
    for name, (pieces, mask, reasons) in results.items():
        plan = analysis_plans.get(name)
        reduced = pieces if plan is None else _reduce_pieces(plan, pieces, memo)
        analyses[name] = (reduced, mask, reasons)
    return _ChunkSummary(inputs, values if keep_inputs else {}, analyses)


def _presented(case: Case, name: str, merged: AnalysisOutput) -> AnalysisOutput:
    """A three-step analysis's Monte-Carlo output: the nominal run's presentation
    (tables, checks, method; as a single solve shows it) holding the result over the
    samples. Other analyses ran whole on the samples and are returned as merged."""
    spec = next(a for a in case.analyses if a.name == name)
    kind = analysis_type(spec.type)
    if kind.adapter is None:
        return merged
    from crashrecon.links import links_of, substitute_links, upstream

    nominal = nominal_case(case)
    try:
        run_on = nominal
        if any(p.startswith(f"analyses.{name}.") for p in links_of(nominal)):
            # linked inputs take their sources' nominal outputs, as in a single solve
            from crashrecon.solve import run_case

            sources = upstream(nominal, [name]) - {name}
            done = {o.name: o for o in run_case(nominal) if o.name in sources}
            run_on = substitute_links(nominal, name, done)
        shown = kind.run(next(a for a in run_on.analyses if a.name == name), run_on)
    except CrashReconError as exc:  # the nominal point itself has no solution
        return dataclasses.replace(
            merged, warnings=(*merged.warnings, f"the nominal case has no solution: {exc}")
        )
    counted = {c.name: c for c in merged.checks}
    checks = tuple(_with_draws(c, counted.get(c.name)) for c in shown.checks)
    return dataclasses.replace(_strip_figures(shown), result=merged.result, checks=checks)


def _with_draws(nominal: Any, over_draws: Any) -> Any:
    """A nominal check carrying the draw counts of the same check over the draws."""
    if over_draws is None or over_draws.draws is None:
        return nominal
    return dataclasses.replace(
        nominal, draws=over_draws.draws, failed_draws=over_draws.failed_draws
    )


#: The reason counted for a draw that an upstream analysis could not solve.
UPSTREAM_REASON = "an analysis it takes inputs from (linked) has no solution for this draw"


def _run_chain(case: Case, names: Iterable[str], values: dict[str, np.ndarray], n: int):
    """Run the analyses ``names`` (and what they link to) on the draws ``values``.

    Sources run first; a linked input takes its source's output sample by
    sample, and a draw the source could not solve is set aside downstream too.
    Returns ``{name: (pieces, valid mask, reasons)}``.
    """
    from crashrecon.links import analysis_order, depends_on, links_of, resolve, upstream

    wanted = upstream(case, names)
    links = links_of(case)
    results: dict[str, tuple[list, np.ndarray, Counter]] = {}
    for name in (a for a in analysis_order(case) if a in wanted):
        run_values = values
        idx = np.arange(n)
        sources = depends_on(case, name)
        if sources:
            ok = np.logical_and.reduce([results[s][1] for s in sources])
            idx = np.flatnonzero(ok)
            run_values = dict(values)
            prefix = f"analyses.{name}."
            for path, link in links.items():
                if not path.startswith(prefix):
                    continue
                column = np.full(n, np.nan)
                for piece_idx, out in results[link.source][0]:
                    got, _ = resolve(link, path, {link.source: out}, case.source)
                    got = np.asarray(got, dtype=float)
                    if got.shape not in ((), (piece_idx.size,)):
                        raise CaseFileError(
                            f"{path}: {{from: {link.target!r}}} is not one number per draw "
                            f"(shape {got.shape}); link a scalar output",
                            path=case.source or None,
                        )
                    column[piece_idx] = got
                run_values[path] = column
        pieces, reasons = _run_vectorised(case, name, run_values, idx)
        if idx.size < n:
            reasons.add_text(UPSTREAM_REASON, n - idx.size)
        mask = np.zeros(n, dtype=bool)
        for piece_idx, _ in pieces:
            mask[piece_idx] = True
        results[name] = (pieces, mask, reasons)
    return results


def run_monte_carlo(
    case: Case,
    samples: int | None = None,
    seed: int | None = None,
    *,
    chunk_size: int = DEFAULT_CHUNK,
    workers: int = 1,
    client: Any = None,
    progress: Callable[[int, int], None] | None = None,
    sensitivity: str | None = "oat",
    sobol_samples: int = 4096,
    keep_samples: str = "auto",
    keep_inputs: bool | None = None,
) -> MonteCarloResult:
    """Monte-Carlo run of every analysis of ``case``.

    Parameters
    ----------
    case
        A case with distributions among its inputs.
    samples, seed
        Number of samples and seed; default to the case's ``samples:`` and ``seed:``.
    chunk_size
        Samples per vectorised call (bounds peak memory).
    workers
        Local worker processes (``1`` runs in this process).
    client
        A ``dask.distributed.Client``: chunks run on its cluster instead.
    progress
        ``progress(done, total)`` after each chunk (the CLI's progress bar).
    sensitivity
        ``None``, ``"oat"`` (elasticities and tornado swings) or ``"sobol"``
        (also Sobol indices, with ``sobol_samples`` base samples).
    keep_samples
        Which outputs keep their samples (for histograms, probabilities,
        :meth:`MonteCarloResult.samples_of`): ``"auto"`` (default) keeps every
        output's while they take at most ``KEEP_BUDGET`` bytes, else only the
        case's ``outputs:`` and ``probabilities:``; ``"all"``; or ``"listed"``
        (only those). The statistics of every output are exact either way:
        they are accumulated chunk by chunk.
    keep_inputs
        Keep every draw of the inputs (``MonteCarloResult.inputs``; ``--samples-csv``
        needs them); default: with ``keep_samples="all"``, or while they fit in
        ``KEEP_BUDGET``. Their statistics are exact either way.

    Ctrl-C (KeyboardInterrupt) stops after the chunks already done; the result
    says ``interrupted`` and covers ``samples_done`` samples.
    """
    samples = samples if samples is not None else case.samples
    seed = seed if seed is not None else case.seed
    if samples is None:
        raise InputError(
            "samples",
            None,
            reason="give the number of samples (--samples N or samples: in the case)",
        )
    if not isinstance(samples, int) or samples < 2:
        raise InputError("samples", samples, "an integer >= 2")
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise InputError("chunk_size", chunk_size, "an integer >= 1")
    if seed is not None and (not isinstance(seed, int) or seed < 0):
        raise InputError("seed", seed, "an integer >= 0")
    dists = uncertain_inputs(case)
    warnings: list[str] = []
    if not dists:
        warnings.append("no input of this case is a distribution: every sample is the same")
    names = [a.name for a in case.analyses]
    for path in (*case.outputs, *(q.output for q in case.probabilities)):
        if path.partition(".")[0] not in names:
            where = "outputs" if path in case.outputs else "probabilities"
            raise CaseFileError(
                f"output {path!r}: no analysis named {path.partition('.')[0]!r}; analyses: "
                f"{', '.join(names)}",
                location=where,
            )
    if keep_samples not in ("auto", "all", "listed"):
        raise InputError("keep_samples", keep_samples, "'auto', 'all' or 'listed'")
    wanted = {*case.outputs, *(q.output for q in case.probabilities)}
    n_chunks = math.ceil(samples / chunk_size)
    sizes = [min(chunk_size, samples - i * chunk_size) for i in range(n_chunks)]
    streams = np.random.SeedSequence(seed).spawn(n_chunks)
    if keep_inputs is None:
        keep_inputs = keep_samples == "all" or (
            keep_samples == "auto" and 8 * len(dists) * samples <= KEEP_BUDGET
        )
    inputs_all = {p: np.empty(samples) for p in dists} if keep_inputs else {}
    input_streams = {p: _Stream(d.kind, total=samples) for p, d in dists.items()}
    valid_all = DrawMasks({name: _DrawMask(samples, chunk_size) for name in names})
    trackers = {name: _Tracker(name, samples, keep_samples, wanted) for name in names}
    reasons_all: dict[str, _Reasons] = {name: _Reasons() for name in names}
    done: list[int] = []

    def plans() -> tuple[dict[str, _Plan | None], dict[str, _AnalysisPlan | None]]:
        # the brackets as narrowed so far: later chunks keep fewer values (same results)
        return (
            {p: st.plan for p, st in input_streams.items()},
            {name: t.plan() for name, t in trackers.items()},
        )

    def absorb(i: int, job: _ChunkSummary) -> None:
        # each chunk is merged into the run's statistics and kept arrays, then dropped
        at = i * chunk_size
        pilots = [(p, part) for p, part in job.inputs.items() if isinstance(part, np.ndarray)]
        # the pilot starts each input's stream (each its own: on the core's threads)
        for entry in block_map(
            lambda j: input_streams[pilots[j][0]].add(pilots[j][1]), len(pilots)
        ):
            ok, value = entry  # type: ignore[misc]
            if not ok:
                raise value
        for p, part in job.inputs.items():
            if not isinstance(part, np.ndarray):
                input_streams[p].merge(part)
        for p, v in job.kept_inputs.items():
            inputs_all[p][at : at + sizes[i]] = v
        for name, (reduced, mask, reasons) in job.analyses.items():
            valid_all.masks[name].set(at, mask)
            reasons_all[name].update(reasons, i)
            if isinstance(reduced, _Reduced):
                trackers[name].merge(i, at, reduced)
            else:  # no plan yet (the pilot): reduced here, in chunk order
                trackers[name].add(i, at, reduced)
        done.append(i)
        if progress:
            progress(sum(sizes[j] for j in done), samples)

    def job(i: int, n_threads: int | None = None) -> tuple:
        return (case, names, sizes[i], streams[i], plans(), keep_inputs, n_threads)

    interrupted = False
    try:
        # the pilot: chunks in this process, in order, until every analysis has
        # solved a piece (usually the first chunk alone); its samples fix the
        # shifts and brackets every later chunk is reduced with, wherever it runs
        i = 0
        while i < n_chunks and (i == 0 or any(t.template is None for t in trackers.values())):
            absorb(i, _reduced_chunk_job(*job(i)))
            i += 1
        if client is not None and i < n_chunks:
            from dask.distributed import as_completed

            in_flight = 2 * max(1, sum(client.nthreads().values()))
            index: dict[str, int] = {}
            pending = as_completed()
            while i < n_chunks and len(index) < in_flight:
                fut = client.submit(_reduced_chunk_job, *job(i, 1), pure=False)
                index[fut.key] = i
                pending.add(fut)
                i += 1
            for fut in pending:
                absorb(index.pop(fut.key), fut.result())
                fut.release()
                if i < n_chunks:
                    fut = client.submit(_reduced_chunk_job, *job(i, 1), pure=False)
                    index[fut.key] = i
                    pending.add(fut)
                    i += 1
        elif workers > 1 and i < n_chunks:
            from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

            with ProcessPoolExecutor(max_workers=workers, initializer=_pool_worker_start) as pool:
                futs: dict[Any, int] = {}
                try:
                    while i < n_chunks or futs:
                        # a few chunks ahead per worker: memory bounded, workers busy
                        while i < n_chunks and len(futs) < 2 * workers:
                            futs[pool.submit(_reduced_chunk_job, *job(i, 1))] = i
                            i += 1
                        finished, _ = wait(futs, return_when=FIRST_COMPLETED)
                        for fut in sorted(finished, key=futs.get):
                            absorb(futs.pop(fut), fut.result())
                except KeyboardInterrupt:
                    pool.shutdown(wait=False, cancel_futures=True)
                    raise
        else:
            for k in range(i, n_chunks):
                absorb(k, _reduced_chunk_job(*job(k)))
    except KeyboardInterrupt:
        interrupted = True
    if not done:
        raise CrashReconError("interrupted before the first chunk of samples was done")
    order = sorted(done)
    samples_done = sum(sizes[i] for i in order)
    if interrupted:
        warnings.append(f"interrupted: {samples_done} of {samples} samples done")
    inputs, valid = inputs_all, valid_all
    if samples_done < samples:
        keep = np.concatenate(
            [np.arange(i * chunk_size, i * chunk_size + sizes[i]) for i in order]
        )
        inputs = {p: v[keep] for p, v in inputs.items()}
        valid = DrawMasks({name: _DrawMask.of(v[keep]) for name, v in valid.items()})

    def rerun_keeping_all() -> MonteCarloResult:
        # the first samples misled a percentile's bracket (practically never):
        # the same run again, keeping every sample, gives the same numbers exactly
        return run_monte_carlo(
            case,
            samples,
            seed,
            chunk_size=chunk_size,
            workers=workers,
            client=client,
            progress=progress,
            sensitivity=sensitivity,
            sobol_samples=sobol_samples,
            keep_samples="all",
            keep_inputs=True,
        )

    try:
        input_stats = _all_stats(input_streams, inputs)
    except _WindowMissError:
        return rerun_keeping_all()
    outputs: list[AnalysisOutput] = []
    invalid: list[InvalidCount] = []
    stats: list[OutputStats] = []
    field_kinds: dict[str, str] = {}
    for name in names:
        tracker = trackers.pop(name)
        reasons = reasons_all[name]
        n_bad = reasons.total()
        if n_bad:
            invalid.append(InvalidCount(name, n_bad, reasons.most_common()))
        try:
            merged, summaries = tracker.finish()
        except _WindowMissError:
            return rerun_keeping_all()
        if merged is None:
            warnings.append(f"{name}: no sample could be solved")
            continue
        outputs.append(_presented(case, name, merged))
        nonfinite: Counter = Counter()
        for key, path in tracker.paths.items():
            stream = tracker.streams.get(key)
            if stream is None:
                continue
            field_kinds[path] = tracker.kinds[key]
            part = getattr(stream, "part", None)
            if stream.nonfinite and part is not None and part.n == 0:
                # not finite in any sample: an output the configuration leaves undefined
                # (a rigid wall's mass, inf), not samples without a solution
                continue
            if stream.nonfinite:
                nonfinite[f"{path}: not a finite number (no solution for these samples)"] = (
                    stream.nonfinite
                )
            if stream.varies:
                stats.append(dataclasses.replace(summaries[key], path=path))
        if nonfinite:
            invalid.append(
                InvalidCount(name, max(nonfinite.values()), tuple(nonfinite.most_common()))
            )
    probabilities = tuple(_answer(q, outputs, valid, field_kinds) for q in case.probabilities)
    from crashrecon.plausibility import with_plausibility_warnings

    outputs = with_plausibility_warnings(case, outputs)  # as a single solve says them
    sens: tuple[Sensitivity, ...] = ()
    if sensitivity and dists:
        varying = {s.path for s in stats}
        interest = [p for p in case.outputs if p in varying] or [s.path for s in stats]
        sens = sensitivity_oat(case, interest, kinds=field_kinds)
        if sensitivity == "sobol":
            sens = sobol_indices(case, sens, sobol_samples, seed, warnings)
            if case.correlations:
                warnings.append(
                    "Sobol indices assume independent inputs; the correlations of this case "
                    "were left out of them (the Monte-Carlo statistics include them)"
                )
            if invalid:
                warnings.append(
                    "some samples have no solution: the Sobol indices describe the solvable "
                    "region only and may be biased"
                )
    return MonteCarloResult(
        samples_requested=samples,
        samples_done=samples_done,
        seed=seed,
        chunk_size=chunk_size,
        interrupted=interrupted,
        inputs=inputs,
        outputs=outputs,
        valid=valid,
        stats=tuple(stats),
        invalid=tuple(invalid),
        probabilities=probabilities,
        sensitivity=sens,
        warnings=tuple(warnings),
        input_kinds={p: d.kind for p, d in dists.items()},
        input_stats=input_stats,
    )


def _parse_threshold(value: str | float, kind: str, where: str) -> float:
    from crashrecon.units import parse_quantity, registry

    try:
        if kind != "si":
            return parse_quantity(value, kind, field=where)
        # the output's kind is not declared: take the threshold's own unit to SI
        if isinstance(value, (int, float)):
            return float(value)
        return float(registry().Quantity(value).to_base_units().magnitude)
    except CrashReconError as exc:
        raise CaseFileError(str(exc)) from None
    except Exception as exc:
        raise CaseFileError(f"{where}: cannot read {value!r} ({exc})") from None


def _answer(
    q, outputs: list[AnalysisOutput], valid: dict[str, np.ndarray], kinds: dict[str, str]
) -> ProbabilityAnswer:
    kind = kinds.get(q.output, "si")
    arr = output_samples(outputs, q.output)
    name = q.output.partition(".")[0]
    mask = valid.get(name)
    n_invalid = int((~mask).sum()) if mask is not None else 0
    arr = _samplewise(arr, int(mask.sum()) if mask is not None else arr.size)
    if q.greater_than is not None:
        thr = _parse_threshold(q.greater_than, kind, f"probabilities: {q.output}.greater_than")
        hits, relation = arr > thr, ">"
    else:
        thr = _parse_threshold(q.less_than, kind, f"probabilities: {q.output}.less_than")
        hits, relation = arr < thr, "<"
    n = int(arr.size)
    p = float(hits.mean()) if n else math.nan
    se = math.sqrt(p * (1 - p) / n) if n else math.nan
    return ProbabilityAnswer(q.output, relation, thr, kind, p, se, n, n_invalid)


# ---------------------------------------------------------------------------
# Sensitivity


def _evaluate(
    case: Case, values: dict[str, np.ndarray], paths: Sequence[str]
) -> dict[str, np.ndarray]:
    """Run each analysis once on the batch ``values``; return the outputs at ``paths``.

    Samples with no solution give NaN (and are left out of the indices)."""
    n = len(next(iter(values.values())))
    names = sorted({p.partition(".")[0] for p in paths})
    result: dict[str, np.ndarray] = {}
    chain = _run_chain(case, names, values, n)
    for name in names:
        pieces = chain[name][0]
        for p in paths:
            if p.partition(".")[0] != name:
                continue
            full = np.full(n, np.nan)
            for idx, out in pieces:
                full[idx] = _samplewise(output_samples([out], p), idx.size)
            result[p] = full
    return result


def sensitivity_oat(
    case: Case, outputs: Sequence[str], step: float = 0.01, kinds: dict[str, str] | None = None
) -> tuple[Sensitivity, ...]:
    """One-at-a-time elasticities and 5–95 % swings of ``outputs`` (paths ``analysis.field``)."""
    dists = uncertain_inputs(case)
    paths = list(dists)
    if not paths or not outputs:
        return ()
    k = len(paths)
    nominal = np.array([dists[p].nominal for p in paths])
    q5 = np.array([float(dists[p].ppf(np.array([0.05]))[0]) for p in paths])
    q95 = np.array([float(dists[p].ppf(np.array([0.95]))[0]) for p in paths])
    # rows: nominal, +h_i, −h_i, q5_i, q95_i  → one vectorised call of 1 + 4k samples
    rows = np.tile(nominal, (1 + 4 * k, 1))
    h = np.where(nominal != 0, step * np.abs(nominal), step)
    for i in range(k):
        rows[1 + i, i] += h[i]
        rows[1 + k + i, i] -= h[i]
        rows[1 + 2 * k + i, i] = q5[i]
        rows[1 + 3 * k + i, i] = q95[i]
    values = {p: rows[:, j] for j, p in enumerate(paths)}
    ys = _evaluate(case, values, outputs)
    out = []
    for path in outputs:
        y = ys[path]
        y0 = y[0]
        dy = (y[1 : 1 + k] - y[1 + k : 1 + 2 * k]) / (2 * h)
        with np.errstate(divide="ignore", invalid="ignore"):
            elasticity = np.where((y0 != 0) & (nominal != 0), dy * nominal / y0, np.nan)
        out.append(
            Sensitivity(
                output=path,
                kind=(kinds or {}).get(path, "si"),
                nominal=float(y0),
                inputs=tuple(paths),
                elasticity=tuple(float(e) for e in elasticity),
                low=tuple(float(v) for v in y[1 + 2 * k : 1 + 3 * k]),
                high=tuple(float(v) for v in y[1 + 3 * k : 1 + 4 * k]),
            )
        )
    return tuple(out)


def sobol_indices(
    case: Case,
    oat: tuple[Sensitivity, ...],
    n: int = 4096,
    seed: int | None = None,
    warnings_out: list[str] | None = None,
) -> tuple[Sensitivity, ...]:
    """Add first-order and total Sobol indices to ``oat`` (Saltelli–Jansen, independent inputs).

    ``N (k + 2)`` evaluations in one vectorised call per analysis. Indices assume
    independent inputs; with ``correlations:`` they describe the uncorrelated
    model (a warning is the caller's business).
    """
    if warnings_out is None:
        warnings_out = []
    dists = uncertain_inputs(case)
    paths = list(dists)
    k = len(paths)
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
    ua, ub = rng.random((n, k)), rng.random((n, k))
    ua, ub = np.clip(ua, 1e-15, 1 - 1e-15), np.clip(ub, 1e-15, 1 - 1e-15)
    a = np.column_stack([dists[p].ppf(ua[:, j]) for j, p in enumerate(paths)])
    b = np.column_stack([dists[p].ppf(ub[:, j]) for j, p in enumerate(paths)])
    blocks = [a, b]
    for i in range(k):
        abi = a.copy()
        abi[:, i] = b[:, i]
        blocks.append(abi)
    rows = np.vstack(blocks)
    values = {p: rows[:, j] for j, p in enumerate(paths)}
    ys = _evaluate(case, values, [s.output for s in oat])
    out = []
    for s in oat:
        y = ys[s.output].reshape(k + 2, n)
        ok = np.all(np.isfinite(y), axis=0)
        # centring leaves the estimators unbiased and removes the variance a
        # large mean output would add to Saltelli's first-order product
        y = y - (np.mean(y[:2, ok]) if ok.any() else 0.0)
        fa, fb, fab = y[0], y[1], y[2:]
        var = np.var(np.concatenate([fa[ok], fb[ok]]))
        if ok.sum() < 100:
            warnings_out.append(
                f"Sobol indices of {s.output} rest on {int(ok.sum())} solvable samples "
                "and are not meaningful"
            )
        if var == 0 or ok.sum() < 2:
            first = total = tuple(0.0 for _ in paths)
        else:
            first = tuple(float(np.mean(fb[ok] * (fab[i][ok] - fa[ok])) / var) for i in range(k))
            total = tuple(float(0.5 * np.mean((fa[ok] - fab[i][ok]) ** 2) / var) for i in range(k))
        out.append(dataclasses.replace(s, sobol_first=first, sobol_total=total))
    return tuple(out)


# ---------------------------------------------------------------------------
# Presentation helpers (tables for the CLI and report)


def nominal(case: Case) -> Case:
    """Alias of :func:`crashrecon.case.nominal_case`."""
    return nominal_case(case)
