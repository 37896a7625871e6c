"""Geometric bisection: a threshold in a positive quantity located in log space.

A bandwidth limit spans decades, so its bracket [low, high] is halved in
log: the midpoint is sqrt(low * high) and the bracket's relative width
high / low - 1 shrinks to its square root each round. `below(x)` is the
caller's verdict, True on the low side of the threshold (stable, margin
kept) and False on the high side; bisection needs no continuity of whatever
decides it.

`LogBracket` holds one bracket (so a caller can advance many in lockstep,
e.g. one round of simulations at a time); `bisect_log` drives one to a
tolerance or for a number of rounds.
"""

import math

from exo_drake.math.validation import require_in_range, require_int_in_range

__all__ = [
    "LogBracket",
    "bisect_log",
    "log_midpoint",
    "require_log_bracket",
    "require_rel_tol",
]


def log_midpoint(low, high):
    """sqrt(low * high): the midpoint of [low, high] in log space."""
    return math.sqrt(low * high)


class LogBracket:
    """A bracket [low, high], 0 < low < high, of a threshold: `below(low)`
    holds and `below(high)` does not (the caller's claim; not evaluated)."""

    def __init__(self, low, high):
        self.low, self.high = require_log_bracket(low, high)

    def midpoint(self):
        """The next trial: log_midpoint(low, high)."""
        return log_midpoint(self.low, self.high)

    def update(self, x, below):
        """Moves the low end to x if `below` (x's verdict), else the high end."""
        if below:
            self.low = x
        else:
            self.high = x

    def relative_width(self):
        """high / low - 1."""
        return self.high / self.low - 1.0

    def splittable(self):
        """Whether the midpoint lies strictly inside in floating point."""
        return self.low < self.midpoint() < self.high


def require_log_bracket(low, high):
    """(float(low), float(high)) if 0 < low < high, both finite; else
    ValueError naming the bad end."""
    low = require_in_range(
        "low", low, low=0.0, low_inclusive=False, high=math.inf, high_inclusive=False
    )
    high = require_in_range(
        "high", high, low=0.0, low_inclusive=False, high=math.inf, high_inclusive=False
    )
    if not low < high:
        raise ValueError(f"high must be greater than low ({low!r}), got {high!r}")
    return low, high


def require_rel_tol(rel_tol, name="rel_tol"):
    """float(rel_tol) if it is finite and > 0; else ValueError naming `name`."""
    return require_in_range(
        name, rel_tol, low=0.0, low_inclusive=False, high=math.inf, high_inclusive=False
    )


def bisect_log(below, low, high, *, rel_tol=None, rounds=None):
    """The bracket (low, high) of the threshold of `below` after geometric
    bisection of [low, high].

    Each step evaluates `below` at sqrt(low * high) and moves the end on
    that side to it. It stops, given `rel_tol`, once high / low - 1 <=
    rel_tol (finite, > 0), or, given `rounds` (an integer >= 0), after that
    many evaluations; exactly one of the two. It also stops early when the
    bracket can no longer be split in floating point. `below(low)` is
    assumed True and `below(high)` False; neither end is evaluated.

    Example:
        >>> low, high = bisect_log(lambda x: x < 3.0, 1.0, 10.0, rel_tol=1e-6)
        >>> low < 3.0 <= high and high / low - 1.0 <= 1e-6
        True
    """
    if (rel_tol is None) == (rounds is None):
        raise ValueError("give exactly one of rel_tol and rounds")
    bracket = LogBracket(low, high)
    if rel_tol is not None:
        rel_tol = require_rel_tol(rel_tol)
        while bracket.relative_width() > rel_tol and bracket.splittable():
            x = bracket.midpoint()
            bracket.update(x, below(x))
    else:
        rounds = require_int_in_range("rounds", rounds, low=0, high=math.inf)
        for _ in range(rounds):
            if not bracket.splittable():
                break
            x = bracket.midpoint()
            bracket.update(x, below(x))
    return bracket.low, bracket.high
