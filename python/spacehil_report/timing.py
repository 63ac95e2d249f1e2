"""Long loop iterations and torque peaks: the instants figures 14-17 mark."""
from dataclasses import dataclass

import numpy as np

from .data import FAULT_DEADLINE_MISS, FAULT_LONG_ITERATION

# A loop iteration is "long" when its period exceeds the nominal one by this factor: the
# paper's figure 14 shows spikes of several times the 0.025 s period, while jitter of a
# real-time loop stays far below 50 %.
LONG_FACTOR = 1.5


@dataclass
class LongIterations:
    nominal: float        # s, the scenario's control period
    threshold: float      # s
    index: np.ndarray     # log rows whose period (time since the previous row) was long
    intervals: list       # [(t0, t1)] s, the time the robot waited for a command


def long_iterations(t, period, faults, nominal):
    """Rows closing a long iteration: period above the threshold, or flagged by the loop.

    A long iteration is flagged (fault bit 4, or 8 for a real-time deadline miss) on the row
    whose computation took long; the stall shows up in the *next* row's period, so a flag
    marks the interval up to the next row.
    """
    threshold = LONG_FACTOR * nominal
    long_rows = period > threshold
    flagged = (faults & (FAULT_LONG_ITERATION | FAULT_DEADLINE_MISS)) != 0
    long_rows[1:] |= flagged[:-1]
    index = np.flatnonzero(long_rows)
    intervals = [(t[i] - max(period[i], 0.0), t[i]) for i in index]
    return LongIterations(nominal=nominal, threshold=threshold, index=index, intervals=intervals)


def peak_window_mask(t, peak_times, half_width):
    """True for samples within half_width of any peak: what figures 16-17 leave out of y-limits."""
    mask = np.zeros(t.shape, dtype=bool)
    for tp in peak_times:
        mask |= np.abs(t - tp) <= half_width
    return mask


def ylim_excluding(arrays, mask, pad=0.08):
    """y-limits covering every array outside `mask`; None when nothing is masked (auto)."""
    if not mask.any() or mask.all():
        return None
    kept = np.concatenate([np.asarray(a)[~mask] for a in arrays])
    lo, hi = float(kept.min()), float(kept.max())
    margin = pad * max(hi - lo, 1e-9)
    return lo - margin, hi + margin
