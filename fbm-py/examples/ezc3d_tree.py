"""Reads a C3D file with ezc3d, passes its arrays to fbm.infer and prints the tree.

    python fbm-py/examples/ezc3d_tree.py walk.c3d
"""

import sys
from pathlib import Path

import ezc3d
import numpy as np

import fbm

SCALE_TO_MM = {"mm": 1.0, "cm": 10.0, "m": 1000.0}


def main(path: Path) -> None:
    c3d = ezc3d.c3d(str(path))
    point = c3d["parameters"]["POINT"]
    # ezc3d: (4, markers, frames), homogeneous, NaN where a marker is missing.
    points = c3d["data"]["points"][:3].transpose(2, 1, 0)
    units = point["UNITS"]["value"][0].strip() if "UNITS" in point else "mm"
    points = np.ascontiguousarray(points * SCALE_TO_MM.get(units, 1.0), dtype=np.float32)
    labels = [label.strip() for label in point["LABELS"]["value"]]
    rate = float(c3d["header"]["points"]["frame_rate"])
    model = fbm.infer(points, labels, rate, convention_up="+z", name=path.name)
    print(model.tree(), end="")
    for warning in model.warnings:
        print(f"warning: {warning}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python ezc3d_tree.py FILE.c3d")
    main(Path(sys.argv[1]))
