"""examples/host/render.py, the host that knows only the pack: it renders the frame pack
without shadergen (imports of shadergen fail in its process), and what it renders is what
shadergen's own chained frame validation computes from the same externals; planted wiring
errors in the manifest make it fail."""
from __future__ import annotations

import json
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np
import pytest

from shadergen import frame_validate as fv
from shadergen.catalog import techniques
from shadergen.inputs import quantize
from shadergen.metrics import compare
from shadergen.pack import load_pack
from shadergen.runners import BackendUnavailable, get_runner
from shadergen.validate import _tolerance, param_values

ROOT = Path(__file__).resolve().parents[1]
HOST = ROOT / "examples" / "host" / "render.py"
TARGETS = ["glsl", "glsl_es", "opencl"]
# small, and a multiple of 8: the pyramid's three levels each halve an even size
SIZE = (160, 96)


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    """The built frame pack, and an environment in which `import shadergen` fails."""
    root = tmp_path_factory.mktemp("host")
    subprocess.run([sys.executable, "-m", "shadergen", "build", str(ROOT / "examples" /
                    "frame.sg"), "-o", str(root / "pack"), "-q"], check=True, cwd=ROOT)
    block = root / "block" / "shadergen"
    block.mkdir(parents=True)
    (block / "__init__.py").write_text(
        "raise ImportError('the host must not import shadergen')\n")
    env = {**os.environ, "PYTHONPATH": str(root / "block")}
    probe = subprocess.run([sys.executable, "-c", "import shadergen"], env=env, cwd=root,
                           capture_output=True, text=True)
    assert probe.returncode != 0 and "must not import shadergen" in probe.stderr
    return {"root": root, "pack": root / "pack", "env": env}


def host(work, pack, out, *args, size=SIZE):
    """Run the host in a fresh process from the tmp folder, shadergen unimportable."""
    return subprocess.run([sys.executable, str(HOST), str(pack), "--out", str(out),
                           "--size", f"{size[0]}x{size[1]}", *args], cwd=work["root"],
                          env=work["env"], capture_output=True, text=True, timeout=600)


def runner_or_skip(pack, target):
    entries = fv._entries(pack)
    name = next(e for k, e in entries.items() if k[2] == target).variant.target.runner
    try:
        return get_runner(name)
    except BackendUnavailable as err:
        pytest.skip(f"{target}: {err}")


def chain_bounds(pack, frame: dict, entries: dict, stored: dict, chain_stored: dict) -> dict:
    """Per resource: frame validation's chain bound with shadergen's chain in the place of
    the reference, tol(pass) + gain(pass) * (the largest difference between what the host
    and shadergen's chain stored in the pass's inputs). tol allows two runs of one pass
    their rounding; the gain term carries a stored difference down the chain (a value 1e-7
    apart can round to the next unorm8 code). Externals are the same bits: 0."""
    cat, errors, out = techniques(), fv.input_errors(frame, stored, chain_stored), {}
    for p in frame["passes"]:
        t = cat[p["technique"]]
        e = next(e for k, e in entries.items() if k[:2] == (p["material"], p["slot"]))
        tol = _tolerance(t.tolerance.max_abs, pack.error_budget)
        for r in p["writes"].values():
            out[r] = tol + t.tolerance.gain(param_values(e.variant)) * errors[p["id"]]
    return out


def stored_by_host(frame: dict, ext: dict, dump: Path) -> dict:
    """What the host stored: its externals and every resource it wrote, quantized to the
    resource's format (as the host keeps it)."""
    formats = {r["name"]: r["format"] for r in frame["resources"]}
    with np.load(dump) as f:
        return {**ext, **{k: quantize(f[k], formats[k]) for k in f.files}}


@pytest.fixture(scope="module")
def baseline(work):
    """Per target: the host's frame at SIZE (exact filtering, as frame validation runs it)
    and shadergen's chain on the externals the host used, with the bounds between them."""
    pack, done = load_pack(work["pack"]), {}

    def get(target):
        if target in done:
            return done[target]
        runner = runner_or_skip(pack, target)
        out, root = work["root"] / f"out-{target}", work["root"]
        r = host(work, work["pack"], out, "--target", target, "--raw", "--exact-filtering",
                 "--dump-externals", str(root / f"ext-{target}.npz"),
                 "--dump-resources", str(root / f"res-{target}.npz"))
        assert r.returncode == 0, r.stderr
        with np.load(root / f"ext-{target}.npz") as f:
            ext = {k: f[k] for k in f.files}
        frame, entries = pack.frame, fv._entries(pack)
        chain, chain_stored = fv.run_chain(frame, entries, target, ext, SIZE, runner)
        stored = stored_by_host(frame, ext, root / f"res-{target}.npz")
        done[target] = {"out": out, "dump": root / f"ext-{target}.npz", "ext": ext,
                        "chain": chain, "stdout": r.stdout,
                        "bounds": chain_bounds(pack, frame, entries, stored, chain_stored)}
        return done[target]
    return get


def outputs(pack_dir: Path) -> dict[str, str]:
    m = json.loads((pack_dir / "manifest.json").read_text())
    return {o["name"]: o["resource"] for o in m["frame"]["outputs"]}


@pytest.mark.slow          # the whole frame per target: 12-30 s each on a 2-core run
@pytest.mark.parametrize("target", TARGETS)
def test_host_renders_what_the_chain_computes(work, baseline, target):
    b = baseline(target)
    assert re.search(r"render: [\d.]+ ms per frame", b["stdout"]) and "device: " in b["stdout"]
    # the externals are the host's procedural ones: deterministic, the same on every target
    assert b["ext"].keys() == {r["name"] for r in json.loads(
        (work["pack"] / "manifest.json").read_text())["frame"]["resources"] if r["external"]}
    if target != "glsl":
        try:
            first = baseline("glsl")["ext"]
        except pytest.skip.Exception:        # no GL here: nothing to compare with
            first = b["ext"]
        assert all(np.array_equal(b["ext"][k], first[k]) for k in first)
    for name, res in outputs(work["pack"]).items():
        got = np.load(b["out"] / f"{name}.npy")
        assert np.isfinite(got).all(), name
        # The host and shadergen's chain ran the same programs (SG_EXACT_FILTERING) on the
        # same device, so they differ by float rounding (a unorm8 / half texture read where
        # the runner reads float32 holding the same values; measured <= 2.4e-7), within the
        # bound (chain_bounds: >= the technique's tolerance, >= 4e-6 here); a wiring error
        # moves outputs by the size of the images' values (the planted tests below).
        # Not against the float64 reference: the externals are no physical scene, and on
        # smooth non-integer object ids semi_bilateral_upscale's program (ids within 0.5 are
        # one object) and its reference (ids equal) disagree, shadergen's own chain as much
        # as the host (0.06 at this size).
        bound = b["bounds"][res]
        same = compare(got, b["chain"][res], bound)
        assert same.ok, f"{target} {name}: host vs chain {same.max_abs:.3g} > {bound:.3g}"


def read_png(path: Path) -> np.ndarray:
    """Decode an 8-bit RGB PNG whose rows use filter 0 (None) or 1 (Sub): the host's."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, w = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        assert zlib.crc32(kind + body) & 0xFFFFFFFF == struct.unpack(
            ">I", data[pos + 8 + n:pos + 12 + n])[0]
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
            assert (depth, colour) == (8, 2)
        idat += body if kind == b"IDAT" else b""
        pos += 12 + n
    rows = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, 1 + 3 * w)
    assert set(rows[:, 0].tolist()) <= {0, 1}
    px = rows[:, 1:].reshape(h, w, 3)
    undone = (np.cumsum(px, axis=1, dtype=np.int64) % 256).astype(np.uint8)
    return np.where((rows[:, 0] == 1)[:, None, None], undone, px)


def test_host_png_is_the_documented_mapping(work, baseline):
    """PNG = round(255 * sRGB(clamp(rgb, 0, 1))), top row first, from the raw values."""
    b = baseline("glsl")
    for name in outputs(work["pack"]):
        raw = np.load(b["out"] / f"{name}.npy")[..., :3].astype(np.float64)
        c = np.clip(raw, 0, 1)
        want = np.round(255 * np.where(c <= 0.0031308, 12.92 * c,
                                       1.055 * c ** (1 / 2.4) - 0.055))[::-1]
        assert np.array_equal(read_png(b["out"] / f"{name}.png"), want.astype(np.uint8)), name


def planted(work, name: str, edit) -> Path:
    """A copy of the pack whose manifest `edit` changed."""
    dest = work["root"] / name
    if dest.exists():
        shutil.rmtree(dest)
    shutil.copytree(work["pack"], dest)
    m = json.loads((dest / "manifest.json").read_text())
    edit(m)
    (dest / "manifest.json").write_text(json.dumps(m, indent=2))
    return dest


def variant(m: dict, target: str, use: str) -> dict:
    """The manifest entry of a use, `material/slot` (files are named by program)."""
    material, slot = use.split("/")
    return next(v for v in m["variants"] if v["target"] == target and
                (v["material"], v["slot"]) == (material, slot))


def mismatched(work, b, pack: Path, target: str) -> dict[str, float]:
    """Render `pack` on the baseline's externals; the outputs over their chain bound."""
    out = pack.parent / f"{pack.name}-out"
    r = host(work, pack, out, "--target", target, "--raw", "--exact-filtering",
             "--externals", str(b["dump"]))
    assert r.returncode == 0, r.stderr
    over = {}
    for name, res in outputs(work["pack"]).items():
        m = compare(np.load(out / f"{name}.npy"), b["chain"][res], b["bounds"][res])
        if not m.ok:
            over[name] = m.max_abs
    return over


def test_wrong_pyramid_level_is_detected(work, baseline):
    """frosted.transparency's level1 reads level 2 (a quarter-size image where a half-size
    one belongs): the host renders it, and its frosted output no longer matches."""
    b = baseline("glsl")

    def edit(m):
        p = next(p for p in m["frame"]["passes"] if p["id"] == "frosted.transparency")
        p["reads"]["level1"] = "scene.pyramid[2].level"
    over = mismatched(work, b, planted(work, "wrong-level", edit), "glsl")
    assert set(over) == {"frosted"}, over


def test_swapped_texture_unit_is_detected(work, baseline):
    """The interface's units of the glass pass's backbuffer and level1 swapped: the host
    binds by the manifest, the source declares layout(binding), the glass output differs."""
    b = baseline("glsl")

    def edit(m):
        tex = {t["name"]: t for t in variant(m, "glsl", "window/transparency")
               ["interface"]["textures"]}
        tex["backbuffer"]["unit"], tex["level1"]["unit"] = \
            tex["level1"]["unit"], tex["backbuffer"]["unit"]
    over = mismatched(work, b, planted(work, "swapped-unit", edit), "glsl")
    assert set(over) == {"glass"}, over


@pytest.mark.parametrize("target", TARGETS)
def test_missing_binding_is_a_clear_error(work, target):
    """A texture binding removed from a variant's interface: exit 2 naming the pass, the
    input and the file, before any device is touched (no traceback)."""
    def edit(m):
        it = variant(m, target, "frosted/transparency")["interface"]
        it["textures"] = [t for t in it["textures"] if t["name"] != "level2"]
    pack = planted(work, f"no-binding-{target}", edit)
    file = variant(json.loads((pack / "manifest.json").read_text()), target,
                   "frosted/transparency")["file"]
    r = host(work, pack, work["root"] / "unused", "--target", target)
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr
    assert "frosted.transparency" in r.stderr and "'level2'" in r.stderr and file in r.stderr


def test_malformed_packs_are_messages(work):
    """No manifest, no frame, a wrong --externals file: exit 2 with a message."""
    r = host(work, work["root"], work["root"] / "unused")
    assert r.returncode == 2 and "cannot read" in r.stderr and "Traceback" not in r.stderr
    nof = planted(work, "no-frame", lambda m: m.pop("frame"))
    r = host(work, nof, work["root"] / "unused")
    assert r.returncode == 2 and "no frame" in r.stderr and "Traceback" not in r.stderr
    bad = work["root"] / "bad.npz"
    np.savez(bad, scene_normal=np.zeros((2, 2, 4), np.float32))
    r = host(work, work["pack"], work["root"] / "unused", "--externals", str(bad))
    assert r.returncode == 2 and "--externals" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.slow
@pytest.mark.parametrize("target", TARGETS)
def test_host_at_1280x720(work, target, tmp_path):
    """The full-size frame on each available target (the hardware filter form an engine
    ships): every output written, finite, at 1280x720 (a fixed-size resource at its own
    size: the 512x512 reflection); the time is printed."""
    runner_or_skip(load_pack(work["pack"]), target)
    r = host(work, work["pack"], tmp_path, "--target", target, "--raw",
             "--sheet", str(tmp_path / "sheet.png"), size=(1280, 720))
    assert r.returncode == 0, r.stderr
    print(r.stdout)
    assert re.search(r"render: [\d.]+ ms per frame", r.stdout)
    m = json.loads((work["pack"] / "manifest.json").read_text())
    fixed = {r["name"]: r["size"] for r in m["frame"]["resources"] if "size" in r}
    for name, res in outputs(work["pack"]).items():
        w, h = fixed.get(res, (1280, 720))
        a = np.load(tmp_path / f"{name}.npy")
        assert a.shape == (h, w, 4) and np.isfinite(a).all(), name
        assert read_png(tmp_path / f"{name}.png").shape == (h, w, 3)
