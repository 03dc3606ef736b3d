"""`pip install` of src/python (the command of src/python/README.md) into a new virtual
environment that sees Debian's numpy (--system-site-packages), offline (--no-build-isolation
--no-index): the build reuses this CMake build (IBVS_BUILD_DIR), and `import ibvs` then works
from another directory without PYTHONPATH, the installed package is the one imported, the stubs
are installed, and a 0.1-s episode steps."""
import os
import subprocess
import sys

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
THESIS = os.path.join(ROOT, "scenarios", "thesis", "nmpc.yaml")

CHECK = f"""
import os, sys, ibvs
assert "PYTHONPATH" not in os.environ
print(os.path.dirname(ibvs.__file__))
assert os.path.exists(os.path.join(os.path.dirname(ibvs.__file__), "_core.pyi"))
env = ibvs.Env({THESIS!r}, ["duration_s=0.1", "camera.width=240", "camera.height=240",
                             "camera.pixel_size_m=1.63333e-5"])
obs, info = env.reset(seed=1)
assert env.observation_space.contains(obs)
terminated, steps = False, 0
while not terminated:
    obs, reward, terminated, truncated, info = env.step([0.0, 0.0, 0.0, 0.0])
    steps += 1
env.close()
print(steps, info["metrics"]["outcome"])
"""


def test_pip_install_into_a_venv_imports_without_pythonpath(tmp_path):
    venv = tmp_path / "venv"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["IBVS_BUILD_DIR"] = os.environ.get("IBVS_BUILD_DIR", os.path.join(ROOT, "build"))
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", str(venv)], check=True,
                   env=env)
    pip = subprocess.run([str(venv / "bin" / "pip"), "install", "--no-build-isolation", "--no-index",
                          os.path.join(ROOT, "src", "python")], env=env, capture_output=True, text=True)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = subprocess.run([str(venv / "bin" / "python"), "-c", CHECK], cwd=elsewhere, env=env,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    package_dir, result = out.stdout.strip().splitlines()[-2:]
    assert package_dir.startswith(str(venv)), package_dir
    assert result.split()[0] == "3"  # the whole 0.03-s periods in 0.1 s
    # nothing was written into the source tree
    assert not os.path.exists(os.path.join(ROOT, "src", "python", "build"))
    assert not [p for p in os.listdir(os.path.join(ROOT, "src", "python")) if p.endswith(".egg-info")]
