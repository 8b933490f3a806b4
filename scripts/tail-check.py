#!/usr/bin/python3
"""Is the scatter between packs heavy-tailed? (docs/diagnose.md, "The scatter between packs is heavy-tailed")

    /usr/bin/python3 scripts/tail-check.py DIR...   (DIR: a `ballast calibrate --out` folder, or a diagnosis's baseline/)

Needs NumPy and SciPy (Debian: apt-get install python3-numpy python3-scipy; not needed by the build or
the tests). From DIR/journal.jsonl it takes the point run on the most packs (the scatter point) and,
per group of features that share their runs (the recordings to one peak), standardises the packs'
features and fits a multivariate t (nu, and a scale c times the t's EM scale matrix with the
calibration's correlation shrinkage) by leave-one-out: each pack is predicted from the others'
fit, and (nu, c) maximise the sum of the left-out packs' log densities (nu = inf: the Gaussian with
the best c). It prints per DIR:
  - nu and the gain in leave-one-out log-likelihood of the t over the best Gaussian (dLL),
  - the same for five Gaussian samples of the same size and correlation (the negative control: a
    leave-one-out Gaussian with a covariance from 15 packs is itself slightly heavy-tailed, so dLL
    is not 0 there; it is a few units),
  - the recordings' variance between the recordings to one peak (no fit involved) over the packs'
    sample variance and over their robust 1.4826 x MAD squared (median over features and peaks).
Deterministic (seeded)."""
import json, math, sys

try:
    import numpy as np
    from scipy import special
except ImportError:
    sys.exit("tail-check.py: needs NumPy and SciPy (apt-get install python3-numpy python3-scipy)")

NUS = [1, 1.5, 2, 3, 4, 6, 8, 12, 20, 40, math.inf]
SCALES = np.exp(np.linspace(math.log(0.03), math.log(4), 50))


def load(d):
    c = json.load(open(d + "/calibration.json"))
    runs = {}
    for line in open(d + "/journal.jsonl"):
        j = json.loads(line)
        if "task" in j and j["result"]["ok"]:
            runs.setdefault(tuple(j["task"]["values"]), {})[j["task"]["seed"]] = j["result"]["features"]
    scatter = max(runs.values(), key=len)
    X = np.array([scatter[s] for s in sorted(scatter)])
    feats = c["noise"]["features"]
    return c, X, np.array([f["recording"] for f in feats]), [f["name"].split(".", 1) for f in feats]


def shrink(S, lam):
    sd = np.sqrt(np.diag(S))
    return ((1 - lam) * S / np.outer(sd, sd) + lam * np.eye(len(sd))) * np.outer(sd, sd)


def t_fit(X, nu, lam, iters=60):
    """EM for a multivariate t with the scale's correlations shrunk by lam; nu = inf: the Gaussian."""
    n, d = X.shape
    w = np.ones(n)
    for _ in range(iters):
        mu = (w[:, None] * X).sum(0) / w.sum()
        D = X - mu
        P = shrink((w[:, None] * D).T @ D / (n - 1), lam)
        if math.isinf(nu):
            break
        w = (nu + d) / (nu + np.einsum("ij,ij->i", D @ np.linalg.inv(P), D))
    return mu, P


def log_density(x, mu, P, nu):
    d = len(x)
    L = np.linalg.cholesky(P)
    z = np.linalg.solve(L, x - mu)
    q, logdet = z @ z, 2 * np.log(np.diag(L)).sum()
    if math.isinf(nu):
        return -0.5 * (q + logdet + d * math.log(2 * math.pi))
    return (special.gammaln((nu + d) / 2) - special.gammaln(nu / 2) - d / 2 * math.log(nu * math.pi) - 0.5 * logdet
            - (nu + d) / 2 * math.log1p(q / nu))


def loo_fit(X, lam):
    """(nu, dLL): the leave-one-out choice of nu and the scale, and its gain over the best Gaussian."""
    n = len(X)
    best, gauss = (-math.inf, None), -math.inf
    for nu in NUS:
        fits = [t_fit(np.delete(X, k, 0), nu, lam) for k in range(n)]
        for c in SCALES:
            ll = sum(log_density(X[k], fits[k][0], c * fits[k][1] * (1 + 1 / (n - 1)), nu) for k in range(n))
            if ll > best[0]:
                best = (ll, nu)
            if math.isinf(nu):
                gauss = max(gauss, ll)
    return best[1], best[0] - gauss


def main(dirs):
    rng = np.random.default_rng(7)
    for d in dirs:
        c, X, y, names = load(d)
        lam = c["noise"]["correlation_shrinkage"]
        recs = sorted({r for r, _ in names}, key=[r for r, _ in names].index)
        groups = {}  # the recordings whose features are the same runs' (one peak)
        for r in recs:
            cols = [i for i, (q, _) in enumerate(names) if q == r]
            key = X[:, cols].tobytes()
            groups.setdefault(key, []).append(cols)
        lines, ratios_var, ratios_mad = [], [], []
        for members in groups.values():
            cols = members[0]
            Z = X[:, cols]
            Z = (Z - Z.mean(0)) / Z.std(0, ddof=1)
            nu, gain = loo_fit(Z, lam)
            S = shrink(np.cov(Z, rowvar=False), 0.3)
            control = []
            for _ in range(5):
                G = rng.multivariate_normal(np.zeros(len(S)), S, size=len(Z))
                control.append(loo_fit((G - G.mean(0)) / G.std(0, ddof=1), lam))
            lines.append("%s: nu %s, dLL %.1f (Gaussian samples: %s)" % (
                names[cols[0]][0], nu, gain, ", ".join("nu %s dLL %.1f" % x for x in control)))
            if len(members) >= 2:  # the recordings to this peak, feature by feature
                for f in range(len(cols)):
                    rec = y[[m[f] for m in members]]
                    x = X[:, cols[f]]
                    mad = 1.4826 * np.median(np.abs(x - np.median(x)))
                    if x.var(ddof=1) > 0 and mad > 0:
                        ratios_var.append(rec.var(ddof=1) / x.var(ddof=1))
                        ratios_mad.append(rec.var(ddof=1) / mad ** 2)
        print(d)
        for line in lines:
            print("  " + line)
        if ratios_var:
            print("  recordings' variance between them / packs' variance %.2f, / (1.4826 MAD)^2 %.2f (medians)" % (
                np.median(ratios_var), np.median(ratios_mad)))


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
