#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""Runs the README's command-line tour as written: the commands of the first code block under
"## The command-line tool", in a temporary directory holding a copy of data/, with build/sphocc
replaced by the executable under test. Each command must exit 0 and write the files it names
(-o, --stats, --diff; `spheres -n A,B,...` writes OUT.A.json, OUT.B.json, ...).

    readme_tour.py SPHOCC README.md DATA_DIR
"""

import os
import shlex
import shutil
import subprocess
import sys
import tempfile


def tour_commands(readme_text):
    """The lines of the first ``` block after the "## The command-line tool" heading."""
    lines = readme_text.splitlines()
    try:
        start = next(i for i, l in enumerate(lines) if l.strip() == "## The command-line tool")
    except StopIteration:
        raise SystemExit("readme_tour: README.md has no '## The command-line tool' section")
    cmds, inside = [], False
    for line in lines[start + 1:]:
        if line.startswith("## ") and not inside:
            break
        if line.startswith("```"):
            if inside:
                break
            inside = True
            continue
        if inside and line.strip():
            cmds.append(line.strip())
    if not cmds:
        raise SystemExit("readme_tour: no code block in '## The command-line tool'")
    return cmds


def expected_outputs(argv):
    """The files a tour command names as its outputs."""
    out = []
    for flag in ("-o", "--output", "--stats", "--diff"):
        if flag in argv[:-1]:
            out.append(argv[argv.index(flag) + 1])
    if len(argv) > 1 and argv[1] == "spheres" and "-n" in argv and "," in argv[argv.index("-n") + 1]:
        base = argv[argv.index("-o") + 1]
        stem = base[:-len(".json")] if base.endswith(".json") else base
        out = [o for o in out if o != base]
        out += ["%s.%s.json" % (stem, n) for n in argv[argv.index("-n") + 1].split(",")]
    return out


def main():
    if len(sys.argv) != 4:
        sys.stderr.write(__doc__)
        return 2
    exe, readme, data = (os.path.abspath(a) for a in sys.argv[1:])
    with open(readme) as f:
        cmds = tour_commands(f.read())
    work = tempfile.mkdtemp(prefix="sphocc-readme-tour-")
    fails = 0
    try:
        shutil.copytree(data, os.path.join(work, "data"))
        for cmd in cmds:
            argv = shlex.split(cmd)
            if argv[0] != "build/sphocc":
                sys.stderr.write("FAILED: the tour calls %r, not build/sphocc (the quick start's "
                                 "binary): %s\n" % (argv[0], cmd))
                fails += 1
                continue
            for a in argv[1:]:
                if a.startswith("data/") and not os.path.exists(os.path.join(work, a)):
                    sys.stderr.write("FAILED: %s names %s, which data/ does not have\n" % (cmd, a))
                    fails += 1
            p = subprocess.run([exe] + argv[1:], cwd=work, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True)
            sys.stdout.write("$ %s\n%s" % (cmd, p.stdout))
            if p.returncode != 0:
                sys.stderr.write("FAILED: exit %d: %s\n" % (p.returncode, cmd))
                fails += 1
                continue
            for o in expected_outputs(argv):
                path = os.path.join(work, o)
                if not os.path.isfile(path) or os.path.getsize(path) == 0:
                    sys.stderr.write("FAILED: %s did not write %s\n" % (cmd, o))
                    fails += 1
    finally:
        shutil.rmtree(work, ignore_errors=True)
    sys.stdout.write("readme_tour: %d commands, %d failures\n" % (len(cmds), fails))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main())
