"""The ``symride`` commands of studies and design: identify, sweep (their contract: docs/cli.md).

Each command imports the modules it uses in its own body (start-up time: ``symride problems --help`` loads
none of the design layer).
"""

from __future__ import annotations

import contextlib
import logging
import shutil
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ._cli_common import CLIError, _add_json, _emit, _parse_sets, _sub
from ._io import check_output_file, excerpt
from .nonlinear.methods import IDENTIFY_METHODS, METHODS

__all__ = ["add_commands"]


def _parse_form(text: str):
    """``AXIS:LO-HI[,LO-HI...]`` -> PeakForm (one peak per range, Hz)."""
    from . import identify as _identify

    try:
        axis, ranges = text.split(":", 1)
        peaks = tuple(tuple(float(x) for x in r.split("-")) for r in ranges.split(","))
        if not axis or any(len(p) != 2 for p in peaks):
            raise ValueError
    except ValueError:
        raise CLIError(
            f"--form must be AXIS:LOW-HIGH[,LOW-HIGH...] (peak centre ranges in Hz), got {excerpt(text)}"
        ) from None
    return _identify.PeakForm(axis.strip(), peaks)


def _study_rows(name: str) -> list:
    """Rows of a study file or of the bundled thesis studies (``thesis`` = all of them)."""
    from . import identify as _identify

    return _identify.study_data(name)


def _print_rows(result) -> None:
    print(f"  {'row':<44} {'thesis':>9} {'ours':>9}  trend")
    for r in result.table():
        rel = "" if r["relation"] == "=" else r["relation"]
        mark = "" if r["satisfied"] is None else ("  (met)" if r["satisfied"] else "  (NOT met)")
        status = "" if r["trend_status"] in (None, "firm") else f" ({r['trend_status']})"
        print(
            f"  {r['label'][:44]:<44} {rel:>1}{r['stated']:8.3g} {r['predicted']:9.3g}  {r['trend']}{status}"
            f"{mark}{'  (held out)' if r['holdout'] else ''}"
            f"{'' if r['converged'] else '  (WARNING: linearization not converged)'}"
        )


def _scores(result, fitted: bool = True) -> str:
    pct = lambda v: "-" if v != v else f"{100 * v:.0f} %"
    t = result.trends()
    held = f", {pct(result.holdout_error)} held out" if result.holdout_error == result.holdout_error else ""
    firm = result.trend_counts()["firm"]
    firm_text = (
        f"firm trends {firm['agreeing']}/{firm['trends']} ({pct(result.firm_trend_agreement)}) as the thesis; "
        if firm["trends"]
        else ""
    )
    scales = "".join(f"; {name} magnitudes x {value:.3g} (free scale)" for name, value in result.scales.items())
    return (
        f"{firm_text}trends {sum(x['agrees'] for x in t)}/{len(t)} ({pct(result.trend_agreement)}) as stated; median "
        f"error {pct(result.fit_error)}{' fitted' if fitted else ''}{held}; bounds met "
        f"{pct(result.bounds_satisfied)}{scales}"
    )


def cmd_identify(args) -> None:
    if args.write is not None:
        check_output_file(args.write)  # before any work: a device, a folder, a dangling link...
    from . import identify as _identify
    from .excitation import datafile as _datafile
    from .excitation import library as _library

    data = _study_rows(args.study)
    if not 0 <= args.holdout < 1:
        raise CLIError(f"--holdout must be a fraction in [0, 1), got {args.holdout}")
    if args.holdout > 0:
        data = _identify.mark_holdout(data, args.holdout, args.seed)
    if args.excitation:
        if args.form or args.write is not None or args.starts != 1:
            raise CLIError("--excitation compares a given spectrum: no --form, --starts or --write")
        result = _identify.compare_study(data, _library.get_excitation(args.excitation), method=args.method)
        if args.json:
            _emit(result.as_dict())
            return
        print(f"{args.study} under {args.excitation}: {_scores(result, fitted=False)}")
        _print_rows(result)
        return
    if args.form:
        forms = [_parse_form(f) for f in args.form]
    else:  # the default forms of the axes the study reads
        forms = _identify.default_forms(data)
    result = _identify.identify_input(data, forms, starts=args.starts, seed=args.seed, method=args.method)
    if args.write is not None:
        _datafile.write_psd_file(result.psd(name=Path(args.write).stem), args.write)
    if args.json:
        _emit(result.as_dict())
        return
    print(f"identified floor spectrum ({result.status}, {result.evaluations} evaluations): {_scores(result)}")
    for name, value in result.parameters.items():
        print(f"  {name:<10} {value:12.5g}  +- {100 * result.relative_std[name]:.0f} %")
    _print_rows(result)


def _parse_vary(items: Sequence[str]) -> dict[str, list[float]]:
    """``NAME=V1,V2,...`` or ``NAME=START:STOP:N`` (N points, log-spaced when both ends are positive)."""
    from .design.sweep import MAX_VALUES

    out = {}
    for item in items:
        name, sep, text = item.partition("=")
        try:
            if not sep or not name:
                raise ValueError
            if ":" in text:
                start, stop, num = text.split(":")
                start, stop, num = float(start), float(stop), int(num)
                if num < 2 or num > MAX_VALUES or not start < stop:
                    raise ValueError
                values = (np.geomspace(start, stop, num) if start > 0 else np.linspace(start, stop, num)).tolist()
            else:
                values = [float(v) for v in text.split(",")]
        except ValueError:
            raise CLIError(
                f"--vary must be NAME=V1,V2,... or NAME=START:STOP:N (2 to {MAX_VALUES} "
                f"points, START < STOP), got {excerpt(item)}"
            ) from None
        if name in out:
            raise CLIError(f"--vary names {name!r} twice")
        out[name] = values
    return out


def _scheduler_timeout(args, options: dict) -> None:
    """``--scheduler-timeout`` into the dask executor's options (it belongs to --scheduler)."""
    if args.scheduler_timeout is not None:
        if args.scheduler is None:
            raise CLIError("--scheduler-timeout belongs to --scheduler")
        options["timeout"] = args.scheduler_timeout


def _design_progress(done: int, total: int) -> None:
    print(f"\rsymride: {done}/{total} designs", end="" if done < total else "\n", file=sys.stderr)


class _NoteHandler(logging.Handler):
    """Prints a log record on stderr as ``symride: note: MESSAGE``."""

    def emit(self, record: logging.LogRecord) -> None:
        print(f"symride: note: {record.getMessage()}", file=sys.stderr, flush=True)


def _with_executor_notes(command):
    """*command* with the dask executor's report of each run (start-up against tasks) as notes on stderr."""

    def run(args) -> None:
        with _executor_notes():
            command(args)

    return run


@contextlib.contextmanager
def _executor_notes():
    """The dask executor's reports (its INFO records) as notes on stderr while the block runs."""
    logger = logging.getLogger("symride.design.executor")  # by name: the module is imported when a study runs
    handler, level = _NoteHandler(), logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)


def cmd_sweep(args) -> None:
    if args.csv is not None:
        check_output_file(args.csv)  # before any work: a device, a folder, a dangling link...
    vary = _parse_vary(args.vary)
    options = {}
    if args.workers is not None:
        if args.executor != "processes":
            raise CLIError("--workers is an option of --executor processes")
        options["workers"] = args.workers
    if args.scheduler is not None:
        if args.executor not in ("serial", "dask"):
            raise CLIError("--scheduler runs the sweep on Dask: it takes no --executor")
        args.executor = "dask"
        options["scheduler"] = args.scheduler
    _scheduler_timeout(args, options)
    from .design.sweep import sweep

    result = sweep(
        args.model,
        args.excitation,
        args.params,
        params=_parse_sets(args.set),
        vary=vary,
        grid=args.grid,
        method=args.method,
        hours=args.hours,
        executor=args.executor,
        progress=_design_progress if not args.json and sys.stderr.isatty() else None,
        **options,
    )
    if args.csv is not None:
        result.to_csv(args.csv)
    for variant, warnings in zip(result.variants, result.warnings):  # a peak a near-undamped mode makes unbounded
        for warning in (w for w in warnings if w.startswith("peak ")):
            print(f"symride: warning: design {variant.label!r}: {warning}", file=sys.stderr)
    if args.json:
        _emit(result.as_dict())
        return
    _print_sweep(result, shutil.get_terminal_size((100, 24)).columns)


#: relative change of a metric that is noise, not an effect of the design (per ride method): rounding for the
#: linear analysis, ten times the Gaussian linearization's tolerance (1e-6) for eqlin, and for simulate
SWEEP_NOISE = {"linear": 1e-9, "eqlin": 1e-5, "simulate": 1e-5}


def _changes(values, noise: float) -> bool:
    """Whether a metric's finite *values* change by more than *noise* relative to their scale."""
    finite = [v for v in values if v == v and abs(v) != float("inf")]
    if len(finite) < 2:
        return False
    scale = max(abs(v) for v in finite)
    return max(finite) - min(finite) > noise * scale


def _blocks(names: Sequence[str], first: int, width: int) -> list[list[str]]:
    """*names* in groups of columns that fit *width* characters beside a first column *first* wide."""
    blocks, block, used = [], [], 2 + first
    for name in names:
        w = 1 + max(len(name), 10)
        if block and used + w > width:
            blocks.append(block)
            block, used = [], 2 + first
        block.append(name)
        used += w
    return blocks + [block] if block else blocks


def _print_sweep(result, width: int) -> None:
    """The sweep as text: the metrics the designs change, with whole names (in blocks of columns that fit
    *width*), and the sensitivities at the base design, 0 where the metric does not change to within the
    method's noise (:data:`SWEEP_NOISE`)."""
    noise = SWEEP_NOISE.get(result.method, 1e-9)
    names = [n for n in result.metric_names if not n.startswith("mode.")]
    columns = {n: result.column(n) for n in names}
    changed = [n for n in names if _changes(columns[n], noise)]
    print(
        f"{result.model} ({result.set}) under {result.excitation}, method {result.method}: "
        f"{len(result.variants)} designs"
    )
    shown = changed or names
    if not changed:
        print(f"  no metric changes over these designs (by more than {noise:g} of its value)")
    rows = result.table()
    first = max([len("design"), *(len(r["label"]) for r in rows)])
    for block in _blocks(shown, first, width):
        print(f"  {'design':<{first}}" + "".join(f" {n:>{max(len(n), 10)}}" for n in block))
        for row in rows:
            print(
                f"  {row['label']:<{first}}"
                + "".join(f" {row.get(n, float('nan')):>{max(len(n), 10)}.4g}" for n in block)
            )
    sens = result.sensitivities(shown)
    if sens:
        print("  sensitivities d ln(metric) / d ln(parameter) at the base design (0: unchanged):")
        base = [i for i, v in enumerate(result.variants) if not v.overrides]
        pfirst = max([first, *(len(p) for p in sens)])
        for block in _blocks(shown, pfirst, width):
            print(f"  {'parameter':<{pfirst}}" + "".join(f" {n:>{max(len(n), 10)}}" for n in block))
            for p, values in sens.items():
                own = base + [i for i, v in enumerate(result.variants) if v.varies == p]
                cells = [
                    f"{0:>{max(len(n), 10)}}"
                    if not _changes(columns[n][own], noise)
                    else f"{values[n]:>{max(len(n), 10)}.3g}"
                    for n in block
                ]
                print(f"  {p:<{pfirst}}" + "".join(f" {c}" for c in cells))
    unchanged = [n for n in names if n not in changed]
    if changed and unchanged:
        print(f"  unchanged by these designs: {', '.join(unchanged)}")
    print(f"  ({len(result.metric_names)} metrics in all, the modes' among them: --csv FILE or --json for every one)")


def _start_progress(done: int, total: int) -> None:
    print(f"\rsymride: {done}/{total} starts", end="" if done < total else "\n", file=sys.stderr)


def cmd_problems(args) -> None:
    from .design import catalog  # the problems' files read as data: no model derived (nor SymPy imported)

    summaries = catalog.bundled_problem_summaries()
    rows = [
        {
            "name": p.name,
            "model": p.model,
            "title": p.title,
            "thesis": p.thesis,
            "variables": p.variables,
            "objective": p.objective,
            "constraints": p.constraints,
            "depends_on": p.depends_on,
            "thesis_optimum": p.thesis_optimum,
        }
        for p in summaries
        if not args.model or p.model == args.model
    ]
    if args.model and not rows:
        raise CLIError(
            f"no bundled problem for model {args.model!r} (problems: {', '.join(p.name for p in summaries)})"
        )
    if args.json:
        _emit({"problems": rows})
        return
    for r in rows:
        print(f"{r['name']:<24} {r['model']:<20} {len(r['variables'])} variables  {r['title']}")


def cmd_optimize(args) -> None:
    from .design import problems as _problems

    options = {}
    if args.max_evaluations is not None:
        options["max_evaluations"] = args.max_evaluations
    ex_options = {}
    if args.workers is not None:
        ex_options["workers"] = args.workers
    executor = args.executor
    if args.scheduler is not None:
        executor, ex_options["scheduler"] = "dask", args.scheduler
    _scheduler_timeout(args, ex_options)
    problem = _problems.load_problem(args.problem)
    given = str(Path(args.model).absolute()) if args.model and _problems.path_like(args.model) else args.model
    if args.model is not None and given != problem.model:
        raise CLIError(f"problem {problem.name!r} is a problem of model {problem.model!r}, not {args.model!r}")
    if args.pareto is not None:
        from .design import pareto as _pareto

        front = _pareto.pareto_front(
            problem,
            args.trade or 0,
            points=args.pareto,
            objective=args.objective,
            method=args.method,
            starts=args.starts,
            seed=args.seed,
            executor=executor,
            options=options,
            **ex_options,
        )
        if args.json:
            _emit(front.as_dict())
            return
        print(f"{front.problem}: {front.objective_kind} against {front.constraint} ({len(front.points)} points)")
        for pt in front.points:
            print(
                f"  limit {pt['limit']:10.4g}  value {pt['value']:10.4g}  objective {pt['objective']:10.4g}"
                f"{'' if pt['feasible'] else '  (infeasible: the bounds allow no less)'}"
            )
        for name, ref in front.references.items():
            print(f"  {name}: value {ref['value']:.4g}, objective {ref['objective']:.4g}")
        return
    if args.trade or args.objective:
        raise CLIError("--trade and --objective belong to --pareto")
    from .design.optimize import optimize

    r = optimize(
        problem,
        args.method,
        starts=args.starts,
        seed=args.seed,
        executor=executor,
        options=options,
        progress=_start_progress if not args.json and sys.stderr.isatty() and args.starts > 1 else None,
        **ex_options,
    )
    if args.json:
        _emit(r.as_dict())
        return
    print(
        f"{r.problem} ({problem.model}), {r.method}, {len(r.starts)} start(s): {r.status}, objective "
        f"{r.objective:.5g}, {r.evaluations} evaluations, {r.seconds:.2f} s, penalty {r.penalty}"
    )
    for w in r.warnings:
        print(f"symride: warning: {w}", file=sys.stderr)
    if r.status != "converged":
        print(f"  {r.message}")
    thesis = r.thesis["values"] if r.thesis else {}
    print(f"  {'variable':<10} {'optimum':>12} {'thesis':>12}  bound")
    for k, v in r.optimum.items():
        t = f"{thesis[k]:12.5g}" if k in thesis else f"{'-':>12}"
        print(f"  {k:<10} {v:12.5g} {t}  {r.active_bounds.get(k, '')}")
    for c in r.constraints:
        print(f"  {c['label']:<44} value {c['value']:.4g}, margin {c['margin']:+.3f}")
    if r.thesis:
        print(
            f"  the thesis' optimum here: objective {r.thesis['objective']:.5g}, "
            f"{'feasible' if r.thesis['feasible'] else 'infeasible'}"
        )
    if len(r.starts) > 1:
        print(
            f"  {r.starts_at_best} of {len(r.starts)} starts reached the best objective"
            + (f", at {r.distinct_optima} different points (flat or multi-modal)" if r.distinct_optima > 1 else "")
        )
    for name, dep in r.dependencies.items():
        print(
            f"  (took {', '.join(k for k, v in problem.equal.items() if isinstance(v, dict))} from {name}: "
            f"objective {dep.objective:.5g}, {dep.status})"
        )


def add_commands(sub) -> None:
    """Register the study and design commands on the ``symride`` subparsers."""
    p = _sub(
        sub,
        "sweep",
        "sweep parameters of a model: one at a time from a set (the thesis' studies) or a "
        "full grid, with ride metrics and sensitivities per design",
        [
            "symride sweep seat_bounce --vary Kz=7000,8500,10000 --vary Cz=200,800 --excitation thesis_fit",
            "symride sweep cab5 --vary K1=5000:20000:7 --excitation thesis_fit --csv cab_k1.csv",
            "symride sweep seat_lateral --vary Ky=1200,1700 --vary Fy=25,80 --grid --excitation thesis_fit "
            "--executor processes --json",
        ],
    )
    p.add_argument("model")
    p.add_argument(
        "--vary",
        action="append",
        required=True,
        metavar="NAME=V1,V2,...|NAME=START:STOP:N",
        help="a parameter and its values, SI units (repeatable); START:STOP:N is log-spaced",
    )
    p.add_argument("--excitation", required=True, help="excitation name or PSD data file")
    p.add_argument("--grid", action="store_true", help="every combination instead of one at a time")
    p.add_argument(
        "--params", default="nominal", metavar="SET", help="parameter set the designs start from (default: nominal)"
    )
    p.add_argument(
        "--set",
        action="append",
        metavar="NAME=VALUE",
        help="a parameter value of every design over the set's, SI units (repeatable); --vary on top",
    )
    p.add_argument("--method", default="auto", help=f"{', '.join(METHODS)} (default auto), as for ride")
    p.add_argument("--hours", type=float, default=8.0, help="daily exposure, hours (default 8)")
    p.add_argument(
        "--executor",
        default="serial",
        choices=["serial", "processes", "dask"],
        help="where the designs run (default serial)",
    )
    p.add_argument("--workers", type=int, help="worker processes of --executor processes (default: CPUs)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a dask.distributed scheduler (tcp://host:8786)")
    p.add_argument(
        "--scheduler-timeout",
        type=float,
        metavar="SECONDS",
        help="how long to wait for the scheduler's handshake and for a worker (default $SYMRIDE_DASK_TIMEOUT or 30)",
    )
    p.add_argument("--csv", metavar="FILE", help="write the table of every metric as CSV")
    _add_json(p)
    p.set_defaults(func=_with_executor_notes(cmd_sweep))

    p = _sub(
        sub,
        "identify",
        "fit a floor spectrum to the stated responses of a study (input identification), "
        "or compare a spectrum with them",
        [
            "symride identify table5.1",
            "symride identify table5.1 --holdout 0.33 --seed 1 --json",
            "symride identify thesis --excitation thesis_fit",
            "symride identify my_study.toml --form z:0.8-1.8,1.8-4 --write fitted.psd",
        ],
    )
    p.add_argument(
        "study",
        help="study file (TOML [[rows]]), or the thesis' studies: table5.1, table5.2, "
        "table5.3, statements (its text), thesis (all four)",
    )
    p.add_argument(
        "--excitation", metavar="NAME|FILE", help="compare this spectrum with the study instead of fitting one"
    )
    p.add_argument(
        "--starts",
        type=int,
        default=1,
        help="fit from this many starts, the first the default one, the others seeded random (default 1)",
    )
    p.add_argument(
        "--form",
        action="append",
        metavar="AXIS:LO-HI[,LO-HI]",
        help="an excitation axis and the centre-frequency range of each of its peaks, Hz "
        "(repeatable; default z:0.8-1.8,1.8-4 x:0.8-4 y:0.5-3, those the study reads)",
    )
    p.add_argument(
        "--holdout", type=float, default=0.0, help="fraction of rows left out of the fit and predicted (seeded)"
    )
    p.add_argument(
        "--seed", type=int, default=1, help="seed of the held-out choice and of the random starts (default 1)"
    )
    p.add_argument("--write", metavar="FILE.psd", help="write the fitted spectrum as a PSD data file")
    p.add_argument(
        "--method",
        choices=tuple(m for m in IDENTIFY_METHODS if m != "linear"),
        default="auto",
        help="linearization of the nonlinear seats: the Gaussian one (auto, eqlin; default) or the "
        "thesis' per-harmonic scheme A at App. IV's harmonic spacing (scheme_a)",
    )
    _add_json(p)
    p.set_defaults(func=cmd_identify)

    p = _sub(
        sub,
        "problems",
        "list the bundled optimisation problems (the thesis' sect. 6.2)",
        ["symride problems", "symride problems seat_bounce --json"],
    )
    p.add_argument("model", nargs="?", help="only this model's problems")
    _add_json(p)
    p.set_defaults(func=cmd_problems)

    p = _sub(
        sub,
        "optimize",
        "solve an optimisation problem: optimum, objective, constraint margins",
        [
            "symride optimize seat_bounce --problem bounce_seat",
            "symride optimize --problem roll_isolator --method nelder-mead --starts 5 --json",
            "symride optimize --problem cab5_roll --starts 8 --executor processes",
            "symride optimize --problem bounce_seat --pareto 6 --objective weighted_rms",
        ],
    )
    p.add_argument("model", nargs="?", help="the problem's model (optional; checked against the problem)")
    p.add_argument("--problem", required=True, help="bundled problem (symride problems) or problem file")
    p.add_argument(
        "--method",
        default="hooke-jeeves",
        help="optimiser name (default hooke-jeeves; the "
        "bundled ones are listed in docs/optimisation.md, an unknown name is refused with the valid ones)",
    )
    p.add_argument(
        "--starts",
        type=int,
        default=1,
        help="starting points, the first the parameter set's values, the others a seeded Latin hypercube (default 1)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the starts and random searches (default 0)")
    p.add_argument("--max-evaluations", type=int, help="objective evaluations per start (default 4000)")
    p.add_argument("--executor", default="serial", choices=["serial", "processes", "dask"])
    p.add_argument("--workers", type=int, help="worker processes of --executor processes")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a dask.distributed scheduler (tcp://host:8786)")
    p.add_argument(
        "--scheduler-timeout",
        type=float,
        metavar="SECONDS",
        help="how long to wait for the scheduler's handshake and for a worker (default $SYMRIDE_DASK_TIMEOUT or 30)",
    )
    p.add_argument(
        "--pareto",
        type=int,
        metavar="N",
        help="the Pareto front instead: N optima under limits on one constraint (epsilon-constraint)",
    )
    p.add_argument(
        "--trade",
        metavar="LABEL",
        help="the constraint the front trades (label prefix, e.g. 'rms_travel(suspension)'; default the first)",
    )
    p.add_argument("--objective", help="replace the objective's kind for the front (weighted_rms, vdv, ...)")
    _add_json(p)
    p.set_defaults(func=_with_executor_notes(cmd_optimize))
