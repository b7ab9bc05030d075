"""The public API of symride, for static tools and for the lazy import.

symride/__init__.py passes this file to ``lazy_loader.attach_stub``: each name below is imported from its
module on first use (``import symride`` loads none of them), and ``symride.__all__`` is these names.
Type checkers and editors read the same lines as the package's interface.  A public name is added here
and nowhere else (tests/test_package.py checks that each one resolves to the object its module defines).
"""

from ._version import __version__ as __version__
from ._jit import cache_dir as cache_dir, clear_jit_cache as clear_jit_cache
from .analysis.driving_point import (
    driving_point as driving_point, DrivingPointResponse as DrivingPointResponse,
    sdof_apparent_mass as sdof_apparent_mass,
)
from .analysis.frequency import FrequencyResponse as FrequencyResponse
from .analysis.modes import ModalResult as ModalResult, Mode as Mode
from .analysis.spectra import PSDResponse as PSDResponse
from .codegen import compile_model as compile_model, CompiledModel as CompiledModel
from .criteria.iso2631_1985 import CriterionError as CriterionError
from .criteria.table import (
    CRITERIA as CRITERIA, Criterion as Criterion, register_criterion as register_criterion,
    RideQuantities as RideQuantities,
)
from .design.executor import Executor as Executor, EXECUTORS as EXECUTORS, get_executor as get_executor
from .design.optimize import OptimizationResult as OptimizationResult, optimize as optimize
from .design.optimizers import Optimizer as Optimizer, OPTIMIZERS as OPTIMIZERS, register_optimizer as register_optimizer
from .harmonic import (
    HarmonicError as HarmonicError, harmonic_transmissibility as harmonic_transmissibility,
    HarmonicTransmissibility as HarmonicTransmissibility,
)
from .design.pareto import pareto_front as pareto_front, ParetoFront as ParetoFront
from .design.problems import (
    bundled_problems as bundled_problems, load_problem as load_problem, Problem as Problem,
    ProblemError as ProblemError,
)
from .design.sweep import sweep as sweep, SweepError as SweepError, SweepResult as SweepResult, Variant as Variant
from .errors import (
    ModelError as ModelError, ModelFileError as ModelFileError, ModelNotFoundError as ModelNotFoundError,
    NotAvailableError as NotAvailableError, NumericModelError as NumericModelError,
    ParameterError as ParameterError, SymrideError as SymrideError,
    UnknownParameterError as UnknownParameterError, UnsafeExpressionError as UnsafeExpressionError,
)
from .excitation.datafile import read_psd_file as read_psd_file, write_psd_file as write_psd_file
from .excitation.library import (
    EXCITATIONS as EXCITATIONS, ExcitationSource as ExcitationSource, get_excitation as get_excitation,
    register as register,
)
from .excitation.spectrum import ExcitationError as ExcitationError, PSD as PSD
from .excitation.timeseries import (
    sine_series as sine_series, SineSeries as SineSeries, TimeHistory as TimeHistory, welch as welch,
)
from .identify import (
    compare_study as compare_study, Identification as Identification, identify_input as identify_input,
    PeakForm as PeakForm, read_study as read_study, ResponseDatum as ResponseDatum,
    StudyComparison as StudyComparison,
)
from .model import Model as Model
from .modelfile.builder import ModelBuilder as ModelBuilder
from .modelfile.spec import ModelSpec as ModelSpec, ParameterSet as ParameterSet
from .nonlinear.control import (
    CONTROL_LAWS as CONTROL_LAWS, ControlLaw as ControlLaw, register_control_law as register_control_law,
)
from .nonlinear.eqlin import (
    EqlinResult as EqlinResult, gaussian_linearization as gaussian_linearization,
    gaussian_linearized_model as gaussian_linearized_model, harmonic_linearization as harmonic_linearization,
    stochastic_linearization as stochastic_linearization, StochasticResult as StochasticResult,
)
from .nonlinear.exact import den_hartog as den_hartog, ExactFrictionResponse as ExactFrictionResponse
from .nonlinear.hardware import orifice_coefficient as orifice_coefficient
from .nonlinear.simulate import (
    HarmonicResponse as HarmonicResponse, INTEGRATORS as INTEGRATORS, SimulationResult as SimulationResult,
    Simulator as Simulator,
)
from .numeric import NumericModel as NumericModel
from .registry import (
    bundled_models as bundled_models, chain_models as chain_models, clear_cache as clear_cache, load as load,
    load_python as load_python, part_models as part_models, reading_models as reading_models,
)
from .report.builder import (
    load_recipe as load_recipe, RecipeError as RecipeError, render_report as render_report,
    ReportOutputError as ReportOutputError, ReportRecipe as ReportRecipe, write_report as write_report,
)
from .report.pdf import PDFError as PDFError
from .ride import assess_ride as assess_ride, AxisRide as AxisRide, RideAssessment as RideAssessment
from .speed import ride_over_speed as ride_over_speed, SpeedRide as SpeedRide
from .symbolic import (
    Body as Body, Coordinate as Coordinate, CoulombFriction as CoulombFriction, FORCE_LAWS as FORCE_LAWS,
    ForceLaw as ForceLaw, LimitStop as LimitStop, Link as Link, OrificeDamper as OrificeDamper, Output as Output,
    Parameter as Parameter, SemiActiveDamper as SemiActiveDamper, Spring as Spring,
    SymbolicModel as SymbolicModel, ViscousDamper as ViscousDamper,
)
from .criteria import iso2631_1985 as iso2631_1985, iso2631_1997 as iso2631_1997   # modules
