#!/usr/bin/env python3
"""Coefficients of rcac's single-precision erf for |x| < 1 (include/rcac/core/erf.hpp).

erf(x) = x + x * R(x^2) with R = P - 1, where P of degree 6 is the Chebyshev interpolant of
erf(sqrt(t)) / sqrt(t) on t in [0, 1], computed with mpmath to 40 digits. (x is exact and R small,
hence the -1: the rounding of R's coefficients and of its sum to float is then small beside erf's
own spacing.) Prints R's coefficients, lowest degree first, as C++ float literals.
Needs python3-mpmath.
"""
import mpmath as mp

mp.mp.dps = 40


def p_target(t):
    if t == 0:
        return 2 / mp.sqrt(mp.pi)
    return mp.erf(mp.sqrt(t)) / mp.sqrt(t)


def main():
    p, err = mp.chebyfit(p_target, [0, 1], 7, error=True)
    r = list(reversed(p))
    r[0] -= 1
    print(f"// R = P - 1 on t = x^2 in [0, 1], fit error of P {mp.nstr(err, 3)}")
    for c in r:
        print(f"    {float(c):.9e}f,")


if __name__ == "__main__":
    main()
