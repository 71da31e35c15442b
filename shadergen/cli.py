"""The `shadergen` command line. Exit codes: see errors.ExitCode and README "Exit codes"."""
from __future__ import annotations

import errno
import functools
import json
import sys
import traceback
from pathlib import Path

import click

from . import __version__
from .atomic import write_text
from .catalog import techniques
from .errors import ExitCode, ShadergenError, fail
from .api import build_scene
from .pack import build_pack, load_pack
from .plan import make_plan, select
from .limits import RUN_TIMEOUT
from .target import checked_targets, targets


def check_file(*args, **kwargs):
    """dsl.check_file, imported on first use (the parser costs a no-op build time)."""
    from .dsl import check_file as check
    return check(*args, **kwargs)


# A full disk, a quota, a file-size limit, a read-only file system: the machine's resources,
# not a bug, whichever write (a pack, a depfile, a report, fmt) meets them.
_RESOURCE_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS}


def _guard(fn):
    """Turn ShadergenError into diagnostics + exit code. A file that cannot be read or
    written, a full disk and memory running out are stated errors (2); anything else is a
    shadergen bug: traceback, exit 70."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            try:
                return fn(*args, **kwargs)
            except OSError as e:
                where = f" writing {e.filename}" if e.filename else ""
                if e.errno in _RESOURCE_ERRNOS:
                    raise fail(f"{e.strerror or e}{where}",
                               hint="free some space (or raise the limit) and run it again",
                               code="E-resource")
                if e.filename is None:    # not a user's file (a library, a socket): a bug
                    raise
                raise fail(f"cannot access {e.filename}: {e.strerror or e}", code="E-io")
            except MemoryError:
                raise fail("out of memory", hint="a smaller --size, fewer --jobs, or more "
                           "memory (docs/reliability.md, Limits)", code="E-resource")
        except ShadergenError as e:
            _report_error(e, kwargs.get("as_json"))
        except (click.exceptions.Exit, click.ClickException, SystemExit, KeyboardInterrupt):
            raise
        except Exception:
            traceback.print_exc()
            click.echo("shadergen: internal error (a bug in shadergen; please report it with "
                       "the traceback above)", err=True)
            sys.exit(int(ExitCode.INTERNAL))
    return wrapper


def _report_error(e: ShadergenError, as_json) -> None:
    if as_json:
        click.echo(e.to_json())
    else:
        click.echo(str(e), err=True)
    sys.exit(int(e.exit_code))


def _print_warnings(prog, as_json: bool = False) -> None:
    """Warnings of the file and its imports, each with its own source line."""
    if not as_json:
        for d in prog.warnings:
            click.echo(d.render(prog.sources), err=True)


def _size(value: str | None):
    if value is None:
        return None
    try:
        if not (value.isascii() and value.lower().count("x") == 1):   # int() reads ٣ as 3
            raise ValueError
        w, h = (int(x) for x in value.lower().split("x"))
        if not (1 <= w <= 8192 and 1 <= h <= 8192):
            raise ValueError
    except ValueError:
        raise fail(f"--size {value!r}: expected WIDTHxHEIGHT, e.g. 128x128 (1..8192)")
    return (w, h)


def _include(ctx, param, dirs) -> None:
    """-I DIR: add folders of user techniques before anything else reads the catalogue."""
    if dirs:
        from .resources import add_technique_roots
        try:
            add_technique_roots(dirs)
        except ShadergenError as e:
            _report_error(e, False)


_include_option = click.option(
    "-I", "--include", "include", multiple=True, metavar="DIR", callback=_include,
    is_eager=True, expose_value=False, type=click.Path(file_okay=False),
    help="Add a folder of user techniques (repeatable; trusted code, see docs/templates.md).")


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="shadergen")
def main():
    """shadergen: material DSL -> GLSL / OpenCL C shader packs, validated by execution.

    \b
    Example:
      shadergen build examples/showcase.sg && shadergen validate examples/showcase.sg
    """


@main.command()
@_include_option
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Diagnostics as JSON (for editors/CI).")
@click.option("--emit-ir", is_flag=True, help="Print the resolved IR as JSON.")
@click.option("--plan", "show_plan", is_flag=True, help="Print what each scene needs.")
@click.option("--allow-outside-imports", is_flag=True,
              help="Allow `import` of files outside FILE's folder.")
@_guard
def check(file, as_json, emit_ir, show_plan, allow_outside_imports):
    """Parse and check FILE and its imports; report every error with file:line:col.

    Exit 0 when FILE is valid (warnings are printed), 2 on any error. See docs/dsl.md.

    \b
    Example:
      shadergen check examples/showcase.sg --emit-ir
      shadergen check scene.sg --json | jq '.diagnostics[].message'
    """
    prog = check_file(file, allow_outside_imports=allow_outside_imports)
    if as_json:
        out = {"exit_code": 0, "diagnostics": [d.to_json() for d in prog.warnings]}
        if emit_ir:
            out["ir"] = prog.to_json()
        if show_plan:
            out["plan"] = [make_plan(s).to_json() for s in prog.scenes]
        click.echo(json.dumps(out, indent=2, sort_keys=True))
        return
    _print_warnings(prog)
    if emit_ir:
        click.echo(json.dumps(prog.to_json(), indent=2, sort_keys=True))
    if show_plan:
        click.echo(json.dumps([make_plan(s).to_json() for s in prog.scenes], indent=2))
    if not (emit_ir or show_plan):
        click.echo(f"{file}: ok ({len(prog.scenes)} scene(s), {len(prog.warnings)} warning(s))")


@main.command("fmt")
@click.argument("files", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("--check", "check_only", is_flag=True,
              help="Change nothing; print a diff and exit 1 if a file is not formatted.")
@click.option("--stdout", "to_stdout", is_flag=True,
              help="Print the formatted text instead of rewriting the file.")
@_guard
def fmt(files, check_only, to_stdout):
    """Rewrite .sg FILES in the canonical layout (comments kept; meaning unchanged).

    \b
    Example:
      shadergen fmt examples/*.sg
      shadergen fmt --check examples/showcase.sg   # exit 1 if it would change
    """
    import difflib

    from .dsl.checker import read_source
    from .dsl.fmt import format_source
    diags, sources, unformatted = [], {}, []
    for f in files:
        try:
            text = read_source(f)
            new = format_source(text, f)
        except ShadergenError as e:
            diags.extend(e.diagnostics)
            sources.update(e.sources)
            continue
        if to_stdout:
            click.echo(new, nl=False)
        elif new != text:
            unformatted.append(f)
            if check_only:
                click.echo("".join(difflib.unified_diff(
                    text.splitlines(True), new.splitlines(True), f, f + " (formatted)")))
            else:
                write_text(f, new)
                click.echo(f"formatted {f}", err=True)
    if diags:
        raise ShadergenError(diags, ExitCode.BAD_INPUT, sources)
    if check_only and unformatted:
        click.echo(f"{len(unformatted)} file(s) not formatted: {', '.join(unformatted)}",
                   err=True)
        sys.exit(ExitCode.CHECK_FAILED)


@main.command()
@_include_option
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--scene", help="Scene to build (default: the first in FILE).")
@click.option("--out", "out_dir", default="out", show_default=True,
              type=click.Path(file_okay=False), help="Pack goes to OUT/<scene>/.")
@click.option("-o", "--output", "output", type=click.Path(file_okay=False),
              help="The pack folder itself (instead of OUT/<scene>/); an existing folder is "
                   "replaced only if it is a shadergen pack.")
@click.option("--target", "only", multiple=True, help="Only these targets (repeatable).")
@click.option("--material", "materials", multiple=True,
              help="Only these materials (repeatable; with the scene passes they read).")
@click.option("--technique", "techniques_", multiple=True,
              help="Only the uses of these techniques (repeatable).")
@click.option("--depfile", type=click.Path(dir_okay=False),
              help="Write a Make-style depfile (escaped, sorted) on success.")
@click.option("-D", "defines", multiple=True, metavar="[MATERIAL.SLOT.]PARAM=VALUE",
              help="Override a parameter, checked like the DSL (repeatable).")
@click.option("--plan", "show_plan", is_flag=True, help="Print the plan as JSON.")
@click.option("-q", "--quiet", is_flag=True, help="Print nothing but errors and warnings.")
@click.option("--allow-outside-imports", is_flag=True,
              help="Allow `import` of files outside FILE's folder.")
@click.option("--jobs", "-j", type=click.IntRange(min=1), default=1, show_default=True,
              help="Processes rendering side by side (the pack is the same byte for byte).")
@_guard
def build(file, scene, out_dir, output, only, materials, techniques_, depfile, defines,
          show_plan, quiet, allow_outside_imports, jobs):
    """Generate the shader pack of a scene: OUT/<scene>/manifest.json + sources.

    \b
    Example:
      shadergen build examples/showcase.sg --out out --depfile out/showcase.d
    """
    def show(plan, prog):
        _print_warnings(prog)
        if not quiet:
            for note in plan.notes:
                click.echo(f"note: {note}", err=True)
        if show_plan:
            click.echo(json.dumps(plan.to_json(), indent=2))
    built = build_scene(file, out_dir, output=output, scene=scene, targets=only,
                        materials=materials, techniques_=techniques_, depfile=depfile,
                        allow_outside_imports=allow_outside_imports, on_plan=show,
                        defines=defines, reuse_unchanged=not show_plan, jobs=jobs)
    s, said = built.summary, ""
    if not quiet:
        said = (f"wrote {built.folder}/ ({s['variants']} variant(s): "
                f"{', '.join(s['techniques'])} x {', '.join(s['targets'])})\n")
        click.echo(said, nl=False)
    from . import quick
    if quick.ARGV is not None and built.recorded and "request" in built.recorded:
        from .buildcache import record_command
        record_command(quick.ARGV, built.recorded["request"], said)


def _cell(x: float) -> str:
    return "inf" if x == float("inf") else f"{x:.3g}"


def _bits(b) -> str:
    """' (8-bit)' after a hardware-filter label where the form was measured, not gated."""
    return f" ({b.filter_label})" if b.filter_label else ""


def _markdown_summary(report) -> str:
    """Per technique: its worst max-abs error over materials and outputs on each backend
    against the reference, the worst between backends, and the tolerance; FAIL where any
    material's check failed there (docs/techniques.md quotes this table)."""
    targets_ran = sorted({b.target for c in report.cases for b in c.backends if b.metrics})
    worst: dict[str, dict[str, float]] = {}
    failed: set[tuple[str, str]] = set()
    hw_columns: set[str] = set()
    for c in report.cases:
        row = worst.setdefault(c.technique, {})
        for b in c.backends:
            if b.status == "error" or any(not m.ok for m in b.metrics.values()):
                failed.add((c.technique, b.target))
            if b.hardware_gated and any(not m.ok for m in b.hardware.values()):
                failed.add((c.technique, f"{b.target} hw-filter{_bits(b)}"))
            for m in b.metrics.values():
                row[b.target] = max(row.get(b.target, 0.0), m.max_abs)
                row["tol"] = max(row.get("tol", 0.0), m.tolerance)
            for m in b.hardware.values():
                key = f"{b.target} hw-filter{_bits(b)}"
                hw_columns.add(key)
                row[key] = max(row.get(key, 0.0), m.max_abs)
        for m in c.cross.values():
            row["cross"] = max(row.get("cross", 0.0), m.max_abs)
            if not m.ok:
                failed.add((c.technique, "cross"))

    def cell(name: str, key: str) -> str:
        if (name, key) in failed:
            return "FAIL"
        return f"{worst[name][key]:.2g}" if key in worst[name] else "-"
    columns = targets_ran + sorted(hw_columns)
    lines = ["| technique | " + " | ".join(columns) + " | between backends | tolerance |",
             "|---|" + "---|" * (len(columns) + 2)]
    for name in sorted(worst):
        lines.append(f"| `{name}` | " + " | ".join(cell(name, t) for t in columns) +
                     f" | {cell(name, 'cross')} | {worst[name].get('tol', 0):g} |")
    return "\n".join(lines)


def _summary(report) -> str:
    """The terminal table: one row per backend and output (vs the reference), one per
    backend pair; a skipped or failed-to-run backend gets one row with its reason."""
    rows = [("material.slot", "technique", "backend", "output", "max_abs", "max_rel", "rmse",
             "psnr", "ulp_p99", "nan/inf", "over", "tol", "")]
    for c in report.cases:
        where = (f"{c.material}.{c.slot}", c.technique)
        if c.error:
            rows.append(where + ("-", "-") + ("-",) * 8 + (f"ERROR: {c.error}",))
        metric_rows = [(b.target, o, m) for b in c.backends for o, m in b.metrics.items()]
        metric_rows += [(f"{b.target} hw-filter{_bits(b)}", o, m)
                        for b in c.backends for o, m in b.hardware.items()]
        metric_rows += [(*k.rsplit(":", 1), m) for k, m in c.cross.items()]
        for b in c.backends:
            if not b.metrics:
                why = b.reason.splitlines()[0] if b.reason else ""
                rows.append(where + (b.target, "-") + ("-",) * 8
                            + (b.status.upper() + (f": {why}" if why else ""),))
        for label, o, m in metric_rows:
            status = "ok" if m.ok else "FAIL (non-finite)" if m.nonfinite else "FAIL"
            if "hw-filter (" in label and not m.ok:
                status = "measured"     # quantized hardware weights: not gated (validate.py)
            rows.append(where + (label, o, _cell(m.max_abs), _cell(m.max_rel), _cell(m.rmse),
                                 _cell(m.psnr), _cell(m.ulp_p99), f"{m.nan}/{m.inf}",
                                 f"{m.over:.1%}", _cell(m.tolerance), status))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows)


def _devices(specs, known) -> dict[str, str]:
    from .runners import BackendUnavailable
    from .runners.base import parse_device
    out = {}
    for s in specs:
        target, sep, spec = s.partition("=")
        if not sep or not spec:
            raise fail(f"--device {s!r}: expected TARGET=SPEC, e.g. opencl=pocl:0 or glsl=egl:0")
        if target not in known:
            raise fail(f"--device {s!r}: unknown target {target!r}",
                       hint="targets: " + ", ".join(sorted(known)))
        try:
            parse_device(spec)
        except BackendUnavailable as e:
            raise fail(f"--device {s!r}: {e}", hint="e.g. opencl=pocl:0 or glsl=egl:0")
        out[target] = spec
    return out


def _explicit_devices_start(pack, devices: dict[str, str], only, timeout: float) -> None:
    """A device asked for with --device must be there: one that cannot start is an error
    (exit 3) rather than a skipped backend (the environment's defaults may be skipped)."""
    from .runners import BackendUnavailable
    from .runners.isolated import isolated_runner
    for e in pack.entries:
        t = e.variant.target
        if t.name in devices and (only is None or t.name in only):
            try:
                isolated_runner(t.runner, devices[t.name], timeout)
            except BackendUnavailable as err:
                raise fail(f"--device {t.name}={devices[t.name]}: {err}",
                           hint="`shadergen validate` without --device uses the default "
                                "device; docs/validation.md, Devices",
                           exit_code=ExitCode.MISSING_BACKEND, code="E-device")


class _Progress:
    """A progress bar on stderr: click's when stderr is a terminal, else (when asked for)
    one line per case, so logs show it too."""

    def __init__(self, total: int, mode: bool | None):
        self.total, self.done, self.bar = total, 0, None
        tty = sys.stderr.isatty()
        self.enabled = (tty if mode is None else mode) and total > 0
        if self.enabled and tty:
            self.bar = click.progressbar(length=total, label="validating", file=sys.stderr,
                                         show_pos=True, item_show_func=lambda s: s)
            self.bar.__enter__()

    def __call__(self, case) -> None:
        self.done += 1
        label = f"{case.material}.{case.slot} {'ok' if case.ok else 'FAIL'}"
        if self.bar is not None:
            self.bar.update(1, label)
        elif self.enabled:
            click.echo(f"[{self.done}/{self.total}] {label}", err=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.__exit__(None, None, None)


@main.command()
@_include_option
@click.argument("source", type=click.Path())
@click.option("--scene", help="Scene to validate (default: the first).")
@click.option("--target", "--backend", "backends", multiple=True,
              help="Only these targets (repeatable; default: all the scene emits). "
                   "--backend is the old spelling.")
@click.option("--material", "materials", multiple=True,
              help="Only these materials (repeatable; with the scene passes they read).")
@click.option("--technique", "techniques_", multiple=True,
              help="Only the uses of these techniques (repeatable).")
@click.option("--size", help="Image size WIDTHxHEIGHT (default: the scene's resolution).")
@click.option("-D", "defines", multiple=True, metavar="[MATERIAL.SLOT.]PARAM=VALUE",
              help="Override a parameter of a .sg SOURCE, as `build -D` (repeatable).")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(min=0),
              help="Seed of the procedural inputs.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
@click.option("--report", "report_dir", type=click.Path(file_okay=False),
              help="Write REPORT/report.html (images, diff heatmaps) and REPORT/report.json.")
@click.option("--bench-plots", "bench_plots", type=click.Path(file_okay=False),
              help="Link each case of the --report summary to this folder's `shadergen bench` "
                   "plots of its technique (e.g. docs/img/bench).")
@click.option("--device", "device_specs", multiple=True, metavar="TARGET=SPEC",
              help="Device of a backend (repeatable): glsl=[egl][:N], opencl=[platform][:N]; "
                   "default: SHADERGEN_GL_* / SHADERGEN_CL_* variables, then EGL and PoCL.")
@click.option("--progress/--no-progress", default=None,
              help="Progress bar on stderr (default: when stderr is a terminal).")
@click.option("--require-backends", is_flag=True,
              help="Exit 3 if any backend cannot start (default: report it as skipped).")
@click.option("--allow-outside-imports", is_flag=True,
              help="Allow `import` of files outside FILE's folder.")
@click.option("--jobs", "-j", type=click.IntRange(min=0), default=0,
              help="Worker processes validating cases side by side (0: one per core from "
                   "256x256 up, else 1).")
@click.option("--markdown", is_flag=True,
              help="Print one row per technique (worst error per backend) as Markdown.")
@click.option("--frame", "whole_frame", is_flag=True,
              help="Run the scene's frame graph chained (every pass on what the passes before "
                   "it stored) against the chained float64 reference (docs/pack.md).")
@click.option("--run-timeout", type=click.FloatRange(min=0.1, max=3600), default=RUN_TIMEOUT,
              show_default=True, metavar="SECONDS",
              help="Time limit of one backend run (compile included); a run over it is "
                   "stopped and fails (docs/reliability.md).")
@click.option("--changed-only", is_flag=True,
              help="Skip the cases whose sources, inputs and settings are those of an earlier "
                   "passing run, and say how many (docs/performance.md).")
@_guard
def validate(source, scene, backends, materials, techniques_, size, defines, seed, as_json,
             report_dir, bench_plots, device_specs, progress, require_backends,
             allow_outside_imports, markdown, jobs, whole_frame, run_timeout, changed_only):
    """Run every backend on identical inputs and diff against the float64 reference.

    SOURCE is a .sg file (built in memory) or a pack folder / manifest.json (validates the
    files as they are on disk). Prints max abs/rel error, RMSE, PSNR, ULP p99, NaN/Inf and
    the share of pixels over tolerance, per backend vs the reference and backend vs backend
    (docs/validation.md). Exit 1 if any check fails, 3 if nothing could run (or, with
    --require-backends, if any backend was skipped).

    \b
    Example:
      shadergen validate examples/showcase.sg --size 256x256 --report out/report
      shadergen validate out/showcase --backend opencl --device opencl=pocl:0
    """
    from .validate import count_cases, default_jobs, validate_pack
    p = Path(source)
    if p.is_dir() or p.name == "manifest.json":
        if defines:
            raise fail("-D applies to a .sg SOURCE; a pack's sources are already generated")
        pack = load_pack(p)
    else:
        prog = check_file(source, allow_outside_imports=allow_outside_imports)
        _print_warnings(prog, as_json)
        from .overrides import apply_defines
        plan = make_plan(apply_defines(prog.scene(scene), defines))
        if not as_json:
            for note in plan.notes:
                click.echo(f"note: {note}", err=True)
        pack = build_pack(plan)
    if whole_frame and (materials or techniques_):
        raise fail("--frame validates the whole frame: --material and --technique do not "
                   "apply", hint="drop them, or validate the passes alone without --frame",
                   code="E-select")
    planned_targets = sorted({e.variant.target.name for e in pack.entries})
    pack.entries = select(pack.entries, materials, techniques_)
    have = sorted({e.variant.target.name for e in pack.entries})
    for b in backends:
        if b not in have:
            raise fail(f"--target {b}: scene {pack.scene} has no {b} variants",
                       hint="it has: " + ", ".join(have))
    devices = _devices(device_specs, targets())
    from .runners.base import check_device_variables
    check_device_variables()
    only = list(backends) or None
    _explicit_devices_start(pack, devices, only, run_timeout)
    if whole_frame:
        return _validate_frame(pack, _size(size), only, seed, devices, as_json, markdown,
                               require_backends, report_dir)
    size_ = _size(size) or tuple(pack.resolution)
    keys = {}
    if changed_only:
        from .validcache import split_unchanged
        pack.entries, unchanged, keys = split_unchanged(pack, size_, only, seed, devices)
        if unchanged:
            click.echo(f"--changed-only: {unchanged} case(s) unchanged since a passing run, "
                       f"not run again", err=True)
        if not pack.entries:
            if as_json:
                click.echo(json.dumps({"scene": pack.scene, "ok": True, "cases": [],
                                       "unchanged": unchanged}, indent=2))
            else:
                click.echo(f"validation passed: scene {pack.scene}, nothing changed since "
                           f"the last passing run")
            return
    cases = count_cases(pack, only)
    bar = _Progress(cases, progress)
    try:
        report = validate_pack(pack, size_, only, seed, progress=bar, devices=devices,
                               jobs=jobs or default_jobs(size_, cases),
                               keep_images=report_dir is not None, isolate=run_timeout)
    finally:
        bar.close()
    from .geometry_validate import validate_pack_geometry
    geometry = validate_pack_geometry(pack, only, seed, planned_targets)   # docs/geometry.md
    if changed_only:              # every passing case, even in a run that fails elsewhere
        from .validcache import record_passed
        record_passed(report, keys)
    if report_dir:
        from .report import write_report
        page = write_report(report, report_dir, bench_plots)
        click.echo(f"report: {page}", err=True)
    if as_json:
        click.echo(json.dumps({**report.to_json(), "geometry": [g.to_json() for g in geometry]},
                              indent=2))
    elif markdown:
        click.echo(_markdown_summary(report))
    else:
        click.echo(_summary(report))
    if not as_json:
        for g in geometry:
            click.echo(f"\ngeometry pass {g.technique}: {g.grid[0]}x{g.grid[1]} vertices, drawn "
                       f"at {g.size[0]}x{g.size[1]}\n{g.table()}")
    if not all(g.ok for g in geometry):
        for g in geometry:
            if not g.ok:
                click.echo(f"FAILED: geometry pass {g.technique}", err=True)
        click.echo(f"validation FAILED for scene {report.scene}", err=True)
        sys.exit(ExitCode.CHECK_FAILED)
    for t, why in sorted(report.skipped.items()):
        click.echo(f"skipped: {t}: {why}", err=True)
    if report.skipped and require_backends:
        sys.exit(ExitCode.MISSING_BACKEND)
    if not report.ok:              # a real failure counts even where nothing else could run
        for line in report.failures:
            click.echo(f"FAILED: {line}", err=True)
        click.echo(f"validation FAILED for scene {report.scene}", err=True)
        sys.exit(ExitCode.CHECK_FAILED)
    if report.ran == 0:
        click.echo("error: no backend could run; nothing was validated", err=True)
        sys.exit(ExitCode.MISSING_BACKEND)

    if not (as_json or markdown):
        skipped = f", {', '.join(sorted(report.skipped))} SKIPPED" if report.skipped else ""
        click.echo(f"validation passed: scene {report.scene}, {report.size[0]}x{report.size[1]}, "
                   f"{report.ran} backend run(s){skipped} in {report.seconds:.1f} s")


def _validate_frame(pack, size, only, seed, devices, as_json, markdown, require_backends,
                    report_dir):
    """validate --frame: the chained frame's per-resource table, the exit codes of validate."""
    from .frame_validate import markdown as frame_markdown, validate_frame
    from .validate import _why as why
    report = validate_frame(pack, size, only, seed, devices)
    if report_dir:
        from .frame_report import write_frame_report
        click.echo(f"report: {write_frame_report(report, report_dir)}", err=True)
    if as_json:
        click.echo(json.dumps(report.to_json(), indent=2))
    else:
        click.echo(frame_markdown(report))
    skipped = {t: s for t, s in report.backends.items() if s.startswith("skipped")}
    for t, s in sorted(report.backends.items()):
        if s != "ok":
            click.echo(f"{s.split(':')[0]}: {t}: {s.split(': ', 1)[1]}", err=True)
    if skipped and require_backends:
        sys.exit(ExitCode.MISSING_BACKEND)
    if not report.ran:
        click.echo("error: no backend could run the frame; nothing was validated", err=True)
        sys.exit(ExitCode.MISSING_BACKEND)
    if not report.ok:
        for r in report.resources:
            for kind, ms in (("isolated", r.isolated), ("chained", r.chained)):
                for t, m in ms.items():
                    if not m.ok:
                        click.echo(f"FAILED: {t}: {r.name} ({kind}): {why(m)}", err=True)
        click.echo(f"frame validation FAILED for scene {report.scene}", err=True)
        sys.exit(ExitCode.CHECK_FAILED)
    if not (as_json or markdown):
        click.echo(f"frame validation passed: scene {report.scene}, {report.size[0]}x"
                   f"{report.size[1]}, {len(report.resources)} resource(s) on "
                   f"{', '.join(report.ran)} in {report.seconds:.1f} s")


def catalogue_markdown() -> str:
    """The catalogue as a Markdown table (docs/techniques.md embeds it; a test keeps it fresh)."""
    rows = ["| technique | category | seed slides | what | tolerance (max abs) |",
            "|---|---|---|---|---|"]
    for t in techniques().values():
        slides = ", ".join(map(str, t.seed_slides))
        rows.append(f"| `{t.name}` | {t.category} | {slides} | {t.title} | "
                    f"{t.tolerance.max_abs:g} |")
    return "\n".join(rows)


@main.command("list")
@_include_option
@click.option("--json", "as_json", is_flag=True, help="Machine-readable catalogue.")
@click.option("--markdown", is_flag=True, help="The catalogue as a Markdown table.")
@_guard
def list_(as_json, markdown):
    """List every technique with its category, parameters, targets and seed slides.

    \b
    Example:
      shadergen list --json | jq '.[].name'
    """
    def emitted_by(t) -> list[str]:      # the targets with a form of t (Target.emits)
        return [n for n, tg in sorted(targets().items()) if tg.emits(t.name)]
    if as_json:
        click.echo(json.dumps([t.to_json(emitted_by(t)) for t in techniques().values()],
                              indent=2))
        return
    if markdown:
        click.echo(catalogue_markdown())
        return
    for t in techniques().values():
        click.echo(f"{t.name}  [{t.category}]  slides {', '.join(map(str, t.seed_slides))}")
        click.echo(f"    {t.title}")
        click.echo(f"    targets: {', '.join(emitted_by(t))}")
        for p in t.params.values():
            rng = f" in [{p.range[0]:g}, {p.range[1]:g}]" if p.range else ""
            unit = f" {p.unit}" if p.unit else ""
            click.echo(f"    {p.name}: {p.type} = {p.default}{rng}{unit}"
                       f"{'  (may be uniform)' if p.uniform else ''}")


_bench_options = [
    click.option("--knob", help="Only this [quality] knob (default: every knob of each technique)."),
    click.option("--target", "--backend", "backends", multiple=True,
                 help="Targets to time (repeatable; default: every target whose runner has a "
                      "pass timer here). --backend is the old spelling."),
    click.option("--size", help="Image size WIDTHxHEIGHT (default: the scene's resolution, "
                                "else 128x128)."),
    click.option("--repeat", default=7, show_default=True, type=click.IntRange(1, 1000),
                 help="Timed runs per setting after warm-up (the median counts)."),
    click.option("--json", "as_json", is_flag=True, help="Print the result as JSON."),
]


def _with(options):
    def deco(fn):
        for o in reversed(options):
            fn = o(fn)
        return fn
    return deco


@main.command("bench")
@click.argument("scene_file", metavar="[SCENE]", required=False, type=click.Path())
@click.option("--scene", help="Scene of SCENE to bench (default: the first).")
@click.option("--technique", "techniques_", multiple=True,
              help="Only these techniques (repeatable; without SCENE: at their defaults; "
                   "neither: every technique).")
@click.option("--material", "materials", multiple=True,
              help="Only these materials of SCENE (repeatable).")
@_with(_bench_options)
@click.option("--plot", "plot_dir", type=click.Path(file_okay=False),
              help="Write PNG plots of error against time here (needs the plot extra: "
                   "matplotlib).")
@click.option("--markdown", "markdown_file", type=click.Path(dir_okay=False),
              help="Write the tables (and plots) between the <!-- bench:CLASS --> markers of "
                   "this file (CLASS: --write-costs's, default cpu).")
@click.option("--write-costs", "device_class",
              help="Merge the measured knob costs into shadergen/costs/CLASS.json (what "
                   "`auto` knobs are resolved with).")
@click.option("--allow-outside-imports", is_flag=True,
              help="Allow `import` of files outside SCENE's folder.")
@_guard
def bench_cmd(scene_file, scene, techniques_, materials, knob, backends, size, repeat, as_json,
              plot_dir, markdown_file, device_class, allow_outside_imports):
    """Run time against error: each technique's pass alone on every backend, over its
    quality knobs' settings, with the bandwidth bound and the folded vs uniform build.

    Times are the median after warm-up of the pass alone (CPU drivers: draw + finish minus
    an empty pass of the same size; GPUs: timer queries / profiling events); errors are
    max_abs against the float64 reference at the knob's truth; `*` marks the Pareto front
    (docs/bench.md). Exit 2 for a bad request, 3 if no backend could be timed.

    \b
    Example:
      shadergen bench --technique jitter_disk_blur --size 256x256
      shadergen bench examples/showcase.sg --plot out/bench --json
    """
    from .bench import command
    cases, resolution = command.cases_for(scene_file, scene, techniques_, materials,
                                          allow_outside_imports)
    progress = (lambda name: click.echo(f"bench: {name}", err=True)) if not as_json else None
    r, plots = command.run(cases, _size(size) or resolution or (128, 128),
                           list(backends) or None, knob, repeat, plot_dir, progress)
    _bench_report(r, plots, as_json)
    if device_class:
        click.echo(f"wrote {command.write_costs(r, device_class)}", err=True)
    if markdown_file:
        command.write_markdown(r, Path(markdown_file), plots,
                               Path(plot_dir) if plot_dir else None,
                               "shadergen " + " ".join(sys.argv[1:]),
                               device_class)
        click.echo(f"wrote {markdown_file}", err=True)


def _bench_report(r, plots, as_json):
    from .bench import tables
    for name, why in sorted(r.skipped.items()) + sorted(r.not_timed.items()):
        click.echo(f"skipped: {name}: {why}", err=True)
    if not r.devices or not any(c.folded for c in r.cases):
        click.echo("error: no backend could be timed; nothing was measured", err=True)
        sys.exit(ExitCode.MISSING_BACKEND)
    if as_json:
        click.echo(json.dumps(r.to_json() | {"plots": plots}, indent=2))
    else:
        click.echo(tables.text(r))


@main.command("tune")
@click.argument("technique")
@_with(_bench_options)
@_guard
def tune_cmd(technique, knob, backends, size, repeat, as_json):
    """The old name of `bench --technique TECHNIQUE` (one technique at its defaults).

    \b
    Example:
      shadergen tune jitter_disk_blur --size 256x256
    """
    from .bench import command
    cases, _ = command.cases_for(None, None, [technique], [])
    if not cases[0].technique.quality:
        raise fail(f"{technique} declares no quality knob: nothing to tune",
                   hint="`shadergen bench --technique NAME` times any technique", code="E-knob")
    r, plots = command.run(cases, _size(size) or (128, 128), list(backends) or None, knob,
                           repeat, None, None)
    _bench_report(r, plots, as_json)


@main.command("precision")
@click.option("--out", "out_file", type=click.Path(dir_okay=False),
              help="Update the generated table inside this Markdown file (docs/precision.md); "
                   "default: print the table.")
@click.option("--target", "only", multiple=True, help="Only these targets (repeatable).")
@_guard
def precision(out_file, only):
    """Run the builtin parity suite on every backend and write the precision table.

    Every builtin of the template dialect is executed on each target over a grid of inputs
    (0, -0, denormals, 1, large, +-inf where defined) and compared with numpy float64 in ULP
    against the specifications' bounds. Exit 1 if an entry exceeds its bound without an
    explanation (DEVIATIONS in targets/<t>/precision.py), 3 if no backend could run.

    \b
    Example:
      shadergen precision --out docs/precision.md
    """
    from .parity import regenerate, violations
    only = checked_targets(only)
    doc = None
    if out_file and Path(out_file).is_file():
        doc = Path(out_file).read_text(encoding="utf-8")
    text, rows = regenerate(doc if out_file else None, only)
    if not any(r.max_ulp for r in rows):
        click.echo("error: no backend could run the parity suite", err=True)
        sys.exit(ExitCode.MISSING_BACKEND)
    if out_file:
        write_text(out_file, text if text.endswith("\n") else text + "\n")
        click.echo(f"wrote {out_file} ({len(rows)} builtins)")
    else:
        click.echo(text)
    bad = violations(rows)
    for line in bad:
        click.echo(f"OVER BOUND: {line}", err=True)
    if bad:
        sys.exit(ExitCode.CHECK_FAILED)


@main.command("inspect")
@click.argument("pack", type=click.Path())
@click.option("--json", "as_json", is_flag=True,
              help="One JSON object (keys: docs/validation.md, \"Inspecting a pack\").")
@_guard
def inspect_cmd(pack, as_json):
    """Print what a built pack holds: programs, bindings, sizes, hashes, the pass graph.

    PACK is a pack folder or its manifest.json (as `shadergen validate PACK` reads it; a
    manifest this shadergen did not write is refused, exit 2). Per program: material, slot,
    technique, target, stage, file, its textures (format, filter), uniforms (type, value,
    range) and outputs as the manifest states them, its size and the sha256 of the file as
    it is on disk (16 hex digits here, all 64 in --json).

    \b
    Example:
      shadergen inspect out/showcase
      shadergen inspect out/glass/manifest.json --json | jq '.programs[].sha256'
    """
    from .inspect_pack import format_text, inspect_pack
    info = inspect_pack(pack)
    click.echo(json.dumps(info, indent=2, sort_keys=True) if as_json else format_text(info))


@main.command("stress")
@_include_option
@click.argument("source", type=click.Path(dir_okay=False), required=False)
@click.option("--scene", help="Scene to stress (default: the first).")
@click.option("--technique", "techniques_", multiple=True,
              help="Without SOURCE: stress this technique around its defaults (repeatable; "
                   "'all' for every one). With SOURCE: only the uses of these techniques.")
@click.option("--material", "materials", multiple=True,
              help="Only these materials of SOURCE (repeatable).")
@click.option("--target", "--backend", "backends", multiple=True,
              help="Only these targets (repeatable; default: all the scene emits).")
@click.option("--cases", "count", default=8, show_default=True, type=click.IntRange(min=0),
              help="Parameter sets drawn over the declared ranges per technique use (on top "
                   "of the defaults, the declared cases and each constant's range ends).")
@click.option("--seed", default=0, show_default=True, type=click.IntRange(min=0),
              help="Seed of the drawn parameter sets and the procedural inputs.")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
@click.option("--report", "report_dir", type=click.Path(file_okay=False),
              help="Write REPORT/stress.json (every failure with its exact inputs).")
@click.option("--precision", type=click.Choice(["high", "medium", "fast"]),
              help="Precision mode, as the scene's `precision` setting (default: the scene's; "
                   "high without SOURCE): docs/precision.md, \"Precision modes\".")
@_guard
def stress_cmd(source, scene, techniques_, materials, backends, count, seed, as_json,
               report_dir, precision):
    """Stress every technique on its declared domain and on degenerate G-buffers.

    Each technique's technique.toml `[stress]` declares what its inputs hold; the stress
    plants zero, denormal and non-unit normals, lights and eyes at the surface, N.L and N.V
    at 0, +-tiny and 1, HDR and 8-bit extremes into one image per parameter set, draws
    parameter sets over the declared ranges, and checks every backend: finite, inside the
    declared output range, within tolerance of the float64 reference and of each other
    (docs/validation.md, "Stress"). Exit 1 on any failure, 2 on bad usage, 3 if no backend
    runs.

    \b
    Example:
      shadergen stress examples/showcase.sg
      shadergen stress --technique hair_ward --cases 64 --seed 7
    """
    from .stress import stress_scene, stress_techniques
    from .stress.text import summary, worst_cases, write_report
    only = checked_targets(list(backends)) if backends else None
    if source:
        rep = stress_scene(source, scene, only, materials, techniques_, count, seed,
                           precision=precision)
        command = f"shadergen stress {source}" + "".join(
            f" --material {m}" for m in materials)
    else:
        if not techniques_:
            raise fail("stress needs a SOURCE scene or --technique NAME",
                       hint="shadergen stress examples/showcase.sg, or --technique all")
        names = sorted(techniques()) if "all" in techniques_ else list(techniques_)
        for n in names:
            if n not in techniques():
                raise fail(f"--technique {n}: unknown technique", hint="see `shadergen list`")
        rep = stress_techniques(names, only, count, seed, precision=precision or "high")
        command = "shadergen stress" + "".join(f" --technique {n}" for n in names)
    command += f" --cases {count}" + "".join(f" --target {b}" for b in backends)
    if precision:
        command += f" --precision {precision}"
    if report_dir:
        click.echo(f"report: {write_report(rep, report_dir)}", err=True)
    ran = any(r.worst for r in rep.results)
    if as_json:
        click.echo(json.dumps(rep.to_json(), indent=2, sort_keys=True))
    else:
        click.echo(summary(rep, command))
    if not rep.ok:
        click.echo(worst_cases(rep, command), err=True)
        click.echo(f"stress FAILED: {len(rep.failures)} failure(s) in {rep.cases} planted "
                   f"cases x backends, {rep.sets} parameter sets", err=True)
        sys.exit(ExitCode.CHECK_FAILED)
    if not ran:
        click.echo("error: no backend could run; nothing was stressed", err=True)
        sys.exit(ExitCode.MISSING_BACKEND)
    if not as_json:
        nf = rep.nonfinite()
        if rep.precision == "fast":
            n = sum(len(r.fast_findings) for r in rep.results)
            click.echo(f"precision fast: {n} value group(s) beyond the high-precision "
                       f"tolerance or not finite (reported, not gated: no specification "
                       f"bounds relaxed math)")
        click.echo(f"stress passed: {rep.what} (precision {rep.precision}): {rep.sets} "
                   f"parameter sets, {rep.cases} planted "
                   f"cases, {sum(r.values for r in rep.results)} values checked, NaN/Inf "
                   + ", ".join(f"{k} {v}" for k, v in sorted(nf.items()))
                   + f" in {rep.seconds:.1f} s")
