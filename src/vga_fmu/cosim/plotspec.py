"""The view keys of a scenario plot's panel (what it shows, over which window, below which floor),
checked for :func:`vga_fmu.cosim.sections._plots`; drawn by :mod:`vga_fmu.cosim.plots`."""

from __future__ import annotations

import math

from .problems import Problems
from .yamlread import short

#: a panel's view keys (vga_fmu.cosim.plots): what it shows, over which window, below which floor
PANEL_VIEW = ("show", "window", "floor", "from", "fmax", "segment", "yscale")
_SHOWS = ("time", "psd", "running_rms", "running_wk_rms")


def panel_view(panel: dict, pp: str, P: Problems) -> dict | None:
    """The checked view keys of one panel (None: a problem was added)."""
    view, ok = {}, True
    show = panel.get("show", "time")
    if show not in _SHOWS:
        P.add(f"{pp}.show", f"must be one of {', '.join(_SHOWS)}, got {short(show)}")
        ok = False
    view["show"] = show
    yscale = panel.get("yscale", "linear")
    if yscale not in ("linear", "symlog", "clipped"):
        P.add(f"{pp}.yscale", f"must be 'linear', 'symlog' (linear within 1 % of the largest |value|) or "
                              f"'clipped' (linear, short peaks off scale), got {short(yscale)}")
        ok = False
    view["yscale"] = yscale

    def num(key, positive):
        nonlocal ok
        v = panel.get(key)
        if v is None:
            return None
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or \
                (positive and v <= 0) or (not positive and v < 0):
            P.add(f"{pp}.{key}", f"must be a {'positive' if positive else 'non-negative'} number, got {short(v)}")
            ok = False
            return None
        return float(v)

    view["floor"] = num("floor", True)
    view["from"] = num("from", False)
    view["fmax"] = num("fmax", True)
    view["segment"] = num("segment", True)
    w = panel.get("window")
    if w is not None:
        if not (isinstance(w, list) and len(w) == 2 and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                           for x in w) and w[0] < w[1]):
            P.add(f"{pp}.window", f"must be [t_start, t_end] in seconds with t_start < t_end, got {short(w)}")
            ok = False
        else:
            view["window"] = [float(w[0]), float(w[1])]
    if panel.get("bars") is not None and show != "time":
        P.add(f"{pp}.show", "a bar panel ('bars') shows no time series: drop 'show'")
        ok = False
    return view if ok else None
