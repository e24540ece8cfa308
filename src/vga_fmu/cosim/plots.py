"""PNG plots of recorded variables (the scenario's ``plots`` section), with matplotlib's Agg backend.

Style (colours per car, legends outside the data, units on every axis, the below-floor
sentence) from :mod:`vga_fmu.plotstyle`. A panel shows (its ``show`` key, docs/scenarios.md):

* ``time`` (default): the series against time, optionally over a ``window: [t0, t1]``;
* ``psd``: their power spectral densities (Welch: Hann segments of about ``segment`` seconds,
  half overlapping), log-log up to ``fmax``;
* ``running_rms``: the RMS from ``from`` [s] up to each time (its value one sample before the
  stop time is the summary's ``rms`` metric from the same time, which averages over [from, stop));
* ``running_wk_rms``: the same of the ISO 2631-1 Wk-weighted signal
  (:func:`vga_fmu.vehicle.comfort.weight`; that value is the ``rms_wk`` metric);
* ``bars: delta | last``: one bar per series.

``yscale: symlog``: logarithmic beyond 1 % of the largest |value|, linear within (short peaks
and a low holding level both readable).

``yscale: clipped``: linear, the limits from the 0.5 % and 99.5 % points of the data (short
start-up peaks do not set the scale; the title says how far they reach).

``floor``: when no series exceeds it (in the panel's unit), the panel is not drawn: a line under
the figure says ``no <quantity> (< floor unit)``, instead of a panel of numerical noise.

A y label whose unit is a multiple of the variable's (``roll [mrad]`` of a variable in rad,
``[deg]``, ``[mm]``, ``[kW]``, ``[kJ]``, ``[kN]``) scales the series to it. Series that coincide
(within 1 % of the panel's range) get markers at staggered points, so that none hides another.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import plotstyle as S


#: (variable unit, axis unit) -> factor: a y label in the axis unit scales the series
SCALES = {("rad", "mrad"): 1e3, ("rad", "deg"): 180.0 / np.pi, ("m", "mm"): 1e3, ("W", "kW"): 1e-3,
          ("J", "kJ"): 1e-3, ("N", "kN"): 1e-3, ("rad/s", "deg/s"): 180.0 / np.pi}
MARKERS = ("o", "s", "^", "D", "v", "P")


def _label(scenario, ref: str) -> str:
    cn, vn = ref.split(".", 1)
    unit = scenario.components[cn].interface.variables[vn].unit
    return f"{ref} [{unit}]" if unit else ref


def _unit(scenario, ref: str) -> str | None:
    cn, vn = ref.split(".", 1)
    return scenario.components[cn].interface.variables[vn].unit or None


def welch_psd(x, dt: float, segment: float = 2.0):
    """One-sided power spectral density of ``x`` sampled every ``dt`` [s] (Welch's method).

    Hann-windowed segments of ``2**k`` samples nearest ``segment`` seconds, half overlapping,
    mean removed per segment; scaled so that ``sum(psd) * df`` is the variance of ``x``.

    Returns
    -------
    f : ndarray [Hz], psd : ndarray [unit^2/Hz]
    """
    x = np.asarray(x, dtype=float)
    n = int(2 ** round(np.log2(max(8.0, segment / dt))))
    n = min(n, int(2 ** np.floor(np.log2(max(8, x.size)))))
    w = np.hanning(n)
    scale = 1.0 / (np.sum(w * w) / dt)
    acc, k = np.zeros(n // 2 + 1), 0
    for s in range(0, x.size - n + 1, n // 2):
        seg = x[s:s + n]
        X = np.fft.rfft((seg - seg.mean()) * w)
        acc += (np.abs(X) ** 2) * scale
        k += 1
    psd = acc / max(k, 1)
    psd[1:-1] *= 2.0  # one-sided
    return np.fft.rfftfreq(n, dt), psd


def running_rms(x, t, start: float = 0.0):
    """RMS of ``x`` over [start, t] for each sample time t >= start (the rectangle rule of the metrics)."""
    i0 = int(np.searchsorted(t, start - 1e-12))
    y = np.asarray(x, dtype=float)[i0:]
    return t[i0:], np.sqrt(np.cumsum(y * y) / np.arange(1, y.size + 1))


def _panel_series(scenario, data, panel):
    """(x, [y per series], xlabel, ylabel, what-it-shows) of a non-bar panel, transformed as its
    ``show`` asks."""
    t = data["time"]
    show = panel.get("show") or "time"
    ys = panel["y"]
    unit = _unit(scenario, ys[0])
    base = panel["ylabel"] or (_label(scenario, ys[0]) if len(ys) == 1 else ys[0])
    what, u = S.split_label(base)
    u = u or unit
    if show == "psd":
        dt = float(t[1] - t[0])
        t0 = float(panel.get("from") or 0.0)
        i0 = int(np.searchsorted(t, t0 - 1e-12))
        curves = [welch_psd(data[y][i0:], dt, float(panel.get("segment") or 4.0)) for y in ys]
        f = curves[0][0]
        fmax = float(panel.get("fmax") or min(f[-1], 50.0))
        keep = (f > 0) & (f <= fmax)
        return (f[keep], [c[1][keep] for c in curves], "frequency [Hz]",
                f"PSD of {what} [({u})²/Hz]" if u else f"PSD of {what} [1/Hz]",
                f"PSD over {t0:g}-{float(t[-1]):g} s")
    if show in ("running_rms", "running_wk_rms"):
        t0 = float(panel.get("from") or 0.0)
        k = SCALES.get((unit, u), 1.0)  # an RMS (of a linear filter's output) scales as its signal
        out = []
        for y in ys:
            x = k * data[y]
            if show == "running_wk_rms":
                from ..vehicle.comfort import weight

                x = weight(x, float(t[1] - t[0]))
            tt, r = running_rms(x, t, t0)
            out.append(r)
        kind = "ISO 2631-1 Wk-weighted RMS" if show == "running_wk_rms" else "RMS"
        return (tt, out, "time [s] (the end of the averaging window)",
                f"{'Wk RMS' if show == 'running_wk_rms' else 'RMS'} of {what}" + (f" [{u}]" if u else ""),
                f"running {kind} from {t0:g} s")
    k = SCALES.get((unit, u), 1.0) if show == "time" else 1.0
    sel = slice(None)
    if panel.get("window"):
        a, b = panel["window"]
        sel = (t >= a - 1e-12) & (t <= b + 1e-12)
    title = f"{panel['window'][0]:g}-{panel['window'][1]:g} s" if panel.get("window") else ""
    return (t[sel], [k * data[y][sel] for y in ys], "time [s]",
            base if u is None or "[" in base else f"{base} [{u}]", title)


def _bars(scenario, ax, data, panel) -> None:
    vals = [float(data[y][-1] - (data[y][0] if panel["bars"] == "delta" else 0.0)) for y in panel["y"]]
    names = panel["labels"] or panel["y"]
    colours = [S.series_colour(n, y, i) for i, (n, y) in enumerate(zip(names, panel["y"]))]
    bars = ax.bar(range(len(vals)), vals, color=colours)
    ax.bar_label(bars, labels=[S.number_text(v) for v in vals], fontsize="small")
    ax.set_xticks(range(len(vals)), names, rotation=30, ha="right", fontsize="small")
    what = "change over the run" if panel["bars"] == "delta" else "last value"
    ax.set_ylabel(panel["ylabel"] or _label(scenario, panel["y"][0]))
    ax.set_title(panel["title"] or what, fontsize="medium")
    ax.grid(True, axis="y", alpha=0.3)


def coinciding_series(series) -> set[int]:
    """Indices of the series that lie within 1 % of the panel's range of another series."""
    finite = [np.asarray(v, dtype=float) for v in series]
    lo = min((float(np.nanmin(v)) for v in finite if v.size), default=0.0)
    hi = max((float(np.nanmax(v)) for v in finite if v.size), default=0.0)
    tol = 0.01 * (hi - lo) if hi > lo else 0.0
    out = set()
    for i in range(len(finite)):
        for j in range(i + 1, len(finite)):
            a, b = finite[i], finite[j]
            if a.shape == b.shape and a.size and float(np.nanmax(np.abs(a - b))) <= tol:
                out |= {i, j}
    return out


def _clip(ax, series, x, unit: str = "") -> str:
    """Linear limits from the 0.5 % and 99.5 % points of all series; the title text for the peaks (their
    values with ``unit``, the times in s)."""
    allv = np.concatenate([np.asarray(v, dtype=float) for v in series if len(v)])
    lo, hi = np.nanpercentile(allv, [0.5, 99.5])
    pad = 0.15 * (hi - lo if hi > lo else max(abs(hi), 1.0))
    lo, hi = lo - pad, hi + pad
    ax.set_ylim(lo, hi)
    top, bot = float(np.nanmax(allv)), float(np.nanmin(allv))
    if top <= hi and bot >= lo:
        return ""
    parts = []
    if top > hi:
        i = int(np.nanargmax(np.max(np.vstack([np.asarray(v, float) for v in series]), axis=0)))
        parts.append(f"up to {S.number_text(top)}{unit} at {float(x[i]):.3g} s")
    if bot < lo:
        i = int(np.nanargmin(np.min(np.vstack([np.asarray(v, float) for v in series]), axis=0)))
        parts.append(f"down to {S.number_text(bot)}{unit} at {float(x[i]):.3g} s")
    return "short peaks off scale: " + ", ".join(parts)


def _plain_ticks(ax) -> None:
    """Tick labels of a symlog axis as plain numbers (100, 10, 0, -10), not powers."""
    from matplotlib.ticker import FuncFormatter

    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))


def write_plots(scenario, data, out_dir: Path) -> list[Path]:
    """Write every plot of ``scenario`` into ``out_dir``; return the files."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    files = []
    for plot in scenario.plots:
        # panels under their floor are not drawn: each gives a line under the figure instead
        panels, notes, drawn = [], [], {}
        for panel in plot.panels:
            if panel.get("bars"):
                panels.append(panel)
                continue
            got = _panel_series(scenario, data, panel)
            floor = panel.get("floor")
            if floor is not None and S.below_floor(got[1], float(floor)):
                peak = max(float(np.nanmax(np.abs(v))) if np.size(v) else 0.0 for v in got[1])
                notes.append(S.below_floor_text(got[3], float(floor), peak))
                continue
            panels.append(panel)
            drawn[id(panel)] = got
        if not panels:  # nothing above its floor: one panel says so
            panels, notes = plot.panels[:1], []
        n = len(panels)
        cols = min(n, getattr(plot, "columns", None) or n)
        rows = -(-n // cols)
        fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols if n > 1 else 6.4, 3.4 * rows), squeeze=False)
        for ax in axes.flat[n:]:
            ax.set_visible(False)
        label_sets = set()
        for ax, panel in zip(axes.flat, panels):
            if panel.get("bars") == "energy_split":  # stacked audit terms over the run, one bar per label
                from ..energy import plot_splits, split

                groups: dict = {}
                for i, y in enumerate(panel["y"]):
                    groups.setdefault(panel["labels"][i] if panel["labels"] else y, []).append(y.split(".", 1)[0])
                plot_splits(ax, {lb: split(data, comps) for lb, comps in groups.items()})
                if panel["title"]:
                    ax.set_title(panel["title"], fontsize="medium")
                continue
            if panel.get("bars"):
                _bars(scenario, ax, data, panel)
                continue
            x, series, xlabel, ylabel, shows = drawn.get(id(panel)) or _panel_series(scenario, data, panel)
            labels = panel["labels"] or panel["y"]
            by_corner = len({S.car_of(lb, y) for lb, y in zip(labels, panel["y"])}) == 1 and \
                all(S.corner_of(lb, y) for lb, y in zip(labels, panel["y"]))
            floor = panel.get("floor")
            clipped = ""
            if id(panel) not in drawn and floor is not None:
                peak = max(float(np.nanmax(np.abs(s))) if np.size(s) else 0.0 for s in series)
                S.say_below_floor(ax, ylabel, float(floor), peak)
                if len(x):
                    ax.set_xlim(x[0], x[-1])
            else:
                same = coinciding_series(series)
                every = max(1, len(x) // 14)
                for i, (y, s, lb) in enumerate(zip(panel["y"], series, labels)):
                    mark = {}
                    if i in same:  # staggered markers: each of the coinciding curves stays visible
                        mark = dict(marker=MARKERS[i % len(MARKERS)], markevery=(i * every // max(len(series), 1),
                                                                                 every),
                                    ms=4.5, fillstyle="none", mew=1.0)
                    ax.plot(x, s, S.series_linestyle(lb, y, i, by_corner=by_corner), lw=1.1,
                            color=S.series_colour(lb, y, i, by_corner=by_corner), label=lb, **mark)
                if (panel.get("show") or "time") == "psd":
                    ax.set_xscale("log")
                    ax.set_yscale("log")
                    ax.grid(True, which="both", alpha=0.3)
                else:
                    ax.grid(True, alpha=0.3)
                if panel.get("yscale") == "symlog":  # short peaks and a low level both readable
                    peak = max(float(np.nanmax(np.abs(s))) for s in series if len(s))
                    ax.set_yscale("symlog", linthresh=max(peak / 100.0, 1e-300))
                    _plain_ticks(ax)
                elif panel.get("yscale") == "clipped":
                    unit = S.split_label(ylabel)[1]
                    clipped = _clip(ax, series, x, f" {unit}" if unit else "")
                if (panel.get("show") or "").startswith("running"):
                    # from zero, so that the ratio of the curves reads true; the first tenth of the
                    # window (an average over few samples) does not set the scale
                    top = max(float(np.nanmax(s[len(s) // 10:])) for s in series if len(s))
                    ax.set_ylim(0.0, 1.1 * top)
                if len(x):
                    ax.set_xlim(x[0], x[-1])
                label_sets.add(tuple(labels))
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            title = ", ".join(x for x in (panel["title"], shows) if x)
            title = "\n".join(x for x in (title, clipped) if x)
            if title:
                ax.set_title(title, fontsize="medium")
        # legends outside the data: one under the figure when every time/spectrum panel shows the
        # same several series, else one under each panel with several
        multi = [ls for ls in label_sets if len(ls) > 1]
        shared = n > 1 and len(set(multi)) == 1 and all(set(ls) <= set(multi[0]) for ls in label_sets)
        if not shared:
            for ax in axes.flat[:n]:
                if len([ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]) > 1:
                    S.legend_below(ax)
        if plot.title:
            fig.suptitle(plot.title)
        fig.tight_layout()
        if shared:
            S.legend_under_figure(fig, next(ax for ax in axes.flat[:n] if len(ax.get_lines()) > 1))
        if notes:  # the panels not drawn, under everything
            fig.text(0.5, -0.06 if shared else -0.01, "; ".join(notes), ha="center", va="top", fontsize="small",
                     color="0.25", gid="below-floor-note")
        path = Path(out_dir) / plot.file
        S.save(fig, path)
        files.append(path)
    return files
