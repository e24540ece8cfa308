"""The paper's analysis through the product: figure computations, plots and ``vga-fmu paper``.

* :mod:`.figures`: Figs. 4-7 as numpy structured arrays (library calls only;
  Fig. 6 simulated through the ``VgaDrive`` FMU);
* :mod:`.power`: Fig. 11 from the master's scenario and the Fig. 12 power sweep;
* :mod:`.plots`: PNGs on the paper's axes and units;
* :mod:`.paper`: the ``vga-fmu paper`` command;

Needs numpy and matplotlib (not bundled into the FMUs).
"""
