"""symride: ride analysis and design of off-road vehicle operator suspensions.

The pipeline reads as the package layout::

    symbolic model (symride.symbolic, symride.modelfile)   SymPy only
      -> codegen (symride.codegen)                          lambdify with cse
      -> numeric model (symride.numeric)                    numpy arrays
      -> analysis (symride.analysis)                        modes, FRF, PSD
      -> excitations (symride.excitation)                   input spectra, time histories
      -> nonlinear (symride.nonlinear)                      equivalent linearization, time integration
      -> criteria (symride.criteria), ride (symride.ride)   ISO 2631 1985 / 1997
      -> design (symride.design)                            sweeps, problems, optimisers; serial / process / Dask
      -> report / CLI (symride.report, symride.cli)

Examples
--------
>>> import symride
>>> model = symride.load("cab5")
>>> [round(m.frequency_hz, 2) for m in model.numeric("optimal").modes()]
[0.39, 0.45, 1.04, 1.09, 1.32]
"""

import lazy_loader

from ._version import __version__ as __version__

# The public API is listed in __init__.pyi beside this file (what static tools read) and imported from it on
# first use (lazy_loader.attach_stub: a module __getattr__), so ``import symride`` and the command line start
# in a fraction of a second instead of importing SymPy, python-control, scipy, matplotlib and numba up front.
__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
