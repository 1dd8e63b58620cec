#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""Paths in a scene resolve once, relative to the scene file's folder, whatever the working
directory, also when the scene is reached through a symlinked folder.

    paths_test.py SPHOCC

Layout (in a temporary folder T):
    T/real/meshes/rock.obj          the mesh, named "../meshes/rock.obj" by the scene
    T/real/scenes/s.json            the scene; its object names "spheres_file": "rock.json"
    T/real/scenes/rock.json         the sphere set (made by `sphocc spheres`)
    T/real/scenes/real/scenes/rock.json   a decoy: one huge sphere that would black out the image;
                                    a path resolved twice from T ("real/scenes/" twice) finds it
    T/link -> real/scenes           a symlinked folder: "link/../meshes" must reach real/meshes
It renders the scene from T (relative path), from the scene's folder, from / (absolute path) and
through the link, and checks that every render exits 0 and writes the same image bytes.
"""

import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))

SCENE = """{
  "format": "sphocc-scene", "version": 1,
  "camera": {"position": [0, 2.2, 4.5], "look_at": [0, 0.5, 0], "fov_y_deg": 40,
             "width": 48, "height": 36},
  "objects": [
    {"name": "floor", "builtin": "quad", "transform": {"scale": [8, 1, 8]}, "albedo": 0.7,
     "occluder": "none"},
    {"name": "rock", "mesh": "../meshes/rock.obj", "spheres_file": "rock.json",
     "transform": {"scale": 0.8, "translate": [0, 0.65, 0]}, "occluder": "spheres"},
    {"name": "light", "builtin": "quad",
     "transform": {"scale": [1.5, 1, 1.5], "rotate_deg": [180, 0, 0], "translate": [0.5, 3, 0.5]},
     "albedo": 0, "emission": [6, 6, 6], "occluder": "none"}
  ],
  "render": {"photons": 50, "light_samples": 8, "spp": 1, "seed": 3}
}
"""

DECOY = """{"format": "sphocc-spheres", "version": 1, "spheres": [[0, 0, 0, 1000]]}
"""


def run(exe, args, cwd, env):
    r = subprocess.run([exe] + args, cwd=cwd, env=env, capture_output=True, text=True,
                       timeout=600)
    if r.returncode != 0:
        sys.exit(f"FAIL: {' '.join(args)} (in {cwd}) exited {r.returncode}: {r.stderr.strip()}")
    return r


def main():
    exe = os.path.abspath(sys.argv[1])
    t = tempfile.mkdtemp(prefix="sphocc-paths-")
    try:
        env = dict(os.environ, XDG_CACHE_HOME=os.path.join(t, "cache"))
        real = os.path.join(t, "real")
        os.makedirs(os.path.join(real, "meshes"))
        os.makedirs(os.path.join(real, "scenes", "real", "scenes"))
        shutil.copy(os.path.join(REPO, "data", "meshes", "rock.obj"),
                    os.path.join(real, "meshes"))
        with open(os.path.join(real, "scenes", "s.json"), "w") as f:
            f.write(SCENE)
        run(exe, ["-q", "spheres", os.path.join(real, "meshes", "rock.obj"), "-n", "20",
                  "-o", os.path.join(real, "scenes", "rock.json"), "--lines", "2000"], t, env)
        with open(os.path.join(real, "scenes", "real", "scenes", "rock.json"), "w") as f:
            f.write(DECOY)
        os.symlink(os.path.join("real", "scenes"), os.path.join(t, "link"))
        cases = [
            ("relative, from above", t, "real/scenes/s.json"),
            ("from the scene's folder", os.path.join(real, "scenes"), "s.json"),
            ("absolute, from /", "/", os.path.join(real, "scenes", "s.json")),
            ("through a symlinked folder", t, "link/s.json"),
            ("through a symlinked folder, absolute", "/", os.path.join(t, "link", "s.json")),
        ]
        images = {}
        for i, (what, cwd, scene) in enumerate(cases):
            out = os.path.join(t, f"out{i}.exr")
            run(exe, ["-q", "render", scene, "-o", out, "--visibility", "spheres"], cwd, env)
            with open(out, "rb") as f:
                images[what] = f.read()
            print(f"ok: {what}")
        first = next(iter(images.values()))
        bad = [w for w, img in images.items() if img != first]
        if bad:
            sys.exit("FAIL: a different image (a different file was read) for: " + ", ".join(bad))
        # The decoy must be able to change the image: otherwise the check above proves nothing.
        with open(os.path.join(real, "scenes", "rock.json"), "w") as f:
            f.write(DECOY)
        out = os.path.join(t, "decoy.exr")
        run(exe, ["-q", "render", "s.json", "-o", out, "--visibility", "spheres"],
            os.path.join(real, "scenes"), env)
        with open(out, "rb") as f:
            if f.read() == first:
                sys.exit("FAIL: the decoy sphere set does not change the image")
        print("ok: every working directory reads the same files")
        return 0
    finally:
        shutil.rmtree(t, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
