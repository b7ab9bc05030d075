"""A module imported on first attribute access, for symride's own heavy modules.

``lazy_loader.load`` (used for third-party packages such as python-control
and matplotlib) puts a placeholder into ``sys.modules``; for a submodule of
symride that placeholder hides the real import from a later ``import
symride.x.y`` (the package attribute is never set).  :class:`LazyModule`
keeps nothing in ``sys.modules`` and imports normally on first use.
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = ["LazyModule"]


class LazyModule:
    """Stand-in for the module *name*: the first attribute access imports it.

    Examples
    --------
    >>> json = LazyModule("json")
    >>> json.dumps([1])
    '[1]'
    """

    def __init__(self, name: str):
        self._name = name

    def _load(self) -> ModuleType:
        return importlib.import_module(self._name)

    def __getattr__(self, attr: str):
        return getattr(self._load(), attr)

    def __repr__(self) -> str:
        return f"<LazyModule {self._name}>"
