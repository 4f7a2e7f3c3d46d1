#!/usr/bin/python3
"""Merges N copies of the full Stanford dragon (N = 1, 4, 16, 64, 256, ...: a square) into
ONE world-space binary PLY, every triangle unique (N × 871,414 triangles), and writes a
scene that renders it: the dragons stand on a √N × √N grid 0.25 apart, the k-th turned by
23·k degrees about y (for N = 16 exactly the instances of scenes/dragons.xml), framed,
lit and floored as scenes/dragons.xml scaled by √N / 4. For crossval and the scaling
benchmark on single very large meshes (BENCHMARKS.md).

Usage: scripts/merge-dragons.py OUT_DIR [N]   (default N = 16; writes dragonsN.{ply,xml})
Needs numpy: Debian python3-numpy, hence the shebang /usr/bin/python3 (Debian's Python)."""
import gzip, math, re, sys
from pathlib import Path

import numpy as np

root = Path(__file__).resolve().parent.parent / "scenes"
out = Path(sys.argv[1])
n = int(sys.argv[2]) if len(sys.argv) > 2 else 16
side = math.isqrt(n)
assert side * side == n and n > 0, "N must be a square: 1, 4, 16, 64, 256, ..."
out.mkdir(parents=True, exist_ok=True)

with gzip.open(root / "assets/dragon_vrip.ply.gz", "rt") as f:
    header = []
    while (line := f.readline().strip()) != "end_header":
        header.append(line.split())
    nv = next(int(h[2]) for h in header if h[:2] == ["element", "vertex"])
    nf = next(int(h[2]) for h in header if h[:2] == ["element", "face"])
    body = f.read().split("\n")
verts = np.array([l.split()[:3] for l in body[:nv]], dtype=np.float64)
faces = np.array([l.split()[1:4] for l in body[nv : nv + nf]], dtype=np.int64)

face_rec = np.dtype([("n", "u1"), ("i", "<i4", (3,))])
with open(out / f"dragons{n}.ply", "wb") as f:
    f.write(f"ply\nformat binary_little_endian 1.0\nelement vertex {nv * n}\n"
            "property float x\nproperty float y\nproperty float z\n"
            f"element face {nf * n}\nproperty list uchar int vertex_indices\nend_header\n".encode())
    for k in range(n):
        i, j = divmod(k, side)
        tx, tz = 0.25 * i - 0.125 * (side - 1), 0.25 * j - 0.125 * (side - 1)
        c, s = math.cos(math.radians(23 * k)), math.sin(math.radians(23 * k))
        x, y, z = verts[:, 0], verts[:, 1], verts[:, 2]
        world = np.stack([c * x + s * z + tx, y, -s * x + c * z + tz], axis=1)
        f.write(world.astype("<f4").tobytes())
    for k in range(n):
        rec = np.empty(nf, dtype=face_rec)
        rec["n"] = 3
        rec["i"] = faces + k * nv
        f.write(rec.tobytes())

# The scene: scenes/dragons.xml's camera, lights and floor scaled by side / 4 (the lights'
# intensities by its square, so the grid is lit as brightly), its groups replaced by the mesh.
scale = side / 4
text = (root / "dragons.xml").read_text()
text = text[: text.index('  <surface type="Group">')] + text[text.index("  <light") :]
def scaled(tag, factor):
    global text
    def repl(m):
        return f"<{tag}>" + " ".join("%g" % (float(v) * factor) for v in m.group(1).split()) + f"</{tag}>"
    text = re.sub(f"<{tag}>(.*?)</{tag}>", repl, text)
scaled("viewPoint", scale)
scaled("position", scale)
scaled("intensity", scale * scale)
half = 2 * scale
text = text.replace("<minPt>-2 0.0 -2</minPt><maxPt>2 0.0527 2</maxPt>",
                    f"<minPt>{-half:g} 0.0 {-half:g}</minPt><maxPt>{half:g} 0.0527 {half:g}</maxPt>")
text = text.replace("  <light", f'  <surface type="Mesh"><shader ref="jade"/><data>dragons{n}.ply</data></surface>\n  <light', 1)
text = re.sub(r"<!--.*?-->", f"<!-- {n} dragons merged into one mesh by scripts/merge-dragons.py -->", text, count=1, flags=re.S)
(out / f"dragons{n}.xml").write_text(text)
print(f"{out}/dragons{n}.xml: {nf * n} triangles")
