"""Argument checks shared by the public constructors.

Every check raises ValueError naming the parameter and the allowed range, so
bad input fails before any system is built or simulated.
"""

import math

__all__ = ["require_in_range", "require_int_in_range"]


def require_in_range(
    name,
    value,
    *,
    low=-math.inf,
    high=math.inf,
    low_inclusive=True,
    high_inclusive=True,
    allow_inf=False,
):
    """Returns float(value) if it lies in the range, else raises ValueError."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    lo = "[" if low_inclusive else "("
    hi = "]" if high_inclusive else ")"
    allowed = f"{lo}{low}, {high}{hi}"
    if math.isnan(x) or (math.isinf(x) and not allow_inf):
        raise ValueError(f"{name} must be finite and in {allowed}, got {value!r}")
    above = x >= low if low_inclusive else x > low
    below = x <= high if high_inclusive else x < high
    if not (above and below):
        raise ValueError(f"{name} must be in {allowed}, got {value!r}")
    return x


def require_int_in_range(name, value, *, low, high):
    """Returns int(value) if it is an integer in [low, high], else raises."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
    if not float(value).is_integer() or not (low <= value <= high):
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {value!r}")
    return int(value)
