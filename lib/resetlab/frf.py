"""Measured frequency responses: read, write, and fit a model with a delay that simulates.

A lab measures a plant as a table of frequency, magnitude and phase. This module
reads and writes such tables (:func:`load_frf`, :func:`save_frf`), makes
python-control ``FrequencyResponseData`` from arrays with the checks that
``control.frd`` leaves out (:func:`as_frd`), and fits a stable, strictly proper
rational model with a pure delay (:func:`fit_plant`),

``G(s) = e^{-s tau} N(s)/D(s)``, ``deg D = order``, ``deg N <= order - relative_degree``,

returned as a :class:`~resetlab.plant.DelayedPlant`: the analysis evaluates it and
:func:`resetlab.sim.discretise` samples it like any plant (``D = 0`` in its state
space, as the simulator needs). Measured data can also be analysed as it is
(:func:`resetlab.lti.frd_response`); the fit is what a simulation needs.

**The file format** (what :func:`load_frf` reads and :func:`save_frf` writes):
UTF-8 text, comma-separated; blank lines and lines starting with ``#``
(comments, e.g. the provenance) are skipped wherever they are. The first other
line is the header naming three columns, in any order: ``f_hz`` (frequency
[Hz]), ``magnitude`` (``|G|`` [-], > 0) or ``magnitude_db``
(``20 log10 |G|`` [dB]), and ``phase_deg`` (phase [deg], wrapped or unwrapped).
Every following line is one frequency: three plain decimal numbers (``12``,
``-0.5``, ``1.5e-3``; not ``1_0``, ``inf`` or ``nan``, which Python's ``float``
would take), frequencies > 0 and strictly increasing. At least 2 rows. Two
columns are bounded where no measurement reaches, so that a slip is refused by
line and column rather than computed with: ``f_hz <= 1e9`` (1 GHz, far above
any mechanical or electrical plant a reset controller runs), ``|phase_deg| <=
1e9`` (beyond it doubles are spaced more than 1e-7 deg apart, and the phase
means nothing); a magnitude is any finite value > 0 whose ``|G|`` is a non-zero
double. A file is read up to 64 MiB (:data:`resetlab._files.MAX_FILE_BYTES`,
some 1.5 million rows), as UTF-8 (a byte-order mark is dropped)::

    # stage P-621, sine sweep 2026-03-02
    f_hz,magnitude,phase_deg
    10,0.4003,-0.61
    12.5,0.4004,-0.76

**The fit** (:func:`fit_plant`, in ``s/omega_0`` with ``omega_0`` the geometric
mean of the band, for conditioning):

1. *Delay.* Given, or estimated (:func:`estimate_delay`): the phase of a stable
   minimum-phase system follows from its magnitude (Bode's gain-phase relation),
   so the measured phase minus that minimum-phase phase is the excess phase, which
   a pure delay makes ``-omega tau``; a straight line through it gives the first
   estimate. It is refined by minimising the error of the rational fit below over
   ``tau`` (a scan of 17 delays in ``[0, 2 tau_0 + pi/omega_max]``, then
   scipy's bounded 1-D minimisation between the best one's neighbours).
2. *Poles.* Vector fitting (relaxed, [Gustavsen1999]_, [Gustavsen2006]_) of
   ``G(s) e^{s tau}`` with ``order`` poles and no constant term (strictly
   proper), rows weighted by ``1/|G|`` so that the error is relative; unstable
   poles of an iteration are reflected into the left half-plane.
3. *Polish.* A nonlinear least-squares fit (``scipy.optimize.least_squares``)
   of ``log(G_fit/G_data)`` (log-magnitude [Np] and phase [rad], equally
   weighted: a relative complex error ``eps`` gives both about ``|eps|``) over
   the denominator, the numerator and (when estimated) the delay, from the
   vector fit. The denominator is a product of factors ``s^2 + a_1 s + a_0`` and
   ``s + a`` with positive coefficients (as in :func:`resetlab.lti.fit_rational`),
   and ``a_1 >= 2e-4 sqrt(a_0)`` (a damping ratio of at least 1e-4), so every
   pole is stable by construction, with a margin; the numerator's degree is
   fixed at ``order - relative_degree``. An unstable plant is thus fitted by a
   stable one, and its large error is reported in the :class:`PlantFit` fields.
   The delay is kept >= 0 (a negative one is set to 0 and the rest polished again).

The model is realised as a cascade of first- and second-order sections (in
``s/omega_0``, then scaled back), which keeps every matrix entry moderate where a
companion form of a seventh-order plant spans tens of decades.

**Why by hand.** python-control has no frequency-domain fit (its issue #550,
"fitfrd", open since 2021; SLICOT's SB10YD, which it points to, fits stable
*minimum-phase* models for D-K scalings, and needs slycot, not a dependency
here). scipy has no ``invfreqs``. scikit-rf's ``VectorFitting`` is maintained
and can leave out the constant term (strictly proper), but it fits its RF
``Network`` objects (S-parameters of N-ports, frequencies in Hz), brings pandas
with it, and has neither a delay nor a relative degree above 1.
``vectfit3.py`` and the other vector-fitting scripts are not on PyPI (and
``vectfit3``'s licence bars commercial embedding), ``pyvectorfit`` is a single
release without a track record, harold (last release 2022) has no
frequency-domain fit, and ``baryrat``/``aaa-approx`` (AAA) guarantee neither
stable poles nor a strictly proper model. The three steps above are about 200
lines of numpy and scipy, so none of these is worth a dependency. Within this
library, :func:`resetlab.lti.fit_rational` (for the fractional filters) fits
``deg N = deg D`` (``D != 0``) without a delay; the polish here takes its
stable-factor parametrisation (with the damping floor), and replaces its one-shot
Levy start by vector fitting, whose iterations remove the bias Levy's
linearisation (the error weighted by ``|D(j omega)|``) leaves with noisy data.

References
----------
.. [Gustavsen1999] B. Gustavsen and A. Semlyen, "Rational approximation of frequency
   domain responses by vector fitting," IEEE Trans. Power Delivery 14(3), 1999.
.. [Gustavsen2006] B. Gustavsen, "Improving the pole relocating properties of vector
   fitting," IEEE Trans. Power Delivery 21(3), 2006.
"""

from __future__ import annotations

import csv
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import matrix_balance, null_space
from scipy.optimize import least_squares, minimize_scalar
from scipy.special import spence

from ._files import decimal_number, decimal_numbers, read_user_text, write_text
from ._validate import as_frequencies, count, describe, finite_scalar, numeric_array
from .plant import DelayedPlant
from .units import db_to_mag, deg_to_rad, hz_to_rad, mag_to_db, rad_to_deg, rad_to_hz
from .warnings import DataWarning

__all__ = ["PlantFit", "as_frd", "load_frf", "save_frf", "estimate_delay", "fit_plant"]

_MAGNITUDE_COLUMNS = {"abs": "magnitude", "db": "magnitude_db"}
#: Largest ``|value|`` of the bounded columns of the file format (see the module docstring).
_COLUMN_LIMITS = {"f_hz": (1e9, "1e9 Hz (1 GHz)"), "phase_deg": (1e9, "1e9 deg")}
_LINE_BREAK = re.compile(r"\r\n?|\n")
#: Longest data read by the exact minimum phase (O(N^2)); a longer one is decimated.
_MIN_PHASE_NODES = 1024
#: A step of the unwrapped phase between neighbours this close to +-180 deg is ambiguous.
_JUMP_RAD = float(np.deg2rad(160.0))
_SCAN = 17  # delays scanned before the bounded 1-D minimisation
_VF_ITERATIONS = 30
_ZETA_MIN = 1e-4  # least damping ratio of a fitted pole pair


# -- data: arrays and FRD objects -----------------------------------------------------------------
def _checked_grid(omega: ArrayLike, response: ArrayLike) -> tuple[NDArray, NDArray]:
    """``omega`` (>= 2, finite, > 0, strictly increasing) and ``response`` (finite, non-zero)."""
    w = numeric_array(omega, "omega", "real numbers [rad/s]")
    if w.ndim != 1 or w.size < 2:
        raise ValueError(f"omega must be a 1-D array of at least 2 frequencies [rad/s] (a fit "
                         f"needs more than one point); got shape {w.shape}")
    as_frequencies(w)
    step = np.diff(w)
    if np.any(step <= 0):
        i = int(np.argmax(step <= 0)) + 1
        what = "repeats" if step[i - 1] == 0 else "is below"
        raise ValueError(f"omega must be strictly increasing (sorted, no duplicates); omega[{i}] "
                         f"= {float(w[i])!r} {what} omega[{i - 1}] = {float(w[i - 1])!r}")
    h = numeric_array(response, "response", "complex numbers", complex_ok=True)
    if h.shape != w.shape:
        raise ValueError(f"response must have omega's {w.size} points; got shape {h.shape}")
    bad = ~np.isfinite(h) | (h == 0)
    if np.any(bad):
        i = int(np.argmax(bad))
        raise ValueError(f"response must be finite and non-zero (magnitude > 0) at every "
                         f"frequency; got response[{i}] = {complex(h[i])!r}")
    return w, h


def as_frd(omega: ArrayLike, response: ArrayLike) -> ct.FrequencyResponseData:
    """Frequency-response data from arrays, checked (``control.frd`` checks none of it).

    ``control.frd`` (python-control 0.10) keeps the points in the order given and
    accepts duplicated, negative and non-finite frequencies and a single point;
    an interpolation or a fit on such data goes silently wrong, so they are
    refused here first.

    Parameters
    ----------
    omega : array_like
        Angular frequencies [rad/s], 1-D, at least 2, finite, > 0 and strictly
        increasing.
    response : array_like
        Complex response ``G(j omega)`` [-], finite and non-zero, one per frequency.

    Returns
    -------
    control.FrequencyResponseData
        SISO, continuous-time.

    Raises
    ------
    TypeError
        If ``omega`` is not real numbers or ``response`` not complex or real numbers
        (text, booleans and Python objects are refused, and complex ``omega``:
        :func:`resetlab._validate.numeric_array`).
    ValueError
        If there are fewer than 2 points, a frequency is not finite, not > 0 or
        outside :data:`resetlab._validate.FREQUENCY_RANGE`, the frequencies are not
        strictly increasing (the message names the first offending index), or a
        response value is not finite or zero.

    Examples
    --------
    >>> import numpy as np
    >>> from resetlab.frf import as_frd
    >>> w = np.array([1.0, 10.0, 100.0])
    >>> as_frd(w, 1.0 / (1j * w + 1.0)).omega.tolist()
    [1.0, 10.0, 100.0]
    >>> as_frd([1.0, 10.0, 10.0], [1.0, 0.5, 0.4])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: omega must be strictly increasing ...; omega[2] = 10.0 repeats omega[1] = 10.0
    """
    w, h = _checked_grid(omega, response)
    return ct.frd(h, w)


def _frd_arrays(data: object, name: str = "data") -> tuple[NDArray, NDArray]:
    """The checked ``(omega, response)`` of a SISO ``FrequencyResponseData``."""
    if not isinstance(data, ct.FrequencyResponseData):
        raise TypeError(f"{name} must be a control.FrequencyResponseData (from arrays: "
                        f"resetlab.frf.as_frd(omega, response); from a file: load_frf(path)); "
                        f"got {describe(data)}")
    if data.ninputs != 1 or data.noutputs != 1:
        raise ValueError(f"{name} must be SISO; got {data.ninputs} inputs, {data.noutputs} "
                         "outputs")
    try:
        return _checked_grid(data.omega, np.asarray(data.frdata).reshape(-1))
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None


# -- the file format ------------------------------------------------------------------------------
def _header(cells: list[str], where: str, magnitude: str) -> dict[str, int]:
    """Column index of ``f_hz``, the magnitude column and ``phase_deg``, or a clear error."""
    wanted = ("f_hz", _MAGNITUDE_COLUMNS[magnitude], "phase_deg")
    index: dict[str, int] = {}
    for col, name in enumerate((c.strip() for c in cells), start=1):
        if name not in wanted:
            other = [k for k, v in _MAGNITUDE_COLUMNS.items() if v == name]
            hint = f" (for it pass magnitude={other[0]!r})" if other else ""
            raise ValueError(f"{where}, column {col}: unknown column {name!r}{hint}; the header "
                             f"must name exactly {', '.join(wanted)}")
        if name in index:
            raise ValueError(f"{where}, column {col}: column {name!r} appears twice")
        index[name] = col - 1
    missing = [n for n in wanted if n not in index]
    if missing:
        raise ValueError(f"{where} (the header): no column {missing[0]!r}; the header must name "
                         f"exactly {', '.join(wanted)}; got {', '.join(c.strip() for c in cells)}")
    return {key: index[n] for key, n in zip(("f", "mag", "phase"), wanted, strict=True)}


def _row(cells: list[str], where: str, cols: dict[str, int], names: dict[str, str]
         ) -> tuple[float, float, float]:
    """``(f_hz, magnitude, phase_deg)`` of one data line: plain decimal numbers, bounded."""
    if len(cells) != len(cols):
        raise ValueError(f"{where}: {len(cells)} cells, but the header names {len(cols)} columns")
    out = []
    for key in ("f", "mag", "phase"):
        at = f"{where}, column {cols[key] + 1} ({names[key]!r})"
        try:
            value = decimal_number(cells[cols[key]])
        except ValueError as exc:
            raise ValueError(f"{at}: {exc}") from None
        limit, shown = _COLUMN_LIMITS.get(names[key], (np.inf, ""))
        if abs(value) > limit:
            raise ValueError(f"{at}: {value!r} is beyond what a measurement reaches: "
                             f"|{names[key]}| must be <= {shown}")
        out.append(value)
    return out[0], out[1], out[2]


def load_frf(path: Path | str, *, magnitude: str = "abs") -> ct.FrequencyResponseData:
    """Read measured frequency-response data from a CSV file (format in the module docstring).

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file: a header naming ``f_hz``, the magnitude column and
        ``phase_deg``, then one row per frequency.
    magnitude : {'abs', 'db'}
        Which magnitude column the header names: ``magnitude`` (``|G|`` [-], > 0)
        or ``magnitude_db`` (``20 log10 |G|`` [dB]).

    Returns
    -------
    control.FrequencyResponseData
        SISO, on ``omega = 2 pi f_hz`` [rad/s].

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    ValueError
        If ``magnitude`` is not 'abs' or 'db', or the file is malformed: larger than
        64 MiB, not UTF-8 (the byte's offset named), no header, a missing, unknown or
        repeated column, a line the csv module refuses, a cell that is not a plain
        decimal number, a frequency above 1e9 Hz or a phase beyond 1e9 deg, a
        frequency not > 0 or not above the previous row's (unsorted or duplicated), a
        magnitude not > 0, or fewer than 2 rows. The message names the file, the line
        and (for a cell) the column.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> import numpy as np
    >>> from resetlab.frf import load_frf
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = Path(tmp) / "g.csv"
    ...     _ = path.write_text("f_hz,magnitude,phase_deg\\n10,2.0,-90\\n20,1.0,-135\\n")
    ...     frd = load_frf(path)
    >>> g = frd.frdata.reshape(-1)
    >>> np.abs(g).round(12).tolist(), np.rad2deg(np.angle(g)).round(9).tolist()
    ([2.0, 1.0], [-90.0, -135.0])
    >>> (frd.omega / np.pi).round(12).tolist()  # 2 pi f_hz [rad/s]
    [20.0, 40.0]
    """
    if magnitude not in _MAGNITUDE_COLUMNS:
        raise ValueError(f"magnitude must be 'abs' or 'db'; got {describe(magnitude)}")
    path = Path(path)
    names = {"f": "f_hz", "mag": _MAGNITUDE_COLUMNS[magnitude], "phase": "phase_deg"}
    cols, lines = None, []
    text = read_user_text(path, "frequency-response data")  # a byte-order mark is dropped
    # lines end at \n, \r\n or \r only (str.splitlines also breaks at \f, \x1c, \u2028...,
    # which would shift the line numbers an editor shows)
    for lineno, line in enumerate(_LINE_BREAK.split(text), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        if cols is None:
            where = f"{path}, line {lineno}"
            cols = _header(_cells(line, where), where, magnitude)
        else:
            lines.append((lineno, line))
    if cols is None:
        raise ValueError(f"{path}: no header line (f_hz, {_MAGNITUDE_COLUMNS[magnitude]}, "
                         "phase_deg)")
    linenos, f_hz, mag, phase_deg = _table(lines, path, cols, names)
    _check_rows(linenos, f_hz, mag, path, cols, magnitude)
    with np.errstate(over="ignore", invalid="ignore"):  # beyond 6160 dB: inf, refused below
        mag = db_to_mag(mag) if magnitude == "db" else mag
        response = mag * np.exp(1j * deg_to_rad(phase_deg))
    try:
        return as_frd(hz_to_rad(f_hz), response)
    except ValueError as exc:  # e.g. a magnitude_db whose |G| overflows or underflows
        raise ValueError(f"{path}: {exc} (response[i] is data row i)") from None


def _cells(line: str, where: str) -> list[str]:
    """The cells of one line (the csv module's quoting), or a clear error."""
    try:
        return next(csv.reader([line]))
    except csv.Error as exc:  # a cell above the csv module's field limit
        raise ValueError(f"{where}: not a CSV line ({exc})") from None


def _table(lines: list[tuple[int, str]], path: Path, cols: dict[str, int],
           names: dict[str, str]) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Line numbers, ``f_hz``, magnitudes and phases of the data lines, every cell checked.

    All at once (one csv reader, one match and conversion per column: 10^5 rows in a
    fraction of a second); when a check fails, line by line (:func:`_row`), which raises the
    message of the first bad cell.
    """
    try:
        rows = list(csv.reader(line for _, line in lines))
    except csv.Error:
        rows = None
    if rows is not None and len(rows) == len(lines) and all(len(r) == len(cols) for r in rows):
        columns = []
        for key in ("f", "mag", "phase"):
            values = decimal_numbers([r[cols[key]] for r in rows])
            limit = _COLUMN_LIMITS.get(names[key], (np.inf,))[0]
            columns.append(values if values is not None and np.all(np.abs(values) <= limit)
                           else None)
        if all(c is not None for c in columns):
            return np.array([n for n, _ in lines], dtype=int), *columns
    checked = [(n, *_row(_cells(line, f"{path}, line {n}"), f"{path}, line {n}", cols, names))
               for n, line in lines]  # raises at the first bad cell
    linenos, f_hz, mag, phase = (np.array([r[k] for r in checked]) for k in range(4))
    return linenos.astype(int), f_hz, mag, phase


def _check_rows(linenos: NDArray, f_hz: NDArray, mag: NDArray, path: Path, cols: dict,
                magnitude: str) -> None:
    """At least 2 rows, frequencies > 0 and strictly increasing, magnitudes > 0, by line."""
    if f_hz.size < 2:
        raise ValueError(f"{path}: {f_hz.size} data row(s); at least 2 frequencies are needed")
    bad = (f_hz <= 0) | np.concatenate([[False], np.diff(f_hz) <= 0])
    if magnitude == "abs":
        bad |= mag <= 0
    if not np.any(bad):
        return
    k = int(np.argmax(bad))  # the first bad row; in it, the checks in this order
    f, lineno = float(f_hz[k]), int(linenos[k])
    where = f"{path}, line {lineno}, column {cols['f'] + 1} ('f_hz')"
    if f <= 0:
        raise ValueError(f"{where}: frequency {f!r} Hz must be > 0")
    if k and f <= f_hz[k - 1]:
        before = float(f_hz[k - 1])
        what = "repeats" if f == before else "is below"
        raise ValueError(f"{where}: frequency {f!r} Hz {what} {before!r} Hz of line "
                         f"{int(linenos[k - 1])}; frequencies must be strictly increasing "
                         "(sorted, no duplicates)")
    raise ValueError(f"{path}, line {lineno}, column {cols['mag'] + 1} ('magnitude'): "
                     f"{float(mag[k])!r} must be > 0")


def save_frf(frd: ct.FrequencyResponseData, path: Path | str, *, magnitude: str = "abs",
             comment: str | None = None) -> Path:
    """Write frequency-response data as the CSV that :func:`load_frf` reads (its folder is made).

    Numbers are written with Python's shortest round-trip repr, the phase
    unwrapped [deg], so ``load_frf(save_frf(frd, p))`` gives ``frd`` back to
    rounding (the Hz and degree conversions).

    Parameters
    ----------
    frd : control.FrequencyResponseData
        SISO data, frequencies strictly increasing (checked as :func:`as_frd`).
    path : str or pathlib.Path
        The file to write (overwritten).
    magnitude : {'abs', 'db'}
        Write ``magnitude`` (``|G|``) or ``magnitude_db`` (``20 log10 |G|``).
    comment : str, optional
        Written first, each of its lines as a comment line starting ``#`` (e.g. the provenance).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    TypeError
        If ``frd`` is not a ``FrequencyResponseData``, or ``comment`` not a str.
    ValueError
        If ``frd`` is not SISO or fails the checks of :func:`as_frd`, or
        ``magnitude`` is not 'abs' or 'db'.

    Examples
    --------
    >>> import tempfile
    >>> import numpy as np
    >>> from pathlib import Path
    >>> from resetlab.frf import as_frd, load_frf, save_frf
    >>> w = np.geomspace(10.0, 1e4, 50)
    >>> frd = as_frd(w, np.exp(-1e-4j * w) / (1j * w + 100.0))
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     back = load_frf(save_frf(frd, Path(tmp) / "g.csv", comment="a lag, 0.1 ms"))
    >>> bool(np.allclose(back.frdata, frd.frdata, rtol=1e-13, atol=0))
    True
    """
    w, h = _frd_arrays(frd, "frd")
    if magnitude not in _MAGNITUDE_COLUMNS:
        raise ValueError(f"magnitude must be 'abs' or 'db'; got {describe(magnitude)}")
    if comment is not None and not isinstance(comment, str):
        raise TypeError(f"comment must be a str or None; got {describe(comment)}")
    mag = mag_to_db(h) if magnitude == "db" else np.abs(h)
    lines = [f"# {c}" for c in (comment.splitlines() if comment else [])]
    lines.append(f"f_hz,{_MAGNITUDE_COLUMNS[magnitude]},phase_deg")
    lines += [f"{f!r},{m!r},{p!r}" for f, m, p in zip(
        rad_to_hz(w).tolist(), np.asarray(mag).tolist(),
        rad_to_deg(np.unwrap(np.angle(h))).tolist(), strict=True)]
    return write_text(path, "\n".join(lines) + "\n")


# -- delay: the phase in excess of the minimum-phase one -----------------------------------------
def _bode_tail(x: NDArray) -> NDArray:
    """``F(x) = int_x^inf ln coth(u/2) du`` for ``x >= 0`` (``F(0) = pi^2/4``).

    ``ln coth(u/2) = 2 sum_{k odd} e^{-k u}/k``, so ``F(x) = 2 (Li2(q) - Li2(q^2)/4)``
    with ``q = e^{-x}``; scipy's ``spence(z)`` is ``Li2(1 - z)``.
    """
    q = np.exp(-x)
    return 2.0 * (spence(1.0 - q) - spence(1.0 - q * q) / 4.0)


def _minimum_phase(omega: NDArray, mag: NDArray) -> NDArray:
    """Phase [rad] of the stable minimum-phase system with magnitude ``mag`` at ``omega``.

    Bode's gain-phase relation, ``phi(w0) = (1/pi) int dA/du ln coth(|u|/2) du``
    with ``A = ln|G|`` and ``u = ln(w/w0)``, evaluated exactly for ``A`` linear in
    ``u`` between the points and, beyond the band, continued with the slope of
    the first and last twentieth of the points (at least 2).
    """
    u, a = np.log(omega), np.log(mag)
    slope = np.diff(a) / np.diff(u)
    k = max(2, u.size // 20)
    lo, hi = np.polyfit(u[:k], a[:k], 1)[0], np.polyfit(u[-k:], a[-k:], 1)[0]
    out = np.empty_like(u)
    for start in range(0, u.size, 512):  # rows in blocks: memory O(512 N)
        d = u[None, :] - u[start:start + 512, None]  # d[i, j] = u_j - u_i
        f = _bode_tail(np.abs(d))
        side = np.where(d[:, :-1] >= 0, 1.0, -1.0)  # cell j above or below node i
        cells = side * (f[:, :-1] - f[:, 1:])
        out[start:start + 512] = (cells @ slope + lo * f[:, 0] + hi * f[:, -1]) / np.pi
    return out


def _band(data: object, omega_range: object) -> tuple[NDArray, NDArray]:
    """The checked data, restricted to ``omega_range`` (inclusive) when given."""
    w, h = _frd_arrays(data, "data")
    if omega_range is None:
        return w, h
    try:
        lo, hi = (finite_scalar(b, "omega_range") for b in omega_range)
    except (TypeError, ValueError):
        raise ValueError(f"omega_range must be (low, high) [rad/s] with 0 < low < high; got "
                         f"{describe(omega_range)}") from None
    if not 0 < lo < hi:
        raise ValueError(f"omega_range must be (low, high) [rad/s] with 0 < low < high; got "
                         f"{describe(omega_range)}")
    keep = (w >= lo) & (w <= hi)
    if keep.sum() < 2:
        raise ValueError(f"omega_range {describe(omega_range)} rad/s keeps {int(keep.sum())} of "
                         f"the data's points in [{w[0]:.6g}, {w[-1]:.6g}] rad/s; at least 2 "
                         "are needed")
    return w[keep], h[keep]


def _decimated(u: NDArray, n: int) -> NDArray:
    """Indices of at most ``n`` points spread evenly over ``u`` (log-frequency), ends kept."""
    at = np.searchsorted(u, np.linspace(u[0], u[-1], n))  # the first point at or above each
    return np.unique(np.minimum(at, u.size - 1))


def _warn_phase_jumps(omega: NDArray, phase: NDArray) -> None:
    """Warn (:class:`~resetlab.warnings.DataWarning`) where the unwrapped phase steps by about
    180 deg between neighbours, naming the frequencies."""
    step = np.diff(phase)
    jumps = np.flatnonzero(np.abs(step) > _JUMP_RAD)
    if not jumps.size:
        return
    f = rad_to_hz(omega)
    shown = ", ".join(f"{f[i]:.6g} -> {f[i + 1]:.6g} Hz ({float(rad_to_deg(step[i])):+.1f} deg)"
                      for i in jumps[:5])
    more = f" and {jumps.size - 5} more" if jumps.size > 5 else ""
    warnings.warn(
        f"the measured phase steps by about 180 deg (more than "
        f"{float(rad_to_deg(_JUMP_RAD)):.0f}) between neighbouring points at {shown}{more}: a "
        f"sign flip in the data, or a phase not resolved there (it must change by less than "
        f"180 deg between neighbours), so the unwrapped phase may be off by 180 deg and the "
        f"delay estimate wrong (e.g. 0)", DataWarning, stacklevel=3)


def estimate_delay(data: ct.FrequencyResponseData, *, omega_range: tuple[float, float] | None
                   = None) -> float:
    """First estimate of a pure delay [s]: the slope of the phase in excess of the minimum phase.

    The phase of a stable minimum-phase system follows from its magnitude (Bode's
    gain-phase relation, computed exactly for the log-magnitude interpolated
    linearly in log-frequency and continued beyond the band with its end
    slopes). A delay adds ``-omega tau`` to the measured phase and nothing to
    the magnitude, so the excess phase (measured, unwrapped, minus minimum
    phase) is fitted with ``c - omega tau`` by linear least squares. Zeros in
    the right half-plane add excess phase too (a zero at ``z`` looks like a delay
    of ``2/z`` at frequencies well below ``z``), and the extrapolation beyond the band biases the
    minimum phase near its edges: :func:`fit_plant` refines this estimate.

    The exact minimum phase costs ``O(N^2)`` for ``N`` points, so a long file is
    *decimated* for it: up to 1024 points the result is exact as above; above, the
    minimum phase is computed from the magnitude at 1024 points spread evenly in
    log-frequency (the first point at or above each of 1024 log-spaced
    frequencies) and interpolated linearly in log-frequency to every point, and the
    line is fitted to the excess phase at all ``N`` points (time and memory
    ``O(N)`` beyond the fixed part: 10^5 points take a fraction of a second).

    Parameters
    ----------
    data : control.FrequencyResponseData
        SISO measured response (checked as :func:`as_frd`); neighbouring points
        close enough that the phase changes by less than 180 deg between them.
    omega_range : (float, float), optional
        Use only the points in ``[low, high]`` [rad/s].

    Returns
    -------
    float
        The delay ``tau`` [s], >= 0 (a negative slope estimate gives 0).

    Raises
    ------
    TypeError
        If ``data`` is not a ``FrequencyResponseData``.
    ValueError
        If ``data`` fails the checks of :func:`as_frd`, or ``omega_range`` is not
        ``0 < low < high`` or keeps fewer than 2 points.

    Warns
    -----
    resetlab.warnings.DataWarning
        Where the unwrapped phase steps by more than 160 deg between neighbouring
        points (a sign flip in the data, or a phase not resolved there): the unwrapping
        may be off by 180 deg from there on and the estimate wrong. The message names
        the frequencies [Hz] and the steps.

    Examples
    --------
    A lag with a 1 ms delay:

    >>> import numpy as np
    >>> from resetlab.frf import as_frd, estimate_delay
    >>> w = np.geomspace(1.0, 1e4, 400)
    >>> data = as_frd(w, np.exp(-1e-3j * w) * 100.0 / (1j * w + 100.0))
    >>> round(estimate_delay(data) * 1e3, 3)  # [ms]
    1.0
    """
    w, h = _band(data, omega_range)
    phase = np.unwrap(np.angle(h))
    _warn_phase_jumps(w, phase)
    mag = np.abs(h)
    if w.size <= _MIN_PHASE_NODES:
        minimum = _minimum_phase(w, mag)
    else:  # decimated for the O(N^2) part (see above)
        u = np.log(w)
        keep = _decimated(u, _MIN_PHASE_NODES)
        minimum = np.interp(u, u[keep], _minimum_phase(w[keep], mag[keep]))
    slope = np.polyfit(w, phase - minimum, 1)[0]  # excess = c - omega tau
    return max(-float(slope), 0.0)


# -- vector fitting (in s/omega_0) ----------------------------------------------------------------
def _basis(s: NDArray, poles: NDArray) -> NDArray:
    """Real partial-fraction basis: ``1/(s-p)`` for a real pole; for a pair ``a, conj(a)``
    (given once, ``Im a > 0``) ``1/(s-a) + 1/(s-a*)`` and ``j/(s-a) - j/(s-a*)``."""
    cols = []
    for p in poles:
        if p.imag == 0:
            cols.append(1.0 / (s - p.real))
        else:
            f, g = 1.0 / (s - p), 1.0 / (s - np.conj(p))
            cols += [f + g, 1j * f - 1j * g]
    return np.stack(cols, axis=1)


def _real_ss(poles: NDArray) -> tuple[NDArray, NDArray]:
    """``(A, b)`` with ``c (sI - A)^-1 b = c . basis(s)`` for any real ``c``."""
    blocks, b = [], []
    for p in poles:
        if p.imag == 0:
            blocks.append(np.array([[p.real]]))
            b.append(1.0)
        else:
            blocks.append(np.array([[p.real, p.imag], [-p.imag, p.real]]))
            b += [2.0, 0.0]
    n = len(b)
    A, at = np.zeros((n, n)), 0
    for blk in blocks:
        A[at:at + len(blk), at:at + len(blk)] = blk
        at += len(blk)
    return A, np.array(b)


def _stable_poles(z: NDArray) -> NDArray:
    """Poles in the basis' form (pairs once, reals), reflected into the open left half-plane."""
    z = np.where(np.abs(z.imag) <= 1e-12 * np.abs(z), z.real + 0j, z)
    z = -np.maximum(np.abs(z.real), 1e-9 * np.abs(z)) + 1j * z.imag  # strictly left
    z = np.where(np.abs(z) < 1e-9, -1e-9, z)  # no pole at s = 0
    return np.concatenate([np.sort_complex(z[z.imag > 0]), np.sort(z[z.imag == 0].real) + 0j])


def _lstsq(rows: NDArray, rhs: NDArray) -> NDArray:
    """Least squares on unit-norm columns (as vector fitting does), by normal equations.

    The normal equations plus one step of refinement keep the accuracy these
    well-scaled problems need; a QR or SVD of the tall matrix costs 10-30 times
    more with a threaded BLAS on matrices this small.
    """
    norm = np.linalg.norm(rows, axis=0)
    norm[norm == 0] = 1.0
    a = rows / norm
    gram = a.T @ a
    x = np.linalg.lstsq(gram, a.T @ rhs, rcond=None)[0]
    x = x + np.linalg.lstsq(gram, a.T @ (rhs - a @ x), rcond=None)[0]
    return x / norm


def _relocate(s: NDArray, h: NDArray, weight: NDArray, poles: NDArray) -> NDArray:
    """One relaxed vector-fitting step: the zeros of ``sigma`` are the new poles."""
    phi = _basis(s, poles)
    n, hw = phi.shape[1], h * weight
    a = np.hstack([phi * weight[:, None], -phi * hw[:, None], -hw[:, None]])
    beta = np.linalg.norm(hw) / s.size  # relaxation: Re sum sigma(s_i) = N_s [Gustavsen2006]
    extra = np.concatenate([np.zeros(n), beta * phi.real.sum(axis=0), [beta * s.size]])
    rows = np.vstack([a.real, a.imag, extra[None, :]])
    rhs = np.zeros(rows.shape[0])
    rhs[-1] = beta * s.size
    x = _lstsq(rows, rhs)
    c_sigma, d_sigma = x[n:2 * n], x[-1]
    if abs(d_sigma) < 1e-8:  # sigma's constant fixed at 1 (plain vector fitting)
        rows = np.vstack([a[:, :2 * n].real, a[:, :2 * n].imag])
        x = _lstsq(rows, np.concatenate([hw.real, hw.imag]))
        c_sigma, d_sigma = x[n:], 1.0
    A, b = _real_ss(poles)
    return _stable_poles(np.linalg.eigvals(A - np.outer(b, c_sigma) / d_sigma))


def _residues(s: NDArray, h: NDArray, weight: NDArray, poles: NDArray, r: int) -> NDArray:
    """Real coefficients of ``basis(s)`` fitting ``h``, relative degree >= ``r`` imposed.

    ``sum_k r_k/(s - p_k) = sum_j (sum_k r_k p_k^j)/s^(j+1)``: relative degree
    ``>= r`` means ``sum_k r_k p_k^j = 0`` for ``j < r - 1``, linear in the coefficients.
    """
    phi = _basis(s, poles) * weight[:, None]
    rows, rhs = np.vstack([phi.real, phi.imag]), np.concatenate([(h * weight).real,
                                                                 (h * weight).imag])
    if r == 1:
        return _lstsq(rows, rhs)
    cons = []
    for j in range(r - 1):
        row = []
        for p in poles:
            pj = p**j
            row += [pj.real] if p.imag == 0 else [2 * pj.real, -2 * pj.imag]
        cons.append(row)
    z = null_space(np.array(cons))
    return z @ _lstsq(rows @ z, rhs)


def _vector_fit(s: NDArray, h: NDArray, order: int, r: int) -> tuple[NDArray, NDArray, float]:
    """Poles, basis coefficients and RMS relative error of a strictly proper fit of ``h``."""
    weight = 1.0 / np.abs(h)
    w_lo, w_hi = np.abs(s[0]), np.abs(s[-1])
    beta = np.geomspace(w_lo, w_hi, order // 2) if order > 1 else np.array([])
    poles = np.concatenate([-beta / 100 + 1j * beta, [-np.sqrt(w_lo * w_hi)] * (order % 2)])
    poles = poles.astype(complex)
    for _ in range(_VF_ITERATIONS):
        new = _relocate(s, h, weight, poles)
        done = new.size == poles.size and np.allclose(new, poles, rtol=1e-12, atol=0)
        poles = new
        if done:
            break
    coef = _residues(s, h, weight, poles, r)
    fit = _basis(s, poles) @ coef
    return poles, coef, float(np.sqrt(np.mean(np.abs(fit / h - 1.0) ** 2)))


def _rational_start(poles: NDArray, coef: NDArray, order: int, r: int) -> NDArray:
    """Polish parameters ``[theta (order), b (order - r + 1)]`` from a vector fit.

    ``theta``: ``log a0`` and ``log(a1 - 2 zeta_min sqrt(a0))`` of the factors
    ``s^2 + a1 s + a0`` (each pair, then the real poles two by two), and ``log a``
    of ``s + a`` (an odd real pole, last) (see :func:`_factors`);
    ``b``: the numerator's coefficients, highest power first.
    """
    full, res, i = [], [], 0
    for p in poles:
        if p.imag == 0:
            full.append(p.real)
            res.append(coef[i])
            i += 1
        else:
            full += [p, np.conj(p)]
            res += [coef[i] + 1j * coef[i + 1], coef[i] - 1j * coef[i + 1]]
            i += 2
    full = np.array(full, dtype=complex)
    num = sum(rk * np.poly(np.delete(full, k)) for k, rk in enumerate(res))
    num = np.real(np.atleast_1d(num))[r - 1:]
    cplx = [p for p in poles if p.imag > 0]
    reals = sorted(-p.real for p in poles if p.imag == 0)
    quads = [(-2 * p.real, abs(p) ** 2) for p in cplx]
    quads += [(reals[k] + reals[k + 1], reals[k] * reals[k + 1])
              for k in range(0, len(reals) - 1, 2)]
    theta = [v for a1, a0 in quads
             for v in (a0, max(a1 - 2 * _ZETA_MIN * np.sqrt(a0), 1e-20 * a1))]
    theta += [reals[-1]] if len(reals) % 2 else []
    return np.concatenate([np.log(theta), num])


# -- the polish: log-magnitude and phase, stable by construction -----------------------------------
def _factors(theta: NDArray, order: int) -> tuple[NDArray, float | None]:
    """``(a1, a0)`` of the quadratic factors and ``a`` of the linear one (odd order).

    ``a0 = e^{theta_0}``, ``a1 = 2 zeta_min sqrt(a0) + e^{theta_1}``: every pole has a
    damping ratio above ``zeta_min`` (strictly stable, even for an unstable plant's data).
    """
    c = np.exp(np.clip(theta, -60.0, 60.0))  # e^{+-60}: far outside any band, no overflow
    quads = c[:2 * (order // 2)].reshape(-1, 2)[:, ::-1].copy()  # (e^{theta_1}, a0)
    quads[:, 0] += 2 * _ZETA_MIN * np.sqrt(quads[:, 1])
    return quads, (float(c[-1]) if order % 2 else None)


def _log_model(x: NDArray, s: NDArray, order: int, tau: float | None
               ) -> tuple[NDArray, NDArray]:
    """``log(N(s)/D(s)) - s tau`` and its derivatives by the parameters (columns).

    ``x = [theta (order), b, tau]`` (``tau`` last, only when ``tau`` is None).
    """
    theta = x[:order]
    b, t = (x[order:-1], x[-1]) if tau is None else (x[order:], tau)
    quads, single = _factors(theta, order)
    num = np.polyval(b, s)
    logg = np.log(num) - s * t
    cols = []
    for a1, a0 in quads:
        q = s * s + a1 * s + a0
        logg = logg - np.log(q)
        root = _ZETA_MIN * np.sqrt(a0)  # d a1/d theta_0
        cols += [-(root * s + a0) / q, -(a1 - 2 * root) * s / q]
    if single is not None:
        logg = logg - np.log(s + single)
        cols.append(-single / (s + single))
    cols += list((s[:, None] ** np.arange(b.size - 1, -1, -1) / num[:, None]).T)
    if tau is None:
        cols.append(-s)
    return logg, np.stack(cols, axis=1)


def _polish(s: NDArray, h: NDArray, x0: NDArray, order: int, tau: float | None) -> NDArray:
    """Least squares of ``log(G_fit/h)`` (real: log-magnitude, imaginary: phase)."""
    log_h = np.log(np.abs(h)) + 1j * np.angle(h)

    def residual(x):
        e = _log_model(x, s, order, tau)[0] - log_h
        return np.concatenate([e.real, np.angle(np.exp(1j * e.imag))])

    def jacobian(x):
        jac = _log_model(x, s, order, tau)[1]
        return np.vstack([jac.real, jac.imag])

    sol = least_squares(residual, x0, jac=jacobian, method="lm", x_scale="jac", ftol=1e-15,
                        xtol=1e-15, gtol=1e-15, max_nfev=50 * (x0.size + 1))
    return sol.x if sol.cost <= 0.5 * np.sum(residual(x0) ** 2) else x0


# -- the realisation: a cascade of first- and second-order sections --------------------------------
def _section(num: NDArray, den: NDArray) -> ct.StateSpace:
    """Controllable form of ``num/den`` (``den`` monic of degree 1 or 2, ``deg num <= deg den``)."""
    d = den.size - 1
    num = np.concatenate([np.zeros(d + 1 - num.size), num])
    rem = num[1:] - num[0] * den[1:]  # num/den = num[0] + rem/den
    A = np.array([[-den[1]]]) if d == 1 else np.array([[0.0, 1.0], [-den[2], -den[1]]])
    B = np.zeros((d, 1))
    B[-1, 0] = 1.0
    return ct.ss(A, B, rem[::-1].reshape(1, d), [[num[0]]])


def _real_factors(roots: NDArray) -> list[NDArray]:
    """Monic real quadratics (pairs, then real roots two by two) and a linear one if odd."""
    out = [np.array([1.0, -2 * z.real, abs(z) ** 2]) for z in roots if z.imag > 0]
    reals = np.sort(roots[roots.imag == 0].real)
    out += [np.array([1.0, -(reals[k] + reals[k + 1]), reals[k] * reals[k + 1]])
            for k in range(0, reals.size - 1, 2)]
    return out + ([np.array([1.0, -reals[-1]])] if reals.size % 2 else [])


def _cascade(theta: NDArray, b: NDArray, order: int, scale: float) -> ct.StateSpace:
    """``N(s/scale)/D(s/scale)`` as a balanced, strictly proper (``D = 0``) state space."""
    quads, single = _factors(theta, order)
    dens = [np.array([1.0, a1, a0]) for a1, a0 in quads]
    dens += [np.array([1.0, single])] if single is not None else []
    b = np.trim_zeros(b, "f")
    nums = _real_factors(np.roots(b)) if b.size > 1 else []
    # deg N < deg D: no more numerator quadratics than denominator ones, and a section
    # left for a linear numerator factor, so the i-th of each pair up
    nums += [np.array([1.0])] * (len(dens) - len(nums))
    sys = None
    for num, den in zip(nums, dens, strict=True):
        sec = _section(num, den)
        sys = sec if sys is None else sec * sys
    A, B, C = sys.A * scale, sys.B * scale, sys.C * (b[0] if b.size else 0.0)
    big = np.block([[A, B], [C, np.zeros((1, 1))]])
    _, (t, _) = matrix_balance(big, permute=False, separate=True)
    t = t[:-1] / t[-1]
    return ct.ss(A * t[None, :] / t[:, None], B / t[:, None], C * t[None, :], np.zeros((1, 1)))


# -- the result and the public fit ----------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PlantFit:
    """A fitted plant ``e^{-s tau} N(s)/D(s)`` and its error on the data (:func:`fit_plant`).

    The errors compare the fitted plant (its state space, as the analysis and the
    simulator will use it) with the data at every point of the fit grid.

    Attributes
    ----------
    plant : resetlab.plant.DelayedPlant
        The model: ``plant.system`` a strictly proper (``D = 0``), stable
        ``control.StateSpace`` of ``N/D``, ``plant.delay`` the delay.
    delay : float
        The delay ``tau`` [s] (given, or estimated).
    order : int
        ``deg D``, the number of poles.
    relative_degree : int
        ``deg D - deg N`` at least (the numerator has ``order - relative_degree + 1``
        coefficients).
    omega : ndarray of float
        The fit grid [rad/s] (the data's frequencies inside ``omega_range``).
    measured : ndarray of complex
        The data on ``omega``.
    error_db_rms, error_db_max : float
        RMS and largest ``|20 log10 |G_fit/G_data||`` over the grid [dB].
    error_deg_rms, error_deg_max : float
        RMS and largest ``|angle(G_fit/G_data)|`` over the grid [deg].
    relative_error_max : float
        Largest ``|G_fit - G_data|/|G_data|`` over the grid [-].
    """

    plant: DelayedPlant
    delay: float
    order: int
    relative_degree: int
    omega: NDArray[np.float64]
    measured: NDArray[np.complex128]
    error_db_rms: float
    error_db_max: float
    error_deg_rms: float
    error_deg_max: float
    relative_error_max: float

    def response(self, omega: ArrayLike | None = None) -> NDArray[np.complex128]:
        """The fitted ``G(j omega)``, delay included, on the fit grid or on ``omega``.

        Parameters
        ----------
        omega : array_like, optional
            Angular frequencies [rad/s], finite and > 0; default ``omega``.

        Returns
        -------
        ndarray of complex
            The shape of ``omega``.

        Raises
        ------
        ValueError
            If ``omega`` holds a value that is not finite or not > 0.
        """
        return self.plant.frequency_response(self.omega if omega is None else omega)


def _fit_report(plant: DelayedPlant, order: int, r: int, w: NDArray, h: NDArray) -> PlantFit:
    """The :class:`PlantFit` of ``plant`` on the data ``(w, h)``."""
    ratio = plant.frequency_response(w) / h
    db = np.abs(mag_to_db(ratio))
    deg = np.abs(rad_to_deg(np.angle(ratio)))
    rel = np.abs(ratio - 1.0)
    return PlantFit(plant, plant.delay, order, r, w, h, float(np.sqrt(np.mean(db**2))),
                    float(db.max()), float(np.sqrt(np.mean(deg**2))), float(deg.max()),
                    float(rel.max()))


def _refine_delay(s: NDArray, h: NDArray, order: int, r: int, tau0: float) -> float:
    """The delay (in ``1/omega_0``) minimising the vector fit's error: scan, then Brent."""
    def error(t: float) -> float:
        return _vector_fit(s, h * np.exp(s * t), order, r)[2]

    grid = np.linspace(0.0, 2.0 * tau0 + np.pi / abs(s[-1]), _SCAN)
    errors = [error(t) for t in grid]
    i = int(np.argmin(errors))
    bounds = (grid[max(i - 1, 0)], grid[min(i + 1, _SCAN - 1)])
    sol = minimize_scalar(error, bounds=bounds, method="bounded",
                          options={"xatol": 1e-7 * grid[-1]})
    return float(sol.x) if sol.fun < errors[i] else float(grid[i])


def _check_order(order: object, relative_degree: object, n_points: int, fit_delay: bool
                 ) -> tuple[int, int]:
    """``order`` and ``relative_degree`` as ints, with enough points for the parameters."""
    n = count(order, "order")
    r = count(relative_degree, "relative_degree")
    if r > n:
        raise ValueError(f"relative_degree must be in 1..order={n} (deg N = order - "
                         f"relative_degree >= 0); got {r}")
    n_par = n + (n - r + 1) + int(fit_delay)
    if n_points < n_par:
        raise ValueError(
            f"order={n} cannot be fitted to {n_points} points: with relative_degree={r}"
            f"{' and the delay estimated' if fit_delay else ''} the model has {n_par} real "
            f"parameters, and at least as many points are needed (each gives two equations, "
            f"so half of them are left to average the noise); lower order or add points")
    return n, r


def fit_plant(data: ct.FrequencyResponseData, order: int, *, delay: float | None = None,
              omega_range: tuple[float, float] | None = None, relative_degree: int = 1
              ) -> PlantFit:
    """Fit ``G(s) = e^{-s tau} N(s)/D(s)``, stable and strictly proper, to measured data.

    The delay is estimated when not given (:func:`estimate_delay`, then refined
    on the fit error), the poles found by vector fitting, and the whole model
    polished on log-magnitude and phase (the module docstring gives each step).
    A poor fit does not raise: its errors are in the :class:`PlantFit` fields.

    Parameters
    ----------
    data : control.FrequencyResponseData
        SISO measured response, checked as :func:`as_frd` (make it from arrays with
        :func:`as_frd`, from a file with :func:`load_frf`). The phase must be
        resolved: less than 180 deg between neighbouring points.
    order : int
        Number of poles ``deg D``, >= 1.
    delay : float, optional
        The delay ``tau`` [s], >= 0; estimated when None.
    omega_range : (float, float), optional
        Fit only the points in ``[low, high]`` [rad/s].
    relative_degree : int
        Least ``deg D - deg N``, in ``1..order`` (1: any strictly proper model; a
        plant known to roll off faster, e.g. a collocated modal plant with a lag,
        relative degree 3, is better fitted with its own).

    Returns
    -------
    PlantFit
        The model (``plant``, a :class:`~resetlab.plant.DelayedPlant`), the delay
        and the errors on the fit grid.

    Raises
    ------
    TypeError
        If ``data`` is not a ``FrequencyResponseData``, or ``delay`` is not a real
        number.
    ValueError
        If ``data`` fails the checks of :func:`as_frd`; ``delay`` is negative or not
        finite; ``omega_range`` is not ``0 < low < high`` or keeps fewer than 2
        points; ``relative_degree`` is not in ``1..order``; or ``order`` is not an
        integer >= 1 or has more real parameters (``2 order - relative_degree + 1``,
        plus 1 for an estimated delay) than the grid has points.

    Notes
    -----
    With ``relative_degree`` below the plant's, the numerator's top coefficients
    come out near zero, and with noisy data they trade with the delay: the
    fitted response stays as accurate, but the delay alone is less well
    determined (for the conftest's stand-in with 2 % noise, 10-15 us off with
    ``relative_degree=1``, 0.2 us with its own, 3). Poles are kept at a damping
    ratio of at least 1e-4 and coefficients within ``e^{+-60}`` of the band's
    scale. A fit of seventh order to 400 points takes a fraction of a second.

    Examples
    --------
    A resonance at 100 rad/s with a 2 ms delay, recovered from its exact response:

    >>> import numpy as np
    >>> from resetlab.frf import as_frd, fit_plant
    >>> w = np.geomspace(10.0, 1000.0, 200)
    >>> g = np.exp(-2e-3j * w) * 1e4 / ((1j * w) ** 2 + 10.0 * (1j * w) + 1e4)
    >>> fit = fit_plant(as_frd(w, g), order=2, relative_degree=2)
    >>> round(fit.delay * 1e3, 9), fit.error_db_max < 1e-9, fit.error_deg_max < 1e-9
    (2.0, True, True)
    >>> fit.plant.system.nstates, float(fit.plant.system.D[0, 0])
    (2, 0.0)
    """
    w, h = _band(data, omega_range)
    if delay is not None:
        tau = finite_scalar(delay, "delay")
        if tau < 0:
            raise ValueError(f"delay must be >= 0 [s] (or None to estimate it); got {tau!r}")
    n, r = _check_order(order, relative_degree, w.size, delay is None)
    scale = float(np.sqrt(w[0] * w[-1]))
    s = 1j * w / scale  # s / omega_0, for conditioning
    if delay is None:
        tau0 = estimate_delay(data, omega_range=omega_range)
        tau_s = _refine_delay(s, h, n, r, tau0 * scale)
    else:
        tau_s = tau * scale
    poles, coef, _ = _vector_fit(s, h * np.exp(s * tau_s), n, r)
    x0 = _rational_start(poles, coef, n, r)
    if delay is None:
        x = _polish(s, h, np.append(x0, tau_s), n, None)
        if x[-1] < 0:  # no negative delay: polished again with none
            x = np.append(_polish(s, h, x[:-1], n, 0.0), 0.0)
        tau_s, x = float(x[-1]), x[:-1]
    else:
        x = _polish(s, h, x0, n, tau_s)
    plant = DelayedPlant(_cascade(x[:n], x[n:], n, scale), tau_s / scale)
    return _fit_report(plant, n, r, w, h)
