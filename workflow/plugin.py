"""The project's LAMMPS plugin, pair_style disk/hooke: where it is built, and building it.

    python -m workflow.plugin path [--build DIR]   # the library's path in the build tree
    python -m workflow.plugin build --out FILE     # compile it (atomically: FILE.tmp, rename)

The source lives in ``inputs/pair_disk_hooke/``.  The library is named after a key of its
source files and of the LAMMPS version pinned in ``pyproject.toml``, so an edited source or a
new LAMMPS gives a new file (and a new campaign key) and never reuses a stale one.  It is
compiled against the headers the ``lammps`` wheel ships (``lammps/include/lammps``) and the
``mpi.h`` of the ``mpich`` wheel (the virtual environment's ``include/``), with the C++
compiler ``$CXX`` (default ``g++``, else ``c++``).  This module needs only the standard
library: Make asks it for the path before the virtual environment exists.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

__all__ = ["SOURCE_DIR", "PluginError", "plugin_key", "plugin_path", "build", "ensure_built", "lammps_version_string"]

ROOT = Path(__file__).resolve().parents[1]
SOURCE_DIR = ROOT / "inputs" / "pair_disk_hooke"
LIBRARY = "pair_disk_hooke"
#: The pair style the library registers (``pair_style disk/hooke k_n eta_n``).
STYLE = "disk/hooke"
FALLBACK = "PAIR=granular (LAMMPS' own pair_style granular, the same law, about 4x slower)"


class PluginError(RuntimeError):
    """The plugin cannot be built here; the message names the cause and the fallback."""


def source_files() -> list[Path]:
    return sorted(p for p in SOURCE_DIR.iterdir() if p.suffix in (".cpp", ".h"))


def _lammps_pin() -> str:
    """The ``lammps`` requirement of pyproject.toml (what the virtual environment installs)."""
    text = (ROOT / "pyproject.toml").read_text()
    match = re.search(r'"(lammps\b[^"]*)"', text)
    return match.group(1) if match else "lammps"


def plugin_key() -> str:
    """10 hex digits of the source files' contents and the pinned LAMMPS version."""
    digest = hashlib.md5(_lammps_pin().encode())
    for path in source_files():
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:10]


def plugin_path(build_dir=None) -> Path:
    """``<build>/plugins/pair_disk_hooke-<key>.so`` (default build folder: ``build/``)."""
    build_dir = Path(build_dir) if build_dir is not None else ROOT / "build"
    return build_dir / "plugins" / f"{LIBRARY}-{plugin_key()}.so"


def _lammps_package() -> Path:
    spec = importlib.util.find_spec("lammps")
    if spec is None or not spec.submodule_search_locations:
        raise PluginError(
            "the lammps Python package is not installed in this Python "
            f"({sys.executable}): run make venv; or use {FALLBACK}"
        )
    return Path(list(spec.submodule_search_locations)[0])


def lammps_version_string(lmp=None) -> str:
    """LAMMPS' version string (``22 Jul 2025``), which a plugin must carry to be loaded."""
    # the wheel's console script (it sets up the MPI library the bare executable needs)
    beside = Path(sys.executable).parent / "lmp"
    lmp = lmp or (str(beside) if beside.exists() else shutil.which("lmp") or "lmp")
    out = subprocess.run([lmp, "-h"], capture_output=True, text=True).stdout
    match = re.search(r"Simulator - (\d{1,2} \w{3} \d{4})", out)
    if not match:
        raise PluginError(f"cannot read the LAMMPS version from '{lmp} -h'; use {FALLBACK}")
    return match.group(1)


def _compiler() -> str:
    for name in filter(None, (os.environ.get("CXX"), "g++", "c++")):
        found = shutil.which(name)
        if found:
            return found
    raise PluginError(
        "no C++ compiler found ($CXX, g++ or c++) to build pair_style "
        f"{STYLE}: install one (e.g. the g++ package), or run with {FALLBACK}"
    )


def build(out) -> Path:
    """Compile the plugin to ``out`` (written as ``out.tmp``, renamed when complete)."""
    out = Path(out)
    compiler = _compiler()
    package = _lammps_package()
    includes = [package / "include" / "lammps", Path(sys.prefix) / "include"]
    for need, folder in (("pair.h", includes[0]), ("mpi.h", includes[1])):
        if not (folder / need).is_file():
            raise PluginError(
                f"{need} not found in {folder}: the lammps[mpi] wheel installs it (make venv); or use {FALLBACK}"
            )
    version = lammps_version_string()
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + f".{os.getpid()}.tmp")
    command = [
        compiler,
        "-std=c++17",
        "-O3",
        "-fPIC",
        "-shared",
        "-DLAMMPS_SMALLBIG",
        f'-DJAMMING2D_LAMMPS_VERSION="{version}"',
        *(f"-I{d}" for d in includes),
        *(str(p) for p in source_files() if p.suffix == ".cpp"),
        "-o",
        str(tmp),
    ]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        tmp.unlink(missing_ok=True)
        raise PluginError(
            f"building pair_style {STYLE} failed:\n{' '.join(command)}\n"
            f"{done.stderr.strip()}\nFix the error, or run with {FALLBACK}"
        )
    tmp.replace(out)
    return out


def ensure_built(build_dir=None) -> Path:
    """The plugin's path, compiled first if it is not there yet."""
    path = plugin_path(build_dir)
    return path if path.is_file() else build(path)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m workflow.plugin", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("path").add_argument("--build", default=None, help="build folder")
    sub.add_parser("key")
    sub.add_parser("build").add_argument("--out", required=True, help="library to write")
    args = parser.parse_args(argv)
    if args.command == "path":
        print(plugin_path(args.build))
    elif args.command == "key":
        print(plugin_key())
    else:
        try:
            print(build(args.out))
        except PluginError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
