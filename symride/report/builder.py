"""The batch report: one self-contained page per variant, a comparison index, every number as data.

:func:`render_report` plans the variants of a recipe
(:func:`~symride.report.recipe.plan_variants`), takes each page from the
report cache when nothing it depends on changed
(:mod:`symride.report.cache`), computes the others (in parallel worker
processes with ``jobs > 1``), and builds the comparison index from the
pages' summaries (:mod:`symride.report.index`).  :func:`write_report`
writes the whole report into a temporary folder and swaps it in whole, so a
failure or an interrupt leaves the previous report as it was.

Pages embed their CSS, their equations as MathML and their plots as SVG,
so they need no network.  The report only consumes analysis results and the
plots they draw.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path

from .._io import atomic_folder, clean_stale_temporaries, is_mount_point, open_regular, write_text_atomic
from .._version import __version__
from ..design.executor import get_executor
from ..errors import SymrideError
from ..model import Model
from ..registry import load
from .cache import ReportCache, page_key
from .index import index_files
from .page import PageResult, render_variant, source_label
from .pdf import combined_html, html_to_pdf, require_chromium
from .recipe import RecipeError, ReportRecipe, ReportVariant, check_recipe, load_recipe, plan_variants

__all__ = [
    "ReportRecipe",
    "RecipeError",
    "ReportOutputError",
    "load_recipe",
    "check_recipe",
    "render_report",
    "write_report",
    "write_atomic",
    "check_output_folder",
    "page_names",
    "source_label",
    "MARKER",
    "MAX_JOBS",
]

#: the most worker processes a report starts
MAX_JOBS = 64


#: stems of the index's own files: no page takes them
_RESERVED = ("index", "comparison", "report")


def page_names(stems: Sequence[str]) -> list[str]:
    """One file name per stem: ``STEM.html``, made unique, never ``index.html``, never a path.

    Examples
    --------
    >>> page_names(["cab5", "cab5", "index", "../x"])
    ['cab5.html', 'cab5-2.html', 'index-2.html', 'x.html']
    """
    names, used = [], {f"{r}.html" for r in _RESERVED}
    for stem in stems:
        base = "".join(c if c.isalnum() or c in "_.-" else "_" for c in Path(str(stem)).name).strip("_.-") or "model"
        candidate, k = f"{base}.html", 2
        while candidate.lower() in used:
            candidate, k = f"{base}-{k}.html", k + 1
        used.add(candidate.lower())
        names.append(candidate)
    return names


#: progress(label, done, count, how) is called as each page is ready; *how* is ``"cached"`` or ``"computed"``
Progress = Callable[[str, int, int, str], None]


def _worker_task(task) -> dict:
    """Render one page in a worker process: the model is loaded from its file there (and kept)."""
    source, overrides, label, page, recipe = task
    base = load(source)
    variant = ReportVariant(label, base.variant(**overrides) if overrides else base, overrides, base)
    return render_variant(variant, recipe, page).as_dict()


def _shippable(variant: ReportVariant) -> bool:
    """A worker can rebuild the variant: its model came from a file that still holds the same content."""
    source = variant.base.spec.source
    return not source.startswith("<") and Path(source).is_file() and load(source) is variant.base


def render_report(
    models: Sequence[Model],
    recipe: ReportRecipe | None = None,
    *,
    progress: Progress | None = None,
    cache: bool | ReportCache = True,
    jobs: int = 1,
) -> dict[str, str]:
    """Render every file of the report in memory: file name -> text.

    Parameters
    ----------
    models : sequence of Model
        The recipe's models (each becomes one page, or one per point of the
        recipe's ``vary`` grid); the recipe's named variants are added.
    recipe : ReportRecipe, optional
        Default: :class:`ReportRecipe` ().
    progress : callable, optional
        ``progress(label, done, count, how)`` as each page is ready.
    cache : bool or ReportCache
        Take unchanged pages from the report cache and store new ones
        (``False``: compute everything and store nothing).
    jobs : int
        Worker processes for the pages not cached (1 to :data:`MAX_JOBS`;
        1 computes in this process).  Models built in Python (not from a
        file) are always computed here.

    Raises
    ------
    RecipeError
        The recipe does not fit the models (checked before anything is computed).
    """
    recipe = recipe or ReportRecipe()
    if isinstance(jobs, bool) or not isinstance(jobs, int) or not 1 <= jobs <= MAX_JOBS:
        raise ValueError(f"jobs must be an integer from 1 to {MAX_JOBS}, got {jobs!r}")
    variants = plan_variants(recipe, models)
    pages = page_names([v.slug for v in variants])
    store = cache if isinstance(cache, ReportCache) else ReportCache() if cache else None
    keys = [page_key(v, recipe, p) for v, p in zip(variants, pages)]
    results: list[PageResult | None] = [store.get(k, p) if store else None for k, p in zip(keys, pages)]
    done = 0

    def finish(i: int, result: PageResult, how: str) -> None:
        nonlocal done
        results[i] = result
        done += 1
        if store is not None and how == "computed":
            store.put(keys[i], result)
        if progress is not None:
            progress(variants[i].label, done, len(variants), how)

    for i, r in enumerate(results):
        if r is not None:
            finish(i, r, "cached")
    todo = [i for i, r in enumerate(results) if r is None]
    remote = [i for i in todo if jobs > 1 and _shippable(variants[i])]
    if len(remote) > 1:
        tasks = [
            (variants[i].base.spec.source, dict(variants[i].overrides), variants[i].label, pages[i], recipe)
            for i in remote
        ]
        with get_executor("processes", workers=min(jobs, len(remote))) as pool:
            for k, data in pool.imap(_worker_task, tasks):
                finish(remote[k], PageResult(**data), "computed")
    for i in todo:
        if results[i] is None:
            finish(i, render_variant(variants[i], recipe, pages[i]), "computed")
    files: dict[str, str] = {}
    for r in results + [None]:
        more = index_files(results, recipe) if r is None else {r.page: r.html, **r.files}
        clash = sorted(set(more) & set(files))
        if clash:
            raise RecipeError(f"report recipe: two variants would write the same file {clash[0]} (rename one)")
        files.update(more)
    return files


def write_atomic(path: Path, text: str | bytes) -> None:
    """Write *text* to *path* atomically (see :func:`symride._io.write_text_atomic`)."""
    write_text_atomic(path, text)


class ReportOutputError(SymrideError, ValueError):
    """The report's output folder cannot be used (a file, a device, read-only, someone else's folder)."""


#: the file that marks a folder as a symride report (so it may be replaced whole)
MARKER = ".symride-report"


#: what every marker symride writes begins with (``symride 0.1.0 report``)
_MARKER_TEXT = b"symride "


def _is_report(folder: Path) -> bool:
    """*folder* holds the :data:`MARKER` as a regular file (not a link) that symride wrote: it begins with
    ``symride `` and ends in `` report`` (an empty file someone touched is not one)."""
    try:
        fd, _ = open_regular(folder / MARKER, follow_symlinks=False)
    except (OSError, ValueError):  # missing, a link, a folder, a FIFO...
        return False
    with os.fdopen(fd, "rb") as fh:
        text = fh.read(200)
    return text.startswith(_MARKER_TEXT) and text.rstrip().endswith(b" report") and len(text) < 200


def check_output_folder(out_dir: str | Path) -> Path:
    """The folder a report may be written to, or raise :class:`ReportOutputError` (before anything is computed).

    The report replaces its folder whole, so the folder must not exist yet,
    be empty, or be a symride report folder (it holds the :data:`MARKER`
    file); it must be a real folder (not a symbolic link) that can be
    renamed: not ``.``, ``..``, ``''``, ``/``, the current folder or one
    holding it, nor a mount point; and its parent must be a writable folder.
    """
    if not str(out_dir).strip():
        raise ReportOutputError("--out '': no folder named; name the report's folder (the default is reports/output)")
    out = Path(out_dir)
    absolute = Path(os.path.abspath(out))
    replace = "the report replaces its folder whole (renaming it), so"
    if out.name in ("", ".", "..") or absolute == Path(absolute.anchor):
        raise ReportOutputError(
            f"--out {out_dir}: {replace} it must name a folder of its own, not '.', '..' or "
            f"'/' (e.g. --out {out / 'report'})"
        )
    try:
        cwd = Path.cwd()
    except OSError:
        cwd = None
    if cwd is not None and (cwd.is_relative_to(absolute) or cwd.is_relative_to(os.path.realpath(out))):
        raise ReportOutputError(
            f"--out {out_dir}: is the current folder or holds it; {replace} write it to a new "
            f"sub-folder (e.g. --out {out / 'report'}) or run symride from elsewhere"
        )
    if out.is_symlink():
        raise ReportOutputError(
            f"--out {out_dir}: is a symbolic link (to {os.readlink(out)}); {replace} it never "
            "replaces a link: name the folder itself or a new one"
        )
    if out.exists():
        if not out.is_dir():
            raise ReportOutputError(f"--out {out}: exists and is not a folder (choose a folder for the report)")
        if is_mount_point(out):
            raise ReportOutputError(
                f"--out {out}: is a mount point; {replace} it cannot be a mount point: write "
                f"it to a sub-folder (e.g. --out {out / 'report'})"
            )
        try:
            entries = os.listdir(out)
        except OSError as exc:
            raise ReportOutputError(f"--out {out}: cannot read the folder: {exc.strerror or exc}") from None
        if entries and not _is_report(out):
            raise ReportOutputError(
                f"--out {out}: the folder holds files and is not a symride report (no {MARKER} "
                f"file); {replace} choose an empty or new folder"
            )
    parent = absolute.parent
    probe = parent
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        raise ReportOutputError(f"--out {out}: cannot write in {probe} (not a writable folder)")
    return out


def write_report(
    models: Sequence[Model],
    out_dir: str | Path,
    recipe: ReportRecipe | None = None,
    *,
    progress: Progress | None = None,
    cache: bool | ReportCache = True,
    jobs: int = 1,
    pdf: bool = False,
) -> Path:
    """Render the report for *models* and write it to *out_dir*; returns the index path.

    *progress*, *cache* and *jobs* are those of :func:`render_report`.  With *pdf*, the index and
    every page are also printed into ``report.pdf`` (headless Chromium, :mod:`symride.report.pdf`).

    Every page is rendered in memory, written into a temporary folder beside
    *out_dir* and swapped in whole: a failure or an interrupt leaves the
    previous report as it was, never a mix.  Every path written is a plain
    file name inside *out_dir*.

    A run that was killed left temporaries beside *out_dir*: they are
    cleaned first (:func:`symride._io.clean_stale_temporaries`).

    Parameters
    ----------
    models : sequence of Model
        The models to report.
    out_dir : str or pathlib.Path
        The report folder.
    recipe : ReportRecipe, optional
        What to compute (default: ``ReportRecipe()``).
    progress, cache, jobs
        As in :func:`render_report`.
    pdf : bool
        Also print ``report.pdf``.

    Raises
    ------
    ReportOutputError
        *out_dir* is a file, a device, a link, not writable, a folder with
        other files (not marked as a report), or a folder that cannot be
        renamed (``.``, ``..``, ``/``, the current folder, a mount point);
        checked before anything is computed.
    RecipeError
        The recipe does not fit the models.
    PDFError
        *pdf* and no Chromium (checked before anything is computed), or Chromium failed.
    """
    out = check_output_folder(out_dir)
    clean_stale_temporaries(out)  # a killed run's temporaries, its old report put back
    chromium = require_chromium() if pdf else None  # before any work
    pages = render_report(models, recipe, progress=progress, cache=cache, jobs=jobs)
    if pdf:
        order = [n for n in pages if n.endswith(".html") and n != "index.html"]
        pages["report.pdf"] = html_to_pdf(combined_html(pages, order, (recipe or ReportRecipe()).title), chromium)
    try:
        with atomic_folder(out) as tmp:
            for name, text in pages.items():
                target = tmp / name
                if target.parent != tmp or Path(name).name != name:
                    raise ReportOutputError(f"report page name {name!r} is not a plain file name")
                write_atomic(target, text)
            write_atomic(tmp / MARKER, f"symride {__version__} report\n")
    except OSError as exc:
        raise ReportOutputError(f"--out {out}: cannot write the report: {exc.strerror or exc}") from None
    return out / "index.html"
