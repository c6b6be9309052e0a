"""Shared fixtures of the Python tests (run by CTest: python/CMakeLists.txt sets PYTHONPATH to the
build tree's python/ and NADIR_BIN to the `nadir` binary of the same build).

No test may be skipped silently: a missing module or binary is an error, and a session in which
any test was skipped fails (pytest_sessionfinish below)."""

import json
import os
import subprocess
import sys

import pytest

import nadir  # noqa: F401  (an ImportError here fails the run: the module must be built)

SOURCE_DIR = os.environ.get("NADIR_SOURCE_DIR",
                            os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))


def _nadir_bin():
    path = os.environ.get("NADIR_BIN", os.path.join(SOURCE_DIR, "build", "bin", "nadir"))
    if not os.access(path, os.X_OK):
        raise RuntimeError(f"the nadir binary {path} is missing: build it, or set NADIR_BIN")
    return path


@pytest.fixture(scope="session")
def nadir_bin():
    return _nadir_bin()


class Cli:
    """Runs the `nadir` binary and returns (exit code, stdout, stderr)."""

    def __init__(self, path):
        self.path = path

    def run(self, *args, check=True):
        p = subprocess.run([self.path, *map(str, args)], capture_output=True, text=True,
                           timeout=600)
        if check and p.returncode != 0:
            raise AssertionError(f"nadir {' '.join(map(str, args))} exited {p.returncode}:\n"
                                 f"{p.stderr}")
        return p.returncode, p.stdout, p.stderr

    def json(self, *args, tmp_path):
        out = tmp_path / f"cli-{abs(hash(args))}.json"
        self.run(*args, "--json", out)
        return json.loads(out.read_text())

    def error(self, *args):
        """The message of a failing command and its kind: (stderr after 'nadir: error: ', 'error')
        for bad input (exit 1), (stderr after 'nadir: usage error: ', 'usage') for a bad flag value
        (exit 2), whose message starts with the flag's or command's name."""
        code, _, err = self.run(*args, check=False)
        assert code != 0, f"nadir {' '.join(map(str, args))} succeeded"
        for prefix, kind in (("nadir: error: ", "error"), ("nadir: usage error: ", "usage")):
            if prefix in err:
                return err[err.index(prefix) + len(prefix):].rstrip("\n"), kind
        raise AssertionError(f"no 'nadir: error: ' or 'nadir: usage error: ' line in: {err}")


@pytest.fixture(scope="session")
def cli(nadir_bin):
    return Cli(nadir_bin)


def without_timing(record):
    """A bisect/simulate JSON record without what legitimately differs between two runs."""
    record = dict(record)
    record.pop("wall_seconds", None)
    return record


@pytest.fixture
def python_exe():
    return sys.executable


_skipped = []


def pytest_runtest_logreport(report):
    if report.skipped:
        _skipped.append(report.nodeid)


def pytest_sessionfinish(session, exitstatus):
    if _skipped and session.exitstatus == 0:
        print(f"\nFAILED: {len(_skipped)} test(s) skipped (none may be): {', '.join(_skipped)}")
        session.exitstatus = 1
