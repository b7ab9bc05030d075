"""Generated families of malformed input driven through ``symride.cli.main``: no traceback escapes.

Every case must end with exit status 0 (the mutation happened to be valid)
or 2 with one ``symride: error:`` message on stderr and nothing on stdout;
status 3 (an internal error) or an exception fails the test.  The families:

* model files: every key of a real model file replaced by a value of each
  wrong TOML type, every expression replaced by hostile text, hostile names
  and display strings, ``extends`` pointing anywhere;
* PSD data files and report recipes with broken headers, values and types;
* command-line arguments out of range or of the wrong kind;
* output folders that cannot take a report.
"""

import copy
import math
import os
import re
import tomllib
from pathlib import Path

import pytest

from symride.cli import main
from symride.design.problems import objective_kinds

ROOT = Path(__file__).resolve().parents[1]
BASE = tomllib.loads((ROOT / "models" / "seat_bounce.toml").read_text(encoding="utf-8"))


# ------------------------------------------------------------------ TOML writer (tests only)
def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf") if not math.isnan(v) else "nan"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def _key(k: str) -> str:
    return k if k.replace("_", "").isalnum() and k.isascii() else _value(k)


def dump(data: dict) -> str:
    lines = []
    tables = {}
    for k, v in data.items():
        if isinstance(v, dict) and k in ("parameters", "sets", "report", "ride", "notes"):
            tables[k] = v
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            tables[k] = v
        else:
            lines.append(f"{_key(k)} = {_value(v)}")
    for k, v in tables.items():
        if isinstance(v, list):
            for entry in v:
                lines.append(f"[[{_key(k)}]]")
                lines += [f"{_key(a)} = {_value(b)}" for a, b in entry.items()]
        else:
            lines.append(f"[{_key(k)}]")
            lines += [f"{_key(a)} = {_value(b)}" for a, b in v.items()]
    return "\n".join(lines) + "\n"


def _paths(node, prefix=()):
    """Every (path, value) leaf-or-table of the data, for mutation."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield prefix + (k,), v
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield prefix + (i,), v
            yield from _paths(v, prefix + (i,))


def _set(data, path, value):
    out = copy.deepcopy(data)
    node = out
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value
    return out


WRONG = {"int": 7, "bool": True, "list": [1, "x"], "table": {"a": 1}}
TYPE_CASES = [
    (path, kind)
    for path, value in _paths(BASE)
    for kind in WRONG
    if type(value) is not type(WRONG[kind]) and not (kind == "table" and isinstance(value, dict))
]
TYPE_CASES = TYPE_CASES[::3]  # every third mutation: all keys and kinds still appear, a third of the time

HOSTILE_EXPRESSIONS = {
    "tower-power": "10**10**10",
    "big-power": "Kz**100000",
    "symbolic-power": "Kz**Kz",
    "flat-chain": "+".join(["Kz"] * 1000),
    "unary-chain": "-" * 1990 + "Kz",
    "nested": "(" * 300 + "Kz" + ")" * 300,
    "huge-int": "9" * 400,
    "huge-float": "1e400",
    "div-zero": "Kz/0",
    "zero-over-zero": "0/0*Kz",
    "call": "__import__('os').system('true')",
    "attribute": "Kz.real",
    "lambda": "(lambda: 1)()",
    "string": "'Kz'",
    "fullwidth": "\uff2bz",
    "bold": "\U0001d40az",
    "nul": "Kz\x00",
    "empty": "   ",
    "unknown": "Kzz",
    "compare": "Kz < 1",
    "walrus": "(x := 1)",
    "subscript": "Kz[0]",
    "fstring": "f'{Kz}'",
    "starred": "*Kz",
    "bitop": "Kz ^ 2",
    "matmul": "Kz @ Kz",
    "newline": "Kz\n+1",
    "units": "Cc*0.05",
    "complex": "1j*Kz",
    "ellipsis": "...",
    "long": "Kz+" * 1000 + "Kz",
}
HOSTILE_NAMES = {
    "dotdot": "../x",
    "absolute": "/tmp/x",
    "index": "index",
    "empty": "",
    "space": "a b",
    "unicode": "K\u00e9",
    "fullwidth": "\uff2b",
    "keyword": "lambda",
    "long": "K" * 500,
    "newline": "K\n",
    "html": "<script>",
    "numpy-name": "array",
    "digit": "1K",
}


def _write(tmp_path, data, name="m.toml") -> str:
    path = tmp_path / name
    path.write_text(dump(data), encoding="utf-8")
    return str(path)


def _check(capsys, args):
    code = main(list(args))
    out, err = capsys.readouterr()
    assert code in (0, 2), f"exit {code}: {err}"
    if code == 2:
        assert err.startswith("symride: error:"), err
        assert out == "", out
        assert "Traceback" not in err
        assert len(err) < 20_000, "error message not bounded"
    return code, out, err


@pytest.mark.parametrize(("path", "kind"), TYPE_CASES, ids=[f"{'.'.join(map(str, p))}={k}" for p, k in TYPE_CASES])
def test_model_file_wrong_types(capsys, tmp_path, path, kind):
    _check(capsys, ["show", _write(tmp_path, _set(BASE, path, WRONG[kind])), "--json"])


EXPR_SLOTS = {
    "deflection": ("links", 1, "deflection"),
    "coefficient": ("links", 1, "spring"),
    "mass": ("bodies", 0, "mass"),
    "derived": ("parameters", "Kc", "derived"),
}


@pytest.mark.parametrize("slot", list(EXPR_SLOTS))
@pytest.mark.parametrize("text", list(HOSTILE_EXPRESSIONS.values()), ids=list(HOSTILE_EXPRESSIONS))
def test_model_file_hostile_expressions(capsys, tmp_path, slot, text):
    data = _set(BASE, EXPR_SLOTS[slot], text)
    code, _, err = _check(capsys, ["show", _write(tmp_path, data), "--json"])
    assert code == 2, "a hostile expression was accepted"


@pytest.mark.parametrize("where", ["model", "coordinate", "parameter", "link", "output-display", "display"])
@pytest.mark.parametrize("name", list(HOSTILE_NAMES.values()), ids=list(HOSTILE_NAMES))
def test_model_file_hostile_names(capsys, tmp_path, where, name):
    data = copy.deepcopy(BASE)
    if where == "model":
        data["name"] = name
    elif where == "coordinate":
        data["coordinates"][0]["name"] = name
    elif where == "parameter":  # rename Kc everywhere
        text = re.sub(r"\bKc\b", name.replace("\\", "\\\\"), dump(data))
        path = tmp_path / "m.toml"
        path.write_text(text, encoding="utf-8")
        code, out, err = _check(capsys, ["modes", str(path), "--json"])
        assert code == (0 if name in ("array", "index") else 2), err  # numpy names do not clash with generated code
        return
    elif where == "link":
        data["links"][0]["name"] = name
    elif where == "output-display":
        data["coordinates"][1]["display"] = name + "<b>"
    else:
        data["parameters"]["Kc"]["display"] = name + "</math><script>alert(1)</script>"
    code, out, err = _check(capsys, ["show", _write(tmp_path, data), "--json"])
    if where in ("output-display", "display") or name not in ("index", "array"):
        assert code == 2


def _extends_targets(tmp_path):
    fifo = tmp_path / "fifo.toml"
    os.mkfifo(fifo)
    (tmp_path / "sub").mkdir()
    return {
        "absolute": str(ROOT / "models" / "cab5.toml"),
        "parent": "../models/cab5.toml",
        "dev-zero": "/dev/zero",
        "fifo": "fifo.toml",
        "folder": "sub/",
        "missing": "nope.toml",
        "unknown-bundled": "cab6",
        "bad-name": "cab 5",
        "number": 5,
        "cycle": "m.toml",
        "device-relative": "../../../../../../dev/zero",
    }


@pytest.mark.parametrize(
    "target",
    [
        "absolute",
        "parent",
        "dev-zero",
        "fifo",
        "folder",
        "missing",
        "unknown-bundled",
        "bad-name",
        "number",
        "cycle",
        "device-relative",
    ],
)
def test_extends_is_confined(capsys, tmp_path, target):
    ref = _extends_targets(tmp_path)[target]
    code, _, err = _check(capsys, ["show", _write(tmp_path, {**BASE, "extends": ref}), "--json"])
    assert code == 2


PSD_GOOD = "# units: Hz, (m/s^2)^2/Hz\nf, z\n1.0, 0.5\n2.0, 0.4\n4.0, 0.1\n"
PSD_BAD = {
    "empty": "",
    "no-units": "f, z\n1, 2\n2, 3\n",
    "garbage": "\x00\x01\x02" * 100,
    "huge-line": "# units: Hz, (m/s^2)^2/Hz\nf, z\n" + "1," + "9" * 100_000 + "\n",
    "many-bad-rows": "# units: Hz, (m/s^2)^2/Hz\nf, z\n" + "x, y\n" * 5000,
    "overflow-g": "# units: Hz, g^2/Hz\nf, z\n1, 1e307\n2, 1e307\n",
    "nan": PSD_GOOD.replace("0.5", "nan"),
    "negative": PSD_GOOD.replace("0.5", "-0.5"),
    "decreasing": PSD_GOOD.replace("2.0, 0.4", "0.5, 0.4"),
    "unit": PSD_GOOD.replace("(m/s^2)^2/Hz", "furlong"),
    "cross-alone": "# units: Hz, (m/s^2)^2/Hz, -\nf, z, Re(z,x)\n1, 1, 0\n2, 1, 0\n",
    "latin1": "# units: Hz, (m/s^2)^2/Hz\nf, z\n1, 0.5\n2, 0.4\n# caf\xe9\n",
}


@pytest.mark.parametrize("case", list(PSD_BAD))
def test_malformed_psd_files(capsys, tmp_path, case):
    path = tmp_path / "bad.psd"
    text = PSD_BAD[case]
    path.write_bytes(text.encode("latin-1") if case == "latin1" else text.encode("utf-8", "surrogatepass"))
    code, _, err = _check(capsys, ["ride", "seat_bounce", "--excitation", str(path), "--method", "linear"])
    assert code == 2


def test_psd_file_with_byte_order_mark_is_read(capsys, tmp_path):
    path = tmp_path / "bom.psd"
    path.write_bytes(b"\xef\xbb\xbf" + PSD_GOOD.encode())
    code, out, err = _check(capsys, ["ride", "seat_bounce", "--excitation", str(path), "--json"])
    assert code == 0, err


RECIPES = {
    "n_freq-huge": "n_freq = 100000000",
    "n_freq-float": "n_freq = 1e8",
    "n_freq-bool": "n_freq = true",
    "freq-order": "freq_min = 5.0\nfreq_max = 1.0",
    "freq-inf": "freq_max = inf",
    "unknown-key": "colour = 'red'",
    "sets-type": "sets = 'nominal'",
    "sets-items": "sets = [1, 2]",
    "missing-set": "sets = ['nope']",
    "title-type": "title = 3",
    "models-type": "models = [1]",
    "unknown-model": "models = ['cab9']",
    "hours": "hours = 100.0",
    "method": "ride_method = 'fast'",
    "excitation": "excitations = ['nope']",
    "not-toml": "= = =",
    "amplitude": "nonlinear_amplitude = -1.0",
    "design-type": "design = 1",
}


@pytest.mark.parametrize("case", list(RECIPES))
def test_malformed_recipes(capsys, tmp_path, case):
    path = tmp_path / "r.toml"
    path.write_text(RECIPES[case] + "\n", encoding="utf-8")
    out = tmp_path / "out"
    code, _, err = _check(capsys, ["report", "seat_onoff", "--recipe", str(path), "--out", str(out)])
    assert code == 2
    assert not out.exists(), "a failed report wrote something"


ARGS = {
    "freqs-huge": [
        "harmonic",
        "seat_onoff",
        "--input",
        "z0",
        "--output",
        "z1",
        "--freqs",
        "0.1:20:100000000",
        "--amplitude",
        "1",
    ],
    "freqs-list-huge": [
        "harmonic",
        "seat_onoff",
        "--input",
        "z0",
        "--output",
        "z1",
        "--freqs",
        ",".join(["1"] * 20000),
        "--amplitude",
        "1",
    ],
    "freqs-text": ["harmonic", "seat_onoff", "--input", "z0", "--output", "z1", "--freqs", "a:b:c", "--amplitude", "1"],
    "freqs-high": ["harmonic", "seat_onoff", "--input", "z0", "--output", "z1", "--freqs", "1e9", "--amplitude", "1"],
    "simulate-low": [
        "harmonic",
        "seat_onoff",
        "--input",
        "z0",
        "--output",
        "z1",
        "--freqs",
        "1e-5",
        "--amplitude",
        "1",
        "--method",
        "simulate",
    ],
    "amplitude-inf": [
        "harmonic",
        "seat_onoff",
        "--input",
        "z0",
        "--output",
        "z1",
        "--freqs",
        "1",
        "--amplitude",
        "inf",
    ],
    "amplitude-huge": [
        "harmonic",
        "seat_onoff",
        "--input",
        "z0",
        "--output",
        "z1",
        "--freqs",
        "1",
        "--amplitude",
        "1e300",
    ],
    "set-huge": ["modes", "seat_bounce", "--set", "Kz=1e300"],
    "set-tiny-mass": ["modes", "seat_bounce", "--set", "M0=1e-15"],
    "set-name": ["modes", "seat_bounce", "--set", "=5"],
    "set-typo": ["modes", "seat_bounce", "--set", "Kzz=5"],
    "speed-file": ["ride", "seat_bounce", "--excitation", str(ROOT / "examples" / "my_floor.psd"), "--speed", "3"],
    "speed-named": ["ride", "seat_bounce", "--excitation", "silsoe_approx", "--speed", "3"],
    "duration": ["ride", "seat_bounce", "--excitation", "silsoe_approx", "--method", "simulate", "--duration", "1e9"],
    "fs": ["ride", "seat_bounce", "--excitation", "silsoe_approx", "--method", "simulate", "--fs", "1e7"],
    "seed": ["ride", "seat_bounce", "--excitation", "silsoe_approx", "--method", "simulate", "--seed", "-1"],
    "model-long": ["show", "x" * 10000],
    "model-dir": ["show", str(ROOT / "models")],
    "model-dev": ["show", "/dev/null"],
    "model-python": ["show", str(ROOT / "symride" / "cli.py")],
    "excitation-dev": ["ride", "seat_bounce", "--excitation", "/dev/zero"],
    "excitation-dir": ["ride", "seat_bounce", "--excitation", str(ROOT / "examples") + "/"],
    "recipe-dev": ["report", "--recipe", "/dev/zero"],
}


@pytest.mark.slow
@pytest.mark.parametrize("case", list(ARGS))
def test_malformed_arguments(capsys, case):
    code, _, err = _check(capsys, ARGS[case])
    assert code == 2


def _out_targets(tmp_path):
    (tmp_path / "file").write_text("x")
    (tmp_path / "theirs").mkdir()
    (tmp_path / "theirs" / "thesis.docx").write_text("precious")
    return {
        "file": tmp_path / "file",
        "dev-null": Path("/dev/null"),
        "proc": Path("/proc/symride-report"),
        "theirs": tmp_path / "theirs",
        "under-file": tmp_path / "file" / "out",
    }


@pytest.mark.slow
@pytest.mark.parametrize("target", ["file", "dev-null", "proc", "theirs", "under-file"])
def test_unusable_output_folders(capsys, tmp_path, target):
    out = _out_targets(tmp_path)[target]
    code, _, err = _check(capsys, ["report", "seat_lateral", "--out", str(out), "--quiet"])
    assert code == 2
    if target == "theirs":
        assert (out / "thesis.docx").read_text() == "precious"


# ================================================================== issue 22 (studies and design: seeds, schedulers,
# ================================================================== objectives, studies, speeds), appended block
_SEED_COMMANDS = {
    "ride": ["ride", "seat_bounce", "--excitation", "silsoe_approx", "--method", "simulate", "--duration", "10"],
    "identify": ["identify", "table5.1"],
    "optimize": ["optimize", "--problem", "bounce_seat"],
}


@pytest.mark.parametrize("seed", ["-1", "4294967296", str(10**30)], ids=["negative", "2^32", "huge"])
@pytest.mark.parametrize("command", sorted(_SEED_COMMANDS))
def test_i22_seeds_out_of_range_are_refused_by_every_command(capsys, command, seed):
    code, _, err = _check(capsys, _SEED_COMMANDS[command] + [f"--seed={seed}"])
    assert code == 2 and "--seed must be an integer from 0 to 4294967295" in err and seed[:20] in err


_SCHEDULERS = [
    "inproc://x",
    "tls://127.0.0.1:8786",
    "ucx://127.0.0.1:8786",
    "http://127.0.0.1:8787",
    "tcp://",
    "127.0.0.1",
    "tcp://127.0.0.1:99999",
    "=cmd|' /C calc'!A0",
]


@pytest.mark.parametrize(
    "address", _SCHEDULERS, ids=["inproc", "tls", "ucx", "http", "no-host", "no-port", "bad-port", "formula"]
)
@pytest.mark.parametrize("command", ["sweep", "optimize"])
def test_i22_scheduler_addresses_name_the_valid_schemes(capsys, command, address):
    base = (
        ["sweep", "seat_bounce", "--vary", "Kz=7000,8000", "--excitation", "silsoe_approx"]
        if command == "sweep"
        else ["optimize", "--problem", "bounce_seat"]
    )
    code, _, err = _check(capsys, base + ["--scheduler", address, "--scheduler-timeout", "1"])
    assert code == 2 and "tcp://" in err and "internal error" not in err


@pytest.mark.parametrize("timeout", ["0", "-1", "nan", "inf", "1e9"], ids=["zero", "negative", "nan", "inf", "huge"])
def test_i22_scheduler_timeouts_are_bounded(capsys, timeout):
    code, _, err = _check(
        capsys,
        [
            "sweep",
            "seat_bounce",
            "--vary",
            "Kz=7000,8000",
            "--excitation",
            "silsoe_approx",
            "--scheduler",
            "tcp://127.0.0.1:8786",
            f"--scheduler-timeout={timeout}",
        ],
    )
    assert code == 2 and "must be seconds in (0, 3600]" in err


@pytest.mark.parametrize(
    "objective",
    ["anything", "SEAT", "seat;", "weighted-rms", "=1+1"],
    ids=["anything", "upper", "punctuated", "dash", "formula"],
)
def test_i22_front_objectives_are_checked(capsys, objective):
    code, _, err = _check(capsys, ["optimize", "--problem", "bounce_seat", "--pareto", "2", f"--objective={objective}"])
    kinds = ", ".join(objective_kinds())  # the objective kinds and the criteria table's
    assert code == 2 and f"objective kind must be one of {kinds}" in err and "weighted_rms" in kinds


@pytest.mark.parametrize(
    "study", ["table9.9", "", "thesis2", "statement"], ids=["table9.9", "empty", "thesis2", "singular"]
)
def test_i22_unknown_studies_list_the_bundled_ones(capsys, study):
    code, _, err = _check(capsys, ["identify", study])
    assert code == 2 and "table5.1, table5.2, table5.3, statements, thesis" in err


@pytest.mark.parametrize(
    "speed",
    ["nan", "inf", "-inf", "0", "-3", "1e-300", "31", "1e308"],
    ids=["nan", "inf", "-inf", "zero", "negative", "tiny", "fast", "huge"],
)
@pytest.mark.parametrize("excitation", ["iso8608_c", "terrain_iso8608_d"])
def test_i22_speeds_are_bounded(capsys, excitation, speed):
    model = "cab5" if excitation == "iso8608_c" else "tractor_class2"
    code, _, err = _check(capsys, ["ride", model, "--excitation", excitation, f"--speed={speed}"])
    assert code == 2 and "from 0.1 to 30 m/s" in err
