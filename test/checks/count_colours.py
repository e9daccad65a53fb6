#!/usr/bin/env python3
"""Count the pixels of given colours in an image (used by the rviz checks).

    count_colours.py IMAGE RRGGBB [RRGGBB ...] [--tolerance N] [--inside|--outside RRGGBB]

Prints one count per colour on one line: pixels whose every channel is within N (default 40)
of that colour. --inside / --outside BG counts only inside / outside the box filled by the
background colour BG (exactly, +-2): the Capture Monitor panel's plots (#181a21), so that the
panel's curves and the 3-D view's paths, drawn in the same colours, are counted apart. The box
is the longest run of columns, then of rows, in which at least a fifth of the pixels are BG,
gaps of a few (grid lines) bridged (stray BG-coloured pixels of the 3-D view do not move it);
no such run: an empty box. The image is read through ImageMagick's `convert` as a binary PPM, so any
format it knows works and nothing beyond numpy is needed.
"""
import re
import subprocess
import sys

import numpy as np


def read_rgb(path):
    ppm = subprocess.run(["convert", path, "-depth", "8", "ppm:-"], check=True,
                         stdout=subprocess.PIPE).stdout
    # P6 header: magic, width, height, maxval, then exactly one whitespace byte before the data.
    m = re.match(rb"P6\s+(\d+)\s+(\d+)\s+(\d+)\s", ppm)
    if not m:
        raise ValueError("not a binary PPM")
    w, h, maxval = (int(g) for g in m.groups())
    if maxval != 255:
        raise ValueError("expected 8-bit PPM")
    data = np.frombuffer(ppm[m.end():m.end() + w * h * 3], dtype=np.uint8)
    return data.reshape(h, w, 3).astype(np.int16)


def longest_run(mask, gap=4):
    """[begin, end) of the longest run of True in a 1-D mask, gaps of up to `gap` False
    bridged (a grid line across the plots); (0, 0) when none."""
    mask = list(mask)
    i = 0
    while i < len(mask):  # bridge short gaps between two True
        if not mask[i] and i > 0 and mask[i - 1]:
            j = i
            while j < len(mask) and not mask[j]:
                j += 1
            if j < len(mask) and j - i <= gap:
                mask[i:j] = [True] * (j - i)
            i = j
        else:
            i += 1
    best, start = (0, 0), None
    for i, v in enumerate(mask + [False]):
        if v and start is None:
            start = i
        elif not v and start is not None:
            if i - start > best[1] - best[0]:
                best = (start, i)
            start = None
    return best


def panel_box(img, hexrgb):
    """(r0, r1, c0, c1) of the box filled by the colour hexrgb (see the module doc)."""
    target = np.array([int(hexrgb[k:k + 2], 16) for k in (0, 2, 4)], dtype=np.int16)
    bg = np.all(np.abs(img - target) <= 2, axis=2)
    c0, c1 = longest_run(bg.mean(axis=0) >= 0.2)
    r0, r1 = longest_run(bg[:, c0:c1].mean(axis=1) >= 0.2) if c1 > c0 else (0, 0)
    return r0, r1, c0, c1


def take_option(argv, name):
    if name not in argv:
        return None
    i = argv.index(name)
    value = argv[i + 1]
    del argv[i:i + 2]
    return value


def main(argv):
    tol = int(take_option(argv, "--tolerance") or 40)
    inside = take_option(argv, "--inside")
    outside = take_option(argv, "--outside")
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    img = read_rgb(argv[1])
    region = np.ones(img.shape[:2], dtype=bool)
    if inside or outside:
        r0, r1, c0, c1 = panel_box(img, inside or outside)
        box = np.zeros_like(region)
        box[r0:r1, c0:c1] = True
        region = box if inside else ~box
    counts = []
    for hexrgb in argv[2:]:
        target = np.array([int(hexrgb[k:k + 2], 16) for k in (0, 2, 4)], dtype=np.int16)
        close = np.all(np.abs(img - target) <= tol, axis=2) & region
        counts.append(int(close.sum()))
    print(" ".join(str(c) for c in counts))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
