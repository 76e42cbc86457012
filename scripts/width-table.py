#!/usr/bin/env python3
"""The lifetime-against-width table in docs/reproduction.md, from lifetime plans of several box
widths (runs brought down from established saltation, branch "down"):

  scripts/width-table.py docs/reproduction/lifetime_w250 docs/reproduction/lifetime_w500 \\
      docs/reproduction/lifetime_w1000
  scripts/width-table.py FOLDER FOLDER [...] --synthetic 2000
  scripts/width-table.py FOLDER [...] --population

Per θ and box: deaths / runs and the exposure (seconds alive after the ramp, summed over the
runs; a run alive at the cap counts its seconds and no death), and the exponential lifetime
τ = exposure / deaths. Between each box and the next wider one, at each θ where both were
sampled: the exact conditional test of "the narrower box dies faster". If both boxes have one
death rate, each of the D deaths of the two falls in the narrower box with the probability of
its share of the exposure, so its deaths are Binomial(D, E_narrow / (E_narrow + E_wide)); p is
the chance of at least as many as seen. Last, the same test over every θ where both were sampled
and some run died (exact, stratified by θ: the sum of the narrower box's deaths against the
convolution of the θs' binomial laws).

With --synthetic N it checks the stratified test on N synthetic copies of the design (the same
θs, run counts and cap, exponential lifetimes censored at the cap): with one lifetime per θ for
both boxes (the pooled τ) it must say p < 0.05 in at most 5% of them; with each box at its own
τ, how often it does is its power at this size.

With --population it fits instead how long a small population of grains lives: τ = exp(a + b n)
with n the grains airborne (above h0) while alive, per θ and box the mean over its runs with a
live flux weighted by their live seconds (as `saltation compare` pools them), by maximum
likelihood of the cells' deaths against their exposure (cells with more than one grain airborne;
cells where no run died count by their exposure). The synthetic populations of
tests/app/analysis/test_onset_estimator.cpp live by this law. Standard library only.
"""
import csv
import math
import random
import sys
from collections import defaultdict

from exact_tests import binomial, tail_of_sum


def stratified_one_sided(strata):
    """P(the sum of the narrower boxes' deaths >= observed) over independent strata
    (deaths_narrow, exposure_narrow, deaths_wide, exposure_wide), each conditional on its total."""
    return tail_of_sum([binomial(d1 + d2, e1 / (e1 + e2)) for d1, e1, d2, e2 in strata],
                       sum(d1 for d1, _, _, _ in strata))


def down_runs(folder):
    """The finished runs of the folder's down branch, and its box width."""
    with open(f"{folder}/results.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["branch"] == "down" and r["status"] == "ok"]
    if not rows:
        sys.exit(f"width-table: {folder}/results.csv has no finished run of the down branch")
    return float(rows[0]["width"]), rows


def lifetimes(folder):
    """Per θ: (width, [(lifetime, died)]) of the folder's down branch."""
    width, rows = down_runs(folder)
    by_theta = defaultdict(list)
    for r in rows:
        by_theta[float(r["theta"])].append((float(r["lifetime"]), r["lifetime_censored"] != "true"))
    return width, by_theta


def population_law(folders):
    """The fit of τ = exp(a + b n) to the cells (θ, box) with more than one grain airborne."""
    cells = []
    for folder in folders:
        by_theta = defaultdict(list)
        for r in down_runs(folder)[1]:
            by_theta[float(r["theta"])].append(r)
        for runs in by_theta.values():
            live = [(float(r["live_seconds"]), float(r["airborne_mean"])) for r in runs
                    if float(r["live_seconds"] or 0) > 0 and math.isfinite(float(r["airborne_mean"]))]
            seconds = sum(s for s, _ in live)
            if seconds <= 0:
                continue
            n = sum(s * a for s, a in live) / seconds
            if n > 1:
                d, e = tally([(float(r["lifetime"]), r["lifetime_censored"] != "true") for r in runs])
                cells.append((n, d, e))
    # Newton's method on the log-likelihood sum(-d (a + b n) - e exp(-(a + b n))).
    a, b = 0.0, 0.0
    for _ in range(100):
        ga = gb = haa = hab = hbb = 0.0
        for n, d, e in cells:
            w = e * math.exp(-(a + b * n))
            ga += w - d
            gb += (w - d) * n
            haa -= w
            hab -= w * n
            hbb -= w * n * n
        det = haa * hbb - hab * hab
        da, db = (hbb * ga - hab * gb) / det, (haa * gb - hab * ga) / det
        a, b = a - da, b - db
        if abs(da) + abs(db) < 1e-12:
            break
    print(f"tau = exp(a + b n): a = {a:.3f}, b = {b:.3f} over {len(cells)} cells "
          f"(n = 4: {math.exp(a + 4 * b):.2g} s, n = 6: {math.exp(a + 6 * b):.2g} s)")


def tally(runs):
    return sum(died for _, died in runs), sum(t for t, _ in runs)


def tau_text(deaths, exposure):
    if deaths == 0:
        return "—"
    tau = exposure / deaths
    return f"{tau:.2g}" if tau < 10 else f"{tau:.0f}"


def draw(n, tau, cap, rng):
    """n exponential lifetimes of mean tau censored at cap: (deaths, exposure)."""
    deaths, exposure = 0, 0.0
    for _ in range(n):
        t = rng.expovariate(1 / tau) if math.isfinite(tau) else math.inf
        deaths += t < cap
        exposure += min(t, cap)
    return deaths, exposure


def synthetic(design, cap, copies):
    """design: per stratum (n_narrow, tau_narrow, n_wide, tau_wide, tau_pooled)."""
    rng = random.Random(1)
    cases = (("one lifetime for both boxes (the pooled τ)", lambda s: (s[4], s[4])),
             ("each box at its own τ", lambda s: (s[1], s[3])))
    for name, taus in cases:
        hits = 0
        for _ in range(copies):
            fake = []
            for s in design:
                t1, t2 = taus(s)
                d1, e1 = draw(s[0], t1, cap, rng)
                d2, e2 = draw(s[2], t2, cap, rng)
                if d1 + d2 > 0 and e1 + e2 > 0:
                    fake.append((d1, e1, d2, e2))
            hits += bool(fake) and stratified_one_sided(fake) < 0.05
        print(f"  synthetic, {name}: p < 0.05 in {hits} of {copies}")


def main():
    args, copies = sys.argv[1:], 0
    if "--population" in args:
        args.remove("--population")
        return population_law(args)
    if "--synthetic" in args:
        at = args.index("--synthetic")
        copies = int(args[at + 1])
        del args[at:at + 2]
    if len(args) < 2:
        sys.exit(__doc__)
    boxes = sorted(lifetimes(folder) for folder in args)
    thetas = sorted({theta for _, by_theta in boxes for theta in by_theta})
    cap = max(t for _, by_theta in boxes for runs in by_theta.values() for t, _ in runs)
    head = " | ".join(f"{w:g} D: deaths / runs, exposure [s], τ [s]" for w, _ in boxes)
    tests = " | ".join(f"p, {a:g} D faster than {b:g} D" for (a, _), (b, _) in zip(boxes, boxes[1:]))
    print(f"| θ | {head} | {tests} |")
    print("|---" * (2 * len(boxes)) + "|")
    strata = defaultdict(list)  # per pair of boxes
    design = defaultdict(list)
    for theta in thetas:
        cells = []
        for _, by_theta in boxes:
            runs = by_theta.get(theta)
            if runs:
                d, e = tally(runs)
                cells.append(f"{d}/{len(runs)}, {e:.1f}, {tau_text(d, e)}")
            else:
                cells.append("—")
        ps = []
        for k, ((_, narrow), (_, wide)) in enumerate(zip(boxes, boxes[1:])):
            if theta in narrow and theta in wide:
                d1, e1 = tally(narrow[theta])
                d2, e2 = tally(wide[theta])
                if d1 + d2 > 0 and e1 + e2 > 0:
                    ps.append(f"{stratified_one_sided([(d1, e1, d2, e2)]):.2g}")
                    strata[k].append((d1, e1, d2, e2))
                    pooled = (e1 + e2) / (d1 + d2)
                    design[k].append((len(narrow[theta]), e1 / d1 if d1 else math.inf,
                                      len(wide[theta]), e2 / d2 if d2 else math.inf, pooled))
                    continue
            ps.append("—")
        print(f"| {theta:g} | {' | '.join(cells)} | {' | '.join(ps)} |")
    print()
    for k, ((a, _), (b, _)) in enumerate(zip(boxes, boxes[1:])):
        if not strata[k]:
            continue
        print(f"{a:g} D against {b:g} D over the {len(strata[k])} θs where both were sampled and "
              f"some run died: p = {stratified_one_sided(strata[k]):.2g} (exact, stratified by θ, "
              f"one-sided)")
        if copies:
            synthetic(design[k], cap, copies)


if __name__ == "__main__":
    main()
