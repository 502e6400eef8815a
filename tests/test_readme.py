"""The README's code blocks run as written: the library example, and "Your own stage" on the FRF
of a three-mode model."""

import re
import warnings

import numpy as np
import pytest

import resetlab as rl
from resetlab.paper.results import find_root
from resetlab.units import hz_to_rad


def _block(section: str) -> str:
    text = (find_root() / "README.md").read_text()
    body = text.split(f"## {section}\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", body, flags=re.S)
    assert len(blocks) == 1, f"README section {section!r} must hold one python block"
    return blocks[0]


def library_example() -> str:
    """The README's library example: the python block after the line ``<!-- library-example -->``
    (also run from the wheel installed without extras, ``tests/test_layout.py``)."""
    text = (find_root() / "README.md").read_text()
    assert "<!-- library-example -->\n" in text, "README.md has no <!-- library-example --> block"
    after = text.split("<!-- library-example -->\n", 1)[1]
    match = re.match(r"```python\n(.*?)```", after, flags=re.S)
    assert match, "the line after <!-- library-example --> must open a python block"
    return match.group(1)


def test_every_python_block_of_the_readme_is_run():
    """Each python block of the README is one that a test here runs."""
    text = (find_root() / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert sorted(blocks) == sorted([library_example(), _block("Your own stage")])


@pytest.mark.slow
def test_the_library_example_runs(capsys):
    """The block runs, and what it prints holds: the tuned loop within its bounds, the sampled loop
    tracking (its last error below the reference's amplitude), resets counted."""
    scope: dict = {}
    exec(compile(library_example(), "README.md", "exec"), scope)
    out = capsys.readouterr().out
    m = scope["tuned"].margins
    assert m.phase_margin >= np.deg2rad(45.0) - 1e-4 and m.gain_margin >= 2.0 * (1 - 1e-6)
    assert "crossover" in out and "pseudo-sensitivity peak" in out and "resets per period" in out
    res = scope["res"]
    assert np.all(np.isfinite(res.y)) and abs(res.e[-1]) < 1.0 and res.reset_times.size > 0


@pytest.mark.slow
def test_your_own_stage_runs(stand_in_plant, tmp_path, monkeypatch, capsys):
    plant = stand_in_plant  # conftest.py: 710/1150/2582 Hz, 150 us, static gain 0.4
    w = hz_to_rad(np.geomspace(0.5, 5000.0, 800))
    rl.save_frf(rl.as_frd(w, plant(1j * w)), tmp_path / "my_stage.csv")
    code = compile(_block("Your own stage"), "README.md", "exec")
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    with warnings.catch_warnings():
        # the tuned loop on measured data: its base-linear stability cannot be checked (said)
        warnings.filterwarnings("ignore", "plant is frequency-response data")
        exec(code, scope)
    out = capsys.readouterr().out
    tuned, fit, res = scope["tuned"], scope["fit"], scope["res"]
    # the bounds the block asks for hold on the refined margins (tune_loop corrects GM only:
    # PM may sit a grid interpolation below, 1e-4 rad)
    assert tuned.margins.phase_margin >= np.deg2rad(45.0) - 1e-4
    assert tuned.margins.gain_margin >= 2.0 * (1 - 1e-6)
    assert "Hz, PM" in out and "fit within" in out
    # the model fitted from the exact FRF of a 7-state plant: the delay comes back
    assert fit.delay == pytest.approx(150e-6, abs=1e-6)
    # the simulated loop of the fitted model tracks: the error ends below the reference
    steady = res.e[-int(0.05 / 30e-6):]
    assert np.all(np.isfinite(res.y)) and np.max(np.abs(steady)) < 1.0
