#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""Every flag of every sphocc command is documented in docs/cli.md.

    check_cli_docs.py --root REPO --sphocc BUILD/sphocc

For each command that `sphocc --help` lists, the long flags (`--name`) its `--help` prints must
appear, in backticks (`--name` or `-x, --name`), in docs/cli.md between the heading
`## sphocc COMMAND` (or a heading that starts so) and the next `## ` heading. `--help` itself is
exempt. Exit 0 when every flag is documented, 1 with one line per missing flag.
"""

import argparse
import re
import subprocess
import sys

FLAG_RE = re.compile(r"(?<![\w-])--([a-z][a-z0-9-]*)")


def commands(sphocc):
    out = subprocess.run([sphocc, "--help"], capture_output=True, text=True, check=True).stdout
    found = []
    in_list = False
    for line in out.splitlines():
        if line.strip().lower().startswith("subcommands"):
            in_list = True
            continue
        if in_list:
            m = re.match(r"^\s+([a-z][a-z0-9-]*)\s", line)
            if m:
                found.append(m.group(1))
            elif line.strip():
                in_list = False
    return found


def sections(doc):
    parts = {}
    name = None
    for line in doc.splitlines():
        m = re.match(r"^## sphocc ([a-z][a-z0-9-]*)", line)
        if m:
            name = m.group(1)
            parts.setdefault(name, [])
            continue
        if line.startswith("## "):
            name = None
        elif name:
            parts[name].append(line)
    return {k: "\n".join(v) for k, v in parts.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", required=True)
    ap.add_argument("--sphocc", required=True)
    args = ap.parse_args()
    with open(f"{args.root}/docs/cli.md", encoding="utf-8") as f:
        docs = sections(f.read())
    cmds = commands(args.sphocc)
    if not cmds:
        print("check_cli_docs: `sphocc --help` lists no commands")
        return 1
    missing = []
    for cmd in cmds:
        out = subprocess.run([args.sphocc, cmd, "--help"], capture_output=True, text=True).stdout
        flags = sorted(set(FLAG_RE.findall(out)) - {"help"})
        text = docs.get(cmd)
        if text is None:
            missing.append(f"docs/cli.md: no section '## sphocc {cmd}'")
            continue
        for flag in flags:
            if not re.search(r"`[^`]*--" + re.escape(flag) + r"(?![\w-])[^`]*`", text):
                missing.append(f"docs/cli.md: '## sphocc {cmd}' does not document --{flag}")
    for m in missing:
        print(m)
    print(f"check_cli_docs: {len(missing)} problem(s)" if missing else "check_cli_docs: ok")
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
