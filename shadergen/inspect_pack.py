"""What a built pack holds: `shadergen inspect PACK [--json]` and ``shadergen.inspect``.

The pack is read with ``pack.load_pack`` first, so a manifest that this shadergen did not
write (another version, edited by hand, a source outside the pack) is refused exactly as
`shadergen validate PACK` refuses it. The bindings are the manifest's own; sizes and hashes
are of the files as they are on disk now (``modified`` says where one differs from the hash
the manifest recorded at build time).

The pass graph comes from the techniques' ``requires`` (technique.toml): manifest schema 1
records no graph of its own, and load_pack has checked that every program is what this
shadergen generates for its technique. An edge runs from the program(s) of the required
technique (the scene pass, e.g. ``scene.pyramid``) to each program that reads it.
A scene with frame outputs also has its frame graph in the manifest (docs/pack.md): `frame`
is that, as recorded, and the text output lists its passes in execution order.
The JSON keys are documented in docs/validation.md ("Inspecting a pack").
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

from .catalog import techniques
from .errors import fail
from .pack import load_pack
from .plan import uniform_name

SHORT_HASH = 16     # hex digits of sha256 the text view shows


def _manifest_path(pack: str | Path) -> Path:
    p = Path(pack)
    hint = "PACK is a folder written by `shadergen build` (e.g. out/<scene>) or its manifest.json"
    if not p.exists():
        raise fail(f"{p}: no such pack folder or manifest", hint=hint, code="E-pack")
    if p.is_dir():
        if not (p / "manifest.json").is_file():
            raise fail(f"{p}: not a shadergen pack (it has no manifest.json)", hint=hint,
                       code="E-pack")
        return p / "manifest.json"
    return p


def inspect_pack(pack: str | Path) -> dict:
    """The --json object of `shadergen inspect` (keys: docs/validation.md)."""
    mpath = _manifest_path(pack)
    loaded = load_pack(mpath)                      # refuses tampered or foreign manifests
    manifest = json.loads(mpath.read_text(encoding="utf-8"))
    folder, cat = mpath.parent, techniques()
    programs = []
    for vj in manifest["variants"]:
        data = (folder / vj["file"]).read_bytes()
        digest = hashlib.sha256(data).hexdigest()
        t = cat[vj["technique"]]
        uniforms = {u["name"]: u for u in vj["uniforms"]}
        programs.append({
            "material": vj["material"], "slot": vj["slot"], "technique": vj["technique"],
            "target": vj["target"], "stage": vj["stage"], "file": vj["file"],
            "entry": vj["entry"], "bytes": len(data), "sha256": digest,
            "manifest_sha256": vj["sha256"], "modified": digest != vj["sha256"],
            "textures": [{k: i[k] for k in ("name", "kind", "channels", "format", "filter")}
                         for i in vj["inputs"]],
            "uniforms": [_uniform(t, name, p, uniforms) for name, p in vj["params"].items()
                         if p["uniform"]],
            "constants": [{"name": name, "type": p["type"], "value": p["value"]}
                          for name, p in vj["params"].items() if not p["uniform"]],
            "outputs": [{"name": o["name"], "channels": o["channels"]} for o in vj["outputs"]],
            "requires": list(t.requires),
        })
    return {
        "pack": str(folder), "manifest": str(mpath), "schema": manifest["schema"],
        "generator": manifest["generator"], "scene": loaded.scene,
        "source": loaded.source_file, "resolution": list(loaded.resolution),
        "error_budget": loaded.error_budget, "targets": manifest["targets"],
        "bytes": sum(p["bytes"] for p in programs), "programs": programs,
        "graph": _graph(programs),
        "frame": manifest.get("frame"),
    }


def _uniform(t, param: str, p: dict, declared: dict) -> dict:
    name = uniform_name(param)
    decl = t.params.get(param)
    return {"name": name, "param": param, "type": declared.get(name, {}).get("type", p["type"]),
            "value": p["value"], "range": list(decl.range) if decl and decl.range else None,
            "unit": decl.unit if decl else ""}


def _graph(programs: list[dict]) -> list[dict]:
    """One edge per (reading pass, required technique): from the program(s) of that
    technique, in the pack, to the pass that reads it; `from` is [] where none is in the
    pack (a target without a form of it)."""
    passes: dict[tuple[str, str], dict] = {}
    for p in programs:
        passes.setdefault((p["material"], p["slot"]), p)
    edges = []
    for (material, slot), p in passes.items():
        for req in p["requires"]:
            producers = sorted({f"{q['material']}.{q['slot']}" for q in programs
                                if q["technique"] == req})
            edges.append({"from": producers, "technique": req,
                          "to": f"{material}.{slot}", "to_technique": p["technique"]})
    return edges


def _value(v) -> str:
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, list):
        return "(" + ", ".join(_value(x) for x in v) + ")"
    return str(v)


def _table(rows: list[tuple], indent: str) -> list[str]:
    if not rows:
        return []
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return [(indent + "  ".join(c.ljust(w) for c, w in zip(r, widths))).rstrip() for r in rows]


def _bindings(p: dict) -> list[tuple]:
    rows = [("textures", t["name"], t["format"], t["filter"], f"{t['channels']} ch", t["kind"])
            for t in p["textures"]]
    for u in p["uniforms"]:
        rng = f"[{u['range'][0]:g}, {u['range'][1]:g}]" if u["range"] else "-"
        rows.append(("uniforms", u["name"], u["type"], _value(u["value"]),
                     rng + (f" {u['unit']}" if u["unit"] else ""), ""))
    rows += [("outputs", o["name"], "", "", f"{o['channels']} ch", "") for o in p["outputs"]]
    # the section name on its first row only
    return [r if i == 0 or rows[i - 1][0] != r[0] else ("",) + r[1:] for i, r in enumerate(rows)]


def format_text(info: dict) -> str:
    """The terminal view of inspect_pack's object: aligned, hashes shortened."""
    w, h = info["resolution"]
    budget = "" if info["error_budget"] is None else f", error budget {info['error_budget']:g}"
    lines = _table([
        ("pack", f"{info['pack']}  ({info['generator']}, schema {info['schema']})"),
        ("scene", f"{info['scene']}" + (f"  (from {info['source']})" if info["source"] else "")),
        ("resolution", f"{w}x{h}{budget}"),
        ("targets", ", ".join(info["targets"])),
        ("programs", f"{len(info['programs'])}, {info['bytes']} bytes"),
    ], "")
    groups: dict[tuple[str, str, str], list[dict]] = {}
    for p in info["programs"]:
        groups.setdefault((p["material"], p["slot"], p["technique"]), []).append(p)
    for (material, slot, technique), progs in groups.items():
        lines += ["", f"{material}.{slot}  {technique}"]
        lines += _table([(p["target"], p["stage"], p["file"], f"{p['bytes']} B",
                          p["sha256"][:SHORT_HASH] + ("  MODIFIED since build"
                                                      if p["modified"] else ""))
                         for p in progs], "  ")
        bindings = [_bindings(p) for p in progs]
        if all(b == bindings[0] for b in bindings):
            lines += _table(bindings[0], "  ")
        else:                            # targets bind differently: each its own
            for p, b in zip(progs, bindings):
                lines += [f"  {p['target']}:"] + _table(b, "    ")
    lines += ["", "graph"]
    if not info["graph"]:
        lines.append("  no graph recorded (no technique of the pack requires a scene pass)")
    lines += _table([(", ".join(e["from"]) or "(not in pack)", f"({e['technique']})", "->",
                      e["to"], f"({e['to_technique']})") for e in info["graph"]], "  ")
    if info["frame"]:
        lines += ["", "frame (passes in execution order; input <- resource)"]
        lines += _table([(p["id"], f"({p['technique']})",
                          "{}x{}".format(*p["size"]) if "size" in p else f"x{p['scale']:g}",
                          ", ".join(f"{i} <- {r}" for i, r in p["reads"].items()))
                         for p in info["frame"]["passes"]], "  ")
        lines += ["  outputs: " + ", ".join(f"{o['name']} = {o['resource']}"
                                            for o in info["frame"]["outputs"])]
        lines += [f"  culled: {c['pass']}: {c['why']}" for c in info["frame"]["culled"]]
    return "\n".join(lines)
