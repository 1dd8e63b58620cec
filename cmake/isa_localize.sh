#!/bin/sh
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# The compiler launcher of the per-instruction-set kernel objects (cmake/SphoccIsa.cmake):
#   isa_localize.sh OBJCOPY NM CLASSES [LAUNCHER] COMPILER ARGS...
# runs the compilation, then keeps global in the object only the kernels' entry points (the
# width-8 and width-16 member template instantiations of the classes named in CLASSES, a
# comma-separated list) and turns every other symbol it defines local, its COMDAT groups
# dissolved: the object's copies of inline functions and templates (the standard library's
# included) are its own, compiled for its instruction set, and the linker can neither give them
# to the baseline code nor give the kernels the baseline's.
set -e
objcopy=$1
nm=$2
classes=$3
shift 3
"$@"
out=
prev=
for a in "$@"; do
    if [ "$prev" = "-o" ]; then out=$a; fi
    prev=$a
done
[ -n "$out" ] || exit 0
pattern=$(printf '%s' "$classes" | awk -F, '{ for (i = 1; i <= NF; ++i) printf "%s%d%s", (i > 1 ? "|" : ""), length($i), $i }')
pattern="^_ZNK?6sphocc($pattern)[0-9]+[A-Za-z]+ILi(8|16)EE"
keep=$("$nm" -g --defined-only "$out" | awk '{ print $NF }' | grep -E "$pattern" |
       sed 's/^/--keep-global-symbol=/' | tr '\n' ' ')
if [ -z "$keep" ]; then
    echo "isa_localize.sh: no kernel entry point in $out" >&2
    exit 1
fi
# shellcheck disable=SC2086
"$objcopy" $keep -R .group "$out"
