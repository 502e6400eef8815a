"""The scorecard: each measure equals the notebooks' own computation for the paper's cases.

Two routes: the quick cards of Cases 1 and 7 against library calls made here with the
notebooks' quick grids typed out, and against the results of the session's quick runs of the
notebooks (which call the same recipes of :mod:`resetlab.paper.measures`). The margin,
bandwidth and tracking runs are the same in both modes (the notebooks' ``quick`` does not
change them); the sensitivity grid (250 vs 800 points) and the resets scan (12 vs 60) differ,
which the full cards of Cases 1, 5 and 7 show.
"""

from __future__ import annotations

import csv
import doctest
import math
import re

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from numpy.testing import assert_allclose

import resetlab as rl
from resetlab import experiment, signals
from resetlab.loop import UnstableLoopError
from resetlab.paper import (
    SAMPLE_TIME,
    claims,
    figures,
    load_stage,
    paper_case,
    scorecard,
    scorecard_cli,
)
from resetlab.paper.results import find_root, load_expected, read_results
from resetlab.paper.scorecard import (
    TABLE_VII_HZ,
    score,
    scorecard_table,
    tracking_stage,
    write_scorecards_csv,
)
from resetlab.units import hz_to_rad, mag_to_db, rad_to_deg, rad_to_hz

#: Same code path and inputs as the notebooks: equal to rounding of the last bits.
EXACT = {"rtol": 1e-12, "atol": 0.0}


class CountingMap:
    """The builtin map, counting its calls and items (the stand-in for a Dask sweep)."""

    def __init__(self):
        self.calls, self.items = 0, 0

    def __call__(self, f, xs):
        xs = list(xs)
        self.calls += 1
        self.items += len(xs)
        return [f(x) for x in xs]


@pytest.fixture(scope="module")
def plant():
    return load_stage()


@pytest.fixture(scope="module")
def loops(plant):
    return {k: paper_case(k, plant) for k in (1, 5, 7)}


@pytest.fixture(scope="module")
def cards_quick(loops):
    """Quick cards of Cases 1 and 7 (3 x 3 x 3 robustness grid), with their maps and times."""
    out = {}
    for k in (1, 7):
        counter = CountingMap()
        card = score(loops[k], quick=True, map=counter)
        out[k] = (card, counter, None)
    return out


@pytest.fixture(scope="module")
def cards_full(loops):
    """The full card (the notebooks' full grids) of Case 7, without robustness."""
    return {7: score(loops[7], robustness=False)}


# -- against the notebooks' computations, made here (quick cards) ---------------------------
@pytest.mark.parametrize("k", [1, 7])
def test_margins_and_bandwidth_as_open_loop_and_closed_loop(cards_quick, loops, k):
    card = cards_quick[k][0]
    m = loops[k].margins(hz_to_rad(np.geomspace(10.0, 5000.0, 1500)))  # open_loop's grid
    w_c = loops[k].bandwidth(hz_to_rad(np.geomspace(1.0, 5000.0, 2000)))  # closed_loop's
    assert_allclose([card.omega_b_hz, card.pm_deg, card.gm_db, card.omega_c_hz],
                    [rad_to_hz(m.omega_b), rad_to_deg(m.phase_margin),
                     mag_to_db(m.gain_margin), rad_to_hz(w_c)], **EXACT)


@pytest.mark.parametrize("k", [1, 7])
def test_sensitivity_as_the_sensitivity_notebook(cards_quick, loops, k):
    card = cards_quick[k][0]
    f_hz = np.geomspace(1.0, 2000.0, 250)  # the notebook's quick grid
    ps = {c: loops[c].pseudo_sensitivity(hz_to_rad(f_hz), 9) for c in {1, k}}
    band = (f_hz >= 80.0) & (f_hz <= 160.0)
    db = mag_to_db(ps[k].magnitude[band])
    assert_allclose(card.peak_pseudo_db, mag_to_db(ps[k].magnitude.max()), **EXACT)
    assert_allclose(card.peak_s_er1_db, mag_to_db(np.abs(loops[k].sensitivity(
        hz_to_rad(f_hz))).max()), **EXACT)
    assert_allclose(card.band_peak_db, db.max(), **EXACT)
    # the mean on a log-frequency axis: trapezoids in log f over the band, each point
    # weighted by half its two intervals (the end points by half of one)
    x = np.log(f_hz[band])
    w = np.diff(np.concatenate([x[:1], 0.5 * (x[1:] + x[:-1]), x[-1:]]))
    assert_allclose(card.band_mean_db, np.sum(w * db) / (x[-1] - x[0]), rtol=1e-12)
    if k == 1:
        assert card.band_excess_db == 0.0 and card.band_share_above == 0.0
        return
    # the notebook's claim function on the same curves: its note prints them rounded
    note = claims.sensitivity_excess_in_band({1: ps[1].magnitude, k: ps[k].magnitude}, f_hz,
                                             (k,), (80.0, 160.0), "quick").note
    share, excess = re.search(rf"case {k}: above case 1 over (\d+) % of the band, max "
                              r"([+-][\d.]+) dB", note).groups()
    assert_allclose(card.band_excess_db, float(excess), atol=0.005)  # printed to 0.01 dB
    assert_allclose(100 * card.band_share_above, float(share), atol=0.5)  # printed to 1 %


@pytest.mark.parametrize("k", [1, 7])
def test_resets_as_the_multiple_reset_notebook(cards_quick, loops, k):
    card = cards_quick[k][0]
    (m,) = experiment.measure_responses([rl.discretise(loops[k], SAMPLE_TIME)],
                                        hz_to_rad(np.geomspace(20.0, 300.0, 12)),
                                        amplitude=1.0, settle=0.15)
    pred = loops[k].pseudo_sensitivity(m.omega).resets_per_period
    assert card.simulated_resets_max == m.resets_per_period.max()
    assert card.predicted_resets_max == pred.max()
    assert card.simulated_resets_band_hz is None and card.predicted_resets_band_hz is None
    if k == 1:  # linear: nothing resets; the prediction counts the zero crossings of e
        assert card.linear and card.simulated_resets_max == 0.0
        assert math.isnan(card.resets_share_agreeing)
    else:
        assert card.resets_share_agreeing == np.mean(np.isclose(m.resets_per_period, pred))


def test_table_vii_cell_by_another_route(cards_quick, loops):
    """Case 7 at 100 Hz with tracking_rms (tracking_run and the RMS in one call) on the
    stage's parameters and operator."""
    card = cards_quick[7][0]
    st = tracking_stage()
    w = hz_to_rad(100.0)
    rms = rl.tracking_rms(rl.discretise(loops[7], SAMPLE_TIME), w, st.amplitude,
                          periods=signals.whole_periods(w, 2, 0.2), settle=0.2,
                          noise_std=st.noise_std, seed=20260101,
                          input_nonlinearity=st.hysteresis)
    assert_allclose(card.rms_um[TABLE_VII_HZ.index(100.0)], rms, **EXACT)


def test_calibration_meets_the_paper_cells_of_case1(cards_quick):
    table = {e.quantity: e.value for e in load_expected("tracking")
             if e.artefact == "Table VII" and e.case == 1}
    card = cards_quick[1][0]
    # the calibration's rtol (1e-6) on its three cells
    for f in (100.0, 20.0, 1.0):
        assert_allclose(card.rms_um[TABLE_VII_HZ.index(f)], table[f"rms_error_at_{f:g}hz"],
                        rtol=1e-6)



# -- against the notebooks' quick runs (the session's quick build) ------------------------------
def _quick_results(quick_build, stem: str) -> dict:
    folder = quick_build(stem)
    return {(r.artefact, r.case, r.quantity): r
            for r in read_results(folder / "results" / f"{stem}.csv")}


@pytest.mark.parametrize("k", [1, 7])
def test_card_equals_the_notebooks_quick_runs(quick_build, cards_quick, k):
    """The notebooks and the scorecard call the same recipes (resetlab.paper.measures): the
    quick card of a paper case holds the numbers the notebooks' quick runs wrote for it."""
    card = cards_quick[k][0]
    ol, cl, tr = (_quick_results(quick_build, s) for s in ("open_loop", "closed_loop",
                                                            "tracking"))
    got = [card.omega_b_hz, card.pm_deg, card.gm_db, card.omega_c_hz, *card.rms_um]
    want = [ol["Table VI", k, q].value for q in ("omega_b", "pm", "gm")]
    want += [cl["Table VI", k, "omega_c"].value]
    want += [tr["Table VII", k, f"rms_error_at_{f:g}hz"].value for f in TABLE_VII_HZ]
    assert_allclose(got, want, **EXACT)
    assert_allclose([card.triangle_amplitude_um, card.noise_std_um, card.hysteresis_width_ratio],
                    [tr["calibration", 1, q].value
                     for q in ("triangle_amplitude", "noise_std", "hysteresis_width_ratio")],
                    **EXACT)


@pytest.mark.parametrize("k", [1, 7])
def test_card_sensitivity_equals_the_quick_run_s_notes(quick_build, cards_quick, k):
    """The sensitivity notebook prints its peaks and band excesses in claim notes (0.01 dB)."""
    s = _quick_results(quick_build, "sensitivity")
    card = cards_quick[k][0]
    peaks = s["claim", 0, "sensitivity_peak_below_6db_table_v"].note
    assert_allclose(card.peak_pseudo_db,
                    float(re.search(rf"case {k}: ([\d.]+) dB", peaks).group(1)), atol=0.005)
    if k == 7:
        note = s["claim", 0, "shaping_brings_sensitivity_back_table_v"].note
        excess = float(re.search(r"case 7: max ([+-][\d.]+) dB over case 1", note).group(1))
        assert_allclose(card.band_excess_db, excess, atol=0.005)


@pytest.mark.parametrize("k", [5, 7])
def test_card_resets_equal_the_quick_run(quick_build, cards_quick, loops, k):
    """Case 5 resets more than twice in part of the scan (the bands in the notes), Case 7 not."""
    mr = _quick_results(quick_build, "multiple_reset")
    card = cards_quick[7][0] if k == 7 else score(loops[5], quick=True, robustness=False)
    sim = mr["resets_scan", k, "max_simulated_resets_per_period"]
    pred = mr["resets_scan", k, "max_predicted_resets_per_period"]
    assert card.simulated_resets_max == sim.value
    assert card.predicted_resets_max == pred.value
    assert card.resets_share_agreeing == mr["resets_scan", k, "share_agreeing"].value
    rows = {r.quantity: r for r in card.rows()}
    assert rows["max_simulated_resets_per_period"].note.endswith(sim.note)
    assert rows["max_predicted_resets_per_period"].note.endswith(pred.note)


def test_quick_and_full_differ_only_where_the_notebooks_quick_does(cards_quick, cards_full):
    q, f = cards_quick[7][0], cards_full[7]
    same = ("omega_b_hz", "pm_deg", "gm_db", "omega_c_hz", "rms_um")
    assert all(getattr(q, n) == getattr(f, n) for n in same)
    # the 250-point sensitivity grid misses the peak by a few hundredths of a dB
    assert abs(q.peak_pseudo_db - f.peak_pseudo_db) < 0.1


# -- robustness -----------------------------------------------------------------------------------
def test_grid_holds_the_nominal_plant_and_spans_the_variations(plant):
    scales, plants = scorecard._plant_grid(plant, 5)
    assert len(plants) == 125 == len(set(scales))
    assert plants[scales.index((1.0, 1.0, 1.0))] == plant
    w1 = np.array([p.modes[0].omega for p in plants]) / plant.modes[0].omega
    assert_allclose([w1.min(), w1.max()], [0.9, 1.1], rtol=1e-14)
    for name, span in (("delay", 0.2), ("gain", 0.2)):
        r = np.array([getattr(p, name) for p in plants]) / getattr(plant, name)
        assert_allclose([r.min(), r.max()], [1 - span, 1 + span], rtol=1e-14)
    # everything else of the plant is unchanged
    assert all(p.modes[1:] == plant.modes[1:] and p.omega_lag == plant.omega_lag
               for p in plants)


@pytest.mark.parametrize("k", [1, 7])
def test_nominal_variant_equals_the_card(cards_quick, k):
    card, _, _ = cards_quick[k]
    r = card.robustness
    assert r.n_plants == 27 and r.n_unstable == 0
    v = r.variants[r.scales.index((1.0, 1.0, 1.0))]
    assert_allclose([v.omega_b_hz, v.pm_deg, v.gm_db], [card.omega_b_hz, card.pm_deg,
                                                         card.gm_db], **EXACT)
    assert v.max_predicted_resets == card.predicted_resets_max
    assert r.worst("pm_deg")[0] <= card.pm_deg and r.worst("gm_db")[0] <= card.gm_db


def test_map_is_used_once_for_the_variants(cards_quick):
    for card, counter, _ in cards_quick.values():
        assert (counter.calls, counter.items) == (1, card.robustness.n_plants)


@pytest.mark.slow
def test_map_results_are_checked(loops):
    with pytest.raises(ValueError, match="map returned 1 results for 2 plants"):
        score(loops[7], quick=True, robustness=[loops[7].plant] * 2,
              map=lambda f, xs: [f(next(iter(xs)))])


def test_controller_is_kept_fixed_around_a_varied_plant(loops, plant):
    varied = plant.with_parameters(gain=1.2 * plant.gain)
    loop = scorecard._rebuild(loops[7], varied)
    assert loop.plant is varied
    assert (loop.damping, loop.tracking, loop.reset, loop.shaping) == (
        loops[7].damping, loops[7].tracking, loops[7].reset, loops[7].shaping)
    # paper_case would reset the NRC gain to the varied plant's DC gain; the card does not
    assert paper_case(7, varied).damping.num[0][0][0] != loop.damping.num[0][0][0]


@pytest.mark.slow
def test_unstable_variants_are_counted_and_left_out(loops, plant):
    # with the NRC gain fixed, a 1.5 times larger plant gain destabilises the inner loop
    unstable = plant.with_parameters(gain=1.5 * plant.gain)
    card = score(loops[7], quick=True, robustness=[plant, unstable])
    r = card.robustness
    assert (r.n_plants, r.n_unstable) == (2, 1)
    assert not r.variants[1].stable and math.isnan(r.variants[1].pm_deg)
    assert r.worst("pm_deg") == (r.variants[0].pm_deg, 0)
    rows = {x.quantity: x for x in card.rows()}
    assert rows["robust_n_unstable"].value == 1.0
    assert "1 unstable" in rows["robust_worst_pm"].note


def test_plant_argument_scores_the_controller_on_another_plant(cards_quick, loops, plant):
    varied = plant.with_parameters(delay=0.8 * plant.delay)
    card = score(loops[7], plant=varied, quick=True, robustness=False)
    r = cards_quick[7][0].robustness
    v = r.variants[r.scales.index((1.0, 0.8, 1.0))]
    assert_allclose([card.omega_b_hz, card.pm_deg], [v.omega_b_hz, v.pm_deg], **EXACT)


def test_a_general_reset_loop_scores_as_its_dual_loop(cards_quick, loops):
    d = loops[7]
    general = rl.ResetLoop(d.plant, d.reset, c_pos=d.tracking, shaping=d.shaping,
                           damping=d.damping)
    card = score(general, quick=True, robustness=1)
    ref = cards_quick[7][0]
    assert_allclose([card.omega_b_hz, card.pm_deg, card.gm_db, card.peak_pseudo_db],
                    [ref.omega_b_hz, ref.pm_deg, ref.gm_db, ref.peak_pseudo_db], **EXACT)
    assert card.robustness.n_plants == 1
    assert_allclose(card.robustness.variants[0].pm_deg, ref.pm_deg, **EXACT)


# -- output ----------------------------------------------------------------------------------------
def test_rows_are_tidy(cards_quick):
    rows = cards_quick[7][0].rows()
    names = [r.quantity for r in rows]
    assert len(names) == len(set(names))
    assert all(isinstance(r.value, float) and r.unit in {"Hz", "deg", "dB", "1", "um"}
               for r in rows)
    assert [n for n in names if n.startswith("rms_error_at_")] == [
        f"rms_error_at_{f:g}hz" for f in TABLE_VII_HZ]


def test_table_sets_cards_side_by_side(cards_quick, cards_full):
    cards = {"case 1": cards_quick[1][0], "case 7": cards_quick[7][0],
             "no robustness": cards_full[7]}
    lines = scorecard_table(cards).splitlines()
    assert lines[0].split() == ["quantity", "unit", "case", "1", "case", "7", "no", "robustness"]
    assert len(lines) == 1 + len(cards_quick[7][0].rows())
    worst = next(x for x in lines if x.startswith("robust_worst_pm "))
    assert worst.split()[-1] == "-"  # the card without robustness


def test_csv_round_trip(tmp_path, cards_quick):
    cards = {"case 1": cards_quick[1][0], "case 7": cards_quick[7][0]}
    path = write_scorecards_csv(cards, tmp_path / "sub" / "cards.csv")
    with path.open(newline="") as fh:
        got = list(csv.DictReader(fh))
    assert list(got[0]) == ["controller", "quantity", "value", "unit", "note"]
    want = [(n, r) for n, c in cards.items() for r in c.rows()]
    assert len(got) == len(want)
    for g, (name, r) in zip(got, want, strict=True):
        assert (g["controller"], g["quantity"], g["unit"], g["note"]) == (
            name, r.quantity, r.unit, r.note)
        v = float(g["value"])
        assert v == r.value or (math.isnan(v) and math.isnan(r.value))
    assert not list(tmp_path.glob("sub/.*.tmp"))


def test_figure(cards_quick):
    fig = figures.scorecard_figure({"case 1": cards_quick[1][0], "case 7": cards_quick[7][0],
                                    "mine": cards_quick[7][0]})
    try:
        assert isinstance(fig, Figure) and len(fig.axes) == 9
        first = fig.axes[0].lines[0]  # omega_b of case 1
        assert_allclose(first.get_color(), (0.0, 0.4470, 0.7410))  # the paper's Case 1 blue
        assert_allclose(first.get_ydata(), [cards_quick[1][0].omega_b_hz])
        assert fig.axes[1].lines[-1].get_ydata()[0] == 60.0  # the PM bound
        # the paper's cases as circles (Case 7, shaped, hollow), any other card a diamond
        markers = [(x.get_marker(), x.get_markerfacecolor()) for x in fig.axes[0].lines[:3]]
        assert [m for m, _ in markers] == ["o", "o", "D"] and markers[1][1] == "none"
        # beside two paper cases as beside seven, the other cards take colours of their own
        paper = [to_rgb(figures.case_style(k)["color"]) for k in range(1, 8)]
        assert to_rgb(fig.axes[0].lines[2].get_color()) not in paper
        # the Table VII panel's legend sits below every curve
        ax = fig.axes[8]
        fig.canvas.draw()
        box = ax.get_legend().get_window_extent().transformed(ax.transData.inverted())
        assert all(np.min(x.get_ydata()) > box.y1 for x in ax.lines)
    finally:
        plt.close(fig)


def _lab(colour) -> np.ndarray:
    """CIELAB (D65) of a matplotlib colour: sRGB decoded, to XYZ, to L*a*b* (the CIE's
    formulas, written here: matplotlib has no colour-difference measure)."""
    c = np.array(to_rgb(colour))
    linear = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722],
                    [0.0193, 0.1192, 0.9505]]) @ linear / np.array([0.95047, 1.0, 1.08883])
    f = np.where(xyz > (6 / 29) ** 3, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def test_other_cards_keep_clear_of_the_paper_s_colours():
    """Every colour a card that is not a paper case takes is at least 30 (CIE76 Delta E) from
    every paper case's: matplotlib's green C2 beside Case 7's green (19.7) and its olive C8
    beside Case 5's (26.5) are hard to tell apart in the figure's Table VII panel."""
    # the formulas give the published L*a*b* of sRGB red and white (to the matrix's rounding)
    assert_allclose(_lab("red"), [53.24, 80.09, 67.20], atol=0.05)
    assert_allclose(_lab("white"), [100.0, 0.0, 0.0], atol=0.02)
    # the measure sees the clash that was seen: C2 beside Case 7, under the bound
    assert 19.0 < np.linalg.norm(_lab("C2") - _lab(figures.case_style(7)["color"])) < 30.0
    names = [f"Case {k}" for k in range(1, 8)] + [f"file {i}" for i in range(6)]
    styles = figures._score_styles(names)
    paper, other = [s["color"] for s in styles[:7]], styles[7:]
    assert [s["marker"] for s in other] == ["D"] * 6
    assert len({s["color"] for s in other[:5]}) == 5  # five files told apart
    assert min(np.linalg.norm(_lab(o["color"]) - _lab(p)) for o in other for p in paper) >= 30
    assert other[0]["color"] == "C7"  # the scorecard's Case 8, grey as before
    assert figures._score_styles(["Case 7", "mine"])[1]["color"] == "C7"  # however many cases


@pytest.mark.slow
def test_docstring_examples_run():
    result = doctest.testmod(scorecard, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0


# -- bad input ------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, error, match", [
    ({"quick": "yes"}, TypeError, "quick must be a bool"),
    ({"map": 3}, TypeError, "map must be a callable"),
    ({"robustness": 0}, ValueError, "robustness must be an int >= 1"),
    ({"robustness": []}, ValueError, "robustness must be a non-empty sequence"),
    ({"robustness": "grid"}, TypeError, "robustness must be None, a bool"),
    ({"robustness": [1.5]}, TypeError, r"robustness\[0\] must be a plant"),
])
def test_bad_arguments_are_named(loops, kwargs, error, match):
    with pytest.raises(error, match=match):
        score(loops[7], **kwargs)


def test_bad_loops_are_refused(plant):
    with pytest.raises(TypeError, match="loop must be a ResetLoop"):
        score("case 7")
    unstable = paper_case(1, plant.with_parameters(gain=1.5 * plant.gain),
                          check_stability=False)
    unstable.damping = paper_case(1, plant).damping  # the nominal NRC: inner loop unstable
    with pytest.raises(UnstableLoopError, match="loop: cannot score an unstable loop"):
        score(unstable)


def test_grid_needs_a_modal_plant():
    import control as ct

    cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    loop = rl.DualLoop(ct.tf([1e6], [1, 200, 1e6]), None,
                       cg.linear_part * rl.pi_controller(0.3, 600.0), reset=cg.reset_element)
    with pytest.raises(TypeError, match="robustness: a plant grid needs a ModalPlant"):
        score(loop, robustness=3)


@pytest.mark.parametrize("cards, error, match", [
    ({}, ValueError, "at least one Scorecard"),
    ([1], TypeError, "cards must be a mapping"),
    ({"a": 1}, TypeError, r"cards\['a'\] must be a Scorecard"),
    ({1: None}, TypeError, "every key must be a str"),
])
def test_bad_cards_are_named(cards, error, match):
    for f in (scorecard_table, figures.scorecard_figure):
        with pytest.raises(error, match=match):
            f(cards)


def test_bad_path_is_named(cards_quick):
    with pytest.raises(TypeError, match="path must be"):
        write_scorecards_csv({"x": cards_quick[7][0]}, 3)


@pytest.mark.slow
def test_command_line_scores_a_file_beside_the_cases(tmp_path, capsys):
    """Beside Case 7 alone (--cases; the default of all seven is the next test's): the file's
    card is Case 7's, the same controller scored the same way."""
    spec = tmp_path / "mine.json"
    spec.write_text((find_root() / "lib/resetlab/paper/data/specs/case7.json").read_text()
                    .replace('"name": "Case 7"', '"name": "mine"'))
    assert scorecard_cli.main([str(spec), "--cases", "7", "--quick",
                               "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "Case 7" in out and "mine" in out and "Case 1" not in out
    with (tmp_path / "out/results/scorecard_cards.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [r["controller"] for r in rows if r["quantity"] == "omega_b"] == ["Case 7", "mine"]
    mine = {r["quantity"]: r["value"] for r in rows if r["controller"] == "mine"}
    case7 = {r["quantity"]: r["value"] for r in rows if r["controller"] == "Case 7"}
    assert mine == case7  # the same controller, scored the same way (repr of every value)
    assert (tmp_path / "out/figures/scorecard_cards.png").is_file()
    bad = tmp_path / "bad.json"
    bad.write_text(spec.read_text().replace('"f_i_hz"', '"f_i_rad"'))
    assert scorecard_cli.main([str(bad), "--quick", "--out", str(tmp_path / "out2")]) == 2
    assert "tracking.f_i_rad: unknown field (did you mean 'f_i_hz'?" in capsys.readouterr().out


def test_command_line_scores_beside_the_cases_it_is_given(monkeypatch, tmp_path, capsys):
    """The cases the command passes on (all seven by default, else --cases in the paper's
    order); the scoring itself is the test above's and the scorecard notebook's."""
    asked = []

    def record(specs, *, cases, quick, map):  # noqa: A002
        asked.append(list(cases))
        raise UnstableLoopError("recorded")  # a user error: ends the command with 2

    monkeypatch.setattr(scorecard_cli, "score_beside_cases", record)
    spec = str(find_root() / "lib/resetlab/paper/data/specs/case7.json")
    for extra in ([], ["--cases", "7,1,3"]):
        assert scorecard_cli.main([spec, *extra, "--out", str(tmp_path)]) == 2
    assert asked == [[1, 2, 3, 4, 5, 6, 7], [1, 3, 7]]
    for bad, says in (("8", "cases must be paper cases of 1-7; got [8] (8 is not one)"),
                      ("1,1", "cases must name each case once; got [1, 1]"),
                      ("", "give paper cases of 1-7, comma-separated"),
                      ("1;2", "give paper cases of 1-7, comma-separated")):
        with pytest.raises(SystemExit) as stop:
            scorecard_cli.main([spec, "--cases", bad])
        assert stop.value.code == 2
        assert f"argument --cases: {bad!r}: {says}" in capsys.readouterr().err
    assert len(asked) == 2  # refused before anything is scored


@pytest.mark.parametrize("cases, error, match", [
    ([8], ValueError, r"cases must be paper cases of 1-7; got \[8\] \(8 is not one\)"),
    ([1, 1], ValueError, r"cases must name each case once; got \[1, 1\]"),
    ("17", TypeError, "cases must be a sequence of int"),
    ([1.0], TypeError, "cases must be a sequence of int"),
    ([True], TypeError, "cases must be a sequence of int"),
    ((), ValueError, "nothing to score"),
])
def test_bad_cases_are_named(cases, error, match):
    with pytest.raises(error, match=match):
        scorecard.score_beside_cases(cases=cases)


# -- the scorecard notebook: its controller file and its targets --------------------------------
def _design_results(out, card, **moved):
    from resetlab.paper.results import result, write_results

    values = {"omega_b": card.omega_b_hz, "pm": card.pm_deg, "gm": card.gm_db}
    units = {"omega_b": "Hz", "pm": "deg", "gm": "dB"}
    write_results("design", [result("design", 8, q, v + moved.get(q, 0.0), units[q])
                             for q, v in values.items()], out)
    return out


def test_default_spec_rows_compare_with_the_design_and_check_its_constraints(tmp_path,
                                                                          cards_quick):
    from dataclasses import replace

    card = cards_quick[7][0]  # Case 7 meets every constraint of the design
    rows = scorecard.default_spec_rows(card, _design_results(tmp_path, card, omega_b=0.25))
    got = {r.quantity: r.value for r in rows}
    assert {r.artefact for r in rows} == {scorecard.DEFAULT_SPEC_ARTEFACT}
    assert {r.case for r in rows} == {8}
    assert got == {"omega_b_difference_to_design": -0.25, "pm_difference_to_design": 0.0,
                   "gm_difference_to_design": 0.0, "pm_at_least_60deg": 1.0,
                   "gm_at_least_6db": 1.0, "peak_s_er1_at_most_6db": 1.0,
                   "simulated_resets_at_most_2_per_period": 1.0,
                   "predicted_resets_at_most_2_per_period": 1.0}
    # each constraint fails on its own side of the bound (the bound itself holds)
    for field, value, quantity in (("pm_deg", 59.99, "pm_at_least_60deg"),
                                   ("gm_db", 5.99, "gm_at_least_6db"),
                                   ("peak_s_er1_db", 6.01, "peak_s_er1_at_most_6db"),
                                   ("simulated_resets_max", 6.0,
                                    "simulated_resets_at_most_2_per_period"),
                                   ("predicted_resets_max", 4.0,
                                    "predicted_resets_at_most_2_per_period")):
        verdicts = {r.quantity: r.value for r in scorecard.default_spec_rows(
            replace(card, **{field: value}), tmp_path) if r.unit == "verdict"}
        assert [q for q, v in verdicts.items() if v == 0.0] == [quantity]
    on_bound = scorecard.default_spec_rows(replace(card, pm_deg=60.0, gm_db=6.0,
                                                   peak_s_er1_db=6.0), tmp_path)
    assert all(r.value == 1.0 for r in on_bound if r.unit == "verdict")
    with pytest.raises(TypeError, match="card must be a Scorecard"):
        scorecard.default_spec_rows("Case 8", tmp_path)


def test_resolve_spec(tmp_path, monkeypatch):
    out = tmp_path / "out"
    with pytest.raises(FileNotFoundError, match=r"spec_path='' \(the default\) scores Case 8 "
                                                r"from .*design_case8.json.*make nb-design"):
        scorecard.resolve_spec("", out)
    (out / "results").mkdir(parents=True)
    (out / "results" / "design_case8.json").write_text("{}")
    assert scorecard.resolve_spec("", out) == (out / "results" / "design_case8.json").resolve()
    # an explicit path is taken as given, a relative one from the working directory
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mine.json").write_text("{}")
    assert scorecard.resolve_spec("mine.json", out) == (tmp_path / "mine.json").resolve()
    with pytest.raises(FileNotFoundError, match=r"spec_path='nope.json': no such file .*"
                                                r"nope.json \(relative to "):
        scorecard.resolve_spec("nope.json", out)
    with pytest.raises(TypeError, match="spec_path must be a str"):
        scorecard.resolve_spec(None, out)


def test_constraint_rows_check_any_card_under_its_own_name(cards_quick):
    """Any controller's card gets the design's five constraints as verdicts, under its own
    artefact and case: Case 7 meets them, Case 1 misses only PM >= 60 deg (59.7 deg on the
    model, a known deviation of Table VI); a card below the PM bound and with multiple resets
    fails exactly those two."""
    from dataclasses import replace

    case1 = scorecard.constraint_rows(cards_quick[1][0], "Case 1", 1)
    assert [r.quantity for r in case1 if r.value == 0.0] == ["pm_at_least_60deg"]
    card = cards_quick[7][0]
    rows = scorecard.constraint_rows(card, "mine", 3)
    assert {(r.artefact, r.case, r.unit) for r in rows} == {("mine", 3, "verdict")}
    assert [r.value for r in rows] == [1.0] * 5
    bad = scorecard.constraint_rows(replace(card, pm_deg=55.0, simulated_resets_max=4.0), "x")
    assert {r.quantity for r in bad if r.value == 0.0} == {
        "pm_at_least_60deg", "simulated_resets_at_most_2_per_period"}
    assert "PM 55.00 deg, bound 60 deg" in next(r.note for r in bad if r.quantity.startswith("pm"))
    with pytest.raises(TypeError, match="card must be a Scorecard"):
        scorecard.constraint_rows(None, "mine")


def test_the_targets_of_expected_are_the_rows_the_functions_write(tmp_path, cards_quick):
    """expected/scorecard.csv holds exactly the keys (and units) default_spec_rows writes."""
    out = _design_results(tmp_path, cards_quick[7][0])
    rows = scorecard.default_spec_rows(cards_quick[7][0], out)
    expected = load_expected("scorecard")
    assert {e.key: e.unit for e in expected} == {r.key: r.unit for r in rows}
    assert all(e.source.startswith("default spec only") for e in expected)


@pytest.mark.parametrize("k", [1, 7])
def test_the_design_objectives_of_a_paper_case_are_its_card_s(cards_quick, loops, k):
    """resetlab.paper.pareto measures what the scorecard measures: a paper case's objectives
    (the 3 x 3 x 3 grid, the quick card's) are its card's omega_b, worst GM and PM over the
    plant grid and Table VII errors from 5 Hz, and its tracking ratio is its worst RMS over
    the best paper case's (each card's own Table VII against the seven cards')."""
    from resetlab.paper.pareto import TRACKING_HZ, objectives, paper_tracking

    card = cards_quick[k][0]
    o = objectives(loops[k], grid_points=3)
    assert (o.n_plants, o.n_unstable) == (card.robustness.n_plants, card.robustness.n_unstable)
    assert o.worst_gm_db == card.robustness.worst("gm_db")[0]
    assert o.worst_pm_deg == card.robustness.worst("pm_deg")[0]
    assert o.omega_b_hz == card.omega_b_hz
    first = len(TABLE_VII_HZ) - len(TRACKING_HZ)
    assert o.rms_um == tuple(card.rms_um[first:])
    ref = paper_tracking()
    assert_allclose(ref[k - 1], card.rms_um[first:], **EXACT)
    assert o.tracking_ratio == pytest.approx(max(np.array(card.rms_um[first:]) / ref.min(axis=0)),
                                             rel=1e-12)
    assert o.tracking_ratio >= 1.0  # a paper case cannot beat the best paper case everywhere
    if k == 1:
        assert o.case1_ratio == 1.0
