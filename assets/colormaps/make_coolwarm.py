#!/usr/bin/env python3
"""Writes coolwarm.csv: Moreland's diverging "cool to warm" map (K. Moreland, "Diverging Color Maps
for Scientific Visualization", ISVC 2009), 256 entries, computed from its definition.

The two end colours are interpolated in Moreland's Msh space (polar CIELAB), through an unsaturated
white point of magnitude 88, so that lightness rises linearly to the middle and falls again: equal
steps of the value read as equal steps of colour on both sides. Pure Python, no dependencies:
    python3 assets/colormaps/make_coolwarm.py > assets/colormaps/coolwarm.csv
"""
import math

# D65 reference white of CIELAB, as in Moreland's paper.
WHITE = (0.9505, 1.0, 1.089)


def srgb_to_linear(c):
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def linear_to_srgb(c):
    return 12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055


def rgb_to_lab(rgb):
    r, g, b = (srgb_to_linear(c) for c in rgb)
    xyz = (0.4124 * r + 0.3576 * g + 0.1805 * b,
           0.2126 * r + 0.7152 * g + 0.0722 * b,
           0.0193 * r + 0.1192 * g + 0.9505 * b)
    f = [v / w for v, w in zip(xyz, WHITE)]
    f = [v ** (1 / 3) if v > 0.008856 else 7.787 * v + 16 / 116 for v in f]
    return (116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2]))


def lab_to_rgb(lab):
    L, a, b = lab
    fy = (L + 16) / 116
    f = (a / 500 + fy, fy, fy - b / 200)
    xyz = [w * (v ** 3 if v ** 3 > 0.008856 else (v - 16 / 116) / 7.787) for v, w in zip(f, WHITE)]
    x, y, z = xyz
    lin = (3.2406 * x - 1.5372 * y - 0.4986 * z,
           -0.9689 * x + 1.8758 * y + 0.0415 * z,
           0.0557 * x - 0.2040 * y + 1.0570 * z)
    return tuple(min(1.0, max(0.0, linear_to_srgb(c))) for c in lin)


def lab_to_msh(lab):
    L, a, b = lab
    m = math.sqrt(L * L + a * a + b * b)
    return (m, math.acos(L / m) if m > 0 else 0.0, math.atan2(b, a))


def msh_to_lab(msh):
    m, s, h = msh
    return (m * math.cos(s), m * math.sin(s) * math.cos(h), m * math.sin(s) * math.sin(h))


def adjust_hue(msh, m_unsat):
    """Hue to give the unsaturated end so the path spins away from purple (Moreland, Sec. 4)."""
    m, s, h = msh
    if m >= m_unsat:
        return h
    spin = s * math.sqrt(m_unsat * m_unsat - m * m) / (m * math.sin(s))
    return h + spin if h > -math.pi / 3 else h - spin


def interpolate(rgb1, rgb2, t):
    msh1, msh2 = lab_to_msh(rgb_to_lab(rgb1)), lab_to_msh(rgb_to_lab(rgb2))
    # Distinct saturated hues: pass through white in the middle.
    if msh1[1] > 0.05 and msh2[1] > 0.05 and abs(msh1[2] - msh2[2]) > math.pi / 3:
        mid = max(msh1[0], msh2[0], 88.0)
        if t < 0.5:
            msh2, t = (mid, 0.0, 0.0), 2 * t
        else:
            msh1, t = (mid, 0.0, 0.0), 2 * t - 1
    if msh1[1] < 0.05 and msh2[1] > 0.05:
        msh1 = (msh1[0], msh1[1], adjust_hue(msh2, msh1[0]))
    elif msh2[1] < 0.05 and msh1[1] > 0.05:
        msh2 = (msh2[0], msh2[1], adjust_hue(msh1, msh2[0]))
    msh = tuple((1 - t) * p + t * q for p, q in zip(msh1, msh2))
    return lab_to_rgb(msh_to_lab(msh))


COOL = (59 / 255, 76 / 255, 192 / 255)
WARM = (180 / 255, 4 / 255, 38 / 255)

if __name__ == "__main__":
    print("# coolwarm: Moreland (2009) diverging map, 256 sRGB entries in [0,1]; made by make_coolwarm.py")
    for i in range(256):
        r, g, b = interpolate(COOL, WARM, i / 255)
        print(f"{r:.6f},{g:.6f},{b:.6f}")
