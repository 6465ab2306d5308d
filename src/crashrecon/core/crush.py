"""Crush energy from residual crush profiles (Campbell / CRASH3).

Campbell's linear model: the force per unit damage width needed to leave a
residual crush ``C`` is ``F/L = A + B·C``; the energy absorbed per unit width
is ``A·C + B·C²/2 + G`` with ``G = A²/(2B)``, the energy absorbed without
residual crush. Over a damage width ``L`` with a crush profile ``C(w)``
measured at ``N`` equally spaced points and taken as piecewise linear
between them (the CRASH3 convention), the integral is exact in closed form:

    E = (1 + tan²α) · L/(N−1) · [ A/2 · (C1 + 2C2 + … + 2C(N−1) + CN)
        + B/6 · (C1² + 2C2² + … + 2C(N−1)² + CN² + C1C2 + C2C3 + … + C(N−1)CN)
        + (N−1)·G ]

which for six points is the CRASH3 manual's formula
``L/5 · [A/2 (C1 + 2C2 + 2C3 + 2C4 + 2C5 + C6) + B/6 (C1² + 2C2² + 2C3² +
2C4² + 2C5² + C6² + C1C2 + C2C3 + C3C4 + C4C5 + C5C6) + 5G]`` and for two
points ``L · [A/2 (C1 + C2) + B/6 (C1² + C1C2 + C2²) + G]``. The factor
``1 + tan²α`` is CRASH3's correction for a force direction (PDOF) at angle
``α`` to the normal of the damaged face, used for ``|α| ≤ 45°`` (factor ≤ 2).
The energy-equivalent speed is ``EES = √(2E/m)``.

ΔV from the crush energies (CRASH3). The total ``E = E1 + E2`` is the energy
dissipated at the closing speed ``v_c`` of the damage centroids along the
principal direction of force: ``E = (1 − k²)/2 · m1e m2e/(m1e + m2e) · v_c²``
with the *effective masses* ``m_ie = γ_i m_i``,

    γ = k_z²/(k_z² + h²)

(``k_z`` the yaw radius of gyration, ``h`` the moment arm of the force about
the c.g.): a force off the c.g. also turns the vehicle, so the damage point
yields more than the c.g. does. The impulse is ``P = (1 + k) m1e m2e/(m1e +
m2e) v_c`` and each c.g.'s ``ΔV_i = P/m_i``; without the correction
(``γ = 1``) this is the collinear central impact. The moment arm is that of
the line of action through the damage centroid in the PDOF's direction:
``h = x sin(PDOF) + y cos(PDOF)`` for a centroid at ``(x, y)`` in the body
frame (x forward, y left; PDOF clockwise from the front, SAE J224), positive
when the force turns the vehicle counter-clockwise. The centroid of a
piecewise-linear profile is that of the crushed area: along the width
``∫ s C ds / ∫ C ds``, in depth ``∫ C²/2 ds / ∫ C ds``.

The coefficients come from barrier tests (Campbell 1974): the impact speed
is linear in the average residual crush, ``v = b0 + b1·C``, with the
no-damage speed ``b0``; then ``A = m b0 b1/L``, ``B = m b1²/L``,
``G = m b0²/(2L)``, so that ``E = L·(A C + B C²/2 + G) = m v²/2`` for a
uniform crush ``C``.

Usual field units (convert at the edge, :mod:`crashrecon.units`): A in lb/in
(1 lb/in = 175.127 N/m), B in lb/in² (1 lb/in² = 6894.76 N/m²), crush and
width in inches, energy in ft·lb (1.35582 J), speeds in mph. The core is SI:
A in N/m, B in N/m², G in N, crush and width in m, energy in J.

All functions broadcast; crush profiles have the points on the last axis,
shape ``(..., N)``, and the series fits the tests on the last axis.

References
----------
Campbell, K. L. (1974), "Energy Basis for Collision Severity", SAE 740565.
NHTSA (1981), *CRASH3 User's Guide and Technical Manual*, DOT HS 805 732
(crush-energy integral, 2/4/6-point profiles, force-direction correction,
effective mass γ = k²/(k² + h²) and the damage centroid).
McHenry, B. G., *The Algorithms of CRASH* (average crush as area/width).
Ziernicki, R. M., Rose, N. A. (2005), SAE 2005-01-1200, and Rose, N. A.,
Fenton, S., Beauchamp, G. (2006), SAE 2006-01-0908 (absorbed vs dissipated
energy and restitution).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crashrecon.core._checks import (
    check_finite,
    check_in_range,
    check_nonnegative,
    check_positive,
)
from crashrecon.core._result import Result
from crashrecon.core.collinear import DeltaVFromEnergy, delta_v_from_energy
from crashrecon.errors import InputError, NoSolutionError

__all__ = [
    "MAX_FORCE_ANGLE",
    "CrushDeltaV",
    "CrushEnergy",
    "DamageCentroid",
    "StiffnessCoefficients",
    "StiffnessFit",
    "average_crush",
    "campbell_coefficients",
    "crush_energy",
    "damage_centroid",
    "delta_v_from_crush_energy",
    "delta_v_from_crush_energy_effective",
    "effective_mass_ratio",
    "energy_equivalent_speed",
    "fit_stiffness",
    "moment_arm",
    "stiffness_from_test",
]

Array = NDArray[np.float64]

#: Largest force-direction angle for CRASH3's ``1 + tan²α`` correction, rad (45°).
MAX_FORCE_ANGLE = np.pi / 4


def _profile(crush_profile: ArrayLike) -> Array:
    c = check_nonnegative(crush_profile, "crush_profile", "m")
    if c.ndim == 0 or c.shape[-1] < 2:
        raise InputError(
            "crush_profile",
            f"shape {c.shape}",
            reason="needs at least 2 crush depths (CRASH3 uses 2, 4 or 6) on the last axis",
        )
    return c


def average_crush(crush_profile: ArrayLike) -> Array:
    """Width-averaged crush of a piecewise-linear profile, m.

    The crush area divided by the damage width (trapezoidal rule over equally
    spaced points): ``(C1/2 + C2 + … + C(N−1) + CN/2)/(N − 1)``. For two points
    it is their mean; for more it is *not* the plain mean of the points.

    Parameters
    ----------
    crush_profile
        Residual crush depths, m (>= 0), at ``N >= 2`` equally spaced points
        across the damage width, on the last axis.
    """
    c = _profile(crush_profile)
    n = c.shape[-1]
    return (np.sum(c, axis=-1) - 0.5 * (c[..., 0] + c[..., -1])) / (n - 1)


@dataclass(frozen=True)
class CrushEnergy(Result):
    """Crush energy of a damage profile (SI).

    Attributes
    ----------
    energy
        Crush energy including the force-direction correction, J.
    energy_normal
        Energy before the correction (force normal to the face), J.
    correction_factor
        ``1 + tan²α`` (dimensionless).
    average_crush
        Width-averaged crush, m.
    stiffness_g
        ``G`` used, N (energy per unit width absorbed without residual crush,
        J/m).
    damage_width
        ``L``, m.
    n_points
        Number of crush depths ``N``.
    """

    energy: Array
    energy_normal: Array
    correction_factor: Array
    average_crush: Array
    stiffness_g: Array
    damage_width: Array
    n_points: int

    # kinds for the Monte-Carlo statistics (G, J/m, is a force: N)
    field_kinds = MappingProxyType(
        {
            "energy": "energy",
            "energy_normal": "energy",
            "correction_factor": "dimensionless",
            "average_crush": "crush",
            "stiffness_g": "force",
            "damage_width": "length",
        }
    )


def crush_energy(
    crush_profile: ArrayLike,
    damage_width: ArrayLike,
    stiffness_a: ArrayLike,
    stiffness_b: ArrayLike,
    *,
    force_angle: ArrayLike = 0.0,
    stiffness_g: ArrayLike | None = None,
) -> CrushEnergy:
    """Crush energy of an N-point residual crush profile, CRASH3 closed form.

    ``E = (1 + tan²α) · L/(N−1) · Σ_segments [A (Ci + Cj)/2
    + B (Ci² + Ci Cj + Cj²)/6 + G]``, the exact integral of
    ``A·C + B·C²/2 + G`` over the piecewise-linear profile (see the module
    docstring for the printed 2- and 6-point forms).

    Parameters
    ----------
    crush_profile
        Residual crush depths ``C1 … CN``, m (>= 0), equally spaced across the
        damage width, on the last axis. CRASH3 uses N = 2, 4 or 6 (field
        unit: in); any N >= 2 follows the same rule.
    damage_width
        Width of the damaged region ``L``, m (> 0) (field unit: in).
    stiffness_a
        ``A``, force per unit width at zero residual crush, N/m (>= 0)
        (field unit: lb/in; 1 lb/in = 175.127 N/m).
    stiffness_b
        ``B``, stiffness per unit width, N/m² (> 0) (field unit: lb/in²;
        1 lb/in² = 6894.76 N/m²).
    force_angle
        ``α``, angle of the principal force to the normal of the damaged face,
        rad, ``|α| <= π/4`` (CRASH3's range of the correction).
    stiffness_g
        ``G``, N; default ``A²/(2B)``, Campbell's value, which makes the
        force–crush line start at the no-damage energy.

    Returns
    -------
    CrushEnergy

    Raises
    ------
    InputError
        Negative crush, fewer than two points, non-positive width or
        stiffness, ``|α| > 45°``.
    """
    c = _profile(crush_profile)
    width = check_positive(damage_width, "damage_width", "m")
    a = check_nonnegative(stiffness_a, "stiffness_a", "N/m")
    b = check_positive(stiffness_b, "stiffness_b", "N/m^2")
    alpha = check_in_range(force_angle, "force_angle", -MAX_FORCE_ANGLE, MAX_FORCE_ANGLE)
    g = a**2 / (2.0 * b) if stiffness_g is None else check_nonnegative(stiffness_g, "stiffness_g")
    n = c.shape[-1]
    ci, cj = c[..., :-1], c[..., 1:]
    sum_linear = np.sum(ci + cj, axis=-1)  # = C1 + 2C2 + … + 2C(N−1) + CN
    sum_square = np.sum(ci**2 + ci * cj + cj**2, axis=-1)
    energy_normal = width / (n - 1) * (a / 2.0 * sum_linear + b / 6.0 * sum_square + (n - 1) * g)
    factor = 1.0 + np.tan(alpha) ** 2
    return CrushEnergy(
        energy=factor * energy_normal,
        energy_normal=energy_normal,
        correction_factor=factor,
        average_crush=sum_linear / (2.0 * (n - 1)),
        stiffness_g=np.asarray(g, dtype=float),
        damage_width=width,
        n_points=n,
    )


def energy_equivalent_speed(energy: ArrayLike, mass: ArrayLike) -> Array:
    """Energy-equivalent speed ``EES = √(2E/m)``, m/s (field unit: mph).

    The speed at which the vehicle would have to hit a rigid barrier to
    absorb ``E`` in crush (Campbell's barrier-equivalent speed).

    Parameters
    ----------
    energy
        Crush energy, J (>= 0).
    mass
        Vehicle mass, kg (> 0).
    """
    e = check_nonnegative(energy, "energy", "J")
    m = check_positive(mass, "mass", "kg")
    return np.sqrt(2.0 * e / m)


@dataclass(frozen=True)
class StiffnessCoefficients(Result):
    """Campbell/CRASH3 stiffness coefficients of a vehicle face (SI).

    Attributes
    ----------
    stiffness_a
        ``A = m b0 b1 / L``, N/m.
    stiffness_b
        ``B = m b1² / L``, N/m².
    stiffness_g
        ``G = A²/(2B) = m b0²/(2L)``, N.
    no_damage_speed
        ``b0``, m/s: barrier speed below which no residual crush remains.
    crush_slope
        ``b1``, 1/s: speed per unit of average crush.
    mass
        kg.
    damage_width
        m.
    """

    field_kinds = MappingProxyType(
        {
            "stiffness_a": "force_per_width",
            "stiffness_b": "stiffness_per_width",
            "stiffness_g": "force",
            "no_damage_speed": "speed",
            "crush_slope": "angular_frequency",
            "mass": "mass",
            "damage_width": "length",
        }
    )

    stiffness_a: Array
    stiffness_b: Array
    stiffness_g: Array
    no_damage_speed: Array
    crush_slope: Array
    mass: Array
    damage_width: Array


def campbell_coefficients(
    mass: ArrayLike, damage_width: ArrayLike, no_damage_speed: ArrayLike, crush_slope: ArrayLike
) -> StiffnessCoefficients:
    """A, B, G from Campbell's speed–crush line ``v = b0 + b1·C``.

    ``A = m b0 b1/L``, ``B = m b1²/L``, ``G = m b0²/(2L)``.

    Parameters
    ----------
    mass
        Test mass, kg (> 0).
    damage_width
        ``L``, m (> 0).
    no_damage_speed
        ``b0``, m/s (>= 0) (field unit: mph; commonly 5 mph for frontal faces).
    crush_slope
        ``b1``, 1/s (> 0) (field unit: mph/in; 1 mph/in = 17.6 1/s).
    """
    m = check_positive(mass, "mass", "kg")
    width = check_positive(damage_width, "damage_width", "m")
    b0 = check_nonnegative(no_damage_speed, "no_damage_speed", "m/s")
    b1 = check_positive(crush_slope, "crush_slope", "1/s")
    return StiffnessCoefficients(
        stiffness_a=m * b0 * b1 / width,
        stiffness_b=m * b1**2 / width,
        stiffness_g=m * b0**2 / (2.0 * width),
        no_damage_speed=b0,
        crush_slope=b1,
        mass=m,
        damage_width=width,
    )


def _equivalent_speed(impact_speed: ArrayLike, restitution: ArrayLike) -> Array:
    v = check_positive(impact_speed, "impact_speed", "m/s")
    k = check_in_range(restitution, "restitution", 0.0, 1.0, high_open=True)
    # Crush dissipates m v²/2 (1 − k²); the rebound energy was not absorbed.
    return v * np.sqrt(1.0 - k**2)


def stiffness_from_test(
    mass: ArrayLike,
    impact_speed: ArrayLike,
    crush_profile: ArrayLike,
    damage_width: ArrayLike,
    no_damage_speed: ArrayLike,
    *,
    restitution: ArrayLike = 0.0,
) -> StiffnessCoefficients:
    """A, B, G from one rigid-barrier test and an assumed no-damage speed.

    ``b1 = (v_e − b0)/C̄`` with the average crush ``C̄`` (area/width) and
    ``v_e = v·√(1 − k²)``; then :func:`campbell_coefficients`.

    Parameters
    ----------
    mass
        Test mass, kg.
    impact_speed
        Barrier impact speed, m/s.
    crush_profile
        Residual crush depths, m, equally spaced over the damage width
        (last axis).
    damage_width
        m.
    no_damage_speed
        ``b0``, m/s (e.g. 5 mph = 2.235 m/s).
    restitution
        ``k`` of the test, default 0: Campbell's and CRASH3's convention,
        attributing all of ``m v²/2`` to crush. With ``k > 0`` only the
        energy dissipated, ``m v²/2 (1 − k²)``, is; use the same convention
        when the coefficients later give ΔV with
        :func:`delta_v_from_crush_energy`.

    Raises
    ------
    NoSolutionError
        ``v_e <= b0``: the test is below the no-damage speed.
    """
    ve = _equivalent_speed(impact_speed, restitution)
    c_avg = average_crush(crush_profile)
    if np.any(c_avg <= 0):
        raise InputError("crush_profile", "zero average crush", reason="needs residual crush > 0")
    b0 = check_nonnegative(no_damage_speed, "no_damage_speed", "m/s")
    if np.any(ve <= b0):
        raise NoSolutionError(
            "the test's (energy-equivalent) speed does not exceed the no-damage speed "
            f"b0 = {float(np.max(b0)):g} m/s, so no crush slope follows"
        )
    return campbell_coefficients(mass, damage_width, b0, (ve - b0) / c_avg)


@dataclass(frozen=True)
class StiffnessFit(Result):
    """Regression of barrier speed on average crush over a test series (SI).

    Attributes
    ----------
    coefficients
        A, B, G of the fitted line for ``reference_mass`` and
        ``reference_width``.
    no_damage_speed
        Intercept ``b0``, m/s (fitted, or as given).
    crush_slope
        Slope ``b1``, 1/s.
    reference_mass
        Mean test mass of the series, kg.
    reference_width
        Mean damage width of the series, m.
    n_tests
        Number of tests.
    degrees_of_freedom
        ``n − 2`` (``n − 1`` with a given ``b0``).
    r_squared
        Coefficient of determination about the mean speed (may be negative
        with a given ``b0`` that fits badly).
    residual_std
        Standard deviation of the speed residuals, m/s (``inf`` with no
        degree of freedom).
    no_damage_speed_std_error, crush_slope_std_error
        Standard errors, m/s and 1/s (``0`` for a given ``b0``; ``inf`` with
        no degree of freedom).
    residuals
        Per-test ``v_e − (b0 + b1 C̄)``, m/s.
    equivalent_speed
        Per-test speed regressed, ``v·√(1 − k²)``, m/s.
    average_crush
        Per-test average crush, m.
    """

    coefficients: StiffnessCoefficients
    no_damage_speed: Array
    crush_slope: Array
    reference_mass: Array
    reference_width: Array
    n_tests: int
    degrees_of_freedom: int
    r_squared: Array
    residual_std: Array
    no_damage_speed_std_error: Array
    crush_slope_std_error: Array
    residuals: Array
    equivalent_speed: Array
    average_crush: Array

    # kinds of the fields a table may not show (an undetermined scatter shows as text)
    field_kinds = MappingProxyType(
        {
            "residual_std": "speed",
            "no_damage_speed_std_error": "speed",
            "crush_slope_std_error": "angular_frequency",
            "residuals": "speed",
            "n_tests": "dimensionless",
            "degrees_of_freedom": "dimensionless",
            "r_squared": "dimensionless",
        }
    )

    def undetermined(self) -> dict[str, str]:
        """The scatter of a line through as many tests as it has parameters is unknown."""
        if self.degrees_of_freedom > 0:
            return {}
        params = self.n_tests - self.degrees_of_freedom
        why = (
            f"no residual degree of freedom ({self.n_tests} test{'s' if self.n_tests != 1 else ''}"
            f" for {params} parameter{'s' if params != 1 else ''}): the scatter is unknown"
        )
        fields = ["residual_std", "crush_slope_std_error"]
        if np.any(np.isinf(self.no_damage_speed_std_error)):  # 0 for a given b0: known
            fields.append("no_damage_speed_std_error")
        return dict.fromkeys(fields, why)


def fit_stiffness(
    mass: ArrayLike,
    impact_speed: ArrayLike,
    average_crush: ArrayLike,
    damage_width: ArrayLike,
    *,
    no_damage_speed: ArrayLike | None = None,
    restitution: ArrayLike = 0.0,
) -> StiffnessFit:
    """Campbell crash plot: least-squares line ``v_e = b0 + b1·C̄`` over a series.

    Regresses the (energy-equivalent) barrier speed of each test on its
    average residual crush (area/width, :func:`average_crush`) and turns the
    line into A, B, G for the series' mean mass and mean damage width. With
    ``no_damage_speed`` given, only the slope is fitted:
    ``b1 = Σ C̄ (v_e − b0) / Σ C̄²``.

    Use one vehicle model series of *separate* vehicles: repeated impacts of
    one vehicle accumulate crush and do not follow the model.

    Parameters
    ----------
    mass
        Test masses, kg, shape ``(..., n)``.
    impact_speed
        Barrier impact speeds, m/s, shape ``(..., n)``.
    average_crush
        Average residual crush of each test, m, shape ``(..., n)``.
    damage_width
        Damage widths, m, shape ``(..., n)`` or scalar.
    no_damage_speed
        ``b0``, m/s, to hold fixed; default: fitted.
    restitution
        ``k`` per test (default 0, Campbell's convention); see
        :func:`stiffness_from_test`.

    Returns
    -------
    StiffnessFit

    Raises
    ------
    InputError
        Too few tests (2 with a free ``b0``, 1 with a fixed one), all with
        the same crush (free ``b0``), or bad values.
    NoSolutionError
        The fitted slope is not positive or the intercept is negative: the
        series does not follow Campbell's model (fix ``b0``, or check the
        series).
    """
    ve = _equivalent_speed(impact_speed, restitution)
    c = check_nonnegative(average_crush, "average_crush", "m")
    m = check_positive(mass, "mass", "kg")
    width = check_positive(damage_width, "damage_width", "m")
    shape = np.broadcast_shapes(ve.shape, c.shape, m.shape, width.shape)
    if len(shape) == 0:
        raise InputError("average_crush", "a single number", reason="needs one value per test")
    ve, c, m, width = (np.broadcast_to(x, shape) for x in (ve, c, m, width))
    n = shape[-1]
    fixed = no_damage_speed is not None
    need = 1 if fixed else 2
    if n < need:
        raise InputError("n_tests", n, f">= {need} tests")
    c_mean = np.mean(c, axis=-1)
    v_mean = np.mean(ve, axis=-1)
    if fixed:
        b0 = np.broadcast_to(
            check_nonnegative(no_damage_speed, "no_damage_speed", "m/s"), shape[:-1]
        )
        scc = np.sum(c**2, axis=-1)
        if np.any(scc <= 0):
            raise InputError("average_crush", "all zero", reason="needs residual crush > 0")
        b1 = np.sum(c * (ve - b0[..., None]), axis=-1) / scc
    else:
        sxx = np.sum((c - c_mean[..., None]) ** 2, axis=-1)
        if np.any(sxx <= 1e-12 * np.maximum(np.sum(c**2, axis=-1), 1e-300)):
            raise InputError(
                "average_crush",
                "the same for every test",
                reason="a free b0 needs distinct crushes",
            )
        b1 = np.sum((c - c_mean[..., None]) * (ve - v_mean[..., None]), axis=-1) / sxx
        b0 = v_mean - b1 * c_mean
    if np.any(b1 <= 0):
        raise NoSolutionError(
            f"the fitted crush slope b1 = {float(np.min(b1)):g} 1/s is not positive: crush does not "
            "grow with speed in this series (repeated impacts of one vehicle?)"
        )
    if np.any(b0 < 0):
        raise NoSolutionError(
            f"the fitted no-damage speed b0 = {float(np.min(b0)):g} m/s is negative; "
            "give no_damage_speed (e.g. 5 mph) to fit the slope only"
        )
    residuals = ve - (b0[..., None] + b1[..., None] * c)
    ss_res = np.sum(residuals**2, axis=-1)
    ss_tot = np.sum((ve - v_mean[..., None]) ** 2, axis=-1)
    dof = n - need
    with np.errstate(divide="ignore", invalid="ignore"):
        r2 = np.where(ss_tot > 0, 1.0 - ss_res / np.where(ss_tot > 0, ss_tot, 1.0), 1.0)
    if dof > 0:
        s = np.sqrt(ss_res / dof)
        if fixed:
            se_b1 = s / np.sqrt(np.sum(c**2, axis=-1))
            se_b0 = np.zeros_like(s)
        else:
            se_b1 = s / np.sqrt(sxx)
            se_b0 = s * np.sqrt(1.0 / n + c_mean**2 / sxx)
    else:
        s = np.full(shape[:-1], np.inf)
        se_b1 = np.full(shape[:-1], np.inf)
        se_b0 = np.zeros(shape[:-1]) if fixed else np.full(shape[:-1], np.inf)
    m_ref = np.mean(m, axis=-1)
    w_ref = np.mean(width, axis=-1)
    coeffs = StiffnessCoefficients(
        stiffness_a=m_ref * b0 * b1 / w_ref,
        stiffness_b=m_ref * b1**2 / w_ref,
        stiffness_g=m_ref * b0**2 / (2.0 * w_ref),
        no_damage_speed=np.asarray(b0, dtype=float),
        crush_slope=b1,
        mass=m_ref,
        damage_width=w_ref,
    )
    return StiffnessFit(
        coefficients=coeffs,
        no_damage_speed=np.asarray(b0, dtype=float),
        crush_slope=b1,
        reference_mass=m_ref,
        reference_width=w_ref,
        n_tests=n,
        degrees_of_freedom=dof,
        r_squared=r2,
        residual_std=s,
        no_damage_speed_std_error=se_b0,
        crush_slope_std_error=se_b1,
        residuals=residuals,
        equivalent_speed=ve,
        average_crush=c,
    )


def delta_v_from_crush_energy(
    energy1: ArrayLike,
    energy2: ArrayLike,
    m1: ArrayLike,
    m2: ArrayLike,
    restitution: ArrayLike = 0.0,
) -> DeltaVFromEnergy:
    """Closing speed and both ΔV from the two vehicles' crush energies (CRASH3).

    The total ``E = E1 + E2`` is the energy dissipated,
    ``E = (1 − k²)/2 · m1 m2/(m1 + m2) · v_c²``, and
    ``Δv1 = (1 + k) m2/(m1 + m2) · v_c`` (:func:`crashrecon.core.collinear.delta_v_from_energy`).

    Parameters
    ----------
    energy1, energy2
        Crush energies, J (>= 0); ``energy2 = 0`` with ``m2 = inf`` for a
        rigid barrier.
    m1, m2
        Masses, kg (``m2`` may be ``inf``).
    restitution
        ``k`` in [0, 1); CRASH3 uses 0. Must match the convention with which
        the stiffness coefficients were fitted.

    Returns
    -------
    DeltaVFromEnergy
    """
    e1 = check_nonnegative(energy1, "energy1", "J")
    e2 = check_nonnegative(energy2, "energy2", "J")
    return delta_v_from_energy(e1 + e2, m1, m2, restitution)


# --------------------------------------------------------------------------- effective mass (CRASH3)


def effective_mass_ratio(radius_of_gyration: ArrayLike, moment_arm: ArrayLike) -> Array:
    """CRASH3's effective-mass ratio ``γ = k²/(k² + h²)`` (dimensionless, in (0, 1]).

    Parameters
    ----------
    radius_of_gyration
        Yaw radius of gyration ``k``, m (> 0).
    moment_arm
        Moment arm ``h`` of the collision force about the c.g., m (signed; only
        ``h²`` enters).
    """
    k = check_positive(radius_of_gyration, "radius_of_gyration", "m")
    h = check_finite(moment_arm, "moment_arm")
    k2 = k * k
    return k2 / (k2 + h * h)


def moment_arm(pdof: ArrayLike, x: ArrayLike, y: ArrayLike) -> Array:
    """Signed moment arm of a force through ``(x, y)`` from the direction ``pdof``, m.

    ``h = x sin(PDOF) + y cos(PDOF)``: the ``z`` moment per unit force about the
    c.g., positive counter-clockwise (the force on the vehicle points along
    ``(−cos PDOF, sin PDOF)`` in the body frame).

    Parameters
    ----------
    pdof
        Principal direction of force, rad, clockwise from the vehicle's heading
        (SAE J224: 0 frontal, π/2 from the right).
    x, y
        Point on the line of action (the damage centroid) in the body frame, m
        (x forward, y left, from the c.g.).
    """
    p = check_finite(pdof, "pdof")
    return check_finite(x, "x") * np.sin(p) + check_finite(y, "y") * np.cos(p)


@dataclass(frozen=True)
class DamageCentroid(Result):
    """Centroid of the crushed area of a piecewise-linear profile (SI).

    Attributes
    ----------
    along_width
        Position of the centroid along the damage width from the width's centre,
        m, positive towards the last point ``CN``.
    depth
        Depth of the centroid behind the undeformed face, m.
    crush_area
        Crushed area ``∫ C ds``, m².
    """

    along_width: Array
    depth: Array
    crush_area: Array


def damage_centroid(crush_profile: ArrayLike, damage_width: ArrayLike) -> DamageCentroid:
    """Centroid of the crushed area between the face and a piecewise-linear profile.

    Exact segment by segment (``h = L/(N−1)``, segment from ``s0`` to ``s0 + h``):
    ``∫ C ds = h (Ci + Cj)/2``, ``∫ s C ds = h [s0 (Ci + Cj)/2 + h (Ci + 2Cj)/6]``,
    ``∫ C²/2 ds = h (Ci² + Ci Cj + Cj²)/6``.

    Raises
    ------
    InputError
        As :func:`crush_energy`; a profile without crush (zero area).
    """
    c = _profile(crush_profile)
    width = check_positive(damage_width, "damage_width", "m")
    n = c.shape[-1]
    h = width / (n - 1)
    ci, cj = c[..., :-1], c[..., 1:]
    hh = h[..., None]
    s0 = np.arange(n - 1) * hh - width[..., None] / 2.0  # start of each segment
    area = h * np.sum(ci + cj, axis=-1) / 2.0
    if np.any(~(area > 0)):
        raise InputError("crush_profile", "all zero", reason="has no crush: no damage centroid")
    first = np.sum(hh * (s0 * (ci + cj) / 2.0 + hh * (ci + 2.0 * cj) / 6.0), axis=-1)
    depth = h * np.sum(ci * ci + ci * cj + cj * cj, axis=-1) / 6.0
    return DamageCentroid(along_width=first / area, depth=depth / area, crush_area=area)


@dataclass(frozen=True)
class CrushDeltaV(Result):
    """Closing speed and ΔVs from crush energies, with CRASH3's effective mass (SI).

    Attributes
    ----------
    closing_speed
        Closing speed of the damage centroids along the PDOF with the
        effective-mass correction, m/s.
    delta_v1, delta_v2
        ``|ΔV|`` of each c.g. with the correction, ``P/m_i``, m/s.
    closing_speed_uncorrected, delta_v1_uncorrected, delta_v2_uncorrected
        The same for ``γ = 1`` (central impact), m/s.
    effective_mass_ratio1, effective_mass_ratio2
        ``γ_i = k_i²/(k_i² + h_i²)`` (1 for a barrier).
    effective_mass1, effective_mass2
        ``γ_i m_i``, kg (``inf`` for a barrier).
    impulse
        ``P = (1 + k) m1e m2e/(m1e + m2e) v_c``, N·s.
    energy
        Total crush energy ``E1 + E2``, J.
    """

    closing_speed: Array
    delta_v1: Array
    delta_v2: Array
    closing_speed_uncorrected: Array
    delta_v1_uncorrected: Array
    delta_v2_uncorrected: Array
    effective_mass_ratio1: Array
    effective_mass_ratio2: Array
    effective_mass1: Array
    effective_mass2: Array
    impulse: Array
    energy: Array

    # kinds of the fields no table shows, for the Monte-Carlo statistics
    field_kinds = MappingProxyType(
        {
            "closing_speed_uncorrected": "speed",
            "delta_v1_uncorrected": "speed",
            "delta_v2_uncorrected": "speed",
            "effective_mass_ratio1": "dimensionless",
            "effective_mass_ratio2": "dimensionless",
            "effective_mass1": "mass",
            "effective_mass2": "mass",
            "impulse": "impulse",
            "energy": "energy",
        }
    )


def delta_v_from_crush_energy_effective(
    energy1: ArrayLike,
    energy2: ArrayLike,
    m1: ArrayLike,
    m2: ArrayLike,
    restitution: ArrayLike = 0.0,
    *,
    effective_mass_ratio1: ArrayLike = 1.0,
    effective_mass_ratio2: ArrayLike = 1.0,
) -> CrushDeltaV:
    """CRASH3's ΔV: the energy balance with effective masses ``γ_i m_i``, ΔV at each c.g.

    ``E1 + E2 = (1 − k²)/2 · m1e m2e/(m1e + m2e) · v_c²`` gives the closing speed
    of the damage centroids; the impulse ``P = (1 + k) m1e m2e/(m1e + m2e) v_c``
    changes each c.g. velocity by ``ΔV_i = P/m_i = γ_i Δv_ie``, with ``Δv_ie``
    the ΔV of the collinear impact of the effective masses
    (:func:`delta_v_from_crush_energy`, which also gives the uncorrected values).

    Parameters
    ----------
    energy1, energy2, m1, m2, restitution
        As :func:`delta_v_from_crush_energy` (``m2 = inf``: a rigid barrier).
    effective_mass_ratio1, effective_mass_ratio2
        ``γ_i`` in (0, 1] (:func:`effective_mass_ratio`); ``γ_2`` is not used
        against a barrier.

    Returns
    -------
    CrushDeltaV
    """
    g1 = check_in_range(effective_mass_ratio1, "effective_mass_ratio1", 0.0, 1.0)
    g2 = check_in_range(effective_mass_ratio2, "effective_mass_ratio2", 0.0, 1.0)
    if np.any(g1 <= 0) or np.any(g2 <= 0):
        raise InputError("effective_mass_ratio", 0.0, "(0, 1]")
    m1a = check_positive(m1, "m1", "kg")
    m2a = np.asarray(m2, dtype=float)
    barrier = np.isinf(m2a)
    m1e = g1 * m1a
    m2e = np.where(barrier, np.inf, g2 * m2a)
    plain = delta_v_from_crush_energy(energy1, energy2, m1a, m2a, restitution)
    eff = delta_v_from_crush_energy(energy1, energy2, m1e, m2e, restitution)
    impulse = m1e * eff.delta_v1  # = (1 + k) m1e m2e/(m1e + m2e) v_c
    with np.errstate(invalid="ignore"):
        dv2 = np.where(barrier, 0.0, impulse / np.where(barrier, 1.0, m2a))
    return CrushDeltaV(
        closing_speed=eff.closing_speed,
        delta_v1=impulse / m1a,
        delta_v2=dv2,
        closing_speed_uncorrected=plain.closing_speed,
        delta_v1_uncorrected=plain.delta_v1,
        delta_v2_uncorrected=plain.delta_v2,
        effective_mass_ratio1=np.asarray(g1, dtype=float),
        effective_mass_ratio2=np.where(barrier, 1.0, g2),
        effective_mass1=m1e,
        effective_mass2=m2e,
        impulse=impulse,
        energy=np.asarray(energy1, dtype=float) + np.asarray(energy2, dtype=float),
    )
