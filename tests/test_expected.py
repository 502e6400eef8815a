"""expected/: the files parse, every row has a kind, the comparison joins, refuses and fails when
it should, known deviations are held to their pinned values, and the summary counts by kind."""

import csv
import shutil

import pytest

from resetlab.paper import results as ex
from resetlab.paper.compare import main as compare_main

HEADER = ",".join(ex.EXPECTED_HEADER)
COMPUTED = {"omega_r", "omega_f", "omega_b", "pm", "gm", "omega_c"}  # never a design input


def _stems():
    return sorted(p.stem for p in ex.expected_dir().glob("*.csv"))


def _all_rows():
    """The paper's rows (the library's examples hold their own targets: not counted here)."""
    return {stem: ex.load_expected(stem) for stem in ex.paper_stems()}


def test_example_stems_are_apart():
    assert set(ex.EXAMPLE_STEMS) <= set(_stems())
    assert set(ex.paper_stems()) == set(_stems()) - set(ex.EXAMPLE_STEMS)
    for stem in ex.EXAMPLE_STEMS:  # an example checks targets it computes: no inputs
        kinds = {r.kind for r in ex.load_expected(stem)}
        # a design target the model cannot meet stays as a known deviation, pinned
        assert kinds == {"reproduced"} or (stem == "design" and kinds == {"reproduced",
                                                                         "known deviation"})


@pytest.mark.parametrize("stem", _stems())
def test_expected_files_are_well_formed(stem):
    path = ex.expected_dir() / f"{stem}.csv"
    assert path.read_text().splitlines()[0] == HEADER
    rows = ex.load_expected(stem)
    assert rows
    for r in rows:
        assert r.tolerance >= 0
        assert r.kind in ex.KINDS
        pins = (r.pinned, r.pinned_atol, r.pinned_rtol)
        if r.known_deviation:  # pinned set iff known deviation
            assert None not in pins and r.pinned_tolerance >= 0
            assert r.source.startswith("known deviation: ")
            assert abs(r.pinned - r.value) > r.tolerance  # a deviation, not a match
            if r.unit == "verdict":
                assert r.pinned in (0.0, 1.0) and r.pinned_tolerance == 0
        else:
            assert pins == (None, None, None)
            assert not r.source.lower().startswith("known deviation")
    # sorted by artefact, then quantity (code points), then case (expected/README.md)
    keys = [(r.artefact, r.quantity, r.case) for r in rows]
    assert keys == sorted(keys)


def test_every_table_is_transcribed():
    # Tables II-VII completely: 16 + 27 + 10 + 63 + (27 + 7) + 63 cells
    counts = {}
    for stem in ("cglp_hosidf", "shaping_filter", "open_loop", "closed_loop", "tracking"):
        for r in ex.load_expected(stem):
            counts[r.artefact] = counts.get(r.artefact, 0) + 1
    assert counts["Table II"] == 16
    assert counts["Table III"] == 27
    assert counts["Table IV"] == 10
    assert counts["Table V"] == 63
    assert counts["Table VI"] == 34
    assert counts["Table VII"] == 63


def test_kinds_of_every_row():
    kinds = {}
    for rows in _all_rows().values():
        for r in rows:
            kinds[r.kind] = kinds.get(r.kind, 0) + 1
    assert kinds == {"reproduced": 170, "input": 93, "known deviation": 55}


def test_classification_of_inputs():
    """Inputs are exactly the values cases.py copies into results; computed ones are not."""
    for stem, rows in _all_rows().items():
        for r in rows:
            copied = (r.artefact in ("Table IV", "Table V") or r.quantity == "phi_l"
                      or (r.artefact == "Table II" and r.quantity == "omega_l"))
            assert (r.kind == "input") == copied, (stem, r.key, r.kind)
            if r.kind == "input":
                assert r.quantity not in COMPUTED and r.unit != "verdict", (stem, r.key)
                assert not r.quantity.startswith("rms_error"), (stem, r.key)
    table_ii = {r.quantity: r.kind for r in ex.load_expected("cglp_hosidf")
                if r.artefact == "Table II"}
    assert table_ii == {"phi_l": "input", "omega_l": "input", "omega_r": "reproduced",
                        "omega_f": "reproduced"}
    table_v = [r for r in ex.load_expected("open_loop") if r.artefact == "Table V"]
    assert len(table_v) == 63 and all(r.kind == "input" for r in table_v)


def test_known_deviation_sources_hold_no_model_value():
    """The model's value is in the pinned column, not typed into the reason."""
    for stem, rows in _all_rows().items():
        for r in rows:
            if not r.known_deviation or r.unit == "verdict":
                continue
            if r.unit == "um":
                shown = {f"{r.pinned:.5f}", f"{1e3 * r.pinned:.2f} nm", f"{1e3 * r.pinned:.1f} nm"}
            else:
                shown = {f"{r.pinned:.1f} {r.unit}", f"{r.pinned:.2f} {r.unit}"}
            assert not [s for s in shown if s in r.source], (stem, r.key, shown)


def _row(quantity="omega_b", value=100.0, unit="Hz", atol=0.0, rtol=0.03, **kw):
    return ex.ExpectedRow("Table X", 1, quantity, value, unit, atol, rtol,
                          kw.pop("source", "Table X"), **kw)


def _known(pinned=150.0, pinned_atol=0.0, pinned_rtol=0.003, **kw):
    return _row(source="known deviation: reason", kind="known deviation", pinned=pinned,
                pinned_atol=pinned_atol, pinned_rtol=pinned_rtol, **kw)


def _expected_rows():
    return (_row(), _row("pm", 60.0, "deg", 2.0, 0.0))


def test_comparison_passes_and_fails():
    exp = _expected_rows()
    good = [ex.result("Table X", 1, "omega_b", 102.9, "Hz"),
            ex.result("Table X", 1, "pm", 58.1, "deg")]
    assert ex.compare(exp, good).ok
    # a wrong value makes it fail, and the table shows the failing row first
    bad = [ex.result("Table X", 1, "omega_b", 103.1, "Hz"), good[1]]
    cmp = ex.compare(exp, bad)
    assert not cmp.ok
    assert [r.verdict for r in cmp.failures] == ["FAIL"]
    assert cmp.table().splitlines()[2].split()[-1] == "FAIL"
    with pytest.raises(AssertionError, match="do not reproduce") as info:
        cmp.raise_on_mismatch()
    # the message names the row with the paper's and the reproduced value
    assert "FAIL: Table X case 1 omega_b" in str(info.value)
    assert "paper 100 Hz, reproduced 103.1 Hz" in str(info.value)


def test_missing_result_fails():
    cmp = ex.compare(_expected_rows(), [ex.result("Table X", 1, "pm", 60.0, "deg")])
    assert [r.verdict for r in cmp.rows] == ["missing", "pass"]
    assert not cmp.ok
    assert cmp.failures[0].message().startswith("missing: Table X case 1 omega_b")


@pytest.mark.parametrize("value, verdict", [
    (150.0, "unchanged"),
    (150.4, "unchanged"),  # within 0.3 % of 150
    (149.6, "unchanged"),
    (151.0, "MOVED"),  # beyond the pinned tolerance, still far from the paper
    (140.0, "MOVED"),
    (102.0, "RECOVERED"),  # within the paper's 3 %
])
def test_known_deviation_is_held_to_its_pinned_value(value, verdict):
    cmp = ex.compare((_known(),), [ex.result("Table X", 1, "omega_b", value, "Hz")])
    assert cmp.rows[0].verdict == verdict
    assert cmp.ok == (verdict == "unchanged")
    text = cmp.rows[0].message()
    assert "paper 100 Hz" in text and "pinned 150 Hz" in text and f"reproduced {value:g}" in text
    if verdict == "RECOVERED":
        assert "reclassify" in text and "'reproduced'" in text
    if verdict == "MOVED":
        with pytest.raises(AssertionError, match="MOVED: Table X case 1 omega_b"):
            cmp.raise_on_mismatch()


def test_known_deviation_fails_when_missing():
    cmp = ex.compare((_known(),), [])
    assert [r.verdict for r in cmp.failures] == ["missing"]
    assert "pinned 150 Hz" in cmp.failures[0].message()


def test_known_deviation_of_a_claim():
    row = _row("claim_x", 1.0, "verdict", 0.0, 0.0, source="known deviation: reason",
               kind="known deviation", pinned=0.0, pinned_atol=0.0, pinned_rtol=0.0)
    verdicts = [ex.compare((row,), [ex.result("Table X", 1, "claim_x", v, "verdict")]).rows[0]
                .verdict for v in (0.0, 1.0)]
    assert verdicts == ["unchanged", "RECOVERED"]


def test_summary_counts_kinds():
    exp = (_row(), _row("pm", 60.0, "deg", 2.0, 0.0), _row("phi_l", 5.0, "deg", 0.5, 0.0,
                                                             kind="input"),
           _known(quantity="gm", value=6.0, unit="dB", atol=0.5, rtol=0.0, pinned=8.0,
                  pinned_atol=0.05, pinned_rtol=0.0),
           _known(quantity="omega_c"))
    res = [ex.result("Table X", 1, "omega_b", 101.0, "Hz"),
           ex.result("Table X", 1, "pm", 70.0, "deg"),
           ex.result("Table X", 1, "phi_l", 5.0, "deg"),
           ex.result("Table X", 1, "gm", 8.01, "dB")]  # omega_c missing
    s = ex.compare(exp, res).summary()
    assert s.by_kind() == {"reproduced": {"pass": 1, "FAIL": 1}, "input": {"pass": 1},
                           "known deviation": {"unchanged": 1, "missing": 1}}
    assert (s.total(), s.passed(), s.failed()) == (5, 3, 2)
    assert (s.total("reproduced"), s.passed("reproduced"), s.failed("reproduced")) == (2, 1, 1)
    assert s.count("known deviation", "unchanged") == 1 and s.count(verdict="pass") == 2
    assert not s.ok
    assert s.line() == ("1 of 2 published results reproduced within tolerance (1 FAIL); "
                        "1 of 1 design inputs transcribed; "
                        "1 of 2 known deviations unchanged (1 missing)")
    total = (s + s).with_error("stem_x", "no results")
    assert total.total() == 10 and total.failed() == 4 and total.errors == (("stem_x",
                                                                             "no results"),)
    assert total.line().endswith("; 1 stem(s) not compared (error): stem_x")
    assert ex.Summary().ok and ex.Summary().line(every_kind=False) == "no rows"
    ok = ex.compare(exp[2:4], res[2:]).summary()
    assert ok.ok and ok.line(every_kind=False) == ("1 of 1 design inputs transcribed; "
                                                   "1 of 1 known deviations unchanged")


def test_unit_mismatch_is_refused():
    with pytest.raises(ValueError, match="unit mismatch"):
        ex.compare(_expected_rows(), [ex.result("Table X", 1, "omega_b", 100.0, "rad/s")])


def _perfect_results(rows):
    """Results at the paper's value, or at the pinned value for a known deviation."""
    return [ex.result(r.artefact, r.case, r.quantity,
                      r.pinned if r.known_deviation else r.value, r.unit) for r in rows]


def test_cli_names_failing_rows_and_errors(tmp_path, capsys):
    """A missing row, a moved known deviation and a missing results file are told apart."""
    closed = ex.load_expected("closed_loop")
    ex.write_results("closed_loop", _perfect_results(closed[1:]), tmp_path)  # one row missing
    opened = ex.load_expected("open_loop")
    moved = {("Table VI", 5, "omega_b")}
    rows = _perfect_results(opened)
    rows = [ex.result(r.artefact, r.case, r.quantity, r.value + 5.0 if r.key in moved else r.value,
                      r.unit) for r in rows]
    ex.write_results("open_loop", rows, tmp_path)
    code = compare_main(["closed_loop", "open_loop", "cglp_hosidf", "--build", str(tmp_path)])
    n = sum(r.kind == "reproduced" for r in closed + opened)
    m = sum(r.kind == "input" for r in opened)
    k = sum(r.kind == "known deviation" for r in closed + opened)
    out = capsys.readouterr().out
    assert code == 1
    assert f"closed_loop: missing: {closed[0].label} [reproduced]" in out
    assert "open_loop: MOVED: Table VI case 5 omega_b [known deviation]: paper 325.1 Hz" in out
    assert "cglp_hosidf: error: no results for 'cglp_hosidf'" in out
    assert "MISMATCH: 2 failing row(s), 1 stem error(s)" in out
    assert "see FAIL rows" not in out
    # the grand total counts each kind
    assert (f"{n - 1} of {n} published results reproduced within tolerance (1 missing); {m} of "
            f"{m} design inputs transcribed; {k - 1} of {k} known deviations unchanged (1 MOVED); "
            "1 stem(s) not compared (error): cglp_hosidf") in out


def test_cli_passes_on_perfect_results(tmp_path, capsys):
    for stem, rows in _all_rows().items():
        ex.write_results(stem, _perfect_results(rows), tmp_path)
    assert compare_main(["--build", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert ("170 of 170 published results reproduced within tolerance; 93 of 93 design inputs "
            "transcribed; 55 of 55 known deviations unchanged") in out


def test_cli_counts_the_examples_as_their_own_targets(tmp_path, capsys):
    """The library's examples (EXAMPLE_STEMS) hold their own targets, not the paper's: their
    rows are counted as targets met, never as published results reproduced."""
    stems = list(ex.EXAMPLE_STEMS)
    n = 0
    for stem in stems:
        rows = ex.load_expected(stem)
        n += sum(r.kind == "reproduced" for r in rows)
        ex.write_results(stem, _perfect_results(rows), tmp_path)
    assert compare_main([*stems, "--build", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert f"{n} of {n} own targets met" in out
    assert "published results" not in out
    assert "every target of the library's examples is met" in out
    cmp = ex.compare_stem(stems[0], tmp_path)
    assert cmp.of_examples and "own targets met" in cmp.table()
    ex.write_results("open_loop", _perfect_results(ex.load_expected("open_loop")), tmp_path)
    paper = ex.compare_stem("open_loop", tmp_path)
    assert not paper.of_examples and "published results reproduced" in paper.table()


@pytest.fixture(scope="module")
def built(quick_build):
    """The session's quick run of open_loop (its pinned tolerances cover the quick-vs-full
    difference, expected/README.md)."""
    return quick_build("open_loop")


@pytest.mark.notebook
def test_moved_pinned_value_fails_the_real_build(tmp_path, built):
    """Move the pinned value of Table VI Case 5 omega_b: the built results no longer match it."""
    build = built
    exp_dir = tmp_path / "expected"
    shutil.copytree(ex.expected_dir(), exp_dir)
    assert ex.compare_stem("open_loop", build, exp_dir).ok
    path = exp_dir / "open_loop.csv"
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    target = [r for r in rows if (r["artefact"], r["case"], r["quantity"])
              == ("Table VI", "5", "omega_b")]
    assert len(target) == 1 and target[0]["kind"] == "known deviation"
    target[0]["pinned"] = repr(float(target[0]["pinned"]) + 3.0)  # 3 Hz: 1 % of it
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=ex.EXPECTED_HEADER)
        w.writeheader()
        w.writerows(rows)
    cmp = ex.compare_stem("open_loop", build, exp_dir)
    assert [(r.expected.key, r.verdict) for r in cmp.failures] == [
        (("Table VI", 5, "omega_b"), "MOVED")]
    with pytest.raises(AssertionError, match=r"MOVED: Table VI case 5 omega_b .*paper 325.1 Hz"):
        cmp.raise_on_mismatch()


@pytest.mark.notebook
def test_wrong_expected_value_fails_a_real_stem(tmp_path, quick_build):
    """Copy expected/, corrupt one Table II value, and the notebook's own results (the
    session's quick run) fail."""
    exp_dir = tmp_path / "expected"
    shutil.copytree(ex.expected_dir(), exp_dir)
    build = quick_build("cglp_hosidf")
    assert ex.compare_stem("cglp_hosidf", build, exp_dir).ok
    path = exp_dir / "cglp_hosidf.csv"
    path.write_text(path.read_text().replace("161.6139", "161.6239"))
    cmp = ex.compare_stem("cglp_hosidf", build, exp_dir)
    assert [r.expected.key for r in cmp.failures] == [("Table II", 2, "omega_r")]


_OK = "T,1,r,1,Hz,0,0,reproduced,,,,s"
_KD = "known deviation: why"


@pytest.mark.parametrize("text, match", [
    ("artefact,case,quantity\nx,1,y\n", "header must be"),
    ("artefact,case,quantity,value,unit,atol,rtol,source\nT,1,q,1,Hz,0,0,s\n", "header must be"),
    (f"{HEADER}\nT,1,q,abc,Hz,0,0,reproduced,,,,s\n", "value: not a number"),
    (f"{HEADER}\nT,1,q,1,furlong,0,0,reproduced,,,,s\n", "unit must"),
    (f"{HEADER}\nT,1,q,1,Hz,-1,0,reproduced,,,,s\n", ">= 0"),
    (f"{HEADER}\nT,x,q,1,Hz,0,0,reproduced,,,,s\n", "case must"),
    (f"{HEADER}\n{_OK}\n{_OK}\n", "duplicate"),
    (f"{HEADER}\n", "no rows"),
    (f"{HEADER}\nT,1,q,1,Hz,0\n", "number of fields"),
    (f"{HEADER}\nT,1,q,1,Hz,0,0,measured,,,,s\n", "bad.csv:2: kind must be one of"),
    (f"{HEADER}\nT,1,q,1,Hz,0,0,,,,,s\n", "kind must be one of"),
    (f"{HEADER}\nT,1,q,1,Hz,0,0,input,2,0,0,s\n", "pinned, pinned_atol, pinned_rtol must be "
                                                  "empty for kind 'input'"),
    (f"{HEADER}\nT,1,q,1,Hz,0,0,reproduced,,,,{_KD}\n", "but kind is 'reproduced'"),
    (f"{HEADER}\nT,1,q,1,Hz,0,0,known deviation,,,,{_KD}\n", "pinned, pinned_atol, "
                                                             "pinned_rtol must be set"),
    (f"{HEADER}\nT,1,q,1,Hz,0,0,known deviation,2,0,,{_KD}\n", "pinned_rtol must be set"),
    (f"{HEADER}\nT,1,q,1,Hz,0,0,known deviation,2,x,0,{_KD}\n", "pinned_atol: not a number"),
    (f"{HEADER}\nT,1,q,1,Hz,0,0,known deviation,2,-1,0,{_KD}\n", "pinned_atol and pinned_rtol "
                                                                 "must be >= 0"),
    (f"{HEADER}\nT,1,q,1,Hz,0,0,known deviation,2,0,0,why\n", "must start with 'known "
                                                              "deviation: <reason>'"),
    (f"{HEADER}\nT,1,q,1,Hz,0.5,0,known deviation,1.2,0,0,{_KD}\n", "within the tolerance"),
    (f"{HEADER}\nT,1,q,1,verdict,0,0,known deviation,0.5,0,0,{_KD}\n", "pinned to 0 or 1"),
    (f"{HEADER}\nT,1,q,1,verdict,0,0,known deviation,0,0.1,0,{_KD}\n", "pinned to 0 or 1"),
    (f"{HEADER}\nT,1,q,2,verdict,0,0,reproduced,,,,s\n", "value 0 or 1"),
])
def test_malformed_expected_file(tmp_path, text, match):
    (tmp_path / "bad.csv").write_text(text)
    with pytest.raises(ValueError, match=match):
        ex.load_expected("bad", tmp_path)


def test_well_formed_known_deviation_file(tmp_path):
    (tmp_path / "ok.csv").write_text(f"{HEADER}\nT,1,q,1,Hz,0,0.03,known deviation,1.5,0,"
                                     f"0.003,{_KD}\n{_OK}\n")
    kd, ok = ex.load_expected("ok", tmp_path)
    assert kd.known_deviation and kd.pinned == 1.5 and kd.pinned_tolerance == pytest.approx(0.0045)
    assert kd.origin.endswith("ok.csv:2")
    assert ok.kind == "reproduced" and ok.pinned is None and ok.pinned_tolerance is None


def test_missing_expected_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file"):
        ex.load_expected("nothing", tmp_path)


def test_result_validation():
    with pytest.raises(ValueError, match="not finite"):
        ex.result("T", 1, "q", float("nan"), "Hz")
    with pytest.raises(ValueError, match="unit must"):
        ex.result("T", 1, "q", 1.0, "kHz")
    with pytest.raises(ValueError, match="duplicate result key"):
        ex.write_results("x", [ex.result("T", 1, "q", 1.0, "Hz")] * 2, "/tmp/never-written")
