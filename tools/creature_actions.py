#!/usr/bin/env python3
"""Writes faces/cat.actions and faces/dog.actions: the Editor's actions that
turn the default face into a ginger cat and a brown dog, with a nose and
ears that move and parts that sway. The faces are made with the Editor
(`toonface edit --apply faces/cat.actions --save faces/cat.face --export
faces/cat.tfo`); this script only spells out outlines (a head's 72
`move-point` lines, a muzzle, whiskers), which nobody should type by hand.

Usage: tools/creature_actions.py faces/
"""
import math
import sys


def pts(ps):
    return " ".join(f"{x:g},{y:g}" for x, y in ps)


def r1(p):
    return (round(p[0], 1), round(p[1], 1))


def head(n, width, top, bottom, cheek):
    """n points counter-clockwise from the right: an oval, flatter on top,
    with fur that bulges at the lower cheeks."""
    out = []
    for k in range(n):
        a = 2 * math.pi * k / n
        c, s = math.cos(a), math.sin(a)
        # A squarer top: |sin|^0.85 keeps the crown broad.
        y = (top if s > 0 else bottom) * math.copysign(abs(s) ** (0.85 if s > 0 else 1.0), s)
        x = width * c
        if s < 0:
            below = -math.asin(max(-1.0, min(1.0, s)))
            x *= 1 + cheek * math.exp(-(((below - 0.5) / 0.3) ** 2))
        out.append(r1((x, y)))
    return out


def union_of_circles(centre, circles, n):
    """n points round the union of circles, seen from `centre`."""
    cx, cy = centre
    out = []
    for k in range(n):
        a = 2 * math.pi * k / n
        dx, dy = math.cos(a), math.sin(a)
        best = 0.0
        for (ox, oy, r) in circles:
            px, py = ox - cx, oy - cy
            b = dx * px + dy * py
            disc = b * b - (px * px + py * py) + r * r
            if disc >= 0:
                best = max(best, b + math.sqrt(disc))
        out.append(r1((cx + dx * best, cy + dy * best)))
    return out


def strip(a, b, w0, w1, n=6):
    """A tapered strip from a (width w0) to b (width w1): a whisker, a stripe."""
    (ax, ay), (bx, by) = a, b
    lx, ly = bx - ax, by - ay
    length = math.hypot(lx, ly)
    nx, ny = -ly / length, lx / length
    side1, side2 = [], []
    for k in range(n + 1):
        t = k / n
        w = (w0 + (w1 - w0) * t) / 2
        x, y = ax + lx * t, ay + ly * t
        side1.append(r1((x + nx * w, y + ny * w)))
        side2.append(r1((x - nx * w, y - ny * w)))
    return side1 + side2[::-1]


def ear_placement(outline):
    """Where `part ears on` puts the right ear (as the Editor does): the
    outline's point nearest 125 degrees from its centre, leaning at 112."""
    xs, ys = [p[0] for p in outline], [p[1] for p in outline]
    cx, cy = (min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2
    half_y = (max(ys) - min(ys)) / 2
    length = 0.5 * half_y
    t = (math.cos(math.radians(125)), math.sin(math.radians(125)))

    def score(p):
        dx, dy = p[0] - cx, p[1] - cy
        d = math.hypot(dx, dy) or 1
        return (dx * t[0] + dy * t[1]) / d

    edge = max(outline, key=score)
    lean = (math.cos(math.radians(112)), math.sin(math.radians(112)))
    base = (edge[0] - lean[0] * 0.2 * length, edge[1] - lean[1] * 0.2 * length)
    tip = (base[0] + lean[0] * length, base[1] + lean[1] * length)
    return base, tip, length


def common_start(name, skin):
    return [
        f"rename {name}",
        "# The default face's human ears, nose and cheeks go.",
        "delete-polygon free:0",
        "delete-polygon free:0",
        "delete-polygon free:0",
        "delete-polygon free:0",
        "delete-polygon free:0",
        "delete-polygon free:0",
        "delete-polygon free:0",
        f"set-color head {skin}",
    ]


def cat():
    skin = "e8944a"
    outline = head(72, 262, 272, 252, 0.08)
    out = ["# A ginger cat: the default face, re-drawn with the Editor's actions.",
           "# Written by tools/creature_actions.py; applied by",
           "#   toonface edit --apply faces/cat.actions --save faces/cat.face --export faces/cat.tfo"]
    out += common_start("Cat", skin)
    out += [f"move-point head {i} {x:g},{y:g}" for i, (x, y) in enumerate(outline)]
    out += [
        "# A nose and ears that move; the ears lag a turn of the head.",
        "part nose on",
        "part ears on",
        "set-color nose f28b9b",
        'set-color "inner ear right" f6b3b9',
        "sway \"ear right\" 140 0.22 45",
        "sway \"inner ear right\" 140 0.22 45",
        "# Cat's eyes: yellow-green, slit pupils.",
        'set-color "eye right" c9d84a',
        'set-color "eye left" c9d84a',
        "pupils polygon",
    ]
    r = 15
    for k in range(8):
        a = 2 * math.pi * k / 8
        out.append(f"move-point pupil:right {k} {-100 + 0.38 * r * math.cos(a):.1f},{70 + 1.9 * r * math.sin(a):.1f}")
    out += [
        'set-color "pupil right" 1d1a14',
        'set-color "brow right" 9c4b1b',
        'set-color "brow left" 9c4b1b',
        'set-color "lash right" 5a2a12',
        'set-color "lash left" 5a2a12',
        "set-color mouth 7a2434",
        "# A cream muzzle: a hole of its own, under the mouth's.",
        f"new-hole muzzle none f8e6cc {pts(union_of_circles((0, -108), [(-44, -104, 60), (44, -104, 60), (0, -128, 50)], 48))}",
        "swap-order muzzle mouth",
        "# Tabby stripes on the forehead.",
        f"new-free-polygon \"stripe 1\" c4692a {pts(strip((0, 266), (0, 212), 16, 3))}",
        f"new-free-polygon \"stripe 2\" c4692a {pts(strip((-38, 262), (-30, 222), 12, 3))}",
        f"new-free-polygon \"stripe 3\" c4692a {pts(strip((38, 262), (30, 222), 12, 3))}",
        "mirror \"stripe 2\" \"stripe 3\"",
        "# Whiskers that sway, from the muzzle outward.",
    ]
    for i, (dy, end_dy) in enumerate([(8, 40), (-4, 4), (-16, -32)]):
        right = strip((-78, -92 + dy), (-300, -92 + end_dy), 4.5, 1.5)
        left = strip((78, -92 + dy), (300, -92 + end_dy), 4.5, 1.5)
        out.append(f"new-free-polygon \"whisker right {i + 1}\" fff8ec {pts(right)}")
        out.append(f"new-free-polygon \"whisker left {i + 1}\" fff8ec {pts(left[::-1])}")
        out.append(f"mirror \"whisker right {i + 1}\" \"whisker left {i + 1}\"")
        out.append(f"sway \"whisker right {i + 1}\" 220 0.15 18 -78,{-92 + dy}")
    return out


def dog():
    skin = "b9824f"
    outline = head(72, 238, 268, 268, 0.05)
    base, tip, length = ear_placement(outline)
    # Floppy ears: the tip hangs down the side of the head.
    hang = (-300.0, 20.0)
    out = ["# A brown dog: the default face, re-drawn with the Editor's actions.",
           "# Written by tools/creature_actions.py; applied by",
           "#   toonface edit --apply faces/dog.actions --save faces/dog.face --export faces/dog.tfo"]
    out += common_start("Dog", skin)
    out += [f"move-point head {i} {x:g},{y:g}" for i, (x, y) in enumerate(outline)]
    out += [
        "part nose on",
        "part ears on",
        "# Long, floppy ears: rounded lobes hanging from the crown.",
        'delete-polygon "inner ear right"',
        'delete-polygon "inner ear left"',
        f"move-control-point Ear {hang[0] - tip[0]:.1f},{hang[1] - tip[1]:.1f} rig",
        f"move-control-point Eal {tip[0] - hang[0]:.1f},{hang[1] - tip[1]:.1f} rig",
    ]
    # A lobe round the axis from the base to the hanging tip.
    ax, ay = hang[0] - base[0], hang[1] - base[1]
    L = math.hypot(ax, ay)
    ux, uy = ax / L, ay / L
    nx, ny = -uy, ux
    # Two sides and a round end, 17 points as the ear polygon has.
    side_a, side_b = [], []
    for k in range(7):
        t = k / 7
        w = 36 + 60 * math.sin(math.pi * (0.25 + 0.6 * t))
        side_a.append((base[0] + ax * t + nx * w, base[1] + ay * t + ny * w))
        side_b.append((base[0] + ax * t - nx * w, base[1] + ay * t - ny * w))
    end = []
    w_end = 36 + 60 * math.sin(math.pi * 0.85)
    for k in range(3):
        a = math.pi * (k + 1) / 4
        end.append((hang[0] + ux * w_end * math.sin(a) + nx * w_end * math.cos(a),
                    hang[1] + uy * w_end * math.sin(a) + ny * w_end * math.cos(a)))
    lobe = [r1(p) for p in side_a + end + side_b[::-1]]
    out += [f"move-point \"ear right\" {i} {x:g},{y:g}" for i, (x, y) in enumerate(lobe)]
    out += [
        'set-color "ear right" 6e4528',
        "sway \"ear right\" 60 0.16 70",
        "# Floppy ears lie back by lifting toward the head, not swinging out.",
        f"set-range Earh {hang[0] - 40:g} {hang[0] + 90:g}",
        f"set-range Earv {hang[1] - 40:g} {hang[1] + 110:g}",
        f"set-range Ealh {-hang[0] - 90:g} {-hang[0] + 40:g}",
        f"set-range Ealv {hang[1] - 40:g} {hang[1] + 110:g}",
        "set-unit 103 Earh=50 Ealh=-50 Earv=50 Ealv=50",
        "# A big dark nose and a light muzzle.",
        "set-color nose 2a1d1d",
        "scale-polygon nose 1.9",
        'set-color "eye right" ffffff',
        'set-color "eye left" ffffff',
        'set-color "brow right" 5a3a22',
        'set-color "brow left" 5a3a22',
        f"new-hole muzzle none ecd2ad {pts(union_of_circles((0, -112), [(-50, -108, 66), (50, -108, 66), (0, -140, 62)], 48))}",
        "swap-order muzzle mouth",
        "set-color mouth 5e1a26",
    ]
    return out


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else "faces/"
    for name, lines in [("cat", cat()), ("dog", dog())]:
        with open(f"{folder.rstrip('/')}/{name}.actions", "w") as f:
            f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
