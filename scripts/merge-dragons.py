#!/usr/bin/env python3
"""Merges the sixteen dragon instances of scenes/dragons.xml into one world-space binary
PLY (13.9M triangles) and writes a scene that renders it, for crossval runs on a single
very large mesh (BENCHMARKS.md). Usage: scripts/merge-dragons.py OUT_DIR"""
import gzip, math, struct, sys, xml.etree.ElementTree as ET
from pathlib import Path

root = Path(__file__).resolve().parent.parent / "scenes"
out = Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)
scene = ET.parse(root / "dragons.xml").getroot()
placements = []  # (y rotation in degrees, translation): each group rotates, then translates
for g in scene.iter("surface"):
    if g.get("type") == "Group":
        rx, ry, rz = map(float, g.find("rotate").text.split())
        assert rx == 0 and rz == 0, "only rotations about y are expected"
        placements.append((ry, tuple(map(float, g.find("translate").text.split()))))

with gzip.open(root / "assets/dragon_vrip.ply.gz", "rt") as f:
    header = []
    while (line := f.readline().strip()) != "end_header":
        header.append(line.split())
    nv = next(int(h[2]) for h in header if h[:2] == ["element", "vertex"])
    nf = next(int(h[2]) for h in header if h[:2] == ["element", "face"])
    verts = [tuple(map(float, f.readline().split()[:3])) for _ in range(nv)]
    faces = [tuple(map(int, f.readline().split()[1:4])) for _ in range(nf)]

with open(out / "dragons16.ply", "wb") as f:
    f.write(f"ply\nformat binary_little_endian 1.0\nelement vertex {nv * len(placements)}\n"
            "property float x\nproperty float y\nproperty float z\n"
            f"element face {nf * len(placements)}\nproperty list uchar int vertex_indices\nend_header\n".encode())
    for ry, (tx, ty, tz) in placements:
        c, s = math.cos(math.radians(ry)), math.sin(math.radians(ry))
        f.write(b"".join(struct.pack("<3f", c * x + s * z + tx, y + ty, -s * x + c * z + tz) for x, y, z in verts))
    tri = struct.Struct("<B3i")
    for k in range(len(placements)):
        o = k * nv
        f.write(b"".join(tri.pack(3, a + o, b + o, c + o) for a, b, c in faces))

text = (root / "dragons.xml").read_text()
head = text[: text.index('  <surface type="Group">')]
(out / "dragons16.xml").write_text(
    head + '  <surface type="Mesh"><shader ref="jade"/><data>dragons16.ply</data></surface>\n'
    + text[text.index("  <light"):])
print(f"{out}/dragons16.xml: {nf * len(placements)} triangles")
