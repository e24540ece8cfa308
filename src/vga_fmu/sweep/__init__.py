"""Parameter sweeps: one scenario over a grid or a list of values, points in parallel.

A sweep (docs/sweeps.md) names a scenario, a *point function* and the points.
Each point is a dict of values; the point function maps (values, scenario) to a
dict of metrics (floats). The default point function runs the co-simulation
master's ``run_scenario`` with the values as overrides and returns the
scenario's summary metrics.

The package, one module per concern:

* :mod:`.spec`: the sweep file, validated (:class:`Sweep`, :func:`from_dict`, :func:`load`);
* :mod:`.cache`: point keys, cache entries and the output folder's marker;
* :mod:`.engine`: :func:`run` (the points not cached, the table, the plot) and the progress bar;
* :mod:`.executors`: local worker processes or a Dask distributed cluster;
* :mod:`.plot`: ``sweep.png``;
* :mod:`.points`: the package's own point functions;
* its command line, ``vga-fmu sweep``: :mod:`vga_fmu.cli.sweep`.

Every name below is importable from ``vga_fmu.sweep`` as before the split, and
the point functions keep their names ``vga_fmu.sweep:scenario_point`` and
``vga_fmu.sweep:kinematics_point``.
"""

from .cache import (CACHE_VERSION, MARKER, NONFINITE, FolderLock, OutputError, check_out_dir, code_digest,
                    encode_metrics, marker_sweep, point_key, read_entry, scenario_digest)
from .engine import Progress, SweepResult, read_table, run, table
from .executors import WATCHDOG_PERIOD, default_workers, end_with_parent
from .plot import plot
from .points import ROAD_KEYS, kinematics_point, ride_point, road_point, road_scenario, scenario_point
from .spec import DEFAULT_POINT, OWN_POINTS, Sweep, SweepError, from_dict, load, resolve_point

__all__ = [
    "CACHE_VERSION", "DEFAULT_POINT", "MARKER", "NONFINITE", "OWN_POINTS", "WATCHDOG_PERIOD",
    "FolderLock", "encode_metrics", "marker_sweep", "read_entry",
    "OutputError", "Progress", "Sweep", "SweepError", "SweepResult",
    "check_out_dir", "code_digest", "default_workers", "end_with_parent", "from_dict",
    "kinematics_point", "load", "plot", "point_key", "read_table", "resolve_point", "run",
    "scenario_digest", "scenario_point", "table", "ROAD_KEYS", "road_point", "ride_point", "road_scenario",
]
