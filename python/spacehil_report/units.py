"""SI inside, display units only at the plot and table edge."""
import numpy as np

# SI unit -> (display unit, factor): positions of a few mm and angles of a few degrees are read
# at a glance in mm and deg; the loop timing of tens of ms in ms.
DISPLAY = {
    "m": ("mm", 1e3),
    "rad": ("deg", 180.0 / np.pi),
    "s": ("ms", 1e3),
    "N m": ("N m", 1.0),
}


def display(values, si_unit):
    """(values in the display unit, the display unit's name)."""
    unit, factor = DISPLAY[si_unit]
    return np.asarray(values, dtype=float) * factor, unit


def display_duration(values):
    """Durations in ms, or in us when they are all far below a millisecond (CPU times)."""
    values = np.asarray(values, dtype=float)
    if values.size and np.nanmax(np.abs(values)) < 1e-4:
        return values * 1e6, "us"
    return display(values, "s")


def fmt(value, digits=3):
    """A number for a table: `digits` significant digits, no exponent for ordinary sizes."""
    value = float(value)
    if value == 0.0 or not np.isfinite(value):
        return f"{value:g}"
    if 1e-3 <= abs(value) < 1e5:
        decimals = max(digits - 1 - int(np.floor(np.log10(abs(value)))), 0)
        return f"{value:.{decimals}f}"
    return f"{value:.{digits - 1}e}"
