#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""Runs the commands of examples/kubernetes as the pods would, without a cluster.

    k8s_jobs_test.py SPHOCC REPO WORK_DIR

Reads tiles-job.yaml and assemble-job.yaml, checks that the tile Job is an Indexed Job whose
completions match the N of its --tile K/N, then runs each pod's command with sh, the pod's
JOB_COMPLETION_INDEX set and the volume's mount path mapped to a temporary folder holding the
scene (data/scenes/knot_in_box.json, at a small size), and the assemble Job's command after them.
The assembled image must be byte for byte the single-process render. Exit 0 on success.
"""

import json
import os
import re
import shutil
import subprocess
import sys

import yaml


def container(job):
    spec = job["spec"]["template"]["spec"]
    (c,) = spec["containers"]
    (mount,) = c["volumeMounts"]
    return c, mount["mountPath"]


def run_pod(c, mount, work, env):
    command = c["command"] + c["args"]
    if command[:2] != ["sh", "-c"] or len(command) != 3:
        raise SystemExit(f"k8s_jobs_test: expected sh -c SCRIPT, got {command}")
    script = command[2].replace(mount, work)
    subprocess.run(["sh", "-c", script], env=env, check=True)


def main():
    sphocc, repo, work = (os.path.abspath(a) for a in sys.argv[1:4])
    examples = os.path.join(repo, "examples", "kubernetes")
    with open(os.path.join(examples, "tiles-job.yaml")) as f:
        tiles = yaml.safe_load(f)
    with open(os.path.join(examples, "assemble-job.yaml")) as f:
        assemble = yaml.safe_load(f)
    for job in (tiles, assemble):
        assert job["apiVersion"] == "batch/v1" and job["kind"] == "Job", job["metadata"]
    spec = tiles["spec"]
    assert spec["completionMode"] == "Indexed", spec
    c, mount = container(tiles)
    n = int(re.search(r"--tile \"\$JOB_COMPLETION_INDEX/(\d+)\"", c["args"][0]).group(1))
    assert spec["completions"] == n, f"completions {spec['completions']} but --tile K/{n}"

    # The shared volume: the scene at a small size, and its tiles/ folder.
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(os.path.join(work, "tiles"))
    with open(os.path.join(repo, "data", "scenes", "knot_in_box.json")) as f:
        scene = json.load(f)
    scene["camera"].update(width=40, height=30)
    scene["render"].update(photons=40, light_samples=8)
    with open(os.path.join(work, "scene.json"), "w") as f:
        json.dump(scene, f)
    env = dict(os.environ, PATH=os.path.dirname(sphocc) + os.pathsep + os.environ["PATH"],
               XDG_CACHE_HOME=os.path.join(work, "cache"))
    for k in range(n):
        run_pod(c, mount, work, dict(env, JOB_COMPLETION_INDEX=str(k)))
    c, mount = container(assemble)
    run_pod(c, mount, work, env)

    single = os.path.join(work, "single.exr")
    subprocess.run([sphocc, "-q", "render", os.path.join(work, "scene.json"), "-o", single],
                   env=env, check=True)
    with open(single, "rb") as a, open(os.path.join(work, "image.exr"), "rb") as b:
        if a.read() != b.read():
            raise SystemExit("k8s_jobs_test: the assembled image differs from the single render")
    with open(os.path.join(work, "image.stats.json")) as f:
        assert json.load(f)["tiles"] == n
    print(f"k8s_jobs_test: {n} indexed pods and the assemble Job match the single render")


if __name__ == "__main__":
    main()
