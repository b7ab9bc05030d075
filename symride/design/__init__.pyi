"""The design layer's names, imported on first use (see __init__.py)."""

from .executor import (
    DaskExecutor as DaskExecutor, Executor as Executor, ExecutorError as ExecutorError, EXECUTORS as EXECUTORS,
    get_executor as get_executor, ProcessExecutor as ProcessExecutor, SerialExecutor as SerialExecutor,
)
from .optimize import OptimizationResult as OptimizationResult, optimize as optimize
from .optimizers import (
    get_optimizer as get_optimizer, hooke_jeeves as hooke_jeeves, Optimizer as Optimizer, OPTIMIZERS as OPTIMIZERS,
    register_optimizer as register_optimizer,
)
from .pareto import pareto_front as pareto_front, ParetoFront as ParetoFront
from .problems import (
    bundled_problems as bundled_problems, load_problem as load_problem, Problem as Problem,
    ProblemError as ProblemError, ProblemEvaluator as ProblemEvaluator,
)
from .sweep import (
    evaluate_design as evaluate_design, full_grid as full_grid, MAX_DESIGNS as MAX_DESIGNS,
    one_at_a_time as one_at_a_time, sweep as sweep, SweepError as SweepError, SweepResult as SweepResult,
    Variant as Variant,
)
