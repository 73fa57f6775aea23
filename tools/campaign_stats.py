"""The statistics of a campaign's report: percentiles interpolated between ranks, and the
Wilson score interval of a success rate. Pure functions, tested in tests/tools/."""

import math
import statistics


def percentile(values, p):
    """The p-th percentile (an integer from 1 to 99), linear between the closest ranks (the
    "inclusive" method: numpy's default, and Excel's PERCENTILE.INC); None without values.
    Rounding the rank down instead made the p95 of 20 runs or fewer their maximum."""
    v = sorted(values)
    if not v:
        return None
    if len(v) == 1:
        return v[0]
    return statistics.quantiles(v, n=100, method="inclusive")[p - 1]


def wilson_interval(successes, n, z=1.959964):
    """The 95 % Wilson score interval (lower, upper) of a success rate: unlike the normal
    approximation it stays within [0, 1] and does not shrink to nothing at 0 or n successes."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    denominator = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denominator
    return (max(0.0, centre - half), min(1.0, centre + half))
