"""Controllers as JSON files (resetlab.paper.spec): the seven cases, the round trip, every error,
and the format's JSON Schema: valid, true of every shipped file, and in agreement with the loader.
"""

import copy
import json
import string
import sys
import tomllib
from dataclasses import replace
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from jsonschema import Draft202012Validator
from numpy.testing import assert_allclose, assert_array_equal

import resetlab.paper._spec_fields as fields
import resetlab.paper.spec as sp
from resetlab import UnstableLoopError
from resetlab.paper import case_cglp, case_shaping, paper_case, paper_spec
from resetlab.paper.results import find_root
from resetlab.plant import ModalPlant, Mode
from resetlab.units import hz_to_rad

CHECKOUT = Path(__file__).resolve().parents[1]
CASES = range(1, 8)
#: 1 Hz .. 5 kHz: below, around and above the crossover (250-330 Hz) and the modes.
W = hz_to_rad(np.geomspace(1.0, 5000.0, 60))


def _responses(loop):
    return (loop.open_loop(W, 1), loop.sensitivity(W, 3), loop.pseudo_sensitivity(W).S)


def _coefficients(sys):
    return [float(v) for v in np.atleast_1d(sys.num[0][0])], \
        [float(v) for v in np.atleast_1d(sys.den[0][0])]


def _case_dict(k):
    """The JSON data of the paper's Case ``k``: its shipped file, parsed."""
    resource = resources.files("resetlab.paper").joinpath(f"data/specs/case{k}.json")
    return json.loads(resource.read_text(encoding="utf-8"))


def _schema():
    """The controller files' JSON Schema, read as a user's tool reads it (package data)."""
    resource = resources.files("resetlab.paper").joinpath("data/schema/controller.schema.json")
    return json.loads(resource.read_text(encoding="utf-8"))


#: jsonschema's draft 2020-12 validator as any tool runs it: the schema alone, no change of
#: its types (the loader's reads Python's NaN as not a number; JSON has none).
STANDARD = Draft202012Validator(_schema())


def _design_files():
    """Every JSON file of designs/ and designs/quick/ (the committed designs and records)."""
    root = find_root()
    return sorted((root / "designs").glob("*.json")) + sorted((root / "designs" / "quick").glob(
        "*.json"))


# -- the paper's seven cases ------------------------------------------------------------------
@pytest.mark.parametrize("k", CASES)
def test_paper_case_is_the_loop_of_its_file_bit_for_bit(k):
    ours, theirs = load_spec_file(k).loop(), paper_case(k)
    for a, b in zip(_responses(ours), _responses(theirs), strict=True):
        assert_array_equal(a, b)
    for name in ("damping", "tracking", "shaping"):
        a, b = getattr(ours, name), getattr(theirs, name)
        assert (a is None) == (b is None)
        if a is not None:
            assert _coefficients(a) == _coefficients(b)


def load_spec_file(k):
    """Case ``k``'s file read through the general loader, as a user reads one."""
    path = CHECKOUT / "lib" / "resetlab" / "paper" / "data" / "specs" / f"case{k}.json"
    return sp.load_spec(path)


@pytest.mark.slow
@pytest.mark.parametrize("k", (1, 7))
def test_paper_spec_loop_on_another_plant_is_paper_case_there(k, stand_in_plant):
    ours, theirs = paper_spec(k).loop(stand_in_plant), paper_case(k, plant=stand_in_plant)
    for a, b in zip(_responses(ours), _responses(theirs), strict=True):
        assert_array_equal(a, b)


@pytest.mark.parametrize("k", CASES)
def test_shipped_files_are_written_as_save_spec_writes_them(k, tmp_path):
    resource = resources.files("resetlab.paper").joinpath(f"data/specs/case{k}.json")
    written = sp.save_spec(paper_spec(k), tmp_path / f"case{k}.json")
    assert written.read_bytes() == resource.read_bytes()  # canonical: byte for byte
    assert paper_spec(k).name == f"Case {k}"


def test_the_case_files_and_the_schema_are_package_data():
    globs = tomllib.loads((CHECKOUT / "pyproject.toml").read_text())["tool"]["setuptools"][
        "package-data"]["resetlab"]
    package = CHECKOUT / "lib" / "resetlab"
    # what setuptools ships: each glob expanded in the package ('*' does not cross '/')
    shipped = {p.relative_to(package).as_posix() for g in globs for p in package.glob(g)}
    for rel in [f"paper/data/specs/case{k}.json" for k in CASES] + [
            "paper/data/schema/controller.schema.json"]:
        assert rel in shipped, f"{rel} matches no [tool.setuptools.package-data] glob"


def test_paper_spec_refuses_a_case_that_is_not_one():
    with pytest.raises(ValueError, match="1..7"):
        paper_spec(8)


def test_paper_spec_values_are_the_tables():
    spec = paper_spec(6)
    assert spec.damping == sp.NrcDamping(1.0, 5680.0)
    assert spec.tracking.k_p == 1.2129 and spec.tracking.f_i_hz == 15.0
    assert spec.tracking.notches == (sp.NotchBlock(1000.0, 1.0571, 0.7),
                                     sp.NotchBlock(2582.0, 40.0, 5.0))
    assert spec.reset == sp.CgLpCorners(205.5480, 672.3213, 0.0)
    assert spec.shaping == sp.PaperShaping(200.0, 800.0, -0.4, 1.3, 2)
    assert paper_spec(1).reset is None and paper_spec(1).shaping is None


# -- the general forms reproduce the paper's blocks -------------------------------------------
@pytest.mark.slow
def test_case_7_with_general_blocks_is_case_7():
    # the CgLp as a general element with k_c C_l as its linear part, the shaping filter
    # and the NRC as plain transfer functions: the same loop
    cg = case_cglp(7)
    el = cg.reset_element
    num, den = _coefficients(cg.linear_part)
    d = _case_dict(7)
    d["reset"] = {"type": "element", "A_R": el.A_R.tolist(), "B_R": el.B_R.ravel().tolist(),
                  "C_R": el.C_R.ravel().tolist(), "D_R": el.D_R, "A_rho": el.A_rho.tolist(),
                  "linear_part": {"type": "tf", "num": num, "den": den}}
    num, den = _coefficients(case_shaping(7))
    d["shaping"] = {"type": "tf", "num": num, "den": den}
    num, den = _coefficients(paper_case(7).damping)
    d["damping"] = {"type": "tf", "num": num, "den": den}
    ours = sp.load_spec(d).loop()
    for a, b in zip(_responses(ours), _responses(paper_case(7)), strict=True):
        # the same coefficients through the same products: equal to rounding at most
        assert_allclose(a, b, rtol=1e-12, atol=0)


def test_cglp_by_phase_lead_has_that_lead():
    d = _case_dict(5)
    d["reset"] = {"type": "cglp", "phase_lead_deg": 20.0, "f_c_hz": 330.0,
                  "f_l_hz": 181.2853, "gamma": 0.0}
    spec = sp.load_spec(d)
    cg = spec.reset.build()
    h = cg.hosidf(np.array([hz_to_rad(330.0)]), 1)[0]
    assert np.rad2deg(np.angle(h)) == pytest.approx(20.0, abs=1e-8)  # design_cglp's tolerance
    assert spec.loop().reset.D_R == cg.D_R


@pytest.mark.slow
def test_custom_gamma_reaches_the_loop():
    d = _case_dict(7)
    d["name"], d["reset"]["gamma"] = "Case 7, gamma_r = 0.5", 0.5
    spec = sp.load_spec(d)
    assert spec.reset.build().gamma == 0.5
    loop = spec.loop()
    assert loop.reset.gamma.tolist() == [0.5]
    assert not np.allclose(loop.open_loop(W), paper_case(7).open_loop(W))
    # the same through dataclasses.replace
    again = replace(paper_spec(7), name=d["name"], reset=replace(paper_spec(7).reset,
                                                                    gamma=0.5))
    assert again == spec


def test_linear_loop_without_damping():
    d = _case_dict(1)
    d["damping"] = None
    loop = sp.load_spec(d).loop(check_stability=False)
    assert loop.damping is None and loop.reset is None


# -- round trip -------------------------------------------------------------------------------
def _custom_dicts():
    lead = _case_dict(4)
    lead["reset"] = {"type": "cglp", "phase_lead_deg": 15.0, "f_c_hz": 316.2,
                     "f_l_hz": 205.548, "gamma": 0.2}
    element = _case_dict(1)
    element["description"] = "two states, the second one not reset; tf damping"
    element["reset"] = {"type": "element", "A_R": [[-100.0, 0.0], [1.0, -300.0]],
                        "B_R": [1.0, 0.0], "C_R": [100.0, 30.0], "D_R": 0.5,
                        "A_rho": [[0.0, 0.0], [0.0, 1.0]]}
    element["damping"] = {"type": "tf", "num": [1.0, -2e4], "den": [1.0, 2e4]}
    element["shaping"] = {"type": "tf", "num": [1.0], "den": [1e-3, 1.0]}
    del element["description"]  # optional
    return [lead, element]


@pytest.mark.parametrize("data", [_case_dict(k) for k in (1, 7)] + _custom_dicts())
def test_round_trip(data, tmp_path):
    spec = sp.load_spec(data)
    path = sp.save_spec(spec, tmp_path / "sub" / "spec.json")
    back = sp.load_spec(path)
    assert back == spec and back.source == str(path)
    assert sp.save_spec(back, tmp_path / "again.json").read_text() == path.read_text()
    assert sp.load_spec(spec.to_dict()) == spec
    assert back.to_dict()["schema"] == sp.SCHEMA
    assert back.to_dict()["description"] == data.get("description", "")
    # what save_spec writes is a valid file of the format, for any JSON Schema tool
    STANDARD.validate(json.loads(path.read_text()))
    STANDARD.validate(spec.to_dict())


# -- errors -----------------------------------------------------------------------------------
def _set(path, value):
    """A change of the Case 7 data: set (or, value ``...``, delete) the field at ``path``."""
    def change(d):
        *parents, last = path
        for p in parents:
            d = d[p]
        if value is ...:
            del d[last]
        else:
            d[last] = value
    return change


def _rename(path, new):
    def change(d):
        *parents, last = path
        for p in parents:
            d = d[p]
        d[new] = d.pop(last)
    return change


_ELEMENT = {"type": "element", "A_R": [[-100.0, 0.0], [0.0, -300.0]], "B_R": [1.0, 1.0],
            "C_R": [100.0, 300.0], "D_R": 0.0, "A_rho": [[0.0, 0.0], [0.0, 0.0]]}

#: (change of Case 7's data, error type, field path named, words in the message)
BAD = {
    "unknown field": (_set(("tracking", "k_i"), 1.0), sp.SpecError, "tracking.k_i",
                      ("unknown field", "allowed in tracking, the tracking controller C_t: k_p, "
                                        "f_i_hz, notches, f_lpf_hz")),
    "unknown top-level field": (_set(("plant",), None), sp.SpecError, "plant",
                                "allowed in a controller spec: schema, name"),
    "rad suffix": (_rename(("tracking", "f_i_hz"), "f_i_rad"), sp.SpecError, "tracking.f_i_rad",
                   "did you mean 'f_i_hz'"),
    "no suffix": (_rename(("tracking", "f_i_hz"), "f_i"), sp.SpecError, "tracking.f_i",
                  "did you mean 'f_i_hz'"),
    "omega name": (_rename(("tracking", "f_lpf_hz"), "omega_lpf"), sp.SpecError,
                   "tracking.omega_lpf", "did you mean 'f_lpf_hz'"),
    "rad phase": (_set(("reset",), {"type": "cglp", "phase_lead_rad": 0.3, "f_c_hz": 300.0,
                                    "f_l_hz": 180.0, "gamma": 0.0}), sp.SpecError,
                  "reset.phase_lead_rad", "did you mean 'phase_lead_deg'"),
    "case of a name": (_rename(("shaping", "f_L_hz"), "f_l_hz"), sp.SpecError,
                       "shaping.f_l_hz", "did you mean 'f_L_hz'"),
    "lam for lambda": (_rename(("shaping", "lambda"), "lam"), sp.SpecError, "shaping.lam",
                       "did you mean 'lambda'"),
    "missing field": (_set(("tracking", "notches", 1, "q_num"), ...), sp.SpecError,
                      "tracking.notches[1].q_num", "missing (required in tracking.notches[1]"),
    "missing block": (_set(("shaping",), ...), sp.SpecError, "shaping", "missing"),
    "missing type": (_set(("damping", "type"), ...), sp.SpecError, "damping.type",
                     "'nrc', 'tf'"),
    "unknown type": (_set(("reset", "type"), "gfore"), sp.SpecError, "reset.type",
                     "must be one of 'cglp', 'element'; got 'gfore'"),
    "string for number": (_set(("tracking", "notches", 1, "q_num"), "40"), sp.SpecTypeError,
                          "tracking.notches[1].q_num", "must be a number; got '40'"),
    "bool for number": (_set(("tracking", "k_p"), True), sp.SpecTypeError, "tracking.k_p",
                        "must be a number; got true"),
    "null for number": (_set(("damping", "gamma"), None), sp.SpecTypeError, "damping.gamma",
                        "got null"),
    "list for object": (_set(("tracking",), []), sp.SpecTypeError, "tracking",
                        "must be an object"),
    "object for list": (_set(("tracking", "notches"), {}), sp.SpecTypeError,
                        "tracking.notches", "must be a list of notch objects"),
    "float fit order": (_set(("shaping", "fit_order"), 2.5), sp.SpecTypeError,
                        "shaping.fit_order", "must be an integer 1..8"),
    "name not a string": (_set(("name",), 7), sp.SpecTypeError, "name",
                          "must be a non-empty string; got 7"),
    "blank name": (_set(("name",), " "), sp.SpecError, "name",
                   "must be a non-empty string; got ' '"),
    "nan": (_set(("damping", "f_a_hz"), float("nan")), sp.SpecError, "damping.f_a_hz",
            "must be finite; got nan"),
    "inf": (_set(("tracking", "k_p"), float("inf")), sp.SpecError, "tracking.k_p",
            "must be finite"),
    "negative frequency": (_set(("tracking", "f_i_hz"), -15.0), sp.SpecError,
                           "tracking.f_i_hz", ("must be in [1e-6, 1e9] [Hz]", "got -15.0")),
    "zero notch frequency": (_set(("tracking", "notches", 0, "f_hz"), 0), sp.SpecError,
                             "tracking.notches[0].f_hz", ("must be in [1e-6, 1e9] [Hz]",
                                                          "got 0.0")),
    "negative q": (_set(("tracking", "notches", 1, "q_num"), -1.0), sp.SpecError,
                   "tracking.notches[1].q_num", ("must be in [1e-6, 1e6]", "got -1.0")),
    "Q zero": (_set(("shaping", "Q"), 0.0), sp.SpecError, "shaping.Q",
               ("must be in [1e-6, 1e6]", "got 0.0")),
    "zero gain": (_set(("tracking", "k_p"), 0.0), sp.SpecError, "tracking.k_p",
                  "must not be 0 (a loop without gain); got 0.0"),
    "gamma above 1": (_set(("reset", "gamma"), 1.5), sp.SpecError, "reset.gamma",
                      "must be in (-1, 1]"),
    "gamma -1": (_set(("reset", "gamma"), -1.0), sp.SpecError, "reset.gamma",
                 "must be in (-1, 1]"),
    "nrc gamma": (_set(("damping", "gamma"), -1.0), sp.SpecError, "damping.gamma",
                  ("must be in (0, 1e15]", "got -1.0")),
    "corners reversed": (_set(("reset", "f_f_hz"), 100.0), sp.SpecError, "reset.f_f_hz",
                         "must be > f_l_hz = 181.2853 [Hz]; got 100.0"),
    "shaping band reversed": (_set(("shaping", "f_H_hz"), 150.0), sp.SpecError,
                              "shaping.f_H_hz", "must be > f_L_hz = 200.0"),
    "fit order": (_set(("shaping", "fit_order"), 9), sp.SpecError, "shaping.fit_order",
                  "1..8; got 9"),
    "unreachable lead": (_set(("reset",), {"type": "cglp", "phase_lead_deg": 40.0,
                                           "f_c_hz": 330.0, "f_l_hz": 181.2853,
                                           "gamma": 0.0}),
                         sp.SpecError, "reset.phase_lead_deg", "40.0 deg is not reachable"),
    "both cglp forms": (_set(("reset", "phase_lead_deg"), 20.0), sp.SpecError, "reset",
                        ("by corners (f_l_hz, f_f_hz, gamma) or by phase lead", "not both",
                         "got fields type, f_l_hz, f_f_hz, gamma, phase_lead_deg")),
    "neither cglp form": (_set(("reset", "f_f_hz"), ...), sp.SpecError, "reset.f_f_hz",
                          "missing (required in reset, a CgLp by corners: type, f_l_hz, "
                          "f_f_hz, gamma)"),
    "phase lead half given": (_set(("reset",), {"type": "cglp", "f_c_hz": 330.0,
                                                "f_l_hz": 181.2853, "gamma": 0.0}),
                              sp.SpecError, "reset.phase_lead_deg",
                              "missing (required in reset, a CgLp by phase lead"),
    "schema version": (_set(("schema",), "resetlab.controller/2"), sp.SpecError, "schema",
                       "unknown schema version 'resetlab.controller/2'"),
    "no schema": (_set(("schema",), ...), sp.SpecError, "schema", "missing"),
    "shaping without reset": (_set(("reset",), None), sp.SpecError, "shaping",
                              "needs a reset element"),
    "unstable shaping": (_set(("shaping",), {"type": "tf", "num": [1.0], "den": [1.0, -1.0]}),
                         sp.SpecError, "shaping.den", "must be stable"),
    "improper tf": (_set(("damping",), {"type": "tf", "num": [1.0, 0.0], "den": [1.0]}),
                    sp.SpecError, "damping.num", "must be proper"),
    "tf leading zero": (_set(("damping",), {"type": "tf", "num": [1.0], "den": [0.0, 1.0]}),
                        sp.SpecError, "damping.den[0]",
                        "must not be 0 (the leading coefficient, which sets the degree)"),
    "tf empty": (_set(("damping",), {"type": "tf", "num": [], "den": [1.0]}), sp.SpecError,
                 "damping.num", "must not be empty; got []"),
    "tf entry": (_set(("damping",), {"type": "tf", "num": [1.0, "a"], "den": [1.0, 1.0]}),
                 sp.SpecTypeError, "damping.num[1]", "must be a number"),
    "element A_rho not diagonal": (
        _set(("reset",), {**_ELEMENT, "A_rho": [[0.0, 0.5], [0.0, 0.0]]}), sp.SpecError,
        "reset.A_rho[0][1]", "A_rho is diagonal"),
    "element A_rho above 1": (
        _set(("reset",), {**_ELEMENT, "A_rho": [[0.0, 0.0], [0.0, -1.5]]}), sp.SpecError,
        "reset.A_rho[1][1]", ("must be at most 1 in magnitude (|gamma_i| <= 1", "got -1.5")),
    "element B_R size": (_set(("reset",), {**_ELEMENT, "B_R": [1.0, 1.0, 1.0]}), sp.SpecError,
                         "reset.B_R", "must hold 2 numbers"),
    "element A_R ragged": (_set(("reset",), {**_ELEMENT, "A_R": [[-1.0, 0.0], [0.0]]}),
                           sp.SpecError, "reset.A_R", "square"),
    "element A_R entry": (_set(("reset",), {**_ELEMENT, "A_R": [[-1.0, 0.0], [0.0, None]]}),
                          sp.SpecTypeError, "reset.A_R[1][1]", "got null"),
    "element linear part": (_set(("reset",), {**_ELEMENT, "linear_part": {"type": "nrc"}}),
                            sp.SpecError, "reset.linear_part.type", "must be one of 'tf'"),
}


@pytest.mark.parametrize("case", list(BAD), ids=list(BAD))
def test_bad_spec_names_the_field(case):
    change, kind, field, words = BAD[case]
    data = copy.deepcopy(_case_dict(7))
    change(data)
    with pytest.raises(kind) as info:
        sp.load_spec(data)
    err = info.value
    assert err.field == field
    words = (words,) if isinstance(words, str) else words
    assert str(err).startswith(f"{field}: ") and all(w in str(err) for w in words), str(err)
    # one kind only: a wrong type is not also a value error, and the other way round
    assert isinstance(err, ValueError) != isinstance(err, TypeError)


def test_error_from_a_file_names_the_file(tmp_path):
    data = _case_dict(7)
    data["tracking"]["notches"][1]["q_num"] = -40.0
    path = tmp_path / "mine.json"
    path.write_text(json.dumps(data))
    with pytest.raises(sp.SpecError) as info:
        sp.load_spec(path)
    assert str(info.value) == (f"{path}: tracking.notches[1].q_num: must be in [1e-6, 1e6] "
                               f"(no filter's quality factor lies outside); got -40.0")
    assert info.value.source == str(path)


@pytest.mark.parametrize("text, words", [
    ("{\"schema\": ", "not valid JSON"),
    ("[1, 2]", "must be a JSON object"),
    ("{\"schema\": \"resetlab.controller/1\", \"schema\": \"x\"}", "duplicate field 'schema'"),
])
def test_bad_json_text(tmp_path, text, words):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises((sp.SpecError, sp.SpecTypeError), match=words) as info:
        sp.load_spec(path)
    assert str(info.value).startswith(str(path))


def test_missing_file_and_bad_source(tmp_path):
    with pytest.raises(FileNotFoundError, match="no controller spec"):
        sp.load_spec(tmp_path / "absent.json")
    with pytest.raises(TypeError, match="path .* or a mapping"):
        sp.load_spec(7)


def test_unstable_loop_names_the_spec(tmp_path):
    data = _case_dict(1)
    data["name"], data["tracking"]["k_p"] = "too much gain", 10.0
    path = sp.save_spec(sp.load_spec(data), tmp_path / "hot.json")
    spec = sp.load_spec(path)  # a valid spec: only the loop around the stage is unstable
    with pytest.raises(UnstableLoopError) as info:
        spec.loop()
    assert str(info.value).startswith(f"{path} (spec 'too much gain'): the base-linear "
                                      "closed loop is unstable")
    spec.loop(check_stability=False)  # asked not to check: built


def test_nrc_on_a_plant_without_dc_gain():
    free_mass = ModalPlant(1.0, 0.0, 1e4, (Mode(0.0, 0.0, 1e6), Mode(4000.0, 0.02, 1.0)))
    with pytest.raises(sp.SpecError) as info:
        paper_spec(1).loop(free_mass)
    assert info.value.field == "damping" and "DC gain" in str(info.value)


def test_bad_plant_type():
    with pytest.raises(TypeError, match="plant must be"):
        paper_spec(1).loop("stage")


def test_blocks_built_in_python_are_checked_too():
    with pytest.raises(sp.SpecError) as info:
        sp.NotchBlock(1000.0, -1.0, 0.7)
    assert info.value.field == "q_num"
    with pytest.raises(sp.SpecTypeError) as info:
        sp.TrackingBlock(1.0, 10.0, [{"f_hz": 1000.0, "q_num": 1.0, "q_den": 0.7}], 5e3)
    assert info.value.field == "notches[0]" and "load_spec" in str(info.value)
    spec = paper_spec(7)
    with pytest.raises(sp.SpecError) as info:
        replace(spec, reset=None)
    assert info.value.field == "shaping"
    with pytest.raises(sp.SpecError) as info:
        replace(spec.reset, gamma=2.0)
    assert info.value.field == "gamma"


def test_spec_errors_pickle():
    import pickle

    err = sp.SpecError("reset.gamma", "must be in (-1, 1]; got 2.0", "x.json")
    back = pickle.loads(pickle.dumps(err))
    assert (type(back), str(back), back.field) == (sp.SpecError, str(err), "reset.gamma")


def test_blocks_built_in_python_keep_floats_and_take_an_integral_fit_order():
    assert sp.NotchBlock(1000, 1, 2).to_dict() == {"f_hz": 1000.0, "q_num": 1.0, "q_den": 2.0}
    assert type(sp.NotchBlock(1000, 1, 2).f_hz) is float
    shaping = sp.PaperShaping(200, 800, -1, 1, 2.0)  # 2.0 is an integer in JSON Schema
    assert shaping.fit_order == 2 and type(shaping.fit_order) is int
    with pytest.raises(sp.SpecTypeError, match="fit_order: must be an integer 1..8; got 2.5"):
        sp.PaperShaping(200, 800, -1, 1, 2.5)
    assert sp.TfBlock([1.0], [1e-3, 1.0]).num == (1.0,)  # lists kept as tuples
    with pytest.raises(sp.SpecTypeError, match="source: must be a string; got 7"):
        replace(paper_spec(1), source=7)


# -- the schema -------------------------------------------------------------------------------
def _schemas(node, where="#"):
    """Every subschema of ``node`` with its JSON pointer."""
    if isinstance(node, dict):
        yield where, node
        for key, value in node.items():
            yield from _schemas(value, f"{where}/{key}")
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from _schemas(value, f"{where}/{i}")


def test_the_schema_is_valid_draft_2020_12_and_names_the_format():
    schema = _schema()
    Draft202012Validator.check_schema(schema)  # against the draft's metaschema
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    assert schema["$id"].endswith(sp.SCHEMA) and schema["properties"]["schema"]["const"] == \
        sp.SCHEMA


def test_every_field_of_the_schema_has_a_description_with_its_unit():
    conditions = ("/if", "/then", "/not", "/anyOf")  # what a rule tests, not a definition
    objects = [(w, n) for w, n in _schemas(_schema())
               if "properties" in n and not any(c in w for c in conditions)]
    assert len(objects) >= 10
    for where, node in objects:
        if "additionalProperties" not in node:  # a block's type alone, before its definition
            assert list(node["properties"]) == ["type"], where
            continue
        assert node["additionalProperties"] is False and node["required"], where
        for name, field in node["properties"].items():
            if name == "type":
                continue
            assert field.get("description"), f"{where}/properties/{name} has no description"
            unit = {"_hz": "[Hz]", "_deg": "[deg]"}.get(name[name.rfind("_"):], "")
            assert unit in field["description"], f"{where}/properties/{name}: no {unit}"


def test_jsonschema_takes_a_boolean_for_no_number_and_2_0_for_an_integer():
    # what the schema's "number" and "integer" mean, as the loader's validator means them
    assert not Draft202012Validator({"type": "number"}).is_valid(True)
    assert Draft202012Validator({"type": "integer"}).is_valid(2.0)
    assert not Draft202012Validator({"type": "integer"}).is_valid(2.5)


@pytest.mark.parametrize("k", CASES)
def test_the_schema_validates_the_case_files(k):
    STANDARD.validate(_case_dict(k))


def test_the_schema_validates_the_committed_designs():
    files = _design_files()
    controllers = [p for p in files if json.loads(p.read_text())["schema"] == sp.SCHEMA]
    assert {p.name for p in controllers} >= {"case8.json", "case7_constrained.json"}
    assert len(controllers) >= 4  # designs/ and designs/quick/
    for path in files:
        data = json.loads(path.read_text())
        if path in controllers:
            STANDARD.validate(data)
            assert sp.load_spec(path).name == data["name"]
        else:  # the searches' records, other formats (resetlab.design-search/1, -front/1)
            assert data["schema"] in ("resetlab.design-search/1", "resetlab.design-front/1")
            assert not STANDARD.is_valid(data)


# -- the loader and the schema agree ----------------------------------------------------------
def _bases():
    """Valid files of every form: the cases, the designs, the general blocks."""
    designs = [json.loads(p.read_text()) for p in _design_files()]
    return [_case_dict(k) for k in CASES] + _custom_dicts() + [
        d for d in designs if d["schema"] == sp.SCHEMA]


BASES = _bases()
#: The loader's refusals of data the schema takes: the checks resetlab.paper._spec_fields's
#: docstring lists as staying in Python (relations between fields, physics).
PYTHON_ONLY = ("must be > f_l_hz", "must be > f_L_hz", "is not reachable", "must be proper",
               "must be stable", "must be square", "to match A_R", "one per state of A_R",
               "A_rho is diagonal")
#: Values beyond every number's bounds (the largest, 1e100, is a tf coefficient's).
OUT_OF_RANGE = (1e300, -1e300, 10**400, -(10**400))
#: Values at or near some field's bounds: in range for some fields, out for others.
EDGES = (0, 0.0, -1.0, 1, 1e-7, 1e6, 1.5e9, 1e16, 8, 9, 33)


def _paths(node, prefix=()):
    """(keys, leaves): the paths of every object key, and of every scalar value."""
    keys, leaves = [], []
    items = node.items() if isinstance(node, dict) else enumerate(node)
    for key, value in items:
        path = (*prefix, key)
        if isinstance(node, dict):
            keys.append(path)
        if isinstance(value, dict | list) and value:
            k, v = _paths(value, path)
            keys, leaves = keys + k, leaves + v
        else:
            leaves.append(path)
    return keys, leaves


def _at(node, path):
    for p in path:
        node = node[p]
    return node


def _dotted(path):
    return "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in path).lstrip(".")


@st.composite
def mutants(draw):
    """A valid file changed once: a field removed, renamed by one letter, given a value of
    another type, a value beyond every bound, at an edge, or scaled within its range."""
    doc = copy.deepcopy(draw(st.sampled_from(BASES)))
    keys, leaves = _paths(doc)
    numbers = [p for p in leaves if type(_at(doc, p)) in (int, float)]
    kind = draw(st.sampled_from(["removed", "renamed", "wrong type", "out of range", "edge",
                                 "scaled"]))
    path = draw(st.sampled_from(keys if kind in ("removed", "renamed") else
                                leaves if kind == "wrong type" else numbers))
    parent, last = _at(doc, path[:-1]), path[-1]
    if kind == "removed":
        del parent[last]
    elif kind == "renamed":
        i = draw(st.integers(0, len(last) - 1))
        new = last[:i] + draw(st.sampled_from(string.ascii_letters + "_")) + last[i + 1:]
        assume(new not in parent)
        parent[new] = parent.pop(last)
        path = (*path[:-1], new)
    elif kind == "wrong type":
        old = parent[last]
        others = {float: ["40", True, None, [], {}], int: ["8", False, None, [1]],
                  str: [7, None, True, ["x"]], type(None): [7, "x", True, []]}[type(old)]
        parent[last] = draw(st.sampled_from(others))
    else:
        parent[last] = draw(st.sampled_from(OUT_OF_RANGE if kind == "out of range" else EDGES)
                            if kind != "scaled" else st.floats(0.5, 2.0).map(
                                lambda f, v=parent[last]: v * f))
    return kind, _dotted(path), doc


@pytest.mark.slow
@settings(max_examples=300, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(mutant=mutants())
def test_the_loader_and_the_schema_refuse_and_accept_the_same_files(mutant):
    kind, where, doc = mutant
    schema_takes = STANDARD.is_valid(doc)
    try:
        sp.load_spec(doc)
    except (sp.SpecError, sp.SpecTypeError) as exc:
        if schema_takes:  # only what the schema cannot state
            assert any(w in exc.reason for w in PYTHON_ONLY), f"{kind} {where}: {exc}"
        # the error names the changed field, or the object it is in
        assert exc.field.split(".")[0].split("[")[0] == where.split(".")[0].split("[")[0], \
            f"{kind} {where}: {exc}"
    else:
        assert schema_takes, f"{kind} {where}: the loader takes what the schema refuses: " \
                             f"{list(STANDARD.iter_errors(doc))[0].message}"
        assert kind in ("removed", "edge", "scaled"), (kind, where)  # renamed, mistyped: never


# -- the messages: path, value, what is allowed, the nearest name -------------------------------
@pytest.mark.parametrize("change, message", [
    # misspelt: the nearest known field of that object
    (_rename(("tracking", "notches", 0, "q_den"), "q_dem"),
     "tracking.notches[0].q_dem: unknown field (did you mean 'q_den'?); allowed in "
     "tracking.notches[0], a notch: f_hz, q_num, q_den"),
    (_rename(("damping", "f_a_hz"), "f_a"),
     "damping.f_a: unknown field (did you mean 'f_a_hz'? frequencies are given in Hz, the unit "
     "in the name); allowed in damping, an NRC: type, gamma, f_a_hz"),
    # mistyped
    (_set(("shaping", "Q"), "1.15"), "shaping.Q: must be a number; got '1.15'"),
    (_set(("tracking", "notches"), 2), "tracking.notches: must be a list of notch objects; got 2"),
    (_set(("reset",), 0), "reset: must be an object {...} or null; got 0"),
    # out of range
    (_set(("tracking", "notches", 0, "f_hz"), 2e9),
     "tracking.notches[0].f_hz: must be in [1e-6, 1e9] [Hz] (a micro-hertz to a gigahertz: no "
     "controller's frequency lies outside); got 2000000000.0"),
    (_set(("reset", "gamma"), -1),
     "reset.gamma: must be in (-1, 1] (|gamma| <= 1; -1 has no CgLp: omega_r = 0 there, "
     "Eq. 21); got -1.0"),
    (_set(("shaping", "fit_order"), 0), "shaping.fit_order: must be an integer 1..8; got 0"),
])
def test_a_message_names_the_path_the_value_and_what_is_allowed(change, message):
    data = _case_dict(7)
    change(data)
    with pytest.raises((sp.SpecError, sp.SpecTypeError)) as info:
        sp.load_spec(data)
    assert str(info.value) == message


def test_of_several_errors_the_highest_in_the_file_is_named():
    data = _case_dict(7)
    data["tracking"]["notches"][1]["q_num"] = "40"  # deeper: not this one
    data["shaping"]["f_h_hz"] = data["shaping"].pop("f_H_hz")  # unknown and missing: this
    with pytest.raises(sp.SpecError) as info:
        sp.load_spec(data)
    assert info.value.field == "shaping.f_h_hz"
    assert "did you mean 'f_H_hz'?" in str(info.value)


def test_without_jsonschema_the_message_names_the_extra(monkeypatch):
    fields._validator.cache_clear()  # the validators are made once, on first use
    monkeypatch.setitem(sys.modules, "jsonschema", None)  # import jsonschema fails
    try:
        with pytest.raises(ImportError, match=r"checks controller files against their JSON "
                                              r"Schema with jsonschema, which needs the paper "
                                              r"extra: pip install 'resetlab\[paper\]'"):
            sp.load_spec(_case_dict(1))
    finally:
        monkeypatch.undo()
        fields._validator.cache_clear()
    assert sp.load_spec(_case_dict(1)) == paper_spec(1)
