"""resetlab.loopfile: a loop saved as JSON and loaded back, every response bit for bit."""

import json
import re

import control as ct
import numpy as np
import pytest

import resetlab as rl
from resetlab.loopfile import SCHEMA, load_loop, loop_from_dict, loop_to_dict, save_loop
from resetlab.paper import load_stage, paper_case

W = np.geomspace(10.0, 1e4, 40)  # [rad/s]; small grid: equality is checked, not accuracy


def _tf_plant():
    return ct.tf([1e6], [1, 200, 1e6])  # mass-spring-damper: 1000 rad/s, zeta = 0.1


def _reset_loop(plant=None):
    """A CgLp with every block of the general structure, of every model type (tf and ss)."""
    cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    return rl.ResetLoop(_tf_plant() if plant is None else plant, cg,
                        c_pre=ct.ss(ct.tf([1.0], [1 / 5e4, 1.0])), c_par=0.1,
                        c_pos=rl.pi_controller(0.3, 600.0),
                        shaping=ct.tf([1.0, 300.0], [1.0, 3000.0]),
                        damping=ct.tf([2e-4, 0.0], [1e-4, 1.0]))


def _modal_plant():
    # residues 3:1 normalise to 0.75, 0.25, which sum to exactly 1.0 (see the xfail below)
    return rl.ModalPlant(gain=2.0, delay=1e-4, omega_lag=1e4,
                         modes=(rl.Mode(1000.0, 0.05, 3.0), rl.Mode(3000.0, 0.05, 1.0)))


def _dual_loop(plant):
    cg = rl.design_cglp(np.deg2rad(20.0), 200.0, 100.0, gamma=0.0)
    return rl.DualLoop(plant, ct.tf([1e-4, 0.0], [1e-4, 1.0]),
                       cg.linear_part * rl.pi_controller(0.15, 600.0), reset=cg.reset_element,
                       shaping=ct.tf([1.0], [1 / 2e3, 1.0]))


def assert_same_responses(a, b, w=W):
    """Bit for bit: array_equal, no tolerance (the file is meant to be lossless)."""
    assert type(a) is type(b)
    for n in (1, 3, 5):
        assert np.array_equal(a.open_loop(w, n), b.open_loop(w, n)), f"open_loop n={n}"
        assert np.array_equal(a.reset_hosidf(w, n), b.reset_hosidf(w, n)), f"reset_hosidf n={n}"
    assert np.array_equal(a.sensitivity(w), b.sensitivity(w))
    assert np.array_equal(a.sensitivity(w, 3), b.sensitivity(w, 3))
    for k in ("A_R", "B_R", "C_R", "A_rho"):
        assert np.array_equal(getattr(a.reset, k), getattr(b.reset, k)), k
    assert a.reset.D_R == b.reset.D_R


def _round_trip(loop, tmp_path, **kw):
    path = save_loop(loop, tmp_path / "sub" / "loop.json", name="mine", description="a test")
    assert path == tmp_path / "sub" / "loop.json"
    return load_loop(path, **kw)


# -- round trips --------------------------------------------------------------------------------
def test_reset_loop_with_every_block_round_trips_bit_for_bit(tmp_path):
    loop = _reset_loop()
    back = _round_trip(loop, tmp_path)
    assert_same_responses(loop, back)
    for name in ("c_pre", "c_par", "c_pos", "shaping", "damping", "plant"):
        assert type(getattr(back, name)) is type(getattr(loop, name)), name
    data = json.loads((tmp_path / "sub" / "loop.json").read_text())
    assert list(data) == ["schema", "kind", "name", "description", "plant", "reset",
                          "c_pre", "c_par", "c_pos", "shaping", "damping"]
    assert (data["schema"], data["kind"], data["name"]) == (SCHEMA, "ResetLoop", "mine")
    assert data["c_pre"]["type"] == "ss" and data["reset"]["type"] == "element"


def test_dual_loop_on_a_modal_plant_round_trips_bit_for_bit(tmp_path):
    loop = _dual_loop(_modal_plant())
    back = _round_trip(loop, tmp_path)
    assert_same_responses(loop, back)
    assert back.plant == loop.plant and back.c_pre is None and back.c_par is None
    data = json.loads((tmp_path / "sub" / "loop.json").read_text())
    assert list(data)[4:] == ["plant", "reset", "tracking", "shaping", "damping"]
    assert data["plant"] == {"type": "modal", **json.loads(json.dumps(loop.plant.to_dict()))}


def test_the_paper_case_7_loop_round_trips_bit_for_bit(tmp_path):
    loop = paper_case(7)
    back = _round_trip(loop, tmp_path)
    assert_same_responses(loop, back, np.geomspace(100.0, 2e4, 40))
    assert back.plant == load_stage()
    assert back.plant.provenance == load_stage().provenance


@pytest.mark.xfail(strict=True, reason="ModalPlant.from_dict normalises the saved residues "
                   "again: 0.1/0.6, 0.2/0.6, 0.3/0.6 do not sum to exactly 1.0, so the second "
                   "division moves a last bit (resetlab.plant, not this module)")
def test_a_modal_plant_whose_residues_do_not_sum_to_one_exactly(tmp_path):
    plant = rl.ModalPlant(1.0, 0.0, 1e4, tuple(rl.Mode(w, 0.05, r) for w, r in
                                               ((1000.0, 0.1), (2000.0, 0.2), (4000.0, 0.3))))
    back = _round_trip(_dual_loop(plant), tmp_path)
    assert back.plant == plant


def test_a_loop_in_memory_round_trips_and_frd_data_keep_every_bit(tmp_path):
    w_data = np.geomspace(1.0, 1e5, 300)
    h = _tf_plant()(1j * w_data)
    h[0] = complex(-0.0, h[0].imag)  # a signed zero survives too
    frd = rl.as_frd(w_data, h)
    loop = rl.ResetLoop(frd, rl.clegg(0.2), c_pos=rl.pi_controller(0.3, 600.0),
                        c_par=rl.as_frd(w_data, np.full(w_data.size, 0.1 + 0.01j)),
                        check_stability=False)
    data = loop_to_dict(loop)
    assert data["plant"]["type"] == "frd" and data["c_par"]["type"] == "frd"
    back = loop_from_dict(json.loads(json.dumps(data)), check_stability=False)
    assert_same_responses(loop, back, np.geomspace(10.0, 1e4, 40))  # n omega inside the data
    got = np.asarray(back.plant.frdata).reshape(-1)
    assert np.array_equal(back.plant.omega, w_data) and np.array_equal(got, h)
    assert np.signbit(got[0].real)
    with pytest.warns(UserWarning, match="frequency-response data: closed-loop stability"):
        load_loop(save_loop(loop, tmp_path / "frd.json"))  # check_stability=True by default


def test_a_linear_loop_with_a_static_state_space_round_trips(tmp_path):
    loop = rl.ResetLoop(_tf_plant(), None, c_par=ct.ss([], [], [], 0.5),
                        c_pos=rl.pi_controller(0.3, 600.0))
    back = _round_trip(loop, tmp_path)
    assert back.reset is None and back.c_par.nstates == 0
    for n in (1, 3):
        assert np.array_equal(back.open_loop(W, n), loop.open_loop(W, n))
    assert np.array_equal(back.sensitivity(W), loop.sensitivity(W))


def test_load_with_another_plant_uses_it(tmp_path):
    path = save_loop(_reset_loop(), tmp_path / "loop.json")
    other = ct.tf([8e5], [1, 300, 1.2e6])
    back = load_loop(path, plant=other)
    assert back.plant is other
    assert_same_responses(back, _reset_loop(other))
    modal = _modal_plant()  # the DualLoop's controller around another plant object
    back = load_loop(save_loop(_dual_loop(_modal_plant()), tmp_path / "dual.json"),
                     plant=modal)
    assert back.plant is modal


def test_a_plant_without_plain_data_is_left_out_and_then_needed(tmp_path):
    delayed = rl.DelayedPlant(_tf_plant(), 1e-4)
    path = save_loop(_reset_loop(delayed), tmp_path / "loop.json")
    data = json.loads(path.read_text())
    assert data["plant"] is None and data["plant_note"].startswith("DelayedPlant")
    with pytest.raises(ValueError, match=re.escape(f"{path}: plant: not saved (the plant was "
                                                   "'DelayedPlant") + ".*pass the plant"):
        load_loop(path)
    assert_same_responses(load_loop(path, plant=delayed), _reset_loop(delayed))


def test_check_stability_is_passed_to_the_loop(tmp_path):
    path = save_loop(_reset_loop(), tmp_path / "loop.json")
    unstable = -_tf_plant()
    with pytest.raises(rl.UnstableLoopError, match=re.escape(f"{path}: the base-linear")):
        load_loop(path, plant=unstable)
    assert load_loop(path, plant=unstable, check_stability=False).plant is unstable


# -- bad files ----------------------------------------------------------------------------------
def _edit(data, where, value):
    """``data`` with the field at ``where`` (keys and indices) set, or deleted for ``...``."""
    data = json.loads(json.dumps(data))
    *head, last = where
    target = data
    for k in head:
        target = target[k]
    if value is ...:
        del target[last]
    else:
        target[last] = value
    return data


@pytest.mark.parametrize("where, value, message", [
    (("schema",), "resetlab.loop/2", "schema: must be 'resetlab.loop/1'; got 'resetlab.loop/2'"),
    (("kind",), "TripleLoop", "kind: must be one of ['ResetLoop', 'DualLoop']; got 'TripleLoop'"),
    (("c_par",), ..., "missing ['c_par'], unknown []"),
    (("gain",), 1.0, "missing [], unknown ['gain']"),
    (("name",), 3, "name: must be a string; got 3"),
    (("reset", "A_R", 0, 0), "x", "reset.A_R[0][0]: must be a number; got 'x'"),
    (("reset", "D_R"), True, "reset.D_R: must be a number; got True"),
    (("reset", "B_R"), [[1.0, 2.0]], "reset.B_R: must be a 1 x 1 matrix (a list of rows of "
                                     "numbers); got [[1.0, 2.0]]"),
    (("reset", "A_R"), -1.0, "reset.A_R: must be a square matrix (a list of rows of numbers)"),
    (("reset", "D_R"), 10**400, "reset.D_R: must be a finite number"),
    (("reset", "A_rho"), [[2.0]], "reset: A_rho entries gamma must satisfy |gamma| <= 1"),
    (("reset", "gamma"), 0.0, "unknown ['gamma']"),
    (("c_pre", "A"), [[1.0, 0.0]], "c_pre.A: must be a 1 x 1 matrix"),
    (("c_pre", "D"), [1.0], "c_pre.D: must be a 1 x 1 matrix"),
    (("c_pos", "num", 1), None, "c_pos.num[1]: must be a number; got None"),
    (("c_pos", "den"), [0.0, 0.0], "c_pos: needs a non-empty num and a den with a non-zero"),
    (("c_pos", "num"), [1.0] * 12, "c_pos must be proper"),
    (("shaping", "type"), "zpk", "shaping: must be null or an object of type tf | ss | frd"),
    (("shaping", "dt"), 0.0, "a 'tf' block has exactly the fields ['type', 'num', 'den']"),
    (("damping",), [1.0], "damping: must be null or an object of type tf | ss | frd; got [1.0]"),
    (("plant",), {"type": "modal", "gain": 1.0}, "plant: malformed plant data: lacks"),
    (("reset",), None, "shaping needs a reset element"),
])
def test_a_bad_field_is_named_with_its_file_and_value(tmp_path, where, value, message):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(_edit(loop_to_dict(_reset_loop()), where, value)))
    with pytest.raises(ValueError, match=re.escape(f"{path}: ") + ".*" + re.escape(message)):
        load_loop(path)


@pytest.mark.parametrize("where, value, message", [
    (("tracking",), None, "tracking: must be a block (the DualLoop's C_t), not null"),
    (("plant", "modes", 0, "zeta"), "low", "plant: malformed plant data: field "
                                           "'modes[0].zeta' must be a number"),
    (("plant", "mass"), 1.0, "plant: unknown field(s) ['mass'] of a ModalPlant"),
    (("plant", "modes", 0, "zeta"), 2.0, "plant: mode zeta must be in (0, 1); got 2.0"),
])
def test_a_bad_field_of_a_dual_loop_or_modal_plant_is_named(where, value, message):
    data = _edit(loop_to_dict(_dual_loop(_modal_plant())), where, value)
    with pytest.raises(ValueError, match=re.escape(f"dual.json: {message}")):
        loop_from_dict(data, source="dual.json")


@pytest.mark.parametrize("text, message", [
    (b"\xff\xfe{}", "not UTF-8 text"),
    (b'{"schema": "resetlab.loop/1",', "not valid JSON"),
    (b'{"schema": "resetlab.loop/1", "schema": "resetlab.loop/1"}',
     "duplicate field(s) ['schema'] in one JSON object"),
    (b'{"schema": NaN}', "NaN is not a finite number"),
    (b"[1, 2]", "top level: must hold a JSON object; got [1, 2]"),
])
def test_a_file_that_is_not_a_loop_is_named(tmp_path, text, message):
    path = tmp_path / "bad.json"
    path.write_bytes(text)
    with pytest.raises(ValueError, match=re.escape(f"{path}: {message}")):
        load_loop(path)


def test_an_overflowing_number_is_refused(tmp_path):
    data = loop_to_dict(_reset_loop())
    data["reset"]["D_R"] = 12345.5
    path = tmp_path / "big.json"
    path.write_text(json.dumps(data).replace("12345.5", "1e999"))  # json reads it as inf
    with pytest.raises(ValueError, match=re.escape(
            f"{path}: reset.D_R: must be a finite number; got inf")):
        load_loop(path)


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match=re.escape(f"no loop file at {tmp_path / 'x'}")):
        load_loop(tmp_path / "x")


# -- what cannot be saved -------------------------------------------------------------------------
class _OtherTf(ct.TransferFunction):
    """A TransferFunction subclass: an LTI the loop takes but the format does not know."""


def test_a_block_that_cannot_be_written_is_named(tmp_path):
    loop = _reset_loop()
    loop.c_par = _OtherTf([1.0], [1.0, 1.0])
    path = tmp_path / "loop.json"
    with pytest.raises(TypeError, match="c_par cannot be saved: a block must be"):
        save_loop(loop, path)
    assert not path.exists() and not list(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize("change, error, message", [
    (lambda lp: lp.plant.provenance.update(when=object()) or lp, TypeError,
     "plant cannot be saved: its provenance is not plain JSON data"),
    (lambda lp: setattr(lp, "c_pre", 2.0) or lp, ValueError, "the DualLoop has c_pre or c_par"),
    (lambda lp: "a loop", TypeError, "loop must be a ResetLoop or a DualLoop; got 'a loop'"),
])
def test_what_a_loop_file_cannot_hold_is_refused(tmp_path, change, error, message):
    loop = change(_dual_loop(rl.ModalPlant(2.0, 1e-4, 1e4, (rl.Mode(1000.0, 0.05, 1.0),))))
    with pytest.raises(error, match=re.escape(message)):
        save_loop(loop, tmp_path / "loop.json")


def test_name_and_description_must_be_strings():
    with pytest.raises(TypeError, match="description must be a string; got 3"):
        loop_to_dict(_reset_loop(), description=3)


def test_the_names_are_exported_by_the_package():
    assert rl.save_loop is save_loop and rl.load_loop is load_loop
    assert rl.loop_to_dict is loop_to_dict and rl.loop_from_dict is loop_from_dict
