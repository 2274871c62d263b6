"""Convection in the bank (docs/physics.md, "Convection in the bank"): the constant `h` is
today's arithmetic, natural convection (Churchill-Chu) and radiation against a hand solve of the
steady state, RK4's order and energy closure with them, lanes against systems alone, the
vendor's cooling times across diameters, the sheet's free surface, and bad input."""

from __future__ import annotations

import itertools
import math
import pickle

import amm
import numpy as np
import pytest
from amm.errors import ParameterError
from amm.identify.timing import response_times
from amm.identify.vendor import flexinol_lt_table
from scipy.optimize import brentq

SIGMA_SB = 5.670374419e-8
KELVIN = 273.15
#: Incropera and DeWitt, Table A.4 (air, 1 atm): T (K), c_p (J/(kg K)).
CP_TABLE = (
    (200.0, 1007.0), (250.0, 1006.0), (300.0, 1007.0), (350.0, 1009.0), (400.0, 1014.0),
    (450.0, 1021.0), (500.0, 1030.0), (550.0, 1040.0), (600.0, 1051.0), (650.0, 1063.0),
    (700.0, 1075.0), (750.0, 1087.0), (800.0, 1099.0), (850.0, 1110.0), (900.0, 1121.0),
    (950.0, 1131.0), (1000.0, 1141.0),
)
NATURAL = amm.Convection.natural()


def churchill_chu_by_hand(t_surface: float, t_ambient: float, d: float) -> float:
    """h of a horizontal cylinder, written out here independently of the core: Churchill and
    Chu (1975), Sutherland's air (White), c_p interpolated linearly in Table A.4."""
    tk = 0.5 * (t_surface + t_ambient) + KELVIN
    r = tk / KELVIN
    mu = 1.716e-5 * r**1.5 * (KELVIN + 110.4) / (tk + 110.4)
    k = 0.0241 * r**1.5 * (KELVIN + 194.0) / (tk + 194.0)
    cp = float(np.interp(tk, [t for t, _ in CP_TABLE], [c for _, c in CP_TABLE]))
    rho = 101325.0 / (287.05 * tk)
    nu, alpha = mu / rho, k / (rho * cp)
    ra = 9.80665 / tk * abs(t_surface - t_ambient) * d**3 / (nu * alpha)
    f = (1.0 + (0.559 / (nu / alpha)) ** (9.0 / 16.0)) ** (8.0 / 27.0)
    return (0.60 + 0.387 * ra ** (1.0 / 6.0) / f) ** 2 * k / d


def sds_bank(n: int, **options: object) -> amm.WireBank:
    """The paper's SDS: 8 wires against a 500 N/m bias spring."""
    return amm.WireBank(amm.WireParams.table_a1(), n, channels_per_sds=8,
                        load=amm.Load.bias_spring(500.0), **options)  # type: ignore[arg-type]


def pulse(bank: amm.WireBank, method: str = "rk4") -> None:
    opts = {"dt": 1e-4} if method == "rk4" else {"method": "adaptive", "rtol": 1e-8, "atol": 1e-8}
    bank.advance(0.15, current=1.2, **opts)  # type: ignore[arg-type]
    bank.advance(1.0, current=0.0, **opts)  # type: ignore[arg-type]


def state(bank: amm.WireBank) -> list[np.ndarray]:
    return [np.asarray(getattr(bank, f)) for f in
            ("temperature", "martensite_fraction", "strain", "stress", "energy_lost", "displacement")]


def test_constant_h_is_the_wires_own_arithmetic() -> None:
    default, none = sds_bank(8), sds_bank(8, convection=None)
    constant = sds_bank(8, convection=amm.Convection.constant(100.0))
    for b in (default, none, constant):
        pulse(b)
    for a, b, c in zip(state(default), state(none), state(constant), strict=True):
        assert np.array_equal(a, b) and np.array_equal(a, c)
    # A different constant is a different bank: the law is applied, not ignored.
    other = sds_bank(8, convection=amm.Convection.constant(60.0))
    pulse(other)
    assert float(other.temperature.min()) > float(default.temperature.max()) + 5.0


def test_lanes_give_the_bits_of_systems_alone() -> None:
    options = {"convection": NATURAL, "emissivity": 0.9}
    scatter = {"diameter": np.linspace(0.12e-3, 0.18e-3, 8)[:, None] * np.ones((1, 8))}
    lanes = sds_bank(8, overrides=scatter, **options)
    pulse(lanes)
    for s in range(8):
        alone = sds_bank(1, overrides={"diameter": scatter["diameter"][s]}, **options)
        pulse(alone)
        for a, b in zip(state(lanes), state(alone), strict=True):
            assert np.array_equal(a[s], b[0])


@pytest.mark.parametrize("emissivity", [0.0, 0.9])
def test_steady_temperature_is_the_hand_solve(emissivity: float) -> None:
    # One bare wire at 0.45 A, free of load, well above A_f: I^2 R(T) = (h(T) + h_rad(T)) S (T - T0).
    p = amm.WireParams.table_a1()
    current, t0 = 0.45, p.ambient_temperature
    bank = amm.WireBank(p, 1, load=amm.Load.constant(0.0), convection=NATURAL, emissivity=emissivity)
    bank.advance(40.0, current=current, dt=1e-3)
    t_end = float(bank.temperature[0, 0])
    r_end = float(bank.resistance[0, 0])
    assert float(bank.martensite_fraction[0, 0]) == 0.0 and t_end > p.a_f + 50.0
    surface = math.pi * p.diameter * p.length

    def balance(t: float, h_of: object) -> float:
        r = r_end * (1 + p.alpha_a * (t - p.resistivity_reference_temperature)) / (
            1 + p.alpha_a * (t_end - p.resistivity_reference_temperature))
        h_rad = emissivity * SIGMA_SB * ((t + KELVIN) ** 4 - (t0 + KELVIN) ** 4) / (t - t0)
        return current**2 * r - (h_of(t) + h_rad) * surface * (t - t0)  # type: ignore[operator]

    def by_hand_h(t: float) -> float:
        return churchill_chu_by_hand(t, t0, p.diameter)

    def by_core_h(t: float) -> float:
        return NATURAL.coefficient(t, t0, diameter=p.diameter)

    by_hand = brentq(balance, t0 + 1.0, 600.0, args=(by_hand_h,), xtol=1e-12)
    by_core = brentq(balance, t0 + 1.0, 600.0, args=(by_core_h,), xtol=1e-12)
    # The core's own correlation: to the integration's convergence; the independent one: to its
    # c_p table (the core fits it within 0.08 %).
    assert abs(t_end - by_core) < 1e-6
    assert abs(t_end - by_hand) < 0.02
    # Radiation matters at this temperature, natural convection differs from h0 = 100.
    plain = amm.WireBank(p, 1, load=amm.Load.constant(0.0))
    plain.advance(40.0, current=current, dt=1e-3)
    assert abs(float(plain.temperature[0, 0]) - t_end) > 3.0


def test_rk4_keeps_its_order_with_natural_convection() -> None:
    # Heating at 0.15 A below A_s (no transformation), from a wire already 15 K above ambient:
    # the error of T after 1 s falls as dt^4. (From ambient itself it does not: Ra^(1/6) makes
    # the loss ~ (T - T0)^(7/6), not smooth at T0; the adaptive solver takes that in its stride.)
    start = amm.WireBank(amm.WireParams.table_a1(), 1, load=amm.Load.constant(0.0), convection=NATURAL,
                         emissivity=0.9)
    start.advance(2.0, current=0.15, dt=1e-4)
    assert float(start.temperature[0, 0]) > 40.0

    def final(dt: float) -> float:
        b = start.copy()
        b.advance(1.0, current=0.15, dt=dt)
        return float(b.temperature[0, 0])

    ref = final(1e-4)
    errors = [abs(final(dt) - ref) for dt in (0.2, 0.1, 0.05)]
    assert ref < amm.WireParams.table_a1().a_s
    for coarse, fine in itertools.pairwise(errors):
        assert 12.0 < coarse / fine < 20.0, errors


def test_energy_closes_with_natural_convection_and_radiation() -> None:
    for method in ("rk4", "adaptive"):
        bank = sds_bank(8, convection=NATURAL, emissivity=0.9)
        pulse(bank, method)
        e_el = bank.energy_electrical
        balance = e_el - bank.energy_lost - bank.energy_latent - bank.stored_heat
        assert float(np.max(np.abs(balance) / e_el)) < 1e-9
        assert float(bank.energy_lost.min()) > 0.0


def test_a_step_beyond_the_stability_limit_is_cut() -> None:
    bank = amm.WireBank(amm.WireParams.table_a1(), 1, load=amm.Load.constant(0.0), convection=NATURAL,
                        emissivity=0.9)
    bank.advance(2.0, current=0.4, dt=1e-3)
    hot = float(bank.temperature[0, 0])
    bank.advance(10.0, current=0.0, dt=10.0)
    assert int(bank.status[0]) == 0
    assert 25.0 < float(bank.temperature[0, 0]) < 30.0 < hot


def test_thin_wires_cool_faster_than_the_constant_h_says() -> None:
    """The vendor's cooling times per diameter (Flexinol LT, 0.025-0.25 mm): with one h0 the
    times grow about as d (9.4x over the table); natural convection gives a thin wire a larger h
    (Nu k/d, 477 W/(m^2 K) at 0.025 mm, 68 at 0.25 mm), so the times spread 70x; the vendor's
    spread 30x. Neither is fitted here; natural convection's log error over the table is half."""
    table = flexinol_lt_table()
    vendor = np.asarray(table["relaxation_time"])
    p = amm.WireParams.flexinol_lt_006()
    _, constant = response_times(p, table)
    _, natural = response_times(p, table, convection=NATURAL)
    constant, natural = constant[0], natural[0]
    assert np.all(np.diff(natural) > 0) and np.all(np.diff(vendor) > 0)
    times = {"constant": constant, "natural": natural, "vendor": vendor}
    spread = {k: v[-1] / v[0] for k, v in times.items()}
    assert spread["constant"] < spread["vendor"] < spread["natural"]
    h = [NATURAL.coefficient(60.0, 25.0, diameter=d) for d in table["diameter"]]
    assert np.all(np.diff(h) < 0)

    def rms(model: np.ndarray) -> float:
        return float(np.sqrt(np.mean(np.log(model / vendor) ** 2)))

    assert rms(natural) < 0.6 * rms(constant)


def test_the_sheet_surface_takes_the_law() -> None:
    cast = amm.Sheath.ecoflex_00_30(shells=8)
    runs = {}
    for name, options in {
        "outer_h": {},
        "vertical": {"convection": amm.Convection.natural("vertical"), "emissivity": 0.9},
        "horizontal": {"convection": amm.Convection.natural("horizontal"), "emissivity": 0.9},
        "still": {"convection": amm.Convection.constant(0.0)},
    }.items():
        bank = amm.WireBank(amm.WireParams.table_a1(), 1, strands_per_channel=2, lead_resistance=2.38,
                            load=amm.Load.constant(1.0), sheath=cast, **options)  # type: ignore[arg-type]
        bank.advance(0.3, voltage=14.0, dt=1e-4)
        bank.advance(20.0, voltage=0.0, dt=1e-3)
        e_el = bank.energy_electrical
        balance = e_el - bank.energy_lost - bank.energy_latent - bank.stored_heat - bank.sheath_stored_heat
        assert float(np.max(np.abs(balance) / e_el)) < 1e-9
        runs[name] = float(bank.energy_lost.sum())
    # No convection: nothing leaves; the sheet's natural convection plus radiation (about 10 W/(m^2 K)
    # at these temperatures) is near the preset's outer_h of 10.
    assert runs["still"] == 0.0
    for name in ("vertical", "horizontal"):
        assert 0.6 < runs[name] / runs["outer_h"] < 1.4
    # The horizontal preset sheet's length is its area over perimeter (80 x 25 mm).
    bank = amm.WireBank(amm.WireParams.table_a1(), 1, sheath=cast, convection=amm.Convection.natural())
    assert bank.convection is not None and bank.convection.length == pytest.approx(0.08 * 0.025 / (2 * 0.105))


def test_convection_objects() -> None:
    c = amm.Convection.natural("vertical", length=0.095)
    assert (c.kind, c.orientation, c.length, c.h) == ("natural", "vertical", 0.095, None)
    assert pickle.loads(pickle.dumps(c)) == c
    k = amm.Convection.constant(12.5)
    assert (k.kind, k.h) == ("constant", 12.5) and pickle.loads(pickle.dumps(k)) == k
    assert k.coefficient(45.0, 25.0, emissivity=0.9) == pytest.approx(12.5 + 5.979, abs=1e-3)
    # The vertical 95 mm sheet at 45 C: hand calculation 5.10 W/(m^2 K).
    assert c.coefficient(45.0, 25.0) == pytest.approx(5.104, rel=0.02)
    bank = amm.WireBank(None, 1, convection=NATURAL, emissivity=0.5)
    assert bank.convection == NATURAL and bank.emissivity == 0.5
    assert amm.WireBank(None, 1).convection is None
    trace = amm.simulate(amm.WireParams.table_a1(), schedule=[(0.05, {"current": 1.0})], wires=1, sds=1,
                         bank_options={"convection": NATURAL, "emissivity": 0.9})
    assert float(np.max(trace.temperature)) > 30.0
    amm_bank = amm.AMM(convection=NATURAL, emissivity=0.9).build(2)
    assert amm_bank.convection == NATURAL and amm_bank.emissivity == 0.9


@pytest.mark.parametrize(
    ("build", "field"),
    [
        (lambda: amm.WireBank(None, 1, emissivity=1.5), "emissivity"),
        (lambda: amm.WireBank(None, 1, emissivity=float("nan")), "emissivity"),
        (lambda: amm.Convection.constant(-1.0), "convection.h"),
        (lambda: amm.Convection.constant(float("inf")), "convection.h"),
        (lambda: amm.Convection.natural("diagonal"), "orientation"),
        (lambda: amm.Convection.natural(length=0.0), "length"),
        (lambda: amm.WireBank(None, 1, convection=amm.Convection.natural("vertical")),
         "convection.orientation"),
        (lambda: amm.WireBank(None, 1, convection=amm.Convection.natural(length=0.01)), "convection.length"),
        (lambda: amm.WireBank(None, 1, sheath=amm.Sheath(1e-3, 0.2, 1070.0, 1500.0, 10.0),
                              convection=amm.Convection.natural()), "convection.length"),
        (lambda: amm.WireBank(None, 2, convection=NATURAL, overrides={"h0": np.array([90.0, 110.0])}),
         "overrides[h0]"),
        (lambda: amm.AMM(emissivity=2.0), "emissivity"),
        (lambda: amm.AMM(convection="natural"), "convection"),  # type: ignore[arg-type]
        (lambda: NATURAL.coefficient(60.0, 25.0), "length"),
        (lambda: NATURAL.coefficient(60.0, 25.0, diameter=-1.0), "diameter"),
        (lambda: NATURAL.coefficient(float("nan"), 25.0, diameter=1e-4), "surface_temperature"),
    ],
)
def test_errors_name_the_parameter(build: object, field: str) -> None:
    with pytest.raises(ParameterError) as err:
        build()  # type: ignore[operator]
    assert err.value.field == field, err.value
    assert field.split(".")[-1].split("[")[0] in str(err.value)
