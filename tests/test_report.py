"""report.html + a PNG a case + report.json: a triage summary, a page with every image it names,
heatmaps that show tolerance, NaN and orientation the way the legend says."""
from __future__ import annotations

import json
import shutil
import struct
import subprocess
import zlib
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from shadergen.testing import EXAMPLES, require_runner, use_file
from shadergen.cli import main
from shadergen.report import NONFINITE_RGB, OVER_RGB, Display, heatmap, write_png

SKIN = str(EXAMPLES / "skin.sg")   # one material: small, fast cases


def read_png(path: Path) -> np.ndarray:
    """Decode the 8-bit RGB, filter-0 PNGs report.write_png makes."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, chunks = 8, {}
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        assert struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])[0] == zlib.crc32(kind + body)
        chunks[kind] = chunks.get(kind, b"") + body
        pos += 12 + n
    w, h, depth, ctype = struct.unpack(">IIBB", chunks[b"IHDR"][:10])
    assert (depth, ctype) == (8, 2)
    raw = np.frombuffer(zlib.decompress(chunks[b"IDAT"]), np.uint8).reshape(h, 1 + 3 * w)
    assert (raw[:, 0] == 0).all()
    return raw[:, 1:].reshape(h, w, 3)


class _Images(HTMLParser):
    def __init__(self):
        super().__init__()
        self.srcs = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.srcs.append(dict(attrs)["src"])


@pytest.fixture(scope="module")
def report_dir(tmp_path_factory):
    require_runner("glsl"), require_runner("opencl")
    d = tmp_path_factory.mktemp("report")
    r = CliRunner().invoke(main, ["validate", SKIN, "--size", "40x24", "--backend", "glsl",
                                  "--backend", "opencl", "--report", str(d)])
    assert r.exit_code == 0, r.output
    return d


def test_report_html_names_only_images_that_exist(report_dir):
    page = (report_dir / "report.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and "face.specular" in page
    p = _Images()
    p.feed(page)
    assert len(p.srcs) == 1                 # one combined image a case keeps the report light
    for src in p.srcs:
        img = read_png(report_dir / src)
        assert img.shape[2] == 3 and img.shape[0] >= 1


def test_each_output_has_reference_backends_and_heatmaps(report_dir):
    data = json.loads((report_dir / "report.json").read_text())
    images = data["cases"][0]["images"]
    imgs = images["tiles"]["specular"]
    assert set(imgs) == {"reference", "glsl", "opencl", "diff:glsl", "diff:opencl",
                         "diff:glsl~opencl"}
    sheet = read_png(report_dir / images["file"])
    for key, (x, y, w, h) in imgs.items():
        assert (w, h) == (40, 24)
        assert sheet[y:y + h, x:x + w].shape == (24, 40, 3)
    assert set(images["tiles"]["_inputs"]) == {"normal", "position", "specular_map"}
    assert len(list(report_dir.rglob("*.png"))) == len(data["cases"])
    assert "seconds" not in json.dumps(data)            # no timings: deterministic files


def test_report_files_are_deterministic(report_dir, tmp_path):
    again = tmp_path / "again"
    CliRunner().invoke(main, ["validate", SKIN, "--size", "40x24", "--backend", "glsl",
                              "--backend", "opencl", "--report", str(again)])
    files = sorted(p.relative_to(report_dir) for p in report_dir.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(again) for p in again.rglob("*") if p.is_file())
    for f in files:
        assert (report_dir / f).read_bytes() == (again / f).read_bytes(), f


def test_a_failing_report_is_still_written(tmp_path):
    require_runner("glsl"), require_runner("opencl")
    from shadergen.pack import write_pack
    from shadergen.dsl import check_file
    from shadergen.pack import build_pack
    from shadergen.plan import make_plan
    dest = write_pack(build_pack(make_plan(check_file(SKIN).scene(None))), tmp_path / "p")
    f = use_file(dest, "face/specular.cl")
    f.write_text(f.read_text().replace("0.028f", "0.05f"))
    r = CliRunner().invoke(main, ["validate", str(dest), "--backend", "glsl", "--backend",
                                  "opencl", "--size", "32x32", "--report", str(tmp_path / "r")])
    assert r.exit_code == 1
    page = (tmp_path / "r/report.html").read_text()
    assert 'class="fail">FAIL' in page
    data = json.loads((tmp_path / "r/report.json").read_text())
    images = data["cases"][0]["images"]
    x, y, w, h = images["tiles"]["specular"]["diff:opencl"]
    heat = read_png(tmp_path / "r" / images["file"])[y:y + h, x:x + w]
    assert (heat == OVER_RGB).all(-1).any()              # the failing pixels are red
    # the summary puts the failure first, its bar past the tolerance tick
    first = page.split("<th class=l>bench</th></tr>", 1)[1].split("</tr>", 1)[0]
    assert 'class="fail">FAIL' in first and "background:#c00" in first


def test_heatmap_scale_nan_and_orientation():
    ref = np.zeros((2, 3, 4))
    cand = ref.copy()
    cand[0, 0, 0] = 2e-5          # bottom-left pixel over a 1e-5 tolerance
    cand[1, 2, 1] = np.nan        # top-right pixel NaN
    cand[0, 2, 0] = 1e-5          # at the tolerance: the top of the scale, not red
    h = heatmap(cand, ref, 1e-5, 4)
    assert tuple(h[1, 0]) == OVER_RGB                    # row 0 is drawn at the bottom
    assert tuple(h[0, 2]) == NONFINITE_RGB
    assert tuple(h[1, 2]) == (250, 230, 40)
    assert tuple(h[1, 1]) == (0, 0, 0)


def test_display_maps_reference_and_backends_alike():
    ref = np.zeros((2, 2, 4))
    ref[..., 0] = [[0.0, 1.0], [2.0, 4.0]]
    show = Display(ref, 4)
    img = show(ref)
    assert img[1, 0, 0] == 0 and img[0, 1, 0] == 255    # bottom row first in the arrays
    c = ref.copy()
    c[0, 0, 0] = np.inf
    assert tuple(show(c)[1, 0]) == NONFINITE_RGB


def test_png_round_trip(tmp_path):
    rgb = np.random.default_rng(0).integers(0, 256, (5, 7, 3), dtype=np.uint8)
    write_png(tmp_path / "x.png", rgb)
    assert np.array_equal(read_png(tmp_path / "x.png"), rgb)


def test_report_opens_as_a_page_with_images_in_a_browser(report_dir, tmp_path):
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if not browser:
        pytest.skip("chromium is not installed: cannot render report.html headless")
    shot = tmp_path / "shot.png"
    subprocess.run([browser, "--headless", "--no-sandbox", "--disable-gpu",
                    f"--screenshot={shot}", "--window-size=1200,900",
                    (report_dir / "report.html").as_uri()],
                   capture_output=True, timeout=60)
    assert shot.is_file() and shot.stat().st_size > 10_000


def test_a_new_report_replaces_the_old_images(tmp_path):
    require_runner("glsl")
    stale = tmp_path / "img/007-old.case/x.png"     # an older report's per-output folders
    stale.parent.mkdir(parents=True)
    stale.write_bytes(b"old")
    r = CliRunner().invoke(main, ["validate", SKIN, "--size", "8x8", "--backend", "glsl",
                                  "--report", str(tmp_path)])
    assert r.exit_code == 0 and not stale.exists()
    assert (tmp_path / "report.html").is_file()


def test_the_summary_links_the_techniques_bench_plots(tmp_path):
    require_runner("glsl")
    plots = tmp_path / "docs/img/bench"
    plots.mkdir(parents=True)
    (plots / "skin_oily_blinn_phong.precision.png").write_bytes(b"png")
    (plots / "skin_oily_blinn_phong_x.taps.png").write_bytes(b"png")     # another technique
    out = CliRunner().invoke(main, ["validate", SKIN, "--size", "8x8", "--backend", "glsl",
                                    "--report", str(tmp_path / "r"), "--bench-plots",
                                    str(plots)])
    assert out.exit_code == 0, out.output
    page = (tmp_path / "r/report.html").read_text()
    row = page.split("<th class=l>bench</th></tr>", 1)[1].split("</tr>", 1)[0]
    assert 'href="../docs/img/bench/skin_oily_blinn_phong.precision.png"' in row
    assert "skin_oily_blinn_phong_x" not in row and "bar" in row
