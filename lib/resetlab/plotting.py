"""Generic figures: Bode axes in Hz/dB/deg, measured points, bands, heat maps, saving.

The only core module that imports matplotlib. It forces no backend and never
closes a figure it did not create and was not asked to close, but one: in a
Jupyter kernel, :func:`save_figure` shows the figure as the PNG it wrote and
closes it, which spares the inline backend drawing it once more. The paper
suite's figures, in the paper's colours, are in the suite's ``figures`` module.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import ArrayLike

from .units import mag_to_db, rad_to_deg

__all__ = ["bode_axes", "magnitude_axes", "heatmap", "plot_bode", "plot_measured",
           "reliability_figure", "prediction_figure", "save_figure", "shade_band", "LIGHT_BLUE"]

#: The light-blue shade of bands.
LIGHT_BLUE = (0.85, 0.92, 1.0)
#: Jupyter's inline backend, by matplotlib's name for it and by its module.
_INLINE_BACKENDS = ("inline", "module://matplotlib_inline.backend_inline")


def bode_axes(title: str | None = None, figsize=(6.4, 5.2)):
    """A magnitude/phase figure with a shared log Hz axis."""
    fig, (ax_m, ax_p) = plt.subplots(2, 1, sharex=True, figsize=figsize)
    ax_m.set_ylabel("Magnitude [dB]")
    ax_p.set_ylabel("Phase [deg]")
    ax_p.set_xlabel("Frequency [Hz]")
    for ax in (ax_m, ax_p):
        ax.set_xscale("log")
        ax.grid(True, which="both", alpha=0.3)
    if title:
        ax_m.set_title(title)
    fig.align_ylabels((ax_m, ax_p))
    return fig, (ax_m, ax_p)


def magnitude_axes(title: str | None = None, ylabel: str = "Magnitude [dB]",
                   figsize=(6.4, 3.4), xlog: bool = True):
    """A single axes with a Hz axis (log by default)."""
    fig, ax = plt.subplots(figsize=figsize)
    ax.set_xlabel("Frequency [Hz]")
    ax.set_ylabel(ylabel)
    if xlog:
        ax.set_xscale("log")
    ax.grid(True, which="both", alpha=0.3)
    if title:
        ax.set_title(title)
    return fig, ax


def heatmap(matrix: ArrayLike, row_labels: Sequence[str], col_labels: Sequence[str],
            title: str | None = None, xlabel: str | None = None, colorbar_label: str | None = None,
            cmap: str = "RdBu_r", vmin: float | None = None, vmax: float | None = None,
            figsize=(9.0, 4.2), col_fontsize: float = 7, col_rotation: float = 90):
    """A labelled heat map of a 2-D array (rows top to bottom), with a colour bar.

    Returns ``(fig, ax)``; the image is ``ax.images[0]``. ``vmin``/``vmax`` clip the
    colour scale (symmetric limits suit a diverging ``cmap`` such as the default).
    """
    m = np.asarray(matrix, dtype=float)
    if m.ndim != 2 or m.shape != (len(row_labels), len(col_labels)):
        raise ValueError(f"matrix must be 2-D with one row per row label and one column per "
                         f"column label ({len(row_labels)} x {len(col_labels)}); got shape "
                         f"{m.shape}")
    fig, ax = plt.subplots(figsize=figsize)
    im = ax.imshow(m, cmap=cmap, vmin=vmin, vmax=vmax, aspect="auto")
    ax.set_yticks(range(len(row_labels)), list(row_labels))
    ax.set_xticks(range(len(col_labels)), list(col_labels), rotation=col_rotation,
                  fontsize=col_fontsize)
    if xlabel:
        ax.set_xlabel(xlabel)
    if title:
        ax.set_title(title)
    fig.colorbar(im, ax=ax, label=colorbar_label)
    return fig, ax


def plot_bode(axes, f_hz: ArrayLike, response: ArrayLike, unwrap: bool = True,
              phase: bool = True, **style) -> None:
    """Add one complex response to Bode axes (Hz axis, dB, deg)."""
    ax_m, ax_p = axes
    h = np.asarray(response)
    ax_m.plot(f_hz, mag_to_db(h), **style)
    if phase:
        ph = np.unwrap(np.angle(h)) if unwrap else np.angle(h)
        style = {k: v for k, v in style.items() if k != "label"}
        ax_p.plot(f_hz, rad_to_deg(ph), **style)


def plot_measured(axes, f_hz: ArrayLike, response: ArrayLike, flagged: ArrayLike | None = None,
                  phase: bool = True, marker: str = "o", **style) -> None:
    """Add measured points of one complex response to Bode axes (markers, no line).

    Points where ``flagged`` is True (e.g. more than two resets per period) are
    drawn as crosses, the others as open ``marker`` symbols; ``axes`` is
    ``(ax_mag, ax_phase)`` (``ax_phase`` unused when ``phase`` is False). The
    phase is unwrapped.
    """
    ax_m, ax_p = axes
    f, h = np.asarray(f_hz), np.asarray(response)
    bad = np.zeros(f.shape, bool) if flagged is None else np.asarray(flagged, bool)
    colour = style.get("color")
    values = [(ax_m, mag_to_db(h))]
    if phase:
        values.append((ax_p, rad_to_deg(np.unwrap(np.angle(h)))))
    for ax, v in values:
        ax.plot(f[~bad], v[~bad], marker, linestyle="none", ms=2.5, mfc="none", color=colour)
        ax.plot(f[bad], v[bad], "x", ms=4, color=colour)


def _log_grid(axes) -> None:
    for ax in axes:
        ax.set_xscale("log")
        ax.grid(True, which="both", alpha=0.3)


def reliability_figure(f_hz: ArrayLike, pseudo: Mapping[str, object],
                       colours: Sequence | None = None, figsize=(6.4, 6.4)):
    """Resets per period, ``sigma_t`` and ``sigma_d`` [%] over frequency, one line per loop.

    ``pseudo`` maps a label to a :class:`~resetlab.loop.PseudoSensitivity` on ``f_hz``
    (its ``resets_per_period``, ``sigma_t`` and ``sigma_d``); ``sigma_d = 100 %`` is
    marked (above it the trigger crosses zero more than twice per period).
    """
    fig, axs = plt.subplots(3, 1, sharex=True, figsize=figsize)
    colours = colours or [f"C{i}" for i in range(len(pseudo))]
    for (label, p), colour in zip(pseudo.items(), colours, strict=False):
        axs[0].plot(f_hz, p.resets_per_period, color=colour, label=label)
        axs[1].plot(f_hz, 100 * np.asarray(p.sigma_t), color=colour)
        axs[2].plot(f_hz, 100 * np.asarray(p.sigma_d), color=colour)
    for ax, name in zip(axs, ("resets per period", "$\\sigma_t$ [%]", "$\\sigma_d$ [%]"),
                        strict=True):
        ax.set_ylabel(name)
    _log_grid(axs)
    axs[2].axhline(100, ls=":", color="0.6")
    axs[0].legend(fontsize=8)
    axs[2].set_xlabel("Frequency [Hz]")
    return fig, axs


def prediction_figure(f_hz: ArrayLike, pseudo: Mapping[str, object],
                      measured: Mapping[str, object], colours: Sequence | None = None,
                      figsize=(6.4, 5.6)):
    """Predicted (lines) against simulated (circles): ``|S_er,1|`` [dB] and resets per period.

    ``pseudo`` maps a label to a :class:`~resetlab.loop.PseudoSensitivity` on ``f_hz``,
    ``measured`` the same labels to a :class:`~resetlab.experiment.MeasuredResponse`.
    """
    fig, axs = plt.subplots(2, 1, sharex=True, figsize=figsize)
    colours = colours or [f"C{i}" for i in range(len(pseudo))]
    for (label, p), colour in zip(pseudo.items(), colours, strict=False):
        m = measured[label]
        f_m = np.asarray(m.omega) / (2 * np.pi)
        axs[0].plot(f_hz, mag_to_db(np.abs(p.S[0])), color=colour, lw=1, label=label)
        axs[0].plot(f_m, mag_to_db(np.abs(m.E1 / m.R1)), "o", mfc="none", color=colour)
        axs[1].plot(f_hz, p.resets_per_period, color=colour, lw=1)
        axs[1].plot(f_m, m.resets_per_period, "o", mfc="none", color=colour)
    axs[0].set_ylabel("$|S_{er,1}|$, $|E_1/R_1|$ [dB]")
    axs[1].set_ylabel("resets per period")
    _log_grid(axs)
    axs[0].legend(fontsize=7)
    axs[1].set_xlabel("Frequency [Hz]")
    return fig, axs


def shade_band(ax, f_lo_hz: float, f_hi_hz: float, **kw) -> None:
    """Shade a frequency band (the paper's light-blue regions)."""
    ax.axvspan(f_lo_hz, f_hi_hz, color=kw.pop("color", LIGHT_BLUE), zorder=0, **kw)


def save_figure(fig, out_dir: str | Path, stem: str, name: str,
                formats: Sequence[str] = ("png", "pdf"), close: bool = False) -> list[Path]:
    """Save ``fig`` as ``<out_dir>/figures/<stem>_<name>.<fmt>`` for each format.

    PNG at 150 dpi for screens, PDF (vector) for print. Each file is written to a
    temporary name and renamed, so an interrupted save leaves no half file. The figure
    stays open unless ``close`` is True, with one exception: under Jupyter's inline
    backend, with a PNG among ``formats``, the cell shows the PNG just written (at the
    figure's size on screen) and the figure is closed, as the backend would otherwise draw
    it once more, at the cost of a third save, only to show it.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    folder = Path(out_dir) / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    fig.tight_layout()
    for fmt in formats:
        p = folder / f"{stem}_{name}.{fmt}"
        tmp = p.with_name(f".{p.name}.tmp")
        meta = {"Software": None} if fmt == "png" else {"Creator": None, "Producer": None,
                                                        "CreationDate": None}
        fig.savefig(tmp, dpi=150, format=fmt, metadata=meta)
        tmp.replace(p)
        paths.append(p)
    png = [p for p in paths if p.suffix == ".png"]
    ipython = sys.modules.get("IPython.display")  # loaded by the inline backend
    if not close and png and ipython and matplotlib.get_backend() in _INLINE_BACKENDS:
        ipython.display(ipython.Image(data=png[0].read_bytes(), format="png",
                                      width=round(fig.get_figwidth() * fig.dpi)))
        close = True
    if close:
        plt.close(fig)
    return paths
