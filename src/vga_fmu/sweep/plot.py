"""The sweep's plot ``sweep.png``: the metrics against one key, one line per group, labelled with units.

Axis labels and units come from the sweep's ``labels`` (``name: {label, unit}``
for a metric or a swept key; default the bare name). A panel is one metric or
several (``plot.y`` entry a list, or ``{y: [...], label: ...}``): the colour
tells the group (a combination of the ``plot.group`` keys), the line style the
metric. The groups' legend is the figure's, to the right; the line styles' is under each
panel's column; both outside the data. At most
:data:`MAX_GROUPS` groups share a panel: with more, the panels are repeated in
one row per value of the first group key, and what still does not fit is left
out with a note.
"""

from __future__ import annotations

import sys

from .spec import Sweep, as_list

#: groups (colours) one panel shows at most
MAX_GROUPS = 8
_STYLES = ("-", "--", ":", "-.")
_MARKERS = ("o", "s", "^", "D", "v", "P")


def _num(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return None


def label_of(sweep: Sweep, name: str, with_unit: bool = True) -> str:
    """``label [unit]`` of a metric or key from the sweep's ``labels`` (default: the name)."""
    d = (sweep.labels or {}).get(name, {})
    text = d.get("label", name)
    return f"{text} [{d['unit']}]" if with_unit and d.get("unit") else text


def _value_text(sweep: Sweep, key: str, value) -> str:
    d = (sweep.labels or {}).get(key, {})
    if not d:
        return f"{key}={value}"
    return f"{d.get('label', key)} {value}" + (f" {d['unit']}" if d.get("unit") else "")


def panels(sweep: Sweep, columns) -> list[tuple[list[str], str, list[str] | None, str | None, bool]]:
    """The panels of the plot: (metrics, y-axis label, x metrics or None, x-axis label or None, symlog x) each.

    A panel ``{y: [...], x: [...]}`` plots each y metric against the x metric beside it (a trade-off:
    one metric against another), the points of a group joined in the sweep's point order; with
    ``logx: true`` on a symmetric log scale (linear within +-10, for values of both signs).
    """
    keys = sweep.keys
    metrics = [c for c in columns if c not in keys and c != "error"]
    cfg = sweep.plot or {}
    out = []
    for entry in as_list(cfg.get("y")) or metrics[:4]:
        d = entry if isinstance(entry, dict) else {"y": entry}
        ms = [m for m in as_list(d.get("y")) if m in columns]
        xs = as_list(d.get("x")) or None
        if not ms or (xs is not None and (len(xs) != len(as_list(d.get("y"))) or not all(x in columns for x in xs))):
            continue
        ylabel = d.get("label")
        if ylabel is None:
            ylabel = label_of(sweep, ms[0]) if len(ms) == 1 else ", ".join(label_of(sweep, m, False) for m in ms)
        units = {(sweep.labels or {}).get(m, {}).get("unit") for m in ms}
        if "label" in d and len(units) == 1 and None not in units and "[" not in ylabel:
            ylabel = f"{ylabel} [{units.pop()}]"
        xlabel = d.get("xlabel")
        if xs is not None and xlabel is None:
            xunits = {(sweep.labels or {}).get(m, {}).get("unit") for m in xs}
            xlabel = ", ".join(label_of(sweep, m, False) for m in xs) + (
                f" [{xunits.pop()}]" if len(xunits) == 1 and None not in xunits else "")
        out.append((ms, ylabel, xs, xlabel, bool(d.get("logx"))))
    return out


def plot(sweep: Sweep, columns, rows, path):
    """Line plot of the metrics vs the x key, one line per group; returns the PNG's path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    from ..files import save_figure_atomic

    keys, varying, cfg = sweep.keys, sweep.varying, sweep.plot or {}
    x = cfg.get("x") or next((k for k in varying if all(_num(p.get(k)) is not None for p in sweep.points)),
                             varying[0] if varying else keys[0])
    groups = as_list(cfg.get("group")) if "group" in cfg else [k for k in varying if k != x]
    col = {c: j for j, c in enumerate(columns)}
    lines: dict[tuple, list] = {}
    for r in rows:
        lines.setdefault(tuple(r[col[g]] for g in groups), []).append(r)
    # too many groups for one panel: one row of panels per value of the first group key
    facets: dict = {None: list(lines)}
    if len(lines) > MAX_GROUPS and len(groups) > 1:
        facets = {}
        for gk in lines:
            facets.setdefault(gk[0], []).append(gk)
    dropped = sum(max(0, len(gks) - MAX_GROUPS) for gks in facets.values())
    if dropped:
        print(f"{sweep.source or sweep.name}: plot: {len(lines)} groups, {dropped} left out of sweep.png "
              f"(at most {MAX_GROUPS} per panel; choose plot.group); the table has them all", file=sys.stderr)
    pans = panels(sweep, columns)
    nrow, ncol = len(facets), max(1, len(pans))
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol, 3.6 * nrow + 0.4), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    order: list = []  # the groups as shown in a panel (without the facet key): one colour each
    for gks in facets.values():
        for gk in gks:
            shown = gk[1:] if len(facets) > 1 or None not in facets else gk
            if shown not in order:
                order.append(shown)
    handles: dict[str, Line2D] = {}
    for i_row, (row_axes, (facet, gks)) in enumerate(zip(axes, facets.items())):
        for ax, (ms, ylabel, xms, xlabel, symlog) in zip(row_axes, pans):
            for gk in gks[:MAX_GROUPS]:
                shown = gk[1:] if facet is not None else gk
                colour = colours[order.index(shown) % len(colours)]
                glabel = ", ".join(_value_text(sweep, g, v) for g, v in zip(groups[1 if facet is not None else 0:],
                                                                             shown))
                for j, m in enumerate(ms):
                    xc = col[xms[j]] if xms else col[x]
                    pts = [(_num(r[xc]), _num(r[col[m]]), r[col[x]]) for r in lines[gk]
                           if _num(r[xc]) is not None and _num(r[col[m]]) is not None]
                    if not xms:
                        pts.sort(key=lambda q: q[0])
                    if not pts:
                        continue
                    style, marker = _STYLES[j % len(_STYLES)], _MARKERS[j % len(_MARKERS)]
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], color=colour, ls=style, marker=marker,
                            ms=4)
                    if xms:  # a trade-off: each point tells its value of the x key
                        for px, py, v in pts:
                            ax.annotate(f"{_num(v):g}" if _num(v) is not None else str(v), (px, py),
                                        textcoords="offset points", xytext=(3, 3), fontsize=6, color=colour)
                    if glabel and glabel not in handles:
                        handles[glabel] = Line2D([], [], color=colour, ls="-", lw=2)
            if symlog:
                ax.set_xscale("symlog", linthresh=10.0)
            elif cfg.get("logx"):
                ax.set_xscale("log")
            if cfg.get("logy"):
                ax.set_yscale("log")
            ax.set(xlabel=xlabel if xms else label_of(sweep, x), ylabel=ylabel)
            if facet is not None:
                ax.set_title(_value_text(sweep, groups[0], facet), fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
            if len(ms) > 1 and i_row == len(axes) - 1:  # the line styles of this column, under it
                styles = [Line2D([], [], color="0.3", ls=_STYLES[j % len(_STYLES)], marker=_MARKERS[j % len(_MARKERS)],
                                 ms=4) for j in range(len(ms))]
                ax.legend(styles, [label_of(sweep, m, False) for m in ms], loc="upper center", fontsize=8,
                          bbox_to_anchor=(0.5, -0.2), ncol=min(3, len(ms)), frameon=False)
    if handles:
        fig.legend(list(handles.values()), list(handles), loc="center left", bbox_to_anchor=(1.0, 0.5),
                   fontsize=8, frameon=False)
    fig.suptitle(cfg.get("title", sweep.name))
    fig.tight_layout()
    return save_figure_atomic(fig, path)
