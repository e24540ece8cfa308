"""One plot style for every PNG the product writes (scenario plots, the paper's figures, sweeps).

* one colour per car across every plot: :data:`COLOURS` (passive grey, VGA blue, direct-drive EM
  orange), found from a series' label or recorded name by :func:`series_colour`;
* labels with units (``"roll [rad]"``): :func:`split_label` reads them back;
* legends outside the data: :func:`legend_below` (one axes) or :func:`legend_under_figure` (a figure
  whose panels share their series);
* a panel whose signal is below a stated physical floor says so instead of drawing noise:
  :func:`below_floor`, :func:`say_below_floor`;
* :func:`save` writes a figure whole (temporary file + rename) and records what each axes shows
  (labels, series, legend) in the PNG's ``Description`` text chunk, so that a test (or a reader)
  can check any plot the product made: :func:`read_axes_metadata`.
"""

from __future__ import annotations

import json
import re

import numpy as np

#: one colour per car, the same in every plot
COLOURS = {"passive": "#666666", "vga": "#1f5fbf", "em": "#e07b00", "reference": "#111111"}
#: line style per car (colour-blind and greyscale readers still tell them apart)
LINESTYLES = {"passive": "--", "vga": "-", "em": "-.", "reference": ":"}
#: corner colours (within one car's panel: FL, FR, RL, RR)
CORNER_COLOURS = {"FL": "#1b9e77", "FR": "#d95f02", "RL": "#7570b3", "RR": "#e7298a"}
#: corner line styles: corners whose curves coincide (a symmetric manoeuvre) stay visible
CORNER_LINESTYLES = {"FL": "-", "FR": "--", "RL": "-.", "RR": ":"}
#: the key of the PNG text chunk holding the axes metadata
META_KEY = "Description"

_UNIT = re.compile(r"\[([^\]]+)\]\s*$")


def car_of(*names) -> str | None:
    """``"passive"``, ``"vga"``, ``"em"`` or ``"reference"`` from a label or recorded name, or None.

    A label wins over a recorded name: ``passive``/``VGA``/``EM`` as its first word; names of the
    shipped scenarios (``passive.roll``, ``car.roll``, ``em_car.roll``, ``vga_FL.P_elec``,
    ``em_FL.P_elec``, ``actuator.P_elec``) otherwise.
    """
    for name in names:
        if not name:
            continue
        low = str(name).strip().lower()
        if low.startswith(("f_ref", "reference")) or ".f_ref" in low:
            return "reference"
        first = re.split(r"[\s._(]", low, maxsplit=1)[0]
        if first in ("passive",):
            return "passive"
        if first in ("vga", "car", "actuator") or first.startswith("vga"):
            return "vga"
        if first in ("em", "em_car") or first.startswith("em_"):
            return "em"
    return None


def corner_of(*names) -> str | None:
    """``FL``/``FR``/``RL``/``RR`` if a label or recorded name ends in one (``vga_FL.P_elec``, ``VGA FL``)."""
    for name in names:
        m = re.search(r"(?:^|[\s_.])(FL|FR|RL|RR)(?:$|[\s_.])", str(name or ""))
        if m:
            return m.group(1)
    return None


def series_colour(label, name=None, index: int = 0, by_corner: bool = False) -> str:
    """The colour of one series: its corner's (``by_corner``), its car's, else matplotlib's cycle."""
    if by_corner and corner_of(label, name):
        return CORNER_COLOURS[corner_of(label, name)]
    car = car_of(label, name)
    return COLOURS[car] if car else f"C{index % 10}"


def series_linestyle(label, name=None, index: int = 0, by_corner: bool = False) -> str:
    if by_corner and corner_of(label, name):
        return CORNER_LINESTYLES[corner_of(label, name)]
    car = car_of(label, name)
    return LINESTYLES[car] if car else ("-", "-.", "--", ":")[index % 4]


def split_label(label: str) -> tuple[str, str | None]:
    """``"pitch [rad]"`` -> ``("pitch", "rad")``; no unit -> ``(label, None)``."""
    m = _UNIT.search(label or "")
    if not m:
        return (label or "").strip(), None
    return label[:m.start()].strip(), m.group(1).strip()


def below_floor(series, floor: float) -> bool:
    """True when every value of every series is within ``floor`` of zero (or NaN)."""
    peak = 0.0
    for s in series:
        a = np.abs(np.asarray(s, dtype=float))
        if a.size and np.isfinite(a).any():
            peak = max(peak, float(np.nanmax(a)))
    return peak < floor


def short_number(x: float, fmt: str = "g") -> str:
    """``1e-06`` -> ``1e-6``: a number as a reader writes it."""
    return re.sub(r"e([+-])0*(\d)", lambda m: f"e{'-' if m.group(1) == '-' else ''}{m.group(2)}", format(x, fmt))


def number_text(x: float) -> str:
    """A value label as a reader writes it: 1020 (not 1.02e+03), 27.7, 0.0025, -4.7e-6; 0 as 0."""
    x = float(x)
    if x == 0.0 or not np.isfinite(x):
        return "0" if x == 0.0 else str(x)
    a = abs(x)
    if a >= 1000.0:
        return f"{x:.0f}"
    if a >= 0.001:
        return format(x, ".3g")
    return short_number(x, ".1e")


def below_floor_text(ylabel: str, floor: float, peak: float | None = None) -> str:
    """``no <quantity> (< <floor> <unit>; largest |value| <peak> <unit>: numerical noise)``: what a
    panel under its floor would have shown, as one line."""
    what, unit = split_label(ylabel)
    u = f" {unit}" if unit else ""
    text = f"no {what} (< {short_number(floor)}{u}"
    if peak is not None:
        text += f"; largest |value| {short_number(peak, '.1g')}{u}: numerical noise"
    return text + ")"


def say_below_floor(ax, ylabel: str, floor: float, peak: float | None = None) -> str:
    """Replace the data of ``ax`` with the sentence ``no <quantity> (< <floor> <unit>)``; returns it."""
    what, unit = split_label(ylabel)
    text = f"no {what} (< {short_number(floor)}{' ' + unit if unit else ''})"
    if peak is not None:
        text += f"\nlargest |value| {short_number(peak, '.1g')}{' ' + unit if unit else ''}: numerical noise"
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize="medium",
            color="0.25", bbox=dict(boxstyle="round", fc="0.95", ec="0.7"))
    ax.set_ylim(-floor, floor)
    ax.set_yticks([-floor, 0.0, floor], [short_number(-floor), "0", short_number(floor)])
    ax.set_gid("below-floor")
    return text


def legend_below(ax, ncol: int | None = None, **kw):
    """A legend under the axes, outside the data."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    ncol = ncol or min(len(labels), 4)
    return ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=ncol, fontsize="small",
                     frameon=False, **kw)


def legend_under_figure(fig, ax, ncol: int | None = None):
    """One legend for the whole figure, under its panels, outside the data (their series are the
    same; call after the layout is final)."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    return fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.0),
                      ncol=ncol or min(len(labels), 6), fontsize="small", frameon=False)


def axes_metadata(fig) -> list[dict]:
    """What each axes of ``fig`` shows: title, axis labels, number of series, legend entries."""
    fig_legend = [t.get_text() for lg in fig.legends for t in lg.get_texts()]
    out = []
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        series = [ln for ln in ax.get_lines() if not str(ln.get_label()).startswith("_")]
        n = len(series) + sum(1 for c in ax.containers if not str(c.get_label()).startswith("_"))
        n_bars = sum(len(c) for c in ax.containers)
        lg = ax.get_legend()
        out.append({
            "title": ax.get_title(), "xlabel": ax.get_xlabel(), "ylabel": ax.get_ylabel(),
            "series": n, "bars": n_bars,
            "xticklabels": [t.get_text() for t in ax.get_xticklabels()] if n_bars else [],
            "legend": [t.get_text() for t in lg.get_texts()] if lg else fig_legend,
            "below_floor": ax.get_gid() == "below-floor",
            "texts": [t.get_text() for t in ax.texts],
            "hidden_curves": _hidden_curves(series, ax.get_yscale() == "log"),
            "legend_over_data": _legend_over(fig, ax),
            "only_a_note": not series and n_bars == 0 and not ax.patches and bool(ax.texts),
        })
    return out


def _hidden_curves(lines, log: bool = False) -> list[list[str]]:
    """Pairs of curves of one axes that coincide (within 1 % of their range; of their decades on a
    log axis) and neither has markers, or both look the same (line style, marker, colour): one hides
    the other."""
    import numpy as np

    def y(ln):
        v = np.asarray(ln.get_ydata(), dtype=float)
        return np.log10(np.where(v > 0, v, np.nan)) if log else v

    data = [(ln, y(ln)) for ln in lines]
    xs = {id(ln): np.asarray(ln.get_xdata(), dtype=float) for ln in lines}
    vals = [d for _, d in data if d.size]
    if not vals:
        return []
    lo, hi = min(float(np.nanmin(v)) for v in vals), max(float(np.nanmax(v)) for v in vals)
    tol = 0.01 * (hi - lo)
    out = []
    for i, (a, ya) in enumerate(data):
        for b, yb in data[i + 1:]:
            if ya.shape != yb.shape or not ya.size or xs[id(a)].shape != xs[id(b)].shape \
                    or not np.array_equal(xs[id(a)], xs[id(b)]) or float(np.nanmax(np.abs(ya - yb))) > tol:
                continue
            if (a.get_linestyle(), a.get_marker(), a.get_color()) == (b.get_linestyle(), b.get_marker(), b.get_color()) \
                    or (a.get_marker() in (None, "None", "") and b.get_marker() in (None, "None", "")):
                out.append([str(a.get_label()), str(b.get_label())])
    return out


def _legend_over(fig, ax) -> bool:
    """Whether a legend (the axes' or the figure's) covers part of the axes' data area."""
    try:
        r = fig.canvas.get_renderer()
    except AttributeError:  # a canvas without a renderer: nothing drawn, nothing to check
        return False
    box = ax.get_window_extent(r)
    for lg in [ax.get_legend()] + list(fig.legends):
        if lg is None:
            continue
        lb = lg.get_window_extent(r)
        if lb.x0 < box.x1 - 1 and lb.x1 > box.x0 + 1 and lb.y0 < box.y1 - 1 and lb.y1 > box.y0 + 1:
            return True
    return False


def save(fig, path, dpi: int = 110):
    """Write ``fig`` as PNG whole or not at all, with its :func:`axes_metadata`, and close it."""
    from .files import write_bytes_atomic
    import io as _io

    import matplotlib.pyplot as plt

    fig.canvas.draw()  # the layout final: legends and axes where the PNG has them
    meta = {META_KEY: json.dumps({"axes": axes_metadata(fig), "notes": [t.get_text() for t in fig.texts if t.get_gid() == "below-floor-note"]})}
    buf = _io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight", metadata=meta)
    plt.close(fig)
    return write_bytes_atomic(path, buf.getvalue())


def read_plot_notes(path) -> list[str]:
    """The figure-level lines a PNG written by :func:`save` carries (e.g. the panels under their floor)."""
    from PIL import Image

    with Image.open(path) as im:
        text = im.info.get(META_KEY)
    return json.loads(text).get("notes", []) if text else []


def read_axes_metadata(path) -> list[dict]:
    """The axes metadata :func:`save` recorded in a PNG (empty list: none recorded)."""
    from PIL import Image

    with Image.open(path) as im:
        text = im.info.get(META_KEY)
    if not text:
        return []
    return json.loads(text)["axes"]
