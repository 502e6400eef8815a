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
    """A magnitude/phase figure with a shared log Hz axis.

    Parameters
    ----------
    title : str, optional
        Title above the magnitude axes (none if empty or None).
    figsize : tuple of float
        Figure size (width, height) [in].

    Returns
    -------
    fig : matplotlib.figure.Figure
        The new figure.
    axes : tuple of matplotlib.axes.Axes
        ``(ax_mag, ax_phase)``: magnitude [dB] above phase [deg], over frequency [Hz].
    """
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
    """A single axes with a Hz axis (log by default).

    Parameters
    ----------
    title : str, optional
        Title of the axes (none if empty or None).
    ylabel : str
        Label of the vertical axis.
    figsize : tuple of float
        Figure size (width, height) [in].
    xlog : bool
        Logarithmic frequency axis if True, linear otherwise.

    Returns
    -------
    fig : matplotlib.figure.Figure
        The new figure.
    ax : matplotlib.axes.Axes
        Its axes, frequency [Hz] horizontal.
    """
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

    Parameters
    ----------
    matrix : array_like
        The values, shape ``(len(row_labels), len(col_labels))``.
    row_labels : sequence of str
        Tick labels of the rows, top to bottom.
    col_labels : sequence of str
        Tick labels of the columns, left to right.
    title : str, optional
        Title of the axes.
    xlabel : str, optional
        Label of the horizontal axis.
    colorbar_label : str, optional
        Label of the colour bar.
    cmap : str
        Matplotlib colour map name.
    vmin, vmax : float, optional
        Limits of the colour scale (values beyond are clipped to the end colours; symmetric
        limits suit a diverging ``cmap`` such as the default).
    figsize : tuple of float
        Figure size (width, height) [in].
    col_fontsize : float
        Font size of the column labels [pt].
    col_rotation : float
        Rotation of the column labels [deg].

    Returns
    -------
    fig : matplotlib.figure.Figure
        The new figure.
    ax : matplotlib.axes.Axes
        Its axes; the image is ``ax.images[0]``.

    Raises
    ------
    ValueError
        If ``matrix`` is not 2-D with one row per row label and one column per column label.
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
    """Add one complex response to Bode axes (Hz axis, dB, deg).

    Parameters
    ----------
    axes : tuple of matplotlib.axes.Axes
        ``(ax_mag, ax_phase)``, as :func:`bode_axes` returns them (``ax_phase`` unused
        when ``phase`` is False).
    f_hz : array_like
        Frequencies [Hz].
    response : array_like
        The complex response at ``f_hz``.
    unwrap : bool
        Unwrap the phase if True.
    phase : bool
        Draw the phase too if True.
    **style
        Line properties for :meth:`matplotlib.axes.Axes.plot` (``label`` only on the
        magnitude).
    """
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
    drawn as crosses, the others as open ``marker`` symbols. The phase is unwrapped.

    Parameters
    ----------
    axes : tuple of matplotlib.axes.Axes
        ``(ax_mag, ax_phase)`` (``ax_phase`` unused when ``phase`` is False).
    f_hz : array_like
        Frequencies of the points [Hz].
    response : array_like
        The measured complex response at ``f_hz``.
    flagged : array_like of bool, optional
        Points to draw as crosses (none if None).
    phase : bool
        Draw the phase too if True.
    marker : str
        Matplotlib marker of the unflagged points.
    **style
        Only ``color`` is used: the colour of both kinds of points.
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

    ``sigma_d = 100 %`` is marked (above it the trigger crosses zero more than twice per
    period).

    Parameters
    ----------
    f_hz : array_like
        Frequencies [Hz] the pseudo-sensitivities were computed on.
    pseudo : mapping of str to PseudoSensitivity
        Label -> :class:`~resetlab.loop.PseudoSensitivity` on ``f_hz`` (its
        ``resets_per_period``, ``sigma_t`` and ``sigma_d``).
    colours : sequence, optional
        One matplotlib colour per loop (``C0``, ``C1``, ... if None).
    figsize : tuple of float
        Figure size (width, height) [in].

    Returns
    -------
    fig : matplotlib.figure.Figure
        The new figure.
    axs : numpy.ndarray of matplotlib.axes.Axes
        The three axes, top to bottom.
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

    Parameters
    ----------
    f_hz : array_like
        Frequencies [Hz] the pseudo-sensitivities were computed on.
    pseudo : mapping of str to PseudoSensitivity
        Label -> :class:`~resetlab.loop.PseudoSensitivity` on ``f_hz``.
    measured : mapping of str to MeasuredResponse
        The same labels -> :class:`~resetlab.experiment.MeasuredResponse` (a label of
        ``pseudo`` missing here raises KeyError).
    colours : sequence, optional
        One matplotlib colour per loop (``C0``, ``C1``, ... if None).
    figsize : tuple of float
        Figure size (width, height) [in].

    Returns
    -------
    fig : matplotlib.figure.Figure
        The new figure.
    axs : numpy.ndarray of matplotlib.axes.Axes
        The two axes, top to bottom.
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
    """Shade a frequency band (the paper's light-blue regions).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes to shade.
    f_lo_hz, f_hi_hz : float
        Edges of the band [Hz].
    **kw
        Properties for :meth:`matplotlib.axes.Axes.axvspan` (``color`` defaults to
        :data:`LIGHT_BLUE`).
    """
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

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (laid out with ``tight_layout`` before saving).
    out_dir : str or pathlib.Path
        Output folder; the files go to its ``figures`` subfolder, created if missing.
    stem : str
        Prefix of the file names (the notebook's stem).
    name : str
        Name of the figure within the stem.
    formats : sequence of str
        Matplotlib format names, one file each.
    close : bool
        Close the figure after saving if True.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    folder = Path(out_dir) / "figures"
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    fig.tight_layout()
    # tight_layout leaves a do-nothing placeholder as the figure's layout engine, and
    # savefig draws a figure with any layout engine once more before it draws it to the
    # file: without the engine each format is one draw (the files are the same bytes).
    fig.set_layout_engine(None)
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
