"""Shared fixtures of the Python tests: the repository, the gearvib program beside the module,
and a runner that returns what the program printed."""
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENES = sorted((ROOT / "scenes").glob("*.toml"))


def pytest_configure(config):
    config.addinivalue_line("markers", "heavy: FE runs of the n = 2 and n = 3 examples (minutes)")


@pytest.fixture(scope="session")
def program():
    """The gearvib program of the same build (GEARVIB_EXECUTABLE, set by ctest)."""
    path = os.environ.get("GEARVIB_EXECUTABLE")
    if not path or not os.path.exists(path):
        pytest.skip("GEARVIB_EXECUTABLE does not name the gearvib program")
    return path


@pytest.fixture
def run(program):
    """run(*args) -> (exit status, stdout, stderr) of the gearvib program."""
    def call(*args):
        r = subprocess.run([program, *map(str, args)], capture_output=True, text=True, timeout=900)
        return r.returncode, r.stdout, r.stderr
    return call
