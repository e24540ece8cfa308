"""Every parameter of every FMU has a declared physical range (vga_fmu.parameters.RANGES): in the
library's checks, in every model description (min/max) and in docs/model.md; a value outside is
refused naming the parameter; a step whose outputs are not finite is refused in that step."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from vga_fmu.fmi.models import FMU_MODULES
from vga_fmu.parameters import MAX_STEP, PARAMETERS, RANGES, check

DOC = Path(__file__).resolve().parent.parent / "docs" / "model.md"


def test_every_parameter_has_a_range_holding_its_default():
    assert set(RANGES) == set(PARAMETERS)
    for name, info in PARAMETERS.items():
        lo, hi, why = info.limits
        assert lo < hi and lo <= info.value <= hi and why, name
        assert check(name, info.value) == info.value


def test_the_ranges_are_documented():
    """docs/model.md's "Parameter ranges" table is the generated block of every parameter's range."""
    from vga_fmu.fmi.catalogue import parameter_ranges_table

    text = DOC.read_text()
    rows = parameter_ranges_table()
    assert len(rows) == len(PARAMETERS) + 2
    missing = [row for row in rows if row not in text]
    assert not missing, ("docs/model.md, Parameter ranges, is stale (python -m vga_fmu.docgen --write):\n"
                         + "\n".join(missing[:10]))
    for name, info in PARAMETERS.items():
        lo, hi, why = info.limits
        (row,) = [r for r in rows if r.startswith(f"| `{name}` |")]
        assert f"[{lo:g}, {hi:g}] {info.unit}" in row and why in row, name


@pytest.mark.parametrize("name", sorted(PARAMETERS))
def test_a_value_outside_the_range_is_refused_naming_the_parameter(name):
    lo, hi, _ = PARAMETERS[name].limits
    for bad in (hi * 2 + 1.0, lo - (hi - lo) - 1.0, 1e300, -1e300):
        with pytest.raises(ValueError, match=rf"^parameter {name} = "):
            check(name, bad)


def test_every_model_description_declares_the_ranges(fmu_paths):
    from fmpy import read_model_description

    for fmu, path in fmu_paths.items():
        for v in read_model_description(str(path)).modelVariables:
            if v.causality == "parameter" and v.type == "Real":
                assert (float(v.min), float(v.max)) == RANGES[v.name][:2], f"{fmu}.{v.name}"


def _direct(fmu: str):
    from vga_fmu.fmi.build import slave_class

    inst = slave_class(fmu)(instance_name="t", resources=None)  # as the direct backend runs it
    inst.setup_experiment(0.0, 1.0, None)
    inst.enter_initialization_mode()
    inst.exit_initialization_mode()

    class Log(list):
        def __iter__(self):  # the messages logged so far
            return iter([m.msg for m in inst._get_log_queue()])

    return inst, Log()


def test_a_step_with_non_finite_outputs_is_refused_in_that_step():
    """EmActuator with K_em = 1e300 refused one step late: its outputs overflowed at the end of the last
    step and only the next step said so. Now any step whose outputs are not finite is refused itself, the
    state and the outputs are those before it."""
    inst, logs = _direct("EmActuator")
    h = 1e-3
    assert inst.do_step(0.0, h)
    before_state, before_out = inst.model.get_state(), inst.get_real(list(range(len(inst._names))))
    real = type(inst).compute_outputs

    def overflowing(self):
        real(self)
        setattr(self, self._output_names[0], math.inf)

    inst.compute_outputs = overflowing.__get__(inst)
    assert inst.do_step(h, h) is False
    assert any("refused" in m and inst._output_names[0] in m and "non-finite outputs" in m for m in logs), logs
    assert inst.model.get_state() == before_state
    del inst.compute_outputs
    inst._dirty = True
    assert inst.get_real(list(range(len(inst._names)))) == before_out
    assert inst.do_step(h, h)


@pytest.mark.parametrize("fmu", list(FMU_MODULES))
def test_an_absurdly_long_step_is_refused(fmu):
    inst, logs = _direct(fmu)
    assert inst.do_step(0.0, 1e-3)
    assert inst.do_step(1e-3, MAX_STEP * 10) is False
    assert any("longest communication step" in m for m in logs), logs
    assert inst.do_step(1e-3, 1e-3)
