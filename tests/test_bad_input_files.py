"""Bad files get a clear error naming the file, the line or field, the value and what is allowed.

The readers of a user's files (controller specs, loop files, plant files, frequency-response
CSVs, the compare command's results files, the scorecard's list of controller files): one row
per kind of bad file (not UTF-8, too large, nested too deeply, a number beyond what a
physical controller or measurement reaches, a cell Python's ``float`` takes but no data file
means, two controllers of one name), in the format of :mod:`tests.test_bad_input`'s table;
then the delay estimate's warning on a phase that jumps by 180 deg, its speed on 10^5 rows,
and property-based tests: random values at random fields of a valid controller file, random
bytes, and malformed CSVs are refused with a clear error or read as valid data, never with
another exception, never as NaN.
"""

from __future__ import annotations

import copy
import json
import math
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import resetlab as rl
import resetlab.paper
from resetlab.paper.results import read_results
from resetlab.paper.scorecard import score_beside_cases
from resetlab.paper.spec import SpecError, SpecTypeError, load_spec, spec_from_json

CASE7_PATH = Path(resetlab.paper.__file__).parent / "data" / "specs" / "case7.json"
CASE7 = json.loads(CASE7_PATH.read_text(encoding="utf-8"))
GOOD_PLANT = {"gain": 0.5, "delay": 1e-4, "omega_lag": 2e4,
              "modes": [{"omega": 4000.0, "zeta": 0.02, "residue": 1.0}]}
GOOD_CSV = "f_hz,magnitude,phase_deg\n10,0.4003,-0.61\n12.5,0.4004,-0.76\n20,0.41,-1.5\n"
DEEP = "[" * 100_000 + "]" * 100_000
BIG_INT = "1" + "0" * 400  # 401 digits: above any double's 309
ELEMENT = {"type": "element", "A_R": [[-100.0]], "B_R": [1.0], "C_R": [1.0], "D_R": 0.0,
           "A_rho": [[0.0]]}


# -- helpers: files made in the test's tmp_path ------------------------------------------------
def _write(tmp: Path, name: str, content: str | bytes) -> Path:
    path = tmp / name
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content, encoding="utf-8")
    return path


def _edited(where: tuple, value: object) -> dict:
    """Case 7's data with the field at ``where`` (keys and indices) replaced by ``value``."""
    data = copy.deepcopy(CASE7)
    node = data
    for key in where[:-1]:
        node = node[key]
    node[where[-1]] = value
    return data


def _spec(tmp: Path, where: tuple = (), value: object = None, *, raw: str | None = None,
          name: str = "spec.json") -> object:
    """load_spec of Case 7 with one field replaced; ``raw`` replaces the value's JSON text
    (for literals json.dumps cannot write: a 401-digit integer stays an integer)."""
    data = _edited(where, "@RAW@" if raw is not None else value) if where else CASE7
    text = json.dumps(data)
    if raw is not None:
        text = text.replace('"@RAW@"', raw)
    return load_spec(_write(tmp, name, text))


def _spec_loop(tmp: Path, where: tuple, value: object) -> object:
    return _spec(tmp, where, value).loop()


def _loop_file(tmp: Path, *, edit=None, raw: str | None = None, text: str | bytes | None = None
               ) -> object:
    """load_loop of a small saved loop, edited (a callable on its data), or of ``text``."""
    if text is None:
        loop = rl.ResetLoop(rl.lti.lowpass(100.0), rl.clegg(), c_pos=2.0)
        data = rl.loop_to_dict(loop, name="Clegg")
        if edit is not None:
            edit(data)
        text = json.dumps(data)
        if raw is not None:
            text = text.replace('"@RAW@"', raw)
    return rl.load_loop(_write(tmp, "loop.json", text))


def _set_dr(data: dict) -> None:
    data["reset"]["D_R"] = "@RAW@"


def _plant(tmp: Path, text: str | bytes) -> object:
    return rl.load_plant(_write(tmp, "plant.json", text))


def _plant_with(tmp: Path, raw_field: str, raw: str) -> object:
    data = {**GOOD_PLANT, raw_field: "@RAW@"}
    return _plant(tmp, json.dumps(data).replace('"@RAW@"', raw))


def _frf(tmp: Path, content: str | bytes, **kw) -> object:
    return rl.load_frf(_write(tmp, "g.csv", content), **kw)


def _frf_cell(tmp: Path, row: int, col: int, cell: str) -> object:
    lines = GOOD_CSV.splitlines()
    cells = lines[row].split(",")
    cells[col] = cell
    lines[row] = ",".join(cells)
    return _frf(tmp, "\n".join(lines) + "\n")


def _results(tmp: Path, value: str) -> object:
    text = f"artefact,case,quantity,value,unit,note\nTable VI,1,omega_b,{value},Hz,\n"
    return read_results(_write(tmp, "x.csv", text))


def _two_specs(tmp: Path, same_file: bool = False) -> object:
    """score_beside_cases of two controller files of one name (refused before scoring)."""
    mine = {**CASE7, "name": "mine"}
    (tmp / "a").mkdir(exist_ok=True)
    (tmp / "b").mkdir(exist_ok=True)
    first = _write(tmp / "a", "mine.json", json.dumps(mine))
    second = first if same_file else _write(tmp / "b", "mine.json", json.dumps(mine))
    return score_beside_cases([first, second], quick=True)


def _flipped_phase():
    """A lag with a 1 ms delay whose sign flips above 15.9 Hz (a polarity slip)."""
    w = np.geomspace(1.0, 1e4, 400)
    g = np.exp(-1e-3j * w) * 100.0 / (1j * w + 100.0)
    g[200:] *= -1.0
    return rl.as_frd(w, g)


def _delay_warning_as_error() -> float:
    with warnings.catch_warnings():
        warnings.simplefilter("error", rl.DataWarning)
        return rl.estimate_delay(_flipped_phase())


CASES = [
    # -- not UTF-8, too large ---------------------------------------------------------------
    ("spec not UTF-8", lambda tmp: load_spec(_write(tmp, "bad.json", b'{"schema": "\xff"}')),
     SpecError, r"bad\.json: not UTF-8 text: byte 0xff at offset 12 \(line 1, column 13\)"),
    ("spec UTF-16", lambda tmp: load_spec(_write(tmp, "u16.json", json.dumps(CASE7).encode(
        "utf-16"))), SpecError, r"u16\.json: not UTF-8 text: byte 0xff at offset 0"),
    ("spec above 1 MiB", lambda tmp: _spec(tmp, ("description",), "x" * 2**20), SpecError,
     r"spec\.json: \d+ bytes; a controller spec file is read up to 1048576 bytes \(1 MiB\)"),
    ("loop file not UTF-8", lambda tmp: _loop_file(tmp, text=b'{"name": "caf\xe9"}'),
     ValueError, r"loop\.json: not UTF-8 text: byte 0xe9 at offset 13 \(line 1, column 14\)"),
    ("plant file not UTF-8", lambda tmp: _plant(tmp, b'{\n "gain": "\x92"}'), ValueError,
     r"plant\.json: not UTF-8 text: byte 0x92 at offset 12 \(line 2, column 11\)"),
    ("FRF CSV not UTF-8", lambda tmp: _frf(tmp, b"# stage in \xb5m/V\n" + GOOD_CSV.encode()),
     ValueError, r"g\.csv: not UTF-8 text: byte 0xb5 at offset 11 \(line 1, column 12\)"),
    # -- nested too deeply ------------------------------------------------------------------
    ("spec nested 100000 deep", lambda tmp: load_spec(_write(tmp, "deep.json", DEEP)),
     SpecError, r"deep\.json: lists and objects nested 100000 levels deep \(level 65 opens at "
                r"line 1, column 65\); at most 64 are allowed"),
    ("spec text nested 65 deep", lambda: spec_from_json("[" * 65 + "]" * 65, "mine"),
     SpecError, r"mine: lists and objects nested 65 levels deep"),
    ("loop file nested deep", lambda tmp: _loop_file(tmp, text='{"a": ' + DEEP + "}"),
     ValueError, r"loop\.json: lists and objects nested 100001 levels deep"),
    ("plant file nested deep", lambda tmp: _plant(tmp, json.dumps(
        {**GOOD_PLANT, "provenance": "@"}).replace('"@"', DEEP)), ValueError,
     r"plant\.json: lists and objects nested 100001 levels deep.*at most 64"),
    # -- numbers beyond a physical controller's ---------------------------------------------
    ("spec 401-digit k_p", lambda tmp: _spec(tmp, ("tracking", "k_p"), raw=BIG_INT), SpecError,
     r"spec\.json: tracking\.k_p: must be at most 1e15 in magnitude \(no physical controller's "
     r"gain or rate reaches it\); got 10000000\.\.\. \(an integer of 401 digits\)"),
    ("spec k_p 1e300", lambda tmp: _spec(tmp, ("tracking", "k_p"), 1e300), SpecError,
     r"tracking\.k_p: must be at most 1e15 in magnitude.*; got 1e\+300"),
    ("spec 5000-digit f_a_hz", lambda tmp: _spec(tmp, ("damping", "f_a_hz"),
                                                  raw="9" * 5000), SpecError,
     r"damping\.f_a_hz: must be finite; got inf"),  # parse_json reads it as a float
    ("spec 1e999 literal", lambda tmp: _spec(tmp, ("tracking", "k_p"), raw="-1e999"),
     SpecError, r"tracking\.k_p: must be finite; got -inf"),
    ("spec f_i_hz 1e300", lambda tmp: _spec(tmp, ("tracking", "f_i_hz"), 1e300), SpecError,
     r"tracking\.f_i_hz: must be in \[1e-6, 1e9\] \[Hz\] \(a micro-hertz to a gigahertz: no "
     r"controller's frequency lies outside\); got 1e\+300"),
    ("spec notch at 1e-300 Hz", lambda tmp: _spec(tmp, ("tracking", "notches", 0, "f_hz"),
                                                   1e-300), SpecError,
     r"tracking\.notches\[0\]\.f_hz: must be in \[1e-6, 1e9\] \[Hz\].*got 1e-300"),
    ("spec Q 1e-300", lambda tmp: _spec(tmp, ("shaping", "Q"), 1e-300), SpecError,
     r"shaping\.Q: must be in \[1e-6, 1e6\] \(no filter's quality factor.*got 1e-300"),
    ("spec lambda 50", lambda tmp: _spec(tmp, ("shaping", "lambda"), 50), SpecError,
     r"shaping\.lambda: must be at most 8 in magnitude \(a rational fit of order <= 8"),
    ("spec A_R entry 1e300", lambda tmp: _spec(tmp, ("reset",), {**ELEMENT, "A_R": [[-1e300]]}),
     SpecError, r"reset\.A_R\[0\]\[0\]: must be at most 1e15 in magnitude.*got -1e\+300"),
    ("spec tf coefficient 1e200", lambda tmp: _spec(tmp, ("damping",), {
        "type": "tf", "num": [1.0], "den": [1.0, 1e200]}), SpecError,
     r"damping\.den\[1\]: must be at most 1e100 in magnitude \(no physical controller's "
     r"polynomial"),
    ("spec 1000 notches", lambda tmp: _spec(tmp, ("tracking", "notches"),
                                             [CASE7["tracking"]["notches"][0]] * 1000),
     SpecError, r"tracking\.notches: holds 1000 items; at most 32 notch objects"),
    ("spec 40-state element", lambda tmp: _spec(tmp, ("reset",), {
        **ELEMENT, "A_R": [[0.0] * 40] * 40}), SpecError,
     r"reset\.A_R: holds 40 items; at most 32 rows"),
    ("spec shaping fit fails", lambda tmp: _spec_loop(tmp, ("shaping",), {
        **CASE7["shaping"], "lambda": 8.0, "f_L_hz": 1e-6, "f_H_hz": 1.0}), SpecError,
     r"spec\.json: shaping: the rational fit of C_L \(resetlab\.lti\.shaping_filter\) fails"),
    ("loop file D_R 1e300", lambda tmp: _loop_file(tmp, edit=_set_dr, raw="1e300"), ValueError,
     r"loop\.json: reset\.D_R: must be at most 1e150 in magnitude \(the product of two "
     r"numbers must stay a finite double\); got 1e\+300"),
    ("loop file 401-digit D_R", lambda tmp: _loop_file(tmp, edit=_set_dr, raw=BIG_INT),
     ValueError, r"loop\.json: reset\.D_R: must be a finite number \(a double reaches "
                 r"1\.8e308\); got an integer of 401 digits"),
    ("loop file 200-digit D_R", lambda tmp: _loop_file(tmp, edit=_set_dr, raw="9" * 200),
     ValueError, r"loop\.json: reset\.D_R: must be at most 1e150 in magnitude.*got an integer "
                 r"of 200 digits"),
    ("plant 401-digit gain", lambda tmp: _plant_with(tmp, "gain", BIG_INT), ValueError,
     r"plant\.json: malformed plant data: field 'gain' must be at most 1e15 in magnitude "
     r"\(no plant has a static gain above 1e15.*\); got an integer of 401 digits"),
    ("plant mode at 1e300 rad/s", lambda tmp: _plant(tmp, json.dumps({**GOOD_PLANT, "modes": [
        {"omega": 1e300, "zeta": 0.02, "residue": 1.0}]})), ValueError,
     r"plant\.json: malformed plant data: field 'modes\[0\]\.omega' must be at most 1e10 rad/s"),
    ("plant delay NaN", lambda tmp: _plant_with(tmp, "delay", "NaN"), ValueError,
     r"plant\.json: malformed plant data: field 'delay' must be a finite number; got nan"),
    ("plant 1000 modes", lambda tmp: _plant(tmp, json.dumps({**GOOD_PLANT, "modes": [
        GOOD_PLANT["modes"][0]] * 1000})), ValueError,
     r"plant\.json: malformed plant data: field 'modes' holds 1000 modes; at most 64"),
    # -- CSV cells Python's float takes, a data file does not -------------------------------
    ("FRF cell 1_0", lambda tmp: _frf_cell(tmp, 1, 0, "1_0"), ValueError,
     r"g\.csv, line 2, column 1 \('f_hz'\): '1_0' is not a finite number in plain decimal "
     r"notation"),
    ("FRF cell inf", lambda tmp: _frf_cell(tmp, 2, 1, "inf"), ValueError,
     r"g\.csv, line 3, column 2 \('magnitude'\): 'inf' is not a finite number"),
    ("FRF cell Arabic-Indic digits", lambda tmp: _frf_cell(tmp, 1, 2, "\u0661\u0660"),
     ValueError, r"line 2, column 3 \('phase_deg'\): '\u0661\u0660' is not a finite number"),
    ("FRF cell 1e999", lambda tmp: _frf_cell(tmp, 3, 2, "1e999"), ValueError,
     r"line 4, column 3 \('phase_deg'\): '1e999' is not a finite number: beyond the largest "
     r"double"),
    ("FRF frequency 1e12 Hz", lambda tmp: _frf_cell(tmp, 3, 0, "1e12"), ValueError,
     r"line 4, column 1 \('f_hz'\): 1000000000000\.0 is beyond what a measurement reaches: "
     r"\|f_hz\| must be <= 1e9 Hz"),
    ("FRF phase 1e12 deg", lambda tmp: _frf_cell(tmp, 1, 2, "-1e12"), ValueError,
     r"line 2, column 3 \('phase_deg'\): -1000000000000\.0 is beyond.*<= 1e9 deg"),
    ("FRF cell above the csv field limit", lambda tmp: _frf(
        tmp, GOOD_CSV + '"' + "1" * 200_000 + '",1,0\n'), ValueError,
     r"g\.csv, line 5: not a CSV line \(field larger than field limit"),
    ("FRF line break \\f inside a line", lambda tmp: _frf(
        tmp, GOOD_CSV.replace("12.5,", "12\f5,")), ValueError,
     r"g\.csv, line 3, column 1 \('f_hz'\): '12\\x0c5' is not a finite number"),
    ("results file cell 1_0", lambda tmp: _results(tmp, "3_00"), ValueError,
     r"x\.csv:2 value: not a number: '3_00' is not a finite number in plain decimal notation"),
    # -- the scorecard: two controllers of one name -----------------------------------------
    ("scorecard two files of one name", lambda tmp: _two_specs(tmp), SpecError,
     r"b/mine\.json: name: 'mine' is also the name of .*a/mine\.json: every controller scored "
     r"needs a name of its own"),
    ("scorecard one file twice", lambda tmp: _two_specs(tmp, same_file=True), SpecError,
     r"a/mine\.json: name: 'mine' is given twice \(the file is listed twice\)"),
    # -- the delay estimate: a phase that jumps by 180 deg ----------------------------------
    ("estimate_delay 180 deg jump", _delay_warning_as_error, rl.DataWarning,
     r"the measured phase steps by about 180 deg.*at 15\.7329 -> 16\.1003 Hz \(\+179\.2 deg\)"),
]


@pytest.mark.slow
@pytest.mark.parametrize("call, exc, pattern", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_refused_clearly(call, exc, pattern, tmp_path):
    with pytest.raises(exc, match=pattern):
        call(tmp_path) if call.__code__.co_argcount else call()


def test_the_table_is_long_enough():
    assert len(CASES) >= 25
    assert len({c[0] for c in CASES}) == len(CASES)


# -- the delay estimate -------------------------------------------------------------------------
def test_a_phase_jump_of_180_degrees_is_warned_of_naming_the_frequencies():
    with pytest.warns(rl.DataWarning, match=r"15\.7329 -> 16\.1003 Hz \(\+179\.2 deg\).*the "
                                            r"delay estimate wrong") as caught:
        rl.estimate_delay(_flipped_phase())
    assert len(caught) == 1
    assert issubclass(rl.DataWarning, rl.ResetlabWarning)
    assert issubclass(rl.ResetlabWarning, UserWarning)


def _lag_with_delay(w: np.ndarray, tau: float) -> np.ndarray:
    """A resonance at 1e4 rad/s behind a lag at 2e4 rad/s, delayed by ``tau``."""
    s = 1j * w
    return np.exp(-s * tau) * 1e8 / (s**2 + 400.0 * s + 1e8) * 2e4 / (s + 2e4)


@pytest.mark.slow
def test_the_delay_of_a_long_measured_file_is_estimated_fast(tmp_path):
    """10^5 rows, written, read and estimated: decimated for the minimum phase, O(N) beyond."""
    w = rl.units.hz_to_rad(np.geomspace(10.0, 5000.0, 100_000))
    path = rl.save_frf(rl.as_frd(w, _lag_with_delay(w, 1.5e-4)), tmp_path / "long.csv")
    data = rl.load_frf(path)
    assert data.omega.size == 100_000
    assert rl.estimate_delay(data) == pytest.approx(1.5e-4, rel=0.02)


@pytest.mark.slow
def test_a_decimated_estimate_agrees_with_the_exact_one():
    """3000 points (decimated) and every third of them (1000: exact) give one delay."""
    w = rl.units.hz_to_rad(np.geomspace(10.0, 5000.0, 3000))
    g = _lag_with_delay(w, 1.5e-4)
    long, short = rl.estimate_delay(rl.as_frd(w, g)), rl.estimate_delay(rl.as_frd(w[::3], g[::3]))
    assert long == pytest.approx(short, rel=5e-3)


# -- property-based: random bad files ------------------------------------------------------------
def _paths(node: object, prefix: tuple = ()) -> list[tuple]:
    """Every field path of a JSON value (keys and list indices), containers included."""
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for key, value in node.items():
            out += _paths(value, (*prefix, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            out += _paths(value, (*prefix, i))
    return out


CASE7_PATHS = _paths(CASE7)
JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.text(max_size=8)
    | st.integers(min_value=-10**400, max_value=10**400)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.sampled_from([0, -1, 1e-300, 1e300, 1e15, 1e16, 2, 8, 9, "nrc", "tf", "cglp", "paper"]),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(
        st.sampled_from(["type", "num", "den", "f_hz", "q_num", "gamma", "x"]), inner, max_size=4),
    max_leaves=8)


def _finite_numbers(node: object) -> bool:
    if isinstance(node, float):
        return math.isfinite(node)
    if isinstance(node, dict):
        return all(_finite_numbers(v) for v in node.values())
    if isinstance(node, list | tuple):
        return all(_finite_numbers(v) for v in node)
    return True


def _clear(exc: Exception, where: str) -> bool:
    """A message that starts with the file (then ``: reason`` or ``, line n...``)."""
    text = str(exc)
    return text.startswith((f"{where}: ", f"{where}, line ", f"{where} (the header)")) \
        and len(text) > len(where) + 10


@settings(max_examples=50, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@pytest.mark.slow
@given(where=st.sampled_from(CASE7_PATHS), value=JSON_VALUES)
def test_a_random_value_at_a_random_field_of_a_controller_file(where, value):
    text = json.dumps(_edited(where, value))
    try:
        spec = spec_from_json(text, "mutant.json")
    except (SpecError, SpecTypeError) as exc:
        assert _clear(exc, "mutant.json"), str(exc)
        assert exc.field or "JSON" in exc.reason or "spec" in exc.reason, str(exc)
    else:
        assert _finite_numbers(spec.to_dict())


@settings(max_examples=50, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@pytest.mark.slow
@given(head=st.sampled_from([b"", json.dumps(CASE7).encode()[:40], b'{"schema": "']),
       body=st.binary(max_size=64))
def test_random_bytes_as_a_controller_file(head, body):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "random.json"
        path.write_bytes(head + body)
        try:
            load_spec(path)
        except (SpecError, SpecTypeError) as exc:
            assert _clear(exc, str(path)), str(exc)
        else:  # no random bytes make a controller
            pytest.fail("random bytes read as a controller spec")


CELLS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(min_value=-10**30, max_value=10**30).map(str),
    st.sampled_from(["1_0", "inf", "nan", "-0", ".5", "5.", "1e999", "1e-999", "\u0661", "0x10",
                     "", " 3 ", "1e9", "1e10", "+2", "--1", "1,5", '"7"', "\x00"]),
    st.text(max_size=6))
HEADERS = st.sampled_from(["f_hz,magnitude,phase_deg", "phase_deg,f_hz,magnitude",
                           "f_hz,magnitude_db,phase_deg", "f_hz,magnitude", "f_hz,gain,phase_deg",
                           "", "# only a comment"])


@settings(max_examples=50, deadline=None, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(header=HEADERS, rows=st.lists(st.lists(CELLS, min_size=2, max_size=4), max_size=6),
       noise=st.binary(max_size=8), db=st.booleans())
@pytest.mark.slow
def test_a_malformed_frequency_response_csv(header, rows, noise, db):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "random.csv"
        text = header + "\n" + "\n".join(",".join(r) for r in rows) + "\n"
        path.write_bytes(text.encode("utf-8", "surrogatepass") + noise)
        try:
            data = rl.load_frf(path, magnitude="db" if db else "abs")
        except ValueError as exc:
            assert _clear(exc, str(path)), str(exc)
            return
        h = np.asarray(data.frdata).reshape(-1)
        assert np.all(np.isfinite(h)) and np.all(h != 0)
        assert np.all(np.isfinite(data.omega)) and np.all(np.diff(data.omega) > 0)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            tau = rl.estimate_delay(data)
        assert math.isfinite(tau) and tau >= 0
        assert all(issubclass(c.category, rl.DataWarning) for c in caught), \
            [str(c.message) for c in caught]
