"""Architecture and packaging: the import contract, and the shipped profiles in a real install."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_numeric_core_does_not_import_the_edge():
    # design.md: enforced with an import-linter contract (pyproject.toml [tool.importlinter])
    exe = Path(sys.executable).with_name("lint-imports")
    if not exe.exists():
        exe = shutil.which("lint-imports")
    assert exe, "import-linter is a test dependency (pip install '.[test]')"
    out = subprocess.run([str(exe)], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "0 broken" in out.stdout


@pytest.mark.slow
def test_non_editable_install_finds_the_shipped_profiles(tmp_path):
    """Install the package (not editable) into an empty target and load every standard from it."""
    target = tmp_path / "site"
    # a regular (non-editable) install of the source tree into an empty target directory
    inst = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target), str(ROOT)],
        capture_output=True, text=True,
    )
    assert inst.returncode == 0, inst.stderr
    code = (
        "import wrprofile, sys; from wrprofile.standards import standard_profile, STANDARD_NAMES;"
        "assert wrprofile.__file__.startswith(sys.argv[1]), wrprofile.__file__;"
        "print(len([standard_profile(n) for n in STANDARD_NAMES]), standard_profile('S1002').n_points)"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(target)
    # from an unrelated directory, so the source tree is not on sys.path
    run = subprocess.run([sys.executable, "-c", code.replace("sys.argv[1]", repr(str(target)))],
                         cwd=tmp_path, capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    n, points = run.stdout.split()
    assert int(n) == 7 and int(points) > 1000
