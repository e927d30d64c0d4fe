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


def pupils(face, right, left, radius, eyeball, color, rng=(-40, 40), vrng=(-30, 30), shape=None):
    """Circle pupils of `radius`, or polygons: shape(cx, cy) gives vertices."""
    face.point("Pr", *right)
    face.point("Pl", *left)
    for code in ("Prh", "Plh"):
        face.motor(code, rng[0], rng[1], 0)
    for code in ("Prv", "Plv"):
        face.motor(code, vrng[0], vrng[1], 0)
    for side, c in (("right", right), ("left", left)):
        p = {"name": "pupil " + side, "color": color, "eyeball": eyeball}
        if shape is None:
            p["radius"] = radius
        else:
            p["vertices"] = shape(*c)
        face.pupils[side] = p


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
    eye(f, "r", -100, 70, 52, 36, 24, "#ffffff", dark, (46, 115), (40, 80))
    eye(f, "l", 100, 70, 52, 36, 24, "#ffffff", dark, (46, 115), (40, 80))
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



# ---------------------------------------------------------------------------
# Faces with character: between them every kind of polygon.

def ring(cx, cy, r_out, r_in, n=40, sy=1.0):
    """A ring as one polygon: the outer circle, then the inner one the other
    way round, joined by a zero-width cut (nonzero fill leaves it empty)."""
    outer = [(cx + r_out * math.cos(2 * math.pi * i / n), cy + sy * r_out * math.sin(2 * math.pi * i / n))
             for i in range(n + 1)]
    inner = [(cx + r_in * math.cos(2 * math.pi * i / n), cy + sy * r_in * math.sin(2 * math.pi * i / n))
             for i in range(n, -1, -1)]
    return outer + inner


def follow_opening(v, up_rest, low_rest, up_now, low_now):
    """The rig's "opening" rule, for corners that do not move sideways."""
    x, y = v
    lo, hi = chain_at(low_rest, x), chain_at(up_rest, x)
    t = (y - lo) / (hi - lo) if hi - lo > 1e-3 else 0.0
    lo2 = chain_at(low_now, x)
    return (x, lo2 + t * (chain_at(up_now, x) - lo2))


def lipped_mouth(face, corner_r, corner_l, top, bottom, inside, ranges, lips, tongue,
                 top_curve=6.0, round_tip=10.0, upper_t=11.0, lower_t=13.0, bow=4.0, n=20,
                 lips_follow="lines"):
    """A mouth whose inside lies between its upper and lower lines (so lips
    drawn along them open and close with it), with feature-attached lips and
    a point-attached tongue on Mb."""
    face.point("Mr", *corner_r)
    face.point("Ml", *corner_l)
    face.point("Mt", *top)
    face.point("Mb", *bottom)
    for code, rg in zip(("Mb", "Mrh", "Mrv", "Mlh", "Mlv"), ranges):
        face.motor(code, *rg)
    upper = [corner_r, top, corner_l]
    lower = [corner_r, bottom, corner_l]
    hw = (corner_l[0] - corner_r[0]) / 2
    cx = (corner_l[0] + corner_r[0]) / 2
    xs = [corner_r[0] + 2 * hw * (0.5 - 0.5 * math.cos(math.pi * i / n)) for i in range(n + 1)]

    def u(x):
        return min(1.0, abs(x - cx) / hw)

    def top_edge(x):
        corner = chain_at([corner_r, corner_l], x)
        return corner + (top[1] - top_curve - corner) * (1 - u(x) ** 2) ** 0.9

    def bottom_edge(x):
        # On the lower line, its tip rounded off inward, so it stays between.
        return chain_at(lower, x) + round_tip * max(0.0, 1 - u(x) / 0.45) ** 2

    top_pts = [(x, top_edge(x)) for x in xs]
    bottom_pts = [(x, bottom_edge(x)) for x in xs]
    face.holes.append({"name": "mouth", "color": inside, "feature": "mouth",
                       "vertices": top_pts + bottom_pts[1:-1][::-1]})
    if tongue:
        lo_m, hi_m = ranges[0]

        def tongue_at(mb):
            low_now = [corner_r, (bottom[0], mb), corner_l]
            sel = [p for p in bottom_pts if u(p[0]) <= 0.62]
            base = [follow_opening(p, upper, lower, upper, low_now) for p in sel]
            out = []
            for x, y in base:
                gap = chain_at(upper, x) - chain_at(low_now, x)
                k = 1 - (u(x) / 0.62) ** 2
                out.append((x, y + 0.55 * max(gap, 0.0) * k ** 0.6))
            return [(x, y - 4) for x, y in base] + out[::-1]

        face.point_attached.append({"name": "tongue", "color": tongue, "motor": "Mb",
                                    "min": tongue_at(lo_m), "max": tongue_at(hi_m)})
    if lips:
        def thick(x, t):
            return t * (1 - u(x) ** 2) ** 0.45 + 1.5

        upper_outer = [(x, top_edge(x) + thick(x, upper_t) - bow * math.exp(-((x - cx) / (0.12 * hw)) ** 2))
                       for x in xs]
        lower_outer = [(x, bottom_edge(x) - thick(x, lower_t)) for x in xs]
        face.feature_attached.append({"name": "upper lip", "color": lips, "feature": "mouth",
                                      "follow": lips_follow,
                                      "vertices": [(x, y - 1) for x, y in top_pts] + upper_outer[::-1]})
        face.feature_attached.append({"name": "lower lip", "color": lips, "feature": "mouth",
                                      "follow": lips_follow,
                                      "vertices": [(x, y + 1) for x, y in bottom_pts] + lower_outer[::-1]})
        return upper_outer
    return top_pts


def wavy(cx, cy, rx, ry, a0, a1, n, amp, waves):
    """An open arc with a wavy radius, for hair and fur."""
    out = []
    for i in range(n + 1):
        a = a0 + (a1 - a0) * i / n
        # Rounded bumps (|sin|^0.7), tapering to nothing at both ends.
        taper = math.sin(math.pi * i / n) ** 0.5
        k = 1 + amp * taper * abs(math.sin(waves * math.pi * i / n)) ** 0.7
        out.append((cx + rx * k * math.cos(a), cy + ry * k * math.sin(a)))
    return out


def professor():
    """An old professor: white hair tufts, round glasses, a big nose, a
    moustache riding the upper lip, lips and a tongue."""
    f = Face("Professor", (800, 800))
    skin, shade, hair, dark = "#eec4a0", "#dba27f", "#eeeeea", "#4a3b36"
    brow(f, "r", (-48, 150), (-102, 170), (-158, 150), [(125, 195), (135, 210), (120, 185)], hair,
         thick=24.0, arch=5.0)
    brow(f, "l", (48, 150), (102, 170), (158, 150), [(125, 195), (135, 210), (120, 185)], hair,
         thick=24.0, arch=5.0)
    eye(f, "r", -100, 85, 42, 26, 20, "#fbfbf7", dark, (65, 125), (55, 95), shape=0.7, lash_w=4.0)
    eye(f, "l", 100, 85, 42, 26, 20, "#fbfbf7", dark, (65, 125), (55, 95), shape=0.7, lash_w=4.0)
    pupils(f, (-100, 88), (100, 88), 11, 34, "#3a5a7a", rng=(-35, 35), vrng=(-25, 25))
    lip_top = lipped_mouth(f, (-68, -128), (68, -128), (0, -136), (0, -178), "#5a1a22",
                           [(-228, -136), (-100, -45), (-165, -95), (45, 100), (-165, -95)],
                           "#c2776a", "#d9606a", upper_t=7.0, lower_t=11.0, bow=2.0)
    head(f, (0, -40))
    f.face = {"name": "head", "color": skin, "vertices": egg(0, 20, 235, 300, chin=0.1)}
    # Ears first among the free polygons, so hair falls over them.
    for sx in (-1, 1):
        f.free.append({"name": "ear", "color": skin, "vertices": ellipse(sx * 232, 40, 42, 70, 32)})
        f.free.append({"name": "inner ear", "color": shade, "vertices": ellipse(sx * 236, 40, 20, 45, 24)})
    for sx in (-1, 1):
        arc = wavy(0, 60, 250, 250, math.radians(112 if sx < 0 else 68),
                   math.radians(200 if sx < 0 else -20), 96, 0.13, 7)
        inner = [(x * 0.9, 60 + (y - 60) * 0.93) for x, y in wavy(0, 60, 250, 250, math.radians(112 if sx < 0 else 68),
                                                                  math.radians(200 if sx < 0 else -20), 96, 0.0, 7)[::-1]]
        f.free.append({"name": "hair", "color": hair, "vertices": arc + inner})
    f.free.append({"name": "forehead line", "color": shade,
                   "vertices": band(curve(lambda x: (x, 215 + 0.0016 * x * x), -70, 70, 12), lambda u: 4)})
    f.free.append({"name": "nose", "color": shade,
                   "vertices": ellipse(0, -40, 42, 36, 40)})
    f.free.append({"name": "nose tip", "color": "#e3ae8c", "vertices": ellipse(-8, -34, 16, 12, 20)})
    for sx in (-1, 1):
        f.free.append({"name": "glasses rim", "color": "#5b4636", "vertices": ring(sx * 100, 85, 64, 57, 48)})
        f.free.append({"name": "lens", "color": "#bfe4ff30", "vertices": ellipse(sx * 100, 85, 57, 57, 48)})
    f.free.append({"name": "glasses bridge", "color": "#5b4636",
                   "vertices": band(curve(lambda x: (x, 100 - 0.004 * (x * x - 1600)), -40, 40, 8), lambda u: 7)})
    for sx in (-1, 1):
        f.free.append({"name": "glasses arm", "color": "#5b4636",
                       "vertices": [(sx * 163, 92), (sx * 226, 82), (sx * 226, 75), (sx * 163, 84)]})
    # A moustache riding the upper lip: feature-attached to the mouth.
    xs = [p[0] for p in lip_top]
    lo = [(x, y - 1) for x, y in lip_top]
    hw = 68

    def fluff(x):
        v = min(1.0, abs(x) / (hw + 24))
        return 34 * (1 - v ** 2) ** 0.5 + 6

    spread = [(x * 1.35, y + (abs(x) / hw) * 8) for x, y in lo]
    top = [(x, y + fluff(x) - 8 * math.exp(-(x / 14) ** 2)) for x, y in spread]
    f.feature_attached.append({"name": "moustache", "color": hair, "feature": "mouth",
                               "vertices": spread + top[::-1]})
    return f


def kit():
    """A cat: pointed ears, stripes, whiskers, slit pupils in amber eyes, a
    small mouth with a tongue."""
    f = Face("Kit", (800, 800))
    fur, light, dark, pink = "#f0a050", "#fff3e0", "#8a4a1c", "#f59aa8"
    brow(f, "r", (-55, 160), (-95, 172), (-135, 162), [(140, 200), (150, 210), (140, 195)], dark,
         thick=10.0, arch=4.0)
    brow(f, "l", (55, 160), (95, 172), (135, 162), [(140, 200), (150, 210), (140, 195)], dark,
         thick=10.0, arch=4.0)
    eye(f, "r", -100, 80, 62, 46, 40, "#c9d94a", "#3a2412", (40, 140), (34, 90), shape=0.55, lash_w=5.0)
    eye(f, "l", 100, 80, 62, 46, 40, "#c9d94a", "#3a2412", (40, 140), (34, 90), shape=0.55, lash_w=5.0)

    def slit(cx, cy):
        return ellipse(cx, cy, 8, 36, 32)

    pupils(f, (-100, 80), (100, 80), 0, 38, "#1b120c", rng=(-40, 40), vrng=(-25, 25), shape=slit)
    lipped_mouth(f, (-46, -112), (46, -112), (0, -118), (0, -150), "#6b1a26",
                 [(-215, -118), (-75, -30), (-140, -85), (30, 75), (-140, -85)],
                 "#8a4a1c", pink, upper_t=3.5, lower_t=4.0, bow=0.0, top_curve=4.0, round_tip=8.0)
    head(f, (0, -30))
    # A wide head with fur tufts at the cheeks.
    outline = []
    n = 80
    for i in range(n):
        a = 2 * math.pi * i / n
        c, s_ = math.cos(a), math.sin(a)
        rx = 270 * (1 - 0.08 * max(0, s_))
        ry = 240
        k = 1.0
        if s_ < 0.1:
            # tufts on the lower cheeks
            # |sin| is symmetric about the vertical axis, so both cheeks match.
            k += 0.07 * abs(math.sin(7 * a)) ** 2.5 * max(0.0, abs(c) - 0.3)
        outline.append((rx * c * k, -10 + ry * s_ * k))
    f.face = {"name": "head", "color": fur, "vertices": outline}
    for sx in (-1, 1):
        f.free.append({"name": "ear", "color": fur,
                       "vertices": [(sx * 90, 200), (sx * 225, 330), (sx * 235, 120)]})
        f.free.append({"name": "inner ear", "color": pink,
                       "vertices": [(sx * 120, 196), (sx * 215, 295), (sx * 218, 150)]})
    for i, x in enumerate((-34, 0, 34)):
        h = 60 if i == 1 else 44
        f.free.append({"name": "stripe", "color": dark,
                       "vertices": band([(x * 1.2, 228), (x, 228 - h)], lambda u: 16 * (1 - u) + 2)})
    for sx in (-1, 1):
        f.free.append({"name": "cheek stripe", "color": dark,
                       "vertices": band([(sx * 268, 10), (sx * 205, 0)], lambda u: 12 * (1 - u) + 2)})
        f.free.append({"name": "cheek stripe", "color": dark,
                       "vertices": band([(sx * 262, -40), (sx * 210, -38)], lambda u: 10 * (1 - u) + 2)})
    for sx in (-1, 1):
        f.free.append({"name": "whisker pad", "color": light, "vertices": ellipse(sx * 30, -70, 40, 30, 32)})
    f.free.append({"name": "nose", "color": pink,
                   "vertices": [(-26, -16), (-13, -14), (0, -13), (13, -14), (26, -16), (18, -30), (8, -40),
                                (0, -44), (-8, -40), (-18, -30)]})
    f.free.append({"name": "philtrum", "color": dark,
                   "vertices": [(-1.5, -50), (1.5, -50), (1.5, -112), (-1.5, -112)]})
    for sx in (-1, 1):
        for k, (dy, tilt) in enumerate(((-58, 10), (-72, 0), (-86, -12))):
            start = (sx * 55, dy)
            end = (sx * 330, dy + tilt * 3)
            mid = (sx * 190, dy + tilt * 1.3 + 8)
            spine = curve(lambda t: ((1 - t) ** 2 * start[0] + 2 * t * (1 - t) * mid[0] + t * t * end[0],
                                     (1 - t) ** 2 * start[1] + 2 * t * (1 - t) * mid[1] + t * t * end[1]),
                          0, 1, 12)
            f.free.append({"name": "whisker", "color": "#fffaf0",
                           "vertices": band(spine, lambda u: 3.2 * (1 - u) + 0.6)})
    return f


if __name__ == "__main__":
    default_face().write("default.tfo")
    professor().write("professor.tfo")
    kit().write("kit.tfo")
