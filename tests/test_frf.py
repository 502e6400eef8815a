"""resetlab.frf: the CSV format, as_frd's checks, and fitting delayed rational plants to data.

The fits are checked on plants whose exact response is known (a delayed second-order
mass-spring-damper and the conftest's collocated three-mode stand-in), from exact data
and from data with 2 % complex Gaussian noise, and the fitted plant is sampled as the
simulator samples it.
"""

import control as ct
import numpy as np
import pytest
from numpy.testing import assert_allclose

from resetlab.frf import PlantFit, as_frd, estimate_delay, fit_plant, load_frf, save_frf
from resetlab.plant import DelayedPlant
from resetlab.sim.discrete import _discrete_plant
from resetlab.units import hz_to_rad, mag_to_db, rad_to_deg

#: The grid of the fits: 10 Hz to 5 kHz, 400 log-spaced points [rad/s].
OMEGA = hz_to_rad(np.geomspace(10.0, 5000.0, 400))
#: Relative complex noise of the noisy data (2 %: |noise|/|G| has this RMS).
NOISE = 0.02


@pytest.fixture(scope="module")
def mass_spring() -> DelayedPlant:
    """1 kg on a spring (100 Hz) with a damper (zeta 0.05), position from force, 0.5 ms delay."""
    w_n = float(hz_to_rad(100.0))
    return DelayedPlant(ct.tf([1.0], [1.0, 2 * 0.05 * w_n, w_n**2]), 0.5e-3)


def _errors(fit_response, truth):
    """Largest |dB| and |deg| of fit_response/truth."""
    ratio = np.asarray(fit_response) / truth
    return np.abs(mag_to_db(ratio)).max(), np.abs(rad_to_deg(np.angle(ratio))).max()


# -- the file format --------------------------------------------------------------------------
@pytest.mark.parametrize("magnitude", ["abs", "db"])
def test_save_load_round_trip(tmp_path, stand_in_plant, magnitude):
    frd = as_frd(OMEGA, stand_in_plant.frequency_response(OMEGA))
    path = save_frf(frd, tmp_path / "sub" / "stage.csv", magnitude=magnitude,
                    comment="stand-in plant\nexact response")
    text = path.read_text().splitlines()
    assert text[:3] == ["# stand-in plant", "# exact response",
                        f"f_hz,{'magnitude' if magnitude == 'abs' else 'magnitude_db'},phase_deg"]
    back = load_frf(path, magnitude=magnitude)
    # rounding of the Hz/deg/dB conversions only (repr is exact for the stored floats)
    assert_allclose(back.omega, frd.omega, rtol=1e-15, atol=0)
    assert_allclose(back.frdata, frd.frdata, rtol=1e-13, atol=0)


def test_load_reads_any_column_order_and_skips_comments(tmp_path):
    path = tmp_path / "g.csv"
    path.write_text("# measured\n\nphase_deg, f_hz ,magnitude_db\n-90,10,6.0205999132796\n"
                    "# a note between rows\n-180,20,0\n\n")
    g = load_frf(path, magnitude="db")
    assert_allclose(g.omega, hz_to_rad([10.0, 20.0]), rtol=1e-15)
    assert_allclose(g.frdata.reshape(-1), [-2j, -1.0], rtol=1e-12, atol=1e-12)


BAD_CSV = {
    # name: (file text, what the message must say)
    "single point": ("f_hz,magnitude,phase_deg\n10,1,0\n", "1 data row(s); at least 2"),
    "no rows": ("f_hz,magnitude,phase_deg\n", "0 data row(s)"),
    "unsorted": ("f_hz,magnitude,phase_deg\n10,1,0\n30,1,0\n20,1,0\n",
                 "line 4, column 1 ('f_hz'): frequency 20.0 Hz is below 30.0 Hz of line 3"),
    "duplicate": ("f_hz,magnitude,phase_deg\n10,1,0\n20,1,0\n20,1,0\n",
                  "line 4, column 1 ('f_hz'): frequency 20.0 Hz repeats 20.0 Hz of line 3"),
    "negative frequency": ("f_hz,magnitude,phase_deg\n-10,1,0\n20,1,0\n",
                           "line 2, column 1 ('f_hz'): frequency -10.0 Hz must be > 0"),
    "zero frequency": ("f_hz,magnitude,phase_deg\n0,1,0\n20,1,0\n", "frequency 0.0 Hz must be > 0"),
    "missing column": ("f_hz,magnitude\n10,1\n20,1\n",
                       "line 1 (the header): no column 'phase_deg'"),
    "unknown column": ("f_hz,gain,phase_deg\n10,1,0\n20,1,0\n",
                       "line 1, column 2: unknown column 'gain'"),
    "other magnitude column": ("f_hz,magnitude_db,phase_deg\n10,1,0\n20,1,0\n",
                               "unknown column 'magnitude_db' (for it pass magnitude='db')"),
    "repeated column": ("f_hz,magnitude,f_hz\n10,1,10\n20,1,20\n",
                        "column 3: column 'f_hz' appears twice"),
    "non-numeric cell": ("f_hz,magnitude,phase_deg\n10,1,0\n20,abc,0\n",
                         "line 3, column 2 ('magnitude'): 'abc' is not a finite number"),
    "nan cell": ("f_hz,magnitude,phase_deg\n10,1,0\n20,1,nan\n",
                 "line 3, column 3 ('phase_deg'): 'nan' is not a finite number"),
    "empty cell": ("f_hz,magnitude,phase_deg\n10,1,0\n20,,0\n", "column 2 ('magnitude'): ''"),
    "short row": ("f_hz,magnitude,phase_deg\n10,1,0\n20,1\n",
                  "line 3: 2 cells, but the header names 3 columns"),
    "zero magnitude": ("f_hz,magnitude,phase_deg\n10,1,0\n20,0,0\n",
                       "line 3, column 2 ('magnitude'): 0.0 must be > 0"),
    "no header": ("# only a comment\n\n", "no header line"),
}


@pytest.mark.parametrize("name", sorted(BAD_CSV))
def test_bad_csv_is_refused_naming_file_line_and_column(tmp_path, name):
    text, message = BAD_CSV[name]
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        load_frf(path)
    assert message in str(info.value)
    assert str(path) in str(info.value)


def test_load_drops_a_byte_order_mark(tmp_path):
    path = tmp_path / "excel.csv"
    path.write_bytes(b"\xef\xbb\xbff_hz,magnitude,phase_deg\r\n10,1,0\r\n20,1,0\r\n")
    assert_allclose(load_frf(path).omega, hz_to_rad([10.0, 20.0]), rtol=1e-15)


def test_load_names_the_file_when_a_db_magnitude_underflows(tmp_path):
    path = tmp_path / "g.csv"
    path.write_text("f_hz,magnitude_db,phase_deg\n10,0,0\n20,-7000,0\n")
    with pytest.raises(ValueError, match=r"g.csv: response must be finite and non-zero.*"
                                         r"response\[1\] = 0j \(response\[i\] is data row i\)"):
        load_frf(path, magnitude="db")


def test_load_refuses_a_missing_file_and_a_bad_magnitude_option(tmp_path):
    with pytest.raises(FileNotFoundError, match="no frequency-response data at"):
        load_frf(tmp_path / "absent.csv")
    (tmp_path / "g.csv").write_text("f_hz,magnitude,phase_deg\n10,1,0\n20,1,0\n")
    with pytest.raises(ValueError, match="magnitude must be 'abs' or 'db'; got 'lin'"):
        load_frf(tmp_path / "g.csv", magnitude="lin")


def test_save_refuses_what_is_not_siso_frequency_response_data(tmp_path):
    with pytest.raises(TypeError, match="frd must be a control.FrequencyResponseData"):
        save_frf(ct.tf([1], [1, 1]), tmp_path / "g.csv")
    unsorted = ct.frd(np.array([1.0, 2.0, 3.0]), np.array([1.0, 3.0, 2.0]))
    with pytest.raises(ValueError, match=r"frd: omega must be strictly increasing.*omega\[2\]"):
        save_frf(unsorted, tmp_path / "g.csv")
    good = as_frd([1.0, 2.0], [1.0, 1.0])
    with pytest.raises(TypeError, match="comment must be a str or None; got 3"):
        save_frf(good, tmp_path / "g.csv", comment=3)
    with pytest.raises(ValueError, match="magnitude must be 'abs' or 'db'"):
        save_frf(good, tmp_path / "g.csv", magnitude="log")


# -- as_frd -----------------------------------------------------------------------------------
AS_FRD_BAD = {
    # name: (omega, response, exception, message)
    "single point": ([1.0], [1.0], ValueError, "at least 2 frequencies"),
    "unsorted": ([1.0, 3.0, 2.0], [1, 1, 1], ValueError, r"omega\[2\] = 2.0 is below omega\[1\]"),
    "duplicate": ([1.0, 2.0, 2.0], [1, 1, 1], ValueError, r"omega\[2\] = 2.0 repeats omega\[1\]"),
    "negative": ([-1.0, 2.0], [1, 1], ValueError, "finite and > 0"),
    "not finite": ([1.0, np.inf], [1, 1], ValueError, "finite and > 0"),
    "2-D": ([[1.0, 2.0]], [[1, 1]], ValueError, "1-D array"),
    "text": ("abc", [1], TypeError, "omega must be real numbers"),
    "size": ([1.0, 2.0], [1, 1, 1], ValueError, "response must have omega's 2 points"),
    "zero response": ([1.0, 2.0], [1, 0], ValueError, r"response\[1\] = 0j"),
    "nan response": ([1.0, 2.0], [np.nan, 1], ValueError, "finite and non-zero"),
}


@pytest.mark.parametrize("name", sorted(AS_FRD_BAD))
def test_as_frd_refuses_what_control_frd_accepts(name):
    omega, response, exc, message = AS_FRD_BAD[name]
    with pytest.raises(exc, match=message):
        as_frd(omega, response)


def test_as_frd_keeps_the_points_as_given():
    g = as_frd(OMEGA, 1.0 / (1j * OMEGA + 1.0))
    assert isinstance(g, ct.FrequencyResponseData)
    assert_allclose(g.omega, OMEGA, rtol=0, atol=0)
    assert_allclose(g.frdata.reshape(-1), 1.0 / (1j * OMEGA + 1.0), rtol=0, atol=0)


# -- the delay estimate -----------------------------------------------------------------------
def test_estimate_delay_sees_no_delay_in_a_minimum_phase_plant(rational_plant):
    data = as_frd(OMEGA, rational_plant.frequency_response(OMEGA))
    # the minimum phase from Bode's relation on a finite band: a few us of bias at the edges
    assert estimate_delay(data) < 5e-6


def test_estimate_delay_of_the_stand_in_is_a_good_start(stand_in_plant):
    data = as_frd(OMEGA, stand_in_plant.frequency_response(OMEGA))
    # a starting point for fit_plant's refinement: within 10 % (measured: 144.5 us for 150 us)
    assert_allclose(estimate_delay(data), 150e-6, rtol=0.1)


# -- fits of exact data -----------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("relative_degree", [1, 2])
def test_fit_recovers_a_delayed_mass_spring_damper(mass_spring, relative_degree):
    h = mass_spring.frequency_response(OMEGA)
    fit = fit_plant(as_frd(OMEGA, h), 2, relative_degree=relative_degree)
    assert isinstance(fit, PlantFit) and isinstance(fit.plant, DelayedPlant)
    # exact data, a model of the right structure: the delay to 1 ns (measured: < 1e-13 s),
    # the response to rounding-level errors (measured: 1e-14 dB, 2e-13 deg)
    assert abs(fit.delay - 0.5e-3) < 1e-9
    assert fit.error_db_max < 1e-9 and fit.error_deg_max < 1e-8
    assert fit.relative_error_max < 1e-10
    assert_allclose(np.sort_complex(ct.poles(fit.plant.system)),
                    np.sort_complex(ct.poles(mass_spring.system)), rtol=1e-8)


@pytest.mark.parametrize("relative_degree, delay_tol, db_tol, deg_tol", [
    # its own relative degree (3: modal sum 2, lag 1): exact to rounding (measured: delay
    # 1e-15 s, 3e-14 dB, 4e-13 deg)
    (3, 1e-9, 1e-9, 1e-8),
    # relative degree 1: two free numerator coefficients nearly trade with the delay
    # (measured: 1.1 ns, 8e-12 dB, 5e-11 deg)
    (1, 1e-8, 1e-7, 1e-6),
])
@pytest.mark.slow
def test_fit_recovers_the_stand_in_plant(stand_in_plant, relative_degree, delay_tol, db_tol,
                                         deg_tol):
    h = stand_in_plant.frequency_response(OMEGA)
    fit = fit_plant(as_frd(OMEGA, h), 7, relative_degree=relative_degree)
    assert abs(fit.delay - 150e-6) < delay_tol
    assert fit.error_db_max < db_tol and fit.error_deg_max < deg_tol
    # the reported errors are those of the delivered model against the data
    db, deg = _errors(fit.response(), h)
    assert_allclose([db, deg], [fit.error_db_max, fit.error_deg_max], rtol=1e-6, atol=1e-15)
    true_poles = np.sort_complex(ct.poles(stand_in_plant.undelayed()))
    assert_allclose(np.sort_complex(ct.poles(fit.plant.system)), true_poles, rtol=1e-7)


def test_fit_with_a_given_delay_keeps_it(stand_in_plant):
    h = stand_in_plant.frequency_response(OMEGA)
    fit = fit_plant(as_frd(OMEGA, h), 7, delay=150e-6, relative_degree=3)
    assert fit.delay == 150e-6 and fit.plant.delay == 150e-6
    assert fit.error_db_max < 1e-9 and fit.error_deg_max < 1e-8


@pytest.mark.slow
def test_fit_on_a_band_uses_only_its_points(stand_in_plant):
    h = stand_in_plant.frequency_response(OMEGA)
    band = (hz_to_rad(20.0), hz_to_rad(4000.0))
    fit = fit_plant(as_frd(OMEGA, h), 7, relative_degree=3, omega_range=band)
    assert fit.omega[0] >= band[0] and fit.omega[-1] <= band[1]
    assert fit.omega.size == np.count_nonzero((OMEGA >= band[0]) & (OMEGA <= band[1]))
    assert_allclose(fit.measured, h[(OMEGA >= band[0]) & (OMEGA <= band[1])], rtol=0, atol=0)
    assert abs(fit.delay - 150e-6) < 1e-9
    # outside the band it still is the plant (exact structure)
    assert max(_errors(fit.response(OMEGA), h)) < 1e-6


# -- fits of noisy data -----------------------------------------------------------------------
@pytest.fixture(scope="module")
def noisy_fit(stand_in_plant):
    rng = np.random.default_rng(20261213)
    h = stand_in_plant.frequency_response(OMEGA)
    noise = NOISE * (rng.standard_normal(OMEGA.size) + 1j * rng.standard_normal(OMEGA.size))
    data = as_frd(OMEGA, h * (1.0 + noise / np.sqrt(2)))
    return fit_plant(data, 7, relative_degree=3), h


@pytest.mark.slow
def test_noisy_fit_reports_the_noise_level(noisy_fit):
    fit, _ = noisy_fit
    # log(1 + eps) ~ eps: log-magnitude and phase errors each have RMS NOISE/sqrt(2)
    # (0.123 dB, 0.81 deg; the 15 fitted parameters take 15 of the 800 equations' share,
    # 1 %). 15 % tolerance: 4 standard deviations of an RMS over 400 points (3.5 %).
    assert_allclose(fit.error_db_rms, float(mag_to_db(np.e)) * NOISE / np.sqrt(2), rtol=0.15)
    assert_allclose(fit.error_deg_rms, float(rad_to_deg(NOISE / np.sqrt(2))), rtol=0.15)
    # the largest errors are those of the largest noise samples, about 3.5 RMS
    assert fit.error_db_max < 5 * float(mag_to_db(np.e)) * NOISE / np.sqrt(2)
    assert fit.relative_error_max < 5 * NOISE


def test_noisy_fit_is_close_to_the_true_plant(noisy_fit):
    fit, h = noisy_fit
    rel = np.abs(fit.response() / h - 1.0)
    # p = 15 parameters fitted to 2N = 800 equations take p/(2N) of the noise's variance
    # into the model: RMS |G_fit/G - 1| ~ NOISE sqrt(p/(2N)) = 0.27 % (measured 0.27 %)
    expected = NOISE * np.sqrt(15 / (2 * OMEGA.size))
    assert np.sqrt(np.mean(rel**2)) < 1.5 * expected
    # largest where few points pin a lightly damped mode down; still better than one
    # measured point's noise (measured 1.5 %, 0.13 dB, 0.56 deg)
    assert rel.max() < NOISE
    # delay: phase noise NOISE/sqrt(2) and sqrt(sum omega^2) give a standard deviation of
    # 0.08 us, ignoring the correlation with the poles, which widens it; measured 0.17 us
    # off (the tolerance, 1 us, is about 6 times that, still 0.7 % of the delay)
    assert abs(fit.delay - 150e-6) < 1e-6


@pytest.mark.slow
def test_a_measured_file_to_a_plant(tmp_path, stand_in_plant):
    """The path a lab takes: a CSV of the measurement, loaded and fitted."""
    data = as_frd(OMEGA, stand_in_plant.frequency_response(OMEGA))
    fit = fit_plant(load_frf(save_frf(data, tmp_path / "stage.csv")), 7, relative_degree=3)
    # the CSV's rounding (1e-16 relative) is all that separates it from the exact data
    assert abs(fit.delay - 150e-6) < 1e-9 and fit.error_db_max < 1e-8
    w = hz_to_rad(np.array([15.0, 700.0, 4500.0]))  # off the grid
    assert max(_errors(fit.response(w), stand_in_plant.frequency_response(w))) < 1e-7


# -- the fitted plant simulates ---------------------------------------------------------------
@pytest.mark.slow
def test_fitted_plant_is_strictly_proper_stable_state_space(stand_in_plant, mass_spring):
    for plant, order in ((stand_in_plant, 7), (mass_spring, 2)):
        fit = fit_plant(as_frd(OMEGA, plant.frequency_response(OMEGA)), order)
        system = fit.plant.system
        assert isinstance(system, ct.StateSpace) and system.nstates == order
        assert np.all(system.D == 0)
        assert np.all(ct.poles(system).real < 0)


@pytest.mark.slow
@pytest.mark.parametrize("which", ["stand_in", "mass_spring"])
def test_fitted_plant_sampled_as_the_simulator_does(request, which):
    plant = request.getfixturevalue("stand_in_plant" if which == "stand_in" else "mass_spring")
    order = 7 if which == "stand_in" else 2
    fit = fit_plant(as_frd(OMEGA, plant.frequency_response(OMEGA)), order)
    dt = 30e-6
    discrete = _discrete_plant(fit.plant, dt)
    assert_allclose(discrete.delay, fit.delay - dt / 2, rtol=1e-12)
    w = OMEGA[OMEGA <= hz_to_rad(3000.0)]
    db, deg = _errors(discrete.frequency_response(w), fit.response(w))
    # the hold does to the fit what it does to the plant (the fit is exact to 1e-10 dB)
    db_true, deg_true = _errors(_discrete_plant(plant, dt).frequency_response(w),
                                plant.frequency_response(w))
    assert_allclose([db, deg], [db_true, deg_true], rtol=0, atol=1e-6)
    if which == "stand_in":
        # sim/discrete.py's bounds for this plant at 30 us up to 3 kHz: 0.12 dB (the sinc
        # droop, 0.116 dB at 3 kHz) and 0.020 deg (aliasing; measured 0.0195 deg)
        assert db < 0.12 and deg < 0.020
    else:
        # a 1/s^2 roll-off aliases more than the stand-in's 1/s^3: 0.118 dB, 0.084 deg
        assert db < 0.12 and deg < 0.09


# -- what a fit cannot do, and bad input ------------------------------------------------------
@pytest.mark.slow
def test_a_poor_fit_is_reported_not_raised(stand_in_plant):
    fit = fit_plant(as_frd(OMEGA, stand_in_plant.frequency_response(OMEGA)), 1)
    assert fit.error_db_max > 10 and fit.error_deg_max > 30  # one pole for three modes
    assert np.isfinite([fit.error_db_rms, fit.error_deg_rms, fit.relative_error_max]).all()


@pytest.mark.slow
def test_an_unstable_plant_is_fitted_by_a_stable_model():
    unstable = DelayedPlant(ct.tf([1e4], [1.0, -50.0, 1e4]), 1e-4)
    fit = fit_plant(as_frd(OMEGA, unstable.frequency_response(OMEGA)), 2)
    assert np.all(ct.poles(fit.plant.system).real < 0)
    assert fit.error_db_max > 10  # and the error says it does not match


@pytest.mark.parametrize("kwargs, exc, message", [
    (dict(order=2, delay=-1e-4), ValueError, r"delay must be >= 0 \[s\].*got -0.0001"),
    (dict(order=2, delay=float("nan")), ValueError, "delay must be finite"),
    (dict(order=2, delay="1 ms"), TypeError, "delay must be a real number"),
    (dict(order=0), ValueError, "order must be an integer >= 1; got 0"),
    (dict(order=2.0), ValueError, "order must be an integer >= 1; got 2.0"),
    # 2 order - relative_degree + 1 real parameters, plus the delay when estimated
    (dict(order=5), ValueError, r"order=5 cannot be fitted to 10 points.*11 real parameters"),
    (dict(order=6, delay=0.0), ValueError, r"order=6 cannot be fitted to 10 points.*12 real"),
    (dict(order=2, relative_degree=3), ValueError, "relative_degree must be in 1..order=2"),
    (dict(order=2, relative_degree=0), ValueError, "relative_degree must be an integer >= 1"),
    (dict(order=2, omega_range=(100.0, 10.0)), ValueError, "0 < low < high"),
    (dict(order=2, omega_range=(1.0, 2.0)), ValueError, "keeps 0 of the data's points"),
    (dict(order=2, omega_range=5.0), ValueError, "omega_range must be"),
])
def test_fit_plant_refuses_bad_arguments(kwargs, exc, message):
    w = np.geomspace(10.0, 1000.0, 10)
    data = as_frd(w, 1e4 / ((1j * w) ** 2 + 10.0 * (1j * w) + 1e4))
    with pytest.raises(exc, match=message):
        fit_plant(data, **kwargs)


def test_as_many_points_as_parameters_is_enough():
    w = np.geomspace(10.0, 1000.0, 10)
    data = as_frd(w, 1e4 / ((1j * w) ** 2 + 10.0 * (1j * w) + 1e4))
    fit = fit_plant(data, 5, delay=0.0)  # 10 parameters, 10 points
    assert fit.order == 5 and fit.omega.size == 10


def test_fit_plant_takes_only_checked_frequency_response_data():
    w = np.geomspace(10.0, 1000.0, 50)
    g = 1.0 / (1j * w + 100.0)
    for data in ((w, g), g, ct.tf([1.0], [1.0, 100.0])):
        with pytest.raises(TypeError, match=r"data must be a control.FrequencyResponseData.*"
                                            r"as_frd\(omega, response\)"):
            fit_plant(data, 1)
    unsorted = ct.frd(g[::-1].copy(), np.concatenate([w[:1], w[:0:-1]]))  # control.frd accepts it
    with pytest.raises(ValueError, match="data: omega must be strictly increasing"):
        fit_plant(unsorted, 1)
    mimo = ct.frd(np.ones((2, 1, w.size), dtype=complex), w)
    with pytest.raises(ValueError, match="data must be SISO"):
        fit_plant(mimo, 1)
