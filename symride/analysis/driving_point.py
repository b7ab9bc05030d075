"""Driving-point response: apparent mass and mechanical impedance at a base input.

The force the base (input ``j``) exerts on the system is the sum of the
forces of the links attached to it: a link with deflection
``d = g.q - g0.q0`` and linear laws ``k d + c d'`` pushes the base's side
with ``-g0_j (k d + c d')``.  Under harmonic base motion ``q0_j = X0
e^{i w t}`` (the other inputs at rest) the receptance ``H`` gives ``q``,
hence the force ``F``, and

* the apparent mass ``F / a0 = F / (-w^2 X0)`` (kg): the static mass the base
  carries at low frequency, the dynamic mass above;
* the mechanical impedance ``F / v0 = i w F / a0`` (N s/m).

These are the driving-point quantities ISO 5982 tabulates for seated
people (with the seat-to-head transmissibility, a plain transmissibility of
the model).  For a mass ``m`` on ``k``, ``c`` the apparent mass is
``m (k + i w c) / (k - m w^2 + i w c)``.

The model must be linear where it meets the input (springs and viscous
dampers on the links attached to it; linearize nonlinear ones first with a
model variant), and no body may move with the input itself (prescribed
motion carries inertia the links do not see).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import plotting
from ..errors import SymrideError

__all__ = ["DrivingPointError", "DrivingPointResponse", "driving_point", "sdof_apparent_mass"]


class DrivingPointError(SymrideError, ValueError):
    """The driving-point response cannot be computed for this model and input."""


@dataclass(frozen=True)
class DrivingPointResponse:
    """Apparent mass and mechanical impedance at one input.

    Attributes
    ----------
    model, input : str
    freqs_hz : (n,) array
    apparent_mass : (n,) complex array, kg (kg m^2 for a rotational input)
    impedance : (n,) complex array, N s/m (N m s/rad)
    static_mass : float
        The apparent mass as the frequency goes to zero: the mass of the motion ``h = K^-1 Kf_j``
        that follows the input at rest, ``h^T M h``.
    """

    model: str
    input: str
    freqs_hz: np.ndarray
    apparent_mass: np.ndarray
    impedance: np.ndarray
    static_mass: float

    def normalized(self) -> np.ndarray:
        """``|apparent mass| / static mass`` (1 for a rigid mass)."""
        return np.abs(self.apparent_mass) / self.static_mass

    def rigid_up_to(self, tolerance: float = 0.1) -> float:
        """The highest frequency below which ``|M(f)|`` stays within *tolerance* of the static mass, Hz.

        Where a rigid mass would stop describing the system (the thesis keeps
        its operator rigid "up to 4.5 Hz").  The last grid frequency when it
        never departs.
        """
        if not 0 < tolerance < 1:
            raise DrivingPointError(f"tolerance must lie in (0, 1), got {tolerance}")
        off = np.abs(self.normalized() - 1.0) > tolerance
        if not np.any(off):
            return float(self.freqs_hz[-1])
        first = int(np.argmax(off))
        return float(self.freqs_hz[max(first - 1, 0)])

    def plot(self, ax=None, band=None):
        """Apparent mass magnitude and phase against frequency, with *band* ``(freqs, low, high, label)`` (kg)
        shaded behind it when given (a target range: the standard's, or a published mean with its tolerance);
        returns the figure."""
        return plotting.plot_driving_point(self, ax=ax, band=band)


def sdof_apparent_mass(
    freqs_hz: Sequence[float], f0: float, damping_ratio: float, fixed_fraction: float = 0.0
) -> np.ndarray:
    """Normalized apparent mass of a mass on a spring and damper plus a mass fixed to the base (complex).

    ``a + (1 - a) (1 + 2 i z r) / (1 - r^2 + 2 i z r)`` with ``r = f / f0``, ``z`` the damping ratio and
    ``a`` the fixed fraction of the static mass: the single-degree-of-freedom form in which Fairley and
    Griffin (1989) represent the mean normalized apparent mass of 60 seated subjects (``f0 = 5`` Hz,
    damping ratio 0.475; Biomedical Engineering and Design Handbook, vol. 1, ch. 11).

    Parameters
    ----------
    freqs_hz : sequence of float
        Frequencies (Hz).
    f0 : float
        Natural frequency of the suspended mass (Hz).
    damping_ratio : float
        Its damping ratio.
    fixed_fraction : float
        Fraction ``a`` of the static mass fixed to the base.

    Examples
    --------
    >>> m = sdof_apparent_mass([1e-3, 5.0], 5.0, 0.475)
    >>> [round(float(abs(x)), 3) for x in m]
    [1.0, 1.452]
    """
    f = np.asarray(freqs_hz, dtype=float)
    if not (f0 > 0 and damping_ratio >= 0 and 0 <= fixed_fraction < 1) or np.any(~np.isfinite(f)) or np.any(f < 0):
        raise DrivingPointError(
            f"need f0 > 0, damping ratio >= 0, 0 <= fixed fraction < 1 and frequencies >= 0; "
            f"got f0={f0}, damping ratio={damping_ratio}, fixed fraction={fixed_fraction}"
        )
    r = f / f0
    two_zr = 2j * damping_ratio * r
    return fixed_fraction + (1 - fixed_fraction) * (1 + two_zr) / (1 - r * r + two_zr)


def _link_coefficients(num, name: str) -> tuple[float, float]:
    k = sum(l.values["k"] for l in num.laws if l.link == name and l.kind == "spring")
    c = sum(l.values["c"] for l in num.laws if l.link == name and l.kind == "damper")
    return float(k), float(c)


def driving_point(num, input: str, freqs_hz: Sequence[float]) -> DrivingPointResponse:
    """Apparent mass and impedance of *num* at *input* (see the module notes).

    Parameters
    ----------
    num : NumericModel
    input : str
        The base input (``"z0"``).
    freqs_hz : array
        Frequencies, Hz, > 0.

    Raises
    ------
    DrivingPointError
        Unknown input, a nonlinear law on a link attached to it, a body moving
        with it, or frequencies not > 0.

    Examples
    --------
    A mass on a spring and damper, against ``m (k + i w c) / (k - m w^2 + i w c)``:

    >>> from symride import ModelBuilder, Model
    >>> b = ModelBuilder("sdof"); b.coordinate("x"); b.input("x0")
    >>> b.parameter("m", "mass"); b.parameter("k", "stiffness"); b.parameter("c", "damping")
    >>> b.body("mass", mass="m", translation=["x"]); b.link("mount", "x - x0", spring="k", damper="c")
    >>> b.parameter_set("nominal", {"m": 80.0, "k": 8e4, "c": 1e3})
    >>> r = driving_point(Model(b.build()).numeric(), "x0", [2.0])
    >>> w = 2 * np.pi * 2.0
    >>> bool(np.isclose(r.apparent_mass[0], 80 * (8e4 + 1j * w * 1e3) / (8e4 - 80 * w**2 + 1j * w * 1e3)))
    True
    >>> round(r.static_mass, 6)
    80.0
    """
    if input not in num.inputs:
        raise DrivingPointError(f"model {num.name!r} has no input {input!r} (valid: {', '.join(num.inputs)})")
    f = np.asarray(freqs_hz, dtype=float).reshape(-1)
    if f.size == 0 or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise DrivingPointError("frequencies must be finite and > 0 Hz")
    j = num.inputs.index(input)
    sym = num.symbolic
    symbol = sym.inputs[j].symbol
    moving = [b.name for b in sym.bodies if any(symbol in x.free_symbols for _, x in b.kinematic_terms())]
    if moving:
        raise DrivingPointError(
            f"body {', '.join(moving)} of {num.name!r} moves with {input} itself (prescribed "
            "motion): its inertia acts on the base directly, which the driving point through "
            "the links leaves out"
        )
    attached = [i for i in range(len(sym.links)) if num.G0[i, j] != 0]
    nonlinear = sorted(
        {f"{l.link}.{l.kind}" for l in num.nonlinear_laws if l.link in {sym.links[i].name for i in attached}}
    )
    if nonlinear:
        raise DrivingPointError(
            f"nonlinear law(s) {', '.join(nonlinear)} on the links at {input}: the driving "
            "point needs linear links there (take a linearized variant of the model)"
        )
    w = 2 * np.pi * f
    H = num.frequency_response(f)[:, :, j]  # (n, dof): q per unit X0
    F = np.zeros(f.size, dtype=complex)
    for i in attached:
        k, c = _link_coefficients(num, sym.links[i].name)
        d = H @ num.G[i] - num.G0[i, j]  # deflection per unit X0
        F -= num.G0[i, j] * (k + 1j * w * c) * d
    am = F / (-(w**2))
    # the static limit exactly (not by a tiny frequency, where 1 - H cancels): at rest the system follows
    # the input rigidly, q = K^-1 Kf X0, and carries the mass of that motion, h^T M h
    follow = np.linalg.lstsq(num.K, num.Kf[:, j], rcond=None)[0]
    return DrivingPointResponse(num.name, input, f, am, 1j * w * am, float(follow @ num.M @ follow))
