"""Design studies: parameter sweeps, optimisation problems and optimisers, and the executors they run on.

The design layer sits on the analysis and criteria layers: every design is assessed by
:func:`symride.assess_ride`, and studies run their independent evaluations through one executor
seam (:mod:`symride.design.executor`).

The package's names are imported on first use (listed in ``__init__.pyi`` beside this file, read by
``lazy_loader.attach_stub`` and by static tools), so importing one module of the design layer (the
problems to list them, the executors) does not import the others (the optimiser's scipy.stats).
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
