"""Shader packs: the generated sources of a plan plus manifest.json, written atomically.

A pack on disk is self-describing: ``load_pack`` rebuilds everything validation needs from
the manifest, so `shadergen validate out/<scene>` checks exactly the files that ship.
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

from . import __version__, ir, jsonfmt
from .atomic import Reuse, Written, write_folder, write_if_changed
from .bindings import interface
from .catalog import techniques
from .errors import fail
from .plan import Plan, Variant, uniform_name
from .target import targets

SCHEMA = 2          # 2: interface, pipeline, conventions, frame, support files

# What every program of every pack assumes; validation runs under the same (docs/pack.md).
CONVENTIONS = {
    "pixel_origin": "bottom-left: row 0 of every image is pixel y = 0 (GL's window origin); "
                    "a host with a top-left origin flips rows on upload and readback",
    "texel_centres": "pixel (x, y) is at (x + 0.5, y + 0.5); uv = (pixel + 0.5) / sg_size",
    "address": "clamp_to_edge for every texture, nearest or linear as each input declares",
    "output_clear": [0.0, 0.0, 0.0, 0.0],
    "sg_size": "the program's output size in pixels (ivec2 / int2): set it on every program",
    "formats": "float32 | float16 | unorm8: how a resource is stored (RGBA); a program reads "
               "and writes float values, the host stores them in the declared format",
}
# A screen pass is one full-screen draw, no blending, depth or culling.
SCREEN_PIPELINE = {"blend": "none", "depth_test": False, "depth_write": False,
                   "cull": "none", "topology": "triangles", "vertices": 3}


@dataclass
class PackEntry:
    variant: Variant
    source: str

    @property
    def sha256(self) -> str:
        return hashlib.sha256(self.source.encode()).hexdigest()

    def file_spec(self) -> bytes | Reuse:
        """What write_pack writes for it (atomic.write_folder's spelling)."""
        return self.source.encode()


@dataclass
class Pack:
    scene: str
    resolution: tuple[int, int]
    entries: list[PackEntry]
    source_file: str = ""
    error_budget: float | None = None    # the scene's, tightening every tolerance
    frame: dict | None = None            # frame.Frame.to_json() with each pass's programs

    @property
    def support(self) -> dict[str, str]:
        """Files every program of a target shares (the full-screen vertex program), by path."""
        return dict(v for v in (e.variant.target.vertex_program for e in self.entries) if v)

    def manifest(self) -> dict:
        m = {
            "schema": SCHEMA, "generator": f"shadergen {__version__}",
            "scene": self.scene, "source": self.source_file,
            "resolution": list(self.resolution), "error_budget": self.error_budget,
            "targets": sorted({e.variant.target.name for e in self.entries}),
            "conventions": CONVENTIONS,
            "support": sorted(self.support),
            "variants": [_variant_json(e) for e in self.entries],
        }
        if self.frame is not None:
            m["frame"] = self.frame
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
        "interface": interface(v),
        "pipeline": SCREEN_PIPELINE if v.stage == "frag" else None,
    }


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


def build_pack(plan: Plan, entry=None) -> Pack:
    """The pack of a plan; entry(variant) makes each entry (default: rendered now)."""
    from .render import render_variant
    entry = entry or (lambda v: PackEntry(v, render_variant(v)))
    return Pack(plan.scene.name, plan.scene.resolution, [entry(v) for v in plan.variants],
                Path(plan.scene.file).name, plan.scene.settings.get("error_budget"),
                _frame_json(plan))


def is_pack(folder: Path) -> bool:
    """Does `folder` hold a shadergen pack (a manifest.json this tool wrote)?"""
    try:
        m = json.loads((folder / "manifest.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(m, dict) and str(m.get("generator", "")).startswith("shadergen ")


def manifest_bytes(pack: Pack) -> bytes:
    return (jsonfmt.dumps(pack.manifest()) + "\n").encode()


def check_replaceable(dest: Path) -> None:
    """What dest holds is replaced only if it is empty or a shadergen pack: a build never
    deletes a user's folder (E-not-a-pack, exit 2)."""
    real = dest.resolve() if dest.is_symlink() else dest
    if real.exists() and not (real.is_dir() and (not any(real.iterdir()) or is_pack(real))):
        raise fail(f"{dest} exists and is not a shadergen pack: refusing to replace it",
                   hint="choose an empty or new folder, or delete it yourself",
                   code="E-not-a-pack")


def write_pack_files(pack: Pack, dest: Path, depfile: Path | None = None) -> Written:
    """Write the pack into dest (a folder) by atomic.write_folder's protocol: dest is always
    the old or the new pack, whole; files whose bytes did not change keep their inode and
    mtime, and a rebuild that changes nothing writes nothing (a depfile that will be
    written inside the folder afterwards does not count)."""
    dest = Path(dest)
    check_replaceable(dest)
    files = {e.variant.file: e.file_spec() for e in pack.entries}
    files.update((path, text.encode()) for path, text in pack.support.items())
    files["manifest.json"] = manifest_bytes(pack)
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


def load_pack(folder: Path) -> Pack:
    """Read a pack from disk (sources as they are now, even if edited after the build).
    The manifest is checked against this shadergen: its version, the techniques' declared
    parameters, and that every source lies inside the pack."""
    folder = Path(folder)
    mpath = folder / "manifest.json" if folder.is_dir() else folder
    try:
        m = json.loads(mpath.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise fail(f"cannot read pack manifest {mpath}: {e}", code="E-pack")
    if not isinstance(m, dict) or m.get("schema") != SCHEMA:
        got = m.get("schema") if isinstance(m, dict) else None
        raise fail(f"{mpath}: pack schema {got!r}, this shadergen reads {SCHEMA}",
                   hint="rebuild the pack with `shadergen build`", code="E-pack-schema")
    if m.get("generator") != f"shadergen {__version__}":
        raise fail(f"{mpath}: made by {m.get('generator')!r}, this is shadergen {__version__}",
                   hint="rebuild the pack with this shadergen: `shadergen build`",
                   code="E-pack-version")
    res = m.get("resolution")
    if not (isinstance(res, list) and len(res) == 2 and
            all(isinstance(x, int) and 1 <= x <= 8192 for x in res)) or \
            not isinstance(m.get("variants"), list) or not isinstance(m.get("scene"), str):
        raise _pack_error(mpath, "manifest is malformed (scene, resolution or variants)")
    budget = m.get("error_budget")
    if budget is not None and not (isinstance(budget, (int, float)) and 0 < budget <= 1):
        raise _pack_error(mpath, f"error_budget {budget!r} is not a number in (0, 1]")
    cat, tgt, entries, root = techniques(), targets(), [], mpath.parent.resolve()
    for vj in m["variants"]:
        if not isinstance(vj, dict) or not all(
                isinstance(vj.get(k), str) for k in ("technique", "target", "file", "material",
                                                      "slot")):
            raise _pack_error(mpath, "a variant lacks technique, target, file, material or slot")
        if vj["technique"] not in cat or vj["target"] not in tgt:
            raise _pack_error(mpath, f"unknown technique or target in {vj['file']}")
        path = (mpath.parent / vj["file"]).resolve()
        if root not in path.parents:
            raise _pack_error(mpath, f"source {vj['file']!r} lies outside the pack")
        t = cat[vj["technique"]]
        v = Variant(vj["material"], vj["slot"], t, tgt[vj["target"]],
                    _checked_params(mpath, vj, t))
        try:
            src = path.read_text(encoding="utf-8")
        except OSError as e:
            raise fail(f"{mpath}: missing source {vj['file']}: {e.strerror}", code="E-pack")
        entry = PackEntry(v, src)
        # everything but the hash (sources may be edited on purpose) must be what this
        # shadergen would write for that variant: entry point, inputs, outputs, uniforms
        expected = {k: x for k, x in _variant_json(entry).items() if k != "sha256"}
        if {k: x for k, x in vj.items() if k != "sha256"} != expected:
            diff = sorted(k for k in set(expected) | set(vj) - {"sha256"}
                          if expected.get(k) != vj.get(k))
            raise _pack_error(mpath, f"{vj['file']}: {', '.join(diff)} differ from what "
                                     f"this shadergen generates for {t.name}")
        if any(e.variant.file == v.file for e in entries):
            raise _pack_error(mpath, f"{vj['file']} is listed twice")
        entries.append(entry)
    frame = m.get("frame")
    if frame is not None and not isinstance(frame, dict):
        raise _pack_error(mpath, "frame is not an object")
    return Pack(m["scene"], tuple(res), entries, m.get("source", ""), budget, frame)
