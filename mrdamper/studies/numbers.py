"""How numbers are rounded for ``results.json`` and the reports."""


def rounded(value, digits=6):
    """``value`` as a float rounded to ``digits`` decimals."""
    return float(round(float(value), digits))
