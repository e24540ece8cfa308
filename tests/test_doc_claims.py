"""Numbers in the README and docs/ are claims: each row of :data:`CLAIMS` names the file, the text
(whitespace-normalised; its first number is the claim), what computes it and the tolerance, and
the test runs that computation. The README also lists every FMU and every shipped scenario, and
no README or docs page opens with an issue number."""

from __future__ import annotations

import math
import re
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
F0 = 350.0 * 9.81  # m_l g, the Fig. 11 static load


def fig11_signals(stop: float, dt: float = 1e-3) -> np.ndarray:
    """The Fig. 11 input as the README's ``signals``: 200 N at 10 Hz around m_l g, alpha = 0."""
    t = np.arange(0.0, stop + dt / 2, dt)
    return np.array([(x, F0 + 200.0 * math.sin(2 * math.pi * 10.0 * x), 0.0) for x in t],
                    dtype=[("time", float), ("F_ref", float), ("alpha", float)])


@lru_cache(maxsize=None)
def simulate_fig11(output_interval: float | None):
    """``fmpy.simulate_fmu`` of VgaActuator over 10 s, as the README calls it (None: fmpy's default)."""
    from fmpy import simulate_fmu

    from vga_fmu.fmi.build import build_all

    fmu = build_all(ROOT / "fmus", ["VgaActuator"], progress=lambda _m: None)[0]
    kw = {} if output_interval is None else {"output_interval": output_interval}
    return simulate_fmu(str(fmu), stop_time=10.0, input=fig11_signals(10.0), **kw)


def tracking_rms(output_interval, t0, t1) -> float:
    """RMS of F_act - F_ref [N] at the communication points in [t0, t1]."""
    r = simulate_fig11(output_interval)
    t = r["time"]
    s = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    e = r["F_act"][s] - (F0 + 200.0 * np.sin(2 * np.pi * 10.0 * t[s]))
    return float(np.sqrt(np.mean(e * e)))


def mean_power(output_interval, t0, t1) -> float:
    """Mean of the sampled P_elec [W] over the steps in (t0, t1] (each sample: its step's mean)."""
    r = simulate_fig11(output_interval)
    t = r["time"]
    s = (t > t0 + 1e-9) & (t <= t1 + 1e-9)
    return float(np.mean(r["P_elec"][s]))


def default_interval() -> float:
    r = simulate_fig11(None)
    return float(r["time"][1] - r["time"][0])


@lru_cache(maxsize=None)
def fig11_master() -> dict:
    """The shipped fig11_force_tracking scenario through the master (direct backend: the same classes)."""
    from vga_fmu.cosim import run_scenario

    return run_scenario(ROOT / "scenarios" / "fig11_force_tracking.yaml", backend="direct").metrics


def validated_step() -> float:
    from vga_fmu.fmi.models.vga_actuator_fmu import VgaActuator

    return VgaActuator.H_VALIDATED


#: (file, text holding the claim, the number it claims (written in the text), what computes it,
#: tolerance)
CLAIMS = [
    ("docs/usage.md", "16 ms for a 10 s run", 16, lambda: 1e3 * default_interval(), 1e-9),
    ("docs/usage.md", "151.6 N RMS tracking error on Fig. 11 over 0.1-10 s", 151.6,
     lambda: tracking_rms(None, 0.1, 10.0), 0.05),
    ("docs/usage.md", "132 N over 0.1-0.2 s", 132, lambda: tracking_rms(None, 0.1, 0.2), 0.5),
    ("docs/usage.md", "instead of 8 N at 1 ms", 8, lambda: tracking_rms(1e-3, 0.1, 10.0), 0.5),
    ("docs/usage.md", "validated for communication steps up to 1 ms", 1, lambda: 1e3 * validated_step(), 1e-12),
    ("docs/vehicle-integration.md", "runs at 16 ms", 16, lambda: 1e3 * default_interval(), 1e-9),
    ("docs/vehicle-integration.md", "151.6 N RMS tracking error on Fig. 11 over 0.1-10 s", 151.6,
     lambda: tracking_rms(None, 0.1, 10.0), 0.05),
    ("docs/vehicle-integration.md", "(132 N over 0.1-0.2 s)", 132, lambda: tracking_rms(None, 0.1, 0.2), 0.5),
    ("docs/vehicle-integration.md", "instead of 8 N at 1 ms", 8, lambda: tracking_rms(1e-3, 0.1, 10.0), 0.5),
    ("docs/vehicle-integration.md", "395.4 W over 0.1-0.2 s with `fmpy.simulate_fmu` at 1 ms", 395.4,
     lambda: mean_power(1e-3, 0.1, 0.2), 0.05),
    ("docs/vehicle-integration.md", "master at 0.1 ms gives 397.9 W", 397.9,
     lambda: fig11_master()["mean_power"], 0.05),
    ("docs/scenarios.md", "| outer 4e-4, inner 1e-4 s (shipped) | 8.076 N", 8.076,
     lambda: fig11_master()["rms_force_error"], 5e-4),
    ("docs/scenarios.md", "| outer 4e-4, inner 1e-4 s (shipped) | 8.076 N | 3.7 N | 71 W | 397.9 W |", 397.9,
     lambda: fig11_master()["mean_power"], 0.05),
]


def _normalised(path: str) -> str:
    return " ".join((ROOT / path).read_text().split())


@pytest.mark.parametrize("path,text,value,compute,tol", CLAIMS,
                         ids=[f"{p}:{t[:40]}" for p, t, *_ in CLAIMS])
def test_doc_claim(path, text, value, compute, tol):
    assert " ".join(text.split()) in _normalised(path), f"{path} no longer says {text!r}: update CLAIMS"
    assert f"{value:g}" in text
    assert compute() == pytest.approx(value, abs=tol)


def test_readme_links_the_fmu_catalogue_and_lists_every_shipped_scenario():
    readme = (ROOT / "README.md").read_text()
    assert "docs/fmus.md" in readme[readme.index("## The FMUs"):].split("\n## ", 1)[0]  # generated: test_catalogue
    for sc in sorted((ROOT / "scenarios").glob("*.yaml")):
        assert sc.name in readme, f"README does not list {sc.name}"


def test_readme_is_a_front_page_whose_links_exist():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 150
    links = re.findall(r"\]\(([^)#]+)\)", readme)
    assert {"docs/fmus.md", "docs/usage.md", "docs/security.md", "CONTRIBUTING.md"} <= set(links)
    for link in links:
        assert (ROOT / link).exists(), link
    assert (ROOT / "LICENSE").is_file() and "MIT" in (ROOT / "LICENSE").read_text()
    from vga_fmu.fmi.models import FMU_MODULES

    words = {12: "twelve", 13: "thirteen", 14: "fourteen"}
    assert f"* {words.get(len(FMU_MODULES), len(FMU_MODULES))} FMUs: the actuator's five components" in readme


def test_docs_do_not_open_with_an_issue_number():
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")),
             ROOT / "src" / "vga_fmu" / "vehicle" / "__init__.py"]
    for p in pages:
        lines = [ln for ln in p.read_text().splitlines() if ln.strip() and not ln.startswith("#")][:2]
        assert not re.search(r"\b[Ii]ssue \d+", " ".join(lines)), f"{p.name} opens with an issue number"
