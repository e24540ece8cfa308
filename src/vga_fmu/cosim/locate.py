"""The run's step before the components open: where its FMUs are (built when missing or stale) and
which class runs each one: :class:`~.backends.FmuComponent` (FMI 2.0), :class:`~.fmi3.Fmu3Component`
(FMI 3.0) or :class:`~.backends.DirectComponent` (the slave class in-process), peers implementing
:class:`~.component.Component`. The components only load what this gives them."""

from __future__ import annotations

from pathlib import Path

from .backends import DirectComponent, FmuComponent
from .component import Component, CosimError, SetupError
from .fmi3 import Fmu3Component, fmi_version


def make_component(comp, backend: str, fmu_path: str | Path | None = None) -> Component:
    """The backend object of scenario component ``comp`` (a :class:`~.scenario.Component`)."""
    if backend == "direct":
        return DirectComponent(comp.name, comp.model, comp.interface, comp.parameters)
    path = fmu_path if fmu_path is not None else comp.model
    cls = Fmu3Component if fmi_version(path) == 3 else FmuComponent
    return cls(comp.name, comp.model, comp.interface, comp.parameters, path)


def locate_fmi3(scenario, fmu_dir: Path, build: bool = True, progress=None) -> dict:
    """Component name -> FMI 3.0 FMU file of the contract components with ``fmi: 3``; the files are
    (re)built in ``fmu_dir/fmi3`` when missing or stale (:func:`vga_fmu.fmi.build.build_all`, ``fmi=3``)."""
    comps = [c for c in scenario.components.values() if c.contract and getattr(c, "fmi", 2) == 3]
    if not comps:
        return {}
    from ..fmi.build import build_all, default_out, is_stale

    out_dir = default_out(3, fmu_dir)
    if build:
        stale = sorted({c.model for c in comps if is_stale(out_dir / f"{c.model}.fmu", fmi=3)})
        if stale:
            build_all(out_dir, stale, progress=progress or (lambda _m: None), fmi=3)
    return {c.name: out_dir / f"{c.model}.fmu" for c in comps}


def locate_fmus(scenario, fmu_dir: str | Path | None = None, build: bool = True, progress=None) -> dict:
    """Component name -> FMU file; contract FMUs are (re)built in ``fmu_dir`` when missing or stale.

    ``fmu_dir`` defaults to ``./fmus`` (FMI 3.0 builds: ``fmu_dir/fmi3``). Only the contract FMUs the
    scenario uses are built (:func:`vga_fmu.fmi.build.build_all`, atomic per FMU).
    """
    from ..fmi.build import build_all, is_stale

    fmu_dir = Path(fmu_dir) if fmu_dir is not None else Path.cwd() / "fmus"
    fmi3 = locate_fmi3(scenario, fmu_dir, build, progress)  # the contract components with fmi: 3
    names = sorted({c.model for c in scenario.components.values() if c.contract and c.name not in fmi3})
    if build and names:
        stale = [n for n in names if is_stale(fmu_dir / f"{n}.fmu")]
        if stale:
            say = progress or (lambda _m: None)
            if not fmu_dir.exists():  # a mistyped --fmu-dir would otherwise fill a new folder unseen
                say(f"FMU folder {fmu_dir} does not exist: creating it and building {', '.join(stale)} there")
            try:
                build_all(fmu_dir, stale, progress=say)
            except OSError as e:
                raise SetupError(f"cannot build {', '.join(stale)} into the FMU folder {fmu_dir} (--fmu-dir): "
                                 f"{e.strerror or e}") from None
    out = {}
    for c in scenario.components.values():
        out[c.name] = fmi3.get(c.name) or (fmu_dir / f"{c.model}.fmu" if c.contract else Path(c.model))
        if not out[c.name].is_file():
            raise CosimError(c.name, None, f"no FMU file at {out[c.name]}")
    return out
