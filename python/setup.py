"""The Python package, built by geobound's own CMake build (pyproject.toml says how to
call it): the extension target geobound_python of the repository around this folder,
configured without tests, benches, examples or MPI, for the interpreter that runs this
build, and copied beside the package's Python files. Offline: nothing is fetched."""
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
# the build's files outside the source tree, which pip builds in; one folder a source
# tree (CMake's cache knows its sources) and a user
TREE = hashlib.sha256(ROOT.encode()).hexdigest()[:12]
WORK = os.path.join(tempfile.gettempdir(), f"geobound-python-build-{os.getuid()}-{TREE}")


class BuildWithCMake(build_py):
    """build_py, then the extension from CMake into the package's build folder."""

    def run(self):
        super().run()
        work = os.path.join(os.path.abspath(os.path.dirname(self.build_lib)), "geobound-cmake")
        configure = ["cmake", "-S", ROOT, "-B", work, "-DCMAKE_BUILD_TYPE=Release",
                     "-DGEOB_BUILD_TESTS=OFF", "-DGEOB_BUILD_BENCH=OFF",
                     "-DGEOB_BUILD_EXAMPLES=OFF", "-DGEOB_MPI=OFF", "-DGEOB_BUILD_PYTHON=ON",
                     f"-DPython3_EXECUTABLE={sys.executable}"]
        jobs = str(os.cpu_count() or 2)
        subprocess.check_call(configure)
        subprocess.check_call(["cmake", "--build", work, "--target", "geobound_python",
                               "-j", jobs])
        built = os.path.join(work, "python", "geobound")
        target = os.path.join(self.build_lib, "geobound")
        os.makedirs(target, exist_ok=True)
        for name in os.listdir(built):
            if name.endswith(".so"):
                shutil.copy2(os.path.join(built, name), target)


class BinaryDistribution(Distribution):
    """A wheel for this platform: the package holds a compiled extension."""

    def has_ext_modules(self):
        return True


setup(packages=["geobound"], package_dir={"geobound": "geobound"},
      package_data={"geobound": ["*.pyi", "py.typed"]},
      cmdclass={"build_py": BuildWithCMake}, distclass=BinaryDistribution,
      options={"build": {"build_base": os.path.join(WORK, "build")},
               "egg_info": {"egg_base": WORK}})
