"""Exact discrete laws and the tail of their sum, shared by restart-table.py (Fisher's exact test
and its stratified form) and width-table.py (the conditional test of two death rates). Each law
is a list of probabilities indexed by the count, from 0. Standard library only."""
import math


def binomial(n, p):
    """The law of a Binomial(n, p) count."""
    return [math.comb(n, i) * p**i * (1 - p) ** (n - i) for i in range(n + 1)]


def hypergeometric(n1, n2, k):
    """The law of the first group's successes, k successes among n1 + n2 drawn at random."""
    total = math.comb(n1 + n2, k)
    return [math.comb(n1, i) * math.comb(n2, k - i) / total if i >= k - n2 else 0.0
            for i in range(min(n1, k) + 1)]


def tail_of_sum(laws, observed):
    """P(the sum of independent counts with these laws >= observed): the exact law of the sum is
    the convolution of theirs."""
    law = [1.0]
    for step in laws:
        new = [0.0] * (len(law) + len(step) - 1)
        for x, px in enumerate(law):
            for y, py in enumerate(step):
                new[x + y] += px * py
        law = new
    return sum(law[observed:])
