"""The excitation library: named input spectra and how to get them.

Every excitation is an :class:`ExcitationSource`: ``psd(freqs_hz, **options)``
returns a :class:`~symride.excitation.spectrum.PSD`.  The sources are a name
-> object table (:data:`EXCITATIONS`); users add their own with
:func:`register`.  :func:`get_excitation` also accepts the path of a PSD
data file.

Bundled sources
---------------
* ``iso_tractor_class1``, ``iso_tractor_class2``: seat-attachment bounce
  PSDs of the two ISO tractor classes (thesis eq. 3.1-3.2).
* ``em1`` ... ``em9`` (ISO 7096 earth-moving machinery) and ``ag1`` ...
  ``ag3`` (ISO 5007 agricultural tractors) seat-test input spectra:
  ``Gp |HP(f)|^2 |LP(f)|^2`` with Butterworth high- and low-pass sections,
  as the HVLab HRV toolbox publishes them.  :meth:`SeatTestSpectrum.check`
  compares each with its stated rms (EM7's stated 2.36 m/s^2 is uncertain:
  the spectrum integrates to 2.25).
* ``iso8608_a`` ... ``iso8608_h``: ISO 8608 road classes as the vertical
  acceleration a vehicle following the road sees at speed ``speed`` (m/s,
  default 12 km/h, the ISO tractor-test speed): ``Gd(n) = Gd(n0) (n/n0)^-2``
  over 0.011-2.83 cycles/m, ``G(f) = Gd(f/v)/v``, acceleration
  ``(2 pi f)^4 G(f)``.  No tyre or axle filtering: a base input for
  comparisons, not a cab-floor prediction.
* ``terrain_iso8608_a`` ... ``terrain_iso8608_h``: the four wheel inputs
  ``zfl``, ``zfr``, ``zrl``, ``zrr`` of a two-axle vehicle crossing an ISO
  8608 class (elevation PSD of each track) at ``speed``, with the rear wheels
  delayed by ``wheelbase/speed`` and the tracks ``track`` apart coherent by
  ``coherence`` (``"isotropic"``, ``"none"``, ``"full"``); acceleration
  spectra with every cross-spectrum (:mod:`symride.excitation.terrain`).
  Defaults: 12 km/h, the class 2 reference tractor's wheelbase 2.59 m
  (thesis Table 3.1), track 1.7 m.  ``profile`` takes a terrain profile file
  instead of the class.
* ``silsoe_approx``: an approximate five-axis cab-floor set reconstructed
  from the thesis' statements about the Silsoe track measurements (the
  figures themselves are not available); its data file documents how.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..criteria.axes import EXCITATION_AXES
from .datafile import read_psd_file
from .spectrum import PSD, ExcitationError
from .terrain import COHERENCE_MODELS, TerrainProfile, Wheel, check_speed, read_terrain_file, wheel_inputs

__all__ = [
    "ExcitationSource",
    "GaussianBounce",
    "SeatTestSpectrum",
    "RoadClass",
    "TerrainSource",
    "DataFileSource",
    "EXCITATIONS",
    "register",
    "get_excitation",
    "DEFAULT_FREQS",
    "DATA_DIR",
    "ExcitationSpectrum",
    "excitation_spectrum",
]

#: frequency grid of formula excitations when none is given: 0.05-50 Hz, log-spaced
DEFAULT_FREQS = np.geomspace(0.05, 50.0, 1200)
DATA_DIR = Path(__file__).parent / "data"


class ExcitationSource:
    """Base class of excitations.

    Subclasses set ``name``, ``description`` and ``axes`` and implement
    :meth:`psd`.  Options a source accepts (``speed`` for roads) are listed
    in ``options`` with their defaults.
    """

    # annotations only: the dataclass subclasses define the values
    name: str
    description: str
    axes: tuple
    options: dict

    def psd(self, freqs_hz=None, **options) -> PSD:
        """The excitation's spectra on *freqs_hz* (default: its natural grid)."""
        raise NotImplementedError

    def breakpoints(self, **options) -> np.ndarray:
        """Frequencies (Hz) where the spectra are not smooth (the ends of a formula's pieces, tabulated
        points): integrals over frequency put panel edges there.  None for a smooth formula."""
        self._check_options(options)
        return np.zeros(0)

    def spectrum(self, **options) -> ExcitationSpectrum:
        """The excitation as a function of frequency (:class:`ExcitationSpectrum`), its options checked once."""
        base = self.psd(None, **options)
        return ExcitationSpectrum(
            base.name,
            base.f_min,
            base.f_max,
            self.breakpoints(**options),
            lambda f: self.psd(f, **options).as_acceleration(),
        )

    def _check_options(self, options):
        unknown = sorted(set(options) - set(self.options))
        if unknown:
            raise TypeError(f"excitation {self.name!r} takes options {sorted(self.options) or 'none'}; got {unknown}")
        return {**self.options, **options}

    def as_dict(self) -> dict:
        """JSON-ready description (the CLI's ``excitations`` entries)."""
        return {
            "name": self.name,
            "axes": list(self.axes),
            "description": self.description,
            "options": dict(self.options),
        }


def _grid(freqs_hz):
    f = DEFAULT_FREQS if freqs_hz is None else np.asarray(freqs_hz, dtype=float).reshape(-1)
    return f


@dataclass
class GaussianBounce(ExcitationSource):
    """``S = S_max exp(-(f - f_m)^2 / (2 B^2))`` on axis z (thesis eq. 3.1-3.2)."""

    name: str
    s_max: float
    f_m: float
    bandwidth: float
    description: str = ""
    axes: tuple = ("z",)
    options: dict = field(default_factory=dict)

    def psd(self, freqs_hz=None, **options):
        self._check_options(options)
        f = _grid(freqs_hz)
        s = self.s_max * np.exp(-((f - self.f_m) ** 2) / (2 * self.bandwidth**2))
        return PSD(
            f,
            {"z": s},
            {"z": "(m/s^2)^2/Hz"},
            name=self.name,
            description=self.description,
            provenance="Rakheja (1983) eq. 3.1-3.2 (ISO tractor classes)",
        )


@dataclass
class SeatTestSpectrum(ExcitationSource):
    """``Gp |HP|^2 |LP|^2``: Butterworth high-pass (order, corner) and low-pass on axis z."""

    name: str
    hp_order: int
    hp_hz: float
    lp_order: int
    lp_hz: float
    gp: float
    stated_rms: float
    rms_band: tuple
    description: str = ""
    uncertain: bool = False
    axes: tuple = ("z",)
    options: dict = field(default_factory=dict)

    def density(self, f) -> np.ndarray:
        """The PSD formula at frequencies *f*."""
        f = np.asarray(f, dtype=float)
        rh = (f / self.hp_hz) ** (2 * self.hp_order)
        rl = (f / self.lp_hz) ** (2 * self.lp_order)
        return self.gp * rh / (1 + rh) / (1 + rl)

    def psd(self, freqs_hz=None, **options):
        self._check_options(options)
        f = _grid(freqs_hz)
        return PSD(
            f,
            {"z": self.density(f)},
            {"z": "(m/s^2)^2/Hz"},
            name=self.name,
            description=self.description,
            provenance="HVLab HRV toolbox hvtestspectrum.m (ISO 7096 / ISO 5007 classes)",
        )

    def check(self, n: int = 20001) -> tuple[float, float]:
        """``(computed rms over rms_band, stated rms)``, m/s^2."""
        f = np.linspace(*self.rms_band, n)
        return float(math.sqrt(np.trapezoid(self.density(f), f))), self.stated_rms


#: ISO 8608 class geometric means of Gd(n0), m^3, n0 = 0.1 cycle/m
ROAD_GD_N0 = {c: 2.0 ** (2 * k + 4) * 1e-6 for k, c in enumerate("ABCDEFGH")}
ROAD_N_RANGE = (0.011, 2.83)


@dataclass
class RoadClass(ExcitationSource):
    """ISO 8608 road class as vertical base acceleration at a speed (m/s)."""

    name: str
    road_class: str
    description: str = ""
    axes: tuple = ("z",)
    options: dict = field(default_factory=lambda: {"speed": 12 / 3.6})

    def psd(self, freqs_hz=None, **options):
        opts = self._check_options(options)
        try:
            v = check_speed(opts["speed"])
        except ExcitationError as exc:
            raise ExcitationError(f"{self.name}: {exc}") from None
        f = _grid(freqs_hz)
        n = f / v
        n0 = 0.1
        gd = ROAD_GD_N0[self.road_class] * (np.maximum(n, 1e-12) / n0) ** -2
        inside = (n >= ROAD_N_RANGE[0]) & (n <= ROAD_N_RANGE[1])
        s = np.where(inside, (2 * math.pi * f) ** 4 * gd / v, 0.0)
        return PSD(
            f,
            {"z": s},
            {"z": "(m/s^2)^2/Hz"},
            name=f"{self.name}@{v * 3.6:.3g}km/h",
            description=f"ISO 8608 class {self.road_class} at {v * 3.6:.3g} km/h",
            provenance="ISO 8608: Gd(n0) geometric class mean, waviness 2, 0.011-2.83 cycles/m",
        )

    def breakpoints(self, **options) -> np.ndarray:
        """The ends of the class's spatial range at the speed: ``0.011 v`` and ``2.83 v`` Hz."""
        v = float(self._check_options(options)["speed"])
        return np.array(ROAD_N_RANGE) * v


def _terrain_defaults() -> dict:
    return {"speed": 12 / 3.6, "wheelbase": 2.59, "track": 1.7, "coherence": "isotropic", "profile": None}


@dataclass
class TerrainSource(ExcitationSource):
    """Four wheel inputs from a terrain: an ISO 8608 class, or a profile file (option ``profile``)."""

    name: str
    road_class: str
    description: str = ""
    axes: tuple = ("zfl", "zfr", "zrl", "zrr")
    options: dict = field(default_factory=_terrain_defaults)

    def _settings(self, options) -> tuple[dict, TerrainProfile]:
        """The checked options and the terrain profile they name."""
        opts = self._check_options(options)
        problems = []
        try:
            check_speed(opts["speed"])
        except ExcitationError as exc:
            problems.append(str(exc))
        for key, lo, hi in (("wheelbase", 0.0, 50.0), ("track", 0.0, 10.0)):
            v = opts[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (lo < v <= hi):
                problems.append(
                    f"{key} must be a number in ({lo:g}, {hi:g}] m{'/s' if key == 'speed' else ''}, got {v!r}"
                )
        if opts["coherence"] not in COHERENCE_MODELS:
            problems.append(f"unknown coherence {opts['coherence']!r} (valid: {', '.join(COHERENCE_MODELS)})")
        if problems:
            raise ExcitationError([f"{self.name}: {p}" for p in problems])
        profile = (
            read_terrain_file(opts["profile"])
            if opts["profile"] is not None
            else TerrainProfile.iso8608(self.road_class)
        )
        return opts, profile

    def psd(self, freqs_hz=None, **options):
        opts, profile = self._settings(options)
        L, B = float(opts["wheelbase"]), float(opts["track"])
        wheels = [
            Wheel("zfl", 0.0, -B / 2),
            Wheel("zfr", 0.0, B / 2),
            Wheel("zrl", -L, -B / 2),
            Wheel("zrr", -L, B / 2),
        ]
        f = _grid(freqs_hz)
        return wheel_inputs(
            profile,
            wheels,
            float(opts["speed"]),
            f,
            coherence=opts["coherence"],
            name=f"{self.name}@{opts['speed'] * 3.6:.3g}km/h",
        )

    def breakpoints(self, **options) -> np.ndarray:
        """The profile's tabulated spatial frequencies at the speed, ``n v`` Hz (its interpolation's kinks)."""
        opts, profile = self._settings(options)
        return np.asarray(profile.n) * float(opts["speed"])

    def spectrum(self, **options) -> ExcitationSpectrum:
        """As :meth:`ExcitationSource.spectrum`, the profile (file) read once."""
        opts, profile = self._settings(options)
        L, B = float(opts["wheelbase"]), float(opts["track"])
        wheels = [
            Wheel("zfl", 0.0, -B / 2),
            Wheel("zfr", 0.0, B / 2),
            Wheel("zrl", -L, -B / 2),
            Wheel("zrr", -L, B / 2),
        ]
        name = f"{self.name}@{opts['speed'] * 3.6:.3g}km/h"

        def at(f):
            return wheel_inputs(profile, wheels, float(opts["speed"]), f, coherence=opts["coherence"], name=name)

        return ExcitationSpectrum(
            name, float(DEFAULT_FREQS[0]), float(DEFAULT_FREQS[-1]), np.asarray(profile.n) * float(opts["speed"]), at
        )


@dataclass
class DataFileSource(ExcitationSource):
    """An excitation read from a PSD data file (interpolated when a grid is given)."""

    name: str
    path: Path
    description: str = ""
    axes: tuple = ()
    options: dict = field(default_factory=dict)

    def psd(self, freqs_hz=None, **options):
        self._check_options(options)
        data = read_psd_file(self.path)
        return data if freqs_hz is None else data.at(freqs_hz)

    def breakpoints(self, **options) -> np.ndarray:
        """The file's tabulated frequencies."""
        self._check_options(options)
        return np.asarray(read_psd_file(self.path).freqs_hz)

    def spectrum(self, **options) -> ExcitationSpectrum:
        """As :meth:`ExcitationSource.spectrum`, the file read once."""
        self._check_options(options)
        return _data_spectrum(read_psd_file(self.path))


_SEAT_TESTS = [
    # name, HP order, HP Hz, LP order, LP Hz, Gp, stated rms, rms band upper (True: 11.22 Hz)
    ("em1", 4, 1.5, 4, 2.5, 2.82, 1.71, True, "ISO 7096 EM1"),
    ("em2", 4, 1.5, 4, 3.0, 2.72, 2.05, True, "ISO 7096 EM2"),
    ("em3", 4, 1.5, 4, 3.0, 1.93, 1.73, True, "ISO 7096 EM3"),
    ("em4", 4, 1.5, 4, 3.0, 0.60, 0.96, True, "ISO 7096 EM4"),
    ("em5", 4, 1.5, 1, 3.5, 1.11, 1.94, False, "ISO 7096 EM5"),
    ("em6", 2, 6.5, 2, 9.0, 0.79, 1.65, False, "ISO 7096 EM6"),
    ("em7", 8, 3.0, 8, 3.5, 9.25, 2.36, True, "ISO 7096 EM7 (stated rms uncertain)"),
    ("em8", 4, 3.0, 2, 3.0, 1.45, 1.05, False, "ISO 7096 EM8"),
    ("em9", 4, 3.5, 2, 4.0, 2.10, 1.63, False, "ISO 7096 EM9"),
    ("ag1", 8, 3.0, 8, 3.5, 9.25, 2.26, True, "ISO 5007 agricultural tractor class 1"),
    ("ag2", 8, 2.1, 8, 2.6, 7.22, 1.94, True, "ISO 5007 agricultural tractor class 2"),
    ("ag3", 8, 1.95, 8, 2.45, 5.85, 1.74, True, "ISO 5007 agricultural tractor class 3"),
]

EXCITATIONS: dict[str, ExcitationSource] = {}


def register(source: ExcitationSource) -> None:
    """Add *source* to :data:`EXCITATIONS` under its name (replacing any of that name).

    Parameters
    ----------
    source : ExcitationSource
        The excitation to register."""
    if not isinstance(source, ExcitationSource) or not source.name:
        raise TypeError("register() takes a named ExcitationSource")
    EXCITATIONS[source.name] = source


register(GaussianBounce("iso_tractor_class1", 6.0, 3.25, 0.33, "ISO class 1 tractor, seat-attachment bounce (eq. 3.1)"))
register(GaussianBounce("iso_tractor_class2", 5.5, 2.65, 0.30, "ISO class 2 tractor, seat-attachment bounce (eq. 3.2)"))
for _n, _ho, _hf, _lo, _lf, _gp, _rms, _star, _desc in _SEAT_TESTS:
    register(
        SeatTestSpectrum(
            _n,
            _ho,
            _hf,
            _lo,
            _lf,
            _gp,
            _rms,
            (0.89, 11.22 if _star else 17.78),
            f"{_desc}: HP {_ho}-pole {_hf} Hz, LP {_lo}-pole {_lf} Hz",
            uncertain=_n == "em7",
        )
    )
for _c in "ABCDEFGH":
    register(RoadClass(f"iso8608_{_c.lower()}", _c, f"ISO 8608 road class {_c} (option speed, m/s)"))
for _c in "ABCDEFGH":
    register(
        TerrainSource(
            f"terrain_iso8608_{_c.lower()}",
            _c,
            f"four wheel inputs zfl, zfr, zrl, zrr on ISO 8608 class {_c}: axle delay and "
            "track coherence (options speed m/s, wheelbase m, track m, coherence, profile)",
        )
    )
register(
    DataFileSource(
        "silsoe_approx",
        DATA_DIR / "silsoe_approx.psd",
        "approximate Silsoe track cab-floor PSDs, five axes (reconstruction, see file)",
        axes=EXCITATION_AXES,
    )
)
register(
    DataFileSource(
        "thesis_fit",
        DATA_DIR / "thesis_fit.psd",
        "Silsoe cab-floor PSDs, five axes, fitted to the thesis' Tables 5.1-5.3 and text (docs/thesis-fit.md)",
        axes=EXCITATION_AXES,
    )
)


def get_excitation(name_or_path: str | Path, freqs_hz=None, **options) -> PSD:
    """The PSD of a named excitation or of a PSD data file.

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        A name of :data:`EXCITATIONS` or the path of a PSD data file.
    freqs_hz : array_like, optional
        Frequencies to evaluate the spectrum at (default: its own).
    **options
        Options of the named excitation (a terrain's ``speed``, ...); a data file takes none.

    Raises
    ------
    ExcitationError
        Unknown name (the valid names are listed) or a malformed file.
    """
    key = str(name_or_path)
    if key in EXCITATIONS:
        return EXCITATIONS[key].psd(freqs_hz, **options)
    path = Path(key)
    if path.suffix or "/" in key or "\\" in key:
        if options:
            raise TypeError(f"a PSD data file takes no options, got {sorted(options)}")
        data = read_psd_file(path)
        return data if freqs_hz is None else data.at(freqs_hz)
    raise ExcitationError(f"unknown excitation {key!r} (valid: {', '.join(EXCITATIONS)}, or a PSD file path)")


@dataclass(frozen=True)
class ExcitationSpectrum:
    """An excitation as a function of frequency, for integrals that choose their own frequencies.

    Attributes
    ----------
    name : str
    f_min, f_max : float
        The range of its natural grid (or data), Hz.
    breakpoints : array
        Frequencies where the spectra are not smooth (tabulated points, the
        ends of a formula's pieces).
    at : callable
        ``at(freqs_hz)`` -> :class:`PSD` of accelerations on those frequencies
        (:meth:`PSD.as_acceleration`): a formula evaluated there, data
        interpolated (log-log, zero outside the data).
    """

    name: str
    f_min: float
    f_max: float
    breakpoints: np.ndarray
    at: Callable


def excitation_spectrum(excitation: str | Path | PSD, **options) -> ExcitationSpectrum:
    """The excitation named (as :func:`get_excitation` takes it), or a :class:`PSD`, as a function of frequency.

    A PSD data file is read once; a formula is evaluated wherever asked, so an
    integral over its spectrum does not depend on any grid.
    """
    if isinstance(excitation, PSD):
        data = excitation
    else:
        key = str(excitation)
        if key in EXCITATIONS:
            return EXCITATIONS[key].spectrum(**options)
        data = get_excitation(excitation, **options)
    return _data_spectrum(data)


def _data_spectrum(data: PSD) -> ExcitationSpectrum:
    """Tabulated spectra as a function of frequency: interpolated as :meth:`PSD.at` does."""
    data = data.as_acceleration()
    return ExcitationSpectrum(data.name, data.f_min, data.f_max, np.asarray(data.freqs_hz), data.at)
