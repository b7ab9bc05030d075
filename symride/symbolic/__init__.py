"""The symbolic layer: models in SymPy symbols and their equations of motion.

This package imports SymPy only (never numpy or python-control); the numeric
layer builds on it through :mod:`symride.codegen`.  :class:`SymbolicModel`
derives linear models; :class:`MechanicalModel` derives mechanisms with
nonlinear kinematics (points, distance links, gravity), their static
equilibrium and their tangent linear model.
"""

from .compose import Namespaced, compose_models, namespace_model, resolve_connections
from .elements import Body, Link, Output
from .kinematics import DistanceLink, Point
from .laws import (
    FORCE_LAWS,
    CoulombFriction,
    ForceLaw,
    LimitStop,
    OrificeDamper,
    SemiActiveDamper,
    Spring,
    ViscousDamper,
)
from .mechanics import EquilibriumProblem, MechanicalModel, TangentModel
from .quantities import QUANTITIES, Coordinate, Parameter, Quantity, valid_name
from .system import SymbolicModel

__all__ = [
    "Body",
    "Link",
    "Output",
    "ForceLaw",
    "Spring",
    "ViscousDamper",
    "CoulombFriction",
    "OrificeDamper",
    "LimitStop",
    "SemiActiveDamper",
    "FORCE_LAWS",
    "Quantity",
    "QUANTITIES",
    "Parameter",
    "Coordinate",
    "valid_name",
    "SymbolicModel",
    "Namespaced",
    "namespace_model",
    "compose_models",
    "resolve_connections",
    "Point",
    "DistanceLink",
    "MechanicalModel",
    "EquilibriumProblem",
    "TangentModel",
]
