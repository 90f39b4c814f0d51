#!/usr/bin/env python3
"""Expected values for host-cli/tests/c3d_suite.rs, derived without fbm.

For every C3D file of the C3D.ORG sample suite: the frame count and point-channel count
from the header (the count capped by the frames the bytes hold; the source column notes
where ezc3d reads another frame count), the labels from ezc3d (or the c3d package), and
the missing samples of every labelled channel, decoded here from the raw point block by
numpy under the rule written in docs/c3d.md:

  missing = the fourth word marks the point invalid (negative; in float files also an
            integral 32768.0..65535.0, a 16-bit word with its sign bit set), or a
            coordinate is not finite, or the point is exactly (0, 0, 0);
  except that a file in which every sample with non-zero finite coordinates is marked
  invalid has its fourth words ignored (the writer never filled them).

The header's scale and data-start block are used (docs/c3d.md says why). Run from the
repository root after changing the rule, and review the diff:

  python3 host-cli/tests/data/c3d_suite.py ../shared/data/c3d.org-samples \
      > host-cli/tests/data/c3d_suite.tsv

Needs numpy, ezc3d and c3d (pip install ezc3d c3d).
"""
import struct
import sys
import warnings
from pathlib import Path

import numpy as np

warnings.filterwarnings("ignore")


def vax(words):
    """VAX F-floats from (high, low) little-endian 16-bit word pairs."""
    hi = words[..., 0].astype(np.uint32)
    lo = words[..., 1].astype(np.uint32)
    v = ((hi << 16) | lo).view(np.float32) / 4
    return np.where((hi & 0x7F80) == 0, np.float32(0), v)


def header(b):
    pblock = b[0]
    proc = b[(pblock - 1) * 512 + 3]
    e = ">" if proc == 86 else "<"
    npts, analog, first, last = struct.unpack(e + "HHHH", b[2:10])
    if proc == 85:
        scale = float(vax(np.frombuffer(b[12:16], dtype="<u2").reshape(1, 2))[0])
    else:
        (scale,) = struct.unpack(e + "f", b[12:16])
    (start,) = struct.unpack(e + "H", b[16:18])
    return dict(proc=proc, e=e, npts=npts, analog=analog, first=first, last=last,
                scale=scale, start=start)


def points(b, h, frames):
    """frames × channels × 4 array of the raw words (coordinates unscaled)."""
    word = 4 if h["scale"] < 0 else 2
    stride = (h["npts"] * 4 + h["analog"]) * word
    at = (h["start"] - 1) * 512
    raw = b[at: at + frames * stride]
    if word == 2:
        a = np.frombuffer(raw, dtype=h["e"] + "i2").reshape(frames, -1).astype(np.float64)
        return a[:, : h["npts"] * 4].reshape(frames, h["npts"], 4), False
    if h["proc"] == 85:
        a = vax(np.frombuffer(raw, dtype="<u2").reshape(frames, -1, 2))
    else:
        a = np.frombuffer(raw, dtype=h["e"] + "f4").reshape(frames, -1)
    return a[:, : h["npts"] * 4].reshape(frames, h["npts"], 4).astype(np.float64), True


def missing(a, is_float):
    xyz, fourth = a[..., :3], a[..., 3]
    bad = ~np.isfinite(xyz).all(-1)
    zero = (xyz == 0).all(-1)
    if is_float:
        invalid = (fourth < 0) | ((fourth >= 32768) & (fourth <= 65535) & (fourth == np.floor(fourth)))
    else:
        invalid = fourth < 0
    real = ~bad & ~zero
    if real.any() and invalid[real].all():
        invalid = np.zeros_like(invalid)
    return (invalid | bad | zero).sum(0)


def labels_of(path):
    try:
        import ezc3d
        c = ezc3d.c3d(str(path))
        p = c["parameters"]["POINT"]
        labels = list(p["LABELS"]["value"]) if "LABELS" in p else []
        for k in ("LABELS2", "LABELS3", "LABELS4"):
            if k in p:
                labels += list(p[k]["value"])
        if c["data"]["points"].shape[1] == 0:
            raise ValueError("no points")  # PhaseSpace's sample: no parameters at all
        return c["data"]["points"].shape[2], [l.strip() for l in labels], "ezc3d"
    except Exception:
        pass
    try:
        import c3d
        with open(path, "rb") as f:
            r = c3d.Reader(f)
            return None, [str(l).strip() for l in r.point_labels], "c3d"
    except Exception:
        return None, None, "header"


def main(root):
    root = Path(root)
    print("# file\tframes\tchannels\tsource\tmissing per label (label=count, comma-separated; a repeated label as label#2; * = all channels)")
    for path in sorted(p for p in root.rglob("*") if p.suffix.lower() == ".c3d"):
        b = path.read_bytes()
        h = header(b)
        name = path.relative_to(root).as_posix()
        if h["npts"] == 0:
            print(f"{name}\t0\t0\tno-points\t")
            continue
        word = 4 if h["scale"] < 0 else 2
        fit = (len(b) - (h["start"] - 1) * 512) // ((h["npts"] * 4 + h["analog"]) * word)
        frames = min(h["last"] - h["first"] + 1, fit)
        ez_frames, labels, source = labels_of(path)
        if ez_frames is not None and ez_frames != frames:
            source += f" ({ez_frames} frames)"
        a, is_float = points(b, h, frames)
        miss = missing(a, is_float)
        if labels and len(labels) >= h["npts"] and any(labels):
            # A label used again is told apart as fbm documents it: `RKNE`, `RKNE#2`, …
            seen, names = {}, []
            for l in labels[: h["npts"]]:
                seen[l] = seen.get(l, 0) + 1
                names.append(l if seen[l] == 1 else f"{l}#{seen[l]}")
            cells = ",".join(f"{n}={int(m)}" for n, l, m in zip(names, labels, miss) if l)
        else:
            cells = f"*={int(miss.sum())}"
        print(f"{name}\t{frames}\t{h['npts']}\t{source}\t{cells}")


if __name__ == "__main__":
    main(sys.argv[1])
