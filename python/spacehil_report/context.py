"""A run and its validation, with the loop's long iterations: what figures and tables share."""
from dataclasses import dataclass

import numpy as np

from .timing import long_iterations, peak_window_mask


@dataclass
class Context:
    log: object
    val: object
    long: object          # timing.LongIterations

    @classmethod
    def make(cls, log, val):
        d = log.data
        nominal = float(log.attrs.get("control_period", np.median(d["period"][1:])))
        return cls(log, val, long_iterations(d["t"], d["period"], d["faults"], nominal))

    def peaks(self, joint):
        """(times, values) of the detected torque-difference peaks of joint 1..n."""
        v = self.val.data
        sel = v["/torque/peaks/joint"].astype(int) == joint
        return v["/torque/peaks/t"][sel], v["/torque/peaks/value"][sel]

    def peak_mask(self, joint):
        """Samples figures 16-17 leave out of their y-limits: around the detected peaks of the
        joint and around every long iteration, where the approximated trajectory rings."""
        t = self.val.data["/torque/t"]
        # Two loop periods, and at fast loops no less than the servo's settling (tens of ms).
        margin = max(2.0 * self.long.nominal, 0.05)
        mask = peak_window_mask(t, self.peaks(joint)[0], margin)
        for t0, t1 in self.long.intervals:
            mask |= (t >= t0 - margin) & (t <= t1 + margin)
        return mask

    def max_outside_peaks(self, name):
        """Per-joint max |name| (an N x n torque dataset) outside the peak windows: what the
        paper's figure 17, whose y-limits leave the peaks out, lets one read."""
        values = self.val.data[name]
        out = []
        for j in range(values.shape[1]):
            kept = np.abs(values[~self.peak_mask(j + 1), j])
            out.append(float(kept.max()) if kept.size else float("nan"))
        return out
