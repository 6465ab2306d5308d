"""Case-file analyses of crush energy (Campbell / CRASH3).

Three types:

- ``crush_energy``: energy and energy-equivalent speed (EES) of one vehicle's
  residual crush profile;
- ``crush_delta_v``: closing speed and ΔV of two vehicles (or one against a
  rigid barrier) from their crush energies;
- ``crush_stiffness_fit``: A, B, G from a series of rigid-barrier tests
  (Campbell's crash plot).
"""

from __future__ import annotations

import dataclasses
import math
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
from pydantic import Field, ValidationError, model_validator

from crashrecon.adapter import Adapter, CoreInputs
from crashrecon.analyses._common import ByName, read_yaw_inertia, v, yaw_inertia
from crashrecon.case import AnalysisSpec, Case, Quantity, StrictModel, register_analysis
from crashrecon.core import crush
from crashrecon.core._result import Result
from crashrecon.errors import CaseFileError, CrashReconError, InputError, excerpt
from crashrecon.output import AnalysisOutput, Check, FigureSpec, Table

REFERENCES = (
    "Campbell, K. L. (1974), Energy Basis for Collision Severity, SAE 740565.",
    "NHTSA (1981), CRASH3 User's Guide and Technical Manual, DOT HS 805 732.",
    "McHenry, B. G., The Algorithms of CRASH (average crush = crush area / width).",
)
ASSUMPTIONS = (
    "Force per unit width is linear in the residual crush, F/L = A + B·C (Campbell).",
    "The crush profile is piecewise linear between equally spaced measurements across "
    "the damage width (CRASH3).",
    "The crush is uniform over the height of the structure (CRASH3).",
    "A force at angle α to the normal of the face multiplies the energy by 1 + tan²α, "
    "for |α| ≤ 45° (CRASH3).",
)
METHOD = """Crush energy of an N-point profile, the exact integral of the piecewise-linear profile:
$$ E = (1 + tan²α) · L/(N−1) · Σ [A (C_i + C_j)/2 + B (C_i² + C_i C_j + C_j²)/6 + G],  G = A²/(2B) unless given
(for six points the CRASH3 formula L/5 · [A/2 (C1 + 2C2 + … + C6) + B/6 (…) + 5G]).
Energy-equivalent speed:
$$ EES = √(2E/m)"""


METHOD_EFFECTIVE = """
CRASH3's effective masses where the force has a moment arm h about the c.g. (k the yaw radius of gyration):
$$ γ_i = k_i² / (k_i² + h_i²),  m_ie = γ_i m_i,  h = x_c sin(PDOF) + y_c cos(PDOF)
with (x_c, y_c) the damage centroid in the body frame; the energy balance uses m_ie, each c.g. moves by the impulse:
$$ E_1 + E_2 = (1 − k²)/2 · m_1e m_2e/(m_1e + m_2e) · v_c²,  P = (1 + k) m_1e m_2e/(m_1e + m_2e) · v_c,  |ΔV_i| = P/m_i"""


class StiffnessRef(StrictModel):
    """Stiffness from the shipped database (``crashrecon stiffness`` lists it)."""

    test: int | None = Field(
        None, description="an NHTSA test number of a fitted series (its A, B drawn jointly)"
    )
    series: str | None = Field(None, description="a fitted series by its id")
    category: str | None = Field(None, description="a published CRASH3 stiffness category")

    @model_validator(mode="after")
    def _one(self):
        given = [k for k in ("test", "series", "category") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give one of test, series or category")
        return self

    def entry(self):
        from crashrecon.vehicles import find_stiffness

        return find_stiffness(test=self.test, series=self.series, category=self.category)


class CrushDamage(StrictModel):
    """One vehicle's measured damage and its stiffness coefficients."""

    crush_profile: list[Quantity("crush", ge=0.0)] = Field(
        description="residual crush depths C1 … CN, equally spaced across damage_width; "
        "C1 at the vehicle's left for front and rear damage, at its front for side damage"
    )
    damage_width: Quantity(
        "length",
        gt=0.0,
        description="Width L of the crushed zone, measured along the undeformed face, m.",
    )
    stiffness: StiffnessRef | None = Field(
        None,
        description="A and B from the shipped database instead of stiffness_a and stiffness_b: "
        "{test: 14} (a test of a fitted series), {series: 1979-ford-e150} or {category: ...}; "
        "a fitted series gives A and B as normal distributions with the regression's "
        "correlation, drawn together under --samples",
    )
    stiffness_a: Quantity(
        "force_per_width",
        ge=0.0,
        description="CRASH3 stiffness coefficient A: force per unit width at the onset of crush, N/m.",
    )
    stiffness_b: Quantity(
        "stiffness_per_width",
        gt=0.0,
        description="CRASH3 stiffness coefficient B: force per unit width per unit crush depth, N/m².",
    )
    force_angle: Quantity(
        "angle",
        ge=-math.pi / 4,
        le=math.pi / 4,
        description="Angle α between the collision force and the normal of the damaged face, -45° to 45°; enters as the factor 1 + tan²α, so its sign does not matter.",
    ) = 0.0
    stiffness_g: Quantity("force", ge=0.0) | None = Field(
        None,
        description="G, energy per unit width absorbed without residual crush, N; default "
        "A²/(2B) (Campbell); a given G is shown as given",
    )
    pdof: Quantity("angle") | None = Field(
        None,
        description="principal direction of force on this vehicle, clockwise from its "
        "heading (SAE J224: 0° frontal, 90° from the right); with damaged_face and "
        "face_distance it gives the moment arm h of CRASH3's effective mass",
    )
    damaged_face: Literal["front", "rear", "left", "right"] | None = Field(
        None, description="the damaged face, for the damage centroid (with pdof)"
    )
    face_distance: Quantity("length", gt=0.0) | None = Field(
        None,
        description="distance from the c.g. to the undeformed damaged face, m (front/rear: "
        "along x; sides: along y)",
    )
    damage_offset: Quantity("length") = Field(
        0.0,
        description="offset D of the centre of the damage width from the vehicle's "
        "centreline (front/rear, + left) or from the c.g. (sides, + forward), m (CRASH3's D)",
    )
    moment_arm: Quantity("length") | None = Field(
        None,
        description="moment arm h of the collision force about the c.g., m, given directly "
        "instead of pdof and the damage geometry (signed: + turns the vehicle "
        "counter-clockwise; only h² enters γ = k²/(k² + h²))",
    )

    @model_validator(mode="before")
    @classmethod
    def _from_database(cls, data: Any) -> Any:
        # `stiffness: {test: 14}` stands for stiffness_a and stiffness_b (see crashrecon.vehicles)
        if not isinstance(data, dict) or data.get("stiffness") is None:
            return data
        given = [k for k in ("stiffness_a", "stiffness_b", "stiffness_g") if k in data]
        if given:
            raise ValueError(f"give stiffness or {' and '.join(given)}, not both")
        try:
            ref = StiffnessRef.model_validate(data["stiffness"])
        except ValidationError:
            return data  # the field's own validation reports it, at its place
        from crashrecon.vehicles import stiffness_inputs

        try:
            entry = ref.entry()
        except CrashReconError as exc:
            raise ValueError(str(exc)) from None
        return {**data, **stiffness_inputs(entry)}

    def stiffness_correlation(self) -> float | None:
        """ρ(A, B) of a fitted series given by ``stiffness`` (None otherwise)."""
        if self.stiffness is None:
            return None
        return self.stiffness.entry().correlation

    @model_validator(mode="after")
    def _points(self):
        if len(self.crush_profile) < 2:
            raise ValueError("crush_profile needs at least 2 crush depths (CRASH3: 2, 4 or 6)")
        geometry = (self.pdof, self.damaged_face, self.face_distance)
        if self.moment_arm is not None and any(x is not None for x in geometry):
            raise ValueError(
                "give moment_arm, or pdof with damaged_face and face_distance, not both"
            )
        if any(x is not None for x in geometry) and any(x is None for x in geometry):
            raise ValueError(
                "the damage centroid's moment arm needs pdof, damaged_face and face_distance "
                "together (or give moment_arm)"
            )
        return self

    def values(self) -> dict[str, Any]:
        """The damage's values (SI) by field, as :func:`read_damage` reads them."""
        return {f: getattr(self, f) for f in ("crush_profile", *_DAMAGE_VALUES, "damaged_face")}

    def profile(self) -> np.ndarray:
        """Crush depths on the last axis (leading axes: Monte-Carlo draws)."""
        return _profile(self.values())


#: The values of a damage besides its crush depths and its face (a label).
_DAMAGE_VALUES = (
    "damage_width",
    "stiffness_a",
    "stiffness_b",
    "force_angle",
    "stiffness_g",
    "pdof",
    "face_distance",
    "damage_offset",
    "moment_arm",
)


def read_damage(x: CoreInputs, key: str, damage: CrushDamage, path: str) -> None:
    """Step (a) for a damage: its values under ``key…`` with their paths (``path.…``)."""
    x.read(f"{key}points", len(damage.crush_profile))
    for i, c in enumerate(damage.crush_profile):
        x.read(f"{key}crush_profile[{i}]", c, f"{path}.crush_profile[{i}]")
    for f in _DAMAGE_VALUES:
        value = getattr(damage, f)
        x.read(f"{key}{f}", value, None if value is None else f"{path}.{f}")
    x.read(f"{key}damaged_face", damage.damaged_face)


def damage_values(x: CoreInputs, key: str) -> dict[str, Any]:
    """The values of a damage that :func:`read_damage` read (drawn arrays or floats)."""
    return {
        "crush_profile": [x[f"{key}crush_profile[{i}]"] for i in range(x[f"{key}points"])],
        **{f: x[f"{key}{f}"] for f in (*_DAMAGE_VALUES, "damaged_face")},
    }


def _profile(d: dict[str, Any]) -> np.ndarray:
    return np.stack(np.broadcast_arrays(*(np.asarray(c, float) for c in d["crush_profile"])), -1)


def _has_moment_arm(d: dict[str, Any]) -> bool:
    """True where a damage gives CRASH3's moment arm (directly or from the PDOF)."""
    return d["moment_arm"] is not None or d["pdof"] is not None


def _centroid(d: dict[str, Any]) -> tuple[Any, Any, crush.DamageCentroid]:
    """Damage centroid ``(x, y)`` in the body frame (x forward, y left), m, and its parts."""
    cen = crush.damage_centroid(_profile(d), d["damage_width"])
    inward = d["face_distance"] - cen.depth  # from the c.g. to the centroid, along the normal
    lateral = d["damage_offset"] - cen.along_width  # C1 → CN runs along −y (or −x)
    face = d["damaged_face"]
    if face == "front":
        return inward, lateral, cen
    if face == "rear":
        return -inward, lateral, cen
    if face == "left":
        return lateral, inward, cen
    return lateral, -inward, cen


def _arm(d: dict[str, Any]) -> Any:
    """Moment arm h, m (given, or from the PDOF through the damage centroid)."""
    if d["moment_arm"] is not None:
        return d["moment_arm"]
    x, y, _ = _centroid(d)
    return crush.moment_arm(d["pdof"], x, y)


def _energy(d: dict[str, Any]) -> crush.CrushEnergy:
    return crush.crush_energy(
        _profile(d),
        d["damage_width"],
        d["stiffness_a"],
        d["stiffness_b"],
        force_angle=d["force_angle"],
        stiffness_g=d["stiffness_g"],
    )


def _implied(damage: CrushDamage | None, prefix: str) -> tuple[tuple[str, str, float], ...]:
    """A fitted series' A–B correlation, as a correlation of the two inputs."""
    rho = None if damage is None else damage.stiffness_correlation()
    if rho is None:
        return ()
    return ((f"{prefix}stiffness_a", f"{prefix}stiffness_b", rho),)


def _stiffness_notes(damages) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """Sources (for the references) and warnings of stiffness taken from the database."""
    from crashrecon.vehicles import describe

    refs, warns = [], []
    for label, d in damages:
        if d is None or d.stiffness is None:
            continue
        e = d.stiffness.entry()
        refs.append(f"Stiffness of {label}: {describe(e)}")
        if e.degrees_of_freedom is not None and e.degrees_of_freedom < 3:
            warns.append(
                f"stiffness of {label}: series {e.id} has {len(e.tests)} tests "
                f"({e.degrees_of_freedom} degree{'s' if e.degrees_of_freedom != 1 else ''} of "
                "freedom); the normal draws from its standard errors understate the "
                "uncertainty of so short a series (a Student t with that few degrees of "
                "freedom has much heavier tails)"
            )
        if e.face and d.damaged_face not in (None, e.face):
            warns.append(
                f"stiffness of {label}: series {e.id} is of the {e.face}, the damage is on the "
                f"{d.damaged_face}"
            )
    return tuple(refs), tuple(warns)


def _source_row(damage: CrushDamage) -> tuple[tuple, ...]:
    if damage.stiffness is None:
        return ()
    e = damage.stiffness.entry()
    tests = f" (NHTSA tests {', '.join(map(str, e.tests))})" if e.tests else ""
    return (("stiffness A, B from", f"{e.kind} {e.id}{tests}"),)


def _source_cells(spec) -> tuple[tuple, ...]:
    rows = [_source_row(d) if d is not None else () for d in (spec.damage_1, spec.damage_2)]
    if not any(rows):
        return ()
    cells = [r[0][1] if r else None for r in rows]
    return (("stiffness A, B from", cells[0], None if spec.wall else cells[1]),)


def _simpson_check(d: dict[str, Any], r: crush.CrushEnergy) -> Check:
    """Closed form against Simpson's rule on each segment (exact for the quadratic integrand)."""
    c = _profile(d)
    a, b = np.asarray(d["stiffness_a"]), np.asarray(d["stiffness_b"])
    g = np.asarray(r.stiffness_g)
    n = c.shape[-1]
    h = np.asarray(d["damage_width"]) / (n - 1)

    def q(x):
        return a[..., None] * x + 0.5 * b[..., None] * x**2 + g[..., None]

    ci, cj = c[..., :-1], c[..., 1:]
    simpson = h / 6.0 * np.sum(q(ci) + 4.0 * q(0.5 * (ci + cj)) + q(cj), axis=-1)
    direct = simpson * r.correction_factor
    return Check(
        "closed form equals the integral of A·C + B·C²/2 + G over the profile",
        np.isclose(r.energy, direct, rtol=1e-9, atol=0.0),  # per draw under Monte Carlo
        v(r.energy, "energy"),
        v(direct, "energy"),
        "1e-9 relative",
        "Simpson's rule per segment, exact for a piecewise-quadratic integrand",
    )


def g_rows(damage: CrushDamage, g: Any) -> tuple[tuple, ...]:
    """The G row(s): A²/(2B) where it is that, the given G and A²/(2B) beside it otherwise."""
    if damage.stiffness_g is None:
        return (("G = A²/(2B)", v(g, "force")),)
    a, b = np.asarray(damage.stiffness_a, float), np.asarray(damage.stiffness_b, float)
    return (("G (given)", v(g, "force")), ("A²/(2B), for comparison", v(a * a / (2 * b), "force")))


def _energy_rows(label: str, r: crush.CrushEnergy, ees, damage: CrushDamage) -> tuple[tuple, ...]:
    return (
        (f"crush energy {label}".strip(), v(r.energy, "energy")),
        (f"EES {label}".strip(), v(ees, "speed")),
        ("average crush (area/width)", v(r.average_crush, "crush")),
        ("force-direction factor 1 + tan²α", v(r.correction_factor)),
        ("energy without the factor", v(r.energy_normal, "energy")),
        *g_rows(damage, r.stiffness_g),
        *_source_row(damage),
    )


class CrushEnergySpec(CrushDamage, AnalysisSpec):
    """Crush energy and EES of one vehicle's damage profile."""

    vehicle_fields = ("vehicle",)
    type: Literal["crush_energy"]
    vehicle: str = Field(
        description="Name of the damaged vehicle (in vehicles:); its mass gives the EES."
    )

    def implied_correlations(self):
        return _implied(self, "")


@dataclasses.dataclass(frozen=True)
class CrushEnergyResult(ByName, Result):
    """Crush energy of one damage profile and its energy-equivalent speed (m/s)."""

    field_kinds = MappingProxyType({"energy_equivalent_speed": "speed"})

    crush_energy: crush.CrushEnergy
    energy_equivalent_speed: Any


@register_analysis("crush_energy", CrushEnergySpec, "Crush energy and EES from a crush profile")
class CrushEnergyAdapter(Adapter):
    def inputs(self, spec: CrushEnergySpec, case: Case) -> CoreInputs:
        x = CoreInputs()
        x.read("mass", case.vehicle(spec.vehicle).mass, f"vehicles.{spec.vehicle}.mass")
        read_damage(x, "", spec, f"analyses.{spec.name}")
        return x

    def compute(self, x: CoreInputs) -> CrushEnergyResult:
        r = _energy(damage_values(x, ""))
        return CrushEnergyResult(r, crush.energy_equivalent_speed(r.energy, x.mass))

    def checks(
        self, spec: CrushEnergySpec, case: Case, x: CoreInputs, res: CrushEnergyResult
    ) -> tuple[Check, ...]:
        r, ees = res.crush_energy, res.energy_equivalent_speed
        back = 0.5 * x.mass * ees**2
        return (
            _simpson_check(damage_values(x, ""), r),
            Check(
                "kinetic energy at the EES equals the crush energy",
                np.isclose(back, r.energy, rtol=1e-12, atol=0.0),  # per draw under Monte Carlo
                v(back, "energy"),
                v(r.energy, "energy"),
                "1e-12 relative",
            ),
        )

    def present(
        self, spec: CrushEnergySpec, case: Case, x: CoreInputs, res: CrushEnergyResult
    ) -> AnalysisOutput:
        r, ees = res.crush_energy, res.energy_equivalent_speed
        notes = _stiffness_notes(((spec.vehicle, spec),))
        table = Table(
            f"Crush energy of {spec.vehicle} ({r.n_points}-point profile)",
            ("quantity", "value"),
            _energy_rows("", r, ees, spec),
        )
        figures = (
            FigureSpec(
                "crush-profile",
                "Crush profile across the damage width",
                lambda units: _plot_profile(((spec.vehicle, spec),), units),
            ),
        )
        return AnalysisOutput(
            name=spec.name,
            type=spec.type,
            title=spec.title or f"Crush energy of {spec.vehicle}",
            result=res,
            tables=(table,),
            checks=self.checks(spec, case, x, res),
            warnings=_warnings(r) + notes[1],
            method=METHOD,
            assumptions=ASSUMPTIONS,
            references=REFERENCES + notes[0],
            figures=figures,
        )


def _warnings(r: crush.CrushEnergy) -> tuple[str, ...]:
    if r.n_points not in (2, 4, 6):
        return (
            f"{r.n_points} crush depths: CRASH3 defines 2, 4 or 6; the same trapezoidal "
            "rule is used",
        )
    return ()


def _plot_profile(items, units: str):
    from crashrecon.plots.crush import crush_profiles

    return crush_profiles(items, units)


class CrushDeltaVSpec(AnalysisSpec):
    """Closing speed and ΔV from both vehicles' crush energies."""

    vehicle_fields = ("vehicle_1", "vehicle_2")
    type: Literal["crush_delta_v"]
    vehicle_1: str = Field(
        description="Name of the first vehicle (in vehicles:), whose damage is damage_1."
    )
    vehicle_2: str | None = Field(
        None,
        description="Name of the second vehicle, whose damage is damage_2; omit it with wall: true.",
    )
    wall: bool = Field(
        False, description="true: vehicle 1 struck a rigid barrier (no damage_2, infinite mass)."
    )
    damage_1: CrushDamage = Field(
        description="Vehicle 1's measured crush and its stiffness coefficients (see CrushDamage)."
    )
    damage_2: CrushDamage | None = Field(
        None,
        description="Vehicle 2's measured crush and its stiffness coefficients (see CrushDamage).",
    )
    restitution: Quantity(
        "dimensionless",
        ge=0.0,
        le=1.0,
        plausible="restitution",
        description="Coefficient of restitution k of the impact, 0 (plastic, CRASH3's usual choice) to 1.",
    ) = 0.0

    def implied_correlations(self):
        return _implied(self.damage_1, "damage_1.") + _implied(self.damage_2, "damage_2.")

    @model_validator(mode="after")
    def _partner(self):
        if self.wall and (self.vehicle_2 is not None or self.damage_2 is not None):
            raise ValueError("give vehicle_2 and damage_2, or wall: true, not both")
        if not self.wall and (self.vehicle_2 is None or self.damage_2 is None):
            raise ValueError(
                "vehicle_2 and damage_2 are needed (or set wall: true for a rigid barrier)"
            )
        return self


def _effective_mass(x: CoreInputs, i: int) -> tuple[Any, Any, Any] | None:
    """``(γ, h, k_z)`` of vehicle ``i``, or ``None`` where its damage gives no moment arm."""
    d = damage_values(x, f"d{i}.")
    if not _has_moment_arm(d):
        return None
    k_z = np.sqrt(yaw_inertia(x, i) / x[f"m{i}"])
    h = _arm(d)
    try:
        gamma = crush.effective_mass_ratio(k_z, h)
    except InputError as exc:
        raise CaseFileError(str(exc), location=f"{x[f'where{i}']}.moment_arm") from None
    return gamma, h, k_z


def _effective_rows(
    label_1: str, label_2: str, x: CoreInputs, damages: tuple, eff: list[Any]
) -> tuple[tuple, ...]:
    """Per-vehicle rows of the effective-mass correction (None cells where not applied)."""

    def cells(get, kind="dimensionless"):
        out = []
        for i in range(2):
            ok = eff[i] is not None and damages[i] is not None
            out.append(v(get(i), kind) if ok else None)
        return tuple(out)

    def centroid(i, part):
        d = damages[i]
        if d is None or d["moment_arm"] is not None or d["pdof"] is None:
            return None
        x, y, cen = _centroid(d)
        lateral = y if d["damaged_face"] in ("front", "rear") else x
        return {"offset": lateral, "depth": cen.depth}[part]

    rows = []
    if any(d is not None and d["pdof"] is not None and d["moment_arm"] is None for d in damages):
        rows.append(
            (
                "PDOF (clockwise from the front)",
                *(
                    None if d is None or d["pdof"] is None else v(d["pdof"], "angle")
                    for d in damages
                ),
            )
        )
        rows.append(
            (
                "damage offset (centroid from the centreline, + left; sides: from the c.g., "
                "+ forward)",
                *(
                    None if centroid(i, "offset") is None else v(centroid(i, "offset"), "length")
                    for i in range(2)
                ),
            )
        )
        rows.append(
            (
                "depth of the damage centroid behind the face",
                *(
                    None if centroid(i, "depth") is None else v(centroid(i, "depth"), "crush")
                    for i in range(2)
                ),
            )
        )
    rows += [
        ("moment arm h", *cells(lambda i: eff[i][1], "length")),
        ("yaw radius of gyration k", *cells(lambda i: eff[i][2], "length")),
        ("effective-mass ratio γ = k²/(k² + h²)", *cells(lambda i: eff[i][0])),
    ]
    return tuple(rows)


@dataclasses.dataclass(frozen=True)
class CrushDeltaVResult(ByName, Result):
    """Closing speed and ΔV from the crush energies, with each damage's crush energy
    (``crush_energy_2`` None against a wall)."""

    delta_v: crush.CrushDeltaV
    crush_energy_1: crush.CrushEnergy
    crush_energy_2: crush.CrushEnergy | None


@register_analysis(
    "crush_delta_v", CrushDeltaVSpec, "Closing speed and ΔV from both crush energies (CRASH3)"
)
class CrushDeltaVAdapter(Adapter):
    def inputs(self, spec: CrushDeltaVSpec, case: Case) -> CoreInputs:
        p = f"analyses.{spec.name}"
        x = CoreInputs()
        x.read("wall", spec.wall)
        x.read("m1", case.vehicle(spec.vehicle_1).mass, f"vehicles.{spec.vehicle_1}.mass")
        pairs = [(1, spec.vehicle_1, spec.damage_1)]
        if spec.wall:
            x.read("m2", math.inf)
        else:
            x.read("m2", case.vehicle(spec.vehicle_2).mass, f"vehicles.{spec.vehicle_2}.mass")
            pairs.append((2, str(spec.vehicle_2), spec.damage_2))
        for i, name, damage in pairs:
            read_damage(x, f"d{i}.", damage, f"{p}.damage_{i}")
            x.read(f"where{i}", f"{spec.name}.damage_{i}")  # the location of its errors
            if _has_moment_arm(damage.values()):
                read_yaw_inertia(x, i, case.vehicle(name), name)
        x.read("restitution", spec.restitution, f"{p}.restitution")
        return x

    def compute(self, x: CoreInputs) -> CrushDeltaVResult:
        e1 = _energy(damage_values(x, "d1."))
        e2 = None if x.wall else _energy(damage_values(x, "d2."))
        eff = [_effective_mass(x, 1), None if x.wall else _effective_mass(x, 2)]
        r = crush.delta_v_from_crush_energy_effective(
            e1.energy,
            0.0 if e2 is None else e2.energy,
            x.m1,
            x.m2,
            x.restitution,
            effective_mass_ratio1=1.0 if eff[0] is None else eff[0][0],
            effective_mass_ratio2=1.0 if eff[1] is None else eff[1][0],
        )
        return CrushDeltaVResult(r, e1, e2)

    def checks(
        self, spec: CrushDeltaVSpec, case: Case, x: CoreInputs, res: CrushDeltaVResult
    ) -> tuple[Check, ...]:
        r, e1, e2 = res.delta_v, res.crush_energy_1, res.crush_energy_2
        energy_2 = 0.0 if e2 is None else e2.energy
        k = np.asarray(x.restitution, dtype=float)
        m1e, m2e = r.effective_mass1, r.effective_mass2
        mu = m1e if x.wall else m1e * m2e / (m1e + m2e)
        dissipated = 0.5 * (1.0 - k**2) * mu * r.closing_speed**2
        corrected = _has_moment_arm(damage_values(x, "d1.")) or (
            not x.wall and _has_moment_arm(damage_values(x, "d2."))
        )
        checks = [
            Check(
                "energy dissipated at the closing speed equals the crush energies"
                + (" (effective masses)" if corrected else ""),
                # per draw under Monte Carlo
                np.isclose(dissipated, e1.energy + energy_2, rtol=1e-12, atol=0.0),
                v(dissipated, "energy"),
                v(e1.energy + energy_2, "energy"),
                "1e-12 relative",
            )
        ]
        if not x.wall:
            checks.append(
                Check(
                    "momentum: m1·|ΔV1| = m2·|ΔV2|",
                    np.isclose(x.m1 * r.delta_v1, x.m2 * r.delta_v2, rtol=1e-12, atol=0.0),
                    v(x.m1 * r.delta_v1, "impulse"),
                    v(x.m2 * r.delta_v2, "impulse"),
                    "1e-12 relative",
                )
            )
        return tuple(checks)

    def present(
        self, spec: CrushDeltaVSpec, case: Case, x: CoreInputs, res: CrushDeltaVResult
    ) -> AnalysisOutput:
        return _present_delta_v(spec, x, res, self.checks(spec, case, x, res))


def _present_delta_v(
    spec: CrushDeltaVSpec, x: CoreInputs, res: CrushDeltaVResult, checks: tuple
) -> AnalysisOutput:
    r, e1, e2 = res.delta_v, res.crush_energy_1, res.crush_energy_2
    m1, m2 = x.m1, x.m2
    label_2 = "wall" if spec.wall else str(spec.vehicle_2)
    energy_2 = 0.0 if e2 is None else e2.energy
    values = (damage_values(x, "d1."), None if spec.wall else damage_values(x, "d2."))
    eff = [_effective_mass(x, 1), None if spec.wall else _effective_mass(x, 2)]
    corrected = any(e is not None for e in eff)
    k = np.asarray(x.restitution, dtype=float)
    impact_rows: list[tuple] = [
        ("total crush energy", v(e1.energy + energy_2, "energy")),
        ("restitution k", v(k)),
    ]
    if corrected:
        impact_rows += [
            ("closing speed (effective masses, CRASH3)", v(r.closing_speed, "speed")),
            (f"|ΔV| {spec.vehicle_1} (effective masses)", v(r.delta_v1, "speed")),
            (f"|ΔV| {label_2} (effective masses)", v(r.delta_v2, "speed")),
            (
                "closing speed without the correction (γ = 1)",
                v(r.closing_speed_uncorrected, "speed"),
            ),
            (f"|ΔV| {spec.vehicle_1} without the correction", v(r.delta_v1_uncorrected, "speed")),
            (f"|ΔV| {label_2} without the correction", v(r.delta_v2_uncorrected, "speed")),
        ]
    else:
        impact_rows += [
            ("closing speed", v(r.closing_speed, "speed")),
            (f"|ΔV| {spec.vehicle_1}", v(r.delta_v1, "speed")),
            (f"|ΔV| {label_2}", v(r.delta_v2, "speed")),
        ]
    tables = [
        Table(
            "Crush energies",
            ("quantity", spec.vehicle_1, label_2),
            (
                (
                    "crush energy",
                    v(e1.energy, "energy"),
                    None if e2 is None else v(e2.energy, "energy"),
                ),
                (
                    "EES",
                    v(crush.energy_equivalent_speed(e1.energy, m1), "speed"),
                    None
                    if e2 is None
                    else v(crush.energy_equivalent_speed(e2.energy, m2), "speed"),
                ),
                (
                    "average crush",
                    v(e1.average_crush, "crush"),
                    None if e2 is None else v(e2.average_crush, "crush"),
                ),
                *_source_cells(spec),
            ),
        ),
        Table("Impact", ("quantity", "value"), tuple(impact_rows)),
    ]
    if corrected:
        tables.insert(
            1,
            Table(
                "Effective mass (CRASH3)",
                ("quantity", spec.vehicle_1, label_2),
                _effective_rows(spec.vehicle_1, label_2, x, values, eff),
            ),
        )
    damages = [(spec.vehicle_1, spec.damage_1)]
    if not spec.wall:
        damages.append((label_2, spec.damage_2))
    notes = _stiffness_notes(((spec.vehicle_1, spec.damage_1), (label_2, spec.damage_2)))
    warnings = _warnings(e1) + (() if e2 is None else _warnings(e2)) + notes[1]
    if np.any(k > 0):
        warnings += (
            "With k > 0 the crush energies are taken as the energy dissipated; the stiffness "
            "coefficients must have been fitted with the same restitution (Ziernicki & Rose 2005).",
        )
    return AnalysisOutput(
        name=spec.name,
        type=spec.type,
        title=spec.title or f"ΔV from crush: {spec.vehicle_1} and {label_2}",
        result=res,
        tables=tuple(tables),
        checks=checks,
        warnings=warnings,
        method=METHOD
        + "\nClosing speed and ΔV from the summed energy (collinear impact with restitution):\n"
        "$$ E_1 + E_2 = (1 − k²)/2 · m_1 m_2/(m_1 + m_2) · v_c²,  |Δv_1| = (1 + k) m_2/(m_1 + m_2) · v_c"
        + (METHOD_EFFECTIVE if corrected else ""),
        assumptions=(
            *ASSUMPTIONS,
            "Collinear central impact: the principal forces are along one line through both c.g."
            if not corrected
            else "The principal forces act along one line through both damage centroids in the "
            "PDOF's direction; off a c.g. the vehicle's effective mass γ m (CRASH3) takes part.",
        ),
        references=(
            *REFERENCES,
            "Source paper §2–4 (E_v in terms of the closing speed).",
            *notes[0],
        ),
        figures=(
            FigureSpec(
                "crush-profiles",
                "Crush profiles",
                lambda units: _plot_profile(tuple(damages), units),
            ),
        ),
    )


class BarrierTestSpec(StrictModel):
    """One rigid-barrier test of the series."""

    nhtsa_test: int | None = Field(
        None,
        description="an NHTSA test of the shipped crush table (`crashrecon vehicles`): its mass, "
        "speed, damage width and crush profile are taken from it",
    )
    test: str = Field(
        "", description="Label of the test (e.g. the NHTSA test number), shown in tables."
    )
    mass: Quantity(
        "mass", gt=0.0, plausible="vehicle_mass", description="Test mass of the vehicle, kg."
    )
    speed: Quantity("speed", gt=0.0, description="Impact speed into the rigid barrier.")
    damage_width: Quantity(
        "length",
        gt=0.0,
        description="Width of the crushed zone, m (usually the vehicle's width for a full frontal test).",
    )
    crush_profile: (
        list[
            Quantity(
                "crush",
                ge=0.0,
                description="Residual crush depths C1 ... CN, equally spaced across damage_width (or give average_crush).",
            )
        ]
        | None
    ) = None
    average_crush: (
        Quantity(
            "crush",
            ge=0.0,
            description="Mean residual crush depth over damage_width (instead of crush_profile).",
        )
        | None
    ) = None
    restitution: Quantity(
        "dimensionless",
        ge=0.0,
        le=1.0,
        plausible="restitution",
        description="Coefficient of restitution of the test (rebound speed over impact speed); 0 ignores the rebound energy.",
    ) = 0.0

    @model_validator(mode="before")
    @classmethod
    def _from_table(cls, data: Any) -> Any:
        if not isinstance(data, dict) or data.get("nhtsa_test") is None:
            return data
        given = [
            k
            for k in ("mass", "speed", "damage_width", "crush_profile", "average_crush")
            if k in data
        ]
        if given:
            raise ValueError(f"give nhtsa_test or {', '.join(given)}, not both")
        from crashrecon.vehicles import barrier_tests

        number = data["nhtsa_test"]
        found = [t for t in barrier_tests() if t.test == number]
        if not found:
            raise ValueError(
                f"nhtsa_test: {excerpt(number)} is not in the shipped crush table "
                "(`crashrecon vehicles` lists it)"
            )
        t = found[0]
        if t.damage_width is None:
            raise ValueError(f"nhtsa_test: test {t.test} ({t.label}) has no damage width recorded")
        return {
            "test": f"NHTSA {t.test}",
            **data,
            "mass": f"{t.mass!r} kg",
            "speed": f"{t.speed!r} m/s",
            "damage_width": f"{t.damage_width!r} m",
            "crush_profile": [f"{c!r} m" for c in t.crush_profile],
        }

    @model_validator(mode="after")
    def _crush_once(self):
        if (self.crush_profile is None) == (self.average_crush is None):
            raise ValueError("give crush_profile or average_crush (one of them)")
        if self.crush_profile is not None and len(self.crush_profile) < 2:
            raise ValueError("crush_profile needs at least 2 crush depths")
        return self


class StiffnessFitSpec(AnalysisSpec):
    """A, B, G from a series of rigid-barrier tests (Campbell's crash plot)."""

    type: Literal["crush_stiffness_fit"]
    tests: list[BarrierTestSpec] = Field(
        description="The rigid-barrier tests of the series (see BarrierTestSpec), at least two (one with no_damage_speed)."
    )
    no_damage_speed: (
        Quantity(
            "speed",
            ge=0.0,
            description="Impact speed below which no residual crush remains (b0 of the crash plot, e.g. '8 km/h'): fixes the intercept, so one test suffices.",
        )
        | None
    ) = None

    @model_validator(mode="after")
    def _enough(self):
        need = 1 if self.no_damage_speed is not None else 2
        if len(self.tests) < need:
            raise ValueError(f"tests: needs at least {need} test(s)")
        return self


def _column(values: list[Any]) -> np.ndarray:
    """Per-test values on the last axis (leading axes: Monte-Carlo draws)."""
    return np.stack(np.broadcast_arrays(*(np.asarray(x, float) for x in values)), -1)


_TEST_VALUES = ("mass", "speed", "damage_width", "average_crush", "restitution")


@register_analysis(
    "crush_stiffness_fit",
    StiffnessFitSpec,
    "Campbell A, B, G from rigid-barrier tests (crash plot)",
)
class StiffnessFitAdapter(Adapter):
    def inputs(self, spec: StiffnessFitSpec, case: Case) -> CoreInputs:
        p = f"analyses.{spec.name}"
        x = CoreInputs()
        x.read("tests", len(spec.tests))
        for i, t in enumerate(spec.tests):
            q = f"{p}.tests[{i}]"
            for f in _TEST_VALUES:
                value = getattr(t, f)
                x.read(f"{i}.{f}", value, None if value is None else f"{q}.{f}")
            profile = t.crush_profile or ()
            x.read(f"{i}.points", len(profile))
            for k, c in enumerate(profile):
                x.read(f"{i}.crush_profile[{k}]", c, f"{q}.crush_profile[{k}]")
        value = spec.no_damage_speed
        x.read("no_damage_speed", value, None if value is None else f"{p}.no_damage_speed")
        return x

    def compute(self, x: CoreInputs) -> crush.StiffnessFit:
        tests = range(x.tests)

        def mean_crush(i: int) -> Any:
            if x[f"{i}.average_crush"] is not None:
                return np.asarray(x[f"{i}.average_crush"], dtype=float)
            return crush.average_crush(
                _column([x[f"{i}.crush_profile[{k}]"] for k in range(x[f"{i}.points"])])
            )

        return crush.fit_stiffness(
            _column([x[f"{i}.mass"] for i in tests]),
            _column([x[f"{i}.speed"] for i in tests]),
            _column([mean_crush(i) for i in tests]),
            _column([x[f"{i}.damage_width"] for i in tests]),
            no_damage_speed=x.no_damage_speed,
            restitution=_column([x[f"{i}.restitution"] for i in tests]),
        )

    def checks(
        self, spec: StiffnessFitSpec, case: Case, x: CoreInputs, fit: crush.StiffnessFit
    ) -> tuple[Check, ...]:
        c = fit.coefficients
        # Uniform crush at the mean of the series: E = m (b0 + b1 C)²/2 by construction.
        c_mid = np.mean(fit.average_crush, axis=-1)
        e_mid = crush.crush_energy(
            np.stack([c_mid, c_mid], -1), c.damage_width, c.stiffness_a, c.stiffness_b
        ).energy
        line = fit.no_damage_speed + fit.crush_slope * c_mid
        ees = crush.energy_equivalent_speed(e_mid, c.mass)
        return (
            Check(
                "coefficients reproduce the line: EES of a uniform crush = b0 + b1·C",
                np.isclose(ees, line, rtol=1e-12, atol=0.0),  # per draw under Monte Carlo
                v(ees, "speed"),
                v(line, "speed"),
                "1e-12 relative",
                "at the series' mean crush, reference mass and width",
            ),
            Check(
                "fit quality r²",
                None,
                v(fit.r_squared),
                None,
                "",
                "informative; below ~0.9 the series hardly follows Campbell's model",
            ),
        )

    def present(
        self, spec: StiffnessFitSpec, case: Case, x: CoreInputs, fit: crush.StiffnessFit
    ) -> AnalysisOutput:
        return _present_fit(spec, fit, self.checks(spec, case, x, fit))


def _present_fit(spec: StiffnessFitSpec, fit: crush.StiffnessFit, checks: tuple) -> AnalysisOutput:
    tests = spec.tests
    c = fit.coefficients
    names = [t.test or f"test {i + 1}" for i, t in enumerate(tests)]
    fixed_b0 = spec.no_damage_speed is not None
    # With as many parameters as tests the scatter is unknown: the core's inf is not a value.
    undetermined = (
        f"not determined ({fit.n_tests} test{'s' if fit.n_tests != 1 else ''}, "
        f"{fit.n_tests - fit.degrees_of_freedom} parameter"
        f"{'s' if fit.n_tests - fit.degrees_of_freedom != 1 else ''})"
    )

    def spread(value: Any, kind: str) -> Any:
        return v(value, kind) if fit.degrees_of_freedom > 0 else undetermined

    per_test = Table(
        "Tests",
        ("test", "speed regressed", "average crush", "line b0 + b1·C", "residual"),
        tuple(
            (
                names[i],
                v(fit.equivalent_speed[..., i], "speed"),
                v(fit.average_crush[..., i], "crush"),
                v(fit.equivalent_speed[..., i] - fit.residuals[..., i], "speed"),
                v(fit.residuals[..., i], "speed"),
            )
            for i in range(len(tests))
        ),
        note="speed regressed = v·√(1 − k²) (v when k = 0, Campbell's convention)",
    )
    result_table = Table(
        "Stiffness coefficients",
        ("quantity", "value"),
        (
            ("no-damage speed b0", v(fit.no_damage_speed, "speed")),
            (
                "b0 standard error",
                "none (b0 given)" if fixed_b0 else spread(fit.no_damage_speed_std_error, "speed"),
            ),
            ("slope b1", v(fit.crush_slope, "angular_frequency")),
            ("b1 standard error", spread(fit.crush_slope_std_error, "angular_frequency")),
            ("A = m b0 b1 / L", v(c.stiffness_a, "force_per_width")),
            ("B = m b1² / L", v(c.stiffness_b, "stiffness_per_width")),
            ("G = A²/(2B)", v(c.stiffness_g, "force")),
            *_covariance_rows(fit, undetermined),
            ("reference mass (mean)", v(fit.reference_mass, "mass")),
            ("reference damage width (mean)", v(fit.reference_width, "length")),
            ("tests", str(fit.n_tests)),
            ("degrees of freedom", str(fit.degrees_of_freedom)),
            ("r²", v(fit.r_squared)),
            ("residual standard deviation", spread(fit.residual_std, "speed")),
        ),
        note="b1 in 1/s (speed per crush); 1 mph/in = 17.6 1/s",
    )
    warnings = []
    if fit.degrees_of_freedom == 0:
        warnings.append(
            "as many parameters as tests: the line passes through every point and its "
            "uncertainty is unknown (standard errors not determined)"
        )
    if np.any(fit.r_squared < 0.9):
        warnings.append(
            "r² < 0.9: check the series (repeated impacts of one vehicle accumulate crush)"
        )
    return AnalysisOutput(
        name=spec.name,
        type=spec.type,
        title=spec.title or "Crush stiffness from barrier tests",
        result=fit,
        tables=(result_table, per_test),
        checks=checks,
        warnings=tuple(warnings),
        method="Least-squares line of the barrier speed on the average residual crush:\n"
        "$$ v = b_0 + b_1 C,  A = m b_0 b_1/L,  B = m b_1²/L,  G = m b_0²/(2L)\n"
        "with the series' mean mass m and mean damage width L. With a given b0 only\n"
        "$$ b_1 = Σ C (v − b_0) / Σ C²",
        assumptions=(
            "Separate vehicles of one model series; the crush grows linearly with the speed.",
            "The barrier is rigid and the impact full-width and perpendicular.",
            "All of m v²/2 is absorbed in crush unless a restitution is given per test.",
        ),
        references=REFERENCES,
        figures=(
            FigureSpec(
                "crash-plot",
                "Speed against average crush",
                lambda units: _plot_fit(names, fit, units),
            ),
        ),
    )


def _covariance_rows(fit: crush.StiffnessFit, undetermined: str) -> tuple[tuple, ...]:
    """Standard errors of A and B and their correlation (the regression's joint covariance)."""
    if fit.degrees_of_freedom < 1:
        return (("A, B standard errors and ρ(A, B)", undetermined),)
    from crashrecon.core.vehicle_data import stiffness_covariance

    cov = stiffness_covariance(fit)
    return (
        ("A standard error", v(cov.stiffness_a_sd, "force_per_width")),
        ("B standard error", v(cov.stiffness_b_sd, "stiffness_per_width")),
        ("correlation ρ(A, B)", v(cov.correlation)),
    )


def _plot_fit(names, fit, units: str):
    from crashrecon.plots.crush import crash_plot

    return crash_plot(names, fit, units)
