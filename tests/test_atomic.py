"""Atomic writes keep the target intact on failure and give ordinary permissions."""

import os

import pytest

from wrprofile._atomic import atomic_write_text


def test_atomic_write_permissions_and_content(tmp_path):
    p = tmp_path / "out.csv"
    atomic_write_text(p, "a,b\n")
    assert p.read_text() == "a,b\n"
    umask = os.umask(0)
    os.umask(umask)
    assert (p.stat().st_mode & 0o777) == (0o666 & ~umask)
    assert [f.name for f in tmp_path.iterdir()] == ["out.csv"]


def test_failed_write_leaves_old_file(tmp_path, monkeypatch):
    p = tmp_path / "out.csv"
    p.write_text("old")

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        atomic_write_text(p, "new")
    assert p.read_text() == "old"
    assert [f.name for f in tmp_path.iterdir()] == ["out.csv"]
