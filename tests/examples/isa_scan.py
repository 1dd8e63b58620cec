#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""Checks that what is built runs on any x86-64-v2 CPU (docs/api.md, "Instruction sets").

isa_scan.py OBJDUMP LIB.a ...: counts the AVX instructions (VEX or EVEX encoded: every mnemonic
starting with v, and any use of a ymm or zmm register) in each object of the static libraries,
and fails when an object other than the per-instruction-set kernel objects (NAME.avx2.cpp.o,
NAME.avx512.cpp.o: cmake/SphoccIsa.cmake) has any.

isa_scan.py --linked OBJDUMP NM PROGRAM: in a linked program, fails when baseline code has AVX
instructions: a global function other than the kernels' entry points (the width-8 and width-16
member templates of OccluderQuery, TileCull, RenderKernels, EmitterPattern, SelfVisibilityMap,
TriangleOccluder and SegmentBoxFilter, called by the dispatch), or anything such a function
calls directly without passing through an entry. That would be the baseline running an AVX copy
of an inline function, a crash on a CPU without the instruction set. Functions are identified by address, since the
kernel objects' local copies share their names with the baseline's."""
import re
import subprocess
import sys

AVX = re.compile(r"^\s*[0-9a-f]+:\s+(v\w+)|%[yz]mm\d+")
KERNEL = re.compile(r"\.(avx2|avx512)\.cpp\.o$")


def scan(objdump, lib):
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", lib], check=True,
                         capture_output=True, text=True).stdout
    counts = {}
    member = None
    for line in out.splitlines():
        m = re.match(r"^(\S+\.o):\s+file format", line)
        if m:
            member = m.group(1)
            counts.setdefault(member, 0)
            continue
        if member and AVX.search(line):
            counts[member] += 1
    return counts


ENTRY = re.compile(r"^_ZNK?6sphocc(13OccluderQuery|8TileCull|13RenderKernels|14EmitterPattern|"
                   r"17SelfVisibilityMap|16TriangleOccluder|16SegmentBoxFilter)"
                   r"[0-9]+[A-Za-z]+ILi(8|16)EE")


def scan_linked(objdump, nm, program):
    # Functions are told apart by address, not by name: the kernel objects' local copies of an
    # inline function (a std::vector member, say) share their name with the baseline's copy and
    # with each other, and a baseline caller reaches only the baseline copy.
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", program], check=True,
                         capture_output=True, text=True).stdout
    avx, calls, name, func = {}, {}, {}, None
    for line in out.splitlines():
        m = re.match(r"^([0-9a-f]+) <(.+)>:$", line)
        if m:
            func = int(m.group(1), 16)
            name[func] = m.group(2)
            avx.setdefault(func, 0)
            calls.setdefault(func, set())
            continue
        if func is None:
            continue
        if AVX.search(line):
            avx[func] += 1
        m = re.search(r"\s(call|jmp)\s+([0-9a-f]+) <([^>+]+)>", line)
        if m and int(m.group(2), 16) != func:
            calls[func].add(int(m.group(2), 16))
    # Global symbols: the only ones another object can call. The kernel objects keep just their
    # entry points global (cmake/isa_localize.sh); their other functions are local, reachable
    # only from the same object's code, that is from the entries.
    syms = subprocess.run([nm, "--defined-only", program], check=True, capture_output=True,
                          text=True).stdout
    public = set()
    for line in syms.splitlines():
        f = line.split()
        if len(f) == 3 and f[1] in "TWi":
            public.add(int(f[0], 16))
    entry = {f for f in name if ENTRY.match(name[f])}
    kernel, todo = set(entry), list(entry)
    while todo:
        for g in calls.get(todo.pop(), ()):
            if g in avx and g not in kernel:
                kernel.add(g)
                todo.append(g)
    # Baseline code: every global function but the entries, and what it calls directly without
    # passing through an entry (the dispatch's call).
    baseline = {f for f in avx if f in public and f not in entry}
    via, todo = {}, list(baseline)
    while todo:
        f = todo.pop()
        for g in calls.get(f, ()):
            if g in avx and g not in entry and g not in baseline:
                baseline.add(g)
                via[g] = f
                todo.append(g)
    bad = sorted(f for f in baseline if avx[f])
    entries = sum(1 for f in baseline for g in calls[f] if g in entry)
    print("%s: %d functions with AVX instructions (%d instructions), %d functions of kernel code "
          "(reached from the entry points), %d calls into the entries from the baseline, %d "
          "baseline functions with AVX instructions" %
          (program, sum(1 for n in avx.values() if n), sum(avx.values()), len(kernel), entries,
           len(bad)))
    for f in bad:
        print("  %s has AVX instructions%s" % (name[f], " (called by %s)" % name[via[f]]
                                               if f in via else " (a global symbol)"))
    return 1 if bad else 0


def main():
    if sys.argv[1] == "--linked":
        return scan_linked(sys.argv[2], sys.argv[3], sys.argv[4])
    objdump, libs = sys.argv[1], sys.argv[2:]
    bad, kernels, baseline = [], 0, 0
    for lib in libs:
        for member, n in scan(objdump, lib).items():
            if KERNEL.search(member):
                kernels += n
            else:
                baseline += n
                if n:
                    bad.append("%s(%s): %d AVX instructions" % (lib, member, n))
    print("AVX instructions: %d in the kernel objects, %d in the baseline objects" %
          (kernels, baseline))
    for b in bad:
        print(b)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
