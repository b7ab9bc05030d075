"""The criteria modules, imported on first use (see __init__.py)."""

from . import iso2631_1985 as iso2631_1985
from . import iso2631_1997 as iso2631_1997
from . import table as table
