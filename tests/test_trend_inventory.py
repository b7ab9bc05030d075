"""The trend inventory of Tables 5.1-5.3: strict loading, its rules, and the firm-trend score."""

import math
import tomllib

import numpy as np
import pytest

from symride import identify as I
from symride import trend_inventory as T
from symride.errors import SymrideError

RAW = tomllib.loads(T.THESIS_TRENDS.read_text())["trends"]
CONTRADICTED = [e for e in RAW if e["status"] == T.CONTRADICTED]

GOOD = {"table": "5.1", "from": "a", "to": "b", "stated": [10.0, 20.0], "status": "firm"}


def _toml(entries) -> str:
    def value(v):
        if isinstance(v, str):
            return '"' + v.replace('"', '\\"') + '"'
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)

    return "\n".join("[[trends]]\n" + "\n".join(f"{k} = {value(v)}" for k, v in e.items()) + "\n" for e in entries)


def test_bundled_inventory_covers_every_trend_of_the_tables():
    inv = I.thesis_trend_inventory()
    counts = {s: sum(e.status == s for e in inv.values()) for s in T.STATUSES}
    assert len(inv) == 71
    assert counts == {"firm": 59, "within reading noise": 10, "contradicted": 2}


@pytest.mark.parametrize("entry", CONTRADICTED, ids=[f"{e['from']}->{e['to']}" for e in CONTRADICTED])
def test_contradicted_entries_quote_a_sentence_against_the_table(entry):
    q = entry["quote"]
    assert q[0].isupper() and q.endswith(".") and len(q.split()) >= 8
    assert entry["section"].startswith("5.")
    table = "up" if entry["stated"][1] > entry["stated"][0] else "down"
    assert entry["text_says"] != table


@pytest.mark.parametrize("entry", RAW, ids=[f"{e['from']}->{e['to']}" for e in RAW])
def test_noise_status_follows_the_ten_percent_rule(entry):
    change = abs(entry["stated"][1] / entry["stated"][0] - 1)
    if entry["status"] == T.NOISY:
        assert change < 0.10
    else:
        assert change >= 0.10 or entry["status"] == T.CONTRADICTED


HOSTILE = [
    ("unknown-key", [{**GOOD, "colour": "red"}], "unknown key(s) 'colour'"),
    ("missing-status", [{k: v for k, v in GOOD.items() if k != "status"}], "missing status"),
    ("bad-status", [{**GOOD, "status": "solid"}], "status must be one of"),
    ("bad-table", [{**GOOD, "table": "6.3"}], "table must be one of 5.1, 5.2, 5.3"),
    ("stated-three", [{**GOOD, "stated": [1.0, 2.0, 3.0]}], "stated must be [from, to]"),
    ("stated-negative", [{**GOOD, "stated": [-1.0, 2.0]}], "stated must be [from, to]"),
    ("stated-bool", [{**GOOD, "stated": [True, 2.0]}], "stated must be [from, to]"),
    ("empty-label", [{**GOOD, "from": " "}], "from must be a non-empty string"),
    ("same-row", [{**GOOD, "to": "a"}], "from and to name the same row"),
    ("noise-but-15pc", [{**GOOD, "stated": [10.0, 11.5], "status": "within reading noise"}], "+15.0 %"),
    ("firm-but-5pc", [{**GOOD, "stated": [10.0, 10.5]}], "within reading noise (below 10 %)"),
    (
        "contradicted-no-quote",
        [{**GOOD, "status": "contradicted", "section": "5.4.2", "text_says": "down"}],
        "missing: quote",
    ),
    (
        "contradicted-same-direction",
        [
            {
                **GOOD,
                "status": "contradicted",
                "section": "5.4.2",
                "text_says": "up",
                "quote": "A stiffer seat gives a larger peak here.",
            }
        ],
        "is the table's own direction",
    ),
    (
        "quote-fragment",
        [
            {
                **GOOD,
                "status": "contradicted",
                "section": "5.4.2",
                "text_says": "down",
                "quote": "softer torsional shaft provides",
            }
        ],
        "quote must be one sentence",
    ),
    (
        "bad-section",
        [
            {
                **GOOD,
                "status": "contradicted",
                "section": "chapter five",
                "text_says": "down",
                "quote": "A stiffer seat gives a smaller peak here.",
            }
        ],
        "section must be a thesis section",
    ),
    ("quote-on-firm", [{**GOOD, "quote": "A stiffer seat gives a larger peak here."}], "only a contradicted trend"),
    ("duplicate", [GOOD, GOOD], "a -> b is also trend 1"),
    ("not-a-table", None, "needs [[trends]] entries"),
]


@pytest.mark.parametrize("entries,expected", [(e, x) for _, e, x in HOSTILE], ids=[h[0] for h in HOSTILE])
def test_hostile_inventories_are_refused_with_the_problem_named(tmp_path, entries, expected):
    path = tmp_path / "inv.toml"
    path.write_text("title = 'x'\n" if entries is None else _toml(entries))
    with pytest.raises(T.TrendInventoryError) as exc:
        T.load_inventory(path)
    assert expected in str(exc.value)
    assert isinstance(exc.value, SymrideError) and isinstance(exc.value, ValueError)


def test_every_problem_is_reported_at_once(tmp_path):
    path = tmp_path / "inv.toml"
    path.write_text(_toml([{**GOOD, "status": "solid"}, {**GOOD, "from": "c", "table": "9"}]))
    with pytest.raises(T.TrendInventoryError) as exc:
        T.load_inventory(path)
    assert len(exc.value.problems) == 2


def test_not_toml_is_refused(tmp_path):
    path = tmp_path / "inv.toml"
    path.write_text("[[trends]\n")
    with pytest.raises(T.TrendInventoryError, match="not valid TOML"):
        T.load_inventory(path)


MUTATIONS = [
    ("dropped-entry", lambda es: es[1:], "is not in the inventory"),
    ("wrong-value", lambda es: [{**es[0], "stated": [48.0, 24.0]}] + es[1:], "the inventory gives Table 5.1, 48"),
    ("wrong-table", lambda es: [{**es[0], "table": "5.2"}] + es[1:], "the inventory gives Table 5.2"),
    (
        "invented-pair",
        lambda es: es + [{**GOOD, "from": "Kc = 10 kN/m", "to": "Kz = 7 kN/m", "stated": [49.0, 24.1]}],
        "no such pair of successive rows",
    ),
]


@pytest.mark.parametrize("mutate,expected", [(m, x) for _, m, x in MUTATIONS], ids=[m[0] for m in MUTATIONS])
def test_inventory_is_checked_against_the_study_files(tmp_path, monkeypatch, mutate, expected):
    path = tmp_path / "inv.toml"
    path.write_text(_toml(mutate([dict(e) for e in RAW])))
    monkeypatch.setattr(T, "THESIS_TRENDS", path)
    I.thesis_trend_inventory.cache_clear()
    try:
        with pytest.raises(T.TrendInventoryError) as exc:
            I.thesis_trend_inventory()
        assert expected in str(exc.value)
    finally:
        monkeypatch.undo()
        I.thesis_trend_inventory.cache_clear()


def _synthetic(seed: int) -> I.StudyComparison:
    """The thesis' table rows with seeded random predictions."""
    rng = np.random.default_rng(seed)
    data = I.study_data("table5.1") + I.study_data("table5.2") + I.study_data("table5.3")
    rows = [
        {
            "label": d.label,
            "model": d.model,
            "axis": d.axis,
            "kind": d.kind,
            "relation": d.relation,
            "parameter": d.parameter,
            "stated": d.value,
            "predicted": float(p),
            "ratio": float(p / d.value),
            "holdout": False,
            "satisfied": None,
            "converged": True,
        }
        for d, p in zip(data, rng.lognormal(0.0, 1.0, len(data)))
    ]
    return I.StudyComparison(rows)


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4], ids=lambda s: f"seed{s}")
def test_firm_score_equals_an_independent_count(seed):
    comp = _synthetic(seed)
    predicted = {r["label"]: r["predicted"] for r in comp.rows}
    firm = [e for e in RAW if e["status"] == "firm"]
    agree = sum((predicted[e["to"]] > predicted[e["from"]]) == (e["stated"][1] > e["stated"][0]) for e in firm)
    assert comp.firm_trend_agreement == pytest.approx(agree / len(firm), abs=0)
    d = comp.as_dict()
    assert d["firm_trends"] == 59 and d["firm_trends_agreeing"] == agree
    for key in ("rows", "trends", "trend_agreement", "fit_error", "holdout_error", "bounds_satisfied"):
        assert key in d  # the old keys stay


def test_all_agreeing_predictions_score_one():
    comp = _synthetic(0)
    rows = [{**r, "predicted": r["stated"]} for r in comp.rows]
    c = I.StudyComparison(rows)
    assert c.firm_trend_agreement == 1.0 and c.trend_agreement == 1.0


def test_a_users_study_with_other_values_is_not_scored_as_the_thesis():
    comp = _synthetic(0)
    rows = [{**r, "stated": r["stated"] * 1.5} for r in comp.rows]
    c = I.StudyComparison(rows)
    assert all(t["status"] is None for t in c.trends())
    assert math.isnan(c.firm_trend_agreement)
    assert c.trend_counts()["unlisted"]["trends"] == 71


@pytest.mark.parametrize(
    "a,b,expected",
    [
        (1.0, 1.0 + 1e-9, "flat"),
        (1.0, 1.0 - 1e-9, "flat"),
        (2.0, 2.1, "up"),
        (2.0, 1.9, "down"),
        (1.0, 1.0 + 1e-5, "up"),
    ],
    ids=["tie-up", "tie-down", "up", "down", "small-but-real"],
)
def test_predicted_ties_are_flat(a, b, expected):
    assert T.direction(a, b, T.FLAT) == expected


def test_a_flat_prediction_agrees_with_no_trend():
    comp = _synthetic(0)
    rows = [{**r, "predicted": 1.0} for r in comp.rows]
    c = I.StudyComparison(rows)
    assert c.firm_trend_agreement == 0.0 and all(t["predicted"] == "flat" for t in c.trends())


# ---------------------------------------------------------------- firm trends as fit residuals
@pytest.mark.parametrize(
    "held,expected",
    [((), 14), (("Kz = 8.5 kN/m",), 13), (("Kc = 30 kN/m", "Fy = 40 N"), 12)],
    ids=["none-held", "middle-row-held", "two-rows-held"],
)
def test_firm_pairs_of_the_fitted_rows(held, expected):
    data = [d for d in I.study_data("table5.1") if d.label not in held]
    pairs = I._firm_pairs(data)
    assert len(pairs) == expected
    for i, j, sign in pairs:
        assert sign == (1 if data[j].value > data[i].value else -1)


@pytest.mark.parametrize("weight", [-1.0, float("nan"), 1000.0, "2"], ids=["negative", "nan", "huge", "string"])
def test_trend_weight_is_checked(weight):
    data = I.study_data("table5.1")[:10]
    with pytest.raises(I.IdentificationError, match="trend_weight"):
        I.identify_input(data, [I.PeakForm("z", ((1.0, 4.0),))], trend_weight=weight, max_nfev=1)
