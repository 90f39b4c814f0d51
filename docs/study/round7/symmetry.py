#!/usr/bin/env python3
"""Left/right segment lengths (joint to joint at the steady frame) of the default model on
every labelled human recording: `fbm infer` for the model, `fbm skeleton --model` for the
lengths, each FBM segment named by the true segment holding most of its markers.
Run from the repository root:  python3 docs/study/round7/symmetry.py ../shared/data docs/truth"""
import glob, json, os, subprocess, sys, tempfile

FBM = os.environ.get("FBM", "target/release/fbm")
PAIRS = ["thigh", "shank", "upperarm", "forearm"]


def truths(data, kept):
    for t in sorted(glob.glob(os.path.join(data, "**/*.truth.json"), recursive=True)):
        yield t[: -len(".truth.json")], t
    for t in sorted(glob.glob(os.path.join(kept, "**/*.truth.json"), recursive=True)):
        rel = os.path.relpath(t, kept)[: -len(".truth.json")]
        f = os.path.join(data, rel)
        if os.path.exists(f):
            yield f, t


def main(data, kept):
    tmp = tempfile.mkdtemp()
    rows = []
    for rec, truth in truths(data, kept):
        if "static" in rec.lower():
            continue
        t = json.load(open(truth))
        of = {l: s for s, ls in t["segments"].items() for l in ls}
        m, k = os.path.join(tmp, "m.json"), os.path.join(tmp, "k.json")
        if subprocess.run([FBM, "infer", rec, "-o", m, "-q"], capture_output=True).returncode:
            continue
        subprocess.run([FBM, "skeleton", rec, "--model", m, "-o", k, "-q"], capture_output=True)
        model, skel = json.load(open(m)), json.load(open(k))
        name = {}
        for s in model["segments"]:
            votes = {}
            for l in s["markers"]:
                short = l.split(":")[-1]
                if short in of:
                    votes[of[short]] = votes.get(of[short], 0) + 1
            if votes:
                name[s["id"]] = max(sorted(votes), key=lambda x: votes[x])
        length = {}
        for e in skel["lengths"]:
            n = name.get(e["segment"])
            if n:
                length.setdefault(n, e["length"])
        for p in PAIRS:
            l, r = length.get("l_" + p), length.get("r_" + p)
            if l and r:
                rows.append((os.path.basename(rec), p, l, r, abs(l - r) / max(l, r)))
    print("| recording | segment | left (mm) | right (mm) | difference |")
    print("| --- | --- | --- | --- | --- |")
    for r in rows:
        print("| %s | %s | %.0f | %.0f | %.0f %% |" % (r[0], r[1], r[2], r[3], 100 * r[4]))
    within = sum(1 for r in rows if r[4] <= 0.05)
    print("\n%d of %d left/right pairs within 5 %%" % (within, len(rows)))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
