#!/usr/bin/env python3
"""Draws the sample faces in faces/ as .tfo files.

Until the Editor exists, faces are drawn in code: curves sampled into
polygons. Run it from the repository root after changing a face:

    python3 tools/make_faces.py && cargo run -- check faces/*.tfo

The output is plain .tfo text (see faces/README.md); the Rust loader is the
judge of it. Nothing here runs in the tests.
"""

import math
import os

OUT = os.path.join(os.path.dirname(__file__), "..", "faces")


def r(v):
    """One decimal place is plenty for face units and keeps files short."""
    v = round(v, 1)
    return int(v) if v == int(v) else v


def fmt_xy(p):
    return "[%s, %s]" % (r(p[0]), r(p[1]))


def fmt_vertices(key, pts):
    rows = [", ".join(fmt_xy(p) for p in pts[i:i + 4]) for i in range(0, len(pts), 4)]
    return "%s = [\n%s\n]\n" % (key, "\n".join("  %s," % row for row in rows))


def ellipse(cx, cy, rx, ry, n=48, rot=0.0):
    out = []
    c, s = math.cos(rot), math.sin(rot)
    for i in range(n):
        a = 2 * math.pi * i / n
        x, y = rx * math.cos(a), ry * math.sin(a)
        out.append((cx + x * c - y * s, cy + x * s + y * c))
    return out


def curve(f, a, b, n):
    """n+1 samples of f over [a, b]."""
    return [f(a + (b - a) * i / n) for i in range(n + 1)]


def band(spine, thickness):
    """A filled stroke along a polyline; thickness(u) with u in [0, 1]."""
    n = len(spine)
    top, bottom = [], []
    for i, p in enumerate(spine):
        q0 = spine[max(i - 1, 0)]
        q1 = spine[min(i + 1, n - 1)]
        dx, dy = q1[0] - q0[0], q1[1] - q0[1]
        length = math.hypot(dx, dy) or 1.0
        nx, ny = -dy / length, dx / length
        h = thickness(i / (n - 1)) / 2
        top.append((p[0] + nx * h, p[1] + ny * h))
        bottom.append((p[0] - nx * h, p[1] - ny * h))
    return top + bottom[::-1]


def line_at(a, b, x):
    return a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0])


def chain_at(chain, x):
    """Height of a left-to-right chain of points at x (end lines extend)."""
    for a, b in zip(chain, chain[1:]):
        if x <= b[0]:
            return line_at(a, b, x)
    return line_at(chain[-2], chain[-1], x)


class Face:
    def __init__(self, name, canvas):
        self.name = name
        self.canvas = canvas
        self.points = {}
        self.motors = {}
        self.face = None
        self.holes = []
        self.pupils = {}
        self.free = []
        self.point_attached = []
        self.feature_attached = []

    def point(self, code, x, y):
        self.points[code] = (x, y)

    def motor(self, code, lo, hi, rest=None):
        self.motors[code] = (lo, hi, rest)

    def text(self):
        o = []
        o.append("# ToonFace Object (.tfo), format 1; see faces/README.md.\n")
        o.append("# Drawn by tools/make_faces.py.\n")
        o.append("format = 1\nname = \"%s\"\ncanvas = %s\n" % (self.name, fmt_xy(self.canvas)))
        o.append("\n[points]\n")
        for k, v in self.points.items():
            o.append("%s = %s\n" % (k, fmt_xy(v)))
        o.append("\n[motors]\n")
        for k, (lo, hi, rest) in self.motors.items():
            extra = "" if rest is None else ", rest = %s" % r(rest)
            o.append("%s = { min = %s, max = %s%s }\n" % (k, r(lo), r(hi), extra))
        o.append("\n[face]\n")
        o.append(self.poly(self.face))
        for h in self.holes:
            o.append("\n[[hole]]\n" + self.poly(h))
        for side in ("right", "left"):
            o.append("\n[pupils.%s]\n" % side + self.poly(self.pupils[side]))
        for p in self.free:
            o.append("\n[[free]]\n" + self.poly(p))
        for p in self.point_attached:
            o.append("\n[[point_attached]]\n" + self.poly(p))
        for p in self.feature_attached:
            o.append("\n[[feature_attached]]\n" + self.poly(p))
        return "".join(o)

    @staticmethod
    def poly(p):
        o = []
        for key in ("name", "color", "feature", "follow", "motor"):
            if key in p:
                o.append('%s = "%s"\n' % (key, p[key]))
        for key in ("eyeball", "radius"):
            if key in p:
                o.append("%s = %s\n" % (key, r(p[key])))
        for key in ("vertices", "min", "max"):
            if key in p:
                o.append(fmt_vertices(key, p[key]))
        return "".join(o)

    def write(self, filename):
        with open(os.path.join(OUT, filename), "w") as f:
            f.write(self.text())


# ---------------------------------------------------------------------------
# Shared parts.

def eye(face, side, cx, cy, half_w, up, down, white, lash, lid_range, low_range,
        shape=0.75, n=14, lash_w=6.0):
    """An almond eye hole between two corners, with the upper lid's lash line
    as a point-attached polygon on the upper-lid motor.

    `side` is "r" or "l". The hole follows the opening between the lid lines
    (so a closed eye has zero area); the lash polygon's two states are placed
    where the hole's top edge is at the lid motor's min and max, and since
    both move linearly with the motor, the lash rides the lid edge exactly.
    """
    s = side
    inner_x = cx + half_w if s == "r" else cx - half_w
    outer_x = cx - half_w if s == "r" else cx + half_w
    up_code, low_code = "E%su" % s, "E%sl" % s
    face.point("E%s_in" % s, inner_x, cy)
    face.point("E%s_out" % s, outer_x, cy)
    face.point(up_code, cx, cy + up)
    face.point(low_code, cx, cy - down)
    face.motor(up_code, *lid_range)
    face.motor(low_code, *low_range)

    left, right = cx - half_w, cx + half_w

    def top(x):
        u = (x - cx) / half_w
        return cy + up * max(0.0, 1 - u * u) ** shape

    def bottom(x):
        u = (x - cx) / half_w
        return cy - down * max(0.0, 1 - u * u) ** shape

    xs = [left + (right - left) * (0.5 - 0.5 * math.cos(math.pi * i / n)) for i in range(n + 1)]
    top_edge = [(x, top(x)) for x in xs]
    bottom_edge = [(x, bottom(x)) for x in xs[1:-1]][::-1]
    face.holes.append({"name": "eye %s" % ("right" if s == "r" else "left"), "color": white,
                       "feature": "eye_right" if s == "r" else "eye_left",
                       "vertices": top_edge + bottom_edge})

    # Where the top edge goes when the upper lid point is at height e.
    lower = [(left, cy), (cx, cy - down), (right, cy)]

    def top_edge_at(e):
        upper = [(left, cy), (cx, e), (right, cy)]
        upper_rest = [(left, cy), (cx, cy + up), (right, cy)]
        out = []
        for x, y in top_edge:
            lo, hi = chain_at(lower, x), chain_at(upper_rest, x)
            t = (y - lo) / (hi - lo) if hi - lo > 1e-3 else 1.0
            out.append((x, lo + t * (chain_at(upper, x) - lo)))
        return out

    def lash_polygon(edge):
        outer = []
        for i, (x, y) in enumerate(edge):
            u = i / (len(edge) - 1)
            w = lash_w * math.sin(math.pi * u) ** 0.6 + 1.0
            outer.append((x, y + w))
        inner = [(x, y - 1.2) for x, y in edge]
        return outer + inner[::-1]

    face.point_attached.append({
        "name": "lash %s" % ("right" if s == "r" else "left"), "color": lash, "motor": up_code,
        "min": lash_polygon(top_edge_at(lid_range[0])),
        "max": lash_polygon(top_edge_at(lid_range[1])),
    })


def brow(face, side, medial, central, lateral, ranges, color, thick=14.0, n=16, arch=6.0):
    """A brow stroke following the brow's three points (feature-attached)."""
    s = side
    codes = ["B%sm" % s, "B%sc" % s, "B%sl" % s]
    for code, p, rg in zip(codes, (medial, central, lateral), ranges):
        face.point(code, *p)
        face.motor(code, *rg)
    pts = sorted([medial, central, lateral])
    a, b = pts[0], pts[-1]
    spine = []
    for i in range(n + 1):
        x = a[0] + (b[0] - a[0]) * i / n
        u = i / n
        spine.append((x, chain_at(pts, x) + arch * math.sin(math.pi * u)))
    is_right = s == "r"

    def thickness(u):
        # Thick at the medial end, tapering to the lateral end.
        m = 1 - u if is_right else u
        return thick * (0.35 + 0.65 * math.sin(math.pi * (0.15 + 0.7 * m)) ** 0.5 * (0.55 + 0.45 * m))

    face.feature_attached.append({"name": "brow %s" % ("right" if is_right else "left"),
                                  "color": color, "feature": "brow_right" if is_right else "brow_left",
                                  "vertices": band(spine, thickness)})


def mouth(face, corner_r, corner_l, top, bottom, inside, ranges, n=16, top_curve=4.0, bottom_curve=0.8):
    """Mouth points and an inside (hole) that follows the opening."""
    face.point("Mr", *corner_r)
    face.point("Ml", *corner_l)
    face.point("Mt", *top)
    face.point("Mb", *bottom)
    for code, rg in zip(("Mb", "Mrh", "Mrv", "Mlh", "Mlv"), ranges):
        face.motor(code, *rg)
    upper = [corner_r, top, corner_l]
    lower = [corner_r, bottom, corner_l]
    xs = [corner_r[0] + (corner_l[0] - corner_r[0]) * (0.5 - 0.5 * math.cos(math.pi * i / n))
          for i in range(n + 1)]
    hw = (corner_l[0] - corner_r[0]) / 2
    cx = (corner_l[0] + corner_r[0]) / 2

    def bulge(x, amount):
        u = (x - cx) / hw
        return amount * max(0.0, 1 - u * u)

    def edge(x, mid, power):
        # A smooth curve from the corners through `mid` (not the straight
        # chain lines), so the mouth looks drawn, not folded.
        u = min(1.0, abs(x - cx) / hw)
        corner = corner_r[1] + (corner_l[1] - corner_r[1]) * (x - corner_r[0]) / (2 * hw)
        return corner + (mid - corner) * (1 - u * u) ** power

    top_edge = [(x, edge(x, top[1] - top_curve, 0.9)) for x in xs]
    bottom_edge = [(x, edge(x, bottom[1] - bottom_curve, 0.75)) for x in xs[1:-1]][::-1]
    face.holes.append({"name": "mouth", "color": inside, "feature": "mouth",
                       "vertices": top_edge + bottom_edge})
    return top_edge, bottom_edge


def pupils(face, right, left, radius, eyeball, color, rng=(-40, 40), vrng=(-30, 30)):
    face.point("Pr", *right)
    face.point("Pl", *left)
    for code in ("Prh", "Plh"):
        face.motor(code, rng[0], rng[1], 0)
    for code in ("Prv", "Plv"):
        face.motor(code, vrng[0], vrng[1], 0)
    face.pupils["right"] = {"name": "pupil right", "color": color, "eyeball": eyeball, "radius": radius}
    face.pupils["left"] = {"name": "pupil left", "color": color, "eyeball": eyeball, "radius": radius}


def head(face, pivot, turn=(-40, 40), nod=(-25, 25)):
    face.point("H", *pivot)
    face.motor("Hh", turn[0], turn[1], 0)
    face.motor("Hv", nod[0], nod[1], 0)


def egg(cx, cy, rx, ry, chin=0.18, n=72):
    out = []
    for i in range(n):
        a = 2 * math.pi * i / n
        s = math.sin(a)
        k = 1 - chin * max(0.0, -s) ** 1.5
        out.append((cx + rx * math.cos(a) * k, cy + ry * s))
    return out


# ---------------------------------------------------------------------------
# The default face: the paper's Figure 2, seven features on a plain head.

def default_face():
    f = Face("Default", (800, 800))
    skin, dark = "#f5cfa6", "#3b2a26"
    # Points first, in the paper's order, so the file reads like Figure 3.
    brow(f, "r", (-50, 148), (-100, 160), (-150, 146), [(120, 190), (125, 200), (120, 180)], dark)
    brow(f, "l", (50, 148), (100, 160), (150, 146), [(120, 190), (125, 200), (120, 180)], dark)
    eye(f, "r", -100, 70, 52, 36, 30, "#ffffff", dark, (40, 115), (34, 80))
    eye(f, "l", 100, 70, 52, 36, 30, "#ffffff", dark, (40, 115), (34, 80))
    mouth(f, (-82, -118), (82, -118), (0, -130), (0, -170), "#6e1f2a",
          [(-230, -130), (-110, -50), (-170, -80), (50, 110), (-170, -80)])
    pupils(f, (-100, 70), (100, 70), 15, 42, "#2b2030")
    head(f, (0, -40))

    f.face = {"name": "head", "color": skin, "vertices": egg(0, 10, 245, 310)}
    for sx in (-1, 1):
        f.free.append({"name": "ear", "color": skin, "vertices": ellipse(sx * 240, 35, 40, 66, 32)})
        f.free.append({"name": "inner ear", "color": "#e6ad85",
                       "vertices": ellipse(sx * 244, 35, 20, 42, 24)})
    nose = curve(lambda a: (24 * math.cos(a) * (1 - 0.35 * max(0, math.sin(a))),
                            -22 + 22 * math.sin(a) + 18 * max(0, math.sin(a)) ** 2),
                 0, 2 * math.pi * 31 / 32, 31)
    f.free.append({"name": "nose", "color": "#eab58c", "vertices": nose})
    for sx in (-1, 1):
        f.free.append({"name": "cheek", "color": "#ff7a7a38",
                       "vertices": ellipse(sx * 150, -60, 42, 26, 32)})
    return f


if __name__ == "__main__":
    default_face().write("default.tfo")
