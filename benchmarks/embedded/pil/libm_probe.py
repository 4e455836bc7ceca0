#!/usr/bin/env python3
"""Compares newlib's float libm on the Cortex-M (libm_probe.cpp under QEMU) with the host's libm
(glibc's libm.so.6 through ctypes, the library the host's quadcopter calls), function by function.

    libm_probe.py ELF MACHINE CPU

Prints, per function, how many of the 20,000 inputs give another float on the target than on the host,
the largest difference in units in the last place, and one input where they differ. Exits 1 if QEMU or
the image fails.
"""
import ctypes
import os
import struct
import subprocess
import sys
import tempfile

N = 20000
FUNCS = ["atan2f", "sinf", "cosf", "erff", "expf", "tanhf", "atanf"]


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def lcg():
    s = 12345
    while True:
        s = (s * 1664525 + 1013904223) & 0xFFFFFFFF
        yield s >> 8


def inputs():
    g = lcg()

    def nxt(lo, hi):
        # lo + (hi - lo) * (v * 2^-24), in float as the image computes it (no contraction at -O2 here:
        # libm_probe.cpp is built with -ffp-contract=off)
        v = f32(next(g) * (1.0 / 16777216.0))
        return f32(f32(lo) + f32(f32(f32(hi) - f32(lo)) * v))

    for _ in range(N):
        y, x, a, e = nxt(-1.0, 1.0), nxt(-1.0, 1.0), nxt(-3.2, 3.2), nxt(-3.0, 3.0)
        yield y, x, a, e


def ordered(x):
    i = struct.unpack("<i", struct.pack("<f", x))[0]
    return i if i >= 0 else -(i & 0x7FFFFFFF)


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    elf, machine, cpu = sys.argv[1:]
    if not os.path.isfile(elf):
        sys.exit(f"libm_probe.py: {elf}: no such file")
    libm = ctypes.CDLL("libm.so.6")
    for name in FUNCS:
        fn = getattr(libm, name)
        fn.restype = ctypes.c_float
        fn.argtypes = [ctypes.c_float] * (2 if name == "atan2f" else 1)
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run(["qemu-system-arm", "-machine", machine, "-cpu", cpu, "-nographic", "-monitor", "none",
                            "-serial", "none", "-semihosting-config", "enable=on,target=native",
                            "-kernel", os.path.abspath(elf)], cwd=d, capture_output=True, text=True, timeout=600)
        if r.returncode != 0:
            sys.exit(f"libm_probe.py: the image failed ({r.returncode}): {r.stdout}{r.stderr}")
        raw = open(os.path.join(d, "probe.out"), "rb").read()
    target = struct.unpack(f"<{len(raw) // 4}f", raw)
    stats = {n: [0, 0, None] for n in FUNCS}
    for k, (y, x, a, e) in enumerate(inputs()):
        host = [libm.atan2f(y, x), libm.sinf(a), libm.cosf(a), libm.erff(e), libm.expf(f32(-e * e)),
                libm.tanhf(e), libm.atanf(e)]
        args = [(y, x), (a,), (a,), (e,), (f32(-e * e),), (e,), (e,)]
        for j, name in enumerate(FUNCS):
            t = target[7 * k + j]
            h = f32(host[j])
            if struct.pack("<f", t) != struct.pack("<f", h):
                s = stats[name]
                s[0] += 1
                s[1] = max(s[1], abs(ordered(t) - ordered(h)))
                if s[2] is None:
                    s[2] = (args[j], h, t)
    print(f"| function | inputs differing (of {N:,}) | largest difference, ULP | e.g. input → host, target |")
    print("|---|---|---|---|")
    for name in FUNCS:
        n, u, ex = stats[name]
        eg = "–" if ex is None else (", ".join(f"{v:.9g}" for v in ex[0]) + f" → {ex[1]:.9g}, {ex[2]:.9g}")
        print(f"| {name} | {n:,} | {u} | {eg} |")


if __name__ == "__main__":
    main()
