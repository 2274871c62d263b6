"""The vendor's contraction and cooling times on the wire diameters the presets do not use
(both presets are 0.15 mm): Dynalloy's Flexinol LT table (``amm.identify.vendor``), each row
with its own diameter, resistance, current and bias stress, natural convection in still air
(Churchill-Chu, docs/physics.md "Convection in the bank") and nothing fitted. ``response_times``
is the time to 90 % of the stroke at the vendor's current (the table's current is the one "for
a 1 s contraction") and the time back to 10 % after it.

Model / vendor, measured (and asserted to 3 %):

| d (mm)      | 0.025 | 0.050 | 0.076 | 0.100 | 0.200 | 0.250 |
|-------------|-------|-------|-------|-------|-------|-------|
| contraction | 0.22  | 0.51  | 0.60  | 1.14  | 1.34  | 1.21  |
| cooling     | 0.62  | 1.04  | 1.13  | 1.35  | 1.63  | 1.44  |

The cooling times are right to within a factor 1.7 everywhere, closest at 0.05-0.076 mm; the
thick wires cool too slowly (the vendor's wire is vertical, the correlation's horizontal). The
contraction times of the two thinnest wires are 2-5 times too short: the table's 45 and 85 mA
heat the model's wire through its band in 0.2-0.5 s. Not explained here (a conservative rating
of the thin wires' current, or a different meaning of the vendor's "1 s", would both do it).
"""

from __future__ import annotations

import amm
import numpy as np
import pytest

pytest.importorskip("pandas")

from amm.identify.timing import response_times
from amm.identify.vendor import PAPER_ROW, flexinol_lt_table

OTHERS = [i for i in range(7) if i != PAPER_ROW]
CONTRACTION = [0.216, 0.505, 0.601, 1.144, 1.335, 1.207]
COOLING = [0.62, 1.04, 1.13, 1.35, 1.63, 1.44]


def test_vendor_times_on_the_diameters_the_presets_do_not_use() -> None:
    table = flexinol_lt_table()
    p = amm.WireParams.flexinol_lt_006()
    assert p.diameter == amm.WireParams.table_a1().diameter == table["diameter"].iloc[PAPER_ROW]
    heat, cool = response_times(p, table, convection=amm.Convection.natural())
    heat, cool = heat[0][OTHERS], cool[0][OTHERS]
    vendor_cool = np.asarray(table["relaxation_time"])[OTHERS]
    contraction_ratio = heat / 1.0  # the vendor's current contracts its wire in about 1 s
    cooling_ratio = cool / vendor_cool
    np.testing.assert_allclose(contraction_ratio, CONTRACTION, rtol=0.03)
    np.testing.assert_allclose(cooling_ratio, COOLING, rtol=0.03)
    # within a factor 1.7 for cooling everywhere, and for contraction from 0.076 mm up
    assert np.all(np.abs(np.log(cooling_ratio)) < np.log(1.7))
    assert np.all(np.abs(np.log(contraction_ratio[2:])) < np.log(1.7))
    # one h0 = 100 for every diameter is worse on these rows (it ignores h ~ Nu k/d)
    _, flat = response_times(p, table)
    flat_ratio = flat[0][OTHERS] / vendor_cool
    assert np.sqrt(np.mean(np.log(cooling_ratio) ** 2)) < 0.6 * np.sqrt(np.mean(np.log(flat_ratio) ** 2))
