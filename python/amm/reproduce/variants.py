"""The model variants `amm reproduce` runs the paper's protocols on, declared once.

The paper's own model (Table A1, eq. 4-8) is a bare wire in air with the Liang-Rogers rate form;
the paper's actuator is that wire cast in Ecoflex 00-30, whose cold wires detwin when the
antagonist stretches them. The report's table keeps the paper's model in its `amm` column (the
numbers the rest of the report explains, unchanged) and sets the actuator as built beside it in
an `amm, as built` column with its own relative difference; the SDS-level section adds the
intermediate variant (the rate form in the cast) so that what the cast moves and what the law
moves can be told apart.
"""

from __future__ import annotations

from dataclasses import dataclass

from .._core import Sheath
from ..ankle.geometry import AnkleGeometry
from ..matrix import WireLaw


@dataclass(frozen=True)
class Variant:
    """One model variant: `key` (its key in results.json), `label` (the report's column),
    `constitutive` and `cast` (wires cast in `Sheath.ecoflex_00_30()` or bare in air)."""

    key: str
    label: str
    constitutive: str
    cast: bool

    def geometry(self, base: AnkleGeometry) -> AnkleGeometry:
        """`base` with this variant's cast and law: the `brinson` variant is
        `AnkleGeometry.paper_actuator` (the antagonist real wires, the tendons the line, its own
        moment arm), the others keep `base`'s law, tendons and moment arm."""
        if self.constitutive == "brinson":
            return AnkleGeometry.paper_actuator(wire=base.wire)
        return base.replace(sheath=Sheath.ecoflex_00_30() if self.cast else None, law=WireLaw())

    @property
    def sheath(self) -> Sheath | None:
        """The cast, or None (bare)."""
        return Sheath.ecoflex_00_30() if self.cast else None


#: The paper's model: what the paper simulated (Table A1), the report's `amm` column.
PAPER_MODEL = Variant("bare", "bare wire, liang_rogers (the paper's model)", "liang_rogers", False)
#: The rate form in the cast: the cast's thermal effect alone.
CAST_RATE_FORM = Variant("cast_liang_rogers", "cast, liang_rogers", "liang_rogers", True)
#: The paper's actuator as built: the report's `amm, as built` column.
ACTUATOR = Variant("cast", "cast, brinson (the paper's actuator)", "brinson", True)
#: Every variant, in the order the report's columns show them.
VARIANTS = (PAPER_MODEL, CAST_RATE_FORM, ACTUATOR)
#: The variant the ankle experiments (`cast_table1`, `cast_torque`) run as built.
BUILT = ACTUATOR
