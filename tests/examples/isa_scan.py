#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""Counts the AVX instructions (VEX or EVEX encoded: every mnemonic starting with v, and any
use of a ymm or zmm register) in each object of the static libraries given, and fails when an
object other than the per-instruction-set kernel objects (NAME.avx2.cpp.o, NAME.avx512.cpp.o:
cmake/SphoccIsa.cmake) has any: the installed libraries must run on any x86-64-v2 CPU.
Usage: isa_scan.py OBJDUMP LIB.a ..."""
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


def main():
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
