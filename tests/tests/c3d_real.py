"""Independent decode of a C3D file's point labels and missing-sample mask (byte level, from the
C3D user guide), for tests/tests/real_data.rs. Prints JSON: labels, frames, missing[frame][point]."""
import json
import struct
import sys

b = open(sys.argv[1], "rb").read()
ps = (b[0] - 1) * 512
proc = b[ps + 3]
end = ">" if proc == 86 else "<"


def f32(x):
    if proc == 85:  # DEC: swap the 16-bit halves, exponent bias 128
        hi, lo = struct.unpack("<HH", x)
        return 0.0 if hi & 0x7F80 == 0 else struct.unpack("<f", struct.pack("<I", (hi << 16) | lo))[0] / 4
    return struct.unpack(end + "f", x)[0]


groups, params, at = {}, {}, ps + 4
while at + 2 <= len(b):
    nlen, gid = abs(struct.unpack("b", b[at:at + 1])[0]), struct.unpack("b", b[at + 1:at + 2])[0]
    if nlen == 0 or gid == 0:
        break
    name = b[at + 2:at + 2 + nlen].decode("latin1").upper()
    off = struct.unpack(end + "h", b[at + 2 + nlen:at + 4 + nlen])[0]
    body = at + 4 + nlen
    if gid < 0:
        groups[-gid] = name
    else:
        kind, nd = struct.unpack("b", b[body:body + 1])[0], b[body + 1]
        dims = list(b[body + 2:body + 2 + nd])
        size = abs(kind)
        for d in dims:
            size *= d
        params[(gid, name)] = (kind, dims, b[body + 2 + nd:body + 2 + nd + size])
    if off <= 0:
        break
    at = at + 2 + nlen + off


def get(g, n):
    for (gid, name), v in params.items():
        if groups.get(gid) == g and name == n:
            return v
    return None


def strings(v):
    kind, dims, data = v
    w = dims[0] if dims else len(data)
    return [data[i:i + w].decode("latin1").strip(" \0") for i in range(0, len(data), max(w, 1))]


points = struct.unpack(end + "H", b[2:4])[0]
labels = []
for n in ["LABELS"] + [f"LABELS{k}" for k in range(2, 10)]:
    v = get("POINT", n)
    if v is None:
        break
    labels += strings(v)
labels = (labels + [""] * points)[:points]
analog = struct.unpack(end + "H", b[4:6])[0]
first, last = struct.unpack(end + "HH", b[6:10])
scale = f32(b[12:16])
start = (struct.unpack(end + "H", b[16:18])[0] - 1) * 512
word = 4 if scale < 0 else 2
frame_bytes = (4 * points + analog) * word
frames = last - first + 1
missing = []
for f in range(frames):
    row = []
    for k in range(points):
        o = start + f * frame_bytes + 4 * k * word
        if word == 4:
            xyz = [f32(b[o + 4 * d:o + 4 * d + 4]) for d in range(3)]
        else:
            xyz = list(struct.unpack(end + "hhh", b[o:o + 6]))
        row.append(int(any(c != c for c in xyz) or all(c == 0 for c in xyz)))
    missing.append(row)
print(json.dumps({"labels": labels, "frames": frames, "points": points, "missing": missing}))
