"""docs/techniques.md, generated from the technique folders, and README.md's table of every
command option (shadergen/clidoc.py): one command, and a test that fails when either
committed text is stale (tests/test_docs.py).

    python -m shadergen.docgen            # rewrite docs/techniques.md and the README table
    python -m shadergen.docgen --check    # exit 1 if either is stale

The page is techniques/_docs/intro.md, then one part per section of
techniques/_docs/sections.toml: its text (techniques/_docs/<section>.md) with, at its
``<!-- techniques -->`` line, the ``doc.md`` of every technique of the section's categories
(in the section's `order`, then the others by seed slides and name), and at its
``<!-- section table -->`` line a table of them (slot, models, title, slides).
``<!-- catalogue -->`` in any part becomes the `shadergen list --markdown` table. Measured
figures (which vary by machine) are not generated: they are text of techniques/_docs/*.md,
refreshed by the command beside them.
"""
from __future__ import annotations

import sys
from pathlib import Path

from .catalog import techniques, tomllib
from .resources import techniques_root

MARK_TECHNIQUES = "<!-- techniques -->"
MARK_CATALOGUE = "<!-- catalogue -->"
MARK_TABLE = "<!-- section table -->"
DOCS = Path(__file__).resolve().parents[1] / "docs" / "techniques.md"
README = DOCS.parents[1] / "README.md"


def _read(path: Path) -> str:
    return path.read_text(encoding="utf-8").strip("\n") + "\n"


def sections() -> list[dict]:
    """The page's sections in order: slug, title, categories (sections.toml)."""
    return tomllib.loads(_read(techniques_root() / "_docs" / "sections.toml"))["section"]


def _table(members) -> str:
    rows = ["| technique | slot | models | what | slides |", "|---|---|---|---|---|"]
    rows += [f"| `{t.name}` | {t.slot} | {', '.join(t.models)} | {t.title} | "
             f"{', '.join(map(str, t.seed_slides))} |" for t in members]
    return "\n".join(rows) + "\n"


def page() -> str:
    """The whole of docs/techniques.md."""
    from .cli import catalogue_markdown
    docs = techniques_root() / "_docs"
    cats = {c: s["slug"] for s in sections() for c in s["categories"]}
    orphans = sorted({t.category for t in techniques().values()} - set(cats))
    if orphans:
        raise SystemExit(f"categories {orphans} belong to no section of {docs}/sections.toml")
    parts = [_read(docs / "intro.md")]
    for s in sections():
        order = {n: i for i, n in enumerate(s.get("order", []))}
        members = sorted((t for t in techniques().values() if t.category in s["categories"]),
                         key=lambda t: (order.get(t.name, len(order)), tuple(t.seed_slides),
                                        t.name))
        text = _read(docs / f"{s['slug']}.md")
        if MARK_TECHNIQUES not in text:
            raise SystemExit(f"{docs / (s['slug'] + '.md')} has no {MARK_TECHNIQUES} line")
        body = "\n".join(_read(t.folder / "doc.md") for t in members)
        text = text.replace(MARK_TABLE + "\n", _table(members), 1)
        parts.append(text.replace(MARK_TECHNIQUES + "\n", body, 1))
    out = "\n".join(parts)
    return out.replace(MARK_CATALOGUE + "\n", catalogue_markdown().strip("\n") + "\n")


def main(argv: list[str] | None = None) -> int:
    from .clidoc import fill
    argv = sys.argv[1:] if argv is None else argv
    readme = README.read_text(encoding="utf-8")
    wanted = {DOCS: page(), README: fill(readme)}
    stale = [p for p, text in wanted.items() if p.read_text(encoding="utf-8") != text]
    if "--check" in argv:
        for p in stale:
            print(f"{p} is stale: run `python -m shadergen.docgen`", file=sys.stderr)
        return 1 if stale else 0
    from .atomic import write_text
    for p in stale:
        write_text(p, wanted[p])
        print(f"wrote {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
