# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
"""The Python module: the CLI's results for the same inputs, the occluder test against a plain
numpy cone test, and bad arguments turned into TypeError or ValueError."""

import json
import os
import subprocess

import numpy as np
import pytest

import sphocc

SOURCE = os.environ.get("SPHOCC_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
SPHOCC = os.environ.get("SPHOCC_BIN", "sphocc")
ROCK = os.path.join(SOURCE, "data", "meshes", "rock.obj")
KNOT_SCENE = os.path.join(SOURCE, "data", "scenes", "knot_in_box.json")


def run_cli(*args, env=None):
    subprocess.run([SPHOCC, "--quiet", *map(str, args)], check=True, env=env)


@pytest.fixture
def cache_env(tmp_path, monkeypatch):
    """A fresh sphere cache for the module and the CLI alike (never the source tree's)."""
    monkeypatch.setenv("SPHOCC_CACHE_DIR", str(tmp_path / "cache"))
    return dict(os.environ)


# --- load_mesh, spheres, gssa: the CLI's results -----------------------------------------------

def test_load_mesh_dtypes_and_shapes():
    v, t = sphocc.load_mesh(ROCK)
    assert v.dtype == np.float32 and v.ndim == 2 and v.shape[1] == 3
    assert t.dtype == np.int32 and t.ndim == 2 and t.shape[1] == 3
    assert t.min() >= 0 and t.max() < len(v)
    assert len(t) == 80


def test_spheres_equal_the_cli(tmp_path):
    run_cli("spheres", ROCK, "-n", "40,10,3", "-o", tmp_path / "rock.json", "--seed", 7)
    v, t = sphocc.load_mesh(ROCK)
    sets = sphocc.spheres(v, t, [40, 10, 3], seed=7, threads=2)
    assert sorted(sets) == [3, 10, 40]
    for n, got in sets.items():
        with open(tmp_path / f"rock.{n}.json") as f:
            want = np.array(json.load(f)["spheres"], dtype=np.float32)
        assert got.dtype == np.float32 and got.shape == want.shape
        assert np.array_equal(got, want), n


def test_spheres_independent_of_threads_and_layout():
    v, t = sphocc.load_mesh(ROCK)
    a = sphocc.spheres(v, t, 10, seed=3, threads=1)[10]
    # float64 lists, and strided views into a larger array, give the same spheres.
    wide = np.zeros((len(v), 5), np.float32)
    wide[:, 1:4] = v
    b = sphocc.spheres(wide[:, 1:4], t.astype(np.int64).tolist(), (10,), seed=3, threads=0)[10]
    assert np.array_equal(a, b)
    c = sphocc.spheres(v, t, 10, seed=4)[10]
    assert not np.array_equal(a, c)


def test_gssa_equals_the_cli(tmp_path):
    run_cli("spheres", ROCK, "-n", "20", "-o", tmp_path / "rock.json")
    out = subprocess.run([SPHOCC, "gssa", ROCK, tmp_path / "rock.json", "--lines", "20000",
                          "--seed", "5", "--json"], check=True, capture_output=True, text=True)
    want = json.loads(out.stdout)
    v, t = sphocc.load_mesh(ROCK)
    with open(tmp_path / "rock.json") as f:
        s = np.array(json.load(f)["spheres"], dtype=np.float32)
    got = sphocc.gssa(v, t, s, lines=20000, seed=5)
    assert set(got) == {"ratio", "jaccard", "p_mesh", "p_spheres"}
    for key in ("ratio", "jaccard", "p_mesh", "p_spheres"):
        assert got[key] == want[key], key
    assert 0.5 < got["ratio"] < 1.5 and 0.5 < got["jaccard"] <= 1


# --- render: the CLI's image ---------------------------------------------------------------------

def test_render_equals_the_cli(tmp_path, cache_env):
    opts = ["--width", 24, "--height", 20, "--photons", 40, "--light-samples", 8, "--seed", 3]
    run_cli("render", KNOT_SCENE, "-o", tmp_path / "cli.exr", *opts, "--visibility", "spheres",
            "--spheres", 20, env=cache_env)
    kw = dict(width=24, height=20, photons=40, light_samples=8, seed=3, visibility="spheres",
              spheres=20)
    image = sphocc.render(KNOT_SCENE, output=tmp_path / "py.exr", threads=2, **kw)
    assert image.dtype == np.float32 and image.shape == (20, 24, 3)
    assert np.isfinite(image).all() and image.mean() > 0
    with open(tmp_path / "cli.exr", "rb") as a, open(tmp_path / "py.exr", "rb") as b:
        assert a.read() == b.read()
    # The same scene as a dict (builtin shapes only: no path to resolve) gives the same image.
    with open(KNOT_SCENE) as f:
        scene = json.load(f)
    assert np.array_equal(sphocc.render(scene, threads=1, **kw), image)
    # A lone width: the other side follows the camera's aspect ratio (64 x 48 here), as in the
    # CLI.
    scene["camera"].update(width=64, height=48)
    with open(tmp_path / "wide.json", "w") as f:
        json.dump(scene, f)
    run_cli("render", tmp_path / "wide.json", "-o", tmp_path / "cli1.exr", "--width", 40,
            *opts[4:], "--visibility", "spheres", "--spheres", 20, env=cache_env)
    del kw["height"]
    kw["width"] = 40
    lone = sphocc.render(scene, output=tmp_path / "py1.exr", threads=2, **kw)
    assert lone.shape == (30, 40, 3)
    with open(tmp_path / "cli1.exr", "rb") as a, open(tmp_path / "py1.exr", "rb") as b:
        assert a.read() == b.read()


def test_render_errors():
    with pytest.raises(ValueError):
        sphocc.render(KNOT_SCENE, visibility="fast")
    with pytest.raises(ValueError):
        sphocc.render(KNOT_SCENE, width=0)
    with pytest.raises(ValueError):
        sphocc.render({"format": "sphocc-scene", "objects": 3})
    with pytest.raises(ValueError):
        sphocc.render(os.path.join(SOURCE, "no-such-scene.json"))
    with pytest.raises(TypeError):
        sphocc.render(42)


# --- occluded: a plain numpy cone test -------------------------------------------------------------

def cone_test(spheres, points, lights, normals=None):
    """Blocked when the light lies in the cone from the point around the sphere and at least as
    far as the centre (from a point inside a sphere: every light at least as far as the centre);
    a sphere wholly behind the point's tangent plane is skipped. In float64, with a margin: the
    second array marks the answers too close to a boundary for float32 to settle."""
    s = spheres.astype(np.float64)
    x = points.astype(np.float64)[:, None, None, :]   # P 1 1 3
    y = lights.astype(np.float64)[None, :, None, :]   # 1 L 1 3
    c, r = s[None, None, :, :3], s[None, None, :, 3]   # 1 1 S 3, 1 1 S
    d, w = c - x, y - x
    t, z = np.linalg.norm(d, axis=-1), np.linalg.norm(w, axis=-1)
    inside = t * t <= r * r
    with np.errstate(invalid="ignore", divide="ignore"):
        cos_delta = np.sum(d * w, axis=-1) / (t * z)
        cos_gamma = np.sqrt(np.clip(1 - (r * r) / (t * t), 0, None))
    in_cone = inside | (cos_delta >= cos_gamma)
    far = z >= t
    hit = in_cone & far & (r > 0) & (z > 0)
    scale = np.maximum(t, z) + 1e-30
    unsure = (~inside & (np.abs(cos_delta - cos_gamma) < 2e-5)) | (np.abs(z - t) < 2e-5 * scale) \
        | (np.abs(t - r) < 2e-5 * scale)
    if normals is not None:
        n = normals.astype(np.float64)[:, None, None, :]
        nd = np.sum(n * d, axis=-1)
        hit &= ~(nd < -r)
        unsure |= np.abs(nd + r) < 2e-5 * scale
    blocked = hit.any(axis=-1)
    # An answer is unsure when a sphere it depends on is: no sure hit and some unsure sphere.
    sure_hit = (hit & ~unsure).any(axis=-1)
    return blocked, ~sure_hit & unsure.any(axis=-1)


def check_against_cone_test(spheres, points, lights, normals=None, max_unsure=0.03):
    got = sphocc.occluded(spheres, points, lights, normals=normals)
    assert got.dtype == np.bool_ and got.shape == (len(points), len(lights))
    want, unsure = cone_test(spheres, points, lights, normals)
    assert unsure.mean() <= max_unsure
    assert np.array_equal(got[~unsure], want[~unsure])
    return got


@pytest.mark.parametrize("n_spheres", [1, 7, 60, 300])
def test_occluded_random(n_spheres):
    rng = np.random.default_rng(n_spheres)
    spheres = np.concatenate([rng.uniform(-2, 2, (n_spheres, 3)),
                              rng.uniform(0.05, 0.6, (n_spheres, 1))], axis=1).astype(np.float32)
    points = rng.uniform(-3, 3, (150, 3)).astype(np.float32)
    lights = rng.uniform(-3, 3, (70, 3)).astype(np.float32)
    got = check_against_cone_test(spheres, points, lights)
    assert 0 < got.mean() < 1 or n_spheres == 1
    normals = rng.normal(size=(150, 3))
    normals = (normals / np.linalg.norm(normals, axis=1, keepdims=True)).astype(np.float32)
    check_against_cone_test(spheres, points, lights, normals)
    # Thread counts and layouts give the same answers.
    for threads in (1, 3):
        assert np.array_equal(sphocc.occluded(spheres, points, lights, threads=threads), got)
    assert np.array_equal(sphocc.occluded(spheres.tolist(), points.astype(np.float64),
                                          np.asfortranarray(lights)), got)


def test_occluded_constructed():
    sphere = np.array([[0, 0, 0, 1]], np.float32)
    x = np.array([[0, 0, -5]], np.float32)
    gamma = np.arcsin(1 / 5)  # the cone's half angle seen from x

    def at(angle, dist):  # a light at `angle` off the axis from x, `dist` from x
        return [0, dist * np.sin(angle), -5 + dist * np.cos(angle)]

    lights = np.array([
        [0, 0, 5],                 # straight behind the sphere: blocked
        at(gamma * 0.99, 10),      # just inside the cone, behind: blocked
        at(gamma * 1.01, 10),      # just outside its cone: free
        [0, 0, -2],                # in the cone, in front of the centre: free
        [0, 0, -0.5],              # inside the sphere, in front of the centre: free
        [0, 0, 0.5],               # inside the sphere, beyond the centre: blocked
        [0, 0, -5],                # the point itself: free
    ], np.float32)
    want = [True, True, False, False, False, True, False]
    got = sphocc.occluded(sphere, x, lights)
    assert got[0].tolist() == want
    assert check_against_cone_test(sphere, x, lights[:-1])[0].tolist() == want[:-1]
    # A point inside the sphere: every light at least as far as the centre is blocked.
    inner = np.array([[0, 0, 0.2]], np.float32)
    lights = np.array([[0, 0, 5], [0, 0, -5], [3, 0, 0], [0, 0, 0.1], [0, 0.05, 0.2]], np.float32)
    assert sphocc.occluded(sphere, inner, lights)[0].tolist() == [True, True, True, False, False]
    check_against_cone_test(sphere, inner, lights)
    # The tangent plane: a normal facing away from the sphere skips it; a zero normal does not.
    assert sphocc.occluded(sphere, x, [[0, 0, 5]], normals=[[0, 0, -1]])[0, 0] == False  # noqa
    assert sphocc.occluded(sphere, x, [[0, 0, 5]], normals=[[0, 0, 1]])[0, 0] == True  # noqa
    assert sphocc.occluded(sphere, x, [[0, 0, 5]], normals=[[0, 0, 0]])[0, 0] == True  # noqa
    # A sphere of radius 0 blocks nothing.
    assert not sphocc.occluded([[0, 0, 0, 0]], x, [[0, 0, 5]]).any()


def test_occluded_uses_the_spheres_of_spheres():
    v, t = sphocc.load_mesh(ROCK)
    s = sphocc.spheres(v, t, 10)[10]
    centre = v.mean(axis=0)
    lo, hi = v.min(axis=0), v.max(axis=0)
    out = centre + 2 * (hi - lo)
    blocked = sphocc.occluded(s, [out], [2 * centre - out])
    assert blocked.shape == (1, 1) and blocked[0, 0]
    check_against_cone_test(s, np.array([out], np.float32),
                            np.random.default_rng(1).uniform(lo - 1, hi + 1, (100, 3)))


# --- bad arguments -----------------------------------------------------------------------------

GOOD_S = np.array([[0, 0, 0, 1]], np.float32)
GOOD_P = np.zeros((2, 3), np.float32)


@pytest.mark.parametrize("spheres, points, lights, error", [
    (np.zeros((2, 3), np.float32), GOOD_P, GOOD_P, ValueError),        # spheres: 3 columns
    (GOOD_S, np.zeros((2, 4), np.float32), GOOD_P, ValueError),        # points: 4 columns
    (GOOD_S, GOOD_P, np.zeros(3, np.float32), ValueError),             # lights: 1-d
    (GOOD_S, GOOD_P, np.zeros((2, 3, 1), np.float32), ValueError),     # lights: 3-d
    (np.zeros((0, 4), np.float32), GOOD_P, GOOD_P, ValueError),        # empty
    (GOOD_S, np.zeros((0, 3), np.float32), GOOD_P, ValueError),        # empty
    (GOOD_S, GOOD_P, [], ValueError),                                  # empty
    (GOOD_S, [[0, 0, np.nan]], GOOD_P, ValueError),                    # NaN
    (GOOD_S, GOOD_P, [[np.inf, 0, 0]], ValueError),                    # inf
    ([[0, 0, 0, np.nan]], GOOD_P, GOOD_P, ValueError),                 # NaN radius
    ([[0, 0, 0, -1]], GOOD_P, GOOD_P, ValueError),                     # negative radius
    (GOOD_S, np.array([["a", "b", "c"]]), GOOD_P, TypeError),          # strings
    (GOOD_S, GOOD_P, np.zeros((2, 3), np.complex64), TypeError),       # complex
    (GOOD_S, GOOD_P, np.zeros((2, 3), bool), TypeError),               # bool
    (GOOD_S, None, GOOD_P, TypeError),                                 # None
    (GOOD_S, GOOD_P, [[1, 2, 3], [1, 2]], ValueError),                 # ragged
])
def test_occluded_bad_arrays(spheres, points, lights, error):
    with pytest.raises(error):
        sphocc.occluded(spheres, points, lights)


def test_occluded_bad_options():
    with pytest.raises(ValueError):
        sphocc.occluded(GOOD_S, GOOD_P, GOOD_P, normals=np.zeros((3, 3), np.float32))
    with pytest.raises(ValueError):
        sphocc.occluded(GOOD_S, GOOD_P, GOOD_P, threads=-1)


def test_non_contiguous_arrays_are_read_right():
    rng = np.random.default_rng(5)
    spheres = np.concatenate([rng.uniform(-1, 1, (20, 3)), rng.uniform(0.1, 0.4, (20, 1))],
                             axis=1).astype(np.float32)
    points = rng.uniform(-2, 2, (30, 3)).astype(np.float32)
    lights = rng.uniform(-2, 2, (40, 3)).astype(np.float32)
    want = sphocc.occluded(spheres, points, lights)
    big = np.zeros((60, 7), np.float32)
    big[::2, 2:5] = points
    strided = big[::2, 2:5]                       # rows at a stride: read in place
    assert not strided.flags.c_contiguous
    fortran = np.asfortranarray(lights)           # columns contiguous: copied
    reversed_ = spheres[::-1][::-1]               # a view with negative-stride history
    backwards = points[::-1]                      # negative stride
    assert np.array_equal(sphocc.occluded(reversed_, strided, fortran), want)
    assert np.array_equal(sphocc.occluded(spheres, backwards, lights), want[::-1])
    every_other = np.repeat(lights, 2, axis=0)[::2]
    assert np.array_equal(sphocc.occluded(spheres, points, every_other), want)
    broadcast = np.broadcast_to(points[:1], (5, 3))   # stride 0
    assert np.array_equal(sphocc.occluded(spheres, broadcast, lights),
                          np.repeat(want[:1], 5, axis=0))


def test_mesh_arguments_checked():
    v, t = sphocc.load_mesh(ROCK)
    with pytest.raises(ValueError):
        sphocc.spheres(v, t, 0)
    with pytest.raises(ValueError):
        sphocc.spheres(v, t, [])
    with pytest.raises(TypeError):
        sphocc.spheres(v, t, [2.5])
    with pytest.raises(TypeError):
        sphocc.spheres(v, t.astype(np.float32), 10)           # float indices
    with pytest.raises(ValueError):
        sphocc.spheres(v, t - 1, 10)                           # negative index
    with pytest.raises(ValueError):
        sphocc.spheres(v, t + len(v), 10)                      # index out of range
    bad = v.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError):
        sphocc.spheres(bad, t, 10)
    with pytest.raises(ValueError):
        sphocc.spheres(v[:0], t, 10)
    with pytest.raises(ValueError):
        sphocc.spheres(v, t[:, :2], 10)
    with pytest.raises(ValueError):
        sphocc.gssa(v, t, GOOD_S, lines=0)
    with pytest.raises(ValueError):
        sphocc.gssa(v, t, np.zeros((1, 3), np.float32))
    with pytest.raises(ValueError):
        sphocc.load_mesh(os.path.join(SOURCE, "no-such-mesh.obj"))


def test_warnings_reach_python():
    v, t = sphocc.load_mesh(ROCK)
    with pytest.warns(RuntimeWarning, match="fewer than"):
        sets = sphocc.spheres(v, t, 100000)
    assert len(sets[100000]) < 100000
