#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""The scene suite: speed-up and image error of sphere visibility against exact, scene by scene.

One command writes the suite's scenes (JSON, docs/scene-format.md) into a work folder, renders
each with `--visibility exact` and `--visibility spheres` (the default self-shadow policy, plus
those of --policies) at each thread count of --threads, exact and sphere runs alternating, and
writes a markdown table (stdout and --out, default docs/suite.md):

    bench/suite/suite.py [--quick] [--build DIR] [--data DIR] [--size N] [--out FILE|none]

Python 3, standard library only. See bench/suite/README.md for the scenes and the columns.
"""

import argparse
import hashlib
import json
import math
import os
import random
import shlex
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "bench", "reproduce"))
# The reproduce harness's mesh reading, placement and machine description (standard library).
from reproduce import (MESH_ROTATION, find_sphocc, load_average, machine_info,  # noqa: E402
                       md_table, mesh_vertices, off_triangles, read_json, rotate, scrub,
                       write_atomic, write_torus_knot_off)


class SuiteError(Exception):
    """A command failed; the message is one line."""


# Meshes ----------------------------------------------------------------------------------------

class Mesh:
    """A shape of the suite: a built-in (scene "builtin") or a mesh file copied into the work
    folder (scene "mesh", relative to the scenes). `points` are its vertices in its own frame,
    for placing it; `rotation` stands it upright; `file` is a mesh file of the same shape (for
    `sphocc spheres`), None when there is none."""

    def __init__(self, name, points, builtin=None, path=None, rotation=(0, 0, 0), file=None,
                 triangles=None):
        self.name, self.points, self.builtin, self.path = name, points, builtin, path
        self.rotation, self.file, self.triangles = list(rotation), file or path, triangles


def unit_sphere_points(n=24):
    """Points of the unit sphere, enough for its rotated bounding box."""
    pts = [(0.0, 1.0, 0.0), (0.0, -1.0, 0.0)]
    for i in range(1, n):
        t = math.pi * i / n
        for j in range(2 * n):
            p = math.pi * j / n
            pts.append((math.sin(t) * math.cos(p), math.cos(t), math.sin(t) * math.sin(p)))
    return pts


def write_cube_off(path):
    """The built-in cube (subdivisions 1): [-0.5, 0.5]^3, 12 triangles, fronts facing out."""
    v = [(x, y, z) for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    with open(path, "w") as f:
        f.write("OFF\n8 12 0\n")
        f.writelines("%g %g %g\n" % p for p in v)
        for a, b, c, d in quads:
            f.write("3 %d %d %d\n3 %d %d %d\n" % (a, b, c, a, c, d))


def write_off(path, verts, tris):
    with open(path, "w") as f:
        f.write("OFF\n%d %d 0\n" % (len(verts), len(tris)))
        f.writelines("%.6f %.6f %.6f\n" % p for p in verts)
        f.writelines("3 %d %d %d\n" % t for t in tris)


def grid_quads(verts, tris, point, nu, nv, flip=False):
    """Appends an nu x nv grid of quads (two triangles each) over point(u, v), u and v in
    [0, 1], to verts and tris; `flip` turns the triangles' winding."""
    base = len(verts)
    verts.extend(point(i / nu, j / nv) for i in range(nu + 1) for j in range(nv + 1))
    for i in range(nu):
        for j in range(nv):
            a = base + i * (nv + 1) + j
            b, c = a + 1, a + nv + 1
            tris.extend([(a, c, c + 1), (a, c + 1, b)] if flip else [(a, b, c + 1), (a, c + 1, c)])


def write_open_meshes(folder):
    """The two open meshes of the open-sheet and container scenes: a folded curtain (1.2 x 1,
    four folds of depth 0.12, in the xy plane) and a box without its lid (1 x 0.6 x 1, its five
    faces of 8 x 8 quads each, open at y = 0.6)."""
    verts, tris = [], []
    grid_quads(verts, tris, lambda u, v: (1.2 * (u - 0.5), v, 0.06 * math.sin(8 * math.pi * u)),
               96, 16)
    write_off(os.path.join(folder, "curtain.off"), verts, tris)
    verts, tris = [], []
    corners = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)]
    for k in range(4):  # the walls, then the bottom
        (x0, z0), (x1, z1) = corners[k], corners[(k + 1) % 4]
        grid_quads(verts, tris, lambda u, v, x0=x0, z0=z0, x1=x1, z1=z1:
                   (x0 + (x1 - x0) * u, 0.6 * v, z0 + (z1 - z0) * u), 8, 8, flip=True)
    grid_quads(verts, tris, lambda u, v: (-0.5 + v, 0.0, -0.5 + u), 8, 8, flip=True)
    write_off(os.path.join(folder, "openbox.off"), verts, tris)


def suite_meshes(work, data):
    """The built-in knot, cube and sphere, the repository's data/meshes, and every OFF/OBJ mesh
    of --data (copied to WORK/meshes so the scenes are self-contained). The knot and the cube are
    also written as OFF files (the same meshes as the built-ins) for `sphocc spheres`."""
    folder = os.path.join(work, "meshes")
    os.makedirs(folder, exist_ok=True)
    knot_off, cube_off = os.path.join(folder, "knot.off"), os.path.join(folder, "cube.off")
    write_torus_knot_off(knot_off)
    write_cube_off(cube_off)
    write_open_meshes(folder)
    meshes = [Mesh("knot", mesh_vertices(knot_off), builtin="torus_knot", rotation=(-30, 20, 0),
                   file="meshes/knot.off", triangles=2880),
              Mesh("cube", mesh_vertices(cube_off), builtin="cube", rotation=(0, 30, 0),
                   file="meshes/cube.off", triangles=12),
              Mesh("sphere", unit_sphere_points(), builtin="sphere", triangles=4032)]
    for src in [os.path.join(REPO, "data", "meshes")] + ([data] if data else []):
        for f in sorted(os.listdir(src)):
            name, ext = os.path.splitext(f)
            if ext.lower() not in (".off", ".obj") or any(m.name == name for m in meshes):
                continue
            dst = os.path.join(folder, f)
            shutil.copyfile(os.path.join(src, f), dst)
            meshes.append(Mesh(name, mesh_vertices(dst), path="meshes/" + f,
                               rotation=MESH_ROTATION.get(name, [0, 0, 0]),
                               triangles=off_triangles(dst)))
    return meshes


def placed(mesh, extent, at=(0.0, 0.0), extra_rotation=(0, 0, 0), name=None, albedo=0.75,
           spheres=100, spheres_file=None):
    """The scene object of `mesh` standing on the floor y = 0 at (x, z) = `at`, its largest
    extent `extent`, as a sphere occluder of `spheres` spheres (generated for the placed mesh),
    or of the set in `spheres_file` (in mesh coordinates; then `mesh.file` is the mesh)."""
    rot = [a + b for a, b in zip(mesh.rotation, extra_rotation)]
    pts = [rotate(p, rot) for p in mesh.points]
    lo = [min(p[i] for p in pts) for i in range(3)]
    hi = [max(p[i] for p in pts) for i in range(3)]
    s = extent / max(hi[i] - lo[i] for i in range(3))
    t = [at[0] - s * 0.5 * (lo[0] + hi[0]), 0.001 - s * lo[1], at[1] - s * 0.5 * (lo[2] + hi[2])]
    o = {"name": name or mesh.name}
    if spheres_file:
        o["mesh"] = mesh.file
    elif mesh.builtin:
        o["builtin"] = mesh.builtin
    else:
        o["mesh"] = mesh.path
    o["transform"] = {"scale": round(s, 6), "rotate_deg": rot,
                      "translate": [round(v, 6) for v in t]}
    o.update({"albedo": albedo, "occluder": "spheres"})
    o.update({"spheres_file": spheres_file} if spheres_file else {"spheres": spheres})
    return o


# Scenes ----------------------------------------------------------------------------------------

def floor(size):
    return {"name": "floor", "builtin": "quad", "transform": {"scale": [size, 1, size]},
            "albedo": 0.7, "occluder": "none"}


def down_light(size, at, emission):
    """A square light facing down (-y). It casts no shadows in the sphere modes: nothing the
    renderer connects lies above it."""
    sx, sz = (size, size) if not isinstance(size, (list, tuple)) else size
    return {"name": "light", "builtin": "quad",
            "transform": {"scale": [sx, 1, sz], "rotate_deg": [180, 0, 0], "translate": list(at)},
            "albedo": 0, "emission": [emission] * 3, "occluder": "none"}


def scene(description, camera, objects, s):
    cam = dict(camera)
    cam.setdefault("fov_y_deg", 40)
    cam.update({"width": s["size"], "height": s["size"]})
    return {"format": "sphocc-scene", "version": 1,
            "description": description + " Written by bench/suite/suite.py.",
            "camera": cam, "objects": objects,
            "render": {"photons": s["photons"], "light_samples": s["light_samples"], "spp": 1,
                       "seed": 1}}


def mesh_on_floor(mesh, s):
    return scene("One mesh (largest extent 1) on a floor under a 2 x 2 area light.",
                 {"position": [0, 1.3, 2.6], "look_at": [0, 0.4, 0]},
                 [floor(8), placed(mesh, 1.0, spheres=s["spheres"]),
                  down_light(2, [0.6, 2.5, 0.4], 4)], s)


def row(meshes, s):
    n = len(meshes)
    objs = [floor(16)]
    for i, m in enumerate(meshes):
        objs.append(placed(m, 0.8, at=(i - 0.5 * (n - 1), 0.0), spheres=s["spheres"]))
    objs.append(down_light([n, 1.5], [0, 2.5, 0.3], 4))
    return scene("A row of %d meshes (extent 0.8, 1 apart) on a floor under a long area light: "
                 "the meshes shadow each other." % n,
                 {"position": [-0.15 * n, 0.33 * n, 0.4 * n], "look_at": [0.075 * n, 0.2, -0.2],
                  "fov_y_deg": 75}, objs, s)


def demo(s):
    d = read_json(os.path.join(REPO, "data", "scenes", "knot_in_box.json"))
    d["description"] = ("data/scenes/knot_in_box.json, the scene of `sphocc demo`. Written by "
                        "bench/suite/suite.py.")
    d["camera"].update({"width": s["size"], "height": s["size"]})
    d["render"].update({"photons": s["photons"], "light_samples": s["light_samples"]})
    for o in d["objects"]:
        if o.get("occluder") == "spheres":
            o["spheres"] = s["spheres"]
    return d


def room(meshes, s):
    """A closed 4 x 2.5 x 4 room (the inside of a cube: two-sided surfaces) with a lamp that
    faces the ceiling: direct light reaches the ceiling only, the rest is indirect."""
    objs = [{"name": "room", "builtin": "cube",
             "transform": {"scale": [4, 2.5, 4], "translate": [0, 1.25, 0]}, "albedo": 0.75,
             "occluder": "none"},
            {"name": "lamp", "builtin": "quad",
             "transform": {"scale": [0.6, 1, 0.6], "translate": [0.8, 1.7, -0.8]},
             "albedo": 0, "emission": [40, 40, 40], "occluder": "exact"}]
    spots = [(-0.9, -0.6), (0.0, -1.0), (0.9, -0.1), (-0.3, 0.3)]
    for m, at in zip(meshes, spots):
        objs.append(placed(m, 0.8, at=at, spheres=s["spheres"]))
    return scene("A closed room with %d meshes, lit by a lamp facing the ceiling (mostly "
                 "indirect light). The lamp blocks light exactly (\"occluder\": \"exact\"), the "
                 "room's inside is convex and casts no shadows." % (len(objs) - 2),
                 {"position": [0, 1.5, 1.9], "look_at": [0, 0.5, -0.6], "fov_y_deg": 65},
                 objs, s)


def instance_spheres(mesh, s):
    """The sphere file the instances of `mesh` share (mesh coordinates, written by
    `sphocc spheres` before the scene is rendered)."""
    return "meshes/%s.spheres.%d.json" % (mesh.name, s["spheres"])


def many_meshes(meshes):
    """The meshes the many-objects scene instances: those with a mesh file of at most 20000
    triangles."""
    return [m for m in meshes if m.file and (m.triangles or 0) <= 20000]


def many(meshes, s, side=10):
    """side x side small meshes, turned at random about y (fixed seed), on a floor. Instances
    of one mesh share one sphere file (a generated set per instance would cost a sphere-set
    generation each)."""
    rng = random.Random(1)
    objs = [floor(12)]
    pitch = 0.6
    for i in range(side):
        for j in range(side):
            m = meshes[(i * side + j) % len(meshes)]
            at = ((i - 0.5 * (side - 1)) * pitch, (j - 0.5 * (side - 1)) * pitch)
            objs.append(placed(m, 0.45, at=at, extra_rotation=(0, round(rng.uniform(0, 360), 2),
                                                               0),
                               name="%s_%d_%d" % (m.name, i, j),
                               spheres_file=instance_spheres(m, s)))
    objs.append(down_light(3, [0.5, 3.0, 0.5], 4))
    return scene("%d small meshes (%s; extent 0.45) in a grid on a floor under a 3 x 3 area "
                 "light, each a sphere occluder; the instances of a mesh share its sphere file." %
                 (side * side, ", ".join(m.name for m in meshes)),
                 {"position": [0, 3.6, 5.2], "look_at": [0, 0, 0.4], "fov_y_deg": 45}, objs, s)


def small_light(meshes, s):
    objs = [floor(8)]
    for m, at in zip(meshes, [(-0.6, 0.0), (0.6, -0.3), (0.1, 0.7)]):
        objs.append(placed(m, 0.8, at=at, spheres=s["spheres"]))
    objs.append(down_light(0.05, [1.2, 2.2, 0.9], 6400))
    return scene("%d meshes on a floor under a 0.05 x 0.05 light (nearly a point: hard "
                 "shadows), the same power as the 2 x 2 lights." % (len(objs) - 2),
                 {"position": [0, 1.8, 3.2], "look_at": [0, 0.3, 0]}, objs, s)


def open_sheet(mesh, s):
    """A folded curtain (an open sheet: spheres cannot fill it, so it blocks light by exact
    rays, docs/visibility.md "Exact fallback") hanging behind a mesh on a floor."""
    curtain = {"name": "curtain", "mesh": "meshes/curtain.off",
               "transform": {"rotate_deg": [0, 15, 0], "translate": [0.1, 0.15, -0.45]},
               "albedo": 0.7, "occluder": "spheres", "spheres": s["spheres"]}
    return scene("A folded curtain (an open sheet, 1.2 x 1) hanging behind a mesh on a floor "
                 "under a 2 x 2 area light; both are sphere occluders.",
                 {"position": [0, 1.3, 2.6], "look_at": [0, 0.4, 0]},
                 [floor(8), curtain, placed(mesh, 0.7, at=(0.0, 0.2), spheres=s["spheres"]),
                  down_light(2, [0.6, 2.5, 0.9], 4)], s)


def container(mesh, s):
    """An open box (no lid) holding a mesh, both sphere occluders: the box's spheres would fill
    it and darken what it holds, so the box blocks light by exact rays (docs/visibility.md,
    "Exact fallback")."""
    box = {"name": "box", "mesh": "meshes/openbox.off",
           "transform": {"rotate_deg": [0, 20, 0], "translate": [0, 0.001, 0]},
           "albedo": 0.7, "occluder": "spheres", "spheres": s["spheres"]}
    return scene("An open box (1 x 0.6 x 1, no lid) holding a mesh, on a floor under a 2 x 2 "
                 "area light; both are sphere occluders.",
                 {"position": [0, 2.2, 1.7], "look_at": [0, 0.2, 0]},
                 [floor(8), box, placed(mesh, 0.45, at=(0.05, 0.0), spheres=s["spheres"]),
                  down_light(2, [0.3, 2.5, 0.3], 4)], s)


SCENE_NOTES = {
    "floor": "self-shadowing of one mesh and its contact shadow on the floor",
    "row": "meshes shadowing each other (the sphere test between objects)",
    "demo": "the demo scene: one mesh in a convex box, ceiling light",
    "room": "indirect light (VPLs on the ceiling) and an exact occluder beside the spheres",
    "many": "100 sphere objects, thousands of spheres per query",
    "small-light": "hard shadows from a nearly point-like light",
    "open-sheet": "an open sheet that spheres cannot fill (exact fallback) beside a mesh",
    "container": "an open box holding a mesh: its spheres would fill it (exact fallback)",
}


def suite_scenes(meshes, s):
    """[(name, scene dict, what it stresses)] in the order of the table."""
    by = {m.name: m for m in meshes}
    out = [("floor-" + m.name, mesh_on_floor(m, s), SCENE_NOTES["floor"]) for m in meshes]
    lineup = [by["knot"], by["cube"], by["sphere"]] + [m for m in meshes if not m.builtin]
    out.append(("row", row(lineup[:8], s), SCENE_NOTES["row"]))
    out.append(("demo", demo(s), SCENE_NOTES["demo"]))
    out.append(("room", room([by["knot"], by["sphere"]] + [m for m in meshes if not m.builtin],
                             s), SCENE_NOTES["room"]))
    out.append(("many", many(many_meshes(meshes), s), SCENE_NOTES["many"]))
    out.append(("small-light", small_light([by["knot"], by["cube"]] +
                                           [m for m in meshes if not m.builtin], s),
                SCENE_NOTES["small-light"]))
    out.append(("open-sheet", open_sheet(by["knot"], s), SCENE_NOTES["open-sheet"]))
    out.append(("container", container(by["knot"], s), SCENE_NOTES["container"]))
    return out


# Running ---------------------------------------------------------------------------------------

class Runner:
    def __init__(self, exe, work, verbose):
        self.exe, self.work, self.verbose = exe, work, verbose
        self.commands = []  # shown as run from the work folder

    def run(self, argv):
        argv = [self.exe] + [str(a) for a in argv]
        shown = "sphocc " + " ".join(shlex.quote(a) for a in argv[1:])
        self.commands.append(shown)
        if self.verbose:
            sys.stderr.write("+ " + shown + "\n")
        p = subprocess.run(argv, cwd=self.work, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
        if p.returncode != 0:
            lines = [l for l in (p.stderr or p.stdout).strip().splitlines() if l.strip()]
            raise SuiteError("`%s` exited %d: %s" % (shown, p.returncode,
                                                     lines[-1][:300] if lines else ""))
        return p


def render(runner, name, mode, policy, threads, rep):
    """One render; returns its stats. Images go to NAME.MODE[.POLICY].tT.rR.exr."""
    tag = mode if mode == "exact" else "spheres" + ("" if policy == "default" else "." + policy)
    base = "%s.%s.t%d.r%d" % (name, tag, threads, rep)
    argv = ["-q", "render", name + ".json", "-o", base + ".exr", "--visibility",
            "exact" if mode == "exact" else "spheres", "--threads", threads, "--stats",
            base + ".stats.json"]
    if mode != "exact" and policy != "default":
        argv += ["--self-shadow", policy]
    runner.run(argv)
    st = read_json(os.path.join(runner.work, base + ".stats.json"))
    st["_image"] = base + ".exr"
    return st


def compare(runner, test, ref):
    p = runner.run(["compare", test, ref, "--json"])
    try:
        return json.loads(p.stdout)
    except ValueError:
        raise SuiteError("`sphocc compare --json` did not print JSON")


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def summarise(runs):
    """Medians of the figures of one mode's runs."""
    def m(key):
        return median([r.get(key) for r in runs])
    return {"total": m("time_total_s"), "vis": m("time_visibility_s"),
            "other": median([r["time_shading_thread_s"] - r["time_visibility_s"] for r in runs]),
            "qps": m("visibility_queries_per_s"),
            "spheres": sum((runs[0].get("visibility", {}).get("spheres_per_object") or
                            {}).values()),
            "gen": max(r.get("time_spheres_s") or 0 for r in runs)}


def run_scene(runner, name, policies, threads_list, repeat, log):
    """Every render of one scene, exact and sphere runs alternating (the order flips each
    repeat). Returns ({(threads, mode): summary}, {policy: compare JSON}, notes)."""
    modes = [("exact", "default")] + [("spheres", p) for p in policies]
    runs = {}
    notes = []
    for threads in threads_list:
        for r in range(repeat):
            order = modes if r % 2 == 0 else modes[::-1]
            for mode, policy in order:
                st = render(runner, name, mode, policy, threads, r)
                runs.setdefault((threads, mode, policy), []).append(st)
                log("%s %s%s t%d r%d: %.2f s" % (name, mode, "" if policy == "default" else
                                                 " " + policy, threads, r,
                                                 st["time_total_s"]))
    first = threads_list[0]
    ref = runs[(first, "exact", "default")][0]["_image"]
    errors = {p: compare(runner, runs[(first, "spheres", p)][0]["_image"], ref)
              for p in policies}
    # Images do not depend on the thread count (docs/rendering.md); say so if they do here.
    for key, rs in runs.items():
        if len({digest(os.path.join(runner.work, r["_image"])) for r in rs} |
               {digest(os.path.join(runner.work, runs[(first,) + key[1:]][0]["_image"]))}) > 1:
            notes.append("%s: images differ between runs or thread counts (%s, %s)" %
                         (name, key[1], key[2]))
    return {k: summarise(v) for k, v in runs.items()}, errors, notes


# Table -----------------------------------------------------------------------------------------

def f3(x):
    if x is None:
        return "n/a"
    return "%.3f" % x if abs(x) < 10 else "%.1f" % x


def pair(a, b):
    return "%s / %s" % (f3(a), f3(b))


def ratio(a, b):
    return "%.2fx" % (a / b) if a and b else "n/a"


def mqps(x):
    return "n/a" if not x else "%.1f" % (x / 1e6)


HEADER = ["scene", "threads", "policy", "render s (E / S)", "visibility s (E / S)",
          "other s (E / S)", "render speed-up", "visibility speed-up", "relMSE", "SSIM",
          "Mqueries/s (E / S)"]


def table_rows(results, threads_list, policies):
    rows = []
    for name, res, errors in results:
        for threads in threads_list:
            e = res[(threads, "exact", "default")]
            for p in policies:
                sp = res[(threads, "spheres", p)]
                err = errors[p]
                rows.append([name, threads, "map (default)" if p == "default" else p,
                             pair(e["total"], sp["total"]), pair(e["vis"], sp["vis"]),
                             pair(e["other"], sp["other"]), ratio(e["total"], sp["total"]),
                             ratio(e["vis"], sp["vis"]), "%.4f" % err["relmse"],
                             "%.4f" % err["ssim"], "%s / %s" % (mqps(e["qps"]), mqps(sp["qps"]))])
    return rows


# The bounds of the headline claim (tests/e2e/suite): the default sphere render within these of
# the exact one.
HEADLINE_RELMSE, HEADLINE_SSIM = 0.01, 0.98


def summary(results, threads_list, policies):
    """Lines: per thread count and policy the geometric mean and the weakest render speed-ups,
    and the scenes whose sphere image is outside the headline bounds."""
    lines = []
    for p in policies:
        label = "default policy" if p == "default" else "`%s`" % p
        for threads in threads_list:
            sp = []
            for name, res, _ in results:
                e, s_ = res[(threads, "exact", "default")], res[(threads, "spheres", p)]
                if e["total"] and s_["total"]:
                    sp.append((e["total"] / s_["total"], name,
                               e["vis"] / s_["vis"] if e["vis"] and s_["vis"] else None))
            if not sp:
                continue
            gm = math.exp(sum(math.log(x[0]) for x in sp) / len(sp))
            weak = sorted(sp)[:3]
            lines.append("- %s, %d thread%s: render speed-up %.2fx (geometric mean over %d "
                         "scenes); weakest %s." % (
                             label, threads, "" if threads == 1 else "s", gm, len(sp),
                             ", ".join("%s %.2fx (visibility %s)" % (
                                 n, r, "n/a" if v is None else "%.2fx" % v) for r, n, v in weak)))
        out = ["%s (relMSE %.4f, SSIM %.4f)" % (name, errors[p]["relmse"], errors[p]["ssim"])
               for name, _, errors in results
               if errors[p]["relmse"] > HEADLINE_RELMSE or errors[p]["ssim"] < HEADLINE_SSIM]
        lines.append("- %s: %s." % (label, "every scene within relMSE %g and SSIM %g of exact" % (
            HEADLINE_RELMSE, HEADLINE_SSIM) if not out else "outside relMSE %g / SSIM %g: %s" % (
                HEADLINE_RELMSE, HEADLINE_SSIM, ", ".join(out))))
    return "\n".join(lines) + "\n"


def scene_rows(scenes, results, prep):
    out = []
    by = {name: res for name, res, _ in results}
    for name, d, note in scenes:
        if name not in by:
            continue
        any_sp = next(v for k, v in by[name].items() if k[1] == "spheres")
        n_sp = sum(1 for o in d["objects"] if o.get("occluder") == "spheres")
        out.append([name, note, len(d["objects"]), n_sp, any_sp["spheres"],
                    "%.1f" % (any_sp["gen"] + prep.get(name, 0.0))])
    return out


# Equal time ------------------------------------------------------------------------------------

# The sphere renders of the equal-time comparison: (photons, light samples) multipliers.
EQUAL_TIME_STEPS = [(1, 1), (2, 2), (4, 2), (8, 4)]


def cost_s(st):
    """What a render costs beyond loading its files: the Embree scene, the visibility back-end
    (sphere sets, self-visibility maps) and the render itself."""
    return st["time_total_s"] + (st.get("time_prepare_s") or 0) + (st.get("time_spheres_s") or 0)


def equal_time_scene(runner, name, s, ref_spp, threads, log):
    """The equal-time figures of one scene: the path-traced reference, an exact render at the
    suite's settings, and the sphere renders of EQUAL_TIME_STEPS, each against the reference."""
    ref = "%s.reference.spp%d.exr" % (name, ref_spp)
    if not os.path.exists(os.path.join(runner.work, ref)):
        t0 = time.perf_counter()
        runner.run(["-q", "render", name + ".json", "-o", ref, "--integrator", "path", "--spp",
                    ref_spp, "--threads", threads])
        log("%s reference (%d spp) in %.0f s" % (name, ref_spp, time.perf_counter() - t0))

    def one(mode, a, b, rep):
        base = "%s.equal.%s.p%d.l%d.r%d" % (name, mode, a, b, rep)
        argv = ["-q", "render", name + ".json", "-o", base + ".exr", "--visibility", mode,
                "--threads", threads, "--photons", s["photons"] * a, "--light-samples",
                s["light_samples"] * b, "--stats", base + ".stats.json"]
        runner.run(argv)
        st = read_json(os.path.join(runner.work, base + ".stats.json"))
        return cost_s(st), base + ".exr"

    runs = [("exact", 1, 1)] + [("spheres", a, b) for a, b in EQUAL_TIME_STEPS]
    times = {r: [] for r in runs}
    images = {}
    for rep in range(s["repeat"]):
        for r in (runs if rep % 2 == 0 else runs[::-1]):
            t, img = one(r[0], r[1], r[2], rep)
            times[r].append(t)
            images.setdefault(r, img)
    out = {}
    for r in runs:
        out[r] = {"time": median(times[r]),
                  "relmse": compare(runner, images[r], ref)["relmse"]}
    return out


EQUAL_TIME_HEADER = (["scene", "exact: s / relMSE"] +
                     ["spheres %dx photons, %dx light samples: s / relMSE" % ab
                      for ab in EQUAL_TIME_STEPS] + ["at equal time", "closer than exact?"])


def equal_time_rows(eq):
    rows, wins = [], 0
    for name, r in eq:
        e = r[("exact", 1, 1)]
        cells = [name, "%s / %.5f" % (f3(e["time"]), e["relmse"])]
        best = None
        for a, b in EQUAL_TIME_STEPS:
            sp = r[("spheres", a, b)]
            cells.append("%s / %.5f" % (f3(sp["time"]), sp["relmse"]))
            if sp["time"] <= e["time"]:
                best = (a, b)
        if best is None:
            cells += ["none (1x takes longer)", "no"]
            rows.append(cells)
            continue
        sp = r[("spheres",) + best]
        closer = sp["relmse"] < e["relmse"]
        wins += closer
        cells += ["%dx / %dx: relMSE %.5f vs %.5f" % (best[0], best[1], sp["relmse"],
                                                       e["relmse"]), "yes" if closer else "no"]
        rows.append(cells)
    return rows, wins


# Main ------------------------------------------------------------------------------------------

def settings(args):
    if args.quick:
        s = dict(size=48, photons=60, light_samples=16, threads=[1], repeat=1,
                 scenes=["floor-knot", "small-light"])
    else:
        s = dict(size=128, photons=500, light_samples=100, threads=[1, 2], repeat=3, scenes=None)
    for k in ("size", "photons", "light_samples", "repeat"):
        if getattr(args, k) is not None:
            s[k] = getattr(args, k)
    if args.threads:
        s["threads"] = [int(t) for t in args.threads.split(",")]
    if args.scenes:
        s["scenes"] = args.scenes.split(",")
    s["spheres"] = args.spheres
    s["policies"] = ["default"] + [p for p in (args.policies or "").split(",")
                                   if p and p != "default"]
    return s


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="CI smoke run: floor-knot and small-light, 48x48, 60 photons, 16 light "
                         "samples, 1 thread, 1 repeat; no table file unless --out is given")
    ap.add_argument("--build", default=os.path.join(REPO, "build"),
                    help="build folder with sphocc (default build/)")
    ap.add_argument("--sphocc", help="the sphocc executable (default: BUILD/sphocc)")
    ap.add_argument("--data", help="a folder of extra meshes (.off, .obj): each gets a "
                    "floor scene and joins the row, room and small-light scenes")
    ap.add_argument("--size", type=int, help="image width and height (default 128)")
    ap.add_argument("--photons", type=int, help="photon paths (default 500)")
    ap.add_argument("--light-samples", type=int, dest="light_samples",
                    help="emitter samples per pixel (default 100)")
    ap.add_argument("--spheres", type=int, default=100, help="spheres per sphere object "
                    "(default 100)")
    ap.add_argument("--threads", help="thread counts, comma-separated (default 1,2)")
    ap.add_argument("--repeat", type=int, help="runs of each render (default 3); the table "
                    "shows medians")
    ap.add_argument("--policies", help="self-shadow policies to run besides the default, "
                    "comma-separated (none, exclude, exact, double-radius, map)")
    ap.add_argument("--scenes", help="only these scenes, comma-separated (see --list)")
    ap.add_argument("--list", action="store_true", help="list the scenes and exit")
    ap.add_argument("--work", help="work folder for scenes, images and stats (default: a "
                    "temporary one, removed unless --keep); its sphere cache is reused")
    ap.add_argument("--keep", action="store_true", help="keep the work folder")
    ap.add_argument("--scenes-only", action="store_true", dest="scenes_only",
                    help="write the scene files and exit (implies --keep)")
    ap.add_argument("--out", help="markdown file for the table (default docs/suite.md; with "
                    "--quick none); 'none' prints only")
    ap.add_argument("--note", action="append", default=[], help="a line for the table's header")
    ap.add_argument("--max-relmse", type=float, dest="max_relmse",
                    help="exit 1 when a sphere render's relMSE against exact exceeds this")
    ap.add_argument("--min-ssim", type=float, dest="min_ssim",
                    help="exit 1 when a sphere render's SSIM against exact is below this")
    ap.add_argument("--equal-time", action="store_true", dest="equal_time",
                    help="also compare at equal time against a path-traced reference (see "
                    "--reference-spp): per scene, sphere renders with 1, 2, 4 and 8 times the "
                    "photons (1, 2, 2, 4 times the light samples); the most expensive one that "
                    "takes no longer than the exact render is compared with it")
    ap.add_argument("--reference-spp", type=int, default=1024, dest="reference_spp",
                    help="paths per pixel of the equal-time references (default 1024)")
    ap.add_argument("--verbose", action="store_true", help="print each command")
    args = ap.parse_args(argv)
    s = settings(args)
    t_start = time.perf_counter()

    exe = os.path.abspath(args.sphocc) if args.sphocc else find_sphocc(os.path.abspath(args.build))
    if not args.list and not (exe and os.path.isfile(exe)):
        sys.stderr.write("suite.py: error: no sphocc executable (build it, or give --sphocc)\n")
        return 2
    if args.data and not os.path.isdir(args.data):
        sys.stderr.write("suite.py: error: --data %s: not a folder\n" % args.data)
        return 2
    keep = args.keep or args.scenes_only or args.work is not None
    work = os.path.abspath(args.work) if args.work else tempfile.mkdtemp(prefix="sphocc-suite-")
    os.makedirs(work, exist_ok=True)
    try:
        return run_suite(args, argv, s, exe, work, t_start)
    except SuiteError as e:
        sys.stderr.write("suite.py: error: %s\n" % e)
        return 1
    finally:
        if keep:
            sys.stderr.write("suite: work folder %s\n" % work)
        else:
            shutil.rmtree(work, ignore_errors=True)


def run_suite(args, argv, s, exe, work, t_start):
    meshes = suite_meshes(work, os.path.abspath(args.data) if args.data else None)
    scenes = suite_scenes(meshes, s)
    names = [n for n, _, _ in scenes]
    if args.list:
        for n, _, note in scenes:
            print("%-16s %s" % (n, note))
        return 0
    if s["scenes"]:
        unknown = [n for n in s["scenes"] if n not in names]
        if unknown:
            raise SuiteError("unknown scene %s (known: %s)" % (", ".join(unknown),
                                                               ", ".join(names)))
        scenes = [x for x in scenes if x[0] in s["scenes"]]
    for name, d, _ in scenes:
        write_atomic(os.path.join(work, name + ".json"), json.dumps(d, indent=1) + "\n")
    runner = Runner(exe, work, args.verbose)
    prep = {}
    if any(name == "many" for name, _, _ in scenes):
        t0 = time.perf_counter()
        for m in many_meshes(meshes):
            if not os.path.exists(os.path.join(work, instance_spheres(m, s))):
                runner.run(["-q", "spheres", m.file, "-n", s["spheres"], "-o",
                            instance_spheres(m, s), "--lines", 1000])
        prep["many"] = time.perf_counter() - t0
    if args.scenes_only:
        sys.stderr.write("suite: wrote %d scenes\n" % len(scenes))
        return 0

    build = os.path.dirname(exe)
    info = machine_info(None, build, None)

    def log(msg):
        sys.stderr.write("suite: %s\n" % msg)

    results, notes = [], []
    for name, _, _ in scenes:
        t0 = time.perf_counter()
        res, errors, n = run_scene(runner, name, s["policies"], s["threads"], s["repeat"], log)
        results.append((name, res, errors))
        notes += n
        log("%s done in %.0f s" % (name, time.perf_counter() - t0))
    eq = []
    if args.equal_time:
        eq_threads = max(s["threads"])
        for name, _, _ in scenes:
            t0 = time.perf_counter()
            eq.append((name, equal_time_scene(runner, name, s, args.reference_spp, eq_threads,
                                              log)))
            log("%s equal time done in %.0f s" % (name, time.perf_counter() - t0))
    total = time.perf_counter() - t_start
    load_end = load_average()

    rows = table_rows(results, s["threads"], s["policies"])
    cmd = "bench/suite/suite.py" + "".join(" " + shlex.quote(a) for a in
                                          (argv if argv is not None else sys.argv[1:]))
    loads = [x for x in (info["load_start"], load_end) if x is not None]
    cores = info["cores"] or 1
    head = ["# Scene suite: sphere visibility against exact, scene by scene", "",
            "Generated by `%s` in %.0f s on %s. Every number comes from that run; regenerate "
            "with the same command (bench/suite/README.md explains the scenes and columns)." %
            (cmd, total, info["date"]), ""]
    if loads and max(loads) > cores:
        head += ["**Measured on a loaded machine:** the 1-minute load average was %s at the "
                 "start and %s at the end, on %d logical cores, so the times are slower and "
                 "noisier than on an idle machine; the speed-ups compare runs that alternated "
                 "under the same load, the image errors do not depend on it." %
                 (f3(info["load_start"]), f3(load_end), cores), ""]
    if args.data:
        extra = [m.name for m in meshes if m.path and not os.path.exists(
            os.path.join(REPO, "data", "meshes", os.path.basename(m.path)))]
        head += ["`$DATA` is the `--data` folder, here with the meshes %s (not in the "
                 "repository); the other meshes are the built-in shapes and data/meshes." %
                 ", ".join(extra), ""]
    for note in args.note:
        head += ["**Note:** " + note, ""]
    if args.quick:
        head += ["**Quick mode** (smoke run): tiny images, few samples; the numbers only show "
                 "that the suite runs.", ""]
    head.append(md_table(["", ""], [
        ["machine", "%s, %d logical cores, %s" % (info["cpu"], cores, info["simd"])],
        ["build", "%s (%s, SPHOCC_NATIVE=%s)" % (info["compiler"], info["build_type"],
                                                 info["native"])],
        ["commit", "`%s`" % info["commit"]],
        ["load average (1 min)", "%s at the start, %s at the end" % (f3(info["load_start"]),
                                                                     f3(load_end))],
        ["settings", "%dx%d, %d photons, %d light samples, 1 spp, %d spheres per sphere "
         "object, threads %s, %d run(s) of each render (medians)" % (
             s["size"], s["size"], s["photons"], s["light_samples"], s["spheres"],
             ",".join(str(t) for t in s["threads"]), s["repeat"])],
        ["self-shadow", "default (`map`, no --self-shadow flag)" +
         "".join(", `%s`" % p for p in s["policies"][1:])],
    ]))
    body = ["## Summary", "", summary(results, s["threads"], s["policies"]),
            "## Results", "",
            "E = `--visibility exact`, S = `--visibility spheres`. Render: the render's own "
            "time (photon tracing + shading, wall). Visibility and other: thread-seconds inside "
            "and outside the visibility back-end while shading. Speed-ups: E / S. relMSE, SSIM: "
            "`sphocc compare` of the sphere image against the exact one. Mqueries/s: "
            "visibility queries per second per thread.", "",
            md_table(HEADER, rows),
            "## Scenes", "",
            md_table(["scene", "stresses", "objects", "sphere objects", "spheres in all",
                      "sphere sets s (first run)"], scene_rows(scenes, results, prep)),
            "Re-render a row by hand: `suite.py --scenes-only --work DIR` writes the scenes "
            "(meshes copied beside them), then in DIR, e.g. `sphocc render %s.json -o s.exr "
            "--visibility spheres --threads 1 --stats s.json` and the same with `--visibility "
            "exact`." % scenes[0][0], ""]
    if eq:
        eq_rows, wins = equal_time_rows(eq)
        body += ["## Equal time against a path-traced reference", "",
                 "Each scene rendered by the path tracer (`--integrator path --spp %d`, exact "
                 "visibility) as the reference. The exact render uses the suite's settings (%d "
                 "photons, %d light samples); the sphere renders (default policy) use 1, 2, 4 and "
                 "8 times the photons and 1, 2, 2 and 4 times the light samples. Time: the "
                 "render plus its preparation (Embree scene, sphere sets, self-visibility maps; "
                 "not the loading of files), %d thread(s), median of %d run(s); relMSE: `sphocc "
                 "compare` against the reference. At equal time: the most expensive sphere "
                 "render that takes no longer than the exact one." % (
                     args.reference_spp, s["photons"], s["light_samples"], max(s["threads"]),
                     s["repeat"]), "",
                 "**At equal time the sphere render is closer to the reference than the exact "
                 "render on %d of %d scenes.**" % (wins, len(eq)), "",
                 md_table(EQUAL_TIME_HEADER, eq_rows)]
    failed = []
    if args.max_relmse is not None or args.min_ssim is not None:
        for name, _, errors in results:
            for p, e in errors.items():
                if args.max_relmse is not None and e["relmse"] > args.max_relmse:
                    failed.append("%s (%s): relMSE %.4f > %g" % (name, p, e["relmse"],
                                                                   args.max_relmse))
                if args.min_ssim is not None and e["ssim"] < args.min_ssim:
                    failed.append("%s (%s): SSIM %.4f < %g" % (name, p, e["ssim"],
                                                                 args.min_ssim))
    if notes:
        body += ["**Notes:**", ""] + ["- " + n for n in notes] + [""]
    text = "\n".join(head) + "\n" + "\n".join(body)
    shown = [(work, "$WORK"), (REPO, ""), (os.path.expanduser("~"), "~")]
    if args.data:
        shown.append((os.path.abspath(args.data), "$DATA"))
    if args.sphocc:
        shown.append((os.path.abspath(args.sphocc), "$SPHOCC"))
    if args.work:
        shown.append((os.path.abspath(args.work), "$WORK"))
    text = scrub(text, shown)
    sys.stdout.write(text)
    out = args.out or ("none" if args.quick else os.path.join(REPO, "docs", "suite.md"))
    if out != "none":
        write_atomic(out, text)
        log("wrote %s" % out)
    with open(os.path.join(work, "commands.sh"), "w") as f:
        f.write("# the commands of the last suite run, from this folder\n")
        f.writelines(c + "\n" for c in runner.commands)
    log("%d scenes, %d commands in %.0f s" % (len(scenes), len(runner.commands), total))
    for f in failed:
        sys.stderr.write("suite.py: FAILED: %s\n" % f)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
