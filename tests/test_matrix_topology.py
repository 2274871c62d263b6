"""AMM topology and drive electronics: the set model, channel addressing, slack sets."""

import amm
import numpy as np
import pytest
from amm.errors import ParameterError
from amm.matrix import AMM, PAPER_SET_RESISTANCE, DriveElectronics


def test_default_set_is_paper_resistance_and_current() -> None:
    a = AMM()
    assert a.n == 4 and a.m == 4 and a.channels == 16 and a.wires == 32
    assert a.cold_set_resistance == pytest.approx(PAPER_SET_RESISTANCE)
    assert a.leads == pytest.approx(11.5 - 2 * 4.56)
    # 14 V over 11.5 ohm set + 1 ohm sampling resistor
    assert a.cold_current == pytest.approx(14.0 / 12.5)
    bank = a.build(2)
    np.testing.assert_allclose(bank.channel_current(14.0), a.cold_current, rtol=1e-9)
    np.testing.assert_allclose(bank.sampling_voltage(14.0), a.cold_sampling_voltage, rtol=1e-9)
    assert bank.topology == (1, 4, 4, 2)


def test_selection_mask_drives_first_n_sets_of_first_m_sds() -> None:
    a = AMM()
    mask = a.selection_mask(2, 3)
    assert mask.shape == (16,) and mask.sum() == 6
    for s in range(4):
        for c in range(4):
            assert mask[a.channel_index(s, c)] == (s < 3 and c < 2)
    per_amm = a.selection_mask(np.array([1, 4, 0]), np.array([4, 4, 2]))
    assert per_amm.shape == (3, 16)
    assert per_amm.sum(axis=1).tolist() == [4, 16, 0]
    with pytest.raises(ParameterError, match="number sequence"):
        a.selection_mask(5, 1)
    with pytest.raises(ParameterError):
        a.channel_index(4, 0)


def test_drive_quantises_duty_and_inverts_divider() -> None:
    d = DriveElectronics(pwm_counts=100)
    np.testing.assert_allclose(d.quantise([0.123, -1.0, 2.0]), [0.12, 0.0, 1.0])
    with pytest.raises(ParameterError, match="duty"):
        d.quantise([np.nan])
    v = d.sampling_voltage(11.5)
    assert d.set_resistance_from_voltage(v) == pytest.approx(11.5)
    with pytest.raises(ParameterError, match="pwm"):
        DriveElectronics(pwm="square")  # type: ignore[arg-type]


@pytest.fixture(scope="module")
def one_set_heated() -> tuple[AMM, amm.WireBank]:
    """4 sets of one SDS under 4 N after 0.3 s of set 0 alone at 14 V (copy the bank to change it)."""
    a = AMM(n=4, m=1)
    bank = a.build(1, load=amm.Load.constant(4.0))
    duty = a.selection_mask(1, 1).astype(float)
    for _ in range(300):
        bank.advance(1e-3, voltage=14.0, duty=duty)
    return a, bank


def test_unheated_sets_go_slack_and_heated_set_carries_the_load(
    one_set_heated: tuple[AMM, amm.WireBank],
) -> None:
    a, bank = one_set_heated
    taut = a.channel_view(bank.taut.astype(float))[0]
    assert taut[0].all() and not taut[1:].any()
    stress = a.channel_view(bank.stress)[0]
    area = a.params.area
    # the two strands of the heated set carry the whole load
    assert stress[0].sum() * area == pytest.approx(4.0, rel=1e-3)
    assert bank.displacement[0, 0] > 3.5e-3
    # all sets heated: load shared by all 8 strands, same stroke
    bank2 = a.build(1, load=amm.Load.constant(4.0))
    for _ in range(300):
        bank2.advance(1e-3, voltage=14.0, duty=1.0)
    assert bank2.taut.all()


def test_invalid_topology_is_rejected() -> None:
    with pytest.raises(ParameterError, match="`n`"):
        AMM(n=0)
    with pytest.raises(ParameterError, match="strands_per_channel"):
        AMM(strands_per_channel=1.5)  # type: ignore[arg-type]


def test_slack_sets_pick_up_the_load_again_on_cooling(one_set_heated: tuple[AMM, amm.WireBank]) -> None:
    a, heated = one_set_heated
    bank = heated.copy()
    assert not bank.taut.all()
    bank.advance(8.0, method="adaptive")  # switched off: the heated set cools and re-extends
    assert bank.taut.all()
    stress = a.channel_view(bank.stress)[0]
    assert stress.sum() * a.params.area == pytest.approx(4.0, rel=1e-3)
    assert stress.min() > 0.0  # every set carries part of the load again
    assert abs(bank.displacement[0, 0]) < 0.3e-3


def test_silicone_adds_stiffness() -> None:
    strokes = []
    for k in (0.0, 500.0, 2000.0):
        a = AMM(n=2, m=1, silicone_stiffness=k)
        bank = a.build(1, load=amm.Load.constant(2.0))
        for _ in range(300):
            bank.advance(1e-3, voltage=14.0, duty=1.0)
        strokes.append(float(bank.displacement[0, 0]))
    # the silicone in parallel with the wires resists the contraction: less stroke, stiffer, less
    assert strokes[0] > strokes[1] > strokes[2] > 0.0
    assert strokes[0] > 3.5e-3
