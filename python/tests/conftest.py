"""Shared set-up of the Python binding tests (run by ctest as Python.Bindings and Python.BindingsWithFixtures).

ctest sets PYTHONPATH to the module's build folder, ARTVS_CLI to the built `artvs` program, ARTVS_SHARED_DIR to
the shared/ folder and ARTVS_SOURCE_DIR to the repository. Run by hand from the repository, the defaults are
build/python, build/bin/artvs and ../shared:

    PYTHONPATH=build/python /usr/bin/python3 -m pytest -q python/tests

Tests that read shared/ (the ViT fixtures) are marked `shared`: they skip with a message where it is absent, and
fail instead when CI=true, so that CI never passes by skipping.
"""
import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

SOURCE_DIR = Path(os.environ.get("ARTVS_SOURCE_DIR", Path(__file__).resolve().parents[2]))
BUILD_DIR = SOURCE_DIR / "build"
if importlib.util.find_spec("artvs") is None:
    sys.path.insert(0, str(BUILD_DIR / "python"))  # by hand, without PYTHONPATH: the build tree's module

CLI = Path(os.environ.get("ARTVS_CLI", BUILD_DIR / "bin" / "artvs"))
SHARED_DIR = Path(os.environ.get("ARTVS_SHARED_DIR", SOURCE_DIR.parent / "shared"))


def pytest_configure(config):
    config.addinivalue_line("markers", "shared: reads the shared/ folder (ViT fixtures); skips without it")


def require_shared(rel):
    """The path of `rel` under shared/; skips the test where it is missing (fails under CI=true)."""
    path = SHARED_DIR / rel
    if not path.exists():
        if os.environ.get("CI") == "true":
            pytest.fail(f"shared file missing under CI=true: {path}")
        pytest.skip(f"shared/ not present ({path}): skipping; CI=true makes this a failure")
    return path


def run_cli(*args, cwd=None):
    """Runs the built `artvs` program; returns its standard output (fails the test with its stderr otherwise)."""
    if not CLI.exists():
        pytest.fail(f"the artvs program is not built: {CLI}")
    env = dict(os.environ, OMP_WAIT_POLICY="PASSIVE")
    done = subprocess.run([str(CLI), *map(str, args)], cwd=cwd, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        pytest.fail(f"artvs {' '.join(map(str, args))} failed ({done.returncode}):\n{done.stderr}")
    return done.stdout


@pytest.fixture(scope="session")
def artvs_module():
    import artvs

    return artvs


@pytest.fixture(scope="session")
def renderer(artvs_module):
    """The default scene (Solvay poster) seen by the simulation camera."""
    return artvs_module.Renderer()


@pytest.fixture(scope="session")
def desired_frame(artvs_module, renderer):
    return renderer.render(artvs_module.desired_pose())


@pytest.fixture(scope="session")
def builtin(artvs_module):
    return artvs_module.open_backbone("builtin")
