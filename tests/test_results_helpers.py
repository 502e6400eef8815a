"""The notebooks' helpers of resetlab.paper.results: the verdict lines and the count of values
within the paper's tolerance, against hand-made cases."""

import pytest

from resetlab.paper import results as ex


def _row(case, quantity, value, atol, rtol, kind="reproduced", pinned=None):
    pins = (None, None, None) if pinned is None else (pinned, 0.0, 0.01)
    return ex.ExpectedRow("Table VII", case, quantity, value, "um", atol, rtol,
                          "known deviation: test" if pinned is not None else "Table VII", kind,
                          *pins)


def test_count_within_matches_a_hand_count():
    # tolerance atol + rtol |value| = 0.125 + 0.125 * 1 = 0.25 (binary fractions: exact bounds)
    expected = [_row(k, "rms_error_at_1hz", 1.0, 0.125, 0.125) for k in (1, 2, 3)]
    expected += [_row(4, "rms_error_at_1hz", 1.0, 0.125, 0.125, "known deviation", 2.0),
                 _row(5, "rms_error_at_1hz", 1.0, 0.125, 0.125)]
    values = {("Table VII", 1, "rms_error_at_1hz"): 1.125,  # +0.125: within
              ("Table VII", 2, "rms_error_at_1hz"): 1.375,  # +0.375: outside
              ("Table VII", 3, "rms_error_at_1hz"): 0.75,  # -0.25: within (on the bound)
              ("Table VII", 4, "rms_error_at_1hz"): 2.0}  # its pinned value: outside the paper's
    # case 5 has no value: not counted
    assert ex.count_within(expected, values) == (2, 4)
    assert ex.count_within(expected, {}) == (0, 0)
    assert [e.admits(values[e.key]) for e in expected[:4]] == [True, False, True, False]


def test_count_within_agrees_with_the_comparison():
    """A reproduced row counted within tolerance is exactly a row the comparison passes."""
    expected = [_row(k, "rms_error_at_5hz", 0.003, 0.00005, 0.15) for k in range(1, 8)]
    values = {e.key: 0.003 * (1 + 0.05 * (e.case - 4)) for e in expected}  # -15 % .. +15 %
    cmp = ex.compare(expected, [ex.result(*k, v, "um") for k, v in values.items()])
    assert ex.count_within(expected, values) == (sum(not r.failed for r in cmp.rows), 7)


def test_count_within_names_a_value_without_expected_row():
    with pytest.raises(KeyError, match=r"no expected row for \('Table VII', 9, 'x'\)"):
        ex.count_within([_row(1, "x", 1.0, 0.0, 0.1)], {("Table VII", 9, "x"): 1.0})


def test_verdict_lines():
    rows = [ex.claim("a_holds", True, "1.0 dB", case=4), ex.result("Table VI", 1, "pm", 60, "deg"),
            ex.claim("b_fails", False, "")]
    assert ex.verdict_lines(rows) == ["a_holds: holds (1.0 dB)", "b_fails: does NOT hold ()"]
    assert ex.verdict_lines(rows, case=True) == ["case 4 a_holds: holds (1.0 dB)",
                                                 "case 0 b_fails: does NOT hold ()"]
    assert ex.verdict_lines(rows, tag="linear stage", notes=False) == [
        "a_holds (linear stage): holds", "b_fails (linear stage): does NOT hold"]
    assert ex.verdict_lines(rows[1:2]) == []


def test_print_verdicts(capsys):
    ex.print_verdicts([ex.claim("a", False, "n")], case=True)
    assert capsys.readouterr().out == "case 0 a: does NOT hold (n)\n"
