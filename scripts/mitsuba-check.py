#!/usr/bin/env python3
"""Renders scenes/cornell-path.xml's scene with Mitsuba 3 (two seeds) and compares it with
ray2's two renders in OUT (see scripts/mitsuba-check). Usage: mitsuba-check.py OUT SPP."""
import math
import os
import subprocess
import sys
import time

import mitsuba as mi
import numpy as np

mi.set_variant("scalar_rgb")
out, spp = os.path.abspath(sys.argv[1]), int(sys.argv[2])
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
T = mi.ScalarTransform4f

def obj_as_ply(obj, ply):
    """Writes the OBJ's polygons (fans, relative indices resolved, as ray2 reads them) as an
    ASCII PLY of triangles: Mitsuba's OBJ reader takes no relative indices."""
    vertices, triangles = [], []
    for line in open(obj):
        fields = line.split()
        if fields[:1] == ["v"]:
            vertices.append(fields[1:4])
        elif fields[:1] == ["f"]:
            ids = [int(f.split("/")[0]) for f in fields[1:]]
            ids = [i - 1 if i > 0 else len(vertices) + i for i in ids]
            triangles += [(ids[0], ids[k], ids[k + 1]) for k in range(1, len(ids) - 1)]
    with open(ply, "w") as f:
        f.write(f"ply\nformat ascii 1.0\nelement vertex {len(vertices)}\nproperty float x\nproperty float y\n"
                f"property float z\nelement face {len(triangles)}\nproperty list uchar int vertex_indices\nend_header\n")
        f.writelines(" ".join(v) + "\n" for v in vertices)
        f.writelines(f"3 {a} {b} {c}\n" for a, b, c in triangles)

walls = os.path.join(out, "cornell_box.ply")
obj_as_ply(os.path.join(root, "scenes/assets/cornell_box.obj"), walls)

HAIR = 1e-4 * (math.sqrt(278**2 + 547.9**2 + 279.5**2) + 65 + 52.5)

# The numbers of scenes/cornell-path.xml. ray2's camera: viewWidth/projDistance = 0.7, so
# the horizontal field of view is 2·atan(0.35). Its depth rule: rays to depth 12 (the camera
# ray is 1), each hit sampling the lights: paths of up to 13 segments, Mitsuba's max_depth.
scene = mi.load_dict({
    "type": "scene",
    "integrator": {"type": "path", "max_depth": 13},
    "sensor": {
        "type": "perspective",
        "fov_axis": "x",
        "fov": math.degrees(2 * math.atan(0.35)),
        "to_world": T().look_at(origin=[278, 273, -800], target=[278, 273, -799], up=[0, 1, 0]),
        "film": {"type": "hdrfilm", "width": 256, "height": 256, "rfilter": {"type": "box"},
                 "pixel_format": "rgb"},
        "sampler": {"type": "independent", "sample_count": spp},
    },
    "walls": {
        "type": "ply",
        "filename": walls,
        "face_normals": True,
        "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.75, 0.72, 0.68]}},
    },
    # The RectangleLight: 130 wide along x, 105 along z, at y = 547.9 (just below the
    # model's own light quad) facing down; one-sided, reflecting nothing (ray2's emitter
    # surface, which lies a hair, 10⁻⁴·(|centre| + 65 + 52.5), above the plane its samples
    # are drawn from: where the camera sees it, the hair moves its edges by a few hundredths
    # of a pixel).
    "light": {
        "type": "rectangle",
        "to_world": T().translate([278, 547.9 + HAIR, 279.5]) @ T().rotate([1, 0, 0], 90) @ T().scale([65, 52.5, 1]),
        "emitter": {"type": "area", "radiance": {"type": "rgb", "value": [17, 12, 4]}},
        "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0, 0, 0]}},
    },
})

def load(path):
    return np.array(mi.Bitmap(path).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float32), dtype=np.float64)

mitsuba, times = [], []
for seed in (1, 2):
    t0 = time.time()
    image = mi.render(scene, seed=seed, spp=spp)
    times.append(time.time() - t0)
    path = os.path.join(out, f"mitsuba-{seed}.exr")
    mi.util.write_bitmap(path, image, write_async=False)
    mitsuba.append(load(path))
ray2 = [load(os.path.join(out, f"ray2-{seed}.exr")) for seed in (1, 2)]
ray2_times = [float(open(os.path.join(out, f"ray2-{seed}.time")).read().split()[-1]) for seed in (1, 2)]

norm = math.sqrt(np.mean(((ray2[0] + ray2[1] + mitsuba[0] + mitsuba[1]) / 4) ** 2))
rel = lambda a, b: math.sqrt(np.mean((a - b) ** 2)) / norm
noise_r = rel(*ray2) / math.sqrt(2)      # σ of one ray2 render, relative
noise_m = rel(*mitsuba) / math.sqrt(2)   # σ of one Mitsuba render
between = rel((ray2[0] + ray2[1]) / 2, (mitsuba[0] + mitsuba[1]) / 2)
expected = math.sqrt(noise_r ** 2 / 2 + noise_m ** 2 / 2)
ratio = between / expected
mean_ratio = np.mean(ray2[0] + ray2[1]) / np.mean(mitsuba[0] + mitsuba[1])
t_r, t_m = min(ray2_times), min(times)
equal_time = (noise_r * math.sqrt(t_r)) / (noise_m * math.sqrt(t_m))
cpu = subprocess.run(["sh", "-c", "lscpu | sed -n 's/^Model name: *//p'"], capture_output=True, text=True).stdout.strip()
print(f"# {cpu}, {os.cpu_count()} cores; {spp} spp, 256x256, Mitsuba {mi.__version__} scalar_rgb")
print("| | ray2 PathTracer | Mitsuba 3 path |")
print("|---|---|---|")
print(f"| time per render (s, best of 2) | {t_r:.2f} | {t_m:.2f} |")
print(f"| noise of one render (relative RMSE, from its two seeds) | {noise_r:.5f} | {noise_m:.5f} |")
print(f"| equal-time noise, σ·√t (ray2 / Mitsuba) | {equal_time:.3f} | 1 |")
print(f"| image mean (ray2 / Mitsuba) | {mean_ratio:.5f} | 1 |")
print(f"| relative RMSE between the means of both, over its expected noise | {between:.5f} / {expected:.5f} = **{ratio:.3f}** (bound 1.5) | |")
sys.exit(0 if ratio <= 1.5 else 1)
