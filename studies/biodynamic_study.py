"""Rigid and biodynamic operators: where the thesis' rigid-mass assumption stops holding, on a rigid seat, on the
bundled bounce seat and at the end of the tractor chain.  Writes docs/biodynamic-study.md.  Run from the repository
root (about 2 minutes: ten time integrations of 300 s)::

    python studies/biodynamic_study.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from _generated import page_main

import symride

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "biodynamic-study.md"
BODY = "operator_vertical_4dof"
TOLERANCES = (0.05, 0.1, 0.2, 0.5)
FIXED_SHARES = (0.0, 0.1, 0.2)
SEAT_EXCITATIONS = ("iso_tractor_class1", "iso_tractor_class2", "ag2", "em6")
SPEEDS = (1.0, 2.0, 3.0, 4.0, 5.0, 7.0)
#: simulated seconds of each time-domain ride, and the excitation whose bands are tabulated
SIM_SECONDS = 300.0
BAND_EXCITATION = "iso_tractor_class2"
SIM_SPEED = 3.0


def _agrees_up_to(f: np.ndarray, a: np.ndarray, b: np.ndarray, tolerance: float) -> float:
    """The highest frequency of *f* below which ``|a| / |b|`` stays within *tolerance* of 1 (the last one when it
    never departs)."""
    off = np.abs(np.abs(a) / np.abs(b) - 1.0) > tolerance
    return float(f[-1]) if not off.any() else float(f[max(int(np.argmax(off)) - 1, 0)])


def _linearized(num, excitation: str, f: np.ndarray):
    """*num* with its nonlinear laws replaced by their Gaussian linearization under *excitation* (as the ride
    assessment does)."""
    return symride.gaussian_linearized_model(num, symride.get_excitation(excitation, f), f)[0]


def _body_section() -> list[str]:
    num = symride.load(BODY).numeric("nominal")
    f = np.linspace(0.1, 20.0, 1991)
    dp = symride.driving_point(num, "z0", f)
    stht = num.transmissibility(f, "z4", "z0")
    am = np.abs(dp.apparent_mass)
    lines = [
        "## The body on a rigid seat",
        "",
        f"`{BODY}` (nominal set: the published parameters, {dp.static_mass:.1f} kg on the seat), driven at "
        "the seat surface z0.",
        "",
        "| mode | frequency (Hz) | damping ratio | kind |",
        "|---|---|---|---|",
    ]
    for m in num.modes():
        lines.append(f"| `{m.coordinate}` | {m.frequency_hz:.2f} | {m.damping_ratio:.3f} | {m.kind} |")
    i, j = int(np.argmax(am)), int(np.argmax(stht))
    lines += [
        "",
        "| response | peak (Hz) | peak value | the thesis (Table 1.6, sitting) |",
        "|---|---|---|---|",
        f"| apparent mass | {f[i]:.2f} | {am[i] / dp.static_mass:.2f} x the static mass | first resonance "
        "5 Hz (Coermann), 4.5 Hz (Suggs), 4-6 Hz (Payne) |",
        f"| seat-to-head transmissibility | {f[j]:.2f} | {stht[j]:.2f} | (not tabulated) |",
        "",
        "Where a rigid mass stops describing the body (the apparent mass leaves the static mass by more than "
        'the tolerance; `DrivingPointResponse.rigid_up_to`); the thesis keeps its operator rigid "up to '
        "4.5 Hz\" (sect. 2.2, after Coermann's impedance):",
        "",
        "| tolerance | rigid up to (Hz) |",
        "|---|---|",
    ]
    lines += [f"| {t:.0%} | {dp.rigid_up_to(t):.2f} |" for t in TOLERANCES]
    lines += [
        "",
        "At 4.5 Hz the apparent mass is "
        f"{np.interp(4.5, f, am) / dp.static_mass:.2f} times the static mass: the resonance the thesis "
        "places above its rigid range is already there.",
        "",
        "Against the mean normalized apparent mass of 60 seated subjects (Fairley and Griffin, 1989), as the "
        "single-degree-of-freedom form the Biomedical Engineering and Design Handbook quotes for it "
        "(f0 = 5 Hz, damping ratio 0.475, with a mass fixed to the seat whose share it does not give; "
        "`symride.sdof_apparent_mass`), 0.5-10 Hz:",
        "",
        "| fixed share | mean's peak (Hz, value) | body / mean, lowest | body / mean, highest (at Hz) |",
        "|---|---|---|---|",
    ]
    band = (f >= 0.5) & (f <= 10.0)
    for share in FIXED_SHARES:
        mean = np.abs(symride.sdof_apparent_mass(f, 5.0, 0.475, share))
        q = dp.normalized()[band] / mean[band]
        p = int(np.argmax(mean))
        lines.append(
            f"| {share:.0%} | {f[p]:.2f}, {mean[p]:.2f} | {q.min():.2f} | {q.max():.2f} "
            f"({f[band][int(np.argmax(q))]:.2f}) |"
        )
    lines += [
        "",
        "The body follows the subjects' mean within 20 % for a fixed share up to 10 %; it resonates a "
        "little higher and more sharply than the mean (the mean of many subjects is flatter than any one "
        "of them).",
        "",
    ]
    return lines


def _seat_section() -> list[str]:
    rigid_model, bio_model = symride.load("seat_bounce"), symride.load("seat_bounce_4dof")
    f = np.geomspace(0.3, 20.0, 600)
    lines = [
        "## On the bundled bounce seat",
        "",
        "`seat_bounce` (the thesis' 85 kg rigid operator on the cushion) against `seat_bounce_4dof` (the body "
        "scaled to 83 kg on a 2 kg cushion top: the same static load on the suspension).  Transmissibility "
        "from the floor to the seat surface (the rigid operator `z1`; the cushion top `seat.z1`) of the "
        "Gaussian-linearized seats under the class 2 seat-attachment input, and the highest frequency below "
        "which the rigid operator's stays within the tolerance of the biodynamic one:",
        "",
        "| set | peak, rigid (Hz, value) | peak, biodynamic (Hz, value) | floor-to-head peak (Hz, value) | "
        "within 10 % up to (Hz) | within 20 % up to (Hz) |",
        "|---|---|---|---|---|---|",
    ]
    for set_name in ("optimal", "nominal"):
        rigid = _linearized(rigid_model.numeric(set_name), "iso_tractor_class2", f)
        bio = _linearized(bio_model.numeric(set_name), "iso_tractor_class2", f)
        tr, tb = rigid.transmissibility(f, "z1", "z0"), bio.transmissibility(f, "seat.z1", "z0")
        th = bio.transmissibility(f, "operator.z4", "z0")
        r, b, h = int(np.argmax(tr)), int(np.argmax(tb)), int(np.argmax(th))
        lines.append(
            f"| {set_name} | {f[r]:.2f}, {tr[r]:.2f} | {f[b]:.2f}, {tb[b]:.2f} | {f[h]:.2f}, {th[h]:.2f} | "
            f"{_agrees_up_to(f, tr, tb, 0.1):.2f} | {_agrees_up_to(f, tr, tb, 0.2):.2f} |"
        )
    lines += [
        "",
        "Ride (ISO 2631-1:1997 Wk-weighted rms, m/s^2, 8 h; optimal set) at the seat surface, where the "
        "standard measures, by the Gaussian linearization (`eqlin`) and by time integration of "
        f"{SIM_SECONDS:g} s of a seeded sine series (`simulate`, seed 1), and at the biodynamic operator's "
        "head:",
        "",
        "| excitation | rigid, eqlin | rigid, simulate | biodynamic, eqlin | biodynamic, simulate | "
        "rigid / biodynamic (simulate) | biodynamic head (simulate) |",
        "|---|---|---|---|---|---|---|",
    ]
    bands = None
    for exc in SEAT_EXCITATIONS:
        lin = [symride.assess_ride(m, exc, "optimal", n_freq=400) for m in (rigid_model, bio_model)]
        sim = [
            symride.assess_ride(m, exc, "optimal", method="simulate", duration=SIM_SECONDS, seed=1)
            for m in (rigid_model, bio_model)
        ]
        (la, lb), (sa, sb) = ([r.axes["vertical"].weighted_rms for r in pair] for pair in (lin, sim))
        lines.append(
            f"| {exc} | {la:.3f} | {sa:.3f} | {lb:.3f} | {sb:.3f} | {sa / sb:.2f} | "
            f"{sim[1].head['vertical'].weighted_rms:.3f} |"
        )
        if exc == BAND_EXCITATION:
            bands = (lin, sim)
    lin, sim = bands
    lines += [
        "",
        f"One-third-octave band rms (m/s^2, unweighted) at the seat surface under {BAND_EXCITATION}:",
        "",
        "| band (Hz) | rigid, eqlin | rigid, simulate | biodynamic, eqlin | biodynamic, simulate |",
        "|---|---|---|---|---|",
    ]
    centres = lin[0].axes["vertical"].band_centres_hz
    for i, c in enumerate(centres):
        if 1.0 <= c <= 31.5:
            cells = " | ".join(f"{r.axes['vertical'].band_rms[i]:.3f}" for r in (lin[0], sim[0], lin[1], sim[1]))
            lines.append(f"| {c:g} | {cells} |")
    lines += [""]
    return lines


def _chain_section() -> list[str]:
    rigid = symride.ride_over_speed(symride.load("tractor_cab_seat"), "terrain_iso8608_d", SPEEDS, n_freq=400)
    bio = symride.ride_over_speed(symride.load("tractor_cab_seat_4dof"), "terrain_iso8608_d", SPEEDS, n_freq=400)
    lines = [
        "## At the end of the tractor chain",
        "",
        "`tractor_cab_seat` (rigid operator) against `tractor_cab_seat_4dof` (the same tractor, cab and seat "
        "with the biodynamic operator), ISO 8608 class D terrain with the axle delay and the isotropic-road "
        "coherence, nominal sets; vertical Wk-weighted rms (m/s^2) and the health vector sum (8 h):",
        "",
        "| speed (km/h) | rigid: vertical | biodynamic: seat surface | rigid / biodynamic | biodynamic: head | "
        "vector sum, rigid | vector sum, biodynamic |",
        "|---|---|---|---|---|---|---|",
    ]
    rv, bv, bh = rigid.weighted_rms("vertical"), bio.weighted_rms("vertical"), bio.head_weighted_rms("vertical")
    for k, v in enumerate(SPEEDS):
        lines.append(
            f"| {v * 3.6:.3g} | {rv[k]:.3f} | {bv[k]:.3f} | {rv[k] / bv[k]:.2f} | {bh[k]:.3f} | "
            f"{rigid.vector_sum[k]:.3f} | {bio.vector_sum[k]:.3f} |"
        )
    sim = [
        symride.assess_ride(
            symride.load(m),
            "terrain_iso8608_d",
            excitation_options={"speed": SIM_SPEED},
            method="simulate",
            duration=SIM_SECONDS,
            seed=1,
        )
        for m in ("tractor_cab_seat", "tractor_cab_seat_4dof")
    ]
    sr, sb = (a.axes["vertical"].weighted_rms for a in sim)
    lines.append(
        f"| {SIM_SPEED * 3.6:.3g}, simulate ({SIM_SECONDS:g} s) | {sr:.3f} | {sb:.3f} | {sr / sb:.2f} | "
        f"{sim[1].head['vertical'].weighted_rms:.3f} | {sim[0].vector_sum:.3f} | {sim[1].vector_sum:.3f} |"
    )
    lines += ["", "Rows by the Gaussian linearization of the seat at each speed, the last by time integration.", ""]
    return lines


def study() -> str:
    lines = [
        "# Rigid and biodynamic operators",
        "",
        "Generated by `studies/biodynamic_study.py`; do not edit by hand.  Models `operator_vertical_4dof` "
        "(Boileau and Rakheja, 1998), `seat_bounce` and `seat_bounce_4dof`, `tractor_cab_seat` and "
        "`tractor_cab_seat_4dof`.  Method and sources: [biodynamic.md](biodynamic.md).",
        "",
    ]
    return "\n".join(lines + _body_section() + _seat_section() + _chain_section())


def main(argv=None) -> int:
    return page_main(__doc__.splitlines()[0], OUT, study, argv)


if __name__ == "__main__":
    raise SystemExit(main())
