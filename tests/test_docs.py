"""The docs are current and whole: the generated case-file reference, every analysis type,
the methods document, every reference resolving inside the repository, and the figure of
the planar conventions."""

from __future__ import annotations

import importlib
import importlib.util
import re
from pathlib import Path

import numpy as np
import pytest

from crashrecon.case import analysis_types
from crashrecon.schema_doc import reference_markdown
from crashrecon.solve import examples

DOCS = Path(__file__).resolve().parents[1] / "docs"


def test_case_file_reference_is_current():
    committed = (DOCS / "case-files-reference.md").read_text(encoding="utf-8")
    assert committed == reference_markdown(), (
        "docs/case-files-reference.md is stale: run "
        "`crashrecon analyses --markdown > docs/case-files-reference.md`"
    )


def test_every_analysis_type_is_in_the_reference():
    text = (DOCS / "case-files-reference.md").read_text(encoding="utf-8")
    for name in analysis_types():
        assert f"## `{name}`" in text


def test_api_table_in_docs_matches_the_facade():
    import re

    import crashrecon.api

    text = (DOCS / "api.md").read_text(encoding="utf-8")
    documented = set(re.findall(r"`(\w+)`", text.partition("| --- |")[2].partition("```")[0]))
    assert documented == set(crashrecon.api.__all__)
    for name in crashrecon.api.__all__:
        assert f"`{name}`" in (crashrecon.api.__doc__ or "")


# --- Every reference in the docs resolves inside the repository -------------------------

ROOT = DOCS.parent
DOC_FILES = [ROOT / "README.md", *sorted(DOCS.rglob("*.md"))]
_LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
# A repository path cited in prose or code: starts at a top-level folder of the project.
_PATH = re.compile(r"(?<![\w./-])((?:\.ci|src|docs|tests|benchmarks)/[\w./<>*-]*)")
_PLACEHOLDER = re.compile(r"[<>*]|NAME|\.\.\.")


def _slug(heading: str) -> str:
    """GitHub's anchor for a Markdown heading."""
    text = re.sub(r"[`*_]", "", heading.strip().lower())
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def _anchors(path: Path) -> set[str]:
    text = path.read_text(encoding="utf-8")
    return {_slug(m.group(1)) for m in re.finditer(r"^#+\s+(.+?)\s*$", text, re.MULTILINE)}


def _rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


@pytest.mark.parametrize("doc", DOC_FILES, ids=_rel)
def test_relative_links_resolve_inside_the_repository(doc):
    text = doc.read_text(encoding="utf-8")
    bad = []
    for target in _LINK.findall(text):
        if re.match(r"[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto:
            continue
        file_part, _, anchor = target.partition("#")
        dest = (doc.parent / file_part).resolve() if file_part else doc
        if not dest.is_relative_to(ROOT):
            bad.append(f"{target} points outside the repository")
        elif not dest.exists():
            bad.append(f"{target} does not exist")
        elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
            bad.append(f"{target}: no heading with the anchor #{anchor}")
    assert not bad, f"{_rel(doc)}: " + "; ".join(bad)


@pytest.mark.parametrize("doc", DOC_FILES, ids=_rel)
def test_cited_repository_paths_exist(doc):
    text = doc.read_text(encoding="utf-8")
    missing = set()
    for found in _PATH.findall(text):
        path = found.rstrip(".,;:")
        if _PLACEHOLDER.search(path):
            continue
        if not (ROOT / path).exists():
            missing.add(path)
    assert not missing, f"{_rel(doc)} cites paths the repository does not have: {sorted(missing)}"


#: A relative path that climbs with ``../`` (in a link, in code or in prose).
_CLIMB = re.compile(r"(?:\.\./)+[\w.-][\w./-]*")


def _outside(doc: Path, text: str) -> list[str]:
    """The relative paths of ``text`` that resolve outside the repository, from ``doc``'s folder."""
    root = ROOT.resolve()
    return [p for p in _CLIMB.findall(text) if not (doc.parent / p).resolve().is_relative_to(root)]


@pytest.mark.parametrize("doc", DOC_FILES, ids=_rel)
def test_no_doc_points_outside_the_repository(doc):
    text = doc.read_text(encoding="utf-8")
    outside = _outside(doc, text)
    assert not outside, f"{_rel(doc)} refers to paths outside the repository: {outside}"
    assert "seed-methods" not in text, f"{_rel(doc)} cites seed-methods.md: use docs/methods.md"


def test_the_reference_checks_can_fail(tmp_path):
    # The checks above find a broken link, a missing path and an outside reference.
    doc = tmp_path / "x.md"
    climb = "../" * (len(doc.parts) + 1) + "beside/data"  # above the file system's root
    doc.write_text(f"[a](missing.md) `docs/nothing-here.md` {climb}\n", encoding="utf-8")
    assert _LINK.findall(doc.read_text()) == ["missing.md"]
    assert _outside(doc, doc.read_text()) == [climb]
    inside = DOCS / "x.md"  # a climb that stays in the repository is fine
    assert _outside(inside, "../README.md ../src/crashrecon/data") == []
    assert _PATH.findall(doc.read_text()) == ["docs/nothing-here.md"]
    assert not (ROOT / "docs/nothing-here.md").exists()
    assert _slug("§13 Train and bus at a level crossing") == "13-train-and-bus-at-a-level-crossing"


def test_methods_document_covers_every_section_and_names_real_functions():
    text = (DOCS / "methods.md").read_text(encoding="utf-8")
    for section in ("§1", "§2–4", "§5", "§6", "§7", "§8", "§9", "§10", "§11", "§12", "§13"):
        assert f"| {section} |" in text, f"the table from § to function misses {section}"
    # Every `module.function` of the table exists in crashrecon.core.
    names = set(
        re.findall(
            r"`((?:collinear|springs|chain|pulse|planar|momentum|runout|rail"
            r"|crush|signals)\.[A-Za-z_]+)`",
            text,
        )
    )
    assert len(names) > 30
    for name in sorted(names):
        module, attr = name.split(".")
        assert hasattr(importlib.import_module(f"crashrecon.core.{module}"), attr), name
    # Every example named exists.
    for name in set(re.findall(r"`((?:seed|nhtsa|crush|planar)-[a-z0-9-]+)`", text)):
        assert name in examples(), name


# --- The figure of the planar conventions is current -------------------------------------

FIGURE = DOCS / "figures" / "planar-conventions.svg"
_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def _svg_structure(svg: str) -> tuple[list[str], list[float]]:
    """The SVG's text with ids renamed in order of appearance and numbers taken out."""
    ids = list(dict.fromkeys(re.findall(r'id="([^"]+)"', svg)))
    rename = {old: f"ID{i}" for i, old in enumerate(ids)}
    svg = re.sub(
        r'(id="|#)([^"\s)]+)', lambda m: m.group(1) + rename.get(m.group(2), m.group(2)), svg
    )
    return _NUMBER.split(svg), [float(x) for x in _NUMBER.findall(svg)]


def _figure_script():
    spec = importlib.util.spec_from_file_location(
        "make_conventions", DOCS / "figures" / "make_conventions.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_conventions_figure_is_current(tmp_path):
    fresh = _figure_script().write(tmp_path / "planar-conventions.svg").read_text(encoding="utf-8")
    committed = FIGURE.read_text(encoding="utf-8")
    text_new, numbers_new = _svg_structure(fresh)
    text_old, numbers_old = _svg_structure(committed)
    stale = (
        "docs/figures/planar-conventions.svg is stale: run python docs/figures/make_conventions.py"
    )
    assert text_new == text_old, stale
    # Coordinates in pt: agreement to 1e-3 pt is far below anything visible.
    np.testing.assert_allclose(numbers_new, numbers_old, rtol=0, atol=1e-3, err_msg=stale)


def test_conventions_figure_is_referenced():
    for doc in ("methods.md", "case-files.md"):
        assert "figures/planar-conventions.svg" in (DOCS / doc).read_text(encoding="utf-8"), doc


def test_output_reference_is_current():
    from crashrecon.solve import outputs_markdown

    committed = (DOCS / "outputs-reference.md").read_text(encoding="utf-8")
    assert committed == outputs_markdown() + "\n", (
        "docs/outputs-reference.md is stale: run "
        "`crashrecon outputs --markdown > docs/outputs-reference.md`"
    )
