"""Builds the ogskel package: the _ogskel extension with CMake (the project's
own build, only the core, formats and option table), and the gRPC stubs of
proto/ogskel/v1/skeletonizer.proto (gen_stubs.py). Run by pip:
`pip install --no-build-isolation ./python` from the repository's root."""
import os
import pathlib
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent  # the repository: CMakeLists.txt, core/, client/, proto/


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    """The `_ogskel` target of the top-level CMake project, without the
    service, tests or benchmarks, into where setuptools wants the module."""

    def build_extension(self, ext):
        out = pathlib.Path(self.get_ext_fullpath(ext.name)).resolve().parent
        build = pathlib.Path(self.build_temp).resolve() / "cmake"
        generator = ["-G", "Ninja"] if shutil.which("ninja") else []
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), *generator,
                        "-DCMAKE_BUILD_TYPE=Release", "-DOGSKEL_BUILD_SERVICE=OFF",
                        "-DOGSKEL_BUILD_TESTS=OFF", "-DOGSKEL_BUILD_BENCH=OFF",
                        "-DOGSKEL_BUILD_PYTHON=ON", "-DOGSKEL_PYTHON_EXTENSION_ONLY=ON",
                        "-DPython3_EXECUTABLE=" + sys.executable,
                        "-DOGSKEL_PYTHON_OUTPUT_DIR=" + str(out)], check=True)
        jobs = os.environ.get("OGSKEL_JOBS", str(os.cpu_count() or 1))
        subprocess.run(["cmake", "--build", str(build), "--target", "_ogskel", "-j", jobs],
                       check=True)


class BuildPyWithStubs(build_py):
    """The package's sources, plus ogskel/v1 generated from the proto."""

    def run(self):
        super().run()
        sys.path.insert(0, str(HERE))
        import gen_stubs
        gen_stubs.generate(str(ROOT / "proto"), str(pathlib.Path(self.build_lib).resolve()))


setup(ext_modules=[CMakeExtension("ogskel._ogskel")],
      cmdclass={"build_ext": CMakeBuild, "build_py": BuildPyWithStubs},
      package_dir={"": "."})
