#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""Reproduces the paper's results (Szecsi & Szirmay-Kalos, WSCG 2004) on this machine.

One command runs the sphocc CLI (spheres, gssa, view, render, compare, demo) and the benchmark
programs gssa_fit_bench, occlusion_bench and delaunay_bench, and writes a report (results.md) with
its images and plots (results/) under --out, and the README's results table (between its
results-table markers) when it writes to docs/:

    bench/reproduce/reproduce.py [--quick] [--build DIR] [--out DIR] [--data DIR]

Every number in the report comes from the run that wrote it. A part whose tool is missing or fails
says so in the report (and the command exits 1 at the end) instead of showing made-up numbers.
--quick is the CI smoke test: small images, few photons and samples, output to a temporary
directory unless --out is given. Needs Python 3 with numpy and matplotlib (Debian's
python3-numpy and python3-matplotlib: scripts/install-deps.sh --report). See docs/results.md.
"""

import argparse
import csv
import datetime
import glob
import json
import math
import os
import platform
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
DATA_DIR = ""  # --data, absolute; shown as $DATA in the report
DEBIAN_PYTHON = "/usr/bin/python3"


def _import_plotting():
    """numpy + matplotlib (Agg). Re-executes under Debian's python3 when the interpreter that runs
    the script lacks them (e.g. a pyenv python3 ahead in PATH)."""
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
    except ImportError:
        if (os.path.exists(DEBIAN_PYTHON) and os.path.realpath(sys.executable) !=
                os.path.realpath(DEBIAN_PYTHON) and not os.environ.get("SPHOCC_REPRODUCE_REEXEC")):
            os.environ["SPHOCC_REPRODUCE_REEXEC"] = "1"
            os.execv(DEBIAN_PYTHON, [DEBIAN_PYTHON, os.path.abspath(__file__)] + sys.argv[1:])
        sys.stderr.write("reproduce.py: error: numpy and matplotlib are missing; install "
                         "python3-numpy python3-matplotlib (scripts/install-deps.sh --report)\n")
        sys.exit(2)
    import matplotlib
    matplotlib.use("Agg")


SPHERE_COUNTS = [1000, 250, 100, 25, 10]


class ToolError(Exception):
    """A command failed or a tool is missing; the message is one line for the report."""


# Settings --------------------------------------------------------------------------------------

def settings_for(args):
    if args.quick:
        s = dict(size=96, photons=50, light_samples=8, view_size=120, fig9_size=48,
                 fig9_photons=30, fig9_counts=[10, 100, 1000, 5000], gssa_lines=20000,
                 gssa_fit_lines=10000,
                 panel_px=150, meshes_table=1, demo_runs=1,
                 demo_flags=["--width", "64", "--height", "64", "--photons", "50",
                             "--light-samples", "8"],
                 demo_desc="64x64, 50 photons, 8 light samples", delaunay_points=20000,
                 delaunay_runs=1)
    else:
        s = dict(size=600, photons=500, light_samples=100, view_size=200, fig9_size=150,
                 fig9_photons=500, fig9_counts=[10, 25, 50, 100, 250, 500, 1000, 2000, 5000],
                 gssa_lines=200000, gssa_fit_lines=100000, panel_px=240, meshes_table=5,
                 demo_runs=3, demo_flags=[], demo_desc="256x256, 500 photons, 100 light samples",
                 delaunay_points=1000000, delaunay_runs=3)
    for key in ("demo_runs", "delaunay_runs"):
        value = getattr(args, key)
        if value is not None:
            s[key] = max(1, value)
    for key in ("size", "photons", "light_samples"):
        value = getattr(args, key)
        if value is not None:
            s[key] = value
    s["threads"] = args.threads
    return s


# Running commands ------------------------------------------------------------------------------

class Runner:
    def __init__(self, work, verbose):
        self.work = work
        self.verbose = verbose
        self.log = []  # (display command, seconds, status)

    def show(self, argv):
        text = " ".join(shlex.quote(a) for a in argv)
        text = text.replace(self.work + "/", "$WORK/").replace(REPO + "/", "")
        if DATA_DIR:
            text = text.replace(DATA_DIR + "/", "$DATA/")
        return text

    def run(self, argv, timeout=900, check=True):
        argv = [str(a) for a in argv]
        shown = self.show(argv)
        if self.verbose:
            sys.stderr.write("+ " + shown + "\n")
        t0 = time.perf_counter()
        try:
            p = subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               timeout=timeout)
        except FileNotFoundError:
            self.log.append((shown, 0.0, "not found"))
            raise ToolError("not found: " + argv[0])
        except subprocess.TimeoutExpired:
            self.log.append((shown, time.perf_counter() - t0, "timed out"))
            raise ToolError("timed out after %d s: %s" % (timeout, shown))
        dt = time.perf_counter() - t0
        self.log.append((shown, dt, "exit %d" % p.returncode))
        if check and p.returncode != 0:
            lines = [l for l in (p.stderr or p.stdout).strip().splitlines() if l.strip()]
            last = lines[-1] if lines else "(no output)"
            raise ToolError("`%s` exited %d: %s" % (shown, p.returncode, last[:300]))
        p.wall_s = dt
        return p


class Sphocc:
    """The CLI, with the subcommands and flags its --help lists (interfaces may still grow)."""

    def __init__(self, runner, exe):
        self.r = runner
        self.exe = exe
        self._flags = {}
        p = runner.run([exe, "--help"], check=False)
        text = p.stdout + p.stderr
        self.commands = set()
        in_sub = False
        for line in text.splitlines():
            if re.match(r"^\s*SUBCOMMANDS?:", line, re.I):
                in_sub = True
                continue
            if in_sub:
                m = re.match(r"^\s+([a-z][a-z0-9_-]*)\s", line + " ")
                if m:
                    self.commands.add(m.group(1))
                elif line.strip() and not line.startswith(" "):
                    in_sub = False

    def has(self, cmd):
        return cmd in self.commands

    def flags(self, cmd):
        if cmd not in self._flags:
            p = self.r.run([self.exe, cmd, "--help"], check=False)
            self._flags[cmd] = set(re.findall(r"(--[a-z][a-z0-9-]*)", p.stdout + p.stderr))
        return self._flags[cmd]

    def need(self, cmd, *flags):
        if not self.has(cmd):
            raise ToolError("`sphocc %s` does not exist in this build" % cmd)
        missing = [f for f in flags if f not in self.flags(cmd)]
        if missing:
            raise ToolError("`sphocc %s` has no %s" % (cmd, ", ".join(missing)))

    def __call__(self, *argv, **kw):
        return self.r.run([self.exe] + list(argv), **kw)


# Small helpers ---------------------------------------------------------------------------------

def norm_key(k):
    return re.sub(r"[^a-z0-9]", "", str(k).lower())


def getk(d, *names, default=None):
    """d[name] for the first of names present, comparing keys without case and punctuation."""
    if not isinstance(d, dict):
        return default
    table = {norm_key(k): v for k, v in d.items()}
    for n in names:
        v = table.get(norm_key(n))
        if v is not None:
            return v
    return default


def find_numbers(obj, *names):
    """All values of keys matching names anywhere in a JSON tree (depth first)."""
    out = []
    wanted = {norm_key(n) for n in names}
    if isinstance(obj, dict):
        for k, v in obj.items():
            if norm_key(k) in wanted and isinstance(v, (int, float)):
                out.append(v)
            out.extend(find_numbers(v, *names))
    elif isinstance(obj, list):
        for v in obj:
            out.extend(find_numbers(v, *names))
    return out


def read_json(path):
    with open(path) as f:
        return json.load(f)


def fmt(x, digits=3):
    if x is None:
        return "n/a"
    if isinstance(x, int):
        return str(x)
    if x == 0:
        return "0"
    if abs(x) >= 100:
        return "%.0f" % x
    return "%.*g" % (digits, x)


def fmt_paper(x):
    """A figure from the paper, as printed there."""
    return "" if x is None else "%g" % x


def fmt_s(x):
    return "n/a" if x is None else ("%.3f" % x if x < 10 else "%.1f" % x)


def md_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in rows:
        lines.append("| " + " | ".join("" if c is None else str(c) for c in r) + " |")
    return "\n".join(lines) + "\n"


def crossover(counts, linear, tree):
    """Where the tree search starts to beat the linear one, from throughputs (higher is better)
    at increasing counts: the sphere count interpolated in log space between the last count where
    linear wins and the first where the tree wins. (None, why) when there is no crossover."""
    pts = [(c, l, t) for c, l, t in zip(counts, linear, tree) if l and t]
    if not pts:
        return None, "no data"
    if pts[0][2] >= pts[0][1]:
        return pts[0][0], "the tree is already as fast at %d spheres" % pts[0][0]
    for (c0, l0, t0), (c1, l1, t1) in zip(pts, pts[1:]):
        if t1 >= l1:
            g0 = math.log(t0 / l0)
            g1 = math.log(t1 / l1)
            f = g0 / (g0 - g1) if g0 != g1 else 0.0
            x = math.exp(math.log(c0) + f * (math.log(c1) - math.log(c0)))
            return x, "between %d and %d spheres" % (c0, c1)
    return None, "the linear search is faster at every count up to %d" % pts[-1][0]


# Meshes and scenes -----------------------------------------------------------------------------

def mesh_vertices(path):
    """Vertex positions of an OFF or OBJ file (for placing the mesh in a scene)."""
    pts = []
    if path.lower().endswith(".off"):
        with open(path) as f:
            tokens = []
            for line in f:
                line = line.split("#", 1)[0]
                tokens.extend(line.split())
                if len(tokens) > 4 and len(tokens) >= 4 + 3 * int(tokens[1]):
                    break
        n = int(tokens[1])
        for i in range(n):
            pts.append(tuple(float(tokens[4 + 3 * i + j]) for j in range(3)))
    else:
        with open(path) as f:
            for line in f:
                if line.startswith("v "):
                    pts.append(tuple(float(v) for v in line.split()[1:4]))
    return pts


def rotate(p, deg):
    """Transform::Apply's rotation (src/sphocc/mesh/triangle_mesh.cpp): about x, then y, then z."""
    ax, ay, az = (math.radians(d) for d in deg)
    x, y, z = p
    y, z = math.cos(ax) * y - math.sin(ax) * z, math.sin(ax) * y + math.cos(ax) * z
    x, z = math.cos(ay) * x + math.sin(ay) * z, -math.sin(ay) * x + math.cos(ay) * z
    x, y = math.cos(az) * x - math.sin(az) * y, math.sin(az) * x + math.cos(az) * y
    return (x, y, z)


def place_on_floor(path, rotate_deg, size_mm=330.0, centre=(278.0, 279.6)):
    """A transform that stands the mesh on the Cornell box floor, largest extent size_mm."""
    pts = [rotate(p, rotate_deg) for p in mesh_vertices(path)]
    lo = [min(p[i] for p in pts) for i in range(3)]
    hi = [max(p[i] for p in pts) for i in range(3)]
    s = size_mm / max(hi[i] - lo[i] for i in range(3))
    tx = centre[0] - s * 0.5 * (lo[0] + hi[0])
    ty = 0.5 - s * lo[1]
    tz = centre[1] - s * 0.5 * (lo[2] + hi[2])
    return {"scale": s, "rotate_deg": list(rotate_deg), "translate": [tx, ty, tz]}


KNOT_TRANSFORM = {"scale": 95, "rotate_deg": [-30, 20, 0], "translate": [278, 230, 280]}
# Orientation of the shared meshes (unit boxes about the origin) so that they stand upright.
MESH_ROTATION = {"bunny00": [0, 0, 0], "bull": [0, -30, 0], "cow": [0, -30, 0],
                 "fandisk": [0, 30, 0], "knot1": [0, 20, 0], "rock": [0, 30, 0]}


def box_scene(obj, size, photons, light_samples, spheres=None):
    """The Cornell box (no blocks) with one object in it. The box casts no shadows in the sphere
    modes ("occluder": "none"): its interior is convex, so it cannot block a connection between
    two points inside it, and exact rays against it would only add cost."""
    o = dict(obj)
    o["occluder"] = "spheres"
    if spheres is not None:
        o["spheres"] = spheres
    return {
        "format": "sphocc-scene", "version": 1,
        "description": "written by bench/reproduce/reproduce.py",
        "camera": {"position": [278, 273, -800], "look_at": [278, 273, 0], "up": [0, 1, 0],
                   "fov_y_deg": 39.3, "width": size, "height": size},
        "objects": [{"name": "box", "builtin": "cornell_box", "params": {"blocks": False},
                     "occluder": "none"}, o],
        "render": {"photons": photons, "light_samples": light_samples, "spp": 1, "seed": 1},
    }


class Model:
    """A mesh for the figures: a file (OFF/OBJ) or the built-in torus knot."""

    def __init__(self, name, label, path=None, builtin=None, triangles=None):
        self.name, self.label, self.path, self.builtin = name, label, path, builtin
        self.triangles = triangles

    def scene_object(self):
        if self.builtin:
            return {"name": self.name, "builtin": self.builtin,
                    "transform": KNOT_TRANSFORM, "albedo": [0.75, 0.75, 0.75]}
        rot = MESH_ROTATION.get(self.name, [0, 0, 0])
        return {"name": self.name, "mesh": os.path.abspath(self.path),
                "transform": place_on_floor(self.path, rot), "albedo": [0.75, 0.75, 0.75]}


def off_triangles(path):
    try:
        with open(path) as f:
            head = f.readline().strip()
            line = f.readline()
            while line.strip().startswith("#") or not line.strip():
                line = f.readline()
        if head.startswith("OFF"):
            return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        pass
    if path.endswith(".obj"):
        with open(path) as f:
            return sum(1 for l in f if l.startswith("f "))
    return None


def models(args, sphocc, work):
    """The models of the figures: the development meshes of --data when it is given, and the
    repository's rock."""
    data = args.data
    found = {}
    if data and os.path.isdir(data):
        for f in sorted(glob.glob(os.path.join(data, "*.off"))):
            n = os.path.splitext(os.path.basename(f))[0]
            found[n] = Model(n, n, path=f, triangles=off_triangles(f))
    rock = os.path.join(REPO, "data", "meshes", "rock.obj")
    if os.path.exists(rock):
        found.setdefault("rock", Model("rock", "rock (data/meshes)", path=rock,
                                       triangles=off_triangles(rock)))
    return found


def write_torus_knot_off(path, p=2, q=3, major=1.0, minor=0.5, tube=0.18, ns=144, nt=10):
    """The built-in torus knot (TorusKnot() in src/sphocc/mesh/builtin_shapes.cpp, same construction and
    defaults: 144 x 10 segments = 2880 triangles) as an OFF file, because the mesh commands
    (`sphocc spheres`, `gssa`, `view`) read mesh files only."""
    def curve(s):
        phi = 2.0 * math.pi * s
        rr = major + minor * math.cos(q * phi)
        return (rr * math.cos(p * phi), rr * math.sin(p * phi), minor * math.sin(q * phi))

    def sub(a, b):
        return tuple(x - y for x, y in zip(a, b))

    def dot(a, b):
        return sum(x * y for x, y in zip(a, b))

    def normalize(a):
        n = math.sqrt(dot(a, a))
        return tuple(x / n for x in a)

    def cross(a, b):
        return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])

    pos = []
    for i in range(ns):
        s = i / ns
        h = 1e-4
        c = curve(s)
        tangent = normalize(sub(curve(s + h), curve(s - h)))
        acc = tuple(a + b - 2 * x for a, b, x in zip(curve(s + h), curve(s - h), c))
        normal = normalize(tuple(a - t_ * dot(acc, tangent) for a, t_ in zip(acc, tangent)))
        binormal = cross(tangent, normal)
        for j in range(nt):
            a = 2.0 * math.pi * j / nt
            pos.append(tuple(c[k] + (normal[k] * math.cos(a) + binormal[k] * math.sin(a)) * tube
                             for k in range(3)))
    tris = []
    for i in range(ns):
        for j in range(nt):
            a, b = i * nt + j, ((i + 1) % ns) * nt + j
            c, d = ((i + 1) % ns) * nt + (j + 1) % nt, i * nt + (j + 1) % nt
            tris += [(a, b, c), (a, c, d)]
    t0 = tris[0]
    n = cross(sub(pos[t0[1]], pos[t0[0]]), sub(pos[t0[2]], pos[t0[0]]))
    centroid = tuple(sum(pos[v][k] for v in t0) / 3 for k in range(3))
    if dot(n, sub(centroid, curve(0.5 / ns))) < 0:
        tris = [(a, c, b) for a, b, c in tris]
    with open(path, "w") as f:
        f.write("OFF\n%d %d 0\n" % (len(pos), len(tris)))
        f.writelines("%.7g %.7g %.7g\n" % v for v in pos)
        f.writelines("3 %d %d %d\n" % t_ for t_ in tris)
    return len(tris)


def knot_model(sphocc, work):
    """The built-in torus knot: scenes use "builtin": "torus_knot"; the mesh commands get the same
    mesh as an OFF file."""
    path = os.path.join(work, "torus_knot.off")
    n = write_torus_knot_off(path)
    return Model("knot", "torus knot (built-in, %d triangles)" % n, path=path,
                 builtin="torus_knot", triangles=n)


# Images ----------------------------------------------------------------------------------------

def montage(panels, out_png, cols, panel_px, title=None):
    """Panels [(png path or None for an empty cell, caption)] in a grid, each panel_px wide, as
    one PNG (the images are resampled to that size, which keeps the report light)."""
    import matplotlib.pyplot as plt
    import matplotlib.image as mpimg
    rows = (len(panels) + cols - 1) // cols
    dpi = 100
    w = panel_px / dpi
    cap = 0.3  # inches for a two-line caption
    head = 0.25 if title else 0.0
    fig_w, fig_h = cols * w, rows * (w + cap) + head
    fig = plt.figure(figsize=(fig_w, fig_h), dpi=dpi)
    for i, (path, caption) in enumerate(panels):
        r, c = divmod(i, cols)
        bottom = fig_h - head - (r + 1) * (w + cap)
        ax = fig.add_axes([c * w / fig_w + 0.002, bottom / fig_h, w / fig_w - 0.004, w / fig_h])
        ax.set_axis_off()
        if path and os.path.exists(path):
            ax.imshow(mpimg.imread(path), interpolation="antialiased")
        elif path:
            ax.text(0.5, 0.5, "missing", ha="center", va="center", transform=ax.transAxes)
        ax.set_title(caption, fontsize=6.5, pad=2)
    if title:
        fig.suptitle(title, fontsize=8, y=1 - 0.02)
    fig.savefig(out_png, dpi=dpi)
    plt.close(fig)


# The report ------------------------------------------------------------------------------------

class Report:
    def __init__(self, results_dir):
        self.results_dir = results_dir
        self.sections = []
        self.problems = []
        self.data = {}

    def section(self, title, body):
        self.sections.append("## %s\n\n%s" % (title, body.rstrip() + "\n"))

    def missing(self, title, what, err):
        self.problems.append("%s: %s" % (title, err))
        self.section(title, "**Not reproduced in this run.** %s\n\nReason: %s\n" % (what, err))

    def img(self, name):
        return "results/" + name


def machine_info(runner, build, args):
    info = {}
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    info["cpu"] = cpu
    info["cores"] = os.cpu_count()
    try:
        with open("/proc/meminfo") as f:
            kb = int(f.readline().split()[1])
        info["memory"] = "%.1f GiB" % (kb / 1048576)
    except (OSError, ValueError, IndexError):
        info["memory"] = "unknown"
    flags = ""
    try:
        with open("/proc/cpuinfo") as f:
            flags = next((l for l in f if l.startswith("flags")), "")
    except OSError:
        pass
    info["simd"] = ("AVX-512" if "avx512f" in flags else "AVX2" if "avx2" in flags else "SSE")
    os_name = platform.system()
    try:
        with open("/etc/os-release") as f:
            for line in f:
                if line.startswith("PRETTY_NAME="):
                    os_name = line.split("=", 1)[1].strip().strip('"')
    except OSError:
        pass
    info["os"] = os_name
    cache = {}
    try:
        with open(os.path.join(build, "CMakeCache.txt")) as f:
            for line in f:
                m = re.match(r"^([A-Za-z_0-9]+):[A-Z]+=(.*)$", line.strip())
                if m:
                    cache[m.group(1)] = m.group(2)
    except OSError:
        pass
    cxx = cache.get("CMAKE_CXX_COMPILER", "c++")
    try:
        info["compiler"] = subprocess.run([cxx, "--version"], stdout=subprocess.PIPE,
                                          text=True).stdout.splitlines()[0]
    except (OSError, IndexError):
        info["compiler"] = cxx
    info["build_type"] = cache.get("CMAKE_BUILD_TYPE", "unknown")
    info["native"] = cache.get("SPHOCC_NATIVE", "unknown")
    try:
        v = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "libembree-dev"],
                           stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True).stdout
        info["embree"] = v.strip() or "unknown"
    except OSError:
        info["embree"] = "unknown"
    try:
        commit = subprocess.run(["git", "-C", REPO, "rev-parse", "HEAD"], stdout=subprocess.PIPE,
                                stderr=subprocess.DEVNULL, text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", REPO, "status", "--porcelain", "--untracked-files=no",
                                "--", "src", "bench", "CMakeLists.txt", "cmake"],
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                               text=True).stdout.strip()
        info["commit"] = (commit or "unknown") + (" (with uncommitted changes to the sources)"
                                                  if dirty else "")
    except OSError:
        info["commit"] = "unknown"
    info["date"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    info["load_start"] = load_average()
    return info


def load_average():
    """The 1-minute load average (other work on the machine skews the timings)."""
    try:
        with open("/proc/loadavg") as f:
            return float(f.read().split()[0])
    except (OSError, ValueError, IndexError):
        return None


# Figures 7 and 8: sphere sets ------------------------------------------------------------------

def spheres_for(sphocc, model, work, counts, stats_path, seed=1):
    """Runs `sphocc spheres` once for all counts; returns ({count: sphere file}, stats, wall s)."""
    out = os.path.join(work, "%s.spheres.json" % model.name)
    argv = ["spheres", model.path, "-n", ",".join(str(c) for c in counts), "-o", out]
    if "--stats" in sphocc.flags("spheres"):
        argv += ["--stats", stats_path]
    if "--seed" in sphocc.flags("spheres"):
        argv += ["--seed", str(seed)]
    p = sphocc(*argv)
    files = {}
    for c in counts:
        f = out[:-len(".json")] + ".%d.json" % c
        if os.path.exists(f):
            files[c] = f
    if len(counts) == 1 and os.path.exists(out):
        files[counts[0]] = out
    if not files:
        raise ToolError("`sphocc spheres` wrote none of the expected files %s" %
                        (out[:-5] + ".N.json"))
    stats = read_json(stats_path) if os.path.exists(stats_path) else {}
    return files, stats, p.wall_s


def generation_time(stats, wall):
    """Sphere generation time (all counts, one merge tree) from the stats; the wall time of the
    command (which also measures quality with random lines) when the stats lack it."""
    t = getk(getk(stats, "time_s", default={}), "total")
    if isinstance(t, (int, float)):
        return t
    return getk(stats, "time_total_s", default=wall)


STAGES = ["load", "prepare", "sample", "delaunay", "filter", "merge", "calibrate", "total",
          "measure"]


def stage_order(name):
    return (STAGES.index(name) if name in STAGES else len(STAGES), name)


def count_entries(stats):
    """{count: entry} from a spheres stats JSON: any list of objects that carry a sphere count."""
    out = {}

    def walk(o):
        if isinstance(o, list):
            for e in o:
                if isinstance(e, dict):
                    c = getk(e, "requested", "count", "n", "spheres")
                    if isinstance(c, int):
                        out.setdefault(c, e)
                walk(e)
        elif isinstance(o, dict):
            for v in o.values():
                walk(v)

    walk(stats)
    return out


def gssa_of(sphocc, model, sphere_file, lines):
    argv = ["gssa", model.path, sphere_file, "--json"]
    if "--lines" in sphocc.flags("gssa"):
        argv += ["--lines", str(lines)]
    p = sphocc(*argv)
    try:
        j = json.loads(p.stdout)
    except ValueError:
        raise ToolError("`sphocc gssa --json` did not print JSON")
    return (getk(j, "ratio", "gssa_ratio", "gssa"), getk(j, "jaccard", "line_jaccard"))


def section_fig78(rep, sphocc, work, s, knot, real):
    title = "Figures 7 and 8: sphere sets (paper section 3)"
    try:
        sphocc.need("spheres", "--output")
    except ToolError as e:
        rep.missing(title, "Sphere sets of the torus knot and a real mesh.", str(e))
        return
    can_view = sphocc.has("view")
    body = []
    body.append("Each model is reduced to 1000, 250, 100, 25 and 10 spheres by one "
                "`sphocc spheres` "
                "run (one merge tree cut at every count). GSSA ratio = P(random line hits the "
                "spheres) / P(it hits the mesh); Jaccard = overlap of the two sets of lines hit "
                "(1 = the same lines). Paper: dragon (108588 triangles) 2.28 s, torus knot (2880) "
                "3.92 s on a 2.08 GHz Athlon XP, \"irrespective of the number of occluders\".\n")
    table_rows = []
    details = []
    fig_models = [m for m in (knot, real) if m]
    for idx, model in enumerate(fig_models):
        fig_no = 8 if model.builtin else 7
        try:
            files, stats, wall = spheres_for(sphocc, model, work, SPHERE_COUNTS,
                                             os.path.join(work, model.name + ".spheres.stats.json"))
        except ToolError as e:
            body.append("- %s: **failed**: %s\n" % (model.label, e))
            rep.problems.append("%s spheres: %s" % (model.label, e))
            continue
        entries = count_entries(stats)
        gen_s = generation_time(stats, wall)
        for c in SPHERE_COUNTS:
            e = entries.get(c, {})
            ratio = getk(e, "gssa_ratio", "ratio")
            jac = getk(e, "jaccard", "line_jaccard")
            if (ratio is None or jac is None) and c in files and sphocc.has("gssa"):
                try:
                    ratio, jac = gssa_of(sphocc, model, files[c], s["gssa_lines"])
                except ToolError as err:
                    rep.problems.append("gssa %s %d: %s" % (model.name, c, err))
            table_rows.append([model.label if c == SPHERE_COUNTS[0] else "",
                               fmt_s(gen_s) if c == SPHERE_COUNTS[0] else "", c,
                               fmt(getk(e, "spheres")), fmt(getk(e, "radius_factor")),
                               fmt(ratio), fmt(jac)])
        rep.data.setdefault("spheres", {})[model.name] = {"time_s": gen_s, "files": files}
        stages = getk(stats, "time_s", default={})
        prep = getk(stats, "mesh_prep", default={})
        if isinstance(stages, dict) and stages:
            details.append("- %s: %s samples, %s tetrahedra, %s initial spheres; %s holes capped, "
                           "%s boundary edges; stage times %s." % (
                               model.label, fmt(getk(stats, "samples")),
                               fmt(getk(stats, "tetrahedra")),
                               fmt(getk(stats, "initial_spheres")),
                               fmt(getk(prep, "holes_capped")),
                               fmt(getk(prep, "boundary_edges")),
                               ", ".join("%s %s s" % (k, fmt_s(stages[k])) for k in sorted(
                                   (k for k, v in stages.items() if isinstance(v, (int, float))),
                                   key=stage_order))))
        if can_view:
            panels = []
            try:
                orig = os.path.join(work, "%s.view.png" % model.name)
                vs = str(s["view_size"])
                sphocc("view", model.path, "-o", orig, "--width", vs, "--height", vs)
                panels.append((orig, "original\n%s triangles" % fmt(model.triangles)))
                for c in SPHERE_COUNTS:
                    if c in files:
                        png = os.path.join(work, "%s.view.%d.png" % (model.name, c))
                        sphocc("view", model.path, files[c], "-o", png, "--width", vs,
                               "--height", vs)
                        panels.append((png, "%d spheres" % c))
                name = "fig%d_%s_spheres.png" % (fig_no, model.name)
                montage(panels, os.path.join(rep.results_dir, name), cols=6,
                        panel_px=s["view_size"])
                body.append("**Figure %d** (%s): original and sphere sets.\n\n![figure %d](%s)\n" %
                            (fig_no, model.label, fig_no, rep.img(name)))
            except ToolError as e:
                body.append("- images of %s: **failed**: %s\n" % (model.label, e))
                rep.problems.append("view %s: %s" % (model.name, e))
        else:
            rep.problems.append("`sphocc view` does not exist: no sphere-set images")
    if not can_view:
        body.append("Images: **not reproduced**: `sphocc view` does not exist in this build.\n")
    body.append(md_table(["model", "generation time (s, all counts)", "spheres asked",
                          "spheres written", "radius factor", "GSSA ratio", "line Jaccard"],
                         table_rows))
    body.append("Radius factor: the one global factor each set's radii were scaled by so that its "
                "GSSA on random lines matches the mesh's (docs/sphere-generation.md); the ratio "
                "and Jaccard are measured on independent lines.\n")
    if details:
        body.append("From the stats of `sphocc spheres` (times in seconds; \"total\" is the "
                    "generation, \"measure\" the quality measurement with random lines):\n\n" +
                    "\n".join(details) + "\n")
    rep.section(title, "\n".join(body))


def section_meshes(rep, sphocc, work, s, mods):
    """GSSA quality on every available real mesh (one table; no images)."""
    title = "Sphere-set quality on the other meshes"
    names = [n for n in sorted(mods) if n != "rock"][: s["meshes_table"]]
    if not names or not sphocc.has("spheres"):
        return
    rows = []
    for n in names:
        m = mods[n]
        if n in rep.data.get("spheres", {}):
            continue
        try:
            files, stats, wall = spheres_for(sphocc, m, work, SPHERE_COUNTS,
                                             os.path.join(work, n + ".spheres.stats.json"))
        except ToolError as e:
            rows.append([n, fmt(m.triangles), "failed: %s" % e, "", ""])
            continue
        entries = count_entries(stats)
        gen_s = generation_time(stats, wall)
        cells = []
        for c in SPHERE_COUNTS:
            e = entries.get(c, {})
            ratio, jac = getk(e, "gssa_ratio", "ratio"), getk(e, "jaccard", "line_jaccard")
            if (ratio is None or jac is None) and c in files and sphocc.has("gssa"):
                try:
                    ratio, jac = gssa_of(sphocc, m, files[c], s["gssa_lines"])
                except ToolError:
                    pass
            cells.append("%s / %s" % (fmt(ratio), fmt(jac)))
        rows.append([n, fmt(m.triangles), fmt_s(gen_s)] + cells)
    if rows:
        rep.section(title, "GSSA ratio / line Jaccard per sphere count.\n\n" + md_table(
            ["mesh", "triangles", "time (s)"] + ["%d" % c for c in SPHERE_COUNTS], rows))


# Section 3.3: the GSSA estimators --------------------------------------------------------------

def find_gssa_table(sphocc, runner, build, work, s):
    """The Monte-Carlo table of section 3.3.5: `sphocc gssa --fit` or a bench/gssa_fit program.
    Returns (csv path, how it was made)."""
    out = os.path.join(work, "gssa_fit.csv")
    if sphocc.has("gssa") and "--fit" in sphocc.flags("gssa"):
        argv = ["gssa", "--fit", "-o", out] if "-o" in sphocc.flags("gssa") or "--output" in \
            sphocc.flags("gssa") else ["gssa", "--fit", out]
        sphocc(*argv, timeout=900)
        cands = [out] + glob.glob(out[:-4] + "*.csv")
        for c in cands:
            if os.path.exists(c):
                return c, "sphocc " + " ".join(argv[:2]), None
    for exe in bench_programs(build, "gssa"):
        argv = [exe]
        p = runner.run([exe, "--help"], check=False)
        usage = p.stdout + p.stderr
        argv += ["--csv", out] if "--csv" in usage else ["--out", out]
        if "--lines" in usage:
            argv += ["--lines", str(s["gssa_fit_lines"])]
        p = runner.run(argv, timeout=900)
        if os.path.exists(out):
            fit = re.search(r"own fit (a = \S+ b = \S+ c = \S+)", p.stdout)
            return out, runner.show(argv), (fit.group(1) if fit else None)
    raise ToolError("no GSSA fit table: neither `sphocc gssa --fit` nor a bench/gssa_fit "
                    "program exists in this build")


def section_gssa(rep, sphocc, runner, build, work, s):
    title = "Section 3.3: GSSA estimators against Monte Carlo"
    try:
        path, how, fit_constants = find_gssa_table(sphocc, runner, build, work, s)
        with open(path) as f:
            rows = list(csv.DictReader(f))
        if not rows:
            raise ToolError("the GSSA table %s is empty" % path)
    except (ToolError, OSError) as e:
        rep.missing(title, "The sum/union/hull/min/fit estimators against measured GSSA.", str(e))
        return
    import matplotlib.pyplot as plt
    cols = rows[0].keys()
    ck = {norm_key(c): c for c in cols}

    def col(*names):
        for n in names:
            if norm_key(n) in ck:
                return ck[norm_key(n)]
        return None

    c_rho = col("r_over_R", "rho", "r/R", "rR")
    c_delta = col("d_over_R", "delta", "d/R", "dR")
    c_meas = col("measured", "mc", "monte_carlo", "montecarlo")
    c_sigma = col("measured_sigma", "sigma")
    est = [(label, col(*names)) for label, names in [
        ("sum", ("sum",)), ("union", ("union",)), ("hull", ("hull",)),
        ("min(sum, union, hull)", ("min",)), ("paper's fit (raw)", ("paper_fit", "paper")),
        ("paper's fit, clamped", ("paper_fit_clamped",)),
        ("our fit (raw)", ("own_fit", "our_fit", "fit")),
        ("our fit, clamped (--area fit)", ("own_fit_clamped",)),
        ("exact (quadrature)", ("exact",))]]
    est = [(l, c) for l, c in est if c]
    if not (c_rho and c_delta and c_meas):
        rep.missing(title, "GSSA estimators.", "the table %s lacks r/R, d/R or measured columns "
                    "(has %s)" % (how, ", ".join(cols)))
        return
    data = []
    for r in rows:
        try:
            d = {"rho": float(r[c_rho]), "delta": float(r[c_delta]), "meas": float(r[c_meas]),
                 "sigma": float(r[c_sigma]) if c_sigma and r.get(c_sigma) else 0.0}
            for l, c in est:
                d[l] = float(r[c]) if r[c] not in ("", None) else float("nan")
            data.append(d)
        except (ValueError, KeyError):
            continue
    rhos = sorted({d["rho"] for d in data})
    show = [r for r in (0.2, 0.5, 1.0) if r in rhos] or rhos[:: max(1, len(rhos) // 3)]
    fig, axes = plt.subplots(1, len(show), figsize=(3.2 * len(show), 3.0), dpi=100, sharey=False,
                             squeeze=False)
    styles = {"sum": (":", "C0"), "union": ("--", "C1"), "hull": ("-.", "C2"),
              "min(sum, union, hull)": ("-", "C3"), "paper's fit (raw)": ((0, (5, 1)), "C4"),
              "our fit, clamped (--area fit)": ("-", "C5"),
              "exact (quadrature)": ((0, (1, 1)), "k")}
    for ax, rho in zip(axes.flat, show):
        pts = sorted((d for d in data if d["rho"] == rho), key=lambda d: d["delta"])
        xs = [d["delta"] for d in pts]
        for l, _ in est:
            if l in styles:
                ls, colour = styles[l]
                ax.plot(xs, [d[l] for d in pts], linestyle=ls, color=colour, lw=1.1, label=l)
        ax.errorbar(xs, [d["meas"] for d in pts], yerr=[2 * d["sigma"] for d in pts], fmt="ko",
                    ms=2.5, lw=0.8, label="Monte Carlo (2 sigma)", zorder=5)
        lo, hi = min(d["meas"] for d in pts), max(d["meas"] for d in pts)
        ax.set_ylim(lo - 0.05 * (hi - lo) - 0.01, hi + 0.25 * (hi - lo) + 0.02)
        ax.set_title("r/R = %g" % rho, fontsize=9)
        ax.set_xlabel("d/R", fontsize=8)
        ax.tick_params(labelsize=7)
    axes.flat[0].set_ylabel("A(R, r, d) / (4 pi R^2)", fontsize=8)
    axes.flat[0].legend(fontsize=6)
    fig.tight_layout()
    name = "gssa_estimators.png"
    fig.savefig(os.path.join(rep.results_dir, name))
    plt.close(fig)
    err_rows = []
    for l, _ in est:
        rel = [(d[l] - d["meas"]) / d["meas"] for d in data if d["meas"] > 0 and
               not math.isnan(d[l])]
        if rel:
            err_rows.append([l, "%+.2f%%" % (100 * max(rel, key=abs)),
                             "%.2f%%" % (100 * sum(abs(x) for x in rel) / len(rel)),
                             "%+.2f%%" % (100 * sum(rel) / len(rel))])
    body = ("The generalised shadowing surface area A(R, r, d) of two spheres (radii R >= r, "
            "centre distance d), measured with isotropic random lines (lines through two uniform "
            "points on the sphere enclosing both, section 3.3.5), against each estimator of "
            "sections 3.3.2-3.3.5, in units of 4 pi R^2, on %d (r/R, d/R) pairs from `%s`. "
            "\"Paper's fit\" is the closed form as read from the garbled text "
            "(1.1824 * 0.42615^(R/d) * (r/R)^1.972 + 0.991); \"our fit\" is refitted to this "
            "run's measurements%s; the clamped forms are limited to [4 pi R^2, min(sum, union, "
            "hull)] as the sphere merging uses them.\n\n![GSSA estimators](%s)\n\n"
            "Relative error against the measurement over all pairs:\n\n" %
            (len(data), how, " (%s)" % fit_constants if fit_constants else "", rep.img(name)))
    body += md_table(["estimator", "largest error", "mean abs error", "mean error (bias)"],
                     err_rows)
    rep.data["gssa_errors"] = err_rows
    rep.section(title, body)


# Figure 9: occluder search, linear vs culling ---------------------------------------------------

def bench_programs(build, topic):
    """Executables under BUILD/bench/<topic>*/."""
    out = []
    for d in sorted(glob.glob(os.path.join(build, "bench", topic + "*"))):
        for f in sorted(glob.glob(os.path.join(d, "*"))):
            if os.path.isfile(f) and os.access(f, os.X_OK) and not f.endswith((".sh", ".py")):
                out.append(f)
    return out


def embree_label(method):
    return {"embree1": "Embree rtcOccluded1", "embree16": "Embree rtcOccluded16"}.get(
        method, "Embree " + method)


def parse_occlusion_json(j):
    """{workload: ({search: {count: M queries/s}}, {embree method: M rays/s})} from
    occlusion_bench --json (rows of workload, method, spheres, mqps; per core)."""
    out = {}
    recs = j if isinstance(j, list) else getk(j, "rows", "results", default=[])
    for r in recs if isinstance(recs, list) else []:
        if not isinstance(r, dict):
            continue
        wl = str(getk(r, "workload", default=""))
        name = str(getk(r, "method", "search", default="")).lower()
        count = getk(r, "spheres", "count")
        mq = getk(r, "mqps")
        if mq is None:
            continue
        series, embree = out.setdefault(wl, ({}, {}))
        if "embree" in name:
            embree[name] = mq
        elif count is not None:
            series.setdefault(name, {})[int(count)] = mq
    return out


def section_fig9(rep, sphocc, runner, build, work, s, knot):
    title = "Figure 9: occluder search, linear against culling (paper section 4.1)"
    body = []
    import matplotlib.pyplot as plt
    # (a) the kernel benchmark.
    bench = None
    for exe in bench_programs(build, "occlusion"):
        p = runner.run([exe, "--help"], check=False)
        if "--json" in p.stdout + p.stderr:
            bench = exe
            break
    workloads = {}
    if bench:
        out = os.path.join(work, "occlusion.json")
        argv = [bench, "--json", out]
        if s.get("quick"):
            argv += ["--seconds", "0.05", "--counts", "10,100,1000,5000", "--no-threads"]
        try:
            runner.run(argv, timeout=900)
            workloads = parse_occlusion_json(read_json(out))
            body.append("Kernel benchmark `%s`: the built-in torus knot on a floor under a large "
                        "area light with N spheres placed on its surface; workload \"area\" = "
                        "shading points on the floor against area-light samples, \"vpl\" = points "
                        "on the floor and the knot against VPLs on both (only pairs facing each "
                        "other). Million queries per second per core (thread CPU time), with "
                        "Embree shadow rays against the knot's triangles on the same queries in "
                        "the same run.\n" % runner.show(argv))
        except (ToolError, ValueError, OSError) as e:
            rep.problems.append("occlusion bench: %s" % e)
            body.append("Kernel benchmark: **failed**: %s\n" % e)
    else:
        rep.problems.append("no bench/occlusion program with --json in this build")
        body.append("Kernel benchmark: **not reproduced**: no bench/occlusion program with a "
                    "--json option in this build.\n")
    wls = [w for w in sorted(workloads) if workloads[w][0]]
    if wls:
        fig, axes = plt.subplots(1, len(wls), figsize=(4.6 * len(wls), 3.4), dpi=100,
                                 squeeze=False)
        for ax, wl in zip(axes.flat, wls):
            series, embree = workloads[wl]
            for key in sorted(series):
                pts = sorted(series[key].items())
                ax.plot([c for c, _ in pts], [q for _, q in pts], "o-", ms=3, label=key)
            for k, v in sorted(embree.items()):
                ax.axhline(v, ls="--", lw=0.8, color="grey")
                ax.text(11, v * 1.08, embree_label(k), fontsize=6, color="grey")
            rows = []
            if "linear" in series and "tree" in series:
                counts = sorted(set(series["linear"]) & set(series["tree"]))
                cx, why = crossover(counts, [series["linear"][c] for c in counts],
                                    [series["tree"][c] for c in counts])
                if cx:
                    ax.axvline(cx, color="red", lw=0.8)
                    ax.text(cx * 1.05, max(series["linear"].values()) * 0.6,
                            "crossover ~%d" % cx, color="red", fontsize=7)
                e1 = embree.get("embree1")
                for c in counts:
                    best = max(series["linear"][c], series["tree"][c])
                    rows.append([c, fmt(series["linear"][c]), fmt(series["tree"][c]),
                                 fmt(series["tree"][c] / series["linear"][c]),
                                 ("%sx" % fmt(best / e1)) if e1 else "n/a"])
                body.append("**Workload %s.** Crossover (tree as fast as linear): %s (%s). "
                            "Embree on the same queries: %s.\n" %
                            (wl, "about %d spheres" % cx if cx else "none", why,
                             ", ".join("%s %s M rays/s" % (embree_label(k), fmt(v))
                                       for k, v in sorted(embree.items())) or "n/a"))
                body.append(md_table(["spheres", "linear (M queries/s)", "tree (M queries/s)",
                                      "tree / linear", "best / Embree rtcOccluded1"], rows))
                rep.data.setdefault("crossover", {})[wl] = cx
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_title("workload " + wl, fontsize=9)
            ax.set_xlabel("spheres", fontsize=8)
            ax.set_ylabel("million queries / s per core", fontsize=8)
            ax.tick_params(labelsize=7)
            ax.legend(fontsize=7)
            ax.grid(True, which="both", lw=0.3)
        fig.tight_layout()
        name = "fig9_occlusion_bench.png"
        fig.savefig(os.path.join(rep.results_dir, name))
        plt.close(fig)
        body.insert(1, "![figure 9, kernel](%s)\n" % rep.img(name))
        body.append("The paper measured the crossover at about 800 spheres with a generic k-d "
                    "tree against its tuned linear loop (Athlon 950 MHz).\n")
    # (b) the paper's own measurement: the knot scene, indirect light only, time vs count.
    try:
        sphocc.need("render", "--visibility", "--spheres", "--occluder-search", "--stats")
        rows, lin, tre = [], [], []
        scene = os.path.join(work, "fig9_knot.json")
        sc = box_scene(knot.scene_object(), s["fig9_size"], s["fig9_photons"], 0)
        with open(scene, "w") as f:
            json.dump(sc, f, indent=1)
        counts = s["fig9_counts"]
        vis_t = {"linear": {}, "tree": {}}
        exact_t = render(sphocc, work, scene, "fig9_exact", s,
                         ["--visibility", "exact", "--light-samples", "0"],
                         photons=s["fig9_photons"], size=s["fig9_size"])["render_s"]
        for c in counts:
            for search in ("linear", "tree"):
                st = render(sphocc, work, scene, "fig9_%d_%s" % (c, search), s,
                            ["--visibility", "spheres", "--spheres", str(c),
                             "--self-shadow", "double-radius", "--occluder-search", search,
                             "--light-samples", "0"],
                            photons=s["fig9_photons"], size=s["fig9_size"])
                vis_t[search][c] = st["render_s"]
        counts = [c for c in counts if c in vis_t["linear"] and c in vis_t["tree"]]
        cx, why = crossover(counts, [1 / vis_t["linear"][c] for c in counts],
                            [1 / vis_t["tree"][c] for c in counts])
        rep.data.setdefault("crossover", {})["render"] = cx
        fig, ax = plt.subplots(figsize=(5.2, 3.4), dpi=100)
        for search in ("linear", "tree"):
            ax.plot(counts, [vis_t[search][c] for c in counts], "o-", ms=3, label=search)
        ax.axhline(exact_t, ls="--", lw=0.8, color="grey", label="exact (Embree rays)")
        if cx:
            ax.axvline(cx, color="red", lw=0.8)
            ax.text(cx * 1.05, min(vis_t["linear"].values()), "crossover ~%d" % cx, color="red",
                    fontsize=7)
        ax.set_xscale("log")
        ax.set_xlabel("spheres")
        ax.set_ylabel("render time (s)")
        ax.legend(fontsize=7)
        ax.grid(True, which="both", lw=0.3)
        fig.tight_layout()
        name = "fig9_render_time.png"
        fig.savefig(os.path.join(rep.results_dir, name))
        plt.close(fig)
        for c in counts:
            rows.append([c, fmt_s(vis_t["linear"][c]), fmt_s(vis_t["tree"][c]),
                         fmt(exact_t / min(vis_t["linear"][c], vis_t["tree"][c]), 3)])
        body.append("\nThe paper's setting: the torus knot in the Cornell box, indirect light only "
                    "(no direct light samples), %dx%d, %d photons, sphere visibility for every "
                    "query (self-shadowing by the double-radius heuristic, so that no exact "
                    "rays are cast), %d threads. Render time (VPL tracing + shading) against "
                    "the sphere "
                    "count. Crossover: %s (%s).\n\n![figure 9, renders](%s)\n" %
                    (s["fig9_size"], s["fig9_size"], s["fig9_photons"], s["threads"],
                     "~%d spheres" % cx if cx else "none", why, rep.img(name)))
        body.append("The same render with exact Embree rays took %s s.\n" % fmt_s(exact_t))
        body.append(md_table(["spheres", "linear (s)", "tree (s)", "speed-up of the faster "
                              "over exact"], rows))
    except ToolError as e:
        rep.problems.append("figure 9 renders: %s" % e)
        body.append("\nRender-time sweep: **not reproduced**: %s\n" % e)
    rep.section(title, "\n".join(body))


# Rendering: figures 10 and 11 ------------------------------------------------------------------

def render(sphocc, work, scene, tag, s, extra, photons=None, size=None):
    """Renders scene to $WORK/tag.png; returns the stats with render_s (the render's
    time_total_s: VPL tracing + shading, without loading, sphere sets or writing) and the image
    path. One PNG per render: the metrics are computed on the PNGs (sRGB,
    8 bits), which keeps every configuration to a single timed render."""
    size = size or s["size"]
    png = os.path.join(work, tag + ".png")
    stats_path = os.path.join(work, tag + ".stats.json")
    argv = ["render", scene, "-o", png, "--width", size, "--height", size,
            "--photons", photons if photons is not None else s["photons"],
            "--threads", s["threads"], "--seed", 1, "--stats", stats_path]
    if "--light-samples" not in extra:
        argv += ["--light-samples", s["light_samples"]]
    argv = ["--quiet"] + argv  # the global flag: no progress bar
    sphocc(*(argv + list(extra)), timeout=1800)
    st = read_json(stats_path)
    total = getk(st, "time_total_s")
    if total is None:
        total = (getk(st, "time_vpl_s", default=0) or 0) + (getk(st, "time_render_s") or 0)
    st["render_s"] = total
    st["png"] = png
    return st


def compare(sphocc, test, ref, diff_png=None, diff_scale=None):
    argv = ["compare", test, ref, "--json"]
    if diff_png:
        argv += ["--diff", diff_png]
        if diff_scale and "--diff-scale" in sphocc.flags("compare"):
            argv += ["--diff-scale", str(diff_scale)]
    p = sphocc(*argv)
    try:
        j = json.loads(p.stdout)
    except ValueError:
        raise ToolError("`sphocc compare --json` did not print JSON")
    return {"rmse": getk(j, "rmse"), "relmse": getk(j, "relmse", "rel_mse"),
            "ssim": getk(j, "ssim")}


def render_figure(rep, sphocc, work, s, title, what, model, variants, fig_no, paper_rows,
                  diff_scale=4):
    """variants: [(tag, caption, extra flags, spheres or None, paper seconds)]; the first is the
    reference. Writes the montage (images + inverted differences) and the table."""
    try:
        sphocc.need("render", "--stats", "--visibility", "--spheres", "--self-shadow")
        sphocc.need("compare", "--json", "--diff")
    except ToolError as e:
        rep.missing(title, what, str(e))
        return None
    scene = os.path.join(work, "fig%d_%s.json" % (fig_no, model.name))
    with open(scene, "w") as f:
        json.dump(box_scene(model.scene_object(), s["size"], s["photons"], s["light_samples"],
                            spheres=100), f, indent=1)
    results = []
    try:
        for tag, caption, extra, n, paper_s in variants:
            flags = list(extra) + (["--spheres", str(n)] if n else [])
            st = render(sphocc, work, scene, "fig%d_%s" % (fig_no, tag), s, flags)
            results.append((tag, caption, n, paper_s, st))
    except ToolError as e:
        rep.missing(title, what, str(e))
        return None
    ref = results[0][4]
    panels_top, panels_bottom, rows = [], [], []
    for tag, caption, n, paper_s, st in results:
        m = None
        diff = os.path.join(work, "fig%d_%s.diff.png" % (fig_no, tag))
        if st is not ref:
            m = compare(sphocc, st["png"], ref["png"], diff, diff_scale)
            st["metrics"] = m
        t = st["render_s"]
        panels_top.append((st["png"], "%s\n%.2f s" % (caption, t)))
        panels_bottom.append((diff if m else None,
                              ("inverted difference\nrelMSE %s, SSIM %s" %
                               (fmt(m["relmse"]), fmt(m["ssim"], 4))) if m else "reference"))
        sph = getk(st, "time_spheres_s")
        rows.append([caption, fmt_s(t), fmt(ref["render_s"] / t, 3) if t else "n/a",
                     fmt_s(sph) if n and sph is not None else "",
                     fmt(m["relmse"]) if m else "(reference)", fmt(m["ssim"], 4) if m else "",
                     fmt(m["rmse"]) if m else "", fmt_paper(paper_s),
                     fmt(paper_rows[0] / paper_s, 3) if paper_s and paper_rows else ""])
    name = "fig%d_%s.png" % (fig_no, model.name)
    panels = panels_top + [p if p[0] else (None, p[1]) for p in panels_bottom]
    montage(panels, os.path.join(rep.results_dir, name), cols=len(results),
            panel_px=s["panel_px"])
    st0 = ref
    body = ("%s\n\nModel: %s in the Cornell box, %dx%d, %s photons (%s VPLs), %s direct light "
            "samples per pixel, %s spp, %s threads. Times are the render's own (VPL tracing + "
            "shading); getting the sphere sets (generated, or read from the cache) is the "
            "separate \"sphere sets\" column. "
            "Errors against the first image: relMSE (mean of (a-b)^2/(b^2+0.01)), SSIM, RMSE on "
            "the rendered PNGs. Difference images: white = equal, %gx amplified.\n\n"
            "![figure %d](%s)\n\n" %
            (what, model.label, getk(st0, "width"), getk(st0, "height"), getk(st0, "photons"),
             getk(st0, "vpls"), getk(st0, "light_samples"), getk(st0, "spp"),
             getk(st0, "threads"), diff_scale, fig_no, rep.img(name)))
    body += md_table(["image", "time (s)", "speed-up over exact", "sphere sets (s)", "relMSE",
                      "SSIM", "RMSE", "paper time (s)", "paper speed-up"], rows)
    rep.section(title, body)
    return results


def section_fig10(rep, sphocc, work, s, model):
    variants = [
        ("exact", "exact (Embree) everywhere", ["--visibility", "exact"], None, None),
        ("hybrid200", "exact direct + 200 spheres indirect",
         ["--visibility", "hybrid", "--self-shadow", "exact"], 200, 52.25),
        ("dr200", "200 spheres, double radius",
         ["--visibility", "spheres", "--self-shadow", "double-radius"], 200, 46.32),
        ("dr150", "150 spheres, double radius",
         ["--visibility", "spheres", "--self-shadow", "double-radius"], 150, 23.00),
        ("dr50", "50 spheres, double radius",
         ["--visibility", "spheres", "--self-shadow", "double-radius"], 50, 16.20),
    ]
    title = "Figure 10: self-shadowing (paper section 4.2)"
    res = render_figure(rep, sphocc, work, s, title,
                        "The paper's figure 10 (dragon, 108588 triangles): exact direct light with "
                        "occluders for indirect light (upper left, 52.25 s), then occluders for "
                        "both with the double-radius heuristic at 200, 150 and 50 spheres (46.32, "
                        "23.00, 16.20 s). Ours adds the exact render as the reference; the paper's "
                        "speed-up column is relative to its first image (52.25 s), its dragon "
                        "reference with shadow rays took 26.95 s (figure 7).",
                        model, variants, 10, [52.25])
    rep.data["fig10"] = res
    rep.data["fig10_model"] = "%s (%s triangles), Embree" % (model.name, fmt(model.triangles))
    rep.data["fig10_name"] = model.name


def section_fig11(rep, sphocc, work, s, model):
    variants = [("exact", "shadow rays (Embree)", ["--visibility", "exact"], None, 52.08)] + [
        ("hybrid%d" % n, "%d spheres (indirect)" % n,
         ["--visibility", "hybrid", "--self-shadow", "double-radius"], n, p)
        for n, p in ((150, 21.6), (50, 10.34), (10, 5.48))]
    title = "Figure 11: indirect light through occluders (paper section 4.3)"
    res = render_figure(rep, sphocc, work, s, title,
                        "The paper's figure 11 (33094 triangles): shadow rays (52.08 s), then "
                        "occluders for the indirect visibility only with 150, 50 and 10 spheres "
                        "(21.6, 10.34, 5.48 s). Direct light keeps exact rays; the indirect "
                        "queries "
                        "use the spheres with the double-radius self-shadowing heuristic (paper "
                        "section 4.2), so that they cast no exact rays at all.",
                        model, variants, 11, [52.08], diff_scale=16)
    rep.data["fig11"] = res


def summary(rep, s):
    """A few lines at the top, all taken from this run's data."""
    out = []
    sp = rep.data.get("spheres", {})
    if sp:
        out.append("- Sphere generation (one merge tree cut at all five counts): " +
                   ", ".join("%s %s s" % (n, fmt_s(v["time_s"]))
                                             for n, v in sp.items()) +
                   " (paper: torus knot 3.92 s, dragon 2.28 s on a 2.08 GHz Athlon XP).")
    cx = rep.data.get("crossover", {})
    if cx:
        out.append("- Linear/tree occluder search crossover: " + ", ".join(
            "%s %s" % ({"render": "renders"}.get(k, "kernel workload " + k),
                       "about %d spheres" % v if v else "none up to 5000")
            for k, v in sorted(cx.items(), key=lambda kv: (kv[0] == "render", kv[0]))) +
            " (paper: about 800).")
    for key, label in (("fig10", "Figure 10"), ("fig11", "Figure 11")):
        res = rep.data.get(key)
        if not res:
            continue
        ref_t = res[0][4]["render_s"]
        parts = []
        for tag, caption, n, paper_s, st in res[1:]:
            m = st.get("metrics") or {}
            parts.append("%s: %sx, SSIM %s" % (caption, fmt(ref_t / st["render_s"], 3)
                                              if st["render_s"] else "n/a",
                                              fmt(m.get("ssim"), 4)))
        out.append("- %s, speed-up over exact Embree visibility and SSIM against it: %s." %
                   (label, "; ".join(parts)))
    if rep.data.get("gssa_errors"):
        out.append("- GSSA estimators, largest relative error against Monte Carlo: " + ", ".join(
            "%s %s" % (r[0], r[1]) for r in rep.data["gssa_errors"]) + ".")
    return "\n".join(out) + "\n" if out else ""


def section_paper_table(rep, sphocc, work, s, knot):
    title = "Against the paper's timings"
    rows = []
    # The paper's reference renders (section 3.5): shadow rays through its k-d tree.
    knot_t = None
    try:
        sphocc.need("render", "--stats")
        scene = os.path.join(work, "paper_knot.json")
        with open(scene, "w") as f:
            json.dump(box_scene(knot.scene_object(), s["size"], s["photons"], s["light_samples"]),
                      f, indent=1)
        knot_t = render(sphocc, work, scene, "paper_knot_exact", s,
                        ["--visibility", "exact"])["render_s"]
    except ToolError as e:
        rep.problems.append("torus knot reference render: %s" % e)
    rows.append(["Fig. 8 reference: torus knot (2880 triangles), shadow rays", "43.7", "",
                 fmt_s(knot_t), "", ""])
    res10 = rep.data.get("fig10")
    rows.append(["Fig. 7 reference: dragon (108588 triangles), shadow rays; ours: %s" %
                 (rep.data.get("fig10_model") or "n/a"), "26.95", "",
                 fmt_s(res10[0][4]["render_s"]) if res10 else "n/a", "", ""])
    for key, label, pref in (("fig10", "Fig. 10", 52.25), ("fig11", "Fig. 11", 52.08)):
        res = rep.data.get(key)
        if not res:
            continue
        exact_t = res[0][4]["render_s"]
        # The paper's first image of the figure: figure 10's is the hybrid render (exact direct
        # light, occluders for indirect light), figure 11's the shadow-ray render.
        first_t = next((st["render_s"] for tag, caption, n, paper_s, st in res
                        if paper_s == pref), None)
        for tag, caption, n, paper_s, st in res:
            t = st["render_s"]
            rows.append(["%s %s" % (label, caption), fmt_paper(paper_s),
                         fmt(pref / paper_s, 3) if paper_s else "", fmt_s(t),
                         fmt(first_t / t, 3) if t and first_t and paper_s else "",
                         fmt(exact_t / t, 3) if t else ""])
    body = ("The paper ran on an AMD Athlon XP 2600+ (2.08 GHz, one core) with a k-d tree for its "
            "shadow rays; we run on the machine above with Embree 3 for the exact rays and "
            "%s threads. Speed-ups side by side are against the figure's first image in the "
            "paper (figure 10: exact direct light + occluders for indirect light, 52.25 s; "
            "figure 11: shadow rays, 52.08 s), for the paper and for us alike; the last column "
            "is ours against exact Embree visibility for every query. Settings: %dx%d, %d "
            "photons, %d direct light samples per pixel (paper: 600x600, 500, 100).\n\n" %
            (s["threads"], s["size"], s["size"], s["photons"], s["light_samples"]))
    body += md_table(["image", "paper time (s)", "paper speed-up", "our time (s)",
                      "our speed-up", "our speed-up over exact Embree"], rows)
    rep.section(title, body)


# The README's results table: the demo, sphere generation, the Delaunay against CGAL ---------

README_BEGIN = "<!-- results-table:begin (written by bench/reproduce/reproduce.py) -->"
README_END = "<!-- results-table:end -->"


def fmt_range(values, unit="", digits=3):
    """'a' for one value, 'lo-hi' for several (the spread of repeated runs)."""
    vals = sorted(v for v in values if v is not None)
    if not vals:
        return "n/a"
    if len(vals) == 1 or fmt(vals[0], digits) == fmt(vals[-1], digits):
        return fmt(vals[0], digits) + unit
    return "%s-%s%s" % (fmt(vals[0], digits), fmt(vals[-1], digits), unit)


def demo_runs(sphocc, work, s, tag, extra):
    """`sphocc demo` s["demo_runs"] times with extra flags; the summary.json of each run."""
    out = []
    for i in range(s["demo_runs"]):
        d = os.path.join(work, "demo_%s_%d" % (tag, i))
        argv = ["--quiet", "demo", "--out", d] + list(extra) + list(s["demo_flags"])
        sphocc(*argv, timeout=1800)
        out.append(read_json(os.path.join(d, "summary.json")))
    return out


def demo_row(label, runs):
    ex = [getk(getk(r, "exact", default={}), "time_render_s") for r in runs]
    sp = [getk(r, "spheres", default={}) for r in runs]
    return [label, fmt_range(ex, " s"), fmt_range([getk(x, "time_render_s") for x in sp], " s"),
            "%s render, %s visibility" % (
                fmt_range([getk(x, "speedup_render") for x in sp], "x"),
                fmt_range([getk(x, "speedup_visibility") for x in sp], "x")),
            "relMSE %s, SSIM %s" % (fmt_range([getk(x, "relmse") for x in sp], "", 2),
                                    fmt_range([getk(x, "ssim") for x in sp], "", 4))]


def parse_delaunay_bench(text):
    """Rows of delaunay_bench's table: [{library, case, n, threads, tets, wall_s, cpu_s, peak_mib,
    delta_mib}]."""
    rows = []
    for line in text.splitlines():
        f = line.split()
        if len(f) == 9 and f[0] in ("sphocc", "CGAL") and f[2].isdigit():
            try:
                rows.append({"library": f[0], "case": f[1], "n": int(f[2]), "threads": int(f[3]),
                             "tets": int(f[4]), "wall_s": float(f[5]), "cpu_s": float(f[6]),
                             "peak_mib": float(f[7]), "delta_mib": float(f[8])})
            except ValueError:
                continue
    return rows


def section_readme_table(rep, sphocc, runner, build, work, s, mods):
    """The README's table (between README_BEGIN and README_END), every cell from this run."""
    title = "The README's results table"
    rows = []
    notes = []
    sd = s["demo_desc"]
    # The demo at one and two threads, and with 1000 spheres.
    for label, tag, extra in (
            ("`sphocc demo --threads 1` (%s, 100 spheres)" % sd, "t1", ["--threads", "1"]),
            ("`sphocc demo --threads 2` (the same)", "t2", ["--threads", "2"]),
            ("`sphocc demo --threads 1 --spheres 1000`", "t1_1000",
             ["--threads", "1", "--spheres", "1000"])):
        try:
            rows.append(demo_row(label, demo_runs(sphocc, work, s, tag, extra)))
        except (ToolError, OSError, ValueError) as e:
            rep.problems.append("demo %s: %s" % (tag, e))
            rows.append([label, "failed: %s" % e, "", "", ""])
    # Figure 10's double-radius 150-sphere render (from its section).
    res10 = rep.data.get("fig10")
    if res10:
        exact_t = res10[0][4]["render_s"]
        for tag, caption, n, paper_s, st in res10:
            if tag == "dr150":
                m = st.get("metrics") or {}
                rows.append(["figure 10, %s in the Cornell box, %dx%d, 150 spheres, double radius "
                             "(%s threads)" % (rep.data.get("fig10_name", "?"), s["size"],
                                               s["size"], s["threads"]),
                             fmt_s(exact_t) + " s", fmt_s(st["render_s"]) + " s",
                             "%sx render" % fmt(exact_t / st["render_s"], 3),
                             "relMSE %s, SSIM %s" % (fmt(m.get("relmse"), 2),
                                                     fmt(m.get("ssim"), 4))])
    # Sphere generation: one mesh to 100 spheres, `sphocc spheres` as a user runs it (its
    # Delaunay on one thread, the default; Embree's BVH builds and the calibration's line meter
    # may use both cores, hence CPU above wall).
    gen = mods.get("bunny00") or mods.get("rock")
    if gen:
        try:
            stats_path = os.path.join(work, "gen100.stats.json")
            out = os.path.join(work, "gen100.json")
            sphocc("spheres", gen.path, "-n", "100", "-o", out, "--stats", stats_path, "--seed",
                   "1")
            st = read_json(stats_path)
            e = count_entries(st).get(100, {})
            cpu = getk(getk(st, "cpu_s", default={}), "total")
            wall = getk(getk(st, "time_s", default={}), "total")
            rows.append(["%s (%s triangles) to 100 spheres, `sphocc spheres` defaults" %
                         (gen.name, fmt(getk(st, "triangles") or gen.triangles)), "",
                         "%s s generation (%s s CPU)" % (fmt_s(wall), fmt_s(cpu)), "",
                         "GSSA ratio %s, line Jaccard %s" % (fmt(getk(e, "gssa_ratio"), 3),
                                                            fmt(getk(e, "jaccard"), 3))])
        except (ToolError, OSError, ValueError) as ex:
            rep.problems.append("sphere generation timing: %s" % ex)
    # The Delaunay of uniform random points against CGAL.
    bench = next((b for b in bench_programs(build, "delaunay")
                  if os.path.basename(b) == "delaunay_bench"), None)
    n = s["delaunay_points"]
    if bench:
        drows = []
        try:
            # Both orders in turn: a run right after another finds the memory it freed, which
            # is faster to touch (docs/delaunay.md, "Speed and memory").
            for i in range(s["delaunay_runs"]):
                p = runner.run([bench, "--sizes", str(n), "--cases", "uniform", "--threads",
                                "2,1" if i % 2 else "1,2", "--repeat", "1"], timeout=1800)
                drows += parse_delaunay_bench(p.stdout)
        except ToolError as e:
            rep.problems.append("delaunay_bench: %s" % e)
        ours = {t: [r for r in drows if r["library"] == "sphocc" and r["threads"] == t]
                for t in (1, 2)}
        cgal = [r for r in drows if r["library"] == "CGAL"]
        if ours[1]:
            tets = {r["tets"] for r in ours[1] + ours[2]}
            same = ("same tetrahedron count at 1 and 2 threads" if len(tets) == 1 else
                    "tetrahedron counts differ: %s" % sorted(tets))
            peak = fmt_range([r["peak_mib"] for r in ours[1] + ours[2]], "", 3)
            rows.append(["3D Delaunay of %s uniform random points (`delaunay_bench`)" %
                         ("{:,}".format(n)),
                         ("CGAL %s one thread" % fmt_range([r["wall_s"] for r in cgal], " s"))
                         if cgal else "CGAL not built in",
                         "%s one thread, %s wall two threads" % (
                             fmt_range([r["wall_s"] for r in ours[1]], " s"),
                             fmt_range([r["wall_s"] for r in ours[2]], " s")), "",
                         "%s; peak %s MiB%s" % (same, peak, (" (CGAL %s)" % fmt_range(
                             [r["peak_mib"] for r in cgal], "", 3)) if cgal else "")])
            if not cgal:
                notes.append("delaunay_bench was built without CGAL (`scripts/install-deps.sh "
                             "--bench`), so there is no comparison.")
    else:
        rep.problems.append("no delaunay_bench in this build")
    header = ["", "exact (Embree)", "spheres", "speed-up", "error"]
    table = md_table(header, rows)
    rep.data["readme_table"] = table
    body = ("The table the README shows under \"Results\", written there by this run (between "
            "its `results-table` markers) when it regenerates docs/results.md. Demo rows: %d run%s "
            "each (a range is the spread over the runs), times are the renders' own "
            "(`summary.json` of `sphocc demo`); the Delaunay row: %d run%s of `delaunay_bench "
            "--sizes %d --cases uniform --threads 1,2` (every other run `2,1`), wall seconds, peak "
            "RSS of the process.\n\n" % (s["demo_runs"], "" if s["demo_runs"] == 1 else "s",
                               s["delaunay_runs"], "" if s["delaunay_runs"] == 1 else "s", n))
    body += table
    if notes:
        body += "\n" + "\n".join(notes) + "\n"
    rep.section(title, body)


def update_readme(path, table, commit):
    """Replaces the text between README_BEGIN and README_END in path with table."""
    with open(path) as f:
        text = f.read()
    i, j = text.find(README_BEGIN), text.find(README_END)
    if i < 0 or j < i:
        raise ToolError("%s has no results-table markers" % path)
    head, _, rest = commit.partition(" ")
    block = README_BEGIN + "\n" + table + "\n" + "(Generated from commit `%s`%s.)\n" % (
        head[:12], " " + rest if rest else "")
    write_atomic(path, text[:i] + block + text[j:])


def scrub(text, paths):
    """Machine paths out of the report: (absolute path, shown as) pairs, longest first."""
    for p, shown in sorted(paths, key=lambda ps: -len(ps[0])):
        if p and p != "/":
            text = text.replace(p + "/", shown + "/" if shown else "").replace(p, shown or ".")
    return text


# Self-test (ctest: tests/e2e/reproduce) -------------------------------------------------------

def self_test():
    """Checks the harness's own logic without sphocc or matplotlib; returns 0 when it holds."""
    fails = []

    def check(cond, what):
        if not cond:
            fails.append(what)

    x, _ = crossover([10, 100, 1000], [10.0, 5.0, 1.0], [1.0, 5.0, 10.0])
    check(x is not None and abs(x - 100) < 1e-6, "crossover at an equal point: %r" % x)
    x, _ = crossover([10, 100], [2.0, 1.0], [1.0, 2.0])
    check(x is not None and abs(x - math.sqrt(1000)) < 1e-6, "log-space crossover: %r" % x)
    x, why = crossover([10, 100], [2.0, 2.0], [1.0, 1.0])
    check(x is None and "linear" in why, "no crossover")
    q = rotate((1.0, 0.0, 0.0), [0, 90, 0])
    check(max(abs(a - b) for a, b in zip(q, (0.0, 0.0, -1.0))) < 1e-12,
          "rotation about y: %r" % (q,))
    q = rotate((0.0, 1.0, 0.0), [90, 0, 0])
    check(max(abs(a - b) for a, b in zip(q, (0.0, 0.0, 1.0))) < 1e-12,
          "rotation about x: %r" % (q,))
    d = tempfile.mkdtemp(prefix="sphocc-reproduce-selftest-")
    try:
        off = os.path.join(d, "knot.off")
        n = write_torus_knot_off(off)
        check(n == 2880 and off_triangles(off) == 2880, "torus knot triangles: %d" % n)
        pts = mesh_vertices(off)
        check(len(pts) == 1440, "torus knot vertices: %d" % len(pts))
        rmax = max(math.hypot(p_[0], p_[1]) for p_ in pts)
        check(abs(rmax - (1.5 + 0.18)) < 1e-3, "torus knot extent: %r" % rmax)
        tr = place_on_floor(off, [0, 30, 0], size_mm=300.0)
        lo = min(rotate(p_, [0, 30, 0])[1] * tr["scale"] + tr["translate"][1] for p_ in pts)
        check(abs(lo - 0.5) < 1e-6, "mesh stands on the floor: %r" % lo)
    finally:
        shutil.rmtree(d, ignore_errors=True)
    wl = parse_occlusion_json({"rows": [
        {"workload": "area", "method": "embree1", "spheres": 0, "mqps": 10.0},
        {"workload": "area", "method": "linear", "spheres": 10, "mqps": 500.0},
        {"workload": "area", "method": "tree", "spheres": 10, "mqps": 200.0}]})
    check(wl == {"area": ({"linear": {10: 500.0}, "tree": {10: 200.0}}, {"embree1": 10.0})},
          "occlusion JSON: %r" % wl)
    e = count_entries({"counts": [{"requested": 250, "spheres": 240, "gssa_ratio": 1.0}]})
    check(list(e) == [250], "count entries: %r" % e)
    check(generation_time({"time_s": {"total": 0.5}}, 9.0) == 0.5, "generation time")
    check(getk({"Rel_MSE": 2}, "relmse") == 2, "key matching")
    check(md_table(["a", "b"], [[1, None]]) == "| a | b |\n|---|---|\n| 1 |  |\n", "table")
    rows = parse_delaunay_bench(
        "# comment\nlibrary  points n threads tets wall_s cpu_s peakMiB deltaMiB\n"
        "sphocc   uniform 20000 2 133517 0.511 0.109 11 9\n"
        "CGAL     uniform 20000 1 133517 0.546 0.132 14 12\n")
    check(len(rows) == 2 and rows[0]["threads"] == 2 and rows[1]["library"] == "CGAL" and
          rows[1]["wall_s"] == 0.546, "delaunay_bench rows: %r" % rows)
    check(fmt_range([2.5, 2.33, 2.62], " s") == "2.33-2.62 s" and fmt_range([1.0]) == "1",
          "ranges: %r" % fmt_range([2.5, 2.33, 2.62], " s"))
    check(scrub("a /x/repo/build/s b /x/repo c /t/w/f", [("/x/repo", ""), ("/t/w", "$WORK")]) ==
          "a build/s b . c $WORK/f", "scrub: %r" % scrub("a /x/repo/build/s", [("/x/repo", "")]))
    d = tempfile.mkdtemp(prefix="sphocc-reproduce-selftest-")
    try:
        readme = os.path.join(d, "README.md")
        with open(readme, "w") as f:
            f.write("intro\n%s\nold\n%s\ntail\n" % (README_BEGIN, README_END))
        update_readme(readme, "| a |\n|---|\n| 1 |\n", "0123456789abcdef")
        with open(readme) as f:
            text = f.read()
        check(text == "intro\n%s\n| a |\n|---|\n| 1 |\n\n(Generated from commit "
              "`0123456789ab`.)\n%s\ntail\n" % (README_BEGIN, README_END),
              "README markers: %r" % text)
    finally:
        shutil.rmtree(d, ignore_errors=True)
    for f in fails:
        sys.stderr.write("reproduce.py --self-test: FAILED: %s\n" % f)
    if not fails:
        sys.stderr.write("reproduce.py --self-test: all checks passed\n")
    return 1 if fails else 0


# Main ------------------------------------------------------------------------------------------

def find_sphocc(build):
    for c in ("sphocc", "bin/sphocc"):
        p = os.path.join(build, c)
        if os.path.isfile(p) and os.access(p, os.X_OK):
            return p
    return None


def write_atomic(path, text):
    tmp = path + ".tmp%d" % os.getpid()
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="smoke test: small images, few samples (< 5 minutes on 2 cores); "
                         "writes to a temporary directory unless --out is given")
    ap.add_argument("--build", default=os.path.join(REPO, "build"),
                    help="the CMake build directory with sphocc and the benchmarks "
                         "(default: build/)")
    ap.add_argument("--out", default=None,
                    help="where results.md and results/ go (default: docs/, with --quick a "
                         "temporary directory)")
    ap.add_argument("--data", default=os.environ.get("SPHOCC_DATA", ""),
                    help="real meshes (OFF), e.g. the development meshes; default "
                         "$SPHOCC_DATA, none when unset")
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--size", type=int, help="image width and height of figures 10 and 11")
    ap.add_argument("--photons", type=int)
    ap.add_argument("--light-samples", type=int, dest="light_samples")
    ap.add_argument("--demo-runs", type=int, dest="demo_runs",
                    help="runs of each `sphocc demo` row of the README table (default 3, --quick 1)")
    ap.add_argument("--delaunay-runs", type=int, dest="delaunay_runs",
                    help="runs of delaunay_bench for the README table (default 3, --quick 1)")
    ap.add_argument("--readme", default=None,
                    help="the README whose results table to rewrite (default: README.md when "
                         "writing to docs/ without --quick; 'none' to leave it)")
    ap.add_argument("--keep-work", action="store_true", help="keep the intermediate files")
    ap.add_argument("--note", action="append", default=[],
                    help="a line to print at the top of the report (e.g. about the machine's load)")
    ap.add_argument("--verbose", action="store_true", help="print each command")
    ap.add_argument("--self-test", action="store_true",
                    help="check the harness's own logic (no sphocc needed) and exit")
    args = ap.parse_args(argv)
    global DATA_DIR
    DATA_DIR = os.path.abspath(args.data) if args.data else ""
    if args.self_test:
        return self_test()
    _import_plotting()

    t_start = time.perf_counter()
    build = os.path.abspath(args.build)
    exe = find_sphocc(build)
    if not exe:
        sys.stderr.write("reproduce.py: error: no sphocc executable in %s (build it first: cmake "
                         "--build %s)\n" % (build, args.build))
        return 2
    if args.out is None:
        out = tempfile.mkdtemp(prefix="sphocc-reproduce-") if args.quick else \
            os.path.join(REPO, "docs")
    else:
        out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    work = tempfile.mkdtemp(prefix="sphocc-reproduce-work-")
    staging = tempfile.mkdtemp(prefix=".results-", dir=out)
    os.chmod(staging, 0o755)
    try:
        return run_all(args, argv, t_start, build, exe, out, work, staging)
    finally:
        # Nothing half-written is left behind, whatever happened (an interrupt included).
        shutil.rmtree(staging, ignore_errors=True)
        if not args.keep_work:
            shutil.rmtree(work, ignore_errors=True)
        else:
            sys.stderr.write("reproduce: intermediate files kept in %s\n" % work)


def run_all(args, argv, t_start, build, exe, out, work, staging):
    s = settings_for(args)
    s["quick"] = args.quick
    runner = Runner(work, args.verbose)
    rep = Report(staging)
    sphocc = Sphocc(runner, exe)
    info = machine_info(runner, build, args)
    mods = models(args, sphocc, work)
    knot = knot_model(sphocc, work)
    real7 = mods.get("bunny00") or mods.get("rock")
    real10 = mods.get("bunny00") or mods.get("rock")
    real11 = mods.get("bull") or mods.get("fandisk") or knot

    def step(name, fn, *a):
        t0 = time.perf_counter()
        sys.stderr.write("reproduce: %s ...\n" % name)
        try:
            fn(*a)
        except ToolError as e:
            rep.missing(name, "", str(e))
        except Exception as e:  # a harness bug must not lose the other sections
            rep.missing(name, "", "harness error: %s: %s" % (type(e).__name__, e))
        sys.stderr.write("reproduce: %s done in %.1f s\n" % (name, time.perf_counter() - t0))

    step("Figures 7 and 8", section_fig78, rep, sphocc, work, s, knot, real7)
    step("Sphere-set quality", section_meshes, rep, sphocc, work, s, mods)
    step("Section 3.3", section_gssa, rep, sphocc, runner, build, work, s)
    step("Figure 9", section_fig9, rep, sphocc, runner, build, work, s, knot)
    step("Figure 10", section_fig10, rep, sphocc, work, s, real10)
    step("Figure 11", section_fig11, rep, sphocc, work, s, real11)
    step("Paper table", section_paper_table, rep, sphocc, work, s, knot)
    step("README table", section_readme_table, rep, sphocc, runner, build, work, s, mods)

    total = time.perf_counter() - t_start
    cmd = "bench/reproduce/reproduce.py" + "".join(" " + shlex.quote(a) for a in
                                                  (argv if argv is not None else sys.argv[1:]))
    head = ["# Results: the paper's figures reproduced on this machine", "",
            "Generated by `%s` in %.0f s on %s from commit `%s`. **Every number and image below "
            "comes from the run that produced this report**; nothing is typed in except the "
            "paper's own figures, which are labelled as such. Regenerate with the same command "
            "(\"How this report is made\" at the end explains the settings)." %
            (cmd, total, info["date"], info["commit"]), ""]
    for note in args.note:
        head += ["**Note:** " + note, ""]
    if args.quick:
        head += ["**Quick mode** (smoke test): small images and few samples; the numbers only "
                 "show that the pipeline runs.", ""]
    elif s["size"] != 600 or s["photons"] != 500 or s["light_samples"] != 100:
        head += ["**Scaled down** from the paper's 600x600, 500 photons, 100 light samples to "
                 "%dx%d, %d photons, %d light samples (the run's --size, --photons, "
                 "--light-samples)." % (s["size"], s["size"], s["photons"],
                                               s["light_samples"]), ""]
    head += [md_table(["", ""], [
        ["machine", "%s, %d logical cores, %s, %s" % (info["cpu"], info["cores"], info["memory"],
                                                      info["simd"])],
        ["system", info["os"]],
        ["compiler", "%s (%s, SPHOCC_NATIVE=%s)" % (info["compiler"], info["build_type"],
                                                     info["native"])],
        ["Embree", info["embree"]],
        ["threads", str(s["threads"])],
        ["load average (1 min)", "%s at the start, %s at the end" % (fmt(info["load_start"]),
                                                                     fmt(load_average()))],
        ["commit", "`%s`" % info["commit"]],
        ["command", "`%s`" % cmd],
    ])]
    summ = summary(rep, s)
    if summ:
        head += ["## Summary", "", summ]
    if rep.problems:
        head += ["**Not everything was reproduced in this run:**", ""] + \
            ["- " + p for p in rep.problems] + [""]
    how = ["## How this report is made", "",
           "- `bench/reproduce/reproduce.py` (Python 3 with numpy and matplotlib from Debian: "
           "`scripts/install-deps.sh --report`) drives the `sphocc` executable and the benchmark "
           "programs of the build directory given by `--build` (default `build/`) and writes "
           "`results.md` and `results/` under `--out` (default `docs/`). The previous "
           "`results/` is replaced only when the run completes.",
           "- `--quick` is the smoke test (under 5 minutes on 2 cores): 96x96 images, 50 photons, "
           "8 light samples, fewer sphere counts in figure 9; it writes to a temporary directory "
           "unless `--out` is given. `--size`, `--photons` and `--light-samples` override the "
           "render settings of figures 10 and 11; `--threads` the thread count (default: all).",
           "- Meshes: the real meshes come from `--data` (default `$SPHOCC_DATA`, the "
           "project's development meshes) when it is given, else the repository's "
           "`data/meshes/rock.obj` stands in. The torus knot is the built-in one "
           "(`builtin: torus_knot`), written out as an OFF file for the mesh commands.",
           "- Renders are of the Cornell box (without its blocks, lit by its ceiling light) with "
           "one object; the scenes are written by the harness (their JSON is in the work "
           "directory, kept with `--keep-work`). Render times are the renders' own stats "
           "(VPL tracing + shading, without scene loading, sphere generation or image "
           "writing; the time to get the sphere sets is listed beside it). Image errors: "
           "`sphocc compare --json` on the PNGs.",
           "- The README's results table: `sphocc demo` at 1 and 2 threads and with 1000 spheres "
           "(`--demo-runs` runs each, default 3), the figure 10 render above, `sphocc spheres -n "
           "100 --stats` on one mesh, and `delaunay_bench` on uniform random points against CGAL "
           "(`--delaunay-runs`, default 3; CGAL only when the bench was built with it). Written "
           "into README.md between its `results-table` markers when the report goes to `docs/` "
           "without `--quick` (`--readme FILE` or `--readme none` choose otherwise).",
           "- Paths of the machine are not written: the repository's are relative to its root, "
           "the others are shown as $WORK (temporary files), $OUT, $BUILD, $DATA and $README "
           "(the `--out`, `--build`, `--data` and `--readme` paths).",
           "- A part whose tool is missing or fails is marked **not reproduced** with the reason; "
           "the harness then exits 1.", ""]
    tail = how + ["## Commands run", "", "Every command of this run with its wall time ($WORK is a "
            "temporary directory).", "", "```"] + \
        ["%7.2f s  %s%s" % (dt, c, "" if st == "exit 0" else "   [%s]" % st)
         for c, dt, st in runner.log if "--help" not in c] + ["```", ""]
    text = "\n".join(head) + "\n" + "\n".join(rep.sections) + "\n" + "\n".join(tail)
    # No path of this machine in the report: the repository's own paths relative to its root,
    # the others by name ($WORK, $OUT, $BUILD, $DATA).
    shown = [(work, "$WORK"), (REPO, ""), (os.path.expanduser("~"), "~")]
    named = [(out, "$OUT"), (build, "$BUILD")]
    if args.data:
        named.append((os.path.abspath(args.data), "$DATA"))
    if args.readme and args.readme != "none":
        named.append((os.path.abspath(args.readme), "$README"))
    for path, name in named:
        if not (path + "/").startswith(REPO + "/"):
            shown.append((path, name))
    text = scrub(text, shown)

    results = os.path.join(out, "results")
    old = results + ".old%d" % os.getpid()
    if os.path.exists(results):
        os.rename(results, old)
    os.rename(staging, results)
    if os.path.exists(old):
        shutil.rmtree(old)
    write_atomic(os.path.join(out, "results.md"), text)
    readme = args.readme
    if readme is None and not args.quick and out == os.path.join(REPO, "docs"):
        readme = os.path.join(REPO, "README.md")
    if readme and readme != "none":
        table = rep.data.get("readme_table")
        if table and "failed" not in table:
            try:
                update_readme(readme, scrub(table, shown), info["commit"])
                sys.stderr.write("reproduce: wrote the results table of %s\n" % readme)
            except (ToolError, OSError) as e:
                rep.problems.append("README table: %s" % e)
                sys.stderr.write("reproduce: error: README table: %s\n" % e)
        else:
            rep.problems.append("README table: not written (a row failed)")
            sys.stderr.write("reproduce: README table not written: a row failed\n")
    sys.stderr.write("reproduce: wrote %s (%d problems) in %.0f s\n" %
                     (os.path.join(out, "results.md"), len(rep.problems), total))
    return 1 if rep.problems else 0


if __name__ == "__main__":
    sys.exit(main())
