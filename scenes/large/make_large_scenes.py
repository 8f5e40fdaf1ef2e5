#!/usr/bin/python3
"""Generate the real-scale scenes of scenes/large/ (YAML files and their binary STL meshes).

Run from anywhere with Debian's Python (numpy):  /usr/bin/python3 scenes/large/make_large_scenes.py
Deterministic (fixed seeds). Writes scenes/large/*.yaml and scenes/large/meshes/*.stl; regenerate
and commit both after editing this script. The scenes are documented in scenes/README.md.

Seabed meshes are height fields (one open surface, two triangles per grid cell, normals up) built
from real elevation data shipped by Debian's python-matplotlib-data (matplotlib's sample_data):
  * jacksboro_fault_dem.npz: a USGS 1/3 arc-second DEM tile of the Jacksboro fault (Tennessee);
  * topobathy.npz: ETOPO1-style topography/bathymetry off Vancouver Island (NOAA), whose sea part
    is used here.
Each DEM window is resampled (bilinear) to the scene's grid and its relief rescaled to a few
metres of seabed relief; horizontal scale is not preserved (a land or ocean-basin DEM stands in for
the shape of a seabed).
"""
import os
import struct

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
MESH_DIR = os.path.join(HERE, "meshes")
SAMPLE_DATA = "/usr/share/matplotlib/mpl-data/sample_data"
D_MIN = 0.6
BODY_RADIUS = 0.40  # Aqua2 bounding sphere [m]


# ------------------------------------------------------------------ terrain


def resample(grid, rows, cols, window):
    """Bilinear resampling of grid[r0:r1, c0:c1] (window = (r0, r1, c0, c1)) to rows x cols."""
    r0, r1, c0, c1 = window
    sub = np.asarray(grid, dtype=float)[r0:r1, c0:c1]
    rr = np.linspace(0.0, sub.shape[0] - 1.0, rows)
    cc = np.linspace(0.0, sub.shape[1] - 1.0, cols)
    ri = np.clip(np.floor(rr).astype(int), 0, sub.shape[0] - 2)
    ci = np.clip(np.floor(cc).astype(int), 0, sub.shape[1] - 2)
    fr = (rr - ri)[:, None]
    fc = (cc - ci)[None, :]
    a = sub[ri][:, ci]
    b = sub[ri][:, ci + 1]
    c = sub[ri + 1][:, ci]
    d = sub[ri + 1][:, ci + 1]
    return (1 - fr) * ((1 - fc) * a + fc * b) + fr * ((1 - fc) * c + fc * d)


class Terrain:
    """A height field z = h(x, y) on a regular grid over [x0, x1] x [y0, y1] (map frame, m)."""

    def __init__(self, heights, x0, x1, y0, y1):
        self.h = heights  # rows along y, columns along x
        self.xs = np.linspace(x0, x1, heights.shape[1])
        self.ys = np.linspace(y0, y1, heights.shape[0])

    def height(self, x, y):
        """Bilinear height at (x, y)."""
        fx = np.interp(x, self.xs, np.arange(len(self.xs)))
        fy = np.interp(y, self.ys, np.arange(len(self.ys)))
        i = min(int(fx), len(self.xs) - 2)
        j = min(int(fy), len(self.ys) - 2)
        u, v = fx - i, fy - j
        h = self.h
        return float((1 - v) * ((1 - u) * h[j, i] + u * h[j, i + 1]) +
                     v * ((1 - u) * h[j + 1, i] + u * h[j + 1, i + 1]))

    def max_height(self, x, y, radius):
        """Highest grid height within `radius` of (x, y) (and the bilinear height there)."""
        gx, gy = np.meshgrid(self.xs, self.ys)
        near = (gx - x) ** 2 + (gy - y) ** 2 <= radius ** 2
        local = self.h[near].max() if near.any() else -np.inf
        return max(float(local), self.height(x, y))

    def triangles(self):
        gx, gy = np.meshgrid(self.xs, self.ys)
        p = np.stack([gx, gy, self.h], axis=-1)
        tris = []
        for j in range(p.shape[0] - 1):
            for i in range(p.shape[1] - 1):
                a, b, c, d = p[j, i], p[j, i + 1], p[j + 1, i], p[j + 1, i + 1]
                tris.append((a, b, d))  # counter-clockwise seen from above: normals up
                tris.append((a, d, c))
        return tris


def dem_terrain(file, key, window, cells, half_x, half_y, mean_z, relief):
    """Terrain from a DEM window, resampled to cells x cells and rescaled to `relief` metres
    (peak to trough) around mean_z."""
    raw = np.load(os.path.join(SAMPLE_DATA, file))[key]
    h = resample(raw, cells + 1, cells + 1, window)
    h = (h - h.min()) / max(h.max() - h.min(), 1e-9)
    h = mean_z + relief * (h - h.mean())
    return Terrain(h, -half_x, half_x, -half_y, half_y)


def write_stl(path, tris, name):
    with open(path, "wb") as f:
        f.write(name.encode().ljust(80, b"\0")[:80])
        f.write(struct.pack("<I", len(tris)))
        for a, b, c in tris:
            n = np.cross(np.subtract(b, a), np.subtract(c, a))
            n = n / max(np.linalg.norm(n), 1e-12)
            f.write(struct.pack("<12fH", *n, *a, *b, *c, 0))


# ------------------------------------------------------------------ pillar fields


def pillar_field(x_range, y_range, spacing_x, rows, radius, min_gap, keep_clear, seed, sweeps=40):
    """Disordered field of vertical pillars: a staggered lattice (rows along x, `rows` rows across
    y) shaken by a Metropolis-free random walk that only accepts moves keeping every surface gap
    >= min_gap, pillars inside the field and >= keep_clear[i][1] from the points keep_clear[i][0].
    Returns centres (N, 2)."""
    rng = np.random.default_rng(seed)
    (x0, x1), (y0, y1) = x_range, y_range
    dy = (y1 - y0) / rows
    pts = []
    for r in range(rows):
        y = y0 + (r + 0.5) * dy
        off = 0.5 * spacing_x * (r % 2)
        x = x0 + 0.5 * spacing_x + off
        while x <= x1 - 0.25 * spacing_x:
            pts.append((x, y))
            x += spacing_x
    pts = np.array(pts)
    min_c = min_gap + 2 * radius

    def ok(k, q):
        if not (x0 <= q[0] <= x1 and y0 <= q[1] <= y1):
            return False
        for c, dist in keep_clear:
            if np.hypot(q[0] - c[0], q[1] - c[1]) < dist:
                return False
        d = np.hypot(pts[:, 0] - q[0], pts[:, 1] - q[1])
        d[k] = np.inf
        return d.min() >= min_c

    pts = np.array([p for k, p in enumerate(pts) if ok(k, p)])
    step = 0.5 * min(spacing_x, dy)
    for _ in range(sweeps):
        for k in rng.permutation(len(pts)):
            q = pts[k] + rng.uniform(-step, step, 2)
            if ok(k, q):
                pts[k] = q
    d = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
    np.fill_diagonal(d, np.inf)
    assert d.min() - 2 * radius >= min_gap - 1e-9
    return pts


# ------------------------------------------------------------------ YAML output


def fmt(v):
    return "[" + ", ".join("%.3f" % x for x in v) + "]"


class SceneWriter:
    def __init__(self, name):
        self.name = name
        self.lines = []

    def comment(self, text):
        for line in text.strip("\n").split("\n"):
            self.lines.append(("# " + line).rstrip())

    def header(self, description, surface_z, floor_z, bmin, bmax, start, goal, start_rpy, goal_rpy):
        self.lines += [
            "name: %s" % self.name,
            'description: "%s"' % description,
            "surface_z: %.1f" % surface_z,
            "floor_z: %.1f" % floor_z,
            "bounds:",
            "  min: %s" % fmt(bmin),
            "  max: %s" % fmt(bmax),
            "planner:",
            "  d_min: %.1f" % D_MIN,
            "start: {position: %s, rpy_deg: %s}" % (fmt(start), fmt(start_rpy)),
            "goal:  {position: %s, rpy_deg: %s}" % (fmt(goal), fmt(goal_rpy)),
            "obstacles:",
        ]

    def mesh(self, name, file, position=(0, 0, 0), rpy=(0, 0, 0)):
        self.lines.append("  - {name: %s, type: mesh, file: %s, position: %s, rpy_deg: %s}" %
                          (name, file, fmt(position), fmt(rpy)))

    def box(self, name, size, position, rpy=(0, 0, 0)):
        self.lines.append("  - {name: %s, type: box, size: %s, position: %s, rpy_deg: %s}" %
                          (name, fmt(size), fmt(position), fmt(rpy)))

    def cylinder(self, name, radius, length, position, rpy=(0, 0, 0)):
        self.lines.append(
            "  - {name: %s, type: cylinder, radius: %.3f, length: %.3f, position: %s, rpy_deg: %s}"
            % (name, radius, length, fmt(position), fmt(rpy)))

    def write(self):
        with open(os.path.join(HERE, self.name + ".yaml"), "w") as f:
            f.write("# Generated by scenes/large/make_large_scenes.py: edit the script, not this file.\n")
            f.write("\n".join(self.lines) + "\n")


def pipe_on_seabed(w, terrain, name, p0, p1, radius):
    """A straight, level pipe from p0 to p1 (x, y) resting on the highest seabed along it (0.1 m
    embedded there), with free spans where the seabed dips below it."""
    x0, y0 = p0
    x1, y1 = p1
    length = float(np.hypot(x1 - x0, y1 - y0))
    samples = [terrain.height(x0 + t * (x1 - x0), y0 + t * (y1 - y0)) for t in np.linspace(0, 1, 21)]
    z = max(samples) + radius - 0.1
    yaw = np.degrees(np.arctan2(y1 - y0, x1 - x0))
    # A cylinder's axis is its z axis: pitch 90 lays it along x, then yaw turns it.
    w.cylinder(name, radius, length, ((x0 + x1) / 2, (y0 + y1) / 2, z), (0, 90, yaw))
    return z


def frame_on_seabed(w, terrain, name, cx, cy, sx, sy, height, yaw_deg, member=0.3):
    """A subsea protection frame: four legs and four top beams (boxes), standing on the seabed."""
    c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
    corners = [(-sx / 2, -sy / 2), (sx / 2, -sy / 2), (sx / 2, sy / 2), (-sx / 2, sy / 2)]
    base = max(terrain.max_height(cx + c * u - s * v, cy + s * u + c * v, 0.5) for u, v in corners)
    top = base + height
    for k, (u, v) in enumerate(corners):
        x, y = cx + c * u - s * v, cy + s * u + c * v
        foot = terrain.height(x, y) - 0.2
        w.box("%s_leg%d" % (name, k), (member, member, top - foot), (x, y, (top + foot) / 2), (0, 0, yaw_deg))
    w.box(name + "_beam_x0", (sx + member, member, member), (cx + s * sy / 2, cy - c * sy / 2, top), (0, 0, yaw_deg))
    w.box(name + "_beam_x1", (sx + member, member, member), (cx - s * sy / 2, cy + c * sy / 2, top), (0, 0, yaw_deg))
    w.box(name + "_beam_y0", (member, sy + member, member), (cx - c * sx / 2, cy - s * sx / 2, top), (0, 0, yaw_deg))
    w.box(name + "_beam_y1", (member, sy + member, member), (cx + c * sx / 2, cy + s * sx / 2, top), (0, 0, yaw_deg))
    return top


def wellhead_on_seabed(w, terrain, name, cx, cy):
    """A wellhead: a 0.5 m conductor housing, a 1.6 x 1.6 x 2.2 m tree block and a 3 x 3 m base."""
    base = terrain.max_height(cx, cy, 2.2)
    w.box(name + "_base", (3.0, 3.0, 0.6), (cx, cy, base + 0.1))
    w.cylinder(name + "_housing", 0.5, 1.5, (cx, cy, base + 1.1))
    w.box(name + "_tree", (1.6, 1.6, 2.2), (cx, cy, base + 2.9))
    return base + 4.0


def panel_on_seabed(w, terrain, name, cx, cy, width, height, yaw_deg):
    """A standing panel (e.g. a control or mattress panel), 0.3 m thick."""
    c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
    lo = min(terrain.height(cx + c * u, cy + s * u) for u in np.linspace(-width / 2, width / 2, 9))
    bottom = lo - 0.2
    hi = max(terrain.height(cx + c * u, cy + s * u) for u in np.linspace(-width / 2, width / 2, 9))
    top = hi + height
    w.box(name, (width, 0.3, top - bottom), (cx, cy, (top + bottom) / 2), (0, 0, yaw_deg))
    return top


def query(terrain, x, y, above):
    """A start or goal `above` metres over the highest seabed within 2 m of (x, y)."""
    return (x, y, terrain.max_height(x, y, 2.0) + above)


# ------------------------------------------------------------------ scenes


def terrain_fault():
    """60 x 60 m of the Jacksboro fault DEM as seabed (6,272 triangles, 4 m relief) with a
    pipeline, a protection frame over the route, a wellhead and a panel."""
    cells = 56
    t = dem_terrain("jacksboro_fault_dem.npz", "elevation", (100, 260, 150, 310), cells,
                    30.0, 30.0, -16.0, 4.0)
    tris = t.triangles()
    write_stl(os.path.join(MESH_DIR, "terrain_fault.stl"), tris, "terrain_fault seabed")
    w = SceneWriter("terrain_fault")
    start = query(t, -26.0, -4.0, 1.6)
    goal = query(t, 26.0, 5.0, 1.6)
    w.comment("""Terrain: 60 x 60 m of seabed from real elevation data (the Jacksboro fault DEM of
matplotlib's sample_data, rows 100-260, columns 150-310, resampled to %d x %d cells and rescaled
to 4 m of relief around z = -16), a single open height-field surface of %d triangles
(meshes/terrain_fault.stl). Site x, y in [-30, 30], floor z = -20 (below the seabed), surface 0;
d_min = 0.6 m.
Structures standing on the seabed near the start-goal line (start and goal 1.6 m above the
highest seabed within 2 m; the straight line clears the seabed but runs into the panel):
  * a 0.4 m pipeline crossing the site diagonally, resting on the seabed's high points;
  * a 10 x 6 x 3 m protection frame straddling the line at x = 0 (legs 0.3 m square; 10 m
    between its long legs, so the vehicle may pass through it below the 3 m beams or over it);
  * a wellhead (base 3 x 3 m, tree 1.6 m square, 4 m tall) at x = 12, just off the line;
  * a standing 8 x 3 m panel across the line at x = -12.""" % (cells, cells, len(tris)))
    seabed_min = float(t.h.min())
    w.header("Seabed from a real DEM (Jacksboro fault) with pipeline, frame, wellhead and panel",
             0.0, -20.0, (-30, -30, -20), (30, 30, 0), start, goal, (0, 0, 10), (0, 0, 10))
    w.mesh("seabed", "meshes/terrain_fault.stl")
    pipe_on_seabed(w, t, "pipeline", (-28.0, 20.0), (24.0, -27.0), 0.4)
    frame_on_seabed(w, t, "frame", 0.0, 0.5, 10.0, 6.0, 3.0, 10.0)
    wellhead_on_seabed(w, t, "wellhead", 12.0, 5.0)
    panel_on_seabed(w, t, "panel", -12.0, -2.0, 8.0, 3.0, 100.0)
    w.write()
    return seabed_min, len(tris)


def terrain_wreck():
    """60 x 60 m of the sea part of topobathy.npz (7,200 triangles, 3.5 m relief) with the
    wreck hull of scenes/meshes/wreck.stl resting on it, two pipes and a frame."""
    cells = 60
    t = dem_terrain("topobathy.npz", "topo", (5, 45, 2, 42), cells, 30.0, 30.0, -17.0, 3.5)
    tris = t.triangles()
    write_stl(os.path.join(MESH_DIR, "terrain_wreck.stl"), tris, "terrain_wreck seabed")
    w = SceneWriter("terrain_wreck")
    # Hull frame: x stern -> bow 0..18, beam 6, keel z = 0 (see scenes/meshes/make_wreck.py).
    # Placed across the route: stern at (2, -9), bow towards +y (yaw 90), keel buried 0.3 m
    # below the highest seabed under it.
    keel = max(t.max_height(2.0, y, 3.0) for y in np.linspace(-9.0, 9.0, 10)) - 0.3
    start = query(t, -26.0, 0.0, 1.8)
    goal = query(t, 26.0, 0.0, 1.8)
    w.comment("""Terrain: 60 x 60 m of seabed from real bathymetry (the ocean part of topobathy.npz of
matplotlib's sample_data, rows 5-45, columns 2-42, off Vancouver Island, resampled to %d x %d
cells and rescaled to 3.5 m of relief around z = -17), one open height-field surface of %d
triangles (meshes/terrain_wreck.stl). Site x, y in [-30, 30], floor z = -21, surface 0;
d_min = 0.6 m.
A wreck section (the hull of ../meshes/wreck.stl, 18 x 6 x 5 m, breached on both sides) rests
across the start-goal line at x = 2 with its bow to +y, keel buried 0.3 m (keel z = %.2f). Ways
across: over it (deck line about 5 m above the keel), round the bow or stern, or through the
4 x 3 m breach. Two pipes (0.3 and 0.5 m) cross the line at x = -14 and x = 15, and a
6 x 4 x 2.5 m frame stands at (-6, 6).""" % (cells, cells, len(tris), keel))
    w.header("Real bathymetry (topobathy) with a wreck section, pipes and a frame",
             0.0, -21.0, (-30, -30, -21), (30, 30, 0), start, goal, (0, 0, 0), (0, 0, 0))
    w.mesh("seabed", "meshes/terrain_wreck.stl")
    w.mesh("hull", "../meshes/wreck.stl", (2.0, -9.0, keel), (0, 0, 90))
    pipe_on_seabed(w, t, "pipe_a", (-14.0, -28.0), (-14.0, 28.0), 0.3)
    pipe_on_seabed(w, t, "pipe_b", (13.0, -28.0), (17.0, 28.0), 0.5)
    frame_on_seabed(w, t, "frame", -6.0, 6.0, 6.0, 4.0, 2.5, 0.0)
    w.write()
    return float(t.h.min()), len(tris)


def forest():
    """>= 100 full-height pillars over 44 x 24 m, every surface gap >= 2 (d_min + 0.40) = 2 m;
    start and goal 50 m apart on either side."""
    radius = 0.3
    min_gap = 2 * (D_MIN + BODY_RADIUS)
    pts = pillar_field((-22.0, 22.0), (-12.0, 12.0), 3.1, 8, radius, min_gap, [], seed=19)
    w = SceneWriter("forest")
    d = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
    np.fill_diagonal(d, np.inf)
    w.comment("""Dense forest: %d vertical pillars (r 0.3 m, floor to surface) in x in [-22, 22],
y in [-12, 12], a staggered lattice shaken at random (seed 19) keeping every surface gap
>= 2 (d_min + 0.40) = 2.0 m (smallest %.2f m): passable in any attitude everywhere, but the
straight line meets pillars. Site x in [-28, 28], y in [-14, 14], floor z = -10, surface 0;
d_min = 0.6 m. Start and goal 50 m apart at z = -5.""" % (len(pts), d.min() - 2 * radius))
    w.header("Dense forest of %d pillars, 50 m across" % len(pts), 0.0, -10.0, (-28, -14, -10),
             (28, 14, 0), (-25, 0, -5), (25, 0, -5), (0, 0, 0), (0, 0, 0))
    for k, (x, y) in enumerate(pts):
        w.cylinder("pillar_%03d" % k, radius, 10.4, (x, y, -5.0))
    w.write()
    return len(pts)


def survey_line():
    """A 200 m survey line along a corridor 12 m wide (the bounds) with one 0.15 m pillar per
    10 m^2, every gap >= 2.3 m."""
    radius = 0.15
    x_range = (-98.0, 98.0)
    area = (x_range[1] - x_range[0]) * 12.0
    keep = [((-100.0, 0.0), 2.0), ((100.0, 0.0), 2.0)]
    pts = pillar_field(x_range, (-5.9, 5.9), 4.0, 5, radius, 2.3, keep, seed=23)
    d = np.hypot(pts[:, None, 0] - pts[None, :, 0], pts[:, None, 1] - pts[None, :, 1])
    np.fill_diagonal(d, np.inf)
    w = SceneWriter("survey_line")
    w.comment("""Survey line: 200 m along a corridor 12 m wide (the bounds, y in [-6, 6]) filled with
%d thin pillars (r 0.15 m, floor to surface) over x in [-98, 98]: one per %.1f m^2, every
surface gap >= 2.3 m (smallest %.2f m); a staggered lattice of five rows shaken at random
(seed 23), so the straight line meets pillars all along. Floor z = -10, surface 0;
d_min = 0.6 m. Start and goal at z = -5, 200 m apart.""" % (len(pts), area / len(pts), d.min() - 2 * radius))
    w.header("200 m survey line through a 12 m pillar corridor (%d pillars)" % len(pts), 0.0,
             -10.0, (-102, -6, -10), (102, 6, 0), (-100, 0, -5), (100, 0, -5), (0, 0, 0), (0, 0, 0))
    for k, (x, y) in enumerate(pts):
        w.cylinder("pillar_%03d" % k, radius, 10.4, (x, y, -5.0))
    w.write()
    return len(pts), area / len(pts)


def mixed_site():
    """220 x 220 m of real bathymetry (topobathy, 12,800 triangles, 6 m relief) with structures
    and a jacket-leg cluster along a 200 m route."""
    cells = 80
    t = dem_terrain("topobathy.npz", "topo", (0, 60, 0, 60), cells, 110.0, 110.0, -22.0, 6.0)
    tris = t.triangles()
    write_stl(os.path.join(MESH_DIR, "mixed_site.stl"), tris, "mixed_site seabed")
    w = SceneWriter("mixed_site")
    start = query(t, -100.0, -20.0, 2.0)
    goal = query(t, 100.0, 20.0, 2.0)
    w.comment("""Large mixed site: 220 x 220 m of seabed from real bathymetry (topobathy.npz of
matplotlib's sample_data, rows 0-60, columns 0-60, resampled to %d x %d cells and rescaled to 6 m
of relief around z = -22), one open height-field surface of %d triangles (meshes/mixed_site.stl).
Site x, y in [-110, 110], floor z = -28, surface 0; d_min = 0.6 m.
Start (-100, -20) and goal (100, 20), 2 m above the seabed, 204 m apart; along the way:
a pipeline crossing the route at x = -70, a 12 x 8 x 3 m frame at x = -40, the wreck hull of
../meshes/wreck.stl across the route at x = -10, a wellhead at x = 20, a jacket of 4 x 4 legs
(r 0.6 m, 6 m apart, floor to surface) at x = 45, a panel at x = 70 and a second pipeline at
x = 85.""" % (cells, cells, len(tris)))
    w.header("220 x 220 m real bathymetry with pipelines, frame, wreck, wellhead, jacket, panel",
             0.0, -28.0, (-110, -110, -28), (110, 110, 0), start, goal, (0, 0, 11), (0, 0, 11))
    w.mesh("seabed", "meshes/mixed_site.stl")

    def line_y(x):
        return -20.0 + 40.0 * (x + 100.0) / 200.0

    pipe_on_seabed(w, t, "pipeline_a", (-80.0, -100.0), (-60.0, 100.0), 0.4)
    frame_on_seabed(w, t, "frame", -40.0, line_y(-40.0), 12.0, 8.0, 3.0, 11.0)
    keel = max(t.max_height(-10.0, y, 3.0) for y in np.linspace(line_y(-10) - 9, line_y(-10) + 9, 10)) - 0.3
    w.mesh("hull", "../meshes/wreck.stl", (-10.0, line_y(-10.0) - 9.0, keel), (0, 0, 90))
    wellhead_on_seabed(w, t, "wellhead", 20.0, line_y(20.0) + 1.0)
    for i in range(4):
        for j in range(4):
            x, y = 36.0 + 6.0 * i, line_y(45.0) - 9.0 + 6.0 * j
            foot = t.height(x, y) - 0.3
            w.cylinder("jacket_leg_%d%d" % (i, j), 0.6, -foot + 0.2, (x, y, foot / 2 + 0.1))
    panel_on_seabed(w, t, "panel", 70.0, line_y(70.0), 8.0, 3.0, 101.0)
    pipe_on_seabed(w, t, "pipeline_b", (80.0, -100.0), (90.0, 100.0), 0.5)
    w.write()
    return float(t.h.min()), len(tris)


def main():
    os.makedirs(MESH_DIR, exist_ok=True)
    print("terrain_fault: seabed min %.2f, %d triangles" % terrain_fault())
    print("terrain_wreck: seabed min %.2f, %d triangles" % terrain_wreck())
    print("forest: %d pillars" % forest())
    print("survey_line: %d pillars, %.1f m^2 each" % survey_line())
    print("mixed_site: seabed min %.2f, %d triangles" % mixed_site())


if __name__ == "__main__":
    main()
