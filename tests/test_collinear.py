"""Collinear impact (paper §2–4): worked numbers, inverse forms and the laws."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from crashrecon.core import collinear
from crashrecon.core.constants import KILOPOND, TECHNICAL_MASS_UNIT
from crashrecon.errors import CrashReconError, InputError

M_CAR = 200 * TECHNICAL_MASS_UNIT  # §7: 200 kp·s²/m = 1961.33 kg
KMH = 1 / 3.6

masses = st.floats(1.0, 1e5)
speeds = st.floats(-60.0, 60.0)
ks = st.floats(0.0, 1.0)


def test_seed_s7_final_velocities():  # §7 prints v1' = 7.78, v2' = 8.89 m/s (2 decimals)
    r = collinear.impact(M_CAR, 40 * KMH, M_CAR, 20 * KMH, 0.2)
    assert r.common_velocity == pytest.approx(8.333, abs=5e-4)  # printed 8.333
    assert r.v1_after == pytest.approx(7.78, abs=5e-3)
    assert r.v2_after == pytest.approx(8.89, abs=5e-3)
    assert r.separation_speed == pytest.approx(1.11, abs=5e-3)  # printed 1.11 = k·5.56


def test_seed_s7_energy_loss():
    # seed-methods §7: m/4 (1 − k²)(v1 − v2)² = 1481 m·kp; the paper prints 1478.4,
    # computed from the rounded speeds 11.11 and 5.56 — we check both readings.
    exact = collinear.impact(M_CAR, 40 * KMH, M_CAR, 20 * KMH, 0.2).energy_loss / KILOPOND
    assert exact == pytest.approx(1481.5, abs=0.1)
    rounded = collinear.impact(M_CAR, 11.11, M_CAR, 5.56, 0.2).energy_loss / KILOPOND
    assert rounded == pytest.approx(1478.4, abs=0.2)


def test_seed_s7_fully_plastic_energy_equals_spring_work():
    # §7 check: P_max (x1 − x2)/2 = 1543 m·kp = m/4 (v1 − v2)² for k = 0.
    e = collinear.impact(M_CAR, 40 * KMH, M_CAR, 20 * KMH, 0.0).energy_loss / KILOPOND
    assert e == pytest.approx(1543, abs=1.0)  # printed to the m·kp


def test_seed_s4_equal_masses_inelastic_closed_form():
    # §4: equal masses, k = 0: E_v = m/4 (v1 − v2)².
    m, v1, v2 = 1234.0, 17.0, 3.0
    r = collinear.impact(m, v1, m, v2, 0.0)
    assert r.energy_loss == pytest.approx(m / 4 * (v1 - v2) ** 2, rel=1e-14)
    assert r.v1_after == r.v2_after == pytest.approx((v1 + v2) / 2, rel=1e-14)


def test_seed_s5_wall_restitution():
    # §4/§5 wall limit: v' = −k v0, E_v = m v0²/2 (1 − k²); §5's car at 13.42 m/s, k = 0.265.
    m, v0, k = 1800.0, 13.42, 0.265
    r = collinear.impact(m, v0, math.inf, 0.0, k)
    assert r.v1_after == pytest.approx(-k * v0, rel=1e-14)
    assert r.v2_after == 0.0
    assert r.energy_loss == pytest.approx(m * v0**2 / 2 * (1 - k**2), rel=1e-14)
    # ∫b dt = (1 + k) v0: the paper reads 17.0 m/s off its Fig. 1, which gives
    # k = 0.267; with its printed k = 0.265 the product is 16.98 m/s.
    assert -r.delta_v1 == pytest.approx(17.0, abs=0.03)


def test_wall_on_either_side():
    a = collinear.impact(1500.0, 10.0, math.inf, 0.0, 0.3)
    b = collinear.impact(math.inf, 0.0, 1500.0, -10.0, 0.3)
    assert b.v2_after == pytest.approx(-a.v1_after)
    assert b.energy_loss == pytest.approx(a.energy_loss)


@given(m1=masses, m2=masses, v1=speeds, dv=st.floats(0.0, 60.0), k=ks)
def test_momentum_conserved(m1, m2, v1, dv, k):
    v2 = v1 - dv
    r = collinear.impact(m1, v1, m2, v2, k)
    before = m1 * v1 + m2 * v2
    after = m1 * r.v1_after + m2 * r.v2_after
    assert after == pytest.approx(before, rel=1e-10, abs=1e-8 * (m1 + m2))
    # the impulses act on body 2 and oppositely on body 1
    assert m2 * r.delta_v2 == pytest.approx(
        r.compression_impulse + r.restitution_impulse, rel=1e-9, abs=1e-6
    )


@given(m1=masses, m2=masses, v1=speeds, dv=st.floats(0.0, 60.0), k=ks)
def test_energy_loss_formula_and_balance(m1, m2, v1, dv, k):
    v2 = v1 - dv
    r = collinear.impact(m1, v1, m2, v2, k)
    expected = (1 - k**2) / 2 * m1 * m2 / (m1 + m2) * dv**2
    assert r.energy_loss == pytest.approx(expected, rel=1e-9, abs=1e-9)
    ke_before = 0.5 * m1 * v1**2 + 0.5 * m2 * v2**2
    ke_after = 0.5 * m1 * r.v1_after**2 + 0.5 * m2 * r.v2_after**2
    assert ke_before - ke_after == pytest.approx(
        r.energy_loss, rel=1e-6, abs=1e-6 * ke_before + 1e-9
    )
    assert r.energy_loss >= 0


@given(m1=masses, m2=masses, v1=speeds, dv=st.floats(0.0, 60.0))
def test_k1_conserves_energy(m1, m2, v1, dv):
    r = collinear.impact(m1, v1, m2, v1 - dv, 1.0)
    assert r.energy_loss == 0.0
    assert r.separation_speed == pytest.approx(dv, rel=1e-9, abs=1e-12)


@given(m1=masses, v1=st.floats(0.0, 60.0), k=ks)
def test_wall_is_the_limit_of_a_heavy_partner(m1, v1, k):
    wall = collinear.impact(m1, v1, math.inf, 0.0, k)
    heavy = collinear.impact(m1, v1, m1 * 1e12, 0.0, k)
    assert heavy.v1_after == pytest.approx(wall.v1_after, rel=1e-9, abs=1e-9)
    assert heavy.energy_loss == pytest.approx(wall.energy_loss, rel=1e-9, abs=1e-9)


def test_broadcasting_equals_a_loop():
    rng = np.random.default_rng(1)
    n = 257
    m1 = rng.uniform(500, 3000, n)
    m2 = rng.uniform(500, 3000, (1,))  # broadcasts against (n,)
    v1 = rng.uniform(0, 30, n)
    v2 = v1 - rng.uniform(0, 20, n)
    k = rng.uniform(0, 1, n)
    vec = collinear.impact(m1, v1, m2, v2, k)
    for i in range(0, n, 16):
        one = collinear.impact(m1[i], v1[i], m2[0], v2[i], k[i])
        for name in ("v1_after", "v2_after", "energy_loss", "compression_impulse"):
            assert getattr(vec, name)[i] == getattr(one, name)
    assert vec.v1_after.shape == (n,)


@given(m1=masses, m2=masses, v1=speeds, dv=st.floats(0.01, 60.0), k=st.floats(0.01, 1.0))
def test_pre_impact_velocities_invert_impact(m1, m2, v1, dv, k):
    r = collinear.impact(m1, v1, m2, v1 - dv, k)
    b1, b2 = collinear.pre_impact_velocities(m1, r.v1_after, m2, r.v2_after, k)
    assert b1 == pytest.approx(v1, rel=1e-6, abs=1e-6)
    assert b2 == pytest.approx(v1 - dv, rel=1e-6, abs=1e-6)
    from_partner = collinear.pre_impact_velocity_from_partner(
        m1, r.v1_after, m2, v1 - dv, r.v2_after
    )
    assert from_partner == pytest.approx(v1, rel=1e-6, abs=1e-6)


@given(m1=masses, m2=masses, dv=st.floats(0.01, 60.0), k=st.floats(0.0, 0.99))
def test_closing_speed_inverses(m1, m2, dv, k):
    r = collinear.impact(m1, dv, m2, 0.0, k)
    assert collinear.closing_speed_from_delta_v(r.delta_v1, m1, m2, k) == pytest.approx(
        dv, rel=1e-9
    )
    assert collinear.closing_speed_from_energy(r.energy_loss, m1, m2, k) == pytest.approx(
        dv, rel=1e-7
    )
    d = collinear.delta_v_from_energy(r.energy_loss, m1, m2, k)
    assert d.delta_v1 == pytest.approx(-r.delta_v1, rel=1e-7)
    assert d.delta_v2 == pytest.approx(r.delta_v2, rel=1e-7)


def test_closing_speed_from_energy_against_wall():
    m, v0, k = 1500.0, 15.0, 0.1
    e = m * v0**2 / 2 * (1 - k**2)
    assert collinear.closing_speed_from_energy(e, m, math.inf, k) == pytest.approx(v0)


@pytest.mark.parametrize(
    ("kwargs", "field", "text"),
    [
        ({"restitution": 1.3}, "restitution", "restitution 1.3 is outside [0, 1]"),
        ({"restitution": -0.1}, "restitution", "outside [0, 1]"),
        ({"m1": -5.0}, "m1", "m1 -5 is outside (0, inf] kg"),
        ({"m2": 0.0}, "m2", "m2 0 is outside (0, inf] kg"),
        ({"m1": float("nan")}, "m1", "m1 nan"),
        ({"v1": float("nan")}, "v1", "v1 nan is outside finite numbers"),
        ({"v1": 1.0, "v2": 5.0}, "closing_speed", "do not collide"),
        ({"m1": math.inf, "m2": math.inf}, "m1, m2", "at most one body"),
        ({"v1": "fast"}, "v1", "is not a number"),
    ],
)
def test_bad_input_names_field_value_and_range(kwargs, field, text):
    args = {"m1": 1000.0, "v1": 10.0, "m2": 1000.0, "v2": 0.0, "restitution": 0.2} | kwargs
    with pytest.raises(InputError) as info:
        collinear.impact(**args)
    assert info.value.field == field
    assert text in str(info.value)
    assert isinstance(info.value, CrashReconError) and isinstance(info.value, ValueError)


def test_array_error_reports_first_bad_element():
    with pytest.raises(InputError, match=r"restitution 1.5 \(and 1 more\) is outside \[0, 1\]"):
        collinear.impact(1000.0, 10.0, 1000.0, 0.0, np.array([0.2, 1.5, 2.0]))


def test_inverse_errors():
    with pytest.raises(InputError, match="restitution 0 is outside \\(0, 1\\]"):
        collinear.pre_impact_velocities(1000.0, 5.0, 1000.0, 5.0, 0.0)
    with pytest.raises(InputError, match="restitution 1 is outside \\[0, 1\\)"):
        collinear.closing_speed_from_energy(1000.0, 1000.0, 1000.0, 1.0)
    with pytest.raises(InputError, match="energy_loss -1 is outside"):
        collinear.closing_speed_from_energy(-1.0, 1000.0, 1000.0, 0.1)
    with pytest.raises(InputError, match="interpenetrate"):
        collinear.pre_impact_velocities(1000.0, 6.0, 1000.0, 5.0, 0.5)


def test_result_is_frozen_and_serialisable():
    import dataclasses
    import json

    r = collinear.impact(1000.0, np.array([10.0, 12.0]), math.inf, 0.0, 0.2)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.v1_after = 0  # type: ignore[misc]
    d = r.to_dict()
    json.dumps(d)
    assert d["v1_after"] == pytest.approx([-2.0, -2.4])


def test_an_array_calls_outputs_do_not_overlap():
    # the ten outputs are rows of one allocation: each its own memory
    n = 1000
    r = collinear.impact(np.full(n, 1200.0), np.linspace(5.0, 20.0, n), 900.0, 1.0, 0.3)
    fields = [getattr(r, f) for f in collinear._kernels.FIELDS]
    assert all(a.shape == (n,) and a.flags.c_contiguous for a in fields)
    for i, a in enumerate(fields):
        for b in fields[i + 1 :]:
            assert not np.shares_memory(a, b)
