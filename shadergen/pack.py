"""Shader packs: the generated sources of a plan plus manifest.json, written atomically.

A pack on disk is self-describing: ``load_pack`` rebuilds everything validation needs from
the manifest, so `shadergen validate out/<scene>` checks exactly the files that ship.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from . import __version__, binaries, camera, ir, jsonfmt, precision_modes
from .atomic import Reuse, Written, scan, write_folder, write_if_changed
from .bindings import interface
from .geometry_pack import fragment_file, geometry_json, mesh_bytes, mesh_file
from .catalog import techniques
from .errors import ExitCode, fail
from .pack_checks import (MAX_MANIFEST_BYTES, MAX_PACK_SOURCE_BYTES, include_line,
                          manifest_problem, shown)
from .plan import Plan, Variant, uniform_name
from .safe_io import NotRegular, TooLarge, read_regular
from .target import targets

SCHEMA = 2          # 2: interface, pipeline, conventions, frame, support files

# What every program of every pack assumes; validation runs under the same (docs/pack.md).
CONVENTIONS = {
    "pixel_origin": "row 0 of every image, its first row in memory, is pixel y = 0 "
                    "(gl_FragCoord.y = 0.5) on GL and Vulkan alike: upload and read back "
                    "unflipped; only presentation differs (GL shows row 0 at the bottom, "
                    "Vulkan at the top)",
    "texel_centres": "pixel (x, y) is at (x + 0.5, y + 0.5); uv = (pixel + 0.5) / sg_size",
    "address": "clamp_to_edge for every texture, nearest or linear as each input declares",
    "output_clear": [0.0, 0.0, 0.0, 0.0],
    "sg_size": "the program's output size in pixels (ivec2 / int2): set it on every program",
    "formats": "float32 | float16 | unorm8: how a resource is stored (RGBA); a program reads "
               "and writes float values, the host stores them in the declared format",
    # the one camera convention (shadergen/camera.py, docs/camera.md); each variant that
    # reads the camera names the uniforms carrying it (`camera`)
    "camera": camera.CONVENTION,
}
# A screen pass is one full-screen draw, no blending, depth or culling.
SCREEN_PIPELINE = {"blend": "none", "depth_test": False, "depth_write": False,
                   "cull": "none", "topology": "triangles", "vertices": 3}


@dataclass
class PackEntry:
    variant: Variant
    source: str
    shipped_binary: bytes | None = None   # as read from a pack on disk (load_pack)
    _compiled: bytes | None = field(default=None, repr=False, compare=False)
    _fragment: str | None = field(default=None, repr=False, compare=False)
    _fragment_checked: bool = field(default=False, repr=False, compare=False)

    @property
    def sha256(self) -> str:
        return hashlib.sha256(self.source.encode()).hexdigest()

    @property
    def fragment_source(self) -> str | None:
        """A geometry pass's fragment program (GL targets: the raster form a host draws
        after this vertex program; docs/geometry.md), None for every other program."""
        if not self._fragment_checked:
            from .geometry_pack import fragment_source
            self._fragment = fragment_source(self.variant)
            self._fragment_checked = True
        return self._fragment

    def file_spec(self) -> bytes | Reuse:
        """What write_pack writes for it (atomic.write_folder's spelling)."""
        return self.source.encode()

    def manifest_record(self) -> str:
        """Its record in the manifest's "variants", as the manifest spells it."""
        if binaries.declared(self.variant.target):
            self.binary_spec()     # its hash needs the compile: a missing tool is located
        return jsonfmt.item_at(_variant_json(self), VARIANT_INDENT)

    def binary_spec(self) -> bytes | Reuse:
        """What write_pack writes for its compiled form (see binary; a missing tool or a
        rejected source is a located error)."""
        v = self.variant
        return _built(lambda: self.binary, f"{v.file} for target {v.target.name}", v.span)

    @property
    def binary(self) -> bytes | None:
        """The compiled form shipped beside the source (target.toml [binary]; None for a
        target without one): the file's bytes for a pack read from disk, else compiled from
        the source. Raises BackendUnavailable (a tool is missing) or CompileError."""
        if self.shipped_binary is not None:
            return self.shipped_binary
        return self.compiled()

    def compiled(self) -> bytes | None:
        """The source compiled as a build compiles it (cached: shadergen.binaries)."""
        if self._compiled is None and binaries.declared(self.variant.target):
            v = self.variant
            self._compiled = binaries.compile_source(v.target, self.source, v.stage, v.entry)
        return self._compiled


@dataclass
class Pack:
    scene: str
    resolution: tuple[int, int]
    entries: list[PackEntry]
    source_file: str = ""
    error_budget: float | None = None    # the scene's, tightening every tolerance
    frame: dict | None = None            # frame.Frame.to_json() with each pass's programs
    precision: str = "high"              # the scene's precision mode (precision_modes.py)

    @property
    def support(self) -> dict[str, str]:
        """Files every program of a target shares (the full-screen vertex program), by path."""
        return dict(v for v in (e.variant.target.vertex_program for e in self.entries) if v)

    def _compiled_support(self) -> list:
        """(target, path of the compiled form, vertex source) for each target of the pack
        that ships compiled forms ([binary]) and has a full-screen vertex program."""
        found = {e.variant.target.name: e.variant.target for e in self.entries}
        return [(t, binaries.support_file(t, t.vertex_program[0]), t.vertex_program[1])
                for _, t in sorted(found.items())
                if binaries.declared(t) and t.vertex_program]

    def support_binary_files(self) -> list[str]:
        return [path for _, path, _ in self._compiled_support()]

    def support_binaries(self) -> dict[str, bytes]:
        """The compiled forms of the support files, by path: the vertex program's SPIR-V
        beside its source. Raises as PackEntry.binary."""
        return {path: binaries.compile_source(t, text, "vert")
                for t, path, text in self._compiled_support()}

    def manifest(self, variants: list | None = None) -> dict:
        """The manifest; `variants` its records if already made (jsonfmt.Encoded)."""
        m = {
            "schema": SCHEMA, "generator": f"shadergen {__version__}",
            "scene": self.scene, "source": self.source_file,
            "resolution": list(self.resolution), "error_budget": self.error_budget,
            "targets": sorted({e.variant.target.name for e in self.entries}),
            "conventions": CONVENTIONS,
            "support": sorted(self.support) + sorted(self.support_binary_files()),
            "variants": [_variant_json(e) for e in self.entries] if variants is None
            else variants,
        }
        if self.frame is not None:
            m["frame"] = self.frame
        m["precision"] = precision_modes.manifest(
            self.precision, [targets()[n] for n in m["targets"]])
        return m


def _variant_json(e: PackEntry) -> dict:
    v, t = e.variant, e.variant.technique
    return {
        "material": v.material, "slot": v.slot, "technique": t.name,
        "target": v.target.name, "stage": v.stage, "file": v.file, "entry": v.entry,
        "sha256": e.sha256,
        "inputs": [i.to_json() for i in t.inputs.values()],
        "uniforms": [{"name": uniform_name(p.name), "type": p.type, "default": p.value}
                     for p in v.uniforms],
        "outputs": [o.to_json() for o in t.outputs.values()],
        "params": {k: p.to_json() for k, p in sorted(v.params.items())},
        **({"binary": {"file": binaries.file_for(v), "sha256": hashlib.sha256(
            e.binary).hexdigest()}} if binaries.declared(v.target) else {}),
        "interface": interface(v),
        "pipeline": SCREEN_PIPELINE if v.stage == "frag" else None,
        **({"camera": _camera_json(v)} if t.camera else {}),
        **({"geometry": geometry_json(v, e.fragment_source)} if v.stage == "vert" else {}),
    }


def _camera_json(v) -> dict:
    """What a host fills from its own camera (docs/camera.md): the target's clip space and,
    per camera quantity, the parameter carrying it and its uniform (None: folded into the
    source at the scene's value)."""
    return {"clip_space": camera.clip_space(v.target),
            "quantities": {q: {"param": p, "uniform": uniform_name(p)
                               if v.params[p].uniform else None}
                           for q, p in sorted(v.technique.camera.items())}}


def _frame_json(plan: Plan) -> dict | None:
    """The plan's frame graph, each pass naming its program per target."""
    if plan.frame is None:
        return None
    files = {(v.material, v.slot, v.target.name): v.file for v in plan.variants}
    out = plan.frame.to_json()
    for p in out["passes"]:
        p["programs"] = {t: files[(p["material"], p["slot"], t)] for t in plan.targets
                         if (p["material"], p["slot"], t) in files}
    return out


def check_programs(variants: list[Variant]) -> None:
    """Variants that share a file must be one program (plan.Variant.program names it by a
    hash of its specialisation): two specialisations with one name are refused."""
    seen: dict[str, str] = {}
    for v in variants:
        if seen.setdefault(v.file, v.specialisation) != v.specialisation:
            raise fail(f"two programs would be written to {v.file}: {seen[v.file]} and "
                       f"{v.specialisation} (a hash collision)", v.span,
                       hint="this is a shadergen bug; please report it",
                       exit_code=ExitCode.INTERNAL, code="E-program-name")


def build_pack(plan: Plan, entry=None) -> Pack:
    """The pack of a plan; entry(variant) makes each entry (default: rendered now, each
    program once however many materials share it)."""
    from .render import render_variant
    if entry is None:
        check_programs(plan.variants)
        rendered: dict[str, str] = {}
        entry = (lambda v: PackEntry(v, rendered[v.file] if v.file in rendered else
                                     rendered.setdefault(v.file, render_variant(v))))
    return Pack(plan.scene.name, plan.scene.resolution, [entry(v) for v in plan.variants],
                Path(plan.scene.file).name, plan.scene.settings.get("error_budget"),
                _frame_json(plan), plan.scene.settings.get("precision", "high"))


def _manifest_of(folder: Path) -> dict | None:
    """The manifest of the pack in `folder`, if it holds one this tool wrote. A manifest
    that is not a regular file (a FIFO would block) is no pack's."""
    try:
        m = json.loads(read_regular(folder / "manifest.json", MAX_MANIFEST_BYTES))
    except (OSError, ValueError, RecursionError):
        return None
    ok = isinstance(m, dict) and str(m.get("generator", "")).startswith("shadergen ")
    return m if ok else None


def is_pack(folder: Path) -> bool:
    """Does `folder` hold a shadergen pack (a manifest.json this tool wrote)?"""
    return _manifest_of(folder) is not None


def _foreign_files(folder: Path, manifest: dict, ignore: frozenset[str]) -> list[str]:
    """Files in a pack's folder that its manifest does not name (whatever its schema calls
    them: any string of the manifest that is the file's path counts): a user's, which a
    rebuild would delete."""
    named, stack = {"manifest.json", *ignore}, [manifest]
    while stack:
        v = stack.pop()
        if isinstance(v, dict):
            stack.extend(v.values())
        elif isinstance(v, list):
            stack.extend(v)
        elif isinstance(v, str):
            named.add(v)
    return sorted(rel for d, _, files in os.walk(folder) for f in files
                  if (rel := (Path(d) / f).relative_to(folder).as_posix()) not in named)


# Where jsonfmt.dumps writes each record of the manifest's top-level "variants" list.
VARIANT_INDENT = "\n    "
_VARIANTS_AT = '\n  "variants": ['


def manifest_text(pack: Pack) -> tuple[str, list[tuple[int, int]]]:
    """The manifest as written, and where in it each entry's record lies (so the next build
    can splice an unchanged variant's record back instead of encoding it again)."""
    records = [e.manifest_record() for e in pack.entries]
    text = jsonfmt.dumps(pack.manifest(jsonfmt.Encoded(records, VARIANT_INDENT))) + "\n"
    at, spans = text.index(_VARIANTS_AT) + len(_VARIANTS_AT), []
    for r in records:
        at += len(VARIANT_INDENT)
        spans.append((at, at + len(r)))
        at += len(r) + 1                  # the comma
    return text, spans


def manifest_bytes(pack: Pack) -> bytes:
    return manifest_text(pack)[0].encode()


def check_replaceable(dest: Path, ignore: frozenset[str] = frozenset(),
                      known: dict | None = None) -> None:
    """What dest holds is replaced only if it is empty or a shadergen pack holding nothing
    but its own files (and `ignore`, a depfile written into it): a build never deletes a
    user's folder or a user's file put in a pack folder (E-not-a-pack, exit 2). `known`:
    the identities of the files the last build wrote there (buildcache.Record.files); a
    folder holding exactly those inodes is that pack, and its manifest is not read again."""
    real = dest.resolve() if dest.is_symlink() else dest
    if not real.exists() or (real.is_dir() and not any(real.iterdir())):
        return
    if known and "manifest.json" in known and real.is_dir():
        now = scan(real)
        if now is not None and set(now) - ignore == set(known) and \
                all(list(now[k]) == v for k, v in known.items()):
            return
    m = _manifest_of(real) if real.is_dir() else None
    if m is None:
        raise fail(f"{dest} exists and is not a shadergen pack: refusing to replace it",
                   hint="choose an empty or new folder, or delete it yourself",
                   code="E-not-a-pack")
    foreign = _foreign_files(real, m, ignore)
    if foreign:
        more = f" and {len(foreign) - 3} more" if len(foreign) > 3 else ""
        raise fail(f"{dest} is a shadergen pack holding files it did not write "
                   f"({', '.join(map(shown, foreign[:3]))}{more}): refusing to replace it",
                   hint="move those files out of the pack folder (a rebuild would delete "
                        "them), or delete them yourself", code="E-not-a-pack")


def write_pack_files(pack: Pack, dest: Path, depfile: Path | None = None,
                     manifest: bytes | None = None, known: dict | None = None) -> Written:
    """Write the pack into dest (a folder) by atomic.write_folder's protocol: dest is always
    the old or the new pack, whole; files whose bytes did not change keep their inode and
    mtime, and a rebuild that changes nothing writes nothing (a depfile that will be
    written inside the folder afterwards does not count). `manifest`: its bytes if made
    already (manifest_text); `known`: as check_replaceable."""
    dest = Path(dest)
    check_replaceable(dest, inside(depfile, dest), known)
    files = {e.variant.file: e.file_spec() for e in pack.entries}
    files.update((fragment_file(e.variant), e.fragment_source.encode())
                 for e in pack.entries if e.fragment_source is not None)
    files.update((mesh_file(e.variant), mesh_bytes(e.variant))     # geometry passes' meshes
                 for e in pack.entries if e.variant.stage == "vert")
    for e in pack.entries:              # compiled forms (target.toml [binary]: SPIR-V)
        if binaries.declared(e.variant.target):
            files[binaries.file_for(e.variant)] = e.binary_spec()
    files.update((path, text.encode()) for path, text in pack.support.items())
    files.update(_built(pack.support_binaries, "the full-screen vertex program", None))
    files["manifest.json"] = manifest_bytes(pack) if manifest is None else manifest
    return write_folder(dest, files, inside(depfile, dest))


def inside(path: Path | None, folder: Path) -> frozenset[str]:
    """{path relative to folder} if path lies in folder, else {}."""
    if path is None:
        return frozenset()
    try:
        return frozenset([Path(path).resolve().relative_to(folder.resolve()).as_posix()])
    except ValueError:
        return frozenset()


def write_pack(pack: Pack, dest: Path) -> Path:
    """write_pack_files, returning the pack's folder."""
    return write_pack_files(pack, dest).folder


def _built(compile_, what: str, span):
    """compile_() for writing a pack: a missing tool is exit 3, a rejected source (generated,
    so a shadergen bug) exit 70, each with the tool's words."""
    from .errors import ExitCode
    from .backend_errors import BackendUnavailable, CompileError
    try:
        return compile_()
    except BackendUnavailable as err:
        raise fail(f"cannot compile {what}: {err}", span,
                   exit_code=ExitCode.MISSING_BACKEND, code="E-binary-tool")
    except CompileError as err:
        raise fail(f"cannot compile {what}: {err}", span,
                   hint="this is a shadergen template bug; please report it",
                   exit_code=ExitCode.INTERNAL, code="E-binary")


def escape_make(path: str) -> str:
    """Escape a path for a Makefile rule (spaces, '#', '$', ':'), as make and ninja read
    them; a control character (a newline would start a rule of its own) is refused."""
    if any(ord(c) < 32 or ord(c) == 127 for c in path):
        raise fail(f"depfile: the path {path!r} holds a control character, which no depfile "
                   f"can spell", hint="rename the file", code="E-depfile")
    return (path.replace("\\", "\\\\").replace(" ", "\\ ").replace("#", "\\#")
            .replace("$", "$$").replace(":", "\\:"))


def check_depfile_path(depfile: Path, deps: list[str]) -> None:
    """Refuse a depfile that would overwrite one of the files it lists (through a symlink
    too): `--depfile scene.sg` must not destroy the scene."""
    if depfile.exists() and not depfile.is_file():    # /dev/null, a FIFO, a folder
        raise fail(f"--depfile {depfile} is not a regular file: refusing to replace it",
                   hint="write the depfile beside the pack, e.g. out/<scene>.d",
                   code="E-depfile")
    target = depfile.resolve()
    for d in deps:
        if Path(d).resolve() == target:
            raise fail(f"--depfile {depfile} is {d}, an input of the build",
                       hint="write the depfile beside the pack, e.g. out/<scene>.d",
                       code="E-depfile")


def depfile_text(target: str, deps: list[str]) -> str:
    """Make-style depfile: one rule, sorted and escaped dependencies."""
    return escape_make(target) + ":" + "".join(
        " \\\n  " + escape_make(d) for d in sorted(set(deps))) + "\n"


def write_depfile(depfile: Path, target: str, deps: list[str]) -> str:
    """Write depfile_text atomically, and not at all when the file already holds it (a
    no-op build touches nothing); returns the text."""
    text = depfile_text(target, deps)
    write_if_changed(depfile, text)
    return text


# What the DSL makes of a scene, material or slot name (names are printed and are folders)
_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def _pack_error(mpath: Path, what: str) -> Exception:
    return fail(f"{mpath}: {what}", hint="rebuild the pack with `shadergen build`",
                code="E-pack")


def _checked_params(mpath: Path, vj: dict, technique) -> dict[str, ir.ParamValue]:
    """The variant's parameters, as declared by the technique this shadergen has (a pack from
    another version, or edited by hand, is refused rather than run on nonsense)."""
    params = vj.get("params")
    if not isinstance(params, dict) or set(params) != set(technique.params):
        raise _pack_error(mpath, f"{vj.get('file')}: parameters do not match "
                                 f"{technique.name}'s declaration")
    out = {}
    for k, p in params.items():
        decl, value = technique.params[k], p.get("value") if isinstance(p, dict) else None
        why = decl.problem(value)
        if why:
            raise _pack_error(mpath, f"{vj.get('file')}: parameter {why}")
        uniform = p.get("uniform")
        if not isinstance(uniform, bool) or (uniform and not decl.uniform):
            raise _pack_error(mpath, f"{vj.get('file')}: parameter {k}: uniform = {uniform!r}")
        out[k] = ir.ParamValue(k, decl.type, value, uniform)
    return out


def _unhashed(vj: dict) -> dict:
    """A variant's manifest entry without the hashes of its files (which may be edited)."""
    out = {k: x for k, x in vj.items() if k != "sha256"}
    if isinstance(out.get("binary"), dict):
        out["binary"] = {k: x for k, x in out["binary"].items() if k != "sha256"}
    if isinstance(out.get("geometry"), dict) and isinstance(out["geometry"].get("fragment"),
                                                            dict):
        g = dict(out["geometry"])
        g["fragment"] = {k: x for k, x in g["fragment"].items() if k != "sha256"}
        out["geometry"] = g
    return out


def _shipped_fragment(mpath: Path, root: Path, vj: dict) -> str | None:
    """A geometry pass's fragment program from disk (None where its target ships none)."""
    frag = (vj.get("geometry") or {}).get("fragment")
    if not isinstance(frag, dict) or not isinstance(frag.get("file"), str):
        return None
    path = (mpath.parent / frag["file"]).resolve()
    if root not in path.parents:
        raise _pack_error(mpath, f"fragment program {shown(frag['file'])} lies outside the pack")
    try:
        return read_regular(path, MAX_PACK_SOURCE_BYTES).decode("utf-8")
    except (NotRegular, TooLarge) as e:
        raise _pack_error(mpath, f"fragment program {frag['file']} {e.strerror}")
    except OSError as e:
        raise fail(f"{mpath}: missing fragment program {frag['file']}: {e.strerror}",
                   code="E-pack")
    except UnicodeDecodeError as e:
        raise _pack_error(mpath, f"fragment program {frag['file']} is not UTF-8 text "
                                 f"({e.reason} at byte {e.start})")


def load_pack(folder: Path) -> Pack:
    """Read a pack from disk (sources as they are now, even if edited after the build).
    The manifest is checked against this shadergen: its version, the techniques' declared
    parameters, and that every source lies inside the pack."""
    folder = Path(folder)
    mpath = folder / "manifest.json" if folder.is_dir() else folder
    try:
        m = json.loads(read_regular(mpath, MAX_MANIFEST_BYTES).decode("utf-8"))
    except OSError as e:
        raise fail(f"cannot read pack manifest {mpath}: it {e.strerror}"
                   if isinstance(e, (NotRegular, TooLarge)) else
                   f"cannot read pack manifest {mpath}: {e.strerror or e}", code="E-pack")
    except (ValueError, RecursionError) as e:     # RecursionError: nested ~1,000+ deep
        why = "it is nested too deeply" if isinstance(e, RecursionError) else e
        raise fail(f"cannot read pack manifest {mpath}: {why}", code="E-pack")
    why = manifest_problem(m)
    if why:
        raise _pack_error(mpath, why)
    if not isinstance(m, dict) or m.get("schema") != SCHEMA:
        got = m.get("schema") if isinstance(m, dict) else None
        raise fail(f"{mpath}: pack schema {got!r}, this shadergen reads {SCHEMA}",
                   hint="rebuild the pack with `shadergen build`", code="E-pack-schema")
    if m.get("generator") != f"shadergen {__version__}":
        raise fail(f"{mpath}: made by {m.get('generator')!r}, this is shadergen {__version__}",
                   hint="rebuild the pack with this shadergen: `shadergen build`",
                   code="E-pack-version")
    res = m.get("resolution")
    if not (isinstance(res, list) and len(res) == 2 and     # bool is an int to isinstance
            all(type(x) is int and 1 <= x <= 8192 for x in res)) or \
            not isinstance(m.get("variants"), list) or not isinstance(m.get("scene"), str):
        raise _pack_error(mpath, "manifest is malformed (scene, resolution or variants)")
    if not _IDENTIFIER.fullmatch(m["scene"]):
        raise _pack_error(mpath, f"scene name {shown(m['scene'])} is not an identifier")
    budget = m.get("error_budget")
    if budget is not None and not (type(budget) in (int, float) and 0 < budget <= 1):
        raise _pack_error(mpath, f"error_budget {budget!r} is not a number in (0, 1]")
    mode = _precision_of(mpath, m)
    cat, tgt, entries, root = techniques(), targets(), [], mpath.parent.resolve()
    uses: set[tuple[str, str, str]] = set()
    read: dict[Path, str] = {}          # a program several materials share is read once
    for vj in m["variants"]:
        if not isinstance(vj, dict) or not all(
                isinstance(vj.get(k), str) for k in ("technique", "target", "file", "material",
                                                      "slot")):
            raise _pack_error(mpath, "a variant lacks technique, target, file, material or slot")
        if vj["technique"] not in cat or vj["target"] not in tgt:
            raise _pack_error(mpath, f"unknown technique or target in {shown(vj['file'])}")
        for key in ("material", "slot"):
            if not _IDENTIFIER.fullmatch(vj[key]):
                raise _pack_error(mpath, f"{shown(vj['file'])}: {key} {shown(vj[key])} is not "
                                         f"an identifier")
        path = (mpath.parent / vj["file"]).resolve()
        if root not in path.parents:
            raise _pack_error(mpath, f"source {shown(vj['file'])} lies outside the pack")
        t = cat[vj["technique"]]
        v = Variant(vj["material"], vj["slot"], t, tgt[vj["target"]],
                    _checked_params(mpath, vj, t), precision=mode)
        try:
            src = read[path] if path in read else \
                read.setdefault(path, read_regular(path, MAX_PACK_SOURCE_BYTES).decode("utf-8"))
        except (NotRegular, TooLarge) as e:
            raise _pack_error(mpath, f"source {vj['file']} {e.strerror}")
        except OSError as e:
            raise fail(f"{mpath}: missing source {vj['file']}: {e.strerror}", code="E-pack")
        except UnicodeDecodeError as e:
            raise _pack_error(mpath, f"source {vj['file']} is not UTF-8 text ({e.reason} at "
                                     f"byte {e.start})")
        inc = include_line(src)
        if inc:      # a compiler would read that file into its log, and so into the report
            raise fail(f"{mpath.parent / vj['file']}:{inc[0]}: #{inc[1]} in a pack source "
                       f"is refused: validation reads no file but the pack's",
                       hint="a shadergen source includes nothing; rebuild the pack",
                       code="E-pack-include")
        shipped = None
        if binaries.declared(v.target):    # the compiled form: as untrusted as the source
            bpath = (mpath.parent / binaries.file_for(v)).resolve()
            if root not in bpath.parents:
                raise _pack_error(mpath, f"compiled {shown(binaries.file_for(v))} lies outside "
                                         f"the pack")
            try:
                shipped = read_regular(bpath, MAX_PACK_SOURCE_BYTES)
            except (NotRegular, TooLarge) as e:
                raise _pack_error(mpath, f"compiled {binaries.file_for(v)} {e.strerror}")
            except OSError as e:
                raise fail(f"{mpath}: missing compiled {binaries.file_for(v)}: {e.strerror}",
                           code="E-pack")
        entry = PackEntry(v, src, shipped)
        if v.stage == "vert":      # the fragment program as shipped (validated as it is)
            entry._fragment, entry._fragment_checked = _shipped_fragment(mpath, root, vj), True
        # everything but the hash (sources may be edited on purpose) must be what this
        # shadergen would write for that variant: entry point, inputs, outputs, uniforms
        expected = _unhashed(_variant_json(entry))
        if _unhashed(vj) != expected:
            diff = sorted(k for k in set(expected) | set(_unhashed(vj))
                          if expected.get(k) != _unhashed(vj).get(k))
            raise _pack_error(mpath, f"{vj['file']}: {', '.join(diff)} differ from what "
                                     f"this shadergen generates for {t.name}")
        use = (v.material, v.slot, v.target.name)
        if use in uses:
            raise _pack_error(mpath, f"{v.material}.{v.slot} is listed twice for "
                                     f"{v.target.name}")
        uses.add(use)
        entries.append(entry)
    frame = m.get("frame")
    if frame is not None and not isinstance(frame, dict):
        raise _pack_error(mpath, "frame is not an object")
    return Pack(m["scene"], tuple(res), entries, m.get("source", ""), budget, frame, mode)


def _precision_of(mpath: Path, m: dict) -> str:
    """The pack's precision mode: its manifest's "precision" entry must be what this
    shadergen writes for that mode (a host builds and stores by it)."""
    p = m.get("precision")
    if p is None:              # written before packs carried the mode: high
        return "high"
    mode = p.get("mode") if isinstance(p, dict) else None
    if mode not in precision_modes.MODES:
        raise _pack_error(mpath, f"precision {shown(str(mode))} is not one of "
                                 f"{', '.join(precision_modes.MODES)}")
    names = m.get("targets") if isinstance(m.get("targets"), list) else []
    want = precision_modes.manifest(mode, [targets()[n] for n in names if n in targets()])
    if p != want:
        raise _pack_error(mpath, f"precision entry differs from what this shadergen writes "
                                 f"for mode {mode}")
    return mode
