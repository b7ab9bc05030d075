"""Nonlinear mechanics: Lagrange's equations of mechanisms, static equilibrium, tangent linearization."""

import math

import numpy as np
import pytest
import sympy as sp
from sympy.physics import mechanics as me

import symride
from symride import registry
from symride.errors import ModelError
from symride.symbolic import Body, Coordinate, Link, Parameter, Spring, ViscousDamper
from symride.symbolic.kinematics import DistanceLink, Point
from symride.symbolic.mechanics import MechanicalModel

EVERY_MODEL = registry.bundled_models() + registry.reading_models() + registry.part_models() + registry.chain_models()


@pytest.fixture(scope="module", params=EVERY_MODEL, ids=EVERY_MODEL)
def linear_pair(request):
    """A bundled model's SymbolicModel and its MechanicalModel tangent at the reference configuration."""
    sm = symride.load(request.param).symbolic
    return sm, MechanicalModel.from_symbolic(sm).tangent()


@pytest.mark.parametrize("matrix", ["M", "C", "K", "Cf", "Kf", "G", "G0"])
def test_linear_models_are_unchanged(linear_pair, matrix):
    """Every bundled model (linear kinematics, no gravity): the tangent model at q = 0 is its matrices, exactly."""
    sm, tangent = linear_pair
    diff = getattr(tangent, matrix) - getattr(sm, matrix)
    assert diff.shape == getattr(sm, matrix).shape
    assert all(sp.expand(e) == 0 for e in diff), (sm.name, matrix)
