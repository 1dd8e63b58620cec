#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""A property test over the whole CLI (docs/robustness.md, "The CLI property test").

cli_property.py SPHOCC DATA_DIR WORK_DIR [--cases N] [--seed S] [--timeout T]

Draws N cases from a seeded generator: a command (render, spheres, compare, gssa, view, assemble)
with each of its input and output slots filled with a good file or a hostile one (missing, a
folder, /dev/null, /dev/zero, a FIFO nobody writes, empty, truncated, random bytes, a symlink
loop, a symlink to a good file; outputs also in a missing folder, on an input, on a FIFO, on a
folder) and, now and then, a flag at or past its limit, or a terminating signal at a random time.
Each case runs in a fresh folder, and whatever the draw, the process must:
- end by itself within the timeout (no hang, a FIFO included);
- exit 0, 1 or 2 (no crash), or, when signalled, die by that signal or finish;
- on failure, print exactly one `sphocc: error: ...` line (warnings aside) and leave the folder
  as it was: no output, no partial output, no temporary;
- on success, leave every input unchanged and no temporary, and write its outputs.
The all-good draw of every command is also run and must succeed, so that a harness that made
every case fail could not pass. Prints each failing case with its command line; exit 1 if any.
"""
import argparse
import hashlib
import os
import random
import shutil
import signal
import stat
import subprocess
import sys
import time

SCENE = """{
  "format": "sphocc-scene", "version": 1,
  "camera": {"position": [0, 2, 4.5], "look_at": [0, 0.4, 0], "fov_y_deg": 40,
             "width": 24, "height": 18},
  "objects": [
    {"name": "floor", "builtin": "quad", "transform": {"scale": [6, 1, 6]}, "albedo": 0.7},
    {"name": "rock", "mesh": "m.obj", "transform": {"scale": 0.8, "translate": [0, 0.6, 0]},
     "albedo": 0.6, "occluder": "spheres", "spheres": 10},
    {"name": "light", "builtin": "quad",
     "transform": {"scale": 1.5, "rotate_deg": [180, 0, 0], "translate": [0, 3, 0]},
     "albedo": 0, "emission": [5, 5, 5], "occluder": "none"}
  ],
  "render": {"photons": 50, "light_samples": 4, "spp": 1, "seed": 3}
}
"""

OUTCOMES = {}  # exit status (negative: the signal) -> cases

# Hostile stand-ins for an input file, and for an output path.
BAD_INPUTS = ["missing", "folder", "dev_null", "dev_zero", "fifo", "empty", "truncated",
              "random", "loop", "link"]
BAD_OUTPUTS = ["missing_folder", "on_input", "fifo", "folder", "dev_null", "link"]


class Work:
    """A case's folder: the good files, made once per case."""

    def __init__(self, root, templates):
        self.root = root
        os.makedirs(root)
        for name, src in templates.items():
            shutil.copy(src, os.path.join(root, name))

    def p(self, name):
        return os.path.join(self.root, name)


def make_input(work, kind, good, rng):
    """The path given for an input slot whose good file is `good` (a name in the folder)."""
    if kind == "good":
        return work.p(good)
    stem, ext = os.path.splitext(good)
    path = work.p("in_%s_%s%s" % (kind, stem, ext))
    if kind == "missing":
        return path
    if kind == "folder":
        os.mkdir(path)
    elif kind == "dev_null":
        return "/dev/null"
    elif kind == "dev_zero":
        return "/dev/zero"
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "empty":
        open(path, "wb").close()
    elif kind == "truncated":
        data = open(work.p(good), "rb").read()
        open(path, "wb").write(data[: max(1, len(data) // 2)])
    elif kind == "random":
        open(path, "wb").write(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 200))))
    elif kind == "loop":
        other = work.p("in_loop2_%s%s" % (stem, ext))
        os.symlink(other, path)
        os.symlink(path, other)
    elif kind == "link":
        os.symlink(work.p(good), path)
    return path


def make_output(work, kind, name, inputs):
    """The path given for an output slot (a fresh `name` when good)."""
    path = work.p(name)
    if kind == "good":
        return path
    if kind == "missing_folder":
        return work.p(os.path.join("no_such_folder", name))
    if kind == "on_input":
        regular = [i for i in inputs if os.path.isfile(i) and not os.path.islink(i)
                   and i.startswith(work.root)]
        return regular[0] if regular else path
    if kind == "fifo":
        os.mkfifo(path)
    elif kind == "folder":
        os.mkdir(path)
    elif kind == "dev_null":
        return "/dev/null"
    elif kind == "link":
        target = work.p("link_target_" + name)
        open(target, "wb").write(b"old")
        os.symlink(target, path)
    return path


def snapshot(root):
    """Every entry under root: its kind and, for a regular file, its content hash."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for n in dirnames + filenames:
            p = os.path.join(dirpath, n)
            st = os.lstat(p)
            if stat.S_ISREG(st.st_mode):
                out[p] = hashlib.sha256(open(p, "rb").read()).hexdigest()
            elif stat.S_ISLNK(st.st_mode):
                out[p] = "link:" + os.readlink(p)
            else:
                out[p] = "kind:%o" % stat.S_IFMT(st.st_mode)
    return out


# Flags at or past their limits, per command (each a list of arguments), drawn now and then.
LIMIT_FLAGS = {
    "render": [["--width", "16384", "--height", "2", "--photons", "0", "--light-samples", "0"],
               ["--width", "0"], ["--width", "-3"], ["--spp", "65537"], ["--threads", "1025"],
               ["--seed", "-1"], ["--seed", "nan"], ["--exposure", "nan"], ["--clamp", "inf"],
               ["--clamp", "-1"], ["--spheres", "1000001"], ["--visibility", "bogus"],
               ["--photons", "10000001"], ["--max-bounces", "0"]],
    "spheres": [["-n", "0"], ["-n", "-1"], ["-n", "1e9"], ["-n", "5,0"], ["-n", ""],
                ["--samples", "0"], ["--samples", "99999999999"], ["--lines", "-5"],
                ["--threads", "2000"], ["--protrusion", "nan"], ["--distance", "d3"]],
    "compare": [["--diff-scale", "nan"], ["--diff-scale", "-1"], ["--diff-scale", "1e7"]],
    "gssa": [["--lines", "0"], ["--lines", "-1"], ["--seed", "x"]],
    "view": [["--width", "0"], ["--width", "100000"], ["--azimuth", "nan"],
             ["--elevation", "inf"], ["--height", "-1"]],
    "assemble": [["--bogus"]],
}


def draw(rng, command, all_good):
    """A case: (inputs [(kind, good name)], outputs [(kind, name)], args builder)."""
    def kind(bad):
        return "good" if all_good or rng.random() < 0.55 else rng.choice(bad)

    if command == "render":
        ins = [(kind(BAD_INPUTS), "scene.json")]
        outs = [(kind(BAD_OUTPUTS), rng.choice(["out.png", "out.exr"]))]
        if rng.random() < 0.5:
            outs.append((kind(BAD_OUTPUTS), "stats.json"))

        def args(i, o):
            a = ["render", i[0], "-o", o[0], "--threads", "2"]
            if len(o) > 1:
                a += ["--stats", o[1]]
            if not all_good and rng.random() < 0.5:
                a += ["--visibility", rng.choice(["spheres", "hybrid", "exact"])]
            return a
    elif command == "spheres":
        ins = [(kind(BAD_INPUTS), "m.obj")]
        outs = [(kind(BAD_OUTPUTS), rng.choice(["new.json", "new.sph", "new.ply"]))]

        def args(i, o):
            return ["spheres", i[0], "-n", rng.choice(["8", "8,4"]), "-o", o[0], "--samples",
                    "600", "--lines", "2000"]
    elif command == "compare":
        ins = [(kind(BAD_INPUTS), "a.png"), (kind(BAD_INPUTS), "b.png")]
        outs = [(kind(BAD_OUTPUTS), "diff.png")] if rng.random() < 0.6 or all_good else []

        def args(i, o):
            return ["compare", i[0], i[1]] + (["--diff", o[0]] if o else [])
    elif command == "gssa":
        ins = [(kind(BAD_INPUTS), "m.obj"), (kind(BAD_INPUTS), "s.json")]
        outs = []

        def args(i, o):
            return ["gssa", i[0], i[1], "--lines", "2000"]
    elif command == "view":
        ins = [(kind(BAD_INPUTS), "m.obj"), (kind(BAD_INPUTS), "s.json")]
        outs = [(kind(BAD_OUTPUTS), "view.png")]

        def args(i, o):
            return ["view", i[0], i[1], "-o", o[0], "--width", "32", "--height", "24"]
    else:  # assemble
        ins = [(kind(BAD_INPUTS), "tile0.exr"), (kind(BAD_INPUTS), "tile1.exr")]
        outs = [(kind(BAD_OUTPUTS), "whole.exr")]

        def args(i, o):
            return ["assemble", i[0], i[1], "-o", o[0]]
    return ins, outs, args


def effective_outputs(command, args, out_paths):
    """The files a success writes: with several counts, `spheres` writes OUT with each count
    before the extension (out.8.json, out.4.json) instead of OUT."""
    if command != "spheres" or "-n" not in args:
        return list(out_paths)
    counts = args[args.index("-n") + 1].split(",")
    if len(counts) < 2:
        return list(out_paths)
    stem, ext = os.path.splitext(out_paths[0])
    return ["%s.%s%s" % (stem, c, ext) for c in counts] + list(out_paths[1:])


def run_case(sphocc, templates, root, rng, command, all_good, timeout):
    """Runs one drawn case; returns None when every property holds, else the reason."""
    work = Work(root, templates)
    ins, outs, build = draw(rng, command, all_good)
    in_paths = [make_input(work, k, good, rng) for k, good in ins]
    out_paths = [make_output(work, k, name, in_paths) for k, name in outs]
    args = build(in_paths, out_paths)
    if not all_good and rng.random() < 0.25:
        args += rng.choice(LIMIT_FLAGS[command])
    sig = None
    if not all_good and command in ("render", "spheres") and rng.random() < 0.15:
        sig = rng.choice([signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
        delay = rng.uniform(0.0, 0.6)
    before = snapshot(work.root)
    # The sphere cache (by default beside the scene) outside the folder compared.
    env = dict(os.environ, SPHOCC_CACHE_DIR=root + ".cache", HOME=root + ".home")
    start = time.monotonic()
    proc = subprocess.Popen([sphocc] + args, cwd=work.root, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, stdin=subprocess.DEVNULL)
    if sig is not None:
        time.sleep(delay)
        if proc.poll() is None:
            proc.send_signal(sig)
    try:
        _, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        return args, "did not end within %.0f s" % timeout
    rc = proc.returncode
    OUTCOMES[rc] = OUTCOMES.get(rc, 0) + 1
    err = err.decode("utf-8", "replace")
    after = snapshot(work.root)
    temps = [p for p in after if ".tmp-" in os.path.basename(p)]
    if temps:
        return args, "left temporaries: %s (exit %d)" % (temps, rc)
    if sig is not None and rc == -sig:
        # Killed: the folder as it was, or (a signal after the outputs were renamed into place)
        # with complete outputs and nothing else changed.
        changed = {p for p in set(before) | set(after) if before.get(p) != after.get(p)}
        written = effective_outputs(command, args, out_paths)
        allowed = {os.path.realpath(o) for o in written} | set(written)
        if changed - allowed or any(not os.path.isfile(p) or os.path.getsize(p) == 0
                                    for p in changed):
            return args, "killed by %s but changed the folder: %s" % (
                signal.Signals(sig).name, sorted(changed)[:4])
        return None
    if rc < 0:
        return args, "died by signal %s" % signal.Signals(-rc).name
    if rc not in (0, 1, 2):
        return args, "exit status %d" % rc
    lines = [l for l in err.splitlines() if l and not l.startswith("sphocc: warning: ")]
    if rc != 0:
        if len(lines) != 1 or not lines[0].startswith("sphocc: error: "):
            return args, "exit %d without exactly one error line: %r" % (rc, err[-400:])
        if after != before:
            changed = sorted(set(after.items()) ^ set(before.items()))
            return args, "exit %d but the folder changed: %s" % (rc, changed[:4])
        return None
    written = effective_outputs(command, args, out_paths)
    real_outputs = {os.path.realpath(o) for o in written}
    if any(os.path.realpath(i) in real_outputs for i in in_paths if os.path.exists(i)):
        return args, "exit 0 with an output on an input"
    for p, h in before.items():
        if p not in after:
            return args, "exit 0 but %s vanished" % p
        if after[p] != h and os.path.realpath(p) not in real_outputs and p not in written:
            return args, "exit 0 but %s changed, which is not an output" % p
    for o in written:
        if not os.path.isfile(o) or os.path.getsize(o) == 0:
            return args, "exit 0 but the output %s is missing or empty" % o
    if all_good and rc != 0:
        return args, "the all-good case failed"
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("sphocc")
    ap.add_argument("data")
    ap.add_argument("work")
    ap.add_argument("--cases", type=int, default=120)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=60.0)
    a = ap.parse_args()
    a.sphocc, a.data, a.work = (os.path.abspath(x) for x in (a.sphocc, a.data, a.work))
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    # The good files, made once: a mesh, a scene using it, two images, a sphere set, two tiles.
    tpl = os.path.join(a.work, "templates")
    os.makedirs(tpl)
    shutil.copy(os.path.join(a.data, "meshes", "rock.obj"), os.path.join(tpl, "m.obj"))
    open(os.path.join(tpl, "scene.json"), "w").write(SCENE)
    env = dict(os.environ, SPHOCC_CACHE_DIR=os.path.join(a.work, "cache"))

    def make(args):
        r = subprocess.run([a.sphocc, "-q"] + args, cwd=tpl, env=env, capture_output=True,
                           timeout=a.timeout)
        if r.returncode != 0:
            sys.exit("cli_property: making the good files failed: %s: %s" %
                     (" ".join(args), r.stderr.decode()))

    make(["spheres", "m.obj", "-n", "8", "-o", "s.json", "--samples", "600", "--lines", "2000"])
    make(["render", "scene.json", "-o", "a.png", "--threads", "2"])
    make(["render", "scene.json", "-o", "b.png", "--threads", "2", "--seed", "4"])
    for k in (0, 1):
        make(["render", "scene.json", "-o", "tile%d.exr" % k, "--threads", "2", "--tile",
              "%d/2" % k])
    templates = {n: os.path.join(tpl, n) for n in os.listdir(tpl)}

    rng = random.Random(a.seed)
    commands = ["render", "spheres", "compare", "gssa", "view", "assemble"]
    failures, n = [], 0
    for command in commands:  # the all-good draws first
        n += 1
        r = run_case(a.sphocc, templates, os.path.join(a.work, "good-" + command), rng, command,
                     True, a.timeout)
        if r:
            failures.append(r)
    for i in range(a.cases):
        command = commands[i % len(commands)]
        n += 1
        r = run_case(a.sphocc, templates, os.path.join(a.work, "case%03d" % i), rng, command,
                     False, a.timeout)
        if r:
            failures.append(r)
    for args, why in failures:
        print("FAIL: sphocc %s\n      %s" % (" ".join(args), why))
    print("cli_property: %d cases (seed %d), %d failed; outcomes: %s" %
          (n, a.seed, len(failures),
           ", ".join("%s %d" % ("exit %d" % k if k >= 0 else signal.Signals(-k).name, v)
                     for k, v in sorted(OUTCOMES.items()))))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
