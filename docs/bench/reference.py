"""A straightforward numpy + scikit-learn implementation of FBM's exact pipeline, the
baseline of docs/speed.md: numpy.nanpercentile for the ranges, sklearn GaussianMixture for the
relationship classes (log domain, 4 components, as fbm's default), the paper's clustering and
parent vote. It reads fbm's TRC files.

    python3 docs/bench/reference.py RECORDING.trc [REPEAT]
prints the number of segments and the seconds spent (the fastest of REPEAT runs).
"""
import sys
import time

import numpy as np
from sklearn.mixture import GaussianMixture


def read_trc(path):
    with open(path) as f:
        lines = f.read().split("\n")
    labels = [c for c in lines[3].split("\t")[2:] if c.strip()]
    rows = [l.split("\t") for l in lines[5:] if l.strip()]
    m = len(labels)
    data = np.full((len(rows), m, 3), np.nan, dtype=np.float64)
    for i, r in enumerate(rows):
        for k in range(m):
            for d in range(3):
                v = r[2 + 3 * k + d] if 2 + 3 * k + d < len(r) else ""
                if v.strip():
                    data[i, k, d] = float(v)
    return labels, data


def ranges(x):
    """R^E (P99.5 - P0.5 of distances) and R^C (P99 - P1 of weighted cosine distances)."""
    n, m, _ = x.shape
    g = np.diff(x, axis=0)
    length = np.linalg.norm(g, axis=2)
    re = np.full((m, m), np.inf)
    rc = np.full((m, m), np.inf)
    for a in range(m):
        for b in range(a + 1, m):
            d = np.linalg.norm(x[:, a] - x[:, b], axis=1)
            if np.sum(~np.isnan(d)) >= 16:
                lo, hi = np.nanpercentile(d, [0.5, 99.5])
                re[a, b] = re[b, a] = hi - lo
            la, lb = length[:, a], length[:, b]
            with np.errstate(invalid="ignore", divide="ignore"):
                cos = np.sum(g[:, a] * g[:, b], axis=1) / (la * lb)
                dc = 0.5 * (la + lb) * (1 - np.clip(cos, -1, 1))
            dc[(la == 0) | (lb == 0)] = np.nan
            if np.sum(~np.isnan(dc)) >= 16:
                lo, hi = np.nanpercentile(dc, [1, 99])
                rc[a, b] = rc[b, a] = hi - lo
    np.fill_diagonal(re, 0)
    np.fill_diagonal(rc, 0)
    return re, rc


def threshold(r):
    v = r[np.triu_indices_from(r, 1)]
    v = np.log(np.maximum(v[np.isfinite(v)], 1e-6 * np.median(v[np.isfinite(v)])))
    g = GaussianMixture(4, random_state=0).fit(v.reshape(-1, 1))
    order = np.argsort(g.means_.ravel())
    mu = g.means_.ravel()[order]
    sd = np.sqrt(g.covariances_.ravel()[order])
    xs = np.linspace(mu[0], mu[1], 256)
    p1 = np.exp(-0.5 * ((xs - mu[0]) / sd[0]) ** 2) / sd[0]
    p2 = np.exp(-0.5 * ((xs - mu[1]) / sd[1]) ** 2) / sd[1]
    cross = xs[np.argmax(p2 > p1)] if np.any(p2 > p1) else mu[1]
    return float(np.exp(cross))


def tdcb(x):
    n = np.nanmean(np.linalg.norm(np.diff(x, axis=0), axis=2), axis=1)
    f = int(np.nanargmin(n)) + 1
    pose = x[f].copy()
    gap = np.isnan(pose[:, 0])
    pose[gap] = np.nanmedian(x[:, gap], axis=0)  # markers missing in the steady frame
    c = pose - pose.mean(axis=0)
    w, v = np.linalg.eigh(np.cov(c.T))
    pc1 = v[:, -1] * np.sign(v[2, -1] or 1)
    p0 = pose[np.argmax(pose @ pc1)]
    td = -(pose - p0) @ pc1
    cb = np.linalg.norm(np.cross(pc1, pose - p0), axis=1)
    b = np.minimum(((td - td.min()) / max(np.ptp(td) / 10, 1e-9)).astype(int), 9)
    return sorted(range(len(pose)), key=lambda i: (b[i], cb[i], i))


def cluster(order, re, rc, te, tc):
    of = {}
    seeds = []
    for p, s in enumerate(order):
        if s in of:
            continue
        of[s] = len(seeds)
        seeds.append(s)
        for j in order[p + 1:]:
            if j not in of and re[s, j] <= te and rc[s, j] <= tc:
                of[j] = of[s]
    return of, seeds


def parents(order, of, seeds, re, f=2):
    k = len(seeds)
    parent = [None] * k

    def in_subtree(c, root):
        while c is not None:
            if c == root:
                return True
            c = parent[c]
        return False

    for c in reversed(range(k)):
        votes, sums = {}, {}
        for i in [i for i in order if of[i] == c]:
            cand = sorted((re[i, j], j) for j in order if not in_subtree(of[j], c))[:f]
            for r, j in cand:
                votes[of[j]] = votes.get(of[j], 0) + 1
                sums[of[j]] = sums.get(of[j], 0) + r
        if votes:
            parent[c] = min(votes, key=lambda q: (-votes[q], sums[q], q))
    return parent


def infer(x):
    re, rc = ranges(x)
    te, tc = threshold(re), threshold(rc)
    order = tdcb(x)
    of, seeds = cluster(order, re, rc, te, tc)
    parents(order, of, seeds, re)
    return seeds


def main(path, repeat):
    labels, x = read_trc(path)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        seeds = infer(x)
        best = min(best, time.perf_counter() - t0)
    print(f"{len(seeds)} segments in {best:.3f} s (fastest of {repeat}; ranges, GMM, TDCB, clustering, parents; reading excluded)")


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 1)
