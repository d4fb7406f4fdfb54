"""Regenerate the reference data in this folder (see README.md).

Run from the repository root with the test extras installed:

    python tests/data/generate.py

Nothing here imports emdamper: the polynomials are the paper's, expanded by
hand below, evaluated by python-control; the peaks are found with mpmath at
40 digits on the same printed formulas.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import control
import mpmath as mp
import numpy as np

HERE = Path(__file__).parent
# The paper's table of the two case studies.
DEVICES = {
    "EHA": {"m_eq": 100.0, "c_eq": 1000.0, "c_1": 1.7e4, "c_m": 50.0, "k_m": 3.2e4},
    "ROT": {"m_eq": 5.6, "c_eq": 250.0, "c_1": math.inf, "c_m": 50.0, "k_m": 2e5},
}
FREQUENCIES_HZ = np.logspace(-1, 3, 41)


def polynomials(m_eq, c_eq, c_1, c_m, k_m):
    """The paper's numerators and D(s), expanded in powers of s (highest first)."""
    if math.isinf(c_1):
        # H_a = (k_m + s c_m) / (m_eq s^2 + (c_eq + c_m) s + k_m)
        den = [m_eq, c_eq + c_m, k_m]
        num_a = [c_m, k_m]
    else:
        # D = c_1 (k_m + s c_m) + (s m_eq + c_eq)(k_m + s (c_m + c_1))
        den = [
            m_eq * (c_m + c_1),
            c_1 * c_m + m_eq * k_m + c_eq * (c_m + c_1),
            c_1 * k_m + c_eq * k_m,
        ]
        num_a = [c_1 * c_m, c_1 * k_m]
    num_v = np.polymul(num_a, [m_eq, c_eq]).tolist()
    return num_a, num_v, den


def mp_peaks(m_eq, c_eq, c_1, c_m, k_m):
    mp.mp.dps = 40
    m, ce, cm, k = (mp.mpf(x) for x in (m_eq, c_eq, c_m, k_m))
    c1 = None if math.isinf(c_1) else mp.mpf(c_1)

    def h_a(w):
        s = 1j * w
        if c1 is None:
            return (k + s * cm) / (m * s**2 + (ce + cm) * s + k)
        return c1 * (k + s * cm) / (c1 * (k + s * cm) + (s * m + ce) * (k + s * (cm + c1)))

    def h_v(w):
        return h_a(w) * (1j * w * m + ce)

    def peak(function):
        grid = [10 ** (x / 200) for x in range(-400, 1200)]
        best = max(grid, key=lambda w: function(mp.mpf(w)))
        w = mp.findroot(lambda w: mp.diff(function, w), mp.mpf(best))
        return w, function(w)

    w_a, g_a = peak(lambda w: abs(h_a(w)))
    w_v, g_v = peak(lambda w: abs(h_v(w)))
    w_p, phase = peak(lambda w: mp.arg(h_v(w)))
    hz = lambda w: float(w / (2 * mp.pi))  # noqa: E731
    return {
        "resonance_frequency_hz": hz(w_a),
        "static_force_gain": float(abs(h_a(mp.mpf(0)))),
        "resonant_force_gain": float(g_a),
        "static_impedance_gain": float(abs(h_v(mp.mpf(0)))),
        "resonant_impedance_gain": float(g_v),
        "peak_phase_deg": float(mp.degrees(phase) - 180),
        "phase_at_force_resonance_deg": float(mp.degrees(mp.arg(h_v(w_a))) - 180),
        "impedance_resonance_frequency_hz": hz(w_v),
        "peak_phase_frequency_hz": hz(w_p),
    }


def main() -> None:
    rows = []
    features = {}
    for name, p in DEVICES.items():
        num_a, num_v, den = polynomials(**p)
        omega = 2 * np.pi * FREQUENCIES_HZ
        for quantity, num in (("H_a", num_a), ("H_v", num_v)):
            response = control.tf(num, den).frequency_response(omega).complex.ravel()
            rows += [
                [name, quantity, repr(f), repr(z.real), repr(z.imag)]
                for f, z in zip(FREQUENCIES_HZ.tolist(), response.tolist(), strict=True)
            ]
        features[name] = mp_peaks(**p)
    with (HERE / "preset_responses.csv").open("w", newline="") as stream:
        writer = csv.writer(stream, lineterminator="\n")
        writer.writerow(["device", "quantity", "frequency_hz", "real", "imag"])
        writer.writerows(rows)
    (HERE / "preset_features.json").write_text(json.dumps(features, indent=2) + "\n")


if __name__ == "__main__":
    main()
