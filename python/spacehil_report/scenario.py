"""What the run was: scenario settings from the log, and the disturbances it injected."""
import json
from dataclasses import dataclass

import numpy as np

FAULT_DROPPED = 1
FAULT_DELAYED = 2


def parse_scenario_yaml(text):
    """{section: {key: value}} and top-level scalars from the log's `scenario_yaml`.

    The log holds the complete scenario as written by scenario_to_yaml (two levels, flow
    lists, JSON-compatible scalars), so a small reader is enough and keeps the report free of
    a YAML dependency; the full text is shown verbatim in the report anyway.
    """
    out, section = {}, None
    for line in text.splitlines():
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        key, sep, value = stripped.partition(":")
        if not sep:
            continue
        value = value.strip()
        if line[0] not in " \t":
            section = None if value else out.setdefault(key, {})
            if value:
                out[key] = _scalar(value)
        elif section is not None and len(line) - len(line.lstrip()) == 2:
            section[key] = _scalar(value)
    return out


def _scalar(text):
    if text in ("true", "false"):
        return text == "true"
    try:
        return json.loads(text)
    except ValueError:
        return text


@dataclass
class Disturbances:
    items: list           # human-readable, one per injected disturbance
    delayed: int          # commands delayed / dropped / long iterations (from the log's bits)
    dropped: int
    long_iterations: int
    encoder_noise: float  # rad (std)
    torque_noise: float   # N m (std)
    testbed_kind: str     # "ideal", "mujoco", ...

    @property
    def any(self):
        return bool(self.items)


def _number(section, key):
    value = section.get(key, 0.0)
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else 0.0


def disturbances(settings, faults, long_count, period, verdict=None):
    """Delay and noise the run injected: from the log's fault bits (what happened), the
    test-bed settings (noise leaves no bit) and the validation's verdict flags."""
    testbed = settings.get("testbed", {}) if isinstance(settings.get("testbed"), dict) else {}
    delayed = int(np.count_nonzero(faults & FAULT_DELAYED))
    dropped = int(np.count_nonzero(faults & FAULT_DROPPED))
    enc = _number(testbed, "encoder_noise_std_rad")
    res = _number(testbed, "encoder_resolution_rad")
    tau = _number(testbed, "torque_noise_std_Nm")
    items = []
    if delayed:
        items.append(f"{delayed} commands delayed (command delay of "
                     f"{_number(settings.get('faults', {}), 'command_delay_cycles'):g} cycles "
                     f"of {period * 1e3:g} ms, jitter "
                     f"{_number(settings.get('faults', {}), 'command_delay_jitter_cycles'):g})")
    if dropped:
        items.append(f"{dropped} commands dropped")
    if long_count:
        items.append(f"{long_count} long loop iterations")
    if enc > 0:
        items.append(f"encoder noise sigma {np.degrees(enc):.3g} deg")
    if res > 0:
        items.append(f"encoder resolution {np.degrees(res):.3g} deg")
    if tau > 0:
        items.append(f"torque-sensor noise sigma {tau:.3g} N m")
    faults_section = settings.get("faults", {}) if isinstance(settings.get("faults"), dict) else {}
    if faults_section.get("profile") == "paper":
        items.append(f"the paper's fault profile (a {period * 1e3:g} ms loop with random long "
                     "iterations)")
    verdict = verdict if isinstance(verdict, dict) else {}
    if verdict.get("noise_injected") and not (enc > 0 or res > 0 or tau > 0):
        items.append("measurement noise (reported by spacehil validate)")
    if verdict.get("delay_injected") and not (delayed or dropped or long_count or
                                              faults_section.get("profile") == "paper"):
        items.append("delay or loop faults configured (reported by spacehil validate)")
    return Disturbances(items, delayed, dropped, long_count, enc, tau,
                        str(testbed.get("kind", "")))
