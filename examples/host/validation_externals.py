#!/usr/bin/env python3
"""Write the external resources of a pack's frame as shadergen's validation generates them
(the G-buffers, back buffers and lights of `shadergen validate --frame`: a physical scene,
docs/validation.md "Inputs"), as an `--externals` file for examples/host/render.py.

    python examples/host/validation_externals.py PACK_DIR OUT.npz [--size WxH] [--seed N]

This one uses shadergen (the host itself does not): it is where the pictures of
docs/host.md come from.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from shadergen.frame_validate import external_inputs
from shadergen.pack import load_pack


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("pack", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--size", default="1280x720")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    w, h = (int(x) for x in args.size.lower().split("x"))
    pack = load_pack(args.pack)
    if pack.frame is None:
        ap.error(f"{args.pack} has no frame")
    ext = external_inputs(pack.frame, (w, h), args.seed)
    np.savez_compressed(args.out, **{k: np.asarray(v, np.float32) for k, v in ext.items()})
    print(f"wrote {args.out}: {len(ext)} external resources at {w}x{h}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
