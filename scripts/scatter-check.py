#!/usr/bin/env python3
"""How well a calibration's scatter between packs is modelled (docs/calibrate.md, "C").

    python3 scripts/scatter-check.py DIR     (DIR: a `ballast calibrate --out` folder, or a diagnosis's baseline/)

From DIR/journal.jsonl it takes the point run on the most packs (the scatter point) and, per recording
whose features differ from the ones before (recordings to the same peak share their runs):
  - the correlation shrinkage of Schaefer-Strimmer's plug-in and of the jackknife (the calibration's),
  - the mean chi2 per feature of each pack left out and scored against the others' mean and shrunk
    covariance (x (1 + 1/(n-1))), for several intensities: about 1 when the covariance is right,
  - per feature the sd between packs and the robust 1.4826 x median absolute deviation (mm): a ratio
    well above 1 is a heavy tail; and the recording's value against the packs' (z in their sd, and how
    many packs lie below it): where the scatter point is at the recordings' truth (a calibration in a
    tiny box around it), whether the recordings' packs are typical ones,
  - per kind of feature (load_0.5, max, ...) over the recordings, the mean squared residual of the
    recordings against the best fit's seed mean, over the scatter variance alone and over the total
    diagonal noise the calibration uses (1.5 scatter + sensor + surface): about 1 and below 1 when
    the recordings' packs scatter as the calibration's do.
Pure Python (no numpy), a few seconds for 16 packs."""
import collections, json, math, sys


def standardise(X):
    n, m = len(X), len(X[0])
    mean = [sum(x[i] for x in X) / n for i in range(m)]
    sd = [math.sqrt(sum((x[i] - mean[i]) ** 2 for x in X) / (n - 1)) for i in range(m)]
    return [[(x[i] - mean[i]) / sd[i] if sd[i] > 0 else 0.0 for i in range(m)] for x in X], mean, sd


def correlation(Z):
    n, m = len(Z), len(Z[0])
    return [[1.0 if i == j else sum(z[i] * z[j] for z in Z) / (n - 1) for j in range(m)] for i in range(m)]


def intensities(X):
    n, m = len(X), len(X[0])
    Z, _, _ = standardise(X)
    R = correlation(Z)
    jack = [correlation(standardise(X[:k] + X[k + 1:])[0]) for k in range(n)]
    plug = jk = den = 0.0
    for i in range(m):
        for j in range(i + 1, m):
            w = [z[i] * z[j] for z in Z]
            wb = sum(w) / n
            plug += n / (n - 1) ** 3 * sum((v - wb) ** 2 for v in w)
            rb = sum(c[i][j] for c in jack) / n
            jk += (n - 1) / n * sum((c[i][j] - rb) ** 2 for c in jack)
            den += R[i][j] ** 2
    return min(1.0, plug / den), min(1.0, jk / den)


def solve(A, b):
    n = len(A)
    M = [row[:] + [b[i]] for i, row in enumerate(A)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(M[r][c]))
        M[c], M[p] = M[p], M[c]
        for r in range(c + 1, n):
            f = M[r][c] / M[c][c]
            M[r] = [a - f * q for a, q in zip(M[r], M[c])]
    x = [0.0] * n
    for r in range(n - 1, -1, -1):
        x[r] = (M[r][n] - sum(M[r][k] * x[k] for k in range(r + 1, n))) / M[r][r]
    return x


def left_out_chi2(X, lam, floor=1e-5):
    n, m = len(X), len(X[0])
    total = 0.0
    for k in range(n):
        rest = X[:k] + X[k + 1:]
        Z, mean, sd = standardise(rest)
        R = correlation(Z)
        S = [[(1.0 if i == j else 1.0 - lam) * R[i][j] * sd[i] * sd[j] * (1 + 1 / (n - 1)) for j in range(m)] for i in range(m)]
        for i in range(m):
            S[i][i] += floor ** 2  # the calibration's 10 um floor per travel
        r = [X[k][i] - mean[i] for i in range(m)]
        total += sum(a * b for a, b in zip(r, solve(S, r)))
    return total / (n * m)


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: scatter-check.py DIR (a calibration folder with journal.jsonl and calibration.json)")
    d = sys.argv[1]
    try:
        features = json.load(open(d + "/calibration.json"))["noise"]["features"]
        names = [f["name"] for f in features]
        runs = collections.defaultdict(dict)
        for line in open(d + "/journal.jsonl"):
            j = json.loads(line)
            if "task" in j and j["result"].get("ok"):
                runs[tuple(j["task"]["values"])][j["task"]["seed"]] = j["result"]["features"]
    except (OSError, KeyError, ValueError) as e:
        sys.exit("scatter-check.py: %s: not a calibration folder (%s)" % (d, e))
    point = max(runs, key=lambda v: len(runs[v]))
    packs = [runs[point][s] for s in sorted(runs[point])]
    if len(packs) < 4:
        sys.exit("scatter-check.py: %s: the scatter point ran on %d packs, expected at least 4" % (d, len(packs)))
    blocks = collections.OrderedDict()
    for i, name in enumerate(names):
        blocks.setdefault(name.split(".")[0], []).append(i)
    seen = []
    print("scatter point %s, %d packs" % (list(point), len(packs)))
    for rec, cols in blocks.items():
        X = [[p[i] for i in cols] for p in packs]
        if X in seen:
            continue
        seen.append(X)
        plug, jk = intensities(X)
        print("\n%s (%d features): shrinkage plug-in %.3f, jackknife %.3f" % (rec, len(cols), plug, jk))
        for lam in sorted({0.0, round(jk, 3), round(plug, 3), 0.5, 1.0}):
            print("  lambda %.3f: left-out pack chi2 per feature %.2f" % (lam, left_out_chi2(X, lam)))
        for c, i in enumerate(cols):
            v = [x[c] for x in X]
            med = sorted(v)[len(v) // 2] if len(v) % 2 else sum(sorted(v)[len(v) // 2 - 1:len(v) // 2 + 1]) / 2
            dev = sorted(abs(a - med) for a in v)
            mad = dev[len(dev) // 2] if len(dev) % 2 else (dev[len(dev) // 2 - 1] + dev[len(dev) // 2]) / 2
            mean = sum(v) / len(v)
            sd = math.sqrt(sum((a - mean) ** 2 for a in v) / (len(v) - 1))
            rec = features[i]["recording"]
            print("  %-18s sd %7.3f mm  1.4826 MAD %7.3f mm  max %7.3f mm   recording %7.3f mm, packs' mean %7.3f mm, z %+5.2f, %d of %d packs below"
                  % (names[i], 1e3 * sd, 1e3 * 1.4826 * mad, 1e3 * max(v), 1e3 * rec, 1e3 * mean, (rec - mean) / sd if sd > 0 else 0.0,
                     sum(a < rec for a in v), len(v)))

    residuals(features)


def residuals(features):
    by_kind = collections.OrderedDict()
    for f in features:
        z = f["recording"] - f["best_fit_mean"]
        total = 1.5 * f["scatter_sd"] ** 2 + f["sensor_sd"] ** 2 + f["surrogate_sd"] ** 2
        by_kind.setdefault(f["name"].split(".", 1)[1], []).append((z * z / max(f["scatter_sd"] ** 2, 1e-30), z * z / total))
    print("\nresiduals of the recordings against the best fit (mean over %d recordings):" % len(next(iter(by_kind.values()))))
    for kind, v in by_kind.items():
        print("  %-14s z^2 / scatter^2 %5.2f   z^2 / total diagonal noise %5.2f" % (kind, sum(a for a, _ in v) / len(v), sum(b for _, b in v) / len(v)))


main()
