"""The paper's measures (resetlab.paper.measures) and the log-frequency shares they weigh with."""

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from resetlab.paper import measures
from resetlab.paper.measures import BandMeasures, LogGrid, band_measures
from resetlab.signals import log_share, log_widths
from resetlab.units import mag_to_db


def test_a_grid_is_geomspace_and_quick_only_where_it_says():
    g = LogGrid(1.0, 100.0, 5, 3)
    assert_allclose(g.hz(), [1.0, np.sqrt(10.0), 10.0, 10.0 ** 1.5, 100.0], rtol=1e-15)
    assert_allclose(g.hz(quick=True), [1.0, 10.0, 100.0], rtol=1e-15)
    assert_allclose(g.omega(), 2 * np.pi * g.hz(), rtol=1e-15)
    assert g.key() == (1.0, 100.0, 5)
    assert measures.MARGIN_GRID.hz(quick=True).size == measures.MARGIN_GRID.n_points


def test_log_widths_are_the_half_way_intervals_in_log_f():
    f = np.geomspace(10.0, 1000.0, 21)  # uniform in log f: inner points weigh twice the ends
    w = log_widths(f)
    step = np.log(100.0) / 20
    assert_allclose(w, [step / 2] + [step] * 19 + [step / 2], rtol=1e-12)
    assert_allclose(w.sum(), np.log(100.0), rtol=1e-12)
    # a grid dense in one half weighs each half by its log span, not by its points
    f = np.concatenate([np.geomspace(1.0, 10.0, 200)[:-1], np.geomspace(10.0, 100.0, 5)])
    assert_allclose(log_share(f < 10.0, f), 0.5, atol=0.5 / 4 + 1e-12)  # half a coarse step
    assert log_share([True], [5.0]) == 1.0


@pytest.mark.parametrize("f, mask, match", [
    ([1.0, 1.0, 2.0], None, "increasing"),
    ([2.0, 1.0], None, "increasing"),
    ([1.0, -2.0], None, "f"),
    ([1.0, 2.0], [True], "one value per frequency"),
])
def test_log_shares_refuse_a_bad_grid(f, mask, match):
    with pytest.raises(ValueError, match=match):
        log_share([True] * len(f) if mask is None else mask, f)


def test_band_measures_of_curves_known_in_closed_form():
    f = np.geomspace(1.0, 1000.0, 301)
    mag = np.where(f < 120.0, 2.0, 0.5)  # +6.02 dB, then -6.02 dB, inside 80-160 Hz
    b = band_measures(f, mag, np.ones_like(f))
    share = math.log(120.0 / 80.0) / math.log(160.0 / 80.0)  # the band's part below 120 Hz
    assert isinstance(b, BandMeasures)
    assert_allclose(b.peak_db, mag_to_db(2.0), rtol=1e-12)
    assert_allclose(b.excess_db, mag_to_db(2.0), rtol=1e-12)
    assert_allclose(b.share_above, share, atol=0.02)  # the grid's step in the band
    assert_allclose(b.mean_db, mag_to_db(2.0) * (2 * b.share_above - 1), rtol=1e-12)
    alone = band_measures(f, mag)
    assert math.isnan(alone.excess_db) and math.isnan(alone.share_above)
    assert (alone.peak_db, alone.mean_db) == (b.peak_db, b.mean_db)


def test_band_measures_refuse_an_empty_band_and_other_shapes():
    f = np.geomspace(1.0, 10.0, 11)
    with pytest.raises(ValueError, match=r"band_hz=\(80.0, 160.0\) holds no point"):
        band_measures(f, np.ones_like(f))
    with pytest.raises(ValueError, match="the grid's shape"):
        band_measures(f, np.ones(3), band_hz=(1.0, 10.0))


def test_resets_scan_needs_one_discrete_loop_per_loop():
    with pytest.raises(ValueError, match=r"one DiscreteLoop per loop \(2\); got 1"):
        measures.resets_scan([object(), object()], [object()])
