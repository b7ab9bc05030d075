"""The frequency ranges analyses run over, named once with the reason for each.

Two different concepts, kept apart:

* the range of the **criteria** (what ISO 2631 weights): a ride assessment
  integrates over :data:`ASSESSMENT_RANGE`, clipped to the excitation's own
  range;
* the ranges of the **thesis' studies** (where the terrain excites a tractor
  and where the thesis looked): a design problem's spectra
  (:data:`DESIGN_RANGE`), the default band of its objective and constraints
  and of the identification studies (:data:`FIGURE_BAND`), and the report's
  harmonic comparisons (:data:`HARMONIC_RANGE`).

The third-octave bands of the 1985 criterion (1-80 Hz nominal centres) are in
:mod:`symride.criteria.bands`.
"""

from __future__ import annotations

__all__ = ["ASSESSMENT_RANGE", "DESIGN_RANGE", "FIGURE_BAND", "HARMONIC_RANGE"]

#: Hz: the range of a ride assessment's integrals (clipped to the excitation's).  80 Hz is the top of ISO 2631
#: (the 1985 boundaries' 1-80 Hz, the 1997 weightings' 0.5-80 Hz); 0.05 Hz lies below the lowest band limit of
#: any ISO 2631-1:1997 weighting (Wf's 0.08 Hz high-pass), so no weighted rms loses anything below it, and is
#: where the bundled formula excitations start.
ASSESSMENT_RANGE = (0.05, 80.0)
#: Hz: the range of a design problem's spectra: the seeds of its maxima, the range of its integrals and of its
#: Gaussian linearization.  The terrain excites a tractor at 1-5 Hz (thesis sect. 1.2); 0.1-20 Hz holds every
#: resonance of the bundled seats and cabs (0.3-10 Hz) with a decade's margin above.
DESIGN_RANGE = (0.1, 20.0)
#: Hz: the band of the thesis' response figures (Figs. 5.x-6.x): the default band of a problem's objective and
#: constraints and the range of an identification study's predictions.
FIGURE_BAND = (0.2, 20.0)
#: Hz: the range of the report's linearized-against-integrated transmissibility curves: the thesis' harmonic
#: figures (ch. 4 and 7) around the seats' 1-3 Hz resonances.
HARMONIC_RANGE = (0.3, 10.0)
