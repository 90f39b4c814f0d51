"""Reads a C3D input and the C3D fbm wrote over it with ezc3d (an independent reader), for
tests/tests/c3d_over.rs. Usage: c3d_over.py INPUT OUTPUT FIRST N: the output holds the input's
frames FIRST.. FIRST+N-1 (0-based). Prints JSON: whether the analog samples of those frames,
the parameter groups and names and the events are the input's, the largest change of a
sample present in both, the fourth words (residuals) of the samples the output filled, and
the counts of missing samples before and after."""
import json
import sys

import ezc3d
import numpy as np

a, b = ezc3d.c3d(sys.argv[1]), ezc3d.c3d(sys.argv[2])
first, n = int(sys.argv[3]), int(sys.argv[4])
aa, ab = a["data"]["analogs"], b["data"]["analogs"]
per = aa.shape[2] // max(1, a["header"]["points"]["last_frame"] - a["header"]["points"]["first_frame"] + 1)
analog_same = bool(np.array_equal(aa[:, :, first * per:(first + n) * per], ab, equal_nan=True))
names = lambda c: sorted((g, p) for g in c["parameters"] if isinstance(c["parameters"][g], dict)
                         for p in c["parameters"][g] if p != "__METADATA__")
skip = {("POINT", "FRAMES"), ("TRIAL", "ACTUAL_START_FIELD"), ("TRIAL", "ACTUAL_END_FIELD"),
        ("POINT", "DATA_START")}
values_same = all(
    np.array_equal(np.asarray(a["parameters"][g][p]["value"]), np.asarray(b["parameters"][g][p]["value"]))
    for g, p in names(a) if (g, p) not in skip and "value" in a["parameters"][g][p])
pa, pb = a["data"]["points"][:3, :, first:first + n], b["data"]["points"][:3]
ra = a["data"]["meta_points"]["residuals"][0, :, first:first + n]
rb = b["data"]["meta_points"]["residuals"][0]
# Missing: a coordinate NaN (ezc3d's reading of a negative fourth word) or exactly (0, 0, 0),
# the rule that matches every file of the shared data (../shared/C3D.md).
gone = lambda p: np.isnan(p).any(axis=0) | (p == 0).all(axis=0)
ma, mb = gone(pa), gone(pb)
both = ~ma & ~mb
filled = ma & ~mb
print(json.dumps({
    "analog_same": analog_same,
    "analog_samples": int(ab.size),
    "parameters_same": names(a) == names(b) and values_same,
    "frames": int(pb.shape[2]),
    "first_frame": int(b["header"]["points"]["first_frame"]),
    "largest_change": float(np.abs(pa[:, both] - pb[:, both]).max()) if both.any() else 0.0,
    "residuals_kept": bool(np.array_equal(ra[both], rb[both])),
    "filled": int(filled.sum()),
    "filled_residuals": sorted(set(float(r) for r in rb[filled])),
    "missing_before": int(ma.sum()),
    "missing_after": int(mb.sum()),
}))
