#!/usr/bin/python3
"""Is the scatter between packs heavy-tailed? (docs/diagnose.md, "The scatter between packs is heavy-tailed")

    /usr/bin/python3 scripts/tail-check.py DIR...   (DIR: a `ballast calibrate --out` folder, or a diagnosis's baseline/)
    /usr/bin/python3 scripts/tail-check.py --misfit DIR...   the baseline's misfit under that heavy-tailed noise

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
With --misfit it judges instead the recordings against the best fit under that heavy-tailed noise
(misfit() below; a prototype, not the tool's likelihood). Deterministic (seeded)."""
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


def loo_table(X, lam):
    """{(nu, c): the left-out samples' summed log density} over the grids."""
    n, table = len(X), {}
    for nu in NUS:
        fits = [t_fit(np.delete(X, k, 0), nu, lam) for k in range(n)]
        for c in SCALES:
            table[(nu, c)] = sum(log_density(X[k], fits[k][0], c * fits[k][1] * (1 + 1 / (n - 1)), nu) for k in range(n))
    return table


def loo_fit(X, lam):
    """(nu, dLL): the leave-one-out choice of nu and the scale, and its gain over the best Gaussian."""
    table = loo_table(X, lam)
    (nu, _), best = max(table.items(), key=lambda kv: kv[1])
    return nu, best - max(v for (q, _), v in table.items() if math.isinf(q))


def groups_of(X, names):
    """The recordings' feature columns, grouped where they are the same runs' (one peak): [[cols, ...], ...]."""
    recs = sorted({r for r, _ in names}, key=[r for r, _ in names].index)
    groups = {}
    for r in recs:
        cols = [i for i, (q, _) in enumerate(names) if q == r]
        groups.setdefault(X[:, cols].tobytes(), []).append(cols)
    return list(groups.values())


def misfit(d, draws=4000):
    """The baseline's misfit under a heavy-tailed noise (the prototype of docs/diagnose.md): the packs'
    t fitted per group (nu shared, scale c per group, by leave-one-out), each recording's deviance
    (nu + d) log(1 + q / nu) under Sigma = Psi per recording + Psi / 2 (the seed mean) + sensors
    (diagonal), summed; its p-value from draws of that noise (each recording's pack and the two seeds'
    packs t-distributed, seeded). Prints it beside the Gaussian's reported p and each recording's q/d."""
    c, X, y, names = load(d)
    feats = c["noise"]["features"]
    m = np.array([f["best_fit_mean"] for f in feats])
    sens = np.array([f["sensor_sd"] for f in feats])
    lam = c["noise"]["correlation_shrinkage"]
    groups = groups_of(X, names)
    blocks = [cols for g in groups for cols in g]
    blocks.sort()
    # Distinct columns: each group's first recording's; idx maps every feature to its distinct column.
    distinct = [col for g in groups for col in g[0]]
    idx = np.zeros(len(y), dtype=int)
    for g in groups:
        for cols in g:
            for k, col in enumerate(cols):
                idx[col] = distinct.index(g[0][k])
    Xd = X[:, distinct]
    sd = Xd.std(0, ddof=1)
    tabs = []
    for g in groups:
        pos = [distinct.index(col) for col in g[0]]
        tabs.append((pos, loo_table((Xd[:, pos] - Xd[:, pos].mean(0)) / sd[pos], lam)))
    nu, scales = max(((q, [max(SCALES, key=lambda s: t[(q, s)]) for _, t in tabs]) for q in NUS),
                     key=lambda qs: sum(t[(qs[0], s)] for (_, t), s in zip(tabs, qs[1])))
    Pfull = shrink(np.cov(Xd, rowvar=False), lam)
    R = Pfull / np.outer(sd, sd)
    scale_sd = np.zeros(len(distinct))
    for (pos, _), s in zip(tabs, scales):
        _, P = t_fit((Xd[:, pos] - Xd[:, pos].mean(0)) / sd[pos], nu, lam)
        P = s * P
        R[np.ix_(pos, pos)] = P / np.outer(np.sqrt(np.diag(P)), np.sqrt(np.diag(P)))
        scale_sd[pos] = np.sqrt(np.diag(P)) * sd[pos]
    w, V = np.linalg.eigh(R * np.outer(scale_sd, scale_sd))
    Psi = (V * np.maximum(w, 1e-12 * w.max())) @ V.T
    own = np.zeros((len(y), len(y)))
    for b in blocks:
        own[np.ix_(b, b)] = 1
    Sigma = Psi[np.ix_(idx, idx)] * (own + 0.5) + np.diag(sens ** 2)

    def deviance(r):
        qs = [r[b] @ np.linalg.solve(Sigma[np.ix_(b, b)], r[b]) for b in blocks]
        return sum(q if math.isinf(nu) else (nu + len(b)) * math.log1p(q / nu) for q, b in zip(qs, blocks)), qs

    observed, qs = deviance(y - m)
    rng = np.random.default_rng(1)
    L = np.linalg.cholesky(Psi)

    def pack():
        z = L @ rng.standard_normal(len(Psi))
        return (z if math.isinf(nu) else z / math.sqrt(rng.gamma(nu / 2, 2 / nu)))[idx]

    above = 0
    for _ in range(draws):
        r = (pack() + pack()) / 2
        for b in blocks:
            r[b] += pack()[b]
        above += deviance(r + sens * rng.standard_normal(len(y)))[0] >= observed
    print(d)
    print("  heavy-tailed misfit: nu %s, p %.3g (Gaussian, reported: p %.3g); each recording's q/d: %s" % (
        nu, (1 + above) / (draws + 1), c["misfit"]["total"]["p_value"], " ".join("%.1f" % (q / len(b)) for q, b in zip(qs, blocks))))


def main(dirs):
    rng = np.random.default_rng(7)
    for d in dirs:
        c, X, y, names = load(d)
        lam = c["noise"]["correlation_shrinkage"]
        lines, ratios_var, ratios_mad = [], [], []
        for members in groups_of(X, names):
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
    args = sys.argv[1:]
    if args[:1] == ["--misfit"]:
        if len(args) < 2:
            sys.exit(__doc__)
        for d in args[1:]:
            misfit(d)
    elif args:
        main(args)
    else:
        sys.exit(__doc__)
