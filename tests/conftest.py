"""Shared fixtures, and the two synthetic modal plants used in place of the calibrated one."""

import os
import re

import numpy as np
import pytest

from quickbuild import QuickBuild
from resetlab.paper import case_cglp
from resetlab.plant import ModalPlant, Mode
from resetlab.units import hz_to_rad

#: Markers given by the fixtures a test uses (so that ``make test-fast`` leaves them out):
#: the session's quick notebook runs, a browser, a Dask cluster, the automatic design's quick
#: search, the scorecards of test_scorecard, the seven tuned cases of test_tuning and the noisy
#: FRF fit of test_frf.
FIXTURE_MARKERS = {"quick_build": "notebook", "browser": "browser", "cluster": "cluster",
                   "client": "cluster", "made": "slow", "cards_quick": "slow",
                   "cards_full": "slow", "toolbox_designs": "slow",
                   "tuned_cases": "slow", "noisy_fit": "slow"}


def pytest_collection_modifyitems(items):
    for item in items:
        for name, marker in FIXTURE_MARKERS.items():
            if name in item.fixturenames:
                item.add_marker(marker)


#: The paper's three mode frequencies [Hz] (Sec. II: 710 Hz, 1150 Hz, a mode near 2582 Hz).
MODE_HZ = (710.0, 1150.0, 2582.0)


def modal_test_plant(gain: float, delay: float, zetas, residues,
                     f_lag_hz: float = 3000.0) -> ModalPlant:
    """A collocated modal plant with the paper's three mode frequencies (independent of the
    calibrated model of resetlab.paper.load_stage)."""
    modes = tuple(Mode(hz_to_rad(f), z, r) for f, z, r in zip(MODE_HZ, zetas, residues,
                                                              strict=True))
    return ModalPlant(gain, delay, hz_to_rad(f_lag_hz), modes)


@pytest.fixture(scope="session")
def stand_in_plant() -> ModalPlant:
    """A P-621-like stand-in for the calibrated plant, with its delay.

    Modes 710/1150/2582 Hz with residues 0.8/0.15/0.05, 150 us delay, 3 kHz lag.
    The third mode has zeta = 0.03 (not 0.01): with 0.01 the NRC inner loop of
    every paper case is unstable around it; with 0.03 all seven paper cases are
    stable (Case 7: crossover 273 Hz, PM 68 deg, GM 9.9 dB).
    """
    return modal_test_plant(0.4, 150e-6, (0.02, 0.02, 0.03), (0.8, 0.15, 0.05))


@pytest.fixture(scope="session")
def rational_plant() -> ModalPlant:
    """A delay-free collocated plant, so python-control can do the loop algebra exactly."""
    return modal_test_plant(1.0, 0.0, (0.03, 0.02, 0.01), (0.85, 0.1, 0.05))


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


@pytest.fixture
def omega_grid():
    """A log grid from 1 Hz to 10 kHz [rad/s]."""
    return hz_to_rad(np.geomspace(1.0, 1e4, 400))


@pytest.fixture(params=[2, 3, 4, 5])
def table_ii_case(request):
    """(case number, its CgLp) for the four Table II designs."""
    return request.param, case_cglp(request.param)


@pytest.fixture(scope="session")
def notebook_prerequisites() -> dict[str, list[str]]:
    """The Makefile's notebook-on-notebook prerequisites: ``{stem: [stems whose executed
    notebook its stamp depends on]}`` (``$(BUILD)/notebooks/<stem>.ipynb: ...`` lines)."""
    from resetlab.paper.results import find_root

    text = (find_root() / "Makefile").read_text().replace("\\\n", " ")
    out: dict[str, list[str]] = {}
    for stem, deps in re.findall(r"^\$\(BUILD\)/notebooks/(\w+)\.ipynb:(.*)$", text, re.M):
        out.setdefault(stem, []).extend(re.findall(r"\$\(BUILD\)/notebooks/(\w+)\.ipynb", deps))
    return out


@pytest.fixture(scope="session")
def quick_build(tmp_path_factory, notebook_prerequisites) -> QuickBuild:
    """The session's quick runs of the notebooks, one folder shared by every test and every
    xdist worker (``quick_build("open_loop")`` is the folder once open_loop ran in it; see
    ``tests/quickbuild.py``). The first use on a worker runs the notebooks nobody has
    started yet, longest first."""
    from resetlab.paper.results import find_root

    base = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        base = base.parent  # the session's folder, common to the workers
    stems = sorted(p.stem for p in (find_root() / "notebooks").glob("*.ipynb"))
    build = QuickBuild(base / "quick-build", notebook_prerequisites, stems)
    build.prebuild()
    return build
