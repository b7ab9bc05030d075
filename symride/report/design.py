"""Report content of the design studies: the thesis' sensitivity rows and the bundled problems' optima.

Only consumes results (:func:`symride.identify.compare_study`,
:func:`symride.design.optimize`, ride assessments at the optima) and the
plots they draw.
"""

from __future__ import annotations

from ..design.optimize import optimize
from ..design.problems import bundled_problems, load_problem
from ..excitation.library import get_excitation
from ..identify import THESIS_STUDIES, compare_study, read_study
from ..model import Model
from ..plotting import figure_svg
from ..ride import assess_ride

__all__ = ["design_context"]

_TABLES = {"table5.1": "Table 5.1", "table5.2": "Table 5.2", "table5.3": "Table 5.3"}


def design_context(model: Model, excitation: str = "thesis_fit", starts: int = 1) -> dict | None:
    """The sensitivity rows of the thesis' tables for *model* under *excitation*, and each bundled problem
    of the model solved (optimum against the thesis', ride at the optimum, convergence); None when the model
    has neither."""
    rows = []
    for key, title in _TABLES.items():
        data = [d for d in read_study(THESIS_STUDIES[key]) if d.model == model.name]
        if data:
            comp = compare_study(data, get_excitation(excitation))
            rows += [{**r, "table": title} for r in comp.table()]
    problems = []
    solved: dict = {}
    for name in bundled_problems():
        p = load_problem(name)
        if p.model != model.name:
            continue
        r = optimize(p, starts=starts, solved=solved)
        solved[name] = r
        ride = assess_ride(model, p.excitation, p.set, hours=p.hours, method=p.method, n_freq=400, params=r.values)
        problems.append(
            {
                "problem": p,
                "result": r,
                "ride_plot": figure_svg(ride.plot((1.0, 2.5, 4.0, 8.0))),
                "convergence_plot": figure_svg(r.plot()),
            }
        )
    if not rows and not problems:
        return None
    trends = [r for r in rows if r["trend"]]
    return {
        "excitation": excitation,
        "rows": rows,
        "problems": problems,
        "trends_agree": sum(r["trend"] == "agrees" for r in trends),
        "trends": len(trends),
    }
