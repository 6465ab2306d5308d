"""Cross-method agreement: several estimates of one quantity, side by side.

A ``compare`` analysis names the estimates (usually linked from other
analyses: ``{from: "momentum.speeds.speed1"}``), each with its uncertainty, and
flags as a failed check every pair that disagrees beyond its combined
uncertainty (:mod:`crashrecon.core.agreement`). An event-data-recorder value
takes the 49 CFR 563 accuracy as its default tolerance.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pydantic import Field, model_validator

from crashrecon.adapter import Adapter, CoreInputs
from crashrecon.analyses._common import flag_cell, parsed_already, quantity_kind_of, v
from crashrecon.case import AnalysisSpec, Case, StrictModel, _quantity_validator, register_analysis
from crashrecon.core import agreement as core
from crashrecon.errors import CaseFileError
from crashrecon.output import AnalysisOutput, Check, FigureSpec, Table

#: 49 CFR 563.8 Table III/IV accuracy of recorded data elements, as a tolerance.
EDR_TOLERANCE = {
    "delta_v": ("relative", 0.10),  # ΔV ±10 %
    "speed": ("absolute", 1.0 / 3.6),  # indicated vehicle speed ±1 km/h
}


class Estimate(StrictModel):
    """One estimate of the compared quantity."""

    label: str = Field(description="What gives this estimate, e.g. 'momentum' or 'EDR'.")
    value: Any = Field(
        description=(
            "The estimate, in the comparison's kind: a quantity with its unit, or linked "
            "from another analysis ({from: '<analysis>.<output path>'})."
        )
    )
    standard_uncertainty: Any = Field(
        default=None,
        description="Its standard uncertainty (one standard deviation), same kind, ≥ 0.",
    )
    tolerance: Any = Field(
        default=None,
        description=(
            "A bound ±t instead (same kind, or a percentage such as '10 %' of the value): "
            "taken as a rectangular distribution, u = t/√3 (GUM §4.3.7)."
        ),
    )
    edr: Literal["delta_v", "speed"] | None = Field(
        default=None,
        description=(
            "An event-data-recorder element: its 49 CFR 563 accuracy is the default "
            "tolerance (delta_v ±10 %, speed ±1 km/h)."
        ),
    )


class CompareSpec(AnalysisSpec):
    """Estimates of one quantity by several methods, checked for agreement."""

    type: Literal["compare"]
    quantity: str = Field(description="What is compared, in words, e.g. 'speed of car 1'.")
    kind: str = Field(description="Its quantity kind (dimension), e.g. speed or energy.")
    estimates: list[Estimate] = Field(min_length=2, description="Two or more estimates.")
    coverage: float = Field(
        default=0.9,
        gt=0.0,
        lt=1.0,
        description="Coverage probability of the intervals and of the agreement test.",
    )

    @model_validator(mode="before")
    @classmethod
    def _parse(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        kind = quantity_kind_of(data)
        parse = _quantity_validator(kind)
        estimates = []
        for e in data.get("estimates") or []:
            if not isinstance(e, dict):
                estimates.append(e)
                continue
            e = dict(e)
            for key in ("value", "standard_uncertainty"):
                if e.get(key) is not None and not parsed_already(e[key]):
                    e[key] = parse(e[key])
            tol = e.get("tolerance")
            if isinstance(tol, str) and tol.strip().endswith("%"):
                e["tolerance"] = ("relative", _quantity_validator("dimensionless")(tol))
            elif tol is not None and not parsed_already(tol):
                e["tolerance"] = ("absolute", parse(tol))
            estimates.append(e)
        return {**data, "estimates": estimates}

    @model_validator(mode="after")
    def _one_uncertainty(self) -> CompareSpec:
        for i, e in enumerate(self.estimates):
            given = [k for k in ("standard_uncertainty", "tolerance") if getattr(e, k) is not None]
            if len(given) > 1:
                raise ValueError(
                    f"estimates[{i}]: give standard_uncertainty or tolerance, not both"
                )
        return self


def _read_uncertainty(x: CoreInputs, i: int, e: Estimate, p: str) -> None:
    """(a) for estimate ``i``: its standard uncertainty, or its tolerance (``how{i}``
    relative or absolute, ``tol{i}`` the bound), or the EDR default tolerance."""
    tol = e.tolerance
    if tol is None and e.standard_uncertainty is None and e.edr is not None:
        x.read(f"how{i}", EDR_TOLERANCE[e.edr][0])
        x.read(f"tol{i}", EDR_TOLERANCE[e.edr][1])  # 49 CFR 563: a constant, no input
    elif tol is not None:
        x.read(f"how{i}", tol[0])
        x.read(f"tol{i}", tol[1], f"{p}.tolerance[1]")
    elif e.standard_uncertainty is not None:
        x.read(f"u{i}", e.standard_uncertainty, f"{p}.standard_uncertainty")


def _uncertainty(x: CoreInputs, i: int, value: np.ndarray) -> Any:
    """(b): the standard uncertainty of estimate ``i`` from what (a) read."""
    if f"tol{i}" in x:
        t = x[f"tol{i}"]
        bound = np.abs(value) * t if x[f"how{i}"] == "relative" else np.asarray(t, dtype=float)
        return core.tolerance_to_standard_uncertainty(bound)
    if f"u{i}" in x:
        return np.asarray(x[f"u{i}"], dtype=float)
    return np.zeros_like(value)


def _how(e: Estimate) -> str:
    if e.standard_uncertainty is not None:
        return "standard uncertainty"
    tol = e.tolerance or (EDR_TOLERANCE[e.edr] if e.edr else None)
    if tol is None:
        return "none stated"
    source = "49 CFR 563" if e.tolerance is None else "tolerance"
    return f"{source} ±{tol[1]:.0%}" if tol[0] == "relative" else f"{source} (bound)"


def _verdict(r: core.Agreement, pair: int) -> bool:
    """One verdict for a pair: the test of one value, or of the draws' distribution."""
    if np.ndim(r.agree[pair]) == 0:
        return bool(r.agree[pair])
    agree, _ = core.draws_agree(r.differences[pair], r.combined_uncertainties[pair], r.coverage)
    return bool(agree)


@register_analysis("compare", CompareSpec, "Agreement of several estimates of one quantity")
class CompareAdapter(Adapter):
    def inputs(self, spec: CompareSpec, case: Case) -> CoreInputs:
        x = CoreInputs()
        x.read("name", spec.name)  # for the error message only
        x.read("count", len(spec.estimates))
        for i, e in enumerate(spec.estimates):
            p = f"analyses.{spec.name}.estimates[{i}]"
            x.read(f"value{i}", e.value, f"{p}.value")
            _read_uncertainty(x, i, e, p)
        x.read("coverage", spec.coverage)  # a plain number: never a distribution
        return x

    def compute(self, x: CoreInputs) -> core.Agreement:
        values = [np.asarray(x[f"value{i}"], dtype=float) for i in range(x.count)]
        shape = np.broadcast_shapes(*(a.shape for a in values))
        stacked = np.stack([np.broadcast_to(a, shape) for a in values])
        u = np.stack([np.broadcast_to(_uncertainty(x, i, a), shape) for i, a in enumerate(values)])
        if u.dtype == object:  # pragma: no cover - defensive
            raise CaseFileError("uncertainties must be numbers", location=f"analyses.{x.name}")
        return core.agreement(stacked, u, x.coverage)

    def checks(
        self, spec: CompareSpec, case: Case, x: CoreInputs, r: core.Agreement
    ) -> tuple[Check, ...]:
        pct = f"{spec.coverage:.0%}"
        return tuple(
            Check(
                f"{spec.estimates[i].label} and {spec.estimates[j].label} agree within {pct}",
                _verdict(r, p),
                v(r.normalised_differences[p], "dimensionless"),
                v(r.coverage_factor, "dimensionless"),
                f"|difference| / combined uncertainty <= k = {r.coverage_factor:.3f}"
                + (
                    ""
                    if np.ndim(r.agree[p]) == 0
                    else "; over the draws: 0 inside the difference's interval"
                ),
                "estimates that disagree beyond their combined uncertainty contradict each "
                "other: one of the methods' inputs or assumptions is wrong",
                over_draws="distribution",  # over draws: zero inside the difference's interval
            )
            for p, (i, j) in enumerate(r.pairs)
        )

    def present(
        self, spec: CompareSpec, case: Case, x: CoreInputs, r: core.Agreement
    ) -> AnalysisOutput:
        kind = spec.kind
        pct = f"{spec.coverage:.0%}"
        rows = tuple(
            (
                e.label,
                v(r.values[i], kind),
                v(r.standard_uncertainties[i], kind),
                v(r.low[i], kind),
                v(r.high[i], kind),
                _how(e),
            )
            for i, e in enumerate(spec.estimates)
        )
        pair_rows = tuple(
            (
                f"{spec.estimates[i].label} vs {spec.estimates[j].label}",
                v(r.differences[p], kind),
                v(r.combined_uncertainties[p], kind),
                v(r.normalised_differences[p], "dimensionless"),
                flag_cell(r.agree[p]),
            )
            for p, (i, j) in enumerate(r.pairs)
        )
        checks = self.checks(spec, case, x, r)
        return _output(spec, r, rows, pair_rows, checks, pct)


def _output(spec: CompareSpec, r: core.Agreement, rows, pair_rows, checks, pct) -> AnalysisOutput:
    def draw(units: str, r=r, spec=spec):
        from crashrecon.plots.compare import intervals

        return intervals(spec, r, units)

    return AnalysisOutput(
        name=spec.name,
        type=spec.type,
        title=spec.title or f"Agreement of the estimates of {spec.quantity}",
        result=r,
        tables=(
            Table(
                f"Estimates of {spec.quantity}",
                (
                    "method",
                    "value",
                    "standard uncertainty",
                    f"{pct} low",
                    f"{pct} high",
                    "uncertainty",
                ),
                rows,
            ),
            Table(
                "Pairs",
                ("pair", "difference", "combined uncertainty", "normalised difference", "agree"),
                pair_rows,
            ),
        ),
        checks=checks,
        method=(
            "Two estimates a, b of one quantity with standard uncertainties u_a, u_b agree when\n"
            "$$ |a − b| <= k · sqrt(u_a² + u_b²)\n"
            f"with k = {r.coverage_factor:.4f} the normal coverage factor for {pct}. A tolerance ±t "
            "is a rectangular distribution, u = t/√3; a recorded (EDR) value takes the 49 CFR 563 "
            "accuracy (ΔV ±10 %, speed ±1 km/h) unless the case gives its own. Under Monte Carlo "
            "the stated uncertainties are what the draws do not vary; the estimates agree when "
            "zero lies in the central interval of the difference, P(D < 0) = mean Φ(−d_i/c_i)."
        ),
        assumptions=(
            "The estimates are independent: a shared input (the same friction, the same mass) "
            "makes them correlated, and this test then overstates their combined uncertainty.",
            "Uncertainties are standard uncertainties of normal-like distributions.",
        ),
        references=(
            "JCGM 100:2008 (GUM) §4.3.7, §6.2–6.3.",
            "49 CFR Part 563, Event Data Recorders, §563.8 (accuracy of recorded elements).",
        ),
        figures=(
            FigureSpec("intervals", f"Estimates of {spec.quantity} with their intervals", draw),
        ),
    )
