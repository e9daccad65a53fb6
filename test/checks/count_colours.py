#!/usr/bin/env python3
"""Count the pixels of given colours in an image (used by the rviz checks).

    count_colours.py IMAGE RRGGBB [RRGGBB ...] [--tolerance N]

Prints one count per colour on one line: pixels whose every channel is within N (default 40)
of that colour. The image is read through ImageMagick's `convert` as a binary PPM, so any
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


def main(argv):
    tol = 40
    if "--tolerance" in argv:
        i = argv.index("--tolerance")
        tol = int(argv[i + 1])
        del argv[i:i + 2]
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    img = read_rgb(argv[1])
    counts = []
    for hexrgb in argv[2:]:
        target = np.array([int(hexrgb[k:k + 2], 16) for k in (0, 2, 4)], dtype=np.int16)
        close = np.all(np.abs(img - target) <= tol, axis=2)
        counts.append(int(close.sum()))
    print(" ".join(str(c) for c in counts))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
