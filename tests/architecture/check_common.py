# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""What check_layering.py and check_docs.py share: reading files, the command line, and the
self-test that plants faults in a temporary copy of the repository."""

import argparse
import os
import tempfile


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def append(rel, text):
    """A fault planter: appends text to the file rel (created when missing) of a copy."""
    def plant(d):
        with open(os.path.join(d, rel), "a", encoding="utf-8") as f:
            f.write(text)
    return plant


def replace(rel, old, new):
    """A fault planter: replaces the first old by new in the file rel of a copy."""
    def plant(d):
        path = os.path.join(d, rel)
        text = read(path)
        if old not in text:
            raise SystemExit(f"self-test: {old!r} not found in {rel}")
        with open(path, "w", encoding="utf-8") as f:
            f.write(text.replace(old, new, 1))
    return plant


def snapshot(d):
    out = {}
    for dirpath, _, files in os.walk(d):
        for f in files:
            with open(os.path.join(dirpath, f), "rb") as fh:
                out[os.path.join(dirpath, f)] = fh.read()
    return out


def restore(d, saved):
    for dirpath, _, files in os.walk(d):
        for f in files:
            if os.path.join(dirpath, f) not in saved:
                os.remove(os.path.join(dirpath, f))
    for p, data in saved.items():
        with open(p, "wb") as fh:
            fh.write(data)


def self_test(root, copy, check, faults):
    """copy(root, dest) makes the copy; check(dir) returns its errors; faults are
    (what, plant(dir), text one error must contain). The unmodified copy must pass, and each
    fault, planted alone and undone after, must be reported."""
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        d = os.path.join(tmp, "copy")
        copy(root, d)
        errors = check(d)
        if errors:
            print("self-test: the unmodified copy fails:\n  " + "\n  ".join(errors))
            return 1
        saved = snapshot(d)
        for what, plant, expect in faults:
            plant(d)
            errors = check(d)
            restore(d, saved)
            if any(expect in e for e in errors):
                print(f"self-test: {what}: reported")
            else:
                failures += 1
                print(f"self-test: {what}: NOT reported (wanted {expect!r}); got:\n  " +
                      "\n  ".join(errors or ["nothing"]))
    print("self-test: " + ("all faults reported" if not failures else f"{failures} not reported"))
    return 1 if failures else 0


def main(name, doc, check, copy, faults):
    ap = argparse.ArgumentParser(description=doc.split("\n")[0])
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                   "..", ".."))
    ap.add_argument("--self-test", action="store_true")
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    if args.self_test:
        return self_test(root, copy, check, faults)
    errors = check(root)
    for e in errors:
        print(e)
    print(f"{name}: {len(errors)} problem(s)" if errors else f"{name}: ok")
    return 1 if errors else 0
