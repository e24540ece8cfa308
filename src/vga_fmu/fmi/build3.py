"""The FMI 3.0 builds by their former names: :mod:`vga_fmu.fmi.build` with ``fmi=3``.

One builder makes both versions from the same slave classes and bundle
(:class:`vga_fmu.fmi.build.FmiTarget`: what differs, one row per version); these
names call it for FMI 3.0, into ``fmus/fmi3/<Name>.fmu`` by default
(``vga-fmu build --fmi 3``).
"""

from __future__ import annotations

from pathlib import Path

from . import build

#: what the FMI 3.0 build differs in (:data:`vga_fmu.fmi.build.TARGETS`)
TARGET = build.fmi_target(3)
stage_target = TARGET.stage
staged_bytes = TARGET.staged_bytes


def default_out(fmi2_out: str | Path = build.DEFAULT_OUT) -> Path:
    """The FMI 3.0 output folder that belongs to the FMI 2.0 folder ``fmi2_out``."""
    return TARGET.default_out(fmi2_out)


def is_stale(fmu: Path, compiled=None) -> bool:
    """:func:`vga_fmu.fmi.build.is_stale` of an FMI 3.0 build."""
    return build.is_stale(fmu, compiled=compiled, fmi=3)


def build_one(name: str, out_dir: Path, compiled=None) -> Path:
    """:func:`vga_fmu.fmi.build.build_one` as FMI 3.0."""
    return build.build_one(name, out_dir, compiled, fmi=3)


def build_all(out_dir: str | Path | None = None, names=None, force: bool = False, progress=print) -> list[Path]:
    """:func:`vga_fmu.fmi.build.build_all` as FMI 3.0 (default folder ``./fmus/fmi3``)."""
    return build.build_all(out_dir, names, force, progress, fmi=3)
