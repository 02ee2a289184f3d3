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
        prebuilt = os.environ.get("RIGSENSE_PREBUILT_PACKAGE_DIR")
        if prebuilt:
            self.copy_prebuilt(Path(prebuilt), out_dir)
            return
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

    @staticmethod
    def copy_prebuilt(package_dir, out_dir):
        """RIGSENSE_PREBUILT_PACKAGE_DIR=build/python/rigsense: package the extensions and models a
        CMake build of this tree made instead of compiling them again (scripts/test checks the
        install that way, after its Release build; the CMake configure pip would run is checked
        on its own by scripts/check-pip-install)."""
        extensions = sorted(package_dir.glob("_*.so"))
        if not extensions or not (package_dir / "models").is_dir():
            raise RuntimeError(f"RIGSENSE_PREBUILT_PACKAGE_DIR={package_dir}: no built extensions (_*.so) and "
                               "models/ there; build the tree first (scripts/build)")
        out_dir.mkdir(parents=True, exist_ok=True)
        for extension in extensions:
            shutil.copy2(extension, out_dir / extension.name)
        shutil.copytree(package_dir / "models", out_dir / "models", dirs_exist_ok=True)


setup(ext_modules=[CMakeExtension("rigsense._geometry")], cmdclass={"build_ext": CMakeBuild})
