"""Provenance recorded beside every result: package versions and the git commit."""

from __future__ import annotations

import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

__all__ = ["provenance", "git_commit", "git_changed_files"]

PACKAGES = ("lammps", "MDAnalysis", "numpy", "scipy", "matplotlib", "mpich")


#: The committed results (what the code makes, not what makes it): a change there alone does
#: not make a checkout dirty.
RESULTS_FOLDER = "results/"


def git_commit(repo: Path | None = None) -> str:
    """HEAD commit of the project checkout, with '-dirty' if tracked files other than the
    committed results (RESULTS_FOLDER) changed."""
    repo = repo or Path(__file__).resolve().parents[2]
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    code = [f for f in git_changed_files(repo) if not f.startswith(RESULTS_FOLDER)]
    return head + ("-dirty" if code else "")


def git_changed_files(repo: Path | None = None) -> list[str]:
    """The tracked files that differ from HEAD in the checkout (what '-dirty' stands for),
    sorted; [] for a clean checkout or outside git."""
    repo = repo or Path(__file__).resolve().parents[2]
    try:
        out = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=repo,
            capture_output=True,
            text=True,
            check=True,
        ).stdout
    except (OSError, subprocess.CalledProcessError):
        return []
    # "XY path" or "XY old -> new" (a rename: the new path)
    return sorted(line[3:].split(" -> ")[-1] for line in out.splitlines() if line.strip())


def provenance() -> dict:
    """Versions of Python and of the packages the results depend on, and the git commit."""
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    commit = git_commit()
    out = {
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "packages": versions,
        "git_commit": commit,
    }
    changed = git_changed_files()
    if changed:  # which files a reader must know differed from the commit
        out["git_changed_files"] = changed
    return out
