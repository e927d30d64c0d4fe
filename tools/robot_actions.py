#!/usr/bin/env python3
"""Writes faces/robot.actions: the Editor's actions that turn the default
face into a robot. The face is made with the Editor (`toonface edit
--apply faces/robot.actions --save faces/robot.face`); this script only
spells out the head's outline, 72 `move-point` lines, which nobody should
type by hand.

Usage: tools/robot_actions.py > faces/robot.actions
"""
import math

def rounded_rect(n, half_w, bottom, top, r):
    """n points around a rounded rectangle, counter-clockwise from the right."""
    cx, cy = 0.0, (top + bottom) / 2
    half_h = (top - bottom) / 2
    pts = []
    for k in range(n):
        a = 2 * math.pi * k / n
        # A superellipse-like square: walk the angle, project onto the
        # rounded rectangle by clamping the circle of the corners.
        dx, dy = math.cos(a), math.sin(a)
        t = min(half_w / abs(dx) if dx else 1e9, half_h / abs(dy) if dy else 1e9)
        x, y = dx * t, dy * t
        # Pull the corners in to a radius r.
        ix, iy = half_w - r, half_h - r
        if abs(x) > ix and abs(y) > iy:
            ox, oy = math.copysign(ix, x), math.copysign(iy, y)
            vx, vy = dx, dy
            # Ray from the centre meets the corner circle around (ox, oy).
            b = -2 * (vx * ox + vy * oy)
            c = ox * ox + oy * oy - r * r
            s = (-b + math.sqrt(max(b * b - 4 * c, 0))) / 2
            x, y = vx * s, vy * s
        pts.append((round(cx + x, 1), round(cy + y, 1)))
    return pts

def circle(cx, cy, r, n=12):
    return [(round(cx + r * math.cos(2 * math.pi * k / n), 1), round(cy + r * math.sin(2 * math.pi * k / n), 1)) for k in range(n)]

def pts(ps):
    return " ".join(f"{x:g},{y:g}" for x, y in ps)

out = ["# A robot: the default face, re-drawn with the Editor's actions.",
       "# Written by tools/robot_actions.py; applied by",
       "#   toonface edit --apply faces/robot.actions --save faces/robot.face --export faces/robot.tfo",
       "rename Robot",
       "set-color head 9aa5b1"]
for i, (x, y) in enumerate(rounded_rect(72, 235, -290, 300, 80)):
    out.append(f"move-point head {i} {x:g},{y:g}")
out += [
    "# Eyes and mouth are dark screens; the pupils glow.",
    'set-color "eye right" 16202b',
    'set-color "eye left" 16202b',
    "set-color mouth 16202b",
    "pupils polygon",
    "pupil-size 1.15",
    "set-color pupil:right 5ce1ff",
    "# Side housings for the ears, LEDs for cheeks.",
    "set-color free:0 5b6673",
    "set-color free:2 5b6673",
    "set-color free:1 c9d1d9",
    "set-color free:3 c9d1d9",
    "set-color nose c9d1d9",
    "set-color free:5 ff9f1c90",
    "set-color free:6 ff9f1c90",
    'set-color "brow right" 2b313a',
    'set-color "brow left" 2b313a',
    'set-color "lash right" 6b7682',
    'set-color "lash left" 6b7682',
    "# A forehead plate with rivets, and an antenna.",
    f'new-free-polygon "forehead plate" 7f8a96 {pts([(-150, 205), (150, 205), (150, 250), (-150, 250)])}',
]
for k, x in enumerate([-132, 132], 1):
    out.append(f'new-free-polygon "rivet {k}" 4a5460 {pts(circle(x, 227.5, 7, 8))}')
out += [
    f'new-free-polygon antenna 5b6673 {pts([(-7, 296), (7, 296), (5, 355), (-5, 355)])}',
    f'new-free-polygon "antenna light" ff4d4d {pts(circle(0, 366, 16))}',
]
print("\n".join(out))
