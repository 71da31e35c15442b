"""The README's table of every command and option, from the click commands themselves (one
place: the option's own help text), kept fresh by docgen (`python -m shadergen.docgen`)."""
from __future__ import annotations

import click

BEGIN, END = "<!-- cli options -->", "<!-- /cli options -->"


def _flags(p: click.Parameter) -> str:
    if isinstance(p, click.Argument):
        return f"`{p.human_readable_name}`"
    names = [*p.opts, *p.secondary_opts]
    meta = "" if p.is_flag or p.count else f" {p.metavar or p.type.name.upper()}"
    return ", ".join(f"`{n}{meta if i == 0 else ''}`" for i, n in enumerate(names))


def _help(p: click.Parameter) -> str:
    text = getattr(p, "help", None) or ("positional" if isinstance(p, click.Argument) else "")
    default = getattr(p, "default", None)
    if getattr(p, "show_default", False) and default not in (None, (), False):
        text += f" (default: {default})"
    return " ".join(text.split()).replace("|", "\\|")


def options_markdown() -> str:
    """One table per command: its arguments and options (less --help)."""
    from .cli import main
    out = []
    for name, cmd in sorted(main.commands.items()):
        summary = " ".join((cmd.help or "").split("\n\n")[0].split())
        rows = [f"#### `shadergen {name}`", "", summary, "", "| option | meaning |", "|---|---|"]
        rows += [f"| {_flags(p)} | {_help(p)} |" for p in cmd.params
                 if p.name != "help"]
        out.append("\n".join(rows))
    return "\n\n".join(out) + "\n"


def fill(readme: str) -> str:
    """`readme` with the text between the markers replaced by the current tables."""
    head, rest = readme.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{BEGIN}\n{options_markdown()}{END}{tail}"
