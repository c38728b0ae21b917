"""Times the authors' FWP-C (Malvido Fresnillo et al.'s own code, forward propagation with the
self-critique) on one photo of a harness spec, as their TAU_supervisor.py runs it: read, crop
and resize, segmentation, propagation, critique, fit. Their code is not part of this project:
`authors_dir` is a checkout of github.com/pablomalvido/DLO_shape_estimator_TAU.

    python3 authors_fwp_c.py AUTHORS_DIR SPEC.harness.json PHOTO

Prints one JSON line: seconds, critique iterations, and each cable's curve in photo pixels
(x, y), mapped back from their resized crop as their preprocessing made it.
"""
import contextlib
import io
import json
import math
import sys
import time
import types

authors_dir, spec_path, photo_path = sys.argv[1:4]
sys.path.insert(0, authors_dir)
try:
    import TAU_backward_propagation  # noqa: F401
except ImportError:
    # FWP-C never calls BWP; the supervisor only constructs it.
    placeholder = types.ModuleType("TAU_backward_propagation")
    placeholder.TAUBackwardPropagation = lambda mm_per_pixel: None
    sys.modules["TAU_backward_propagation"] = placeholder
import cv2 as cv

cv.imshow = lambda *args, **kwargs: None  # their supervisor shows windows; headless here
import TAU_supervisor as supervisor

supervisor.show_imgs = False

spec = json.load(open(spec_path))
bgr = [list(reversed(c["color_rgb"])) for c in spec["cables"]]
distinct = [c for i, c in enumerate(bgr) if c not in bgr[:i]]
# Their corners are [row, col], the connector's lower corner first (as their __main__ gives it).
corners = sorted(([c[1], c[0]] for c in (spec["connector"]["first_corner"], spec["connector"]["second_corner"])), reverse=True)
lengths = [c.get("length_mm", 550) for c in spec["cables"]]
supervisor.n_cables = len(bgr)  # their DLO_estimator reads the module's global

t0 = time.perf_counter()
img = cv.imread(photo_path)
log = io.StringIO()
with contextlib.redirect_stdout(log):
    estimator = supervisor.DLO_estimator(img=img, all_colors=distinct, color_order=bgr, con_points=corners, cable_D=spec["cable_diameter_mm"], con_dim=spec["connector"]["width_mm"], cable_lengths=lengths, pixel_D=4)
    curves = estimator.exec(True, True)
seconds = time.perf_counter() - t0

# TAUPreprocessing's crop and scale, to put their curves back into photo pixels.
mm_per_px = spec["connector"]["width_mm"] / math.dist(corners[0], corners[1])
scale = (spec["cable_diameter_mm"] / mm_per_px) / 4
min_col = max(min(corners[0][1], corners[1][1]) - 15, 0)
photo_curves = [[[col * scale + min_col, row * scale] for row, col in curve] for curve in curves]
print(json.dumps({"seconds": seconds, "iterations": log.getvalue().count("calculating (iteration"), "curves": photo_curves}))
