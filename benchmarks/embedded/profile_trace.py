#!/usr/bin/env python3
"""Where the instructions of one kernel call go, from a QEMU execution trace (profile.sh).

Input: a `qemu-system-arm -singlestep -d exec,nochain` log of the bare-metal harness (one line per
executed instruction), the image built with -g, and the kernel's wrapper symbol. A *timed call* is the
stretch from the wrapper's first instruction, entered from timed_call(), to the return into
timed_call(): exactly what the harness's SysTick window measures, minus the call and return. The
first `--calls` timed calls of the kernel are averaged (the harness's first variant of it).

Output (Markdown on stdout): mean instructions per call; the instruction mix (executed divisions and
square roots counted, not just reachable ones); the instructions by source file and by source line
(the innermost frame of the inlining chain that lies in include/rcac, else the library function); the
instructions by rcac function (the innermost inlined frame that is an rcac function: what it costs with the
Eigen and std code inlined into it, without the rcac functions inlined into it); and the functions called
out of line.
"""
import argparse
import collections
import re
import subprocess
import sys


def symbols(elf):
    out = subprocess.run(["arm-none-eabi-nm", "-S", elf], capture_output=True, text=True, check=True).stdout
    table = {}
    for line in out.splitlines():
        f = line.split()
        if len(f) == 4 and f[2] in "Tt":
            table[f[3]] = (int(f[0], 16), int(f[1], 16))
    return table


def timed_calls(log, entry, caller, limit):
    """Lists of PCs, one per timed call of the kernel."""
    pc_re = re.compile(r"\[[0-9a-f]+/([0-9a-f]+)/")
    calls, cur, prev = [], None, None
    with open(log, errors="replace") as f:
        for line in f:
            if not line.startswith("Trace"):
                continue
            m = pc_re.search(line)
            if not m:
                continue
            pc = int(m.group(1), 16)
            in_caller = caller[0] <= pc < caller[1]
            if cur is None:
                if pc == entry and prev is not None and caller[0] <= prev < caller[1]:
                    cur = [pc]
            elif in_caller:
                calls.append(cur)
                cur = None
                if len(calls) == limit:
                    break
            else:
                cur.append(pc)
            prev = pc
    return calls


def disassembly(elf):
    out = subprocess.run(["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", elf], capture_output=True,
                         text=True, check=True).stdout
    ins = {}
    for line in out.splitlines():
        m = re.match(r"\s+([0-9a-f]+):\s+(\S+)\s*(.*)", line)
        if m:
            ins[int(m.group(1), 16)] = (m.group(2), m.group(3))
    return ins


def source_frames(elf, pcs):
    """PC -> [(function, file:line), ...], innermost inlined frame first."""
    frames = {}
    pcs = sorted(pcs)
    for i in range(0, len(pcs), 2000):
        chunk = pcs[i:i + 2000]
        out = subprocess.run(["arm-none-eabi-addr2line", "-a", "-f", "-i", "-C", "-e", elf] +
                             [hex(p) for p in chunk], capture_output=True, text=True, check=True).stdout
        lines = out.splitlines()
        j, pc = 0, None
        while j < len(lines):
            if lines[j].startswith("0x"):
                pc = int(lines[j], 16)
                frames[pc] = []
                j += 1
                continue
            frames[pc].append((lines[j], lines[j + 1] if j + 1 < len(lines) else "??:0"))
            j += 2
    return frames


def short_function(name):
    while True:
        stripped = re.sub(r"<[^<>]*>", "", name)
        if stripped == name:
            break
        name = stripped
    return re.sub(r"\(.*", "", name)


def classify(op):
    if op.startswith("vdiv"):
        return "vdiv (FP divide)"
    if op.startswith("vsqrt"):
        return "vsqrt (FP square root)"
    if op.startswith(("vldr", "vstr", "vldm", "vstm", "vpush", "vpop")):
        return "FP load/store (incl. vpush/vpop)"
    if op.startswith(("vcmp", "vmrs")):
        return "FP compare + flag transfer"
    if op.startswith("vmov") or op.startswith("vsel"):
        return "FP move/select"
    if op.startswith("v"):
        return "FP arithmetic"
    if op.startswith(("ldr", "str", "ldm", "stm", "push", "pop")):
        return "integer load/store (incl. push/pop)"
    if op in ("bl", "blx", "bx") or op.startswith(("b", "cb", "tb")):
        return "branch / call / return"
    return "integer ALU, it, other"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log")
    ap.add_argument("elf")
    ap.add_argument("--kernel", default="kernel_autopilot_f")
    ap.add_argument("--calls", type=int, default=32)
    ap.add_argument("--top", type=int, default=25)
    a = ap.parse_args()

    syms = symbols(a.elf)
    if a.kernel not in syms or "timed_call" not in syms:
        sys.exit(f"profile_trace: {a.kernel} or timed_call not in {a.elf}")
    entry = syms[a.kernel][0]
    tc = syms["timed_call"]
    calls = timed_calls(a.log, entry, (tc[0], tc[0] + tc[1]), a.calls)
    if len(calls) < a.calls:
        sys.exit(f"profile_trace: found {len(calls)} timed calls of {a.kernel}, expected {a.calls}")
    n = len(calls)
    count = collections.Counter()
    for c in calls:
        count.update(c)
    total = sum(count.values()) / n
    ins = disassembly(a.elf)
    frames = source_frames(a.elf, list(count))

    mix = collections.Counter()
    files = collections.Counter()
    lines = collections.Counter()
    functions = collections.Counter()
    called = collections.Counter()
    slow = collections.Counter()  # executed vdiv/vsqrt by source
    for pc, k in count.items():
        op, args = ins.get(pc, ("?", ""))
        mix[classify(op)] += k / n
        if op in ("bl", "blx"):
            m = re.search(r"<([^>+]+)", args)
            called[m.group(1) if m else args] += k / n
        fr = frames.get(pc) or [("??", "??:0")]
        files[fr[0][1].split("/")[-1].split(":")[0].split(" ")[0]] += k / n
        where = None
        for fn, loc in fr:
            if "/include/rcac/" in loc:
                where = "include/" + loc.split("/include/")[-1].split(" ")[0]
                break
        place = where or "(library) " + short_function(fr[0][0])
        lines[place] += k / n
        owner = next((short_function(fn) for fn, loc in fr if "/include/rcac/" in loc and "rcac::" in fn), None)
        functions[owner or "(library) " + short_function(fr[0][0])] += k / n
        if op.startswith(("vdiv", "vsqrt")):
            slow[(op.split(".")[0], place)] += k / n

    divs = mix["vdiv (FP divide)"] + mix["vsqrt (FP square root)"]
    print(f"# Profile of `{a.kernel}`: {n} timed calls, {total:.1f} instructions per call\n")
    print(f"Executed FP divisions and square roots per call: {divs:.1f}.\n")
    print("| instruction class | per call | share |\n|---|---:|---:|")
    for k, v in mix.most_common():
        print(f"| {k} | {v:.1f} | {100 * v / total:.1f} % |")
    print("\n| source file (innermost frame) | instructions per call | share |\n|---|---:|---:|")
    for k, v in files.most_common(a.top):
        print(f"| {k} | {v:.1f} | {100 * v / total:.1f} % |")
    print("\n| source line (innermost rcac frame) | instructions per call |\n|---|---:|")
    for k, v in lines.most_common(a.top):
        print(f"| {k} | {v:.1f} |")
    print("\n| rcac function (innermost rcac frame) | instructions per call | share |\n|---|---:|---:|")
    for k, v in functions.most_common(a.top):
        print(f"| `{k}` | {v:.1f} | {100 * v / total:.1f} % |")
    print("\n| divisions and square roots (source line) | executed per call |\n|---|---:|")
    for (op, where), v in slow.most_common():
        print(f"| {op} {where} | {v:.1f} |")
    print("\n| called out of line | calls per call |\n|---|---:|")
    demangled = subprocess.run(["c++filt"], input="\n".join(called), capture_output=True, text=True).stdout
    names = dict(zip(called, demangled.splitlines())) if demangled else {}
    for k, v in called.most_common(a.top):
        print(f"| `{short_function(names.get(k, k))}` | {v:.1f} |")


if __name__ == "__main__":
    main()
