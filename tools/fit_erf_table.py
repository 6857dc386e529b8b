"""Writes neural/erf_table.inc: erf on [0, 4) as 32 cubics, one per interval
[k / 8, (k + 1) / 8), in t = 8 |z| - k in [0, 1) (neural/gelu.hpp).

Each cubic is the least-squares fit to erf at 200 Chebyshev nodes of its
interval (double precision, scipy.special.erf), the first one through the
origin so that erf(0) = 0 and the table is odd, the last one the constant 1
(erf(z) = 1 - erfc(z) with erfc below 4.2e-8 there), so that erf is exactly 1
from |z| = 3.875 on, as in float32 from 3.92; the largest error of the
table in double is printed (3.5e-7 when written). Run from the repository
root: /usr/bin/python3 tools/fit_erf_table.py
"""
import numpy as np
from scipy.special import erf

INTERVALS, DEGREE, NODES = 32, 3, 200


def fit():
    coeffs = np.zeros((DEGREE + 1, INTERVALS))
    worst = 0.0
    nodes = 0.5 - 0.5 * np.cos(np.pi * (np.arange(NODES) + 0.5) / NODES)
    check = np.linspace(0.0, 1.0, 4001)
    for k in range(INTERVALS):
        y = erf((k + nodes) / 8)
        if k == 0:  # through the origin: erf(0) = 0 exactly, and the table is odd
            a = np.stack([nodes ** d for d in range(1, DEGREE + 1)], axis=1)
            c = np.concatenate([[0.0], np.linalg.lstsq(a, y, rcond=None)[0]])
        elif k == INTERVALS - 1:  # 1 exactly: erfc(3.875) = 4.2e-8, below the fit's error
            c = np.array([1.0] + [0.0] * DEGREE)
        else:
            c = np.polynomial.polynomial.polyfit(nodes, y, DEGREE)
        coeffs[:, k] = c
        err = np.polynomial.polynomial.polyval(check, c) - erf((k + check) / 8)
        worst = max(worst, float(np.max(np.abs(err))))
    return coeffs, worst


def main():
    coeffs, worst = fit()
    lines = ["// Written by tools/fit_erf_table.py; do not edit. erf(z) = sum_d",
             "// kErfTable[d][k] t^d on interval k = floor(8 |z|), t = 8 |z| - k.",
             f"// Largest error of the fit (double precision): {worst:.2e}."]
    for d in range(DEGREE + 1):
        values = ", ".join(f"{v:.9e}f" for v in coeffs[d])
        lines.append(f"{{{values}}},")
    with open("neural/erf_table.inc", "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"neural/erf_table.inc: {INTERVALS} cubics, largest error {worst:.2e}")


if __name__ == "__main__":
    main()
