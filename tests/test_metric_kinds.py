"""The metric table (vga_fmu.cosim.metrics.KINDS): one row per kind, read by the scenario reader and
listed in docs/scenarios.md; each kind's value against a closed form on a signal it is known for."""

from __future__ import annotations

import math
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from vga_fmu.cosim import metrics as M
from vga_fmu.cosim.spec import METRICS, Metric

ROOT = Path(__file__).resolve().parent.parent


def test_the_reader_takes_the_table_and_the_docs_list_it():
    assert METRICS == tuple(M.KINDS) and len(set(METRICS)) == len(METRICS)
    row = next(ln for ln in (ROOT / "docs" / "scenarios.md").read_text().splitlines()
               if ln.startswith("| `summary` |"))
    listed = set(re.findall(r"`([a-z_]+)[`:]", row))
    assert set(METRICS) <= listed, sorted(set(METRICS) - listed)
    for k in M.KINDS.values():
        assert k.window in ("half-open", "closed") and k.doc, k.name


def _scenario(unit="N"):
    var = SimpleNamespace(unit=unit)
    comp = SimpleNamespace(interface=SimpleNamespace(variables={"y": var, "E": SimpleNamespace(unit="J")}))
    return SimpleNamespace(components={"c": comp}, stop_time=1.0, step=1e-3, record_interval=1)


@pytest.mark.parametrize("kind, expect, unit", [
    ("rms", 3.0 / math.sqrt(2.0), "N"),  # a sine of amplitude 3 over whole periods
    ("max_abs", 3.0, "N"),
    ("max", 3.0, "N"),
    ("min", -3.0, "N"),
    ("mean", 0.0, "N"),
    ("integral", 0.0, "N.s"),
])
def test_each_kind_on_a_sine(kind, expect, unit):
    sc = _scenario()
    t = np.arange(1001) * 1e-3
    data = np.zeros(t.size, dtype=[("time", float), ("c.y", float), ("c.E", float)])
    data["time"], data["c.y"] = t, 3.0 * np.sin(2 * np.pi * 5.0 * t)
    sc.metrics = [Metric("m", kind, "c.y")]
    values, defs = M.compute(sc, data)
    assert values["m"] == pytest.approx(expect, abs=1e-9)
    assert defs["m"]["unit"] == unit
    # the half-open window holds 1000 samples (whole periods), the closed one 1001
    assert defs["m"]["samples"] == (1001 if M.KINDS[kind].window == "closed" else 1000)


def test_delta_and_mean_rate_of_an_energy_ramp():
    sc = _scenario()
    t = np.arange(1001) * 1e-3
    data = np.zeros(t.size, dtype=[("time", float), ("c.y", float), ("c.E", float)])
    data["time"], data["c.E"] = t, 7.5 + 40.0 * t  # 40 W
    sc.metrics = [Metric("d", "delta", "c.E", t_from=0.25), Metric("p", "mean_rate", "c.E", t_from=0.25)]
    values, defs = M.compute(sc, data)
    assert values["d"] == pytest.approx(30.0) and defs["d"]["unit"] == "J"
    assert values["p"] == pytest.approx(40.0) and defs["p"]["unit"] == "W"


def test_an_empty_window_is_nan_not_an_error():
    sc = _scenario()
    t = np.arange(11) * 0.1
    data = np.zeros(t.size, dtype=[("time", float), ("c.y", float), ("c.E", float)])
    data["time"] = t
    sc.metrics = [Metric("m", kind, "c.y", t_from=2.0) for kind in ("rms",)]
    assert math.isnan(M.compute(sc, data)[0]["m"])
