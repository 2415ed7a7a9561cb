#!/usr/bin/env python3
"""Draws a field of an axisymmetric forge-sim snapshot (a .vtu file of DIR/particles/) as an SVG:
the billet's meridian section, mirrored about the axis so that the whole section shows, each
particle a square of the lattice spacing at its current position, coloured by the field, with a
colour bar in the field's units. Python's standard library only.

    python3 scripts/field-picture.py DIR/particles/000010.vtu OUT.svg [--field plastic_strain]
        [--title TEXT]
"""
import argparse
import math
import sys
import xml.etree.ElementTree as ET

# Viridis at 9 stops (matplotlib's), interpolated linearly.
VIRIDIS = [(68, 1, 84), (71, 44, 122), (59, 81, 139), (44, 113, 142), (33, 144, 141),
           (39, 173, 129), (92, 200, 99), (170, 220, 50), (253, 231, 37)]


def colour(t):
    t = min(1.0, max(0.0, t)) * (len(VIRIDIS) - 1)
    i = min(int(t), len(VIRIDIS) - 2)
    f = t - i
    c = [round(a + (b - a) * f) for a, b in zip(VIRIDIS[i], VIRIDIS[i + 1])]
    return "#%02x%02x%02x" % tuple(c)


def read_vtu(path, field):
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        sys.exit(f"field-picture: cannot read {path}: {e}")
    arrays = {}
    for a in root.iter("DataArray"):
        arrays[a.get("Name")] = ([float(v) for v in a.text.split()], int(a.get("NumberOfComponents", "1")))
    for need in ("Points", "displacement_m", field):
        if need not in arrays and need != "Points":
            sys.exit(f"field-picture: {path} has no point array '{need}'; it has: {', '.join(sorted(arrays))}")
    points = next(root.iter("Points")).find("DataArray")
    xyz = [float(v) for v in points.text.split()]
    values, components = arrays[field]
    if components != 1:
        sys.exit(f"field-picture: {path}: '{field}' has {components} components; expected a scalar field")
    # Axisymmetric snapshots hold (r, 0, z).
    return [(xyz[3 * i], xyz[3 * i + 2]) for i in range(len(xyz) // 3)], values


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("vtu")
    p.add_argument("svg")
    p.add_argument("--field", default="plastic_strain", help="point array to colour by (default plastic_strain)")
    p.add_argument("--title", default="", help="title line above the picture")
    a = p.parse_args()
    pts, values = read_vtu(a.vtu, a.field)
    if not pts:
        sys.exit(f"field-picture: {a.vtu} has no particles")
    # The spacing: the smallest distance between the first particle and the others.
    x0 = pts[0]
    dx = min(math.dist(x0, q) for q in pts[1:]) if len(pts) > 1 else 1e-3
    r_max = max(r for r, _ in pts) + dx
    z_max = max(z for _, z in pts) + dx
    lo, hi = min(values), max(values)
    span = hi - lo if hi > lo else 1.0
    scale = 600.0 / (2 * r_max)  # px per m
    width, height = 2 * r_max * scale, z_max * scale
    m, bar = 40, 60
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width + 2 * m + bar:.0f}" height="{height + 2 * m + 30:.0f}" '
           'font-family="sans-serif" font-size="13">', '<rect width="100%" height="100%" fill="white"/>']
    if a.title:
        out.append(f'<text x="{m}" y="22">{a.title}</text>')
    s = dx * scale
    for (r, z), v in zip(pts, values):
        c = colour((v - lo) / span)
        for side in (-1, 1):
            x = m + (r_max + side * r) * scale - s / 2
            y = m + 20 + (z_max - z) * scale - s / 2
            out.append(f'<rect x="{x:.2f}" y="{y:.2f}" width="{s:.2f}" height="{s:.2f}" fill="{c}"/>')
    # Axis, dies and a scale.
    axis_x = m + r_max * scale
    out.append(f'<line x1="{axis_x:.1f}" y1="{m + 10}" x2="{axis_x:.1f}" y2="{m + 30 + height:.1f}" stroke="#888" stroke-dasharray="4 4"/>')
    out.append(f'<text x="{m}" y="{m + height + 45:.0f}">r: {-r_max * 1e3:.1f} .. {r_max * 1e3:.1f} mm, '
               f'height {z_max * 1e3:.2f} mm (dashed: the axis)</text>')
    # Colour bar.
    bx, by, bh = m + width + 20, m + 20, height
    for k in range(50):
        y = by + bh * (1 - (k + 1) / 50)
        out.append(f'<rect x="{bx:.1f}" y="{y:.2f}" width="16" height="{bh / 50 + 0.5:.2f}" fill="{colour((k + 0.5) / 50)}"/>')
    unit = " [-]" if a.field == "plastic_strain" else ""
    out.append(f'<text x="{bx - 10:.0f}" y="{by - 6:.0f}">{a.field}{unit}</text>')
    out.append(f'<text x="{bx + 20:.0f}" y="{by + 10:.0f}">{hi:.3g}</text>')
    out.append(f'<text x="{bx + 20:.0f}" y="{by + bh:.0f}">{lo:.3g}</text>')
    out.append("</svg>")
    with open(a.svg, "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
