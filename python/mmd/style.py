"""mmd's one visual language in Python: the colours of each role, the
series colours and the words on axes and legends, equal to
host/picture/style.c and style.h (test_python checks them against
mmd_style_css() and style.h's MMD_WORD_* strings)."""

# Okabe-Ito: black, orange, sky blue, bluish green, yellow, blue,
# vermillion, reddish purple.  In style.c's order (enum mmd_style_role).
ROLES = {
    "ink": (0, 0, 0),
    "note": (70, 70, 70),
    "warn": (213, 94, 0),
    "grid": (225, 225, 225),
    "axis": (150, 150, 150),
    "delta": (0, 114, 178),
    "beta": (213, 94, 0),
    "trim": (0, 0, 0),
    "front": (0, 158, 115),
    "rear": (204, 121, 167),
    "maxay": (230, 159, 0),
    "path": (230, 159, 0),
    "cone": (0, 0, 0),
}

# The k-th curve of a compare or a study (cycling).
SERIES = [(0, 114, 178), (213, 94, 0), (0, 158, 115), (204, 121, 167),
          (230, 159, 0), (86, 180, 233), (0, 0, 0), (120, 120, 120)]

# style.h's MMD_WORD_*, by their names in lower case.
WORDS = {
    "ay": "AY [g]",
    "ax": "AX [g]",
    "cn": "CN = N/(W·l)",
    "delta_lines": "δ-lines (road-wheel steer)",
    "beta_lines": "β-lines (sideslip)",
    "trim": "trim (CN = 0)",
    "front": "front saturation",
    "rear": "rear saturation",
    "maxay": "max AY",
    "maneuver": "maneuver",
    "time": "t [s]",
    "x": "x [m]",
    "y": "y [m]",
}


def rgb_hex(rgb):
    """'#rrggbb' of an (r, g, b) triple of 0..255."""
    return "#%02x%02x%02x" % rgb


def series(k):
    """The k-th series colour as '#rrggbb'."""
    return rgb_hex(SERIES[k % len(SERIES)])


def css():
    """The CSS custom properties mmd_style_css() writes (--mmd-ink:#000000;
    ... --mmd-series-0:...;), from these tables."""
    return "".join("--mmd-%s:%s;" % (name, rgb_hex(c)) for name, c in ROLES.items()) + \
        "".join("--mmd-series-%d:%s;" % (k, rgb_hex(c)) for k, c in enumerate(SERIES))
