"""Co-simulation master for the vga-fmu FMUs (and any FMI 2.0 co-simulation FMU).

One module per concern, in the manner of fmpy and libcosim:

* :mod:`.scenario`: the scenario YAML (docs/scenarios.md): loading, wiring
  reuse, overrides, validation before anything is loaded; split by concern
  into :mod:`.yamlread` (safe YAML), :mod:`.problems` (messages and the file
  of each key), :mod:`.wirings`, :mod:`.components`, :mod:`.sections`,
  :mod:`.overrides` and :mod:`.spec` (the validated data);
* :mod:`.outdir`: result folders (what may be replaced, leftovers of killed runs);
* :mod:`.interface`: a component's variables, read without loading it;
* :mod:`.signals`: external input signals;
* :mod:`.algorithm`: Gauss-Seidel / Jacobi stepping, multi-rate, delays;
* :mod:`.observers`: recording; :mod:`.manipulators`: timed events;
* :mod:`.component`: the component interface the algorithm calls, :class:`CosimError`;
  its peers :mod:`.backends` (``fmu``: FMI 2.0 through fmpy; ``direct``: in-process) and
  :mod:`.fmi3` (FMI 3.0); :mod:`.locate`: where a run's FMUs are (built when stale) and which
  class runs each;
* :mod:`.metrics`, :mod:`.plots`: the summary and the figures;
* :mod:`.run`: :func:`run_scenario`, the one entry point;
* :mod:`.suite`, :mod:`.clitools`: what ``vga-fmu run``, ``validate``, ``info``, ``test`` run and print
  (their command line: :mod:`vga_fmu.cli.cosim`, :mod:`vga_fmu.cli.test`).

Imports numpy, PyYAML and fmpy: not bundled into the FMUs' use.
"""

from .component import CosimError
from .run import RunResult, run_scenario
from .scenario import Scenario, ScenarioError, load_scenario

__all__ = ["run_scenario", "RunResult", "load_scenario", "Scenario", "ScenarioError", "CosimError"]
