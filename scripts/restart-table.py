#!/usr/bin/env python3
"""The metastable band's table in docs/reproduction.md, from a restart plan's results and the
same box's lifetime plan (runs brought down from established saltation):

  scripts/restart-table.py docs/reproduction/restart_w500 docs/reproduction/lifetime_w500
  scripts/restart-table.py RESTART LIFETIME --synthetic 2000

With --synthetic N it checks the stratified test on N synthetic copies of the design (the same
θs and run counts): with both branches drawn at each θ's pooled share (no history dependence) it
must say p < 0.05 in at most 5% of them; with each branch at its own observed share, how often it
does is its power at this size.

Per θ: restarted for good (alive at the cap) out of the beds perturbed once, with its exact
binomial (Clopper–Pearson) 95% interval; when the failed restarts died; the live flux of the
restarted runs; the runs from established saltation alive at the cap; and Fisher's exact test,
one-sided, of "established saltation lives more often than a perturbed bed restarts"; last, that
test over every θ where both were sampled (exact and conditional on each θ's margins, the
Mantel–Haenszel kind: the sum of established runs alive against its null law, the convolution of
the θs' hypergeometric laws). Standard library only.
"""
import csv
import sys
from collections import defaultdict

from exact_tests import binomial, hypergeometric, tail_of_sum


def binom_cdf(k, n, p):
    return sum(binomial(n, p)[:k + 1])


def clopper_pearson(k, n, alpha=0.05):
    """The exact two-sided interval of a binomial proportion k/n."""
    return (0.0 if k == 0 else _lower(k, n, alpha)), (1.0 if k == n else _upper(k, n, alpha))


def _lower(k, n, alpha):
    # The p where P(X >= k | p) = alpha/2 (increasing in p).
    lo, hi = 0.0, 1.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if 1 - binom_cdf(k - 1, n, mid) < alpha / 2:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _upper(k, n, alpha):
    # The p where P(X <= k | p) = alpha/2 (decreasing in p).
    lo, hi = 0.0, 1.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if binom_cdf(k, n, mid) > alpha / 2:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def share(x):
    return f"{x:.2f}" if x == 0 or x >= 0.01 else f"{x:.3f}"


def fisher_one_sided(a, n1, b, n2):
    """P(the first group has >= a successes) under the hypergeometric law with the margins."""
    return tail_of_sum([hypergeometric(n1, n2, a + b)], a)


def stratified_one_sided(strata):
    """P(sum of the first groups' successes >= observed) over independent strata (a, n1, b, n2)."""
    return tail_of_sum([hypergeometric(n1, n2, a + b) for a, n1, b, n2 in strata],
                       sum(a for a, _, _, _ in strata))


def runs(folder, branch):
    by_theta = defaultdict(list)
    with open(f"{folder}/results.csv") as f:
        for r in csv.DictReader(f):
            if r["branch"] == branch and r["status"] == "ok":
                by_theta[float(r["theta"])].append(r)
    return by_theta


def synthetic(strata, copies):
    import random
    rng = random.Random(1)
    for name, share in (("no history dependence (pooled shares)",
                         lambda a, n1, b, n2: ((a + b) / (n1 + n2),) * 2),
                        ("the observed shares", lambda a, n1, b, n2: (a / n1, b / n2))):
        hits = 0
        for _ in range(copies):
            fake = []
            for a, n1, b, n2 in strata:
                p1, p2 = share(a, n1, b, n2)
                fake.append((sum(rng.random() < p1 for _ in range(n1)), n1,
                             sum(rng.random() < p2 for _ in range(n2)), n2))
            hits += stratified_one_sided(fake) < 0.05
        print(f"synthetic, {name}: p < 0.05 in {hits} of {copies}")


def main():
    copies = 0
    if len(sys.argv) == 5 and sys.argv[3] == "--synthetic":
        copies = int(sys.argv[4])
    elif len(sys.argv) != 3:
        sys.exit(__doc__)
    restart, lifetime = runs(sys.argv[1], "restart"), runs(sys.argv[2], "down")
    print("| θ | restarted by one perturbation (95%) | failed restarts died after | live q̃ of the "
          "restarted | from established saltation, alive at the cap | Fisher p |")
    print("|---|---|---|---|---|---|")
    strata = []
    for theta in sorted(restart):
        rs = restart[theta]
        alive = [r for r in rs if r["lifetime_censored"] == "true"]
        dead = sorted(float(r["lifetime"]) for r in rs if r["lifetime_censored"] != "true")
        lo, hi = clopper_pearson(len(alive), len(rs))
        # A failed restart dies within a second; a restart that lived for a while and then died
        # is named on its own.
        quick = [x for x in dead if x < 1]
        died = f"{quick[0]:.2f}–{quick[-1]:.2f} s" if quick else ""
        for x in dead[len(quick):]:
            died += (", " if died else "") + f"one {x:.1f} s"
        died = died or "—"
        live = [float(r["live_q_tilde"]) for r in alive]
        q = f"{min(live):.5f}–{max(live):.5f}" if live else "—"
        ls = lifetime.get(theta)
        if ls:
            up = sum(1 for r in ls if r["lifetime_censored"] == "true")
            est = f"{up}/{len(ls)}"
            p = f"{fisher_one_sided(up, len(ls), len(alive), len(rs)):.3f}"
            if 0 < up + len(alive) < len(ls) + len(rs):  # a θ where all or none live says nothing
                strata.append((up, len(ls), len(alive), len(rs)))
        else:
            est, p = "— (not sampled)", "—"
        print(f"| {theta:g} | {len(alive)}/{len(rs)} ({share(lo)}–{share(hi)}) | {died} | {q} | {est} "
              f"| {p} |")
    if strata:
        print(f"\nover the {len(strata)} θs where both were sampled and some but not all lived: "
              f"p = {stratified_one_sided(strata):.2g} (exact, stratified by θ, one-sided)")
        if copies:
            synthetic(strata, copies)


if __name__ == "__main__":
    main()
