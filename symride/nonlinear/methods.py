"""How a model's response is computed: the analysis methods, named once, and the one ``"auto"`` choice.

A model with nonlinear laws (Coulomb friction, orifice dampers, stops,
semi-active dampers) can be analysed

* ``linear``: on its linear links only (the nonlinear laws ignored, and listed);
* ``eqlin``: on its equivalent linearization (Gaussian for a random input,
  the describing function for a harmonic one);
* ``simulate``: by time integration.

``auto`` is ``eqlin`` for a model with nonlinear laws and ``linear`` for a
linear one (:func:`resolve_method`); a semi-active damper under a control law
acts only in the time domain, so a harmonic response under a control law is
``simulate``.  Every layer (ride, sweep, ride over speed, problems,
identification, report recipes, harmonic responses, the command line) reads
its valid names from here: :data:`METHODS` or :data:`SPECTRAL_METHODS` (the
methods that give spectra without a time integration).
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["METHODS", "SPECTRAL_METHODS", "IDENTIFY_METHODS", "method_problem", "resolve_method"]

#: every analysis method, with what it does
METHODS = {
    "auto": "eqlin for a model with nonlinear laws, linear otherwise",
    "linear": "the linear links only (the nonlinear laws ignored, and listed)",
    "eqlin": "the equivalent linearization of the nonlinear laws",
    "simulate": "time integration",
}
#: the methods that give a spectrum without a time integration (optimisation problems, ride over speed)
SPECTRAL_METHODS = ("auto", "linear", "eqlin")
#: the methods of an identification study: the spectral ones and ``scheme_a``, the thesis' per-harmonic
#: linearization (eq. 4.32-4.34) at App. IV's harmonic spacing (:mod:`symride.identify`)
IDENTIFY_METHODS = (*SPECTRAL_METHODS, "scheme_a")


def method_problem(method, valid: Sequence[str] = tuple(METHODS), what: str = "method") -> str | None:
    """What is wrong with *method* among *valid* (``None``: nothing).

    Examples
    --------
    >>> method_problem("eqlin") is None
    True
    >>> method_problem("exact")
    "unknown method 'exact' (valid: auto, linear, eqlin, simulate)"
    """
    if isinstance(method, str) and method in valid:
        return None
    return f"unknown {what} {str(method)[:40]!r} (valid: {', '.join(valid)})"


def resolve_method(method: str, num, control: str | None = None) -> str:
    """The method ``auto`` stands for on numeric model *num* (any other method as it is).

    ``eqlin`` when *num* has nonlinear laws, else ``linear``; ``simulate`` under a *control* law (a harmonic
    response of a controlled semi-active damper).

    Examples
    --------
    >>> from symride import load
    >>> resolve_method("auto", load("seat_bounce").numeric("optimal")), resolve_method("auto", load("cab5").numeric())
    ('eqlin', 'linear')
    """
    if method != "auto":
        return method
    if control is not None:
        return "simulate"
    return "eqlin" if num.nonlinear_laws else "linear"
