"""Probability distributions of uncertain inputs, as written in case files.

In a case file any quantity may be a distribution instead of a value::

    friction: {normal: {mean: 0.7, sd: 0.05}}
    speed: {uniform: {low: "40 km/h", high: "50 km/h"}}
    mass: {truncated_normal: {mean: "1500 kg", sd: "50 kg", low: "1400 kg", high: "1600 kg"}}
    restitution: {triangular: {low: 0.1, mode: 0.2, high: 0.3}}
    stiffness: {lognormal: {median: "1e6 N/m", sd_log: 0.2}}

Parameters are parsed with the quantity's unit kind; the object stores SI
values. ``nominal`` is the value a deterministic solve uses (mean, mode or
median, stated per distribution). Sampling uses a NumPy ``Generator`` so runs
are reproducible from a seed.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from crashrecon.units import parse_quantity

__all__ = ["DISTRIBUTIONS", "Distribution", "parse_distribution"]

_SQRT2 = math.sqrt(2.0)


@dataclass(frozen=True)
class Distribution:
    """An input distribution (SI parameters).

    Attributes
    ----------
    family
        ``normal``, ``truncated_normal``, ``uniform``, ``triangular`` or ``lognormal``.
    params
        SI parameters of the family (see module docstring).
    kind
        Quantity kind of the values (``"speed"`` ...).
    """

    family: str
    params: tuple[tuple[str, float], ...]
    kind: str

    @property
    def p(self) -> dict[str, float]:
        return dict(self.params)

    def frozen(self):
        """The equivalent frozen ``scipy.stats`` distribution."""
        from scipy import stats  # here: scipy.stats takes ~1 s to import

        p = self.p
        if self.family == "normal":
            return stats.norm(loc=p["mean"], scale=p["sd"])
        if self.family == "truncated_normal":
            a = (p["low"] - p["mean"]) / p["sd"]
            b = (p["high"] - p["mean"]) / p["sd"]
            return stats.truncnorm(a, b, loc=p["mean"], scale=p["sd"])
        if self.family == "uniform":
            return stats.uniform(loc=p["low"], scale=p["high"] - p["low"])
        if self.family == "triangular":
            width = p["high"] - p["low"]
            c = (p["mode"] - p["low"]) / width if width > 0 else 0.5
            return stats.triang(c, loc=p["low"], scale=width)
        if self.family == "lognormal":
            return stats.lognorm(s=p["sd_log"], scale=p["median"])
        raise ValueError(self.family)  # pragma: no cover - families are validated

    @property
    def nominal(self) -> float:
        """Value for a deterministic solve: mean (normal, uniform), mode
        (triangular), median (lognormal), mean of the truncated normal."""
        p = self.p
        if self.family == "triangular":
            return p["mode"]
        if self.family == "lognormal":
            return p["median"]
        # closed forms, as scipy computes them (loc + scale·mean of the standard one):
        # freezing a scipy distribution costs ~1.5 ms, and Monte Carlo asks once a chunk
        if self.family == "normal":
            return float(p["mean"])
        if self.family == "uniform":
            return float(p["low"] + (p["high"] - p["low"]) * 0.5)
        return float(self.frozen().mean())

    def ppf(self, q: np.ndarray) -> np.ndarray:
        """Quantile function (for correlated sampling through a copula, and the
        one-at-a-time sensitivity study's 5 % and 95 % points).

        The formulas scipy.stats evaluates (``loc + scale·`` the standard
        family's, with ``scipy.special.ndtri`` for the normal's), without
        importing scipy.stats (~1 s); the truncated normal through scipy.stats.
        ``nan`` outside [0, 1]; at 0 and 1, the ends of the support.
        """
        f, p = self.family, self.p
        if f == "truncated_normal":
            return self.frozen().ppf(q)  # type: ignore[no-any-return]
        from scipy.special import ndtri

        q = np.asarray(q, dtype=float)
        with np.errstate(invalid="ignore", divide="ignore"):
            if f == "normal":
                x = ndtri(q) * p["sd"] + p["mean"]
            elif f == "lognormal":
                x = np.exp(p["sd_log"] * ndtri(q)) * p["median"] + 0.0
            elif f == "uniform":
                x = q * (p["high"] - p["low"]) + p["low"]
            else:  # triangular
                width = p["high"] - p["low"]
                c = (p["mode"] - p["low"]) / width if width > 0 else 0.5
                std = np.where(q < c, np.sqrt(c * q), 1.0 - np.sqrt((1.0 - c) * (1.0 - q)))
                x = std * width + p["low"]
        lo, hi = self.support()
        x = np.where((q > 0) & (q < 1), x, np.nan)
        return np.where(q == 0, lo, np.where(q == 1, hi, x))

    def from_standard_normal(self, z: np.ndarray) -> np.ndarray:
        """Values with this distribution from standard-normal ``z`` (the copula's scale).

        Closed forms for the normal and the lognormal (exact); the others as
        ``ppf(Φ(z))``, with :meth:`ppf`'s closed forms where it has them.
        """
        from scipy import special

        p = self.p
        if self.family == "normal":
            return p["mean"] + p["sd"] * z
        if self.family == "lognormal":
            return p["median"] * np.exp(p["sd_log"] * z)
        # the others (uniform, triangular, truncated normal) by their quantile function
        return self.ppf(np.clip(special.ndtr(z), 1e-15, 1 - 1e-15))

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` independent draws with NumPy's own samplers (several times faster than
        the copula's ``from_standard_normal``; the truncated normal by its quantile function)."""
        p = self.p
        if self.family == "normal":
            return rng.normal(p["mean"], p["sd"], n)
        if self.family == "uniform":
            return rng.uniform(p["low"], p["high"], n)
        if self.family == "triangular":
            return rng.triangular(p["low"], p["mode"], p["high"], n)
        if self.family == "lognormal":
            return rng.lognormal(np.log(p["median"]), p["sd_log"], n)
        return self.ppf(np.clip(rng.random(n), 1e-15, 1 - 1e-15))

    def cdf(self, x: float) -> float:
        """``P(X ≤ x)``: closed forms (``math.erfc``) but for the truncated normal (scipy).

        The closed forms spare a case file's checks scipy.stats (~1 s to import).
        """
        p, f = self.p, self.family
        if f == "normal":
            return 0.5 * math.erfc((p["mean"] - x) / (p["sd"] * _SQRT2))
        if f == "lognormal":
            if x <= 0.0:
                return 0.0
            return 0.5 * math.erfc((math.log(p["median"]) - math.log(x)) / (p["sd_log"] * _SQRT2))
        if f == "uniform":
            a, b = p["low"], p["high"]
            return 0.0 if x <= a else 1.0 if x >= b else (x - a) / (b - a)
        if f == "triangular":
            a, c, b = p["low"], p["mode"], p["high"]
            if x <= a:
                return 0.0
            if x >= b:
                return 1.0
            if x <= c:
                return (x - a) ** 2 / ((b - a) * (c - a))
            return 1.0 - (b - x) ** 2 / ((b - a) * (b - c))
        return float(self.frozen().cdf(x))

    def sf(self, x: float) -> float:
        """``P(X > x)``, as :meth:`cdf` (each tail computed directly, not as 1 − the other)."""
        p, f = self.p, self.family
        if f == "normal":
            return 0.5 * math.erfc((x - p["mean"]) / (p["sd"] * _SQRT2))
        if f == "lognormal":
            if x <= 0.0:
                return 1.0
            return 0.5 * math.erfc((math.log(x) - math.log(p["median"])) / (p["sd_log"] * _SQRT2))
        if f == "uniform":
            a, b = p["low"], p["high"]
            return 1.0 if x <= a else 0.0 if x >= b else (b - x) / (b - a)
        if f == "triangular":
            a, c, b = p["low"], p["mode"], p["high"]
            if x <= a:
                return 1.0
            if x >= b:
                return 0.0
            if x <= c:
                return 1.0 - (x - a) ** 2 / ((b - a) * (c - a))
            return (b - x) ** 2 / ((b - a) * (b - c))
        return float(self.frozen().sf(x))

    def support(self) -> tuple[float, float]:
        """The interval the draws lie in (the ends may be infinite)."""
        p, f = self.p, self.family
        if f == "normal":
            return (-math.inf, math.inf)
        if f == "lognormal":
            return (0.0, math.inf)
        if f in ("uniform", "triangular"):
            return (float(p["low"]), float(p["high"]))
        return tuple(float(x) for x in self.frozen().support())  # type: ignore[return-value]

    def check_support(
        self, ge: float | None = None, le: float | None = None, gt: float | None = None
    ) -> None:
        """Refuse a distribution with a real chance (> 1e-9) of values outside the valid range.

        A normal mass of 1500 ± 50 kg is accepted although its support is
        unbounded: a negative draw has probability 1e-200. A draw outside the
        range would still be counted as an invalid sample, never used.
        """
        limit = 1e-9
        if gt is not None and self.cdf(gt) > limit:
            raise ValueError(self._outside(f"> {gt:g}", self.cdf(gt)))
        if ge is not None and self.cdf(ge) > limit:  # P(X < ge) for continuous families
            raise ValueError(self._outside(f">= {ge:g}", self.cdf(ge)))
        if le is not None and self.sf(le) > limit:
            raise ValueError(self._outside(f"<= {le:g}", self.sf(le)))

    def _outside(self, valid: str, probability: float) -> str:
        return (
            f"{self.family} distribution draws values outside the valid range ({valid}) "
            f"with probability {probability:.3g}; use a truncated_normal or uniform with bounds inside it"
        )


DISTRIBUTIONS: dict[str, tuple[tuple[str, bool], ...]] = {
    # family: ((parameter, carries the quantity's unit), ...)
    "normal": (("mean", True), ("sd", True)),
    "truncated_normal": (("mean", True), ("sd", True), ("low", True), ("high", True)),
    "uniform": (("low", True), ("high", True)),
    "triangular": (("low", True), ("mode", True), ("high", True)),
    "lognormal": (("median", True), ("sd_log", False)),
}


def parse_distribution(spec: Mapping[str, Any], kind: str) -> Distribution:
    """Parse ``{family: {param: value, ...}}`` with units of ``kind``.

    Raises ``ValueError`` (turned into a case-file error by the caller) naming
    the family, parameter and problem.
    """
    if len(spec) != 1:
        raise ValueError(
            f"a distribution is one mapping {{family: {{...}}}}; families: {', '.join(DISTRIBUTIONS)}"
        )
    ((family, params),) = spec.items()
    if family not in DISTRIBUTIONS:
        raise ValueError(f"unknown distribution {family!r}; one of: {', '.join(DISTRIBUTIONS)}")
    if not isinstance(params, Mapping):
        raise ValueError(f"{family}: parameters must be a mapping")
    wanted = DISTRIBUTIONS[family]
    names = [n for n, _ in wanted]
    extra = set(params) - set(names)
    missing = [n for n in names if n not in params]
    if extra:
        raise ValueError(
            f"{family}: unknown parameter(s) {', '.join(sorted(extra))}; expected {', '.join(names)}"
        )
    if missing:
        raise ValueError(f"{family}: missing parameter(s) {', '.join(missing)}")
    values: dict[str, float] = {}
    for name, with_unit in wanted:
        raw = params[name]
        try:
            values[name] = parse_quantity(
                raw, kind if with_unit else "dimensionless", field=f"{family}.{name}"
            )
        except Exception as exc:
            raise ValueError(str(exc)) from None
    # Spreads are differences: an affine unit (degC) would be wrong, none is used here.
    if "sd" in values and not values["sd"] > 0:
        raise ValueError(f"{family}.sd must be > 0, got {values['sd']:g}")
    if "sd_log" in values and not values["sd_log"] > 0:
        raise ValueError(f"{family}.sd_log must be > 0, got {values['sd_log']:g}")
    if "median" in values and not values["median"] > 0:
        raise ValueError(f"{family}.median must be > 0, got {values['median']:g}")
    if "low" in values and "high" in values and not values["low"] < values["high"]:
        raise ValueError(f"{family}: low {values['low']:g} must be below high {values['high']:g}")
    if family == "triangular" and not values["low"] <= values["mode"] <= values["high"]:
        raise ValueError(f"triangular: mode {values['mode']:g} must lie in [low, high]")
    return Distribution(family, tuple(values.items()), kind)
