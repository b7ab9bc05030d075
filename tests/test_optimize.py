"""Optimisation: Hooke-Jeeves and the penalty against known minima, problems as data, multi-start, executors."""

import dataclasses
import json
import math
import re

import numpy as np
import pytest
from numpy.testing import assert_allclose

import symride
from symride.cli import main
from symride.design import OPTIMIZERS, ProblemError, bundled_problems, get_optimizer, load_problem, optimize
from symride.design.optimize import MAX_DEPENDENCY_DEPTH
from symride.design.optimizers import Optimizer, OptimizerError, RawResult, hooke_jeeves, register_optimizer
from symride.design.pareto import pareto_front
from symride.design.problems import Constraint, Objective, ProblemEvaluator, objective_kinds
from symride.modelfile.files import bundled_dir


def rosenbrock(u):
    x, y = 4 * u[0] - 2, 4 * u[1] - 2
    return (1 - x) ** 2 + 100 * (y - x * x) ** 2


@pytest.mark.parametrize("start", [(0.1, 0.9), (0.2, 0.2), (0.9, 0.1)], ids=["upper-left", "low", "lower-right"])
def test_hooke_jeeves_finds_the_rosenbrock_minimum(start):
    u, f, _, status = hooke_jeeves(rosenbrock, np.array(start), min_step=1e-7, max_evaluations=40000)
    assert status == "converged"
    assert_allclose(4 * u - 2, [1.0, 1.0], atol=2e-3)
    assert f < 1e-5


def quadratic(u):
    """min (x - 0.8)^2 + (y - 0.8)^2 subject to x + y <= 1: the optimum is (0.5, 0.5), objective 0.18."""
    return (u[0] - 0.8) ** 2 + (u[1] - 0.8) ** 2, np.array([1.0 - u[0] - u[1]])


@pytest.mark.parametrize("method", sorted(OPTIMIZERS), ids=sorted(OPTIMIZERS))
def test_every_optimizer_solves_the_constrained_quadratic(method):
    raw = get_optimizer(method).minimize(quadratic, np.array([0.1, 0.2]), seed=3)
    assert raw.status == "converged", raw.message
    assert_allclose(raw.u, [0.5, 0.5], atol=5e-3)
    assert_allclose(raw.objective, 0.18, atol=5e-3)
    assert raw.evaluations > 0 and raw.history


def test_the_thesis_fixed_penalty_form():
    """Eq. 6.25: U + 1e20 sum <g>: the pattern search stays feasible and stops on the constraint."""
    raw = get_optimizer("hooke-jeeves", penalty="fixed").minimize(quadratic, np.array([0.1, 0.2]))
    assert raw.status == "converged" and raw.u.sum() <= 1.0 + 1e-12
    assert_allclose(raw.u, [0.5, 0.5], atol=2e-3)


def test_no_feasible_point_is_a_result_not_an_exception():
    raw = get_optimizer("hooke-jeeves").minimize(
        lambda u: (float(u.sum()), np.array([-1.0 - u[0]])), np.array([0.5, 0.5])
    )
    assert raw.status == "infeasible" and "no feasible point" in raw.message


def test_a_design_whose_linearization_did_not_converge_is_not_feasible():
    ev = ProblemEvaluator(load_problem("lateral_seat_1"))
    e = ev({"Fy": 30.0, "Cy": 3000.0, "Ky": 1700.0})
    assert e.converged
    met = [{**c, "g": 1.0} for c in e.constraints]
    assert type(e)(e.values, e.objective, met).feasible
    assert not type(e)(e.values, e.objective, met, converged=False).feasible


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"penalty": "soft"}, "penalty must be"),
        ({"step": 0.0}, "min_step < step"),
        ({"max_evaluations": 3}, "max_evaluations"),
    ],
    ids=["penalty", "step", "evaluations"],
)
def test_bad_optimizer_options(options, message):
    with pytest.raises(OptimizerError, match=message):
        get_optimizer("hooke-jeeves", **options)


def test_unknown_optimizer_lists_the_valid_ones():
    with pytest.raises(OptimizerError, match="valid: hooke-jeeves"):
        get_optimizer("simplex")


# ---------------------------------------------------------------- problems as data
@pytest.mark.parametrize("name", bundled_problems(), ids=bundled_problems())
def test_bundled_problems_load_and_evaluate_at_the_thesis_optimum(name):
    p = load_problem(name)
    assert p.thesis and p.thesis_optimum and set(p.thesis_optimum) <= set(p.variables) | set(p.equal)
    equal = {k: p.thesis_optimum.get(k, 8974.0) for k, v in p.equal.items() if isinstance(v, dict)}
    if name == "cab_seat_bounce":
        equal = {k: load_problem("cab5_roll").thesis_optimum[k] for k in p.equal}
    e = ProblemEvaluator(p, equal)({k: p.thesis_optimum[k] for k in p.variables})
    assert math.isfinite(e.objective) and e.objective >= 0 and e.constraints


BASE = """
name = "p"
model = "seat_lateral"
set = "optimal"
excitation = "silsoe_approx"
[variables]
Ky = [1200.0, 10000.0]
[objective]
kind = "peak_psd"
axis = "lateral"
band = [0.1, 2.0]
"""


@pytest.mark.parametrize(
    ("extra", "replace", "message"),
    [
        ("", ("Ky = [1200.0, 10000.0]", "Ky = [10000.0, 1200.0]"), "low < high"),
        ("", ("Ky = [1200.0, 10000.0]", "Kyy = [1.0, 2.0]"), "unknown design variable 'Kyy'"),
        ("", ("Ky = [1200.0, 10000.0]", "Ky = [-5.0, 2.0]"), "must be >= 0"),
        ("", ('kind = "peak_psd"', 'kind = "best"'), "objective kind must be one of"),
        ("", ('axis = "lateral"', 'axis = "roll"'), "no operator axis 'roll'"),
        ("[equal]\nKy = 2000.0\n", ("", ""), "both a design variable and held equal"),
        ('[[constraints]]\nkind = "rms_travel"\nlink = "nope"\nmax = 0.1\n', ("", ""), "reads a link"),
        ('[[constraints]]\nkind = "rms_travel"\nlink = "isolator"\n', ("", ""), "needs max, min"),
        ("colour = 1\n", ("", ""), "unknown key"),
        ("hours = 100.0\n", ("", ""), "hours"),
    ],
    ids=[
        "reversed-bounds",
        "unknown-variable",
        "negative-stiffness",
        "objective-kind",
        "axis",
        "equal-variable",
        "constraint-link",
        "constraint-bound",
        "unknown-key",
        "hours",
    ],
)
def test_malformed_problems_name_the_fault(tmp_path, extra, replace, message):
    path = tmp_path / "p.toml"
    top = extra.startswith(("colour", "hours"))
    path.write_text(extra + BASE.replace(*replace) if top else BASE.replace(*replace) + extra)
    with pytest.raises(ProblemError, match=message):
        load_problem(path)


def test_problem_errors_carry_the_file_and_line(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text(BASE.replace("Ky = [1200.0, 10000.0]", "Ky = [10000.0, 1200.0]"))
    with pytest.raises(ProblemError, match=r"p\.toml:7: Ky"):
        load_problem(path)


def test_unknown_problem_lists_the_bundled_ones():
    with pytest.raises(ProblemError, match="did you mean bounce_seat"):
        load_problem("bounce_seta")


def test_a_start_outside_the_bounds_is_clipped(tmp_path):
    """The first start is the set's value (Ky = 1700) clipped into [3000, 10000]."""
    path = tmp_path / "p.toml"
    path.write_text(BASE.replace("Ky = [1200.0, 10000.0]", "Ky = [3000.0, 10000.0]"))
    r = optimize(path, options={"max_evaluations": 30})
    assert r.starts[0]["start"]["Ky"] == pytest.approx(3000.0)


def test_an_infeasible_problem_reports_its_worst_constraint(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text(BASE + '[[constraints]]\nkind = "rms_travel"\nlink = "isolator"\nmax = 1e-6\n')
    r = optimize(path, options={"max_evaluations": 60})
    assert r.status == "infeasible" and not r.feasible and "rms_travel(isolator)" in r.message


# ---------------------------------------------------------------- multi-start and executors
@pytest.fixture(scope="module")
def lateral_serial():
    return optimize("lateral_seat_2", starts=3, seed=2)


@pytest.mark.slow
def test_multi_start_reports_every_start(lateral_serial):
    r = lateral_serial
    assert len(r.starts) == 3 and r.evaluations == sum(s["evaluations"] for s in r.starts)
    assert len({tuple(s["start"].values()) for s in r.starts}) == 3  # three different starts
    assert r.status == ("converged" if r.feasible else "infeasible")
    assert (r.distinct_optima == 0) == (r.starts_at_best == 0) == (not r.feasible)
    assert set(r.active_bounds) <= set(r.optimum) and r.penalty == "fixed"
    assert r.thesis is not None and set(r.thesis["values"]) == {"Ky", "Cy", "Fy"}


@pytest.mark.slow
def test_processes_give_the_serial_optimum(lateral_serial):
    r = optimize("lateral_seat_2", starts=3, seed=2, executor="processes", workers=2)
    assert r.optimum == lateral_serial.optimum and r.objective == lateral_serial.objective


@pytest.mark.slow
def test_dask_gives_the_serial_optimum(lateral_serial):
    distributed = pytest.importorskip("distributed", reason="the dask extra is not installed")
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        r = optimize("lateral_seat_2", starts=3, seed=2, executor="dask", client=client)
    assert r.optimum == lateral_serial.optimum and r.objective == lateral_serial.objective


@pytest.mark.slow
def test_dependencies_are_solved_first():
    r = optimize("pitch_bounce_isolator", options={"max_evaluations": 150})
    assert "roll_isolator" in r.dependencies
    assert r.values["Ke"] == pytest.approx(r.dependencies["roll_isolator"].optimum["Ke"])


def test_result_json_and_plot(lateral_serial):
    data = json.loads(json.dumps(lateral_serial.as_dict(), allow_nan=False))
    assert set(data) >= {"optimum", "objective", "constraints", "evaluations", "seconds", "status", "message"}
    ax = lateral_serial.plot().axes[0]
    assert ax.get_title() and ax.get_xlabel() and ax.get_ylabel()


@pytest.mark.slow
def test_optimize_and_problems_commands(capsys):
    assert main(["problems", "--json"]) == 0
    assert {p["name"] for p in json.loads(capsys.readouterr().out)["problems"]} == set(bundled_problems())
    assert main(["optimize", "seat_lateral", "--problem", "lateral_seat_2", "--max-evaluations", "200", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["problem"] == "lateral_seat_2" and data["constraints"][0]["margin"] is not None
    assert main(["optimize", "cab5", "--problem", "lateral_seat_2"]) == 2
    assert "not 'cab5'" in capsys.readouterr().err
    assert main(["optimize", "--problem", "bounce_seat", "--method", "simplex"]) == 2
    assert "valid: hooke-jeeves" in capsys.readouterr().err


def test_starts_are_bounded():
    with pytest.raises(ProblemError, match="starts must be"):
        optimize("lateral_seat_2", starts=0)
    assert symride.optimize is optimize


@pytest.mark.slow
@pytest.mark.parametrize("name", bundled_problems(), ids=bundled_problems())
def test_bundled_problems_multi_start_keeps_the_best_and_reports_it_consistently(name):
    """Two seeded starts: the result is the best feasible start (or, with none feasible, status infeasible
    and a message naming the worst constraint); its bounds and margins are those of its optimum; the
    thesis' design is evaluated beside it; the penalty is the problem's (eq. 6.25 for the thesis')."""
    p = load_problem(name)
    r = optimize(name, starts=2, seed=1, options={"max_evaluations": 60, "random_points": 4})
    assert r.penalty == p.penalty == "fixed"
    feasible = [s["objective"] for s in r.starts if s["feasible"]]
    assert r.feasible == bool(feasible) == (r.status != "infeasible")
    if feasible:
        assert r.objective == min(feasible)
    else:
        assert "no feasible point" in r.message
    for k, side in r.active_bounds.items():
        assert r.optimum[k] == pytest.approx(
            p.variables[k][0 if side == "low" else 1], abs=1e-6 * (p.variables[k][1] - p.variables[k][0])
        )
    assert all(c["margin"] == c["g"] for c in r.constraints)
    assert r.thesis is not None and math.isfinite(r.thesis["objective"])


@pytest.fixture(scope="module")
def front():
    return symride.pareto_front("bounce_seat", "peak_travel_psd(suspension)", points=4, objective="weighted_rms")


@pytest.mark.slow
def test_pareto_front_is_monotone(front):
    """Allowing a larger travel PSD cannot make the best ride worse; each feasible optimum keeps within its
    limit."""
    feasible = [p for p in front.points if p["feasible"]]
    assert len(feasible) >= 2
    objectives = [p["objective"] for p in feasible]
    assert all(b <= a * (1 + 1e-6) for a, b in zip(objectives, objectives[1:]))
    assert all(p["value"] <= p["limit"] * (1 + 1e-5) for p in feasible)
    assert set(front.references) == {"thesis optimum", "set 'optimal'"}
    ax = front.plot().axes[0]
    assert ax.get_title() and "peak_travel_psd" in ax.get_xlabel() and ax.get_ylabel()


@pytest.mark.slow
def test_pareto_command(capsys):
    assert main(["optimize", "--problem", "lateral_seat_2", "--pareto", "3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["points"]) == 3 and data["constraint"] == "peak_travel_psd(isolator)"
    assert main(["optimize", "--problem", "lateral_seat_2", "--trade", "x"]) == 2
    with pytest.raises(ProblemError, match="matches 0"):
        symride.pareto_front("bounce_seat", "peak_psd(nothing)")


# ---------------------------------------------------------------- issue 22: problem files and their dependencies
def _problem(name, variable="Ky", equal="", model="seat_lateral", objective="peak_psd", extra=""):
    return (
        f'name = "{name}"\nmodel = "{model}"\nset = "optimal"\nexcitation = "silsoe_approx"\n'
        f"[variables]\n{variable} = {'[1200.0, 10000.0]' if variable == 'Ky' else '[100.0, 800.0]'}\n"
        + (f"[equal]\n{equal}\n" if equal else "")
        + f'[objective]\nkind = "{objective}"\naxis = "lateral"\nband = [0.1, 2.0]\n'
        + extra
    )


@pytest.mark.parametrize(
    "files, start, chain",
    [
        (
            {
                "a.toml": ("a", "Ky", 'Cy = { problem = "b.toml" }'),
                "b.toml": ("b", "Cy", 'Ky = { problem = "a.toml" }'),
            },
            "a.toml",
            ["a", "b", "a"],
        ),
        ({"a.toml": ("a", "Ky", 'Cy = { problem = "./a.toml" }')}, "a.toml", ["a", "a"]),
        (
            {
                "a.toml": ("p", "Ky", 'Cy = { problem = "b.toml" }'),
                "b.toml": ("p", "Cy", 'Ky = { problem = "c.toml" }'),
                "c.toml": ("p", "Ky", 'Cy = { problem = "a.toml" }'),
            },
            "a.toml",
            ["p", "p", "p", "p"],
        ),
        (
            {
                "a.toml": ("a", "Ky", 'Cy = { problem = "sub/b.toml" }'),
                "sub/b.toml": ("b", "Cy", 'Ky = { problem = "../a.toml" }'),
            },
            "a.toml",
            ["a", "b", "a"],
        ),
    ],
    ids=["two-files", "itself-by-path", "three-same-names", "through-a-folder"],
)
def test_cyclic_dependencies_are_found_by_path(tmp_path, monkeypatch, files, start, chain):
    for rel, (name, variable, equal) in files.items():
        (tmp_path / rel).parent.mkdir(exist_ok=True)
        (tmp_path / rel).write_text(_problem(name, variable, equal))
    monkeypatch.chdir(tmp_path.parent)  # relative references follow the file, not the cwd
    with pytest.raises(ProblemError, match="in a cycle: ") as info:
        optimize(str(tmp_path / start))
    text = str(info.value)
    assert text.split("in a cycle: ")[1].count(" -> ") == len(chain) - 1
    assert [part.split(" (")[0] for part in text.split("in a cycle: ")[1].split(" -> ")] == chain
    assert str((tmp_path / start).resolve()) in text


def test_a_chain_of_dependencies_is_bounded(tmp_path):
    for i in range(MAX_DEPENDENCY_DEPTH + 1):
        variable = "Ky" if i % 2 == 0 else "Cy"
        other = "Cy" if variable == "Ky" else "Ky"
        (tmp_path / f"p{i}.toml").write_text(_problem(f"p{i}", variable, f'{other} = {{ problem = "p{i + 1}.toml" }}'))
    (tmp_path / f"p{MAX_DEPENDENCY_DEPTH + 1}.toml").write_text(_problem("last"))
    with pytest.raises(ProblemError, match=f"a chain of more than {MAX_DEPENDENCY_DEPTH}: p0 -> p1"):
        optimize(str(tmp_path / "p0.toml"))


@pytest.mark.slow
def test_same_names_in_different_files_are_not_a_cycle(tmp_path):
    (tmp_path / "a.toml").write_text(_problem("p", "Ky", 'Cy = { problem = "b.toml" }'))
    (tmp_path / "b.toml").write_text(_problem("p", "Cy"))
    r = optimize(str(tmp_path / "a.toml"), options={"max_evaluations": 40})
    (dep,) = r.dependencies.values()
    assert dep.problem == "p" and r.values["Cy"] == dep.values["Cy"] and 100.0 <= r.values["Cy"] <= 800.0


def test_a_problems_model_file_is_read_from_its_folder(tmp_path, monkeypatch):
    folder = tmp_path / "study"
    folder.mkdir()
    (folder / "seat.toml").write_text((bundled_dir() / "seat_lateral.toml").read_text())
    (folder / "p.toml").write_text(_problem("p", model="seat.toml"))
    (tmp_path / "seat.toml").write_text("not a model")  # the cwd's file of that name is not the one
    monkeypatch.chdir(tmp_path)
    p = load_problem("study/p.toml")
    assert p.model == str(folder.absolute() / "seat.toml")
    assert ProblemEvaluator(p)({"Ky": 3000.0}).objective > 0


@pytest.mark.parametrize(
    "objective",
    ["sideways", "SEAT", "", "rms", "seat "],
    ids=["sideways", "upper-case", "empty", "rms", "trailing-space"],
)
def test_the_front_refuses_unknown_objective_kinds(objective):
    # the kinds of their own, then the criteria table's numeric spectrum criteria (weighted_rms, seat, vdv, ...)
    with pytest.raises(
        ProblemError, match=re.escape(f"objective kind must be one of {', '.join(objective_kinds())}, got")
    ):
        pareto_front("bounce_seat", points=2, objective=objective)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"kind": "sideways", "axis": "vertical"}, "objective kind must be one of"),
        ({"kind": "vdv", "axis": None, "output": "z1"}, "a vdv objective reads an operator axis"),
        ({"kind": "seat", "axis": "sideways"}, "unknown operator axis 'sideways'"),
        ({"kind": "rss_iso", "axis": "pitch"}, "rss_iso needs a translational axis"),
    ],
    ids=["kind", "vdv-output", "axis", "rss-rotational"],
)
def test_objectives_are_checked_wherever_they_are_made(kwargs, message):
    with pytest.raises(ProblemError, match=message):
        Objective(**kwargs)


def test_the_cli_refuses_an_unknown_front_objective(capsys):
    assert main(["optimize", "--problem", "bounce_seat", "--pareto", "3", "--objective", "anything"]) == 2
    err = capsys.readouterr().err
    assert "objective kind must be one of" in err and "anything" in err


@pytest.mark.parametrize(
    "extra, message",
    [
        ('[[constraints]]\nkind = "rms_travel"\nlink = "isolator"\nmin = 0.2\nmax = 0.1\n', "min 0.2 > max 0.1"),
        ('[[constraints]]\nkind = "peak_psd"\naxis = "lateral"\nmin = 5.0\nmax = 1.0\n', "min 5 > max 1"),
        ('[[constraints]]\nkind = "rms_travel"\nlink = "isolator"\nmax = true\n', "must be positive numbers"),
        ('[[constraints]]\nkind = "rms_travel"\nlink = "isolator"\nmax = nan\n', "must be positive numbers"),
        ("constraints = [1, 2]\n", "must be a table"),
        ('[[constraints]]\nkind = "peak_psd"\naxis = "sideways"\nmax = 1.0\n', "unknown operator axis 'sideways'"),
        ("[thesis_optimum]\nKy = true\n", "thesis_optimum"),
        ("[thesis_optimum]\nKy = nan\n", "thesis_optimum"),
    ],
    ids=[
        "rms-min-over-max",
        "peak-min-over-max",
        "bool-max",
        "nan-max",
        "constraints-not-tables",
        "constraint-axis",
        "bool-optimum",
        "nan-optimum",
    ],
)
def test_malformed_constraints_name_the_fault(tmp_path, extra, message):
    path = tmp_path / "p.toml"
    text = _problem("p", extra=extra) if not extra.startswith("constraints =") else extra + _problem("p")
    path.write_text(text)
    with pytest.raises(ProblemError, match=message):
        load_problem(path)


@pytest.mark.parametrize(
    "top, message",
    [("equal = 5\n", r"\[equal\] must be a table"), ("thesis_optimum = [1]\n", r"\[thesis_optimum\] must be a table")],
    ids=["equal", "thesis-optimum"],
)
def test_tables_that_are_not_tables_are_refused(tmp_path, top, message):
    path = tmp_path / "p.toml"
    path.write_text(top + _problem("p"))
    with pytest.raises(ProblemError, match=message):
        load_problem(path)


@pytest.mark.parametrize("kwargs", [{"min": 2.0, "max": 1.0}, {"kind": "rms", "max": 1.0}], ids=["min-max", "kind"])
def test_constraints_are_checked_when_made(kwargs):
    with pytest.raises(ProblemError, match="min 2 > max 1|constraint kind must be one of"):
        Constraint(**{"kind": "rms_travel", "target": "isolator", **kwargs})


@pytest.mark.parametrize(
    "change, message",
    [
        ({"objective": Objective("peak_psd", "pitch")}, "has no operator axis 'pitch' \\(its axes: lateral\\)"),
        ({"objective": Objective("peak_psd", None, "nope")}, "objective: unknown output 'nope'"),
        ({"constraints": (Constraint("rms_travel", "nope", max=0.1),)}, "unknown target 'nope' \\(valid: "),
        ({"constraints": (Constraint("natural_frequency", "z9", min=1.0),)}, "unknown target 'z9' \\(valid: y1"),
        ({"constraints": (Constraint("peak_psd", "vertical", max_floor_ratio=1.0),)}, "unknown target 'vertical'"),
        ({"set": "nope"}, "has no set 'nope' \\(valid: "),
    ],
    ids=["objective-axis", "objective-output", "link", "coordinate", "floor-axis", "set"],
)
def test_a_problem_made_in_python_is_checked_by_its_evaluator(tmp_path, change, message):
    (tmp_path / "p.toml").write_text(_problem("p"))
    with pytest.raises(ProblemError, match=message):
        ProblemEvaluator(dataclasses.replace(load_problem(tmp_path / "p.toml"), **change))


@pytest.mark.parametrize(
    "constraint",
    [True, 1.0, None, 5, -1, "nope"],
    ids=["bool", "float", "none", "index-5", "index-minus-1", "unknown-label"],
)
def test_the_front_refuses_a_constraint_it_cannot_trade(constraint):
    with pytest.raises(ProblemError, match="constraint"):
        pareto_front("bounce_seat", constraint, points=2)


# ---------------------------------------------------------------- an optimiser from outside the package
class CoordinateSearch(Optimizer):
    """A seeded compass search written as a user would: the contract of :class:`Optimizer`, nothing more."""

    name = "coordinate-search"

    def __init__(self, *, max_evaluations: int = 300, step: float = 0.25):
        if not 0 < step <= 0.5:
            raise OptimizerError(f"step must be in (0, 0.5], got {step!r}")
        self.max_evaluations, self.step = max_evaluations, step

    def minimize(self, evaluate, u0, seed=0):
        n = [0]

        def penalised(u):
            n[0] += 1
            f, g = evaluate(np.clip(u, 0.0, 1.0))
            return f + 1e6 * float(np.sum(np.minimum(g, 0.0) ** 2))

        best, fbest, step = np.clip(np.asarray(u0, float), 0, 1), None, self.step
        fbest = penalised(best)
        while step > 1e-3 and n[0] < self.max_evaluations - 2 * best.size:
            moved = False
            for i in range(best.size):
                for sign in (1.0, -1.0):
                    trial = best.copy()
                    trial[i] = min(max(trial[i] + sign * step, 0.0), 1.0)
                    ft = penalised(trial)
                    if ft < fbest:
                        best, fbest, moved = trial, ft, True
                        break
            if not moved:
                step /= 2
        f, g = evaluate(best)
        return RawResult(best, float(f), 0, n[0] + 1, "converged" if step <= 1e-3 else "max_evaluations", "")


@pytest.fixture
def coordinate_search():
    register_optimizer(CoordinateSearch.name, CoordinateSearch)
    yield CoordinateSearch.name
    del OPTIMIZERS[CoordinateSearch.name]


def test_an_optimizer_registered_from_outside_solves_the_quadratic_as_the_bundled_ones(coordinate_search):
    def evaluate(u):  # min (x-0.3)^2 + (y-0.8)^2 subject to x + y <= 1: at (0.25, 0.75)
        return float((u[0] - 0.3) ** 2 + (u[1] - 0.8) ** 2), np.array([1.0 - u[0] - u[1]])

    raw = get_optimizer(coordinate_search, max_evaluations=2000).minimize(evaluate, np.array([0.5, 0.5]))
    assert_allclose(raw.u, [0.25, 0.75], atol=2e-3)
    assert raw.evaluations <= 2000


def test_an_optimizer_registered_from_outside_works_in_optimize_the_front_and_the_cli(coordinate_search, capsys):
    result = optimize("longitudinal_seat", coordinate_search, options={"max_evaluations": 120})
    hj = optimize("longitudinal_seat", "hooke-jeeves")
    assert result.method == coordinate_search and result.evaluations <= 120 + 1
    assert result.feasible and hj.feasible and result.objective == pytest.approx(hj.objective, rel=0.02)
    front = pareto_front("longitudinal_seat", points=2, method=coordinate_search, options={"max_evaluations": 30})
    assert len(front.points) == 2
    assert (
        main(
            [
                "optimize",
                "--problem",
                "longitudinal_seat",
                "--method",
                coordinate_search,
                "--max-evaluations",
                "120",
                "--json",
            ]
        )
        == 0
    )
    data = json.loads(capsys.readouterr().out)
    assert data["method"] == coordinate_search
    assert data["objective"] == pytest.approx(result.objective, rel=1e-12)


@pytest.mark.parametrize("layer", ["get_optimizer", "optimize", "pareto", "cli"])
def test_an_unknown_optimizer_is_refused_in_every_layer(layer, capsys):
    message = "unknown optimizer 'simplex' (valid: hooke-jeeves"
    if layer == "cli":
        assert main(["optimize", "--problem", "lateral_seat_2", "--method", "simplex"]) == 2
        assert message in capsys.readouterr().err
        return
    call = {
        "get_optimizer": lambda: get_optimizer("simplex"),
        "optimize": lambda: optimize("lateral_seat_2", "simplex"),
        "pareto": lambda: pareto_front("lateral_seat_2", points=2, method="simplex"),
    }[layer]
    with pytest.raises(OptimizerError, match=re.escape(message)):
        call()


@pytest.mark.parametrize(
    ("name", "factory", "message"),
    [
        ("hooke-jeeves", CoordinateSearch, "registered already"),
        ("Coordinate Search", CoordinateSearch, "lower-case words joined by hyphens"),
        ("", CoordinateSearch, "lower-case words"),
        ("x" * 41, CoordinateSearch, "at most 40"),
        ("coordinate-search", 42, "must be an Optimizer subclass"),
    ],
    ids=["taken", "spaces", "empty", "too-long", "not-callable"],
)
def test_register_optimizer_refuses_bad_registrations(name, factory, message):
    before = dict(OPTIMIZERS)
    with pytest.raises(OptimizerError, match=message):
        register_optimizer(name, factory)
    assert OPTIMIZERS == before


def test_a_factory_that_returns_no_optimizer_is_refused():
    register_optimizer("not-an-optimizer", lambda **o: object())
    try:
        with pytest.raises(OptimizerError, match="returned object, not an Optimizer"):
            get_optimizer("not-an-optimizer")
    finally:
        del OPTIMIZERS["not-an-optimizer"]


def test_an_optimizer_must_implement_minimize():
    class Incomplete(Optimizer):
        name = "incomplete"

    with pytest.raises(TypeError, match="abstract"):
        Incomplete()


def test_hooke_jeeves_random_search_stays_within_the_evaluation_budget():
    calls = [0]

    def evaluate(u):
        calls[0] += 1
        return float(np.sum((u - 0.37) ** 2)), np.zeros(0)

    raw = get_optimizer("hooke-jeeves", max_evaluations=30, random_points=40).minimize(evaluate, np.array([0.9, 0.1]))
    assert calls[0] <= 30 and raw.evaluations <= 30
