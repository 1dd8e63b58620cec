#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""Checks that what is built runs on any x86-64-v2 CPU (docs/api.md, "Instruction sets").

isa_scan.py OBJDUMP LIB.a ...: counts the AVX instructions (VEX or EVEX encoded: every mnemonic
starting with v, and any use of a ymm or zmm register) in each object of the static libraries,
and fails when an object other than the per-instruction-set kernel objects (NAME.avx2.cpp.o,
NAME.avx512.cpp.o: cmake/SphoccIsa.cmake) has any.

isa_scan.py --linked OBJDUMP PROGRAM: in a linked program, fails when a function without AVX
instructions calls one with AVX instructions other than the kernels' entry points (the width-8
and width-16 member templates of OccluderQuery, TileCull, RenderKernels, EmitterPattern and
SelfVisibilityMap, called by the dispatch): such a call would be the baseline code running an AVX
copy of an inline function."""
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
                   r"17SelfVisibilityMap)[0-9]+[A-Za-z]+ILi(8|16)EE")


def scan_linked(objdump, program):
    out = subprocess.run([objdump, "-d", "--no-show-raw-insn", program], check=True,
                         capture_output=True, text=True).stdout
    avx, calls, func = {}, {}, None
    for line in out.splitlines():
        m = re.match(r"^[0-9a-f]+ <(.+)>:$", line)
        if m:
            func = m.group(1)
            avx.setdefault(func, 0)
            calls.setdefault(func, set())
            continue
        if func is None:
            continue
        if AVX.search(line):
            avx[func] += 1
        m = re.search(r"\s(call|jmp)\s+[0-9a-f]+ <([^>+]+)(\+0x[0-9a-f]+)?>", line)
        if m and m.group(2) != func:
            calls[func].add(m.group(2))
    bad = sorted((f, g) for f in avx if not avx[f] for g in calls[f]
                 if avx.get(g) and not ENTRY.match(g))
    entries = sum(1 for f in avx if not avx[f] for g in calls[f] if avx.get(g) and ENTRY.match(g))
    print("%s: %d functions with AVX instructions (%d instructions), %d calls into them from "
          "the dispatch, %d from elsewhere" % (program, sum(1 for n in avx.values() if n),
                                              sum(avx.values()), entries, len(bad)))
    for f, g in bad:
        print("  %s calls %s" % (f, g))
    return 1 if bad else 0


def main():
    if sys.argv[1] == "--linked":
        return scan_linked(sys.argv[2], sys.argv[3])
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
