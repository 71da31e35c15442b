"""Geometry passes (issue #11, docs/geometry.md): meshes, the camera a pass is drawn with, and
the float64 reference's own rasterization into a visibility buffer.

A geometry pass is a vertex program (a technique with stage = "vert") over a mesh plus a
fragment program that writes the pass's render targets from the interpolated vertex outputs.
Validation never copies a rasterizer's rules into a backend:
- the vertex program is checked per vertex (transform feedback on GL, a kernel on OpenCL);
- the reference rasterizes the mesh once (this module: pixel centres, perspective-correct
  barycentrics, depth test "less") into a visibility buffer -- per pixel the three vertex
  indices and the barycentrics -- which every backend receives as an input, so every backend
  and the reference shade exactly the same samples (shadergen/geometry_validate.py);
- GL's own rasterized draw is compared too, leaving out pixels within 1 px of a silhouette.

Conventions (also in the manifest, docs/pack.md): a vertex buffer is an (H, W, 4) float32
array, vertex i = row i // W, column i % W; clip = model_view_proj @ (position, 1) with
column vectors, GL clip space (z in [-w, w]; shadergen/camera.py, docs/camera.md); window
x = (ndc.x + 1) / 2 * width, row 0 = window y 0 (GL's bottom row), depth = (ndc.z + 1) / 2.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import camera

# -- meshes ---------------------------------------------------------------------------------


def grid_mesh(w: int, h: int) -> np.ndarray:
    """Triangle indices (2 (w-1) (h-1), 3) of the w x h vertex grid in row order: per cell
    with corner i = y w + x, (i, i+1, i+w) and (i+1, i+w+1, i+w) -- counter-clockwise where
    the grid's x runs right and y up. The manifest's `grid` mesh generator (docs/pack.md)."""
    if w < 2 or h < 2:
        raise ValueError(f"a grid mesh needs at least 2 x 2 vertices, got {w} x {h}")
    y, x = np.mgrid[0:h - 1, 0:w - 1]
    i = (y * w + x).ravel()
    a = np.stack([i, i + 1, i + w], -1)
    b = np.stack([i + 1, i + w + 1, i + w], -1)
    return np.stack([a, b], 1).reshape(-1, 3).astype(np.int64)


MESHES = {"grid": grid_mesh}    # technique.toml [geometry] mesh -> generator of (w, h)


# -- the camera the validation draws with (shadergen/camera.py's convention) ---------------

# The water grid's frame (x, y on the still surface, z up) in the y-up world of the camera
# convention (docs/camera.md): pitched -90 deg about x, grid z -> world y, grid y -> world -z.
GRID_TO_WORLD = camera.model(pitch=-math.pi / 2.0)


@dataclass(frozen=True)
class View:
    """A pitched (looking down at the sea) and rolled camera over a mesh placed by `model`;
    model_view_proj is what the vertex program receives as sg_model_view_proj."""
    cam: camera.Camera = camera.Camera(eye=(-3.0, 8.0, 22.0), look_at=(0.0, -1.0, 1.0),
                                       up=(0.0, 1.0, 0.0), roll=0.25, fov_y=0.55, near=0.5,
                                       far=100.0)
    model: tuple = tuple(map(tuple, GRID_TO_WORLD))

    def model_view_proj(self, size: tuple[int, int]) -> np.ndarray:
        w, h = size
        return self.cam.view_projection(w / h, clip="gl") @ np.asarray(self.model)


# -- the reference's rasterization -----------------------------------------------------------


@dataclass
class Visibility:
    """Per pixel: the triangle drawn there (-1: none), its three vertex indices, the
    perspective-correct barycentrics (b0 + b1 + b2 = 1) and the window depth; and the
    window positions of the vertices and whether each triangle edge is a silhouette edge
    of the mesh (a boundary edge, or one between a front- and a back-facing triangle)."""
    tri: np.ndarray        # (H, W) int
    vertices: np.ndarray   # (H, W, 3) int (0 where tri < 0)
    bary: np.ndarray       # (H, W, 3) float64
    depth: np.ndarray      # (H, W) float64 (1 where tri < 0)
    window: np.ndarray | None = None          # (N, 3) window x, y, depth per vertex
    silhouette_edges: np.ndarray | None = None  # (T, 3) bool: edge k of triangle t, from
                                                # vertex k to vertex (k + 1) % 3

    @property
    def covered(self) -> np.ndarray:
        return self.tri >= 0

    def textures(self) -> dict[str, np.ndarray]:
        """The visibility buffer as the two RGBA inputs every backend's per-pixel form
        reads: sg_vis_index = (i0, i1, i2, triangle) (exact in float32 below 2^24
        vertices), sg_vis_bary = (b0, b1, b2, covered)."""
        cov = self.covered.astype(np.float64)
        idx = np.concatenate([self.vertices, self.tri[..., None]], -1).astype(np.float64)
        return {"sg_vis_index": np.where(cov[..., None] > 0, idx, 0.0).astype(np.float32),
                "sg_vis_bary": np.concatenate([self.bary, cov[..., None]], -1)
                .astype(np.float32)}


def clip_positions(position: np.ndarray, view_proj: np.ndarray) -> np.ndarray:
    """(N, 4) clip coordinates of world positions (..., >= 3) in vertex order."""
    p = np.asarray(position, np.float64).reshape(-1, position.shape[-1])[:, :3]
    return np.concatenate([p, np.ones((len(p), 1))], 1) @ np.asarray(view_proj).T


def rasterize(clip: np.ndarray, tris: np.ndarray, size: tuple[int, int]) -> Visibility:
    """Rasterize triangles at pixel centres with a "less" depth test, in float64. Both
    faces are drawn (the pass's cull is "none"). Triangles are not clipped: every vertex
    must lie in front of the camera (w > 0), else ValueError. A sample exactly on an edge
    shared by two triangles goes to either: both interpolate the same attributes there."""
    w_px, h_px = size
    clip = np.asarray(clip, np.float64)
    if np.any(clip[:, 3] <= 0.0):
        raise ValueError("the reference rasterizer does not clip: a vertex lies behind the "
                         "camera (w <= 0); move the camera or the mesh")
    ndc = clip[:, :3] / clip[:, 3:]
    win = np.stack([(ndc[:, 0] + 1.0) * 0.5 * w_px, (ndc[:, 1] + 1.0) * 0.5 * h_px,
                    (ndc[:, 2] + 1.0) * 0.5], -1)
    inv_w = 1.0 / clip[:, 3]
    tri_id = np.full((h_px, w_px), -1, np.int64)
    depth = np.ones((h_px, w_px))
    verts = np.zeros((h_px, w_px, 3), np.int64)
    bary = np.zeros((h_px, w_px, 3))
    for t, (i0, i1, i2) in enumerate(tris):
        a, b, c = win[i0], win[i1], win[i2]
        area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        if area == 0.0:
            continue
        x0 = max(int(np.floor(min(a[0], b[0], c[0]) - 0.5)), 0)
        x1 = min(int(np.ceil(max(a[0], b[0], c[0]) - 0.5)), w_px - 1)
        y0 = max(int(np.floor(min(a[1], b[1], c[1]) - 0.5)), 0)
        y1 = min(int(np.ceil(max(a[1], b[1], c[1]) - 0.5)), h_px - 1)
        if x0 > x1 or y0 > y1:
            continue
        py, px = np.mgrid[y0:y1 + 1, x0:x1 + 1] + 0.5
        # screen-space barycentrics from the edge functions, sign-normalized by the area
        l0 = ((b[0] - px) * (c[1] - py) - (b[1] - py) * (c[0] - px)) / area
        l1 = ((c[0] - px) * (a[1] - py) - (c[1] - py) * (a[0] - px)) / area
        l2 = 1.0 - l0 - l1
        inside = (l0 >= 0.0) & (l1 >= 0.0) & (l2 >= 0.0)
        z = l0 * a[2] + l1 * b[2] + l2 * c[2]
        win_depth = depth[y0:y1 + 1, x0:x1 + 1]
        take = inside & (z < win_depth) & (z >= 0.0) & (z <= 1.0)
        if not take.any():
            continue
        # perspective-correct: weights l_i / w_i, renormalized (GL 4.5 s14.6.1, eq. 14.9)
        q = np.stack([l0 * inv_w[i0], l1 * inv_w[i1], l2 * inv_w[i2]], -1)
        q /= q.sum(-1, keepdims=True)
        sl = (slice(y0, y1 + 1), slice(x0, x1 + 1))
        win_depth[take] = z[take]
        tri_id[sl][take] = t
        verts[sl][take] = (i0, i1, i2)
        bary[sl][take] = q[take]
    return Visibility(tri_id, verts, bary, depth, win, _silhouette_edges(win, tris))


def _silhouette_edges(win: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """(T, 3) whether edge k of triangle t is a silhouette edge seen from the camera: the
    mesh's boundary, or an edge whose two triangles face opposite ways on screen."""
    a, b, c = win[tris[:, 0], :2], win[tris[:, 1], :2], win[tris[:, 2], :2]
    facing = np.sign((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) -
                     (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))
    edges = np.stack([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]], 1)   # (T, 3, 2)
    key = np.sort(edges, -1)
    n = int(tris.max()) + 1
    flat = (key[..., 0] * n + key[..., 1]).ravel()
    order = np.argsort(flat, kind="stable")
    uniq, start, count = np.unique(flat[order], return_index=True, return_counts=True)
    owner = np.repeat(np.arange(len(tris)), 3)[order]
    out = np.zeros(flat.shape, bool)
    for s0, k in zip(start, count):
        faces = owner[s0:s0 + k]
        if k == 1 or len(set(facing[faces].tolist())) > 1:
            out[order[s0:s0 + k]] = True
    return out.reshape(-1, 3)


def interpolate(vis: Visibility, per_vertex: np.ndarray) -> np.ndarray:
    """A per-vertex array ((H, W, C) vertex buffer or (N, C)) at every pixel's samples,
    0 where nothing is drawn."""
    flat = np.asarray(per_vertex, np.float64).reshape(-1, per_vertex.shape[-1])
    out = np.einsum("hwk,hwkc->hwc", vis.bary, flat[vis.vertices])
    return np.where(vis.covered[..., None], out, 0.0)


def _edge_keys(tris: np.ndarray) -> np.ndarray:
    """Sorted keys a * n + b of the mesh's edges, both directions, and each vertex to itself."""
    n = int(tris.max()) + 1
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    e = np.concatenate([e, e[:, ::-1], np.repeat(np.arange(n)[:, None], 2, 1)])
    return np.unique(e[:, 0] * n + e[:, 1]), n


def near(va: np.ndarray, vb: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Whether two triangles (their vertex indices, (..., 3) each) lie on one continuous
    patch of the mesh: a vertex of one is a vertex of the other or joined to one by an edge."""
    keys, n = _edge_keys(tris)
    pairs = va[..., :, None] * n + vb[..., None, :]
    return np.isin(pairs, keys).any((-1, -2))


def silhouette(vis: Visibility, tris: np.ndarray) -> np.ndarray:
    """Pixels within 1 px (8-neighbourhood) of a silhouette: of a pixel with a different
    coverage, or drawn with a triangle not near this pixel's on the mesh (`near`: an
    occlusion edge, no continuous surface between the two samples), or whose centre lies
    within 1.5 px of a silhouette edge (`Visibility.silhouette_edges`) of a triangle drawn
    at it or next to it. GL's rasterization may put either side's surface there, so the
    raster comparison leaves them out. Neighbours on near triangles away from silhouette
    edges are one surface: its values move continuously."""
    h, w = vis.tri.shape
    pad_t = np.pad(vis.tri, 1, constant_values=-1)
    pad_v = np.pad(vis.vertices, ((1, 1), (1, 1), (0, 0)))
    cov = vis.tri >= 0
    out = np.zeros((h, w), bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dx == dy == 0:
                continue
            nt = pad_t[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
            nv = pad_v[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
            ncov = nt >= 0
            both = cov & ncov & (nt != vis.tri)
            apart = np.zeros((h, w), bool)
            if both.any():
                apart[both] = ~near(vis.vertices[both], nv[both], tris)
            out |= (cov != ncov) | apart
    if vis.silhouette_edges is not None:
        out |= _near_silhouette_edges(vis, tris, 1.5)
    return out


def _near_silhouette_edges(vis: Visibility, tris, radius: float) -> np.ndarray:
    """Pixels whose centre lies within `radius` px of a silhouette edge not hidden there:
    the edge's depth at its point nearest the centre is not behind the surface the pixel
    shows. A fold seen edge-on may cover a sample in float64 and miss it in float32 (or the
    reverse), showing the surface behind, which the visibility buffer never sees."""
    h, w = vis.tri.shape
    out = np.zeros((h, w), bool)
    t, k = np.nonzero(vis.silhouette_edges)
    ends = np.stack([tris[t, k], tris[t, (k + 1) % 3]], -1)
    for i0, i1 in np.unique(np.sort(ends, -1), axis=0):
        a, b = vis.window[i0], vis.window[i1]
        x0 = max(int(np.floor(min(a[0], b[0]) - radius)), 0)
        x1 = min(int(np.ceil(max(a[0], b[0]) + radius)), w - 1)
        y0 = max(int(np.floor(min(a[1], b[1]) - radius)), 0)
        y1 = min(int(np.ceil(max(a[1], b[1]) + radius)), h - 1)
        if x0 > x1 or y0 > y1:
            continue
        py, px = np.mgrid[y0:y1 + 1, x0:x1 + 1] + 0.5
        d = b[:2] - a[:2]
        f = np.clip(((px - a[0]) * d[0] + (py - a[1]) * d[1]) / max(d @ d, 1e-300), 0.0, 1.0)
        dist = np.hypot(px - (a[0] + f * d[0]), py - (a[1] + f * d[1]))
        z = a[2] + f * (b[2] - a[2])
        seen = z <= vis.depth[y0:y1 + 1, x0:x1 + 1] + 1e-7
        out[y0:y1 + 1, x0:x1 + 1] |= (dist <= radius) & seen
    return out
    ys, xs = np.nonzero(ok)
    t = nt[ok]
    p = np.stack([xs + 0.5, ys + 0.5], -1)
    for k in range(3):
        sil = vis.silhouette_edges[t, k]
        if not sil.any():
            continue
        a = vis.window[tris[t[sil], k], :2]
        b = vis.window[tris[t[sil], (k + 1) % 3], :2]
        q = p[sil]
        d = b - a
        f = np.clip(np.sum((q - a) * d, -1) / np.maximum(np.sum(d * d, -1), 1e-300), 0.0, 1.0)
        dist = np.linalg.norm(q - (a + f[:, None] * d), axis=-1)
        hit = dist <= radius
        out[ys[sil][hit], xs[sil][hit]] = True
    return out


# -- the per-pixel stage's two forms -----------------------------------------------------------


def visibility_prefix(varyings: list[str]) -> str:
    """The dialect that starts every backend's visibility-buffer form of a fragment program:
    the three vertices' outputs fetched from the vertex pass's buffers (textures sg_vtx_<o>
    in the vertex buffer's (H, W) shape) and weighted by the reference's barycentrics into
    sg_in_<o>, the values a rasterizer would interpolate; nothing is written where the
    buffer shows no triangle (outputs stay 0, as a cleared target)."""
    lines = ["vec4 sg_vi = fetch(sg_vis_index, sg_pixel);",
             "vec4 sg_vb = fetch(sg_vis_bary, sg_pixel);",
             "if (sg_vb.w == 0.0) SG_KILL;",
             f"int sg_vw = texture_size(sg_vtx_{varyings[0]}).x;"]
    for k, c in enumerate("xyz"):
        lines.append(f"ivec2 sg_c{k} = ivec2(imod(int(sg_vi.{c}), sg_vw), "
                     f"idiv(int(sg_vi.{c}), sg_vw));")
    for o in varyings:
        lines.append(f"vec4 sg_in_{o} = sg_vb.x * fetch(sg_vtx_{o}, sg_c0) + "
                     f"sg_vb.y * fetch(sg_vtx_{o}, sg_c1) + sg_vb.z * fetch(sg_vtx_{o}, sg_c2);")
    return "\n".join(lines) + "\n"


def visibility_textures(varyings: list[str]) -> list[str]:
    """The inputs of the visibility form, in binding order."""
    return ["sg_vis_index", "sg_vis_bary"] + [f"sg_vtx_{o}" for o in varyings]
