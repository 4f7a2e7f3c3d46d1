#!/usr/bin/env python3
"""Regenerates the small demo assets in scenes/data/ (standard library only):

- sky.pfm     a 3x4 cubemap cross (face 64 px, spec section 8) of a procedural sky: a
              blue gradient, a pale horizon, a dusky ground and an HDR sun;
- checker.png a 64x64 grey checker texture (8x8 squares);
- tiles.png   an 8x8 colour tile pattern, small enough that magnification shows the
              texture filter (nearest: sharp texels; bilinear: smooth blends);
- floor.obj   a 40x40 floor quad at y = -1 whose texture coordinates repeat 10 times.
"""
import math
import pathlib
import struct
import zlib

OUT = pathlib.Path(__file__).resolve().parent.parent / "scenes" / "data"
FACE = 64
SUN = (0.45, 0.55, -0.70)


def normalize(v):
    n = math.sqrt(sum(c * c for c in v))
    return tuple(c / n for c in v)


def sky(d):
    """Radiance seen in unit direction d."""
    x, y, z = d
    if y < 0:
        t = min(1.0, -y * 4)
        ground = (0.18, 0.15, 0.12)
        horizon = (0.55, 0.55, 0.55)
        c = tuple(h + (g - h) * t for h, g in zip(horizon, ground))
    else:
        t = y ** 0.6
        c = (0.75 - 0.55 * t, 0.82 - 0.45 * t, 0.95 - 0.15 * t)
    s = normalize(SUN)
    cos = x * s[0] + y * s[1] + z * s[2]
    if cos > 0.9990:
        return (60.0, 55.0, 45.0)
    glow = max(0.0, cos) ** 200 * 3
    return (c[0] + glow, c[1] + glow * 0.9, c[2] + glow * 0.7)


# Face -> (column, row in file order, direction from face coordinates u, v in [-1, 1]).
FACES = {
    "+X": (2, 2, lambda u, v: (1, v, u)),
    "-X": (0, 2, lambda u, v: (-1, v, -u)),
    "+Y": (1, 3, lambda u, v: (u, 1, v)),
    "-Y": (1, 1, lambda u, v: (u, -1, -v)),
    "+Z": (1, 0, lambda u, v: (u, -v, 1)),
    "-Z": (1, 2, lambda u, v: (u, v, -1)),
}


def write_sky():
    w, h = 3 * FACE, 4 * FACE
    data = [0.0] * (w * h * 3)
    for col, row, direction in FACES.values():
        for iv in range(FACE):
            for iu in range(FACE):
                u = (iu + 0.5) / FACE * 2 - 1
                v = (iv + 0.5) / FACE * 2 - 1
                c = sky(normalize(direction(u, v)))
                k = 3 * ((iu + FACE * col) + w * (iv + FACE * row))
                data[k:k + 3] = c
    header = f"PF\n{w} {h}\n-1.0\n".encode()
    (OUT / "sky.pfm").write_bytes(header + struct.pack(f"<{len(data)}f", *data))


def write_png(name, size, colour):
    """An 8-bit RGB PNG of size x size pixels; colour(x, y) gives each (r, g, b)."""
    rows = [bytes([0]) + b"".join(bytes(colour(x, y)) for x in range(size)) for y in range(size)]
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", size, size, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(b"".join(rows), 9)) + chunk(b"IEND", b"")
    (OUT / name).write_bytes(png)


def write_checker():
    def grey(x, y):
        v = 200 if (x // 8 + y // 8) % 2 == 0 else 70
        return (v, v, v)
    write_png("checker.png", 64, grey)


def write_tiles():
    palette = [(230, 80, 60), (250, 200, 60), (70, 160, 90), (60, 110, 200), (240, 240, 235)]
    write_png("tiles.png", 8, lambda x, y: palette[(x * 3 + y * 2 + (x * y) % 3) % len(palette)])


def write_floor():
    (OUT / "floor.obj").write_text(
        "# 40x40 floor at y = -1, texture repeated 10 times\n"
        "v -20 -1 20\nv 20 -1 20\nv 20 -1 -20\nv -20 -1 -20\n"
        "vt 0 0\nvt 10 0\nvt 10 10\nvt 0 10\nvn 0 1 0\n"
        "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
    )


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    write_sky()
    write_checker()
    write_tiles()
    write_floor()
