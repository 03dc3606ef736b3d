"""The Python module `ibvs` (src/python/ibvs_module.cpp): import, step/reset determinism, the
image array against the --frames PNG, a Python controller driving the loop (the same trajectory
as the C++ plug-in of the same law), an in-process sweep against `ibvs batch`, and the errors of
bad input. Runs at 700 x 700 px or with ideal features and short durations."""
import csv
import json
import math
import os
import shutil
import subprocess

import matplotlib.image
import numpy as np
import pytest

import classical_ibvs  # scripts/examples
import ibvs

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
THESIS = os.path.join(ROOT, "scenarios", "thesis", "nmpc.yaml")
CAMERA_700 = ["camera.width=700", "camera.height=700", "camera.pixel_size_m=5.6e-6"]
WORK = os.environ.get("IBVS_WORK", "/tmp/ibvs_python_tests")
PY_LAW = classical_ibvs.register()


@pytest.fixture
def work(request):
    d = os.path.join(WORK, request.node.name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


def read_log(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_module_imports_with_its_version_and_plugins():
    assert ibvs.PLUGIN_ABI_VERSION == 1
    assert "classical_ibvs" in ibvs.controllers() and PY_LAW in ibvs.controllers()


def test_same_seed_same_observations():
    def episode(seed):
        env = ibvs.Env(THESIS, CAMERA_700 + ["duration_s=1", "imu.attitude_noise_std_rad=0.002"])
        obs, info = env.reset(seed=seed)
        assert info["seed"] == seed
        out = [(obs["features"].copy(), np.array(obs["image"]))]
        for k in range(15):
            obs, reward, terminated, truncated, info = env.step([0.05, 0.1 * math.sin(k), 0.0, 0.2])
            out.append((obs["features"].copy(), np.array(obs["image"]), obs["imu"]["euler_rpy_rad"],
                        obs["truth"]["position_N_m"], reward))
        env.close()
        return out

    a, b, c = episode(4), episode(4), episode(5)
    for x, y in zip(a, b):
        for u, v in zip(x, y):
            np.testing.assert_array_equal(u, v)
    # another seed changes the IMU noise, so the attitude the loop sees
    assert any(not np.array_equal(x[2], z[2]) for x, z in zip(a[1:], c[1:]))


def test_image_matches_the_frames_png(work):
    sets = CAMERA_700 + ["duration_s=0.3"]
    ibvs.run(THESIS, os.path.join(work, "run"), sets, frames=True)
    env = ibvs.Env(THESIS, sets, external=False)
    obs, _ = env.reset()
    images = [np.array(obs["image"])]
    while True:
        obs, _, terminated, _, _ = env.step(None)
        if terminated:
            break
        images.append(np.array(obs["image"]))
    frames = sorted(os.listdir(os.path.join(work, "run", "frames")))
    assert len(frames) == len(images) == 10
    for name, image in zip(frames, images):
        png = matplotlib.image.imread(os.path.join(work, "run", "frames", name))
        assert image.shape == (700, 700) and image.dtype == np.uint8
        np.testing.assert_array_equal(np.rint(png * 255).astype(np.uint8), image)
    assert not obs["image"].flags.writeable  # a view of the frame: np.copy to keep or change it


def test_stepping_the_scenario_controller_writes_the_run_outputs(work):
    sets = ["duration_s=1", "perception.mode=ideal"]
    ibvs.run(THESIS, os.path.join(work, "run"), sets)
    env = ibvs.Env(THESIS, sets, out_dir=os.path.join(work, "env"), external=False)
    env.reset()
    info = {}
    while "metrics" not in info:
        _, _, _, _, info = env.step(None)
    assert info["out_dir"].endswith("env")
    with open(os.path.join(work, "run", "log.csv")) as f, open(os.path.join(work, "env", "log.csv")) as g:
        assert f.read() == g.read()


def test_python_controller_flies_the_cpp_trajectory_and_converges(work):
    sets = CAMERA_700 + ["duration_s=12"]
    m_py = ibvs.run(THESIS, os.path.join(work, "py"), sets + ["controller.type=" + PY_LAW])
    m_cpp = ibvs.run(THESIS, os.path.join(work, "cpp"), sets + ["controller.type=classical_ibvs"])
    assert m_py["outcome"] == "converged" and m_py["frames_target_lost"] == 0
    a, b = read_log(os.path.join(work, "py", "log.csv")), read_log(os.path.join(work, "cpp", "log.csv"))
    assert len(a) == len(b) == 400
    for ra, rb in zip(a, b):
        for key in ("x", "y", "z", "roll", "pitch", "yaw", "f1_d", "f2_d", "f3_d", "psi_rate_d"):
            assert abs(float(ra[key]) - float(rb[key])) <= 1e-9, (ra["t"], key)
    assert m_py["convergence_time_s"] == m_cpp["convergence_time_s"]


def test_in_process_sweep_matches_ibvs_batch(work):
    sweep = os.path.join(work, "sweep.yaml")
    with open(sweep, "w") as f:
        f.write(f"name: py_sweep\nbase: {THESIS}\n"
                "set: {duration_s: 2, perception: {mode: ideal}}\n"
                "grid: {initial.position_ned: [[-1, -0.6, -3], [-0.5, 0.3, -2.5]]}\n")
    summary = ibvs.run_sweep(sweep, os.path.join(work, "py"))
    subprocess.run([os.environ["IBVS_IBVS"], "batch", sweep, "--out", os.path.join(work, "cli"),
                    "--jobs", "1"], check=True, capture_output=True)
    with open(summary) as f, open(os.path.join(work, "cli", "summary.csv")) as g:
        assert f.read() == g.read()


def test_bad_commands_raise_naming_the_field():
    env = ibvs.Env(THESIS, ["duration_s=1", "perception.mode=ideal"])
    env.reset()
    with pytest.raises(ValueError, match=r"command\[2\] \(f2_mps2\) is nan"):
        env.step([0.0, 0.0, float("nan"), 0.0])
    with pytest.raises(ValueError, match="expected a command of 4 numbers"):
        env.step([0.0, 0.0])
    with pytest.raises(ValueError, match="expected a command of 4 numbers"):
        env.step("fast")
    obs, *_ = env.step([0.0, 0.0, 0.0, 0.0])  # the Env is still usable
    assert np.isfinite(obs["features"]).all()
    own = ibvs.Env(THESIS, ["perception.mode=ideal"], external=False)
    own.reset()
    with pytest.raises(ValueError, match="external=False"):
        own.step([0, 0, 0, 0])
    with pytest.raises(RuntimeError, match="call reset"):
        ibvs.Env(THESIS, ["perception.mode=ideal"]).step([0, 0, 0, 0])


def test_bad_scenarios_and_controllers_raise_naming_the_key(work):
    with pytest.raises(ibvs.ScenarioError, match=r"key 'controller.nmpc.Np'"):
        ibvs.Env(THESIS, ["controller.nmpc.Np=0"])
    with pytest.raises(ibvs.ScenarioError, match=r"key 'controller.params.gian_per_s'.*gain_per_s"):
        ibvs.Env(THESIS, ["controller.type=" + PY_LAW, "controller.params.gian_per_s=1"])
    with pytest.raises(ibvs.PluginError, match="already registered"):
        ibvs.register_controller(PY_LAW, classical_ibvs.ClassicalIbvs)

    class Broken:
        def __init__(self, params, context):
            pass

        def compute(self, inp):
            return [0.0, 0.0, 0.0, float("inf")]

    if "py_broken" not in ibvs.controllers():
        ibvs.register_controller("py_broken", Broken)
    with pytest.raises(ValueError, match=r"controller 'py_broken' returned a bad command at t=0.000 s"
                                         r".*command\[3\] \(f3_mps2\)"):
        ibvs.run(THESIS, os.path.join(work, "broken"), ["controller.type=py_broken", "duration_s=1"])
    # the half-written run does not look complete: no metrics.json
    assert not os.path.exists(os.path.join(work, "broken", "metrics.json"))
