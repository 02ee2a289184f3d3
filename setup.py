"""Builds the rigsense extension modules (rigsense._<module>) with CMake (the project's own build), for `pip install .`.

Offline: `python3 -m venv --system-site-packages v && v/bin/pip install --no-build-isolation .`
The system packages (scripts/setup) provide CMake, the C++ libraries, pybind11 and numpy.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        out_dir = Path(self.get_ext_fullpath(ext.name)).resolve().parent
        build_dir = Path(self.build_temp).resolve() / "cmake"
        build_dir.mkdir(parents=True, exist_ok=True)
        configure = [
            "cmake", "-S", str(ROOT), "-B", str(build_dir),
            "-DCMAKE_BUILD_TYPE=Release",
            "-DRIGSENSE_BUILD_TESTS=OFF", "-DRIGSENSE_BUILD_BENCHMARKS=OFF", "-DRIGSENSE_BUILD_APPS=OFF",
            "-DRIGSENSE_BUILD_PYTHON=ON",
            f"-DRIGSENSE_PYTHON={sys.executable}",
            f"-DRIGSENSE_PYTHON_OUTPUT_DIR={out_dir}",
        ]
        # Ninja, when installed, keeps every core busy across the module libraries' boundaries.
        new_build_dir = not (build_dir / "CMakeCache.txt").exists()
        if shutil.which("ninja") and not os.environ.get("CMAKE_GENERATOR") and new_build_dir:
            configure += ["-G", "Ninja"]
        subprocess.check_call(configure)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", "2")
        subprocess.check_call(["cmake", "--build", str(build_dir), "--target", "rigsense_python", "-j", jobs])


setup(ext_modules=[CMakeExtension("rigsense._geometry")], cmdclass={"build_ext": CMakeBuild})
