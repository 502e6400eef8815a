"""resetlab.paper.cases: the transcribed tables equal expected/, and the seven loops are built
from them as the paper says."""

import re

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
        c = pc.CASES[k].cglp
        assert c is pc.CGLP_TABLE[pc.CASES[k].phi_l_deg]
        got.update({(k, "phi_l"): (c.phi_l_deg, "deg"), (k, "omega_l"): (c.f_l_hz, "Hz"),
                    (k, "omega_r"): (c.f_r_hz, "Hz"), (k, "omega_f"): (c.f_f_hz, "Hz")})
    assert got == want  # transcriptions of the same printed decimals: equal floats


def test_table_iv_equals_expected():
    want = _values(_rows("Table IV"))
    got = {}
    for k, s in pc.SHAPING_TABLE.items():
        got.update({(k, "phi_l"): (s.phi_l_deg, "deg"), (k, "omega_L"): (s.f_L_hz, "Hz"),
                    (k, "omega_H"): (s.f_H_hz, "Hz"), (k, "lambda"): (s.lam, "1"),
                    (k, "Q"): (s.Q, "1")})
        assert pc.CASES[k].shaping is s and s.phi_l_deg == pc.CASES[k].phi_l_deg
    assert got == want


# Table V's quantities and the TrackingSpec fields they are (expected/README.md's names)
_TABLE_V = {"k_p": ("k_p", "1"), "omega_i": ("f_i_hz", "Hz"), "omega_N1": ("f_N1_hz", "Hz"),
            "Q_11": ("Q_11", "1"), "Q_12": ("Q_12", "1"), "omega_N2": ("f_N2_hz", "Hz"),
            "Q_21": ("Q_21", "1"), "Q_22": ("Q_22", "1"), "omega_lpf": ("f_lpf_hz", "Hz")}


def test_table_v_equals_expected():
    want = _values(_rows("Table V"))
    got = {(k, q): (getattr(spec, f), u) for k, spec in pc.TRACKING_TABLE.items()
           for q, (f, u) in _TABLE_V.items()}
    assert got == want
    # and the result rows the notebooks write use the same quantities and units
    for k, spec in pc.TRACKING_TABLE.items():
        rows = {(r.case, r.quantity): (r.value, r.unit)
                for r in pc.tracking_rows("Table V", k, spec)}
        assert rows == {key: v for key, v in want.items() if key[0] == k}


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
    got.update({(k, "phi_l"): (c.phi_l_deg, "deg") for k, c in pc.CASES.items()
                if c.phi_l_deg is not None})
    assert got == want


def test_table_vi_tolerance_equals_expected():
    rows = _rows("Table VI")
    for (stem, case, q), (_, unit, atol, rtol) in rows.items():
        if q == "phi_l":
            continue  # a design value (half a printed digit), not a model tolerance
        assert calibration.TABLE_VI_TOLERANCE[q] == (atol, rtol, unit), (stem, case, q)
    assert {q for (_, _, q) in rows} - {"phi_l"} == set(calibration.TABLE_VI_TOLERANCE)


def test_every_case_is_tabled():
    assert sorted(pc.CASES) == list(range(1, 8))
    assert [pc.CASES[k].phi_l_deg for k in range(1, 8)] == [None, 5, 10, 15, 20, 15, 20]
    assert all(pc.CASES[k].tracking is pc.TRACKING_TABLE[k] for k in range(1, 8))


# -- case_spec -----------------------------------------------------------------------------------
@pytest.mark.parametrize("k", [1, 7, np.int64(3), np.int32(5), np.uint8(6)])
def test_case_spec_accepts_integers(k):
    assert pc.case_spec(k) is pc.CASES[int(k)]


@pytest.mark.parametrize("k", [0, 8, -1, 2.0, True, False, "3", None, np.int64(9), 3.5])
def test_case_spec_refuses(k):
    with pytest.raises(ValueError, match="case must be an integer 1..7; got "
                                         + re.escape(repr(k)) + "$"):
        pc.case_spec(k)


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
    c_t = pc.tracking_controller(pc.TRACKING_TABLE[k])(s)
    lin = 1.0 if cg is None else cg.linear_part(s)
    assert_allclose(loop.tracking(s), lin * c_t, rtol=1e-12)
    if cg is not None:
        assert _same_element(loop.reset, cg.reset_element)
        spec = pc.CASES[k].cglp
        assert cg.omega_l == hz_to_rad(spec.f_l_hz) and cg.omega_f == hz_to_rad(spec.f_f_hz)
        assert cg.gamma == pc.CGLP_GAMMA
    if k in (6, 7):
        assert_allclose(loop.shaping(s), pc.case_shaping(k)(s), rtol=1e-12)
    loop.check_stable()


def _tracking_by_hand(spec, s):
    """Eq. (14)-(15) written out: k_p (1 + w_i/s) N_1 N_2 w_lpf/(s + w_lpf)."""
    def notch(f, q1, q2):
        w = hz_to_rad(f)
        return ((s / w) ** 2 + s / (q1 * w) + 1) / ((s / w) ** 2 + s / (q2 * w) + 1)

    wi, wl = hz_to_rad(spec.f_i_hz), hz_to_rad(spec.f_lpf_hz)
    return (spec.k_p * (1 + wi / s) * notch(spec.f_N1_hz, spec.Q_11, spec.Q_12)
            * notch(spec.f_N2_hz, spec.Q_21, spec.Q_22) * wl / (s + wl))


@pytest.mark.parametrize("k", [1, 2, 3, 4])
def test_tracking_controller_is_the_product_of_its_factors(k):
    spec = pc.TRACKING_TABLE[k]
    s = 1j * _F
    assert_allclose(pc.tracking_controller(spec)(s), _tracking_by_hand(spec, s), rtol=1e-12)


def test_cases_4_to_7_share_one_tracking_controller(loops):
    specs = [pc.TRACKING_TABLE[k] for k in (4, 5, 6, 7)]
    assert all(s == specs[0] for s in specs)
    assert pc.TRACKING_TABLE[3] != specs[0]
    s = 1j * _F
    ref = pc.tracking_controller(specs[0])(s)
    for k in (4, 5, 6, 7):
        # the loops' tracking blocks differ only by their CgLps' k_c C_l
        assert_allclose(loops[k].tracking(s) / pc.case_cglp(k).linear_part(s), ref, rtol=1e-12)
