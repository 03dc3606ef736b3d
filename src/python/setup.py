"""Builds the `ibvs` package: the compiled core `ibvs._core` with the repository's CMake build
(target ibvs_python, src/python/CMakeLists.txt; it links the project's static libraries) and the
pure-Python files of ibvs/. The CMake build directory is IBVS_BUILD_DIR, or build/ at the
repository's top level (the one scripts/bootstrap makes): an existing build is reused and only
brought up to date; a missing one is configured (Release) first, which takes minutes. setuptools'
own scratch files go under that build directory too, not into the source tree."""
import glob
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
BUILD_DIR = os.path.abspath(os.environ.get("IBVS_BUILD_DIR") or os.path.join(ROOT, "build"))
SCRATCH = os.path.join(BUILD_DIR, "python-package")  # setuptools' build/ and egg-info
os.makedirs(SCRATCH, exist_ok=True)


class CMakeBuild(build_ext):
    """build_ext that runs CMake for ibvs._core and copies the module it builds."""

    def build_extension(self, ext):
        """Configures BUILD_DIR when needed, builds ibvs_python, copies _core*.so."""
        if not os.path.exists(os.path.join(BUILD_DIR, "CMakeCache.txt")):
            subprocess.check_call(["cmake", "-S", ROOT, "-B", BUILD_DIR, "-DCMAKE_BUILD_TYPE=Release"])
        jobs = str(os.cpu_count() or 1)
        subprocess.check_call(["cmake", "--build", BUILD_DIR, "--target", "ibvs_python", "-j", jobs])
        built = glob.glob(os.path.join(BUILD_DIR, "python", "ibvs", "_core*.so"))
        if len(built) != 1:
            sys.exit(f"setup.py: expected one {BUILD_DIR}/python/ibvs/_core*.so, found {built}")
        target = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(built[0], target)


setup(
    packages=["ibvs"],
    package_dir={"ibvs": "ibvs"},
    package_data={"ibvs": ["*.pyi", "py.typed"]},
    ext_modules=[Extension("ibvs._core", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    options={"build": {"build_base": SCRATCH}, "egg_info": {"egg_base": SCRATCH}},
    zip_safe=False,
)
