"""Provenance of a result: the commit, and for a dirty checkout which files differed."""

import subprocess

from analysis.core.provenance import git_changed_files, git_commit


def _git(repo, *args):
    subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True)


def test_a_dirty_checkout_records_its_changed_files(tmp_path):
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "config", "user.email", "t@example.org")
    _git(tmp_path, "config", "user.name", "t")
    for name in ("a.py", "b.py", "c.lmp"):
        (tmp_path / name).write_text("x\n")
    _git(tmp_path, "add", ".")
    _git(tmp_path, "commit", "-q", "-m", "c")
    head = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=tmp_path, capture_output=True, text=True, check=True
    ).stdout.strip()
    assert git_commit(tmp_path) == head and git_changed_files(tmp_path) == []
    (tmp_path / "c.lmp").write_text("y\n")
    (tmp_path / "a.py").write_text("y\n")
    (tmp_path / "new.txt").write_text("untracked files are not the commit's\n")
    assert git_commit(tmp_path) == head + "-dirty"
    assert git_changed_files(tmp_path) == ["a.py", "c.lmp"]
    _git(tmp_path, "mv", "b.py", "d.py")
    assert git_changed_files(tmp_path) == ["a.py", "c.lmp", "d.py"]


def test_a_change_of_the_committed_results_alone_is_not_dirty(tmp_path):
    """Re-made results waiting to be committed are not a change of the code that makes them
    (they are still listed)."""
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "config", "user.email", "t@example.org")
    _git(tmp_path, "config", "user.name", "t")
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "table1.csv").write_text("x\n")
    (tmp_path / "a.py").write_text("x\n")
    _git(tmp_path, "add", ".")
    _git(tmp_path, "commit", "-q", "-m", "c")
    head = subprocess.run(
        ["git", "rev-parse", "HEAD"], cwd=tmp_path, capture_output=True, text=True, check=True
    ).stdout.strip()
    (tmp_path / "results" / "table1.csv").write_text("y\n")
    assert git_commit(tmp_path) == head
    assert git_changed_files(tmp_path) == ["results/table1.csv"]
    (tmp_path / "a.py").write_text("y\n")
    assert git_commit(tmp_path) == head + "-dirty"


def test_outside_git_nothing_is_claimed(tmp_path):
    assert git_commit(tmp_path) == "unknown" and git_changed_files(tmp_path) == []
