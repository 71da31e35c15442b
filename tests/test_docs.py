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


def test_the_readme_lists_every_command_and_option():
    import click

    from shadergen.cli import main
    from shadergen.clidoc import fill
    readme = docgen.README.read_text(encoding="utf-8")
    assert readme == fill(readme), "README.md's option table is stale: run " \
                                   "`python -m shadergen.docgen`"
    for name, cmd in main.commands.items():      # the table is of these very commands
        assert f"#### `shadergen {name}`" in readme
        for p in cmd.params:
            if p.name != "help" and isinstance(p, click.Option):
                assert f"`{p.opts[0]}" in readme, (name, p.opts)
