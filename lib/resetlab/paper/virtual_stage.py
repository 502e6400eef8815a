"""The virtual stage of the tracking experiment (Table VII): what the linear plant lacks.

The paper's Table VII is measured on the real P-621.1CD; the suite reproduces it on a virtual
stage: the calibrated linear plant (:func:`resetlab.paper.load_stage`), driven through the
sampled loop as the FPGA runs it (:func:`resetlab.experiment.tracking_run`), plus what the paper
does not give and the stage has. Two models are kept, selectable by name:

- ``"hysteresis"`` (the default): the actuator's small-signal rate-independent hysteresis, a
  :class:`resetlab.PrandtlIshlinskii` operator between the commanded voltage and the plant
  (:meth:`~resetlab.PrandtlIshlinskii.uniform`: :data:`N_PLAYS` plays with thresholds spread
  uniformly below the input amplitude of the triangle, ``U = A/G(0)``, its in-phase first
  harmonic normalised to 1 so the calibrated linear plant keeps its gain), and white Gaussian
  sensor noise. Three parameters, the triangle amplitude ``A``, the loop's width ratio ``h``
  (branch gap over peak-to-peak at ``U``) and the noise level ``sigma``, are calibrated on
  three Case 1 cells: 100 Hz (which ``A`` dominates), 20 Hz (which ``h`` dominates) and 1 Hz
  (which ``sigma`` dominates).
- ``"linear"``: the linear plant and white sensor noise alone; ``A`` and ``sigma`` on Case 1 at
  100 and 1 Hz (:func:`calibrate_amplitude_noise`). It shows what the
  linear plant alone gives, and its ``A`` and ``sigma`` start the hysteresis model's fit.

Why hysteresis, and why only it: a study of 2026-12-15, recorded in the tracking notebook's
section "Why hysteresis", computed every candidate's Table VII before fitting anything. Of
hysteresis, creep, 1/f noise and ADC/DAC quantisation, only a rate-independent actuator loss
gives the paper's error level at 5-20 Hz and its slow
growth with frequency: with the NRC gain at ``1/G(0)`` the damped plant is an integrator, so the
loop does not suppress an input disturbance above ``f_i`` and the hysteresis' error stays flat
while the loop's own lag error grows. PI's small-signal figure, about 2 %, alone takes the table
from 34 to 51 of the 61 uncalibrated cells; creep with PI's law, coloured noise and quantisation
give errors that are flat or fall with frequency.

The calibration is recorded with its provenance in the package data file
``data/virtual_stage_p621.json`` (:data:`VIRTUAL_STAGE_RESOURCE`), read by
:func:`load_virtual_stage`: the tracking notebook recomputes it (:func:`calibrate_virtual_stage`)
and checks that it reproduces the recorded values, and the scorecard reads the recorded stage, so
both give the same Table VII. Units: um (plant output), V (plant input), Hz at the edges.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import least_squares

from .. import experiment, signals
from .._files import parse_json, read_user_text, write_text
from .._validate import count, describe, finite_scalar, positive_scalar
from ..hysteresis import PrandtlIshlinskii
from ..plant import ModalPlant
from ..sim import DiscreteLoop, SimulationResult, discretise
from ..units import hz_to_rad
from .cases import SAMPLE_TIME, paper_case
from .stage import load_stage

__all__ = ["BOUNDS", "CALIBRATION_CELLS", "DEFAULT_MODEL", "MODELS", "N_PLAYS", "NOISE_SEED",
           "TABLE_VII_HZ", "VIRTUAL_STAGE_RESOURCE", "StageCalibration", "VirtualStage",
           "AmplitudeNoiseCalibration", "calibrate_amplitude_noise",
           "calibrate_virtual_stage", "check_recorded", "growth_exponent", "load_virtual_stage",
           "save_virtual_stages", "virtual_stage_source_path"]

#: The models of the virtual stage, and the default.
MODELS = ("hysteresis", "linear")
DEFAULT_MODEL = "hysteresis"

#: Table VII's triangle frequencies [Hz].
TABLE_VII_HZ = (1.0, 5.0, 10.0, 20.0, 50.0, 100.0, 150.0, 200.0, 300.0)

#: The runs: seed of the sensor noise, transient skipped [s], RMS window (at least this many
#: whole periods, spanning at least this long [s]), the tracking notebook's settings.
NOISE_SEED = 20260101
SETTLE_S = 0.2
MIN_PERIODS, MIN_WINDOW_S = 2, 0.2

#: The band of :func:`growth_exponent` [Hz].
GROWTH_BAND_HZ = (5.0, 50.0)

#: Plays of the hysteresis operator (thresholds uniform on [0, U)).
N_PLAYS = 64

#: The Case 1 cells each model is calibrated on, ``(case, f_hz)``, in the order of its
#: parameters' dominance (amplitude, [width ratio,] noise).
CALIBRATION_CELLS = {"hysteresis": ((1, 100.0), (1, 20.0), (1, 1.0)),
                     "linear": ((1, 100.0), (1, 1.0))}

#: Physically plausible bounds of the calibrated parameters: the triangle's peak [um] (small
#: against the 100 um stroke: the paper's errors are tens of nm), the hysteresis width ratio
#: (0 to PI's 15 % full-stroke figure; small-signal "around 2 %") and the sensor noise [um]
#: (a capacitive sensor and a 16-bit ADC: sub-nm to a few nm).
BOUNDS = {"amplitude": (0.05, 0.3), "width_ratio": (0.0, 0.15), "noise_std": (0.0, 3e-3)}

#: The recorded calibration inside the package.
VIRTUAL_STAGE_RESOURCE = "data/virtual_stage_p621.json"


def _model(model: object) -> str:
    if model not in MODELS:
        raise ValueError(f"model must be one of {', '.join(map(repr, MODELS))}; got "
                         f"{describe(model)}")
    return str(model)


@dataclass(frozen=True)
class VirtualStage:
    """The virtual P-621.1CD of the tracking experiment: plant, actuator, sensor, reference.

    Parameters
    ----------
    model : str
        ``"hysteresis"`` or ``"linear"`` (:data:`MODELS`).
    amplitude : float
        Peak of the symmetric triangle [um], > 0.
    noise_std : float
        White Gaussian sensor noise [um], >= 0 (seed :data:`NOISE_SEED`).
    width_ratio : float
        The hysteresis loop's branch gap over its peak-to-peak at the triangle's input
        amplitude (0 for the linear model).
    plant : ModalPlant, optional
        The linear plant (default: :func:`resetlab.paper.load_stage`).
    n_plays : int
        Plays of the operator.
    seed : int
        Seed of the sensor noise's draw (default :data:`NOISE_SEED`).
    provenance : dict
        How the parameters were obtained (cells, targets, values reached, method).

    Raises
    ------
    ValueError
        If ``model`` is unknown, ``amplitude`` is not finite and > 0, ``noise_std`` or
        ``width_ratio`` not finite and >= 0, or ``width_ratio`` is not 0 for the linear model.
    TypeError
        If ``plant`` is not a ModalPlant.

    Examples
    --------
    >>> from resetlab.paper.virtual_stage import load_virtual_stage
    >>> st = load_virtual_stage()
    >>> st.model, round(100 * st.width_ratio, 2), st.hysteresis.n_plays
    ('hysteresis', 2.74, 64)
    """

    model: str
    amplitude: float
    noise_std: float
    width_ratio: float = 0.0
    plant: ModalPlant = field(default_factory=load_stage, repr=False)
    n_plays: int = N_PLAYS
    seed: int = NOISE_SEED
    provenance: Mapping = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        _model(self.model)
        for name in ("amplitude", "noise_std", "width_ratio"):
            v = finite_scalar(getattr(self, name), name)
            if not (v > 0 if name == "amplitude" else v >= 0):
                raise ValueError(f"{name} must be {'> 0' if name == 'amplitude' else '>= 0'}; "
                                 f"got {v!r}")
            object.__setattr__(self, name, v)
        if self.model == "linear" and self.width_ratio != 0:
            raise ValueError(f"width_ratio must be 0 for the linear model; got "
                             f"{self.width_ratio!r}")
        if not isinstance(self.plant, ModalPlant):
            raise TypeError(f"plant must be a ModalPlant; got {describe(self.plant)}")

    @property
    def hysteresis(self) -> PrandtlIshlinskii | None:
        """The actuator's operator (None for the linear model).

        :meth:`PrandtlIshlinskii.uniform` at the triangle's input amplitude ``A/G(0)``,
        in-phase gain normalised to 1.
        """
        if self.model == "linear":
            return None
        return _operator(self.amplitude / self.plant.dc_gain, self.width_ratio, self.n_plays)

    @staticmethod
    def periods(f_hz: float) -> int:
        """Whole periods of the RMS window at ``f_hz`` (at least 2, spanning at least 0.2 s).

        Parameters
        ----------
        f_hz : float
            Triangle frequency [Hz], > 0.

        Returns
        -------
        int
            The number of periods.

        Raises
        ------
        ValueError
            If ``f_hz`` is not > 0.
        """
        return _periods(f_hz)

    def run(self, loop: DiscreteLoop, f_hz: float, *, noise: bool = True) -> SimulationResult:
        """One tracking run of Table VII: the triangle at ``f_hz`` on this stage.

        Parameters
        ----------
        loop : DiscreteLoop
            The loop discretised at :data:`resetlab.paper.SAMPLE_TIME`.
        f_hz : float
            Triangle frequency [Hz].
        noise : bool
            False: the same run without sensor noise.

        Returns
        -------
        resetlab.sim.SimulationResult
        """
        return _run(loop, f_hz, self.amplitude, self.noise_std if noise else 0.0,
                    self.hysteresis, self.seed)

    def rms(self, loop: DiscreteLoop, f_hz: float, *, noise: bool = True) -> float:
        """One Table VII cell: the RMS of ``e = r - y_m`` over the run's window [um].

        Parameters
        ----------
        loop : DiscreteLoop
            The loop discretised at :data:`resetlab.paper.SAMPLE_TIME`.
        f_hz : float
            Triangle frequency [Hz].
        noise : bool
            False: the same run without sensor noise.

        Returns
        -------
        float
            The RMS tracking error [um].

        Raises
        ------
        TypeError
            If ``loop`` is not a DiscreteLoop.
        ValueError
            If ``f_hz`` is out of range.
        resetlab.sim.SimulationDivergedError
            If the run diverges.
        """
        return _cell(loop, f_hz, self.amplitude, self.noise_std if noise else 0.0,
                     self.hysteresis, self.seed)

    def table(self, loops: Mapping[int, DiscreteLoop], f_hz: Sequence[float] = TABLE_VII_HZ, *,
              noise: bool = True) -> dict[int, NDArray[np.float64]]:
        """Table VII on this stage: ``{case: RMS at each frequency}`` [um].

        Parameters
        ----------
        loops : mapping of int to DiscreteLoop
            ``{case: loop}``, each discretised at :data:`resetlab.paper.SAMPLE_TIME`.
        f_hz : sequence of float
            Triangle frequencies [Hz] (default Table VII's, :data:`TABLE_VII_HZ`).
        noise : bool
            False: the same runs without sensor noise.

        Returns
        -------
        dict of int to ndarray
            The RMS tracking errors [um] of each case, one per frequency.

        Raises
        ------
        TypeError
            If a loop is not a DiscreteLoop.
        ValueError
            If a frequency is out of range.
        resetlab.sim.SimulationDivergedError
            If a run diverges.
        """
        return {k: np.array([self.rms(dl, f, noise=noise) for f in f_hz]) for k, dl in
                loops.items()}

    def to_dict(self) -> dict:
        """The stage's parameters and provenance (the JSON of :func:`save_virtual_stages`).

        Returns
        -------
        dict
            ``model``, ``amplitude_um``, ``noise_std_um``, ``width_ratio``, ``n_plays``,
            ``noise_seed`` and ``provenance`` (the plant is not included).
        """
        return {"model": self.model, "amplitude_um": self.amplitude,
                "noise_std_um": self.noise_std, "width_ratio": self.width_ratio,
                "n_plays": self.n_plays, "noise_seed": self.seed,
                "provenance": dict(self.provenance)}


def _periods(f_hz: float) -> int:
    return signals.whole_periods(hz_to_rad(f_hz), MIN_PERIODS, MIN_WINDOW_S)


def _run(dl: DiscreteLoop, f_hz: float, amplitude: float, noise_std: float,
         op: PrandtlIshlinskii | None, seed: int = NOISE_SEED) -> SimulationResult:
    """The tracking notebook's run (amplitude 0 allowed: the calibration's unit runs)."""
    return experiment.tracking_run(dl, hz_to_rad(f_hz), amplitude, periods=_periods(f_hz),
                                   settle=SETTLE_S, noise_std=noise_std, seed=seed,
                                   input_nonlinearity=op)


def _cell(dl: DiscreteLoop, f_hz: float, amplitude: float, noise_std: float,
          op: PrandtlIshlinskii | None, seed: int = NOISE_SEED) -> float:
    """One Table VII cell: :func:`resetlab.experiment.tracking_rms` of the run of :func:`_run`."""
    return float(experiment.tracking_rms(
        dl, hz_to_rad(f_hz), amplitude, periods=_periods(f_hz), settle=SETTLE_S,
        noise_std=noise_std, seed=seed, input_nonlinearity=op))


@functools.lru_cache(maxsize=64)
def _operator(u_amplitude: float, width_ratio: float, n_plays: int) -> PrandtlIshlinskii:
    """The stage's operator (remembered: every cell of a table asks for the same one)."""
    return PrandtlIshlinskii.uniform(u_amplitude, width_ratio, n_plays)


@dataclass(frozen=True)
class StageCalibration:
    """A calibrated virtual stage and how well it meets its cells.

    Attributes
    ----------
    stage : VirtualStage
        The stage (its provenance filled in).
    cells : tuple of (int, float)
        The ``(case, f_hz)`` cells calibrated on.
    targets, achieved : tuple of float
        The paper's RMS at those cells and the stage's [um].
    evaluations : int
        Runs of the cells the solver needed.
    """

    stage: VirtualStage
    cells: tuple
    targets: tuple
    achieved: tuple
    evaluations: int

    @property
    def relative_residual(self) -> float:
        """The largest ``|achieved/target - 1|``."""
        return max(abs(a / t - 1.0) for a, t in zip(self.achieved, self.targets, strict=True))


def _targets(targets: Mapping[tuple[int, float], float] | None, model: str) -> tuple:
    cells = CALIBRATION_CELLS[model]
    if targets is None:
        raise ValueError("targets must map the calibration cells (case, f_hz) to the paper's "
                         f"RMS [um]: {list(cells)}")
    missing = [c for c in cells if c not in targets]
    if missing:
        raise ValueError(f"targets lacks the calibration cells {missing} of the {model!r} model")
    vals = tuple(float(targets[c]) for c in cells)
    if not all(math.isfinite(v) and v > 0 for v in vals):
        raise ValueError(f"targets must be finite and > 0 [um]; got {vals}")
    return vals


@dataclass(frozen=True)
class AmplitudeNoiseCalibration:
    """Triangle amplitude and noise level matched to two target RMS values.

    Attributes
    ----------
    amplitude : float
        Triangle peak amplitude [plant output units].
    noise_std : float
        Standard deviation of the measurement noise [plant output units].
    rms : tuple of float
        RMS reached at the amplitude cell and at the noise cell.
    target : tuple of float
        The two target RMS values.
    iterations : int
        Corrections after the first (superposition) solution.
    """

    amplitude: float
    noise_std: float
    rms: tuple[float, float]
    target: tuple[float, float]
    iterations: int

    @property
    def relative_residual(self) -> float:
        """Largest ``|rms/target - 1|`` of the two cells."""
        return max(abs(r / t - 1.0) for r, t in zip(self.rms, self.target, strict=True))


# -- frequency responses from sine responses ------------------------------------------------


def calibrate_amplitude_noise(rms_amplitude_cell: Callable[[float, float], float],
                              rms_noise_cell: Callable[[float, float], float],
                              target_amplitude_cell: float, target_noise_cell: float, *,
                              rtol: float = 1e-6, max_iter: int = 8
                              ) -> AmplitudeNoiseCalibration:
    """Amplitude and noise level that give two target RMS errors.

    ``rms_*_cell(amplitude, noise_std)`` return the RMS error of the
    calibration runs: one where the amplitude dominates (e.g. Case 1 at
    100 Hz), one where the noise does (Case 1 at 1 Hz). Without noise the
    loop is homogeneous in the amplitude and the noise response is linear in
    its level (seeded, the same draw every call), so
    ``RMS^2 ~ A^2 u^2 + sigma^2 v^2 + delta`` with ``u = rms(1, 0)`` and
    ``v = rms(0, 1)`` per cell: the 2 x 2 linear system in ``(A^2, sigma^2)``
    is solved with ``delta = 0`` (superposition of uncorrelated parts), then
    again with ``delta`` set to what the last full run showed (the cross
    term of the drawn noise, or a nonlinearity), until both cells are within
    ``rtol``.

    Parameters
    ----------
    rms_amplitude_cell, rms_noise_cell : callable
        ``(amplitude, noise_std) -> RMS`` [output units].
    target_amplitude_cell, target_noise_cell : float
        Target RMS values, > 0.
    rtol : float
        Relative tolerance on both cells.
    max_iter : int
        Corrections allowed after the first solution.

    Returns
    -------
    AmplitudeNoiseCalibration
        The amplitude, the noise level and the RMS values reached.

    Raises
    ------
    TypeError
        If a cell is not callable.
    ValueError
        If the targets cannot be met with a real amplitude and noise level
        (e.g. the noise cell's target is below the noiseless error the
        amplitude cell requires), or the iteration does not converge.

    Examples
    --------
    Two cells whose RMS adds an amplitude part and a noise part in quadrature are
    matched at the first (superposition) solution:

    >>> import math
    >>> from resetlab.paper.virtual_stage import calibrate_amplitude_noise
    >>> cal = calibrate_amplitude_noise(lambda a, s: math.hypot(0.1 * a, s),
    ...                                 lambda a, s: math.hypot(0.01 * a, 2 * s), 0.5, 0.2)
    >>> round(cal.amplitude, 4), round(cal.noise_std, 4), cal.iterations
    (4.9051, 0.0969, 0)
    """
    cells = (rms_amplitude_cell, rms_noise_cell)
    if not all(callable(c) for c in cells):
        raise TypeError("rms_amplitude_cell and rms_noise_cell must be callables "
                        "(amplitude, noise_std) -> RMS")
    target = np.array([positive_scalar(target_amplitude_cell, "target_amplitude_cell", "-"),
                       positive_scalar(target_noise_cell, "target_noise_cell", "-")])
    tol = positive_scalar(rtol, "rtol", unit="-")
    iters = count(max_iter, "max_iter", 0)
    M = np.array([[c(1.0, 0.0) ** 2, c(0.0, 1.0) ** 2] for c in cells])
    delta = np.zeros(2)
    for it in range(iters + 1):
        a2, s2 = np.linalg.solve(M, target ** 2 - delta)
        if a2 <= 0 or s2 < 0:
            raise ValueError(
                f"no amplitude and noise level give RMS {target[0]:.6g} and {target[1]:.6g}: "
                f"the superposition solution is A^2 = {a2:.6g}, sigma^2 = {s2:.6g} (the noise "
                "cell's target is below the noiseless error there, or the cells are swapped)")
        a, s = math.sqrt(a2), math.sqrt(s2)
        got = np.array([c(a, s) for c in cells])
        if np.all(np.abs(got / target - 1.0) <= tol):
            return AmplitudeNoiseCalibration(a, s, (float(got[0]), float(got[1])),
                               (float(target[0]), float(target[1])), it)
        delta = got ** 2 - M @ np.array([a2, s2])
    raise ValueError(f"the calibration did not converge in {iters} corrections: RMS "
                     f"{got[0]:.6g}, {got[1]:.6g} for targets {target[0]:.6g}, {target[1]:.6g}")


def calibrate_virtual_stage(targets: Mapping[tuple[int, float], float], model: str = DEFAULT_MODEL,
                            plant: ModalPlant | None = None, *, rtol: float = 1e-6,
                            seed: int = NOISE_SEED) -> StageCalibration:
    """Calibrate the virtual stage's free parameters on Case 1 cells of Table VII.

    ``"linear"``: ``A`` and ``sigma`` by :func:`calibrate_amplitude_noise`
    on Case 1 at 100 Hz and 1 Hz (the two cells met to ``rtol``). ``"hysteresis"``: ``A``,
    ``h`` and ``sigma`` on Case 1 at 100, 20 and 1 Hz, three equations in three unknowns
    solved by :func:`scipy.optimize.least_squares` (trust-region reflective within
    :data:`BOUNDS`) from the linear model's ``A`` and ``sigma`` and PI's small-signal
    ``h = 2 %``; the relative residuals are driven to ``rtol``.

    Parameters
    ----------
    targets : mapping
        ``{(case, f_hz): RMS [um]}`` holding at least the model's :data:`CALIBRATION_CELLS`
        (the paper's Table VII values).
    model : str
        ``"hysteresis"`` (default) or ``"linear"``.
    plant : ModalPlant, optional
        The linear plant (default: the calibrated stage).
    rtol : float
        Relative tolerance on each cell.
    seed : int
        Seed of the sensor noise's draw (one draw for every run).

    Returns
    -------
    StageCalibration

    Raises
    ------
    ValueError
        If ``model`` is unknown, a target is missing or not > 0, or the cells cannot be met
        within the bounds (the residuals are named).
    """
    model = _model(model)
    target = _targets(targets, model)
    cells = CALIBRATION_CELLS[model]
    given = plant is not None
    plant = load_stage() if plant is None else plant
    dl = discretise(paper_case(1, plant), SAMPLE_TIME)
    g0 = plant.dc_gain
    evals = 0

    def cell(f_hz, a, s, h=0.0):
        nonlocal evals
        evals += 1
        return _cell(dl, f_hz, a, s, _operator(a / g0, h, N_PLAYS) if h > 0 else None, seed)

    (_, f_a), (_, f_n) = CALIBRATION_CELLS["linear"]
    lin = calibrate_amplitude_noise(
        lambda a, s: cell(f_a, a, s), lambda a, s: cell(f_n, a, s),
        *(targets[c] for c in CALIBRATION_CELLS["linear"]), rtol=rtol)
    if model == "linear":
        x = (lin.amplitude, lin.noise_std, 0.0)
        achieved = lin.rms
        method = ("resetlab.paper.virtual_stage.calibrate_amplitude_noise (superposition, then "
                  "corrections)")
    else:
        t = np.array(target)
        (lo_a, hi_a), (lo_h, hi_h), (lo_s, hi_s) = (BOUNDS[k] for k in
                                                    ("amplitude", "width_ratio", "noise_std"))

        def residual(p):
            a, h, s = p
            return np.array([cell(f, a, s, h) for _, f in cells]) / t - 1.0

        x0 = np.clip([lin.amplitude, 0.02, lin.noise_std], [lo_a, lo_h, lo_s],
                     [hi_a, hi_h, hi_s])
        sol = least_squares(residual, x0, bounds=([lo_a, lo_h, lo_s], [hi_a, hi_h, hi_s]),
                            x_scale=[0.01, 0.01, 1e-4], diff_step=1e-4, xtol=1e-14, ftol=1e-14,
                            gtol=1e-14, max_nfev=200)
        a, h, s = (float(v) for v in sol.x)
        res = residual(sol.x)
        if np.max(np.abs(res)) > max(rtol, 1e-6):
            raise ValueError(
                f"the hysteresis stage cannot meet the Case 1 cells {list(cells)} within the "
                f"bounds {BOUNDS}: relative residuals {np.round(res, 6).tolist()} at A = "
                f"{a:.6g} um, h = {h:.6g}, sigma = {s:.6g} um")
        x = (a, s, h)
        achieved = tuple(float(v) for v in (res + 1.0) * t)
        method = ("scipy.optimize.least_squares (trf, bounds), from the linear model's A and "
                  "sigma and h = 0.02")
    prov = {"calibrated_on": [{"case": k, "f_hz": f, "target_um": tv, "achieved_um": av}
                              for (k, f), tv, av in zip(cells, target, achieved, strict=True)],
            "bounds": {k: list(v) for k, v in BOUNDS.items()}, "method": method,
            "runs": {"noise_seed": seed, "settle_s": SETTLE_S, "min_periods": MIN_PERIODS,
                     "min_window_s": MIN_WINDOW_S, "sample_time_s": SAMPLE_TIME,
                     "plant": "given" if given else "resetlab.paper.load_stage()"},
            "by": "resetlab.paper.virtual_stage.calibrate_virtual_stage"}
    stage = VirtualStage(model, x[0], x[1], x[2], plant, N_PLAYS, seed, prov)
    return StageCalibration(stage, cells, target, tuple(float(v) for v in achieved), evals)


def load_virtual_stage(model: str = DEFAULT_MODEL, path: Path | str | None = None
                       ) -> VirtualStage:
    """The recorded virtual stage of ``model`` (package data, or the file ``path``).

    Parameters
    ----------
    model : str
        ``"hysteresis"`` (default) or ``"linear"``.
    path : path, optional
        A file written by :func:`save_virtual_stages` instead of the package's.

    Returns
    -------
    VirtualStage
        On the calibrated plant (:func:`resetlab.paper.load_stage`), with its provenance.

    Raises
    ------
    FileNotFoundError
        If ``path`` is given and is not a file.
    ValueError
        If ``model`` is unknown, the file is not UTF-8 JSON (the message names the file and
        where), or it does not hold the model.
    """
    model = _model(model)
    if path is None:
        text = resources.files(__package__).joinpath(VIRTUAL_STAGE_RESOURCE).read_text()
        where = f"package data resetlab.paper/{VIRTUAL_STAGE_RESOURCE}"
    else:
        text, where = read_user_text(path, "virtual stage file"), str(path)
    data = parse_json(text)
    try:
        d = data["models"][model]
        return VirtualStage(model, d["amplitude_um"], d["noise_std_um"], d["width_ratio"],
                            load_stage(), int(d["n_plays"]), int(d["noise_seed"]),
                            d.get("provenance", {}))
    except (KeyError, TypeError) as exc:
        raise ValueError(f"{where} does not hold the {model!r} virtual stage ({exc})") from exc


def check_recorded(calibration: StageCalibration, recorded: VirtualStage,
                   rtol: float = 1e-6) -> None:
    """Raise unless ``calibration`` gives the ``recorded`` stage's parameters within ``rtol``.

    Parameters
    ----------
    calibration : StageCalibration
        A fresh :func:`calibrate_virtual_stage`.
    recorded : VirtualStage
        The stage read by :func:`load_virtual_stage`.
    rtol : float
        Relative tolerance on each parameter (the calibration's own tolerance on its cells).

    Raises
    ------
    ValueError
        Naming each parameter that differs, with both values (recalibrate and record the
        stage again with :func:`save_virtual_stages` if the change is intended).
    """
    new = calibration.stage
    bad = []
    if new.model != recorded.model or new.seed != recorded.seed:
        bad.append(f"model/seed {new.model}/{new.seed} against {recorded.model}/{recorded.seed}")
    for name in ("amplitude", "width_ratio", "noise_std"):
        a, b = getattr(new, name), getattr(recorded, name)
        if abs(a - b) > rtol * max(abs(b), 1e-300) and not (a == b == 0):
            bad.append(f"{name} {a!r} against the recorded {b!r}")
    if bad:
        raise ValueError(f"the {recorded.model!r} virtual stage's calibration no longer gives "
                         f"the recorded values ({VIRTUAL_STAGE_RESOURCE}): " + "; ".join(bad))


def save_virtual_stages(stages: Sequence[VirtualStage], path: Path | str) -> Path:
    """Write virtual stages (one per model) as the JSON :func:`load_virtual_stage` reads.

    Parameters
    ----------
    stages : sequence of VirtualStage
        The stages (one of each model; a later stage of the same model replaces an earlier).
    path : pathlib.Path or str
        The JSON file (its folder must exist).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    out = Path(path)
    data = {"schema": "resetlab.virtual_stage/1",
            "note": "the tracking experiment's virtual stage (resetlab.paper.virtual_stage)",
            "models": {s.model: s.to_dict() for s in stages}}
    return write_text(out, json.dumps(data, indent=1, sort_keys=False) + "\n")


def virtual_stage_source_path(root: Path | str) -> Path:
    """Where the recorded calibration lives in the checkout at ``root``.

    Parameters
    ----------
    root : pathlib.Path or str
        The checkout's top folder.

    Returns
    -------
    pathlib.Path
        ``root/lib/resetlab/paper/data/virtual_stage_p621.json`` (whether or not it exists).
    """
    return Path(root) / "lib" / "resetlab" / "paper" / VIRTUAL_STAGE_RESOURCE


def growth_exponent(f_hz: Sequence[float], rms: Sequence[float],
                    band_hz: tuple[float, float] = GROWTH_BAND_HZ) -> float:
    """How fast the tracking error grows with frequency: the slope of ``log RMS`` on ``log f``.

    The least-squares slope over the frequencies in ``band_hz`` (Table VII's 5, 10, 20
    and 50 Hz by default; the paper's Case 1 gives 0.64, the linear stage 1.09).

    Parameters
    ----------
    f_hz, rms : sequence of float
        Frequencies [Hz] and RMS errors (> 0), one per frequency.
    band_hz : (float, float)
        The band, inclusive [Hz].

    Returns
    -------
    float

    Raises
    ------
    ValueError
        If fewer than two frequencies lie in the band, or an RMS there is not > 0.

    Examples
    --------
    >>> from resetlab.paper.virtual_stage import growth_exponent
    >>> round(growth_exponent([1, 5, 10, 20, 50], [1, 5, 10, 20, 50]), 12)  # RMS ~ f
    1.0
    """
    f = np.asarray(f_hz, dtype=float)
    y = np.asarray(rms, dtype=float)
    if f.shape != y.shape or f.ndim != 1:
        raise ValueError(f"f_hz and rms must be 1-D of one length; got shapes {f.shape} and "
                         f"{y.shape}")
    keep = (f >= band_hz[0]) & (f <= band_hz[1])
    if keep.sum() < 2:
        raise ValueError(f"growth_exponent needs two frequencies in {band_hz} Hz; got "
                         f"{f.tolist()}")
    if not np.all(np.isfinite(y[keep]) & (y[keep] > 0)):
        raise ValueError(f"rms must be finite and > 0 in the band; got {y[keep].tolist()}")
    return float(np.polyfit(np.log(f[keep]), np.log(y[keep]), 1)[0])
