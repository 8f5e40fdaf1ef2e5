#!/usr/bin/python3
"""Generate scenes/meshes/wreck.stl: an open, broken ship hull for scenes/wreck.yaml.

Run from anywhere with Debian's Python:  /usr/bin/python3 scenes/meshes/make_wreck.py
Writes a binary STL next to this script (about 13 kB). Deterministic: no randomness.

Hull frame (metres): x from the stern (x = 0) to the bow (x = LENGTH), y to port/starboard
(beam 2 * HALF_BEAM), z from the keel (z = 0) up to the deck line (z = HEIGHT).

Geometry (a single-sided surface, no plate thickness):
  * cross-section: vertical sides from z = BILGE_Z to the deck line, a chine down to a flat keel
    of half-width KEEL_HALF_WIDTH; the deck is open (a hold you can swim into from above);
  * the bow (x > TAPER_START) narrows to a point following an ellipse;
  * a flat transom closes the stern;
  * a short forecastle deck covers x >= FORECASTLE_START;
  * both sides are breached by the same rectangular hole, x in HOLE_X, z in HOLE_Z, so a vehicle
    can swim through the hull from side to side (4 m long x 3 m tall: fits the Aqua2 body with
    d_min = 0.6 m on every side, see wreck.yaml).
"""
import os
import struct

import numpy as np

LENGTH = 18.0
HALF_BEAM = 3.0
HEIGHT = 5.0
BILGE_Z = 1.0
KEEL_HALF_WIDTH = 1.8
TAPER_START = 12.0
FORECASTLE_START = 14.0
HOLE_X = (4.5, 8.5)
HOLE_Z = (1.5, 4.5)
# Few, large triangles keep FCL distance queries cheap: stations only where the shape changes
# (hole edges, taper, forecastle) and every 0.5 m along the curved bow; side rows only at the
# hole's top and bottom edges.
STATIONS = [0.0, 1.5, 3.0, HOLE_X[0], 6.5, HOLE_X[1], 10.25, TAPER_START, 13.0,
            FORECASTLE_START, 15.0, 16.0, 17.0, 17.5, LENGTH]
SIDE_ROWS_Z = [HEIGHT, HOLE_Z[1], HOLE_Z[0], BILGE_Z]  # deck line down to the chine


def beam_factor(x):
    """Half-beam scale at station x: 1 aft of TAPER_START, elliptic taper to 0 at the bow."""
    if x <= TAPER_START:
        return 1.0
    u = min(1.0, (x - TAPER_START) / (LENGTH - TAPER_START))
    return float(np.sqrt(max(0.0, 1.0 - u * u)))


def section_points():
    """Cross-section polyline from the -y deck edge round the keel to the +y deck edge, as (y, z)
    for a unit beam factor."""
    side_z = SIDE_ROWS_Z
    port = [(-HALF_BEAM, z) for z in side_z]
    keel = [(-KEEL_HALF_WIDTH, 0.0), (KEEL_HALF_WIDTH, 0.0)]
    starboard = [(HALF_BEAM, z) for z in side_z[::-1]]
    return port + keel + starboard


def in_hole(x0, x1, za, zb, on_side):
    xc, zc = 0.5 * (x0 + x1), 0.5 * (za + zb)
    return on_side and HOLE_X[0] < xc < HOLE_X[1] and HOLE_Z[0] < zc < HOLE_Z[1]


def build():
    section = section_points()
    stations = STATIONS
    tris = []

    def point(x, y, z):
        return np.array([x, beam_factor(x) * y, z])

    # Shell: quads between consecutive stations and consecutive section points.
    for x0, x1 in zip(stations[:-1], stations[1:]):
        for (ya, za), (yb, zb) in zip(section[:-1], section[1:]):
            on_side = abs(ya) == HALF_BEAM and abs(yb) == HALF_BEAM
            if in_hole(x0, x1, min(za, zb), max(za, zb), on_side):
                continue
            p00, p01 = point(x0, ya, za), point(x0, yb, zb)
            p10, p11 = point(x1, ya, za), point(x1, yb, zb)
            tris += [(p00, p10, p11), (p00, p11, p01)]

    # Transom: fan from the centre of the (convex) stern section, closed by the deck line.
    centre = np.array([0.0, 0.0, 0.5 * HEIGHT])
    ring = [point(0.0, y, z) for y, z in section] + [point(0.0, section[0][0], section[0][1])]
    for a, b in zip(ring[:-1], ring[1:]):
        tris.append((centre, b, a))

    # Forecastle deck at z = HEIGHT, strips between stations.
    for x0, x1 in zip(stations[:-1], stations[1:]):
        if x0 < FORECASTLE_START - 1e-9:
            continue
        a0, b0 = point(x0, -HALF_BEAM, HEIGHT), point(x0, HALF_BEAM, HEIGHT)
        a1, b1 = point(x1, -HALF_BEAM, HEIGHT), point(x1, HALF_BEAM, HEIGHT)
        tris += [(a0, b0, b1), (a0, b1, a1)]

    # Drop degenerate triangles (the bow tip collapses to a line).
    out = []
    for t in tris:
        n = np.cross(t[1] - t[0], t[2] - t[0])
        if np.linalg.norm(n) > 1e-9:
            out.append(t)
    return out


def write_binary_stl(path, tris):
    with open(path, "wb") as f:
        f.write(b"aquanav wreck hull (scenes/meshes/make_wreck.py)".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for a, b, c in tris:
            n = np.cross(b - a, c - a)
            n = n / np.linalg.norm(n)
            f.write(struct.pack("<12fH", *n, *a, *b, *c, 0))


if __name__ == "__main__":
    triangles = build()
    out_path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "wreck.stl")
    write_binary_stl(out_path, triangles)
    print("%s: %d triangles, %d bytes" % (out_path, len(triangles), os.path.getsize(out_path)))
