"""Simulated envelope and matrix selection (Fig. 4, 5, 10)."""

import itertools

import numpy as np
import pytest
from amm.errors import ParameterError, SelectionError
from amm.matrix import AMM, LoadLaw, compute_envelope, select_matrix


@pytest.fixture(scope="module")
def envelope():  # type: ignore[no-untyped-def]
    return compute_envelope(AMM(), np.linspace(0.01, 150.0, 26))


def test_envelope_is_monotone_in_n_and_m(envelope) -> None:  # type: ignore[no-untyped-def]
    s = envelope.stroke
    tol = 2e-5
    # more sets per SDS carry more load: stroke never smaller with larger n
    assert np.all(np.diff(s, axis=0) >= -tol)
    # more SDSs give more stroke
    assert np.all(np.diff(s, axis=1) >= -tol)
    # unloaded: every SDS contracts about 4 mm (5 % of 80 mm)
    np.testing.assert_allclose(s[:, :, 0], np.broadcast_to(4.0e-3 * envelope.m_values, (4, 4)), rtol=0.03)
    # strictly more load capacity with more sets
    caps = [envelope.force_capacity(n, 1) for n in envelope.n_values]
    assert all(b > a for a, b in itertools.pairwise(caps))


def test_envelope_falls_off_above_bearing_capacity(envelope) -> None:  # type: ignore[no-untyped-def]
    per_strand = envelope.amm.params.bearing_stress * envelope.amm.params.area
    assert per_strand == pytest.approx(12.0, rel=1e-6)
    n4 = envelope.stroke_at(4, 1, np.array([0.8, 1.2, 1.6]) * per_strand * 8)
    assert n4[0] > 3.8e-3  # full stroke below 12 N per strand
    assert n4[2] < 0.5e-3  # mostly gone at 1.6 x
    assert n4[1] < n4[0]


def test_series_shortcut_matches_full_simulation() -> None:
    a = AMM(n=2, m=2)
    loads = np.array([2.0, 20.0, 35.0])
    short = compute_envelope(a, loads, series_shortcut=True)
    full = compute_envelope(a, loads, series_shortcut=False)
    np.testing.assert_allclose(short.stroke, full.stroke, atol=2e-5)


def test_selection_returns_smallest_sufficient_sequence(envelope) -> None:  # type: ignore[no-untyped-def]
    demands = [
        (LoadLaw.constant(5.0), 14e-3, (1, 4)),  # paper Fig. 10 point A
        (LoadLaw.linear(3000.0, 40.0), 10e-3, (3, 3)),  # a linear load like point B
        (LoadLaw.nonlinear([0.0, 4e-3, 8e-3], [10.0, 15.0, 60.0]), 6e-3, None),
    ]
    for law, x, expected in demands:
        n, m = envelope.select(law, x)
        if expected is not None:
            assert (n, m) == expected
        # nothing with fewer driven sets is sufficient
        for n2, m2 in envelope.candidates():
            if n2 * m2 < n * m:
                assert not envelope.sufficient(law, x, n2, m2)
        # verified by simulating the actual law: never a smaller sequence than the envelope's
        sel = select_matrix(law, x, envelope=envelope, verify=True)
        assert sel.simulated_stroke is not None and sel.simulated_stroke >= x
        assert sel.n * sel.m >= n * m


def test_impossible_demands_name_what_is_beyond(envelope) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(SelectionError, match="stroke beyond"):
        envelope.select(LoadLaw.constant(5.0), 17e-3)
    with pytest.raises(SelectionError, match="force beyond"):
        envelope.select(LoadLaw.constant(140.0), 1e-3)
    with pytest.raises(SelectionError, match="force beyond"):
        select_matrix(LoadLaw.linear(50_000.0, 0.0), 4e-3, envelope=envelope)
    with pytest.raises(ParameterError):
        envelope.select(LoadLaw.constant(1.0), -1e-3)
    with pytest.raises(ParameterError):
        LoadLaw.nonlinear([0.0, 0.0], [1.0, 2.0])


def test_load_law_force() -> None:
    lin = LoadLaw.linear(1000.0, 2.0)
    assert float(lin.force(0.004)) == pytest.approx(6.0)
    nl = LoadLaw.nonlinear([0.0, 1e-3, 2e-3], [1.0, 3.0, 4.0])
    np.testing.assert_allclose(nl.force([0.5e-3, 1.5e-3, 3e-3]), [2.0, 3.5, 5.0])
    assert LoadLaw.constant(3.0).to_load().kind
