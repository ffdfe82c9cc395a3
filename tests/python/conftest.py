"""Shared fixtures of the Python module's tests (run by CTest: tests/CMakeLists.txt).

CTest gives DYNCHAN_EXE (the CLI), DYNCHAN_SOURCE_DIR and PYTHONPATH (the build tree's package);
the data sets come from $DYNCHAN_DATA, else ../shared/datasets beside the source tree.
"""

import json
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("DYNCHAN_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
DATA_SETS = ["eth_hotel", "eth_univ", "ucy_univ", "ucy_zara01", "ucy_zara02"]


@pytest.fixture(scope="session")
def data_dir():
    d = os.environ.get("DYNCHAN_DATA") or str(SOURCE_DIR / ".." / "shared" / "datasets")
    if not all((pathlib.Path(d) / name).is_dir() for name in DATA_SETS):
        pytest.fail(f"the ETH/UCY data sets are not in {d} (set DYNCHAN_DATA)")
    return d


@pytest.fixture(scope="session")
def examples():
    return sorted((SOURCE_DIR / "examples").glob("*.json"))


class Cli:
    """The dynchan executable, for comparisons: run() returns (exit code, stdout, stderr)."""

    def __init__(self, exe):
        self.exe = exe

    def run(self, *args, cwd=None):
        p = subprocess.run([self.exe, *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=300)
        return p.returncode, p.stdout, p.stderr

    def error(self, *args):
        """The message of a command that must fail with exit code 2 ("dynchan: error: MESSAGE")."""
        code, _, err = self.run(*args)
        assert code == 2, f"dynchan {' '.join(map(str, args))} exited {code}: {err}"
        prefix = "dynchan: error: "
        assert err.startswith(prefix) and err.count("\n") == 1, err
        return err[len(prefix):].rstrip("\n")

    def json(self, *args):
        code, out, err = self.run(*args)
        assert code == 0, err
        return json.loads(out)


@pytest.fixture(scope="session")
def cli():
    exe = os.environ.get("DYNCHAN_EXE")
    if not exe:
        pytest.fail("DYNCHAN_EXE is not set (CTest sets it to the built dynchan)")
    return Cli(exe)


def without_timing(doc):
    """A plan or results document without its wall-clock fields (the bench's without_timing rule)."""
    if isinstance(doc, dict):
        return {k: without_timing(v) for k, v in doc.items()
                if not (k.startswith("timing") or k.startswith("plan_time") or k.startswith("decide_time")
                        or k in ("wall_time_s", "rate_hz", "provenance"))}
    if isinstance(doc, list):
        return [without_timing(v) for v in doc]
    return doc
