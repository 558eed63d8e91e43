"""A result's commit: ``+dirty`` for uncommitted changes to the package, not to the docs."""

import subprocess

from ris_torchrl import provenance


def test_commit_is_dirty_for_a_changed_package_file_only(tmp_path, monkeypatch):
    def git(*args):
        return subprocess.run(["git", "-C", str(tmp_path), *args], capture_output=True, text=True, check=True).stdout

    package, docs = tmp_path / "ris_torchrl", tmp_path / "docs"
    package.mkdir()
    docs.mkdir()
    (package / "env.py").write_text("A = 1\n")
    (docs / "results.md").write_text("17.81\n")
    git("init", "-q")
    git("add", ".")
    git("-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "first")
    head = git("rev-parse", "--short", "HEAD").strip()
    monkeypatch.setattr(provenance, "SOURCE", package)
    assert provenance.commit() == head
    (docs / "results.md").write_text("17.82\n")  # a page changed: the code is still the commit's
    assert provenance.commit() == head
    (package / "env.py").write_text("A = 2\n")
    assert provenance.commit() == head + "+dirty"
