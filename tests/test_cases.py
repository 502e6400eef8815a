"""resetlab.paper.cases: the seven case files hold Tables II, IV and V as expected/ has them,
and their loops are the paper's formulas."""

import re
from dataclasses import replace

import numpy as np
import pytest
from numpy.testing import assert_allclose

from resetlab.paper import calibration, paper_case
from resetlab.paper import cases as pc
from resetlab.paper.results import load_expected
from resetlab.reset import ResetElement
from resetlab.units import hz_to_rad

# only these ExpectedRow fields are used: expected/ may gain columns (kind, pinned) meanwhile
_STEMS = ("cglp_hosidf", "shaping_filter", "open_loop", "closed_loop", "virtual_experiment")


def _rows(artefact):
    """{(stem, case, quantity): (value, unit, atol, rtol)} of one artefact over expected/."""
    out = {}
    for stem in _STEMS:
        for r in load_expected(stem):
            if r.artefact == artefact:
                out[stem, r.case, r.quantity] = (r.value, r.unit, r.atol, r.rtol)
    assert out, artefact
    return out


def _values(rows):
    """{(case, quantity): (value, unit)}, checking repeats across stems agree."""
    out = {}
    for (_, case, q), (v, unit, _, _) in rows.items():
        assert out.setdefault((case, q), (v, unit)) == (v, unit), (case, q)
    return out


def test_table_ii_equals_expected():
    want = _values(_rows("Table II"))
    got = {}
    for k in (2, 3, 4, 5):
        c = pc.paper_spec(k).reset
        got.update({(k, "phi_l"): (pc.PHASE_LEAD_DEG[k], "deg"), (k, "omega_l"): (c.f_l_hz, "Hz"),
                    (k, "omega_f"): (c.f_f_hz, "Hz")})
    # omega_r is no input: the CgLp's omega_r is computed from the corners (test_reset)
    assert got == {key: v for key, v in want.items() if key[1] != "omega_r"}
    assert {key[1] for key in want} == {"phi_l", "omega_l", "omega_r", "omega_f"}
    # Cases 6 and 7 take the 15 and 20 deg CgLps of Cases 4 and 5
    assert pc.paper_spec(6).reset == pc.paper_spec(4).reset
    assert pc.paper_spec(7).reset == pc.paper_spec(5).reset
    assert all(pc.paper_spec(k).reset.gamma == pc.CGLP_GAMMA for k in range(2, 8))


def test_table_iv_equals_expected():
    want = _values(_rows("Table IV"))
    got = {}
    for k in (6, 7):
        s = pc.paper_spec(k).shaping
        got.update({(k, "phi_l"): (pc.PHASE_LEAD_DEG[k], "deg"), (k, "omega_L"): (s.f_L_hz, "Hz"),
                    (k, "omega_H"): (s.f_H_hz, "Hz"), (k, "lambda"): (s.lam, "1"),
                    (k, "Q"): (s.Q, "1")})
        assert s.fit_order == 2  # the paper's second-order fit of C_L
    assert got == want
    assert [k for k in pc.CASES if pc.paper_spec(k).shaping is not None] == [6, 7]


# Table V's quantities and the fields of a case file's tracking block they are
_TABLE_V = {"k_p": (lambda t: t.k_p, "1"), "omega_i": (lambda t: t.f_i_hz, "Hz"),
            "omega_N1": (lambda t: t.notches[0].f_hz, "Hz"),
            "Q_11": (lambda t: t.notches[0].q_num, "1"),
            "Q_12": (lambda t: t.notches[0].q_den, "1"),
            "omega_N2": (lambda t: t.notches[1].f_hz, "Hz"),
            "Q_21": (lambda t: t.notches[1].q_num, "1"),
            "Q_22": (lambda t: t.notches[1].q_den, "1"),
            "omega_lpf": (lambda t: t.f_lpf_hz, "Hz")}


def test_table_v_equals_expected():
    want = _values(_rows("Table V"))
    tracking = {k: pc.paper_spec(k).tracking for k in pc.CASES}
    got = {(k, q): (field(t), u) for k, t in tracking.items() for q, (field, u) in _TABLE_V.items()}
    assert got == want
    assert all(len(t.notches) == 2 for t in tracking.values())
    # and the result rows the notebooks write use the same quantities and units
    for k, t in tracking.items():
        rows = {(r.case, r.quantity): (r.value, r.unit) for r in pc.tracking_rows("Table V", k, t)}
        assert rows == {key: v for key, v in want.items() if key[0] == k}


def test_tracking_rows_refuses_another_number_of_notches():
    t = pc.paper_spec(1).tracking
    with pytest.raises(ValueError, match="Table V's two notches; got 1"):
        pc.tracking_rows("Table V", 1, replace(t, notches=t.notches[:1]))


def test_the_nrc_of_every_file_is_the_papers():
    for k in pc.CASES:
        d = pc.paper_spec(k).damping
        assert (d.gamma, d.f_a_hz) == (pc.NRC_GAMMA, pc.NRC_N * pc.F_FIRST_RESONANCE_HZ)


@pytest.mark.parametrize("artefact, table, quantities", [
    ("Table III", pc.TABLE_III, ("omega_b", "pm", "gm")),
    ("Table VI", pc.TABLE_VI, ("omega_b", "pm", "gm", "omega_c")),
])
def test_tables_iii_and_vi_equal_expected(artefact, table, quantities):
    want = _values(_rows(artefact))
    units = {"omega_b": "Hz", "pm": "deg", "gm": "dB", "omega_c": "Hz"}
    got = {(k, q): (v, units[q]) for k, row in table.items()
           for q, v in zip(quantities, row, strict=True)}
    # the phase lead of each CgLp case is printed in both tables too
    got.update({(k, "phi_l"): (lead, "deg") for k, lead in pc.PHASE_LEAD_DEG.items()
                if lead is not None})
    assert got == want


def test_table_vi_tolerance_equals_expected():
    rows = _rows("Table VI")
    for (stem, case, q), (_, unit, atol, rtol) in rows.items():
        if q == "phi_l":
            continue  # a design value (half a printed digit), not a model tolerance
        assert calibration.TABLE_VI_TOLERANCE[q] == (atol, rtol, unit), (stem, case, q)
    assert {q for (_, _, q) in rows} - {"phi_l"} == set(calibration.TABLE_VI_TOLERANCE)


def test_every_case_has_a_file():
    assert pc.CASES == tuple(range(1, 8)) and sorted(pc.PHASE_LEAD_DEG) == list(pc.CASES)
    assert [pc.PHASE_LEAD_DEG[k] for k in pc.CASES] == [None, 5, 10, 15, 20, 15, 20]
    assert [pc.paper_spec(k).reset is None for k in pc.CASES] == [True] + [False] * 6


# -- case_number -------------------------------------------------------------------------------
@pytest.mark.parametrize("k", [1, 7, np.int64(3), np.int32(5), np.uint8(6)])
def test_case_number_accepts_integers(k):
    assert pc.case_number(k) == int(k) and type(pc.case_number(k)) is int


@pytest.mark.parametrize("k", [0, 8, -1, 2.0, True, False, "3", None, np.int64(9), 3.5])
@pytest.mark.parametrize("function", [pc.case_number, pc.paper_spec, pc.paper_case])
def test_a_case_that_is_not_one_is_refused(k, function):
    with pytest.raises(ValueError, match="case must be an integer 1..7; got "
                                         + re.escape(repr(k)) + "$"):
        function(k)


# -- the loops -----------------------------------------------------------------------------------
_F = hz_to_rad(np.array([3.0, 150.0, 710.0, 1100.0, 2582.0, 4000.0]))


def _same_element(a: ResetElement, b: ResetElement) -> bool:
    return all(np.array_equal(getattr(a, m), getattr(b, m))
               for m in ("A_R", "B_R", "C_R", "D_R", "A_rho"))


@pytest.fixture(scope="module")
def loops():
    return {k: paper_case(k) for k in range(1, 8)}


@pytest.mark.slow
@pytest.mark.parametrize("k", range(1, 8))
def test_paper_case_blocks(loops, k):
    loop = loops[k]
    cg = pc.case_cglp(k)
    assert (cg is None) == (k == 1) and (loop.reset is None) == (k == 1)
    assert (loop.shaping is not None) == (k in (6, 7))
    # damping: the NRC k (s - w_a)/(s + w_a), k = gamma/|G(0)|, w_a = n 710 Hz (Sec. III-C)
    s = 1j * _F
    wa = pc.NRC_N * hz_to_rad(pc.F_FIRST_RESONANCE_HZ)
    nrc = pc.NRC_GAMMA / loop.plant.dc_gain * (s - wa) / (s + wa)
    assert_allclose(loop.damping(s), nrc, rtol=1e-12)  # one rational function: rounding
    # tracking: C_t of Table V, after the CgLp's k_c C_l for Cases 2-7
    c_t = _tracking_by_hand(pc.paper_spec(k).tracking, s)
    lin = 1.0 if cg is None else cg.linear_part(s)
    assert_allclose(loop.tracking(s), lin * c_t, rtol=1e-12)
    if cg is not None:
        assert _same_element(loop.reset, cg.reset_element)
        spec = pc.paper_spec(k).reset
        assert cg.omega_l == hz_to_rad(spec.f_l_hz) and cg.omega_f == hz_to_rad(spec.f_f_hz)
        assert cg.gamma == pc.CGLP_GAMMA
    if k in (6, 7):
        assert_allclose(loop.shaping(s), pc.case_shaping(k)(s), rtol=1e-12)
    loop.check_stable()


def _tracking_by_hand(t, s):
    """Eq. (14)-(15) written out: k_p (1 + w_i/s) N_1 N_2 w_lpf/(s + w_lpf)."""
    def notch(n):
        w = hz_to_rad(n.f_hz)
        return ((s / w) ** 2 + s / (n.q_num * w) + 1) / ((s / w) ** 2 + s / (n.q_den * w) + 1)

    wi, wl = hz_to_rad(t.f_i_hz), hz_to_rad(t.f_lpf_hz)
    return t.k_p * (1 + wi / s) * notch(t.notches[0]) * notch(t.notches[1]) * wl / (s + wl)


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_tracking_controller_is_the_product_of_its_factors(k):
    t = pc.paper_spec(k).tracking
    s = 1j * _F
    assert_allclose(t.build()(s), _tracking_by_hand(t, s), rtol=1e-12)


def test_cases_4_to_7_share_one_tracking_controller(loops):
    specs = [pc.paper_spec(k).tracking for k in (4, 5, 6, 7)]
    assert all(s == specs[0] for s in specs)
    assert pc.paper_spec(3).tracking != specs[0]
    s = 1j * _F
    ref = specs[0].build()(s)
    for k in (4, 5, 6, 7):
        # the loops' tracking blocks differ only by their CgLps' k_c C_l
        assert_allclose(loops[k].tracking(s) / pc.case_cglp(k).linear_part(s), ref, rtol=1e-12)
