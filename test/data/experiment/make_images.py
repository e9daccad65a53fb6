#!/usr/bin/python3
"""Makes the tiny test image set of the erfinv_experiment tests: four 64x64 8-bit
"dead leaves" images (random occluding discs, a standard model of natural-image statistics
with edges at all scales). Deterministic; rerun to regenerate the PNGs beside this file."""
import os

import numpy as np
from PIL import Image

SIZE = 64
here = os.path.dirname(os.path.abspath(__file__))
for k in range(4):
    rng = np.random.default_rng(1000 + k)
    img = np.full((SIZE, SIZE), 0.5)
    yy, xx = np.mgrid[0:SIZE, 0:SIZE]
    for _ in range(300):
        r = 2.0 + 20.0 * rng.random() ** 3  # many small leaves, a few large
        cx, cy = rng.uniform(-r, SIZE + r, 2)
        img[(xx - cx) ** 2 + (yy - cy) ** 2 <= r * r] = rng.uniform(0.05, 0.95)
    q = np.round(img * 255).astype(np.uint8)
    Image.fromarray(q, "L").save(os.path.join(here, f"leaves_{k}.png"))
