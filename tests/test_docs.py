"""docs/techniques.md is generated from the technique folders (python -m shadergen.docgen):
stale when a folder's doc.md, a section's text or a declaration changed without a rerun."""
from __future__ import annotations

from shadergen import docgen
from shadergen.catalog import techniques


def test_the_technique_page_is_what_the_folders_generate():
    assert docgen.DOCS.read_text(encoding="utf-8") == docgen.page(), \
        "docs/techniques.md is stale: run `python -m shadergen.docgen`"


def test_every_technique_documents_itself_in_its_folder():
    for name, t in techniques().items():
        doc = (t.folder / "doc.md").read_text(encoding="utf-8")
        assert doc.startswith(f"### {name}: "), f"{name}/doc.md must open with its heading"
    placed = {c for s in docgen.sections() for c in s["categories"]}
    assert {t.category for t in techniques().values()} <= placed
