#!/usr/bin/env python3
"""Writes faces/heads/head.obj: a sample head for the 3D head mode.

    python3 tools/make_head.py > faces/heads/head.obj

A head about life size in metres (17 cm across, 23 cm high, 20 cm deep),
centred on the origin, facing +Z, +Y up: an ellipsoid with a narrower
jaw, a flatter face, a low brow ridge and a small nose, smooth enough to
project a drawn face onto (a mask's shape). Vertices and smooth normals
only: no texture coordinates, so toonface lays the face on it by its front
projection.
"""
import math

RINGS, SEGMENTS = 40, 64
RX, RY, RZ = 0.085, 0.115, 0.10


def bump(x, y, cx, cy, sx, sy):
    return math.exp(-(((x - cx) / sx) ** 2 + ((y - cy) / sy) ** 2))


def point(theta, phi):
    # theta from the top pole down, phi 0 at the front.
    ux, uy, uz = math.sin(theta) * math.sin(phi), math.cos(theta), math.sin(theta) * math.cos(phi)
    x, y, z = ux * RX, uy * RY, uz * RZ
    # The jaw narrows toward the chin.
    if y < 0:
        x *= 1.0 - 0.22 * (-y / RY) ** 1.5
    if z > 0:
        # A flatter face, a brow ridge and a nose, on the front only.
        front = uz ** 2
        z *= 1.0 - 0.10 * front
        z += 0.006 * bump(x, y, 0.0, 0.028, 0.05, 0.01) * front
        z += 0.016 * bump(x, y, 0.0, -0.005, 0.011, 0.022) * front
    return (x, y, z)


verts = []
for i in range(RINGS + 1):
    theta = math.pi * i / RINGS
    for j in range(SEGMENTS + 1):
        verts.append(point(theta, 2 * math.pi * j / SEGMENTS))
row = SEGMENTS + 1
faces = []
for i in range(RINGS):
    for j in range(SEGMENTS):
        a, b = i * row + j, (i + 1) * row + j
        # Counter-clockwise seen from outside.
        faces.append((a, b, a + 1))
        faces.append((a + 1, b, b + 1))

normals = [[0.0, 0.0, 0.0] for _ in verts]
for a, b, c in faces:
    pa, pb, pc = verts[a], verts[b], verts[c]
    u = [pb[k] - pa[k] for k in range(3)]
    v = [pc[k] - pa[k] for k in range(3)]
    n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    for i in (a, b, c):
        for k in range(3):
            normals[i][k] += n[k]
# The seam (phi 0 and 2 pi) and the poles are one point each: their
# normals are summed over all their copies.
groups = {}
for i, p in enumerate(verts):
    groups.setdefault(tuple(round(c, 7) for c in p), []).append(i)
for members in groups.values():
    total = [sum(normals[i][k] for i in members) for k in range(3)]
    for i in members:
        normals[i] = total

print("# toonface's sample head: written by tools/make_head.py (its source); metres, +Z front, +Y up")
for x, y, z in verts:
    print(f"v {x:.5f} {y:.5f} {z:.5f}")
for n in normals:
    length = math.sqrt(sum(c * c for c in n)) or 1.0
    print(f"vn {n[0] / length:.4f} {n[1] / length:.4f} {n[2] / length:.4f}")
for a, b, c in faces:
    if len({a, b, c}) == 3 and len({tuple(verts[a]), tuple(verts[b]), tuple(verts[c])}) == 3:
        print(f"f {a + 1}//{a + 1} {b + 1}//{b + 1} {c + 1}//{c + 1}")
