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

import importlib

import lazy_loader

from ._version import __version__

# The public API is re-exported here but imported on first use
# (lazy_loader.attach: a module __getattr__), so ``import symride`` and the
# command line start in a fraction of a second instead of importing SymPy,
# python-control, scipy.signal, matplotlib and numba up front.
_SUBMODULE_ATTRS = {
    "analysis.frequency": ["FrequencyResponse"],
    "analysis.modes": ["ModalResult", "Mode"],
    "analysis.spectra": ["PSDResponse"],
    "codegen": ["CompiledModel", "compile_model"],
    "errors": ["ModelError", "ModelFileError", "ModelNotFoundError", "NotAvailableError", "NumericModelError",
               "ParameterError", "SymrideError", "UnknownParameterError", "UnsafeExpressionError"],
    "model": ["Model"],
    "modelfile.builder": ["ModelBuilder"],
    "modelfile.spec": ["ModelSpec", "ParameterSet"],
    "numeric": ["NumericModel"],
    "criteria.iso2631_1985": ["CriterionError"],
    "excitation.datafile": ["read_psd_file", "write_psd_file"],
    "excitation.library": ["EXCITATIONS", "ExcitationSource", "get_excitation", "register"],
    "excitation.spectrum": ["PSD", "ExcitationError"],
    "excitation.timeseries": ["SineSeries", "TimeHistory", "sine_series", "welch"],
    "registry": ["bundled_models", "chain_models", "clear_cache", "load", "load_python", "part_models",
                 "reading_models"],
    "nonlinear.control": ["CONTROL_LAWS", "ControlLaw", "register_control_law"],
    "nonlinear.eqlin": ["EqlinResult", "StochasticResult", "gaussian_linearization", "gaussian_linearized_model",
                        "harmonic_linearization", "stochastic_linearization"],
    "nonlinear.hardware": ["orifice_coefficient"],
    "nonlinear.simulate": ["INTEGRATORS", "HarmonicResponse", "SimulationResult", "Simulator"],
    "ride": ["AxisRide", "RideAssessment", "assess_ride"],
    "harmonic": ["HarmonicError", "HarmonicTransmissibility", "harmonic_transmissibility"],
    "speed": ["SpeedRide", "ride_over_speed"],
    "analysis.driving_point": ["DrivingPointResponse", "driving_point", "sdof_apparent_mass"],
    "identify": ["identify_input", "compare_study", "ResponseDatum", "PeakForm", "Identification",
                 "StudyComparison", "read_study"],
    "nonlinear.exact": ["den_hartog", "ExactFrictionResponse"],
    "report.builder": ["RecipeError", "ReportOutputError", "ReportRecipe", "load_recipe", "render_report",
                       "write_report"],
    "report.pdf": ["PDFError"],
    "_jit": ["cache_dir", "clear_jit_cache"],
    "design.sweep": ["sweep", "SweepResult", "SweepError", "Variant"],
    "design.executor": ["EXECUTORS", "Executor", "get_executor"],
    "design.problems": ["Problem", "ProblemError", "load_problem", "bundled_problems"],
    "design.optimize": ["optimize", "OptimizationResult"],
    "design.pareto": ["pareto_front", "ParetoFront"],
    "design.optimizers": ["OPTIMIZERS", "Optimizer"],
    "symbolic": ["FORCE_LAWS", "Body", "Coordinate", "CoulombFriction", "ForceLaw", "LimitStop", "Link",
                 "OrificeDamper", "Output", "Parameter", "SemiActiveDamper", "Spring", "SymbolicModel",
                 "ViscousDamper"],
}
_attr, _, _ = lazy_loader.attach(__name__, submod_attrs=_SUBMODULE_ATTRS)
#: modules re-exported under a short name
_MODULES = {"iso2631_1985": ".criteria.iso2631_1985", "iso2631_1997": ".criteria.iso2631_1997"}


def __getattr__(name: str):
    if name in _MODULES:
        return importlib.import_module(_MODULES[name], __name__)
    return _attr(name)


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "__version__",
    "load",
    "load_python",
    "bundled_models",
    "reading_models",
    "part_models",
    "chain_models",
    "clear_cache",
    "Model",
    "ModelBuilder",
    "ModelSpec",
    "ParameterSet",
    "NumericModel",
    "CompiledModel",
    "compile_model",
    "SymbolicModel",
    "Body",
    "Link",
    "Output",
    "Coordinate",
    "Parameter",
    "ForceLaw",
    "Spring",
    "ViscousDamper",
    "CoulombFriction",
    "OrificeDamper",
    "LimitStop",
    "SemiActiveDamper",
    "FORCE_LAWS",
    "Mode",
    "ModalResult",
    "FrequencyResponse",
    "PSDResponse",
    "PSD",
    "EXCITATIONS",
    "ExcitationSource",
    "get_excitation",
    "register",
    "read_psd_file",
    "write_psd_file",
    "SineSeries",
    "TimeHistory",
    "sine_series",
    "welch",
    "iso2631_1985",
    "iso2631_1997",
    "assess_ride",
    "harmonic_transmissibility",
    "HarmonicTransmissibility",
    "HarmonicError",
    "SpeedRide",
    "ride_over_speed",
    "DrivingPointResponse",
    "driving_point",
    "sdof_apparent_mass",
    "harmonic_linearization",
    "stochastic_linearization",
    "gaussian_linearization",
    "gaussian_linearized_model",
    "EqlinResult",
    "StochasticResult",
    "Simulator",
    "SimulationResult",
    "HarmonicResponse",
    "INTEGRATORS",
    "CONTROL_LAWS",
    "ControlLaw",
    "register_control_law",
    "orifice_coefficient",
    "RideAssessment",
    "AxisRide",
    "SymrideError",
    "ModelError",
    "ModelFileError",
    "UnsafeExpressionError",
    "ModelNotFoundError",
    "ParameterError",
    "UnknownParameterError",
    "NumericModelError",
    "NotAvailableError",
    "ExcitationError",
    "CriterionError",
    "RecipeError",
    "ReportOutputError",
    "PDFError",
    "ReportRecipe",
    "load_recipe",
    "render_report",
    "write_report",
    "identify_input",
    "compare_study",
    "StudyComparison",
    "ResponseDatum",
    "PeakForm",
    "Identification",
    "read_study",
    "den_hartog",
    "ExactFrictionResponse",
    "cache_dir",
    "sweep",
    "SweepResult",
    "SweepError",
    "Variant",
    "Executor",
    "get_executor",
    "EXECUTORS",
    "Problem",
    "ProblemError",
    "load_problem",
    "bundled_problems",
    "optimize",
    "OptimizationResult",
    "pareto_front",
    "ParetoFront",
    "OPTIMIZERS",
    "Optimizer",
    "clear_jit_cache",
]
