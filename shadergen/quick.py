"""The `shadergen` command's entry point: a rebuild given the same command line, in the same
folder, with nothing it read or wrote changed since, answers here, before the command-line
parser and the pipeline are imported (buildcache.unchanged_command); anything else goes to
shadergen.cli. This is what keeps a no-op rebuild within interpreter start-up plus a few
milliseconds (docs/performance.md)."""
from __future__ import annotations

import sys

# The command line of this process, for cli.build to record (None: not started from here,
# e.g. click's test runner, whose builds are then not recorded for this path).
ARGV: list[str] | None = None


def main() -> None:
    global ARGV
    ARGV = sys.argv[1:]
    if ARGV[:1] == ["build"]:
        from .buildcache import unchanged_command
        said = unchanged_command(ARGV)
        if said is not None:
            sys.stdout.write(said)
            sys.exit(0)
    from .cli import main as cli_main
    cli_main()
