#!/usr/bin/python3
"""Writes the image sets of the recommendation study (docs/recommendation.md): 256x256 grey
crops of Debian's visp-images-data photographs and renderings, split into two disjoint sets:

  OUT/train/    images the predictor was developed on (spectrum fit, predictor choice)
  OUT/heldout/  images used only for the final checks (pick within 5 %, paired t-tests)

The crops alternate between the two sets in the order of the list below, so both sets hold
every kind of scene (portraits, painting, test chart, rendered objects, tags, grids) and no
crop appears in both. Deterministic: the same list gives the same files.

Usage: erfinv_image_set.py OUT [--root /usr/share/visp-images-data/ViSP-images]
"""
import argparse
import os
import sys

from PIL import Image

SIZE = 256
# (file under the ViSP-images root, [(left, top) of each crop]) - offsets in pixels.
CROPS = [
    ("Solvay/Solvay_conference_1927_Version2_2126x1463.png",
     [(100, 150), (500, 150), (900, 150), (1300, 150), (1700, 150),
      (100, 600), (500, 600), (900, 600), (1300, 600), (1700, 600),
      (300, 1050), (800, 1050), (1300, 1050), (1750, 1050)]),
    ("Klimt/Klimt.png", [(0, 0), (300, 0), (0, 300), (300, 300), (150, 150)]),
    ("mire/mire.pgm", [(100, 100), (700, 100), (100, 700), (700, 700)]),
    ("mbt-depth/Castle-simu/Images/Image_0001.pgm", [(100, 100), (380, 100)]),
    ("mbt-depth/Castle-simu/Images/Image_0040.pgm", [(100, 200), (380, 200)]),
    ("cube/image.0000.pgm", [(0, 0), (128, 32)]),
    ("mire-2/image.0001.pgm", [(0, 0), (128, 32)]),
    ("AprilTag/benchmark/1920x1080/tag36_11_1920x1080.png", [(600, 300), (1100, 500)]),
    ("calibration/grid36-01.pgm", [(100, 100), (300, 200)]),
    ("ellipse-1/image.0001.pgm", [(0, 0), (109, 0)]),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--root", default="/usr/share/visp-images-data/ViSP-images")
    a = ap.parse_args()
    sets = {"train": os.path.join(a.out, "train"), "heldout": os.path.join(a.out, "heldout")}
    for d in sets.values():
        os.makedirs(d, exist_ok=True)
    k = 0
    for rel, offsets in CROPS:
        path = os.path.join(a.root, rel)
        if not os.path.isfile(path):
            sys.exit(f"erfinv_image_set: {path} is missing (Debian package visp-images-data)")
        img = Image.open(path).convert("L")
        stem = os.path.splitext(os.path.basename(rel))[0]
        for left, top in offsets:
            if left + SIZE > img.width or top + SIZE > img.height:
                sys.exit(f"erfinv_image_set: crop ({left}, {top}) {SIZE}px leaves {path} "
                         f"({img.width}x{img.height})")
            crop = img.crop((left, top, left + SIZE, top + SIZE))
            which = "train" if k % 2 == 0 else "heldout"
            crop.save(os.path.join(sets[which], f"{k:02d}_{stem}_{left}_{top}.png"))
            k += 1
    print(f"erfinv_image_set: {k} crops of {SIZE}x{SIZE} px: "
          f"{(k + 1) // 2} in {sets['train']}, {k // 2} in {sets['heldout']}")


if __name__ == "__main__":
    main()
