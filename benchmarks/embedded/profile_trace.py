#!/usr/bin/env python3
"""Where the instructions of one kernel call go, from a QEMU execution trace (profile.sh).

Input: a `qemu-system-arm -singlestep -d exec,nochain` log of the bare-metal harness (one line per
executed instruction), the image built with -g, and the kernel's wrapper symbol. A *timed call* is the
stretch from the wrapper's first instruction, entered from timed_call(), to the return into
timed_call(): exactly what the harness's SysTick window measures, minus the call and return. The
first `--calls` timed calls of the kernel are averaged (the harness's first variant of it; `--skip N`
passes over the first N, 32 per variant: `--skip 32` is the autopilot's px4-schedule variant).

Output (Markdown on stdout): mean instructions per call; the instruction mix (executed divisions and
square roots counted, not just reachable ones); the instructions by source file and by source line
(the innermost frame of the inlining chain that lies in include/rcac, else the library function); the
instructions by rcac function (the innermost inlined frame that is an rcac function: what it costs with the
Eigen and std code inlined into it, without the rcac functions inlined into it); and the functions called
out of line.

With --model (Cortex-M7 only) each timed call's executed instruction stream is also handed, as straight-line
code, to llvm-mca with LLVM's Cortex-M7 scheduling model (dual issue, in order, per-instruction latencies and
units), which gives an estimated cycle count per call and, from the cycle at which each instruction is
dispatched, the cycles by rcac function (an instruction is charged the cycles since the previous one was
dispatched, its stall included). The stream is adapted where the model or its assembler cannot take it, each
change keeping the instruction's pipeline class: vcmpe becomes vcmp and a compare with #0 a compare with
itself (the model has neither form); `it` becomes a nop and the instructions it predicates lose their condition
(the model has no IT); bl becomes b (the model charges a call 100 cycles as an unknown); `ldr pc, [sp], #4`
becomes `pop {pc}` (llvm-mca 14 crashes on it); a load or store with a negative offset or a writeback
loses its `.w` (its assembler rejects, or llvm-mca 14 crashes on, that spelling of the same encoding); branch targets become one label (the stream already is the
executed path). What the model leaves out, the report says.
"""
import argparse
import collections
import re
import shutil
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


CONDITION = r"(eq|ne|cs|hs|cc|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le)"


def model_source(pcs, ins):
    """The executed instructions of one call as assembly llvm-mca's Cortex-M7 model accepts."""
    out, predicated = ["L:"], 0
    for pc in pcs:
        op, args = ins[pc]
        value = re.search(r"@ 0x[0-9a-f]+\s+(\S+)", args)
        if op.startswith("vmov") and "#" in args and value:  # objdump prints the encoded immediate
            args = re.sub(r"#\S+", "#" + value.group(1), args.split("@")[0])
        args = args.split("@")[0].split(";")[0].strip()
        if re.fullmatch(r"it[et]*", op):
            predicated = len(op) - 1
            out.append("nop")
            continue
        if predicated:
            base, dot, rest = op.partition(".")
            op = re.sub(CONDITION + "$", "", base) + dot + rest
            predicated -= 1
        # A negative offset or a writeback (pre- or post-indexed): llvm-mca's assembler rejects the
        # .w spelling or crashes on it (the same 32-bit encoding is chosen without it).
        if op.endswith(".w") and (re.search(r"#-\d+\]", args) or re.search(r"\]!$|\], #-?\d+$", args)):
            op = op[:-2]
        if op.startswith("vcmpe"):
            op = "vcmp" + op[5:]
        zero = re.fullmatch(r"([sd]\d+), #0(\.0)?", args)
        if op.startswith("vcmp") and zero:
            args = f"{zero.group(1)}, {zero.group(1)}"
        if op in ("bl", "blx") and not re.fullmatch(r"r\d+|lr|ip", args):
            op, args = "b", "L"
        elif re.match(r"(b|cbz|cbnz)", op) and not op.startswith(("bic", "bfi", "bfc", "bx")):
            args = re.sub(r"[0-9a-f]+ <[^>]*>$", "L", args)
        if op.startswith("ldr") and args.startswith("pc,"):
            op, args = "pop", "{pc}"
        out.append(f"{op} {args}")
    return "\n".join(out) + "\n"


def model_dispatch(pcs, ins):
    """(total cycles, dispatch cycle of each instruction) by llvm-mca's Cortex-M7 model."""
    r = subprocess.run(["llvm-mca", "-mtriple=thumbv7em-none-eabihf", "-mcpu=cortex-m7", "-iterations=1",
                        "-timeline", "-timeline-max-cycles=1000000"],
                       input=model_source(pcs, ins), capture_output=True, text=True)
    total = re.search(r"Total Cycles:\s+(\d+)", r.stdout)
    if r.returncode != 0 or not total:
        sys.exit("profile_trace: llvm-mca failed: " + r.stderr[:2000])
    dispatch = [m.group(1).index("D") for m in re.finditer(r"^\[0,\d+\]\s+(\S.*)$", r.stdout, re.M)]
    if len(dispatch) != len(pcs):
        sys.exit(f"profile_trace: llvm-mca timeline has {len(dispatch)} rows for {len(pcs)} instructions")
    return int(total.group(1)), dispatch


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log")
    ap.add_argument("elf")
    ap.add_argument("--kernel", default="kernel_autopilot_f")
    ap.add_argument("--calls", type=int, default=32)
    ap.add_argument("--skip", type=int, default=0,
                    help="timed calls to pass over first (32 per earlier variant of the kernel)")
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--model", action="store_true", help="cycles by llvm-mca's Cortex-M7 model (see above)")
    ap.add_argument("--mhz", type=float, default=480.0, help="clock for the model's time (STM32H743: 480)")
    a = ap.parse_args()
    if a.model and not shutil.which("llvm-mca"):
        sys.exit("profile_trace: --model needs llvm-mca (Debian package llvm)")

    syms = symbols(a.elf)
    if a.kernel not in syms or "timed_call" not in syms:
        sys.exit(f"profile_trace: {a.kernel} or timed_call not in {a.elf}")
    entry = syms[a.kernel][0]
    tc = syms["timed_call"]
    calls = timed_calls(a.log, entry, (tc[0], tc[0] + tc[1]), a.skip + a.calls)[a.skip:]
    if len(calls) < a.calls:
        sys.exit(f"profile_trace: found {len(calls)} timed calls of {a.kernel} after the first {a.skip}, "
                 f"expected {a.calls}")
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
    owners = {}  # pc -> rcac function, as in the functions table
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
        owners[pc] = owner or "(library) " + short_function(fr[0][0])
        functions[owners[pc]] += k / n
        if op.startswith(("vdiv", "vsqrt")):
            slow[(op.split(".")[0], place)] += k / n

    divs = mix["vdiv (FP divide)"] + mix["vsqrt (FP square root)"]
    skipped = f" (after the first {a.skip})" if a.skip else ""
    print(f"# Profile of `{a.kernel}`: {n} timed calls{skipped}, {total:.1f} instructions per call\n")
    print(f"Executed FP divisions and square roots per call: {divs:.1f}.\n")
    if a.model:
        cycles, charged = [], collections.Counter()
        for c in calls:
            t, dispatch = model_dispatch(c, ins)
            cycles.append(t)
            previous = 0
            for pc, d in zip(c, dispatch):
                charged[owners[pc]] += (d - previous) / n
                previous = d
        mean = sum(cycles) / n
        print(f"**Cycle estimate, LLVM Cortex-M7 model (llvm-mca): {mean:.0f} cycles per call** (min {min(cycles)}, "
              f"max {max(cycles)}), {mean / total:.2f} cycles per instruction, {mean / a.mhz:.2f} µs at "
              f"{a.mhz:.0f} MHz. Not a measurement: the model assumes every branch predicted, zero-wait-state "
              "memory (TCM or cache hits) and no interrupt; the stream adaptations are listed in "
              "profile_trace.py.\n")
        print("| rcac function (innermost rcac frame) | model cycles per call | instructions per call | cycles per instruction |")
        print("|---|---:|---:|---:|")
        for k, v in charged.most_common(a.top):
            print(f"| `{k}` | {v:.0f} | {functions[k]:.0f} | {v / functions[k]:.2f} |")
        print()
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
