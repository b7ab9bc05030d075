"""Ride criteria: ISO 2631 (1985) FDP boundaries, ISO 2631-1:1997 weightings, and the criteria table
(:mod:`symride.criteria.table`: every criterion a ride reports, one module each).

The modules are attributes of the package imported on first use (listed in ``__init__.pyi`` beside this
file, read by ``lazy_loader.attach_stub`` and by static tools): ``symride.iso2631_1985`` resolves through
them without importing the other.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach_stub(__name__, __file__)
