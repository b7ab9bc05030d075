"""Model files that compose other models: ``[[submodels]]`` and ``[[connections]]``.

A composed model file names its sub-models (bundled names, or paths relative
to its own folder, with the rules of ``extends``), each under a prefix that
namespaces all its names, and connects sub-model inputs to motions of the
rest of the system::

    [[submodels]]
    name = "cab"
    model = "cab5"
    [[submodels]]
    name = "seat"
    model = "bounce_seat_on_floor"

    [[connections]]
    inputs = ["seat.z0", "seat.theta0"]
    to = ["cab.operator_z", "cab.theta2"]

    [parameters]
    seat.h = { derived = "cab.h1" }          # tie a sub-model parameter

Everything else (own coordinates, inputs, bodies, links, outputs, sets,
``[ride]``, ``[report]``) is written as in any model file and may use the
namespaced names.  The format is documented in ``docs/model-files.md``.

SymPy only: this module never imports numpy.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from .._io import clip, excerpt, read_user_file
from ..errors import ModelError, ModelFileError
from ..symbolic.compose import MAX_COMPOSED_DOF, MAX_COMPOSED_LINKS
from .builder import ModelBuilder
from .files import check_keys, read_with_bases, resolve_model_ref

__all__ = [
    "fill_composition",
    "composition_size",
    "CompositionSize",
    "MAX_COMPOSE_DEPTH",
    "MAX_SUBMODELS",
    "MAX_COMPOSED_LEAVES",
    "MAX_COMPOSED_DOF",
    "MAX_COMPOSED_LINKS",
    "COMPOSE_KEYS",
]

#: how deep composed models may nest (a composed model as a sub-model)
MAX_COMPOSE_DEPTH = 6
#: most sub-models in one composed model
MAX_SUBMODELS = 32
#: most plain (not composed) models one composed model expands to, over every level: nesting multiplies
#: (8 sub-models of 8 of 8 are 512, which take minutes to derive); refused before anything is derived
MAX_COMPOSED_LEAVES = 64
#: top-level keys a composed model file adds
COMPOSE_KEYS = ("submodels", "connections")
_SUB_KEYS = {"name", "model", "description"}
_CONNECTION_KEYS = {"inputs", "to", "description"}
_TIE_KEYS = {"derived", "description", "display"}


def _strings(value) -> list | None:
    if isinstance(value, str):
        return [value]
    if isinstance(value, list) and all(isinstance(v, (str, int, float)) and not isinstance(v, bool) for v in value):
        return value
    return None


def fill_composition(
    data: Mapping, builder: ModelBuilder, problems: list, source: str, parse: Callable, chain: tuple
) -> bytes:
    """Add the sub-models, connections and ties of *data* to *builder*.

    *parse* is the loader's ``parse_model_text`` (a sub-model may itself be
    composed); *chain* the files being read, outermost first.  Returns the
    bytes of the sub-model files, for the composed model's digest.
    """
    subs = data.get("submodels", [])
    if not isinstance(subs, list) or not all(isinstance(s, Mapping) for s in subs):
        problems.append((("submodels",), "must be an array of tables ([[submodels]])"))
        subs = []
    if len(subs) > MAX_SUBMODELS:
        problems.append((("submodels",), f"at most {MAX_SUBMODELS} sub-models, got {len(subs)}"))
        subs = subs[:MAX_SUBMODELS]
    if len(chain) >= MAX_COMPOSE_DEPTH:
        problems.append((("submodels",), f"composed models nest deeper than {MAX_COMPOSE_DEPTH}: {' -> '.join(chain)}"))
        return b""
    if len(chain) <= 1:  # the outermost file: bound the whole tree before deriving any
        too_big = _size_problem(data, source)
        if too_big:  # alone: the rest of the file's checks would need the sub-models
            raise ModelFileError(f"{source}: model {clip(repr(data.get('name')), 40)}: {too_big}")
    digest = b""
    prefixes = []
    for i, entry in enumerate(subs):
        name = entry.get("name")
        loc = ("submodels", name if isinstance(name, str) else i)
        check_keys(entry, _SUB_KEYS, loc, problems)
        if not isinstance(name, str) or not isinstance(entry.get("model"), str):
            problems.append(
                (
                    loc,
                    'a sub-model needs name = "prefix" and model = "bundled name or path", '
                    f"got name {clip(repr(name), 40)}, model {clip(repr(entry.get('model')), 40)}",
                )
            )
            continue
        if "." in name or not name.isidentifier():
            problems.append(
                (
                    loc + ("name",),
                    f"sub-model name {excerpt(name)} must be a plain name "
                    "(letters, digits, '_'): it prefixes the names of the sub-model",
                )
            )
            continue
        try:
            path = resolve_model_ref(entry["model"], source, "model")
        except ModelError as exc:
            problems.append((loc + ("model",), str(exc).split(": ", 1)[-1]))
            continue
        resolved = str(Path(path).resolve())
        if resolved in chain:
            problems.append(
                (loc + ("model",), f"{entry['model']!r} includes itself: {' -> '.join(chain + (resolved,))}")
            )
            continue
        try:
            text = read_user_file(path, f"sub-model file (of {source})", ModelError)
            spec = parse(text, str(path), _chain=chain + (resolved,))
        except ModelError as exc:
            for message in exc.problems:
                problems.append((loc + ("model",), f"sub-model {entry['model']!r}: {message}"))
            builder.failed_prefixes.add(name)  # its connections are not checked again
            continue
        builder.submodel(name, spec)
        prefixes.append(name)
        digest += b"\0" + name.encode() + b"\0" + spec.digest.encode()
    connections = data.get("connections", [])
    if not isinstance(connections, list) or not all(isinstance(c, Mapping) for c in connections):
        problems.append((("connections",), "must be an array of tables ([[connections]])"))
        connections = []
    for i, entry in enumerate(connections):
        loc = ("connections", i)
        check_keys(entry, _CONNECTION_KEYS, loc, problems)
        ins, tos = _strings(entry.get("inputs")), _strings(entry.get("to"))
        if ins is None or tos is None:
            problems.append(
                (
                    loc,
                    'a connection needs inputs = "sub.input" (or an array of them) and to = '
                    '"expression" (or an array, one per input), got inputs '
                    f"{clip(repr(entry.get('inputs')), 40)}, to {clip(repr(entry.get('to')), 40)}",
                )
            )
            continue
        builder.connect(ins, tos, loc=loc)
    _fill_ties(data.get("parameters", {}), prefixes, builder, problems)
    return digest


@dataclass(frozen=True)
class CompositionSize:
    """What a composed model expands to, over every level of nesting.

    Attributes
    ----------
    leaves : int
        Plain (not composed) models, each counted once per place it is used.
    dof, links : int
        Coordinates and links in all (the composed models' own included).
    """

    leaves: int = 0
    dof: int = 0
    links: int = 0

    def __add__(self, other: CompositionSize) -> CompositionSize:
        return CompositionSize(self.leaves + other.leaves, self.dof + other.dof, self.links + other.links)


def _count(data: Mapping, key: str) -> int:
    value = data.get(key, [])
    return len(value) if isinstance(value, list) else 0


def composition_size(data: Mapping, source: str) -> tuple[CompositionSize, list]:
    """The size of the model whose (merged) TOML data is *data*, from the files alone, nothing derived.

    Each sub-model file is read once (sizes are memoised by resolved path, so
    the total of a deep tree is a product, not a walk of every leaf).  Sub-model
    references that cannot be read and cycles count as nothing here: the
    loader reports them.

    Returns
    -------
    size : CompositionSize
    parts : list of (sub-model name, model reference, CompositionSize)
        The top level's sub-models, for the message that names where a total comes from.

    Raises
    ------
    ModelFileError
        Composed models nest deeper than :data:`MAX_COMPOSE_DEPTH` (with the chain of files).

    Examples
    --------
    >>> data = {"submodels": [{"name": "a", "model": "seat_bounce"}, {"name": "b", "model": "seat_bounce"}]}
    >>> composition_size(data, "<text>")[0]
    CompositionSize(leaves=2, dof=4, links=4)
    """
    chain = () if source.startswith("<") else (str(Path(source).resolve()),)
    size, _, parts = _measure(data, source, chain or ("<text>",), {})
    return size, parts


def _measure(data: Mapping, source: str, chain: tuple, memo: dict) -> tuple[CompositionSize, int, list]:
    """Size, height (levels of composition below, 0 for a plain model) and top-level parts of *data*."""
    subs = data.get("submodels")
    if not isinstance(subs, list):
        return CompositionSize(1, _count(data, "coordinates"), _count(data, "links")), 0, []
    if len(chain) >= MAX_COMPOSE_DEPTH:
        raise ModelFileError(f"{source}: composed models nest deeper than {MAX_COMPOSE_DEPTH}: {' -> '.join(chain)}")
    total, height, parts = CompositionSize(0, _count(data, "coordinates"), _count(data, "links")), 1, []
    for entry in subs[:MAX_SUBMODELS]:
        if not isinstance(entry, Mapping) or not isinstance(entry.get("model"), str):
            continue
        try:
            path = resolve_model_ref(entry["model"], source, "model")
        except ModelError:
            continue
        resolved = str(Path(path).resolve())
        if resolved in chain:
            continue
        if resolved not in memo:
            try:
                sub_data = read_with_bases(read_user_file(path, "sub-model file", ModelError), str(path))[0]
            except ModelError:
                sub_data = None
            memo[resolved] = (
                (CompositionSize(), 0)
                if sub_data is None
                else _measure(sub_data, str(path), chain + (resolved,), memo)[:2]
            )
        sub_size, sub_height = memo[resolved]
        if len(chain) + sub_height >= MAX_COMPOSE_DEPTH:  # memoised from a shallower place
            raise ModelFileError(
                f"{source}: composed models nest deeper than {MAX_COMPOSE_DEPTH}: "
                f"{' -> '.join(chain + (resolved,))} and {sub_height - 1} more level(s)"
            )
        total, height = total + sub_size, max(height, 1 + sub_height)
        parts.append((str(entry.get("name")), entry["model"], sub_size))
    return total, height, parts


def _size_problem(data: Mapping, source: str) -> str | None:
    """The message refusing a composed model too large to derive, or None."""
    size, parts = composition_size(data, source)
    over = [
        f"{have} {what} (at most {limit}, {const})"
        for what, have, limit, const in (
            ("plain models", size.leaves, MAX_COMPOSED_LEAVES, "MAX_COMPOSED_LEAVES"),
            ("coordinates", size.dof, MAX_COMPOSED_DOF, "MAX_COMPOSED_DOF"),
            ("links", size.links, MAX_COMPOSED_LINKS, "MAX_COMPOSED_LINKS"),
        )
        if have > limit
    ]
    if not over:
        return None
    groups: dict = {}
    for _, model, s in parts:
        groups.setdefault(model, [0, s])[0] += 1
    shown = ", ".join(
        f"{n} x {excerpt(model, 40)} (each {s.leaves} plain models, {s.dof} coordinates, {s.links} links)"
        for model, (n, s) in list(groups.items())[:6]
    )
    more = f", ... ({len(groups) - 6} more)" if len(groups) > 6 else ""
    return (
        f"submodels: the composition expands to {', '.join(over)} over every level of nesting: {shown}{more} "
        "(the sub-models of each level multiply).  Nothing was derived; the bounds are in "
        "docs/model-files.md (Composition)"
    )


def _fill_ties(params, prefixes: list, builder: ModelBuilder, problems: list) -> None:
    """Entries of ``[parameters]`` that name a sub-model's parameter: ``seat.h = { derived = "cab.h1" }``."""
    if not isinstance(params, Mapping):
        return
    ties = []
    for key, entry in params.items():
        if key in prefixes and isinstance(entry, Mapping):
            ties.extend((f"{key}.{sub}", value) for sub, value in entry.items())
        elif "." in str(key):
            ties.append((str(key), entry))
    for name, entry in ties:
        loc = ("parameters", name)
        if not isinstance(entry, Mapping) or not isinstance(entry.get("derived"), (str, int, float)):
            problems.append(
                (
                    loc,
                    "a sub-model parameter here is tied to others: "
                    f'{name} = {{ derived = "expression" }}, got {clip(repr(entry), 60)}',
                )
            )
            continue
        check_keys(entry, _TIE_KEYS, loc, problems)
        builder.tie(
            name,
            entry["derived"],
            description=str(entry.get("description", "")),
            display=entry.get("display") if isinstance(entry.get("display"), str) else None,
        )


def own_parameters(params: Mapping, prefixes: list) -> dict:
    """The entries of ``[parameters]`` that declare the composed model's own parameters."""
    return {k: v for k, v in params.items() if not (k in prefixes and isinstance(v, Mapping)) and "." not in str(k)}
