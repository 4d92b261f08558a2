"""Mutation check of the test suite: would the tests notice a broken observable?

    python -m tests.tools.mutants [--out build/mutants] [--only NAME ...] [--jobs N] [--list]

For every mutant of ``tests/mutants.py`` (a deliberate bug: one exact text of a source or
template file replaced), in a scratch copy of the project: apply it, run the tests it names,
restore the file.  A mutant is *caught* when at least one of its tests fails by a failed
assertion (pytest's junit record: a failure of type AssertionError), not by an error,
a crash or a timeout; a mutant whose text no longer occurs exactly once is an error of the
list.  The named tests are run once unmutated first: they must pass.  With ``--jobs N`` the
mutants run N at a time, each in one of N scratch copies (the unmutated run on N processes).
Writes
``OUT/mutants.md`` and ``OUT/mutants.json``; exit status 1 if any mutant survived.
"""

from __future__ import annotations

import argparse
import json
import queue
import shutil
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

__all__ = ["load_mutants", "run_mutants", "main"]

ROOT = Path(__file__).resolve().parents[2]
#: Seconds a mutant's tests may take; beyond that it counts as not caught (a timeout).
TIMEOUT = 300


def load_mutants(root=ROOT) -> list:
    """The MUTANTS list of ``tests/mutants.py`` (a data file, imported by path)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("project_mutants", Path(root) / "tests" / "mutants.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module.MUTANTS


def _scratch_copy(root: Path, scratch: Path):
    """The tracked and untracked (not ignored) files of the checkout, and the built plugin."""
    if scratch.exists():
        shutil.rmtree(scratch)
    files = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
        cwd=root,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split("\0")
    for name in filter(None, files):
        src = root / name
        if src.is_file():
            dst = scratch / name
            dst.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst)
    if (root / "build" / "plugins").is_dir():
        shutil.copytree(root / "build" / "plugins", scratch / "build" / "plugins")


def _run_tests(scratch: Path, tests, junit: Path, workers: int = 1) -> dict:
    """pytest on ``tests`` in the scratch copy (on ``workers`` processes): returncode, failures
    by type, seconds."""
    start = time.time()
    junit.unlink(missing_ok=True)
    spread = ["-n", str(workers)] if workers > 1 else []
    try:
        proc = subprocess.run(
            [
                sys.executable,
                "-m",
                "pytest",
                "-q",
                "-x",
                "-p",
                "no:cacheprovider",
                *spread,
                f"--junitxml={junit}",
                *tests,
            ],
            cwd=scratch,
            capture_output=True,
            text=True,
            timeout=TIMEOUT,
        )
        code, out = proc.returncode, proc.stdout[-2000:]
    except subprocess.TimeoutExpired:
        return {
            "returncode": None,
            "assertion_failures": [],
            "other_failures": ["timeout"],
            "seconds": time.time() - start,
            "output": "timeout",
        }
    asserts, others = [], []
    if junit.exists():
        for case in ET.parse(junit).getroot().iter("testcase"):
            name = f"{case.get('classname')}::{case.get('name')}"
            for bad in list(case.findall("failure")) + list(case.findall("error")):
                message = (bad.get("message") or "") + " " + (bad.text or "")[-300:]
                head = (bad.get("message") or "").lstrip()
                kind = (
                    "assert"
                    if bad.tag == "failure"
                    and (head.startswith(("AssertionError", "assert")) or "AssertionError" in (bad.get("type") or ""))
                    else "other"
                )
                (asserts if kind == "assert" else others).append(f"{name}: {message.strip()[:200]}")
    return {
        "returncode": code,
        "assertion_failures": asserts,
        "other_failures": others,
        "seconds": time.time() - start,
        "output": out,
    }


def _try_mutant(scratch: Path, m, junit: Path) -> dict:
    """One mutant applied in ``scratch``, its tests run, the file restored: its row."""
    path = scratch / m.path
    text = path.read_text()
    row = {"name": m.name, "path": m.path, "tests": list(m.tests), "why": m.why}
    if text.count(m.old) != 1:
        row |= {"caught": False, "error": f"text to mutate occurs {text.count(m.old)} times in {m.path}"}
    else:
        path.write_text(text.replace(m.old, m.new))
        try:
            result = _run_tests(scratch, m.tests, junit)
        finally:
            path.write_text(text)
        row |= result | {"caught": bool(result["assertion_failures"])}
    print(
        f"[mutants] {'caught  ' if row['caught'] else 'SURVIVED'} {m.name} ({row.get('seconds', 0):.0f} s)", flush=True
    )
    return row


def run_mutants(out: Path, only=None, root=ROOT, jobs: int = 1) -> dict:
    """Every mutant (or those named ``only``) tried, ``jobs`` at a time, each in its own
    scratch copy of the project under ``out``; the record of mutants.json."""
    mutants = [m for m in load_mutants(root) if not only or m.name in only]
    out = Path(out).resolve()  # pytest runs in the scratch copy
    jobs = max(1, min(jobs, len(mutants) or 1))
    scratches = [out / ("work" if k == 0 else f"work-{k}") for k in range(jobs)]
    for scratch in scratches:
        _scratch_copy(root, scratch)
    needed = sorted({t for m in mutants for t in m.tests})
    baseline = _run_tests(scratches[0], needed, out / "baseline.xml", workers=jobs)
    rec = {"baseline": baseline, "mutants": [], "jobs": jobs}
    if baseline["returncode"] != 0:
        rec["error"] = "the mutants' tests fail without any mutant: fix them first"
        return rec
    free: queue.Queue = queue.Queue()
    for scratch in scratches:
        free.put(scratch)

    def one(m) -> dict:
        scratch = free.get()  # a copy no other mutant is using
        try:
            return _try_mutant(scratch, m, out / f"mutant-{scratch.name}.xml")
        finally:
            free.put(scratch)

    with ThreadPoolExecutor(jobs) as pool:
        rec["mutants"] = list(pool.map(one, mutants))  # in the list's order
    return rec


def write_markdown(rec: dict, path: Path):
    lines = ["# Mutation check", ""]
    if rec.get("error"):
        lines += [f"**{rec['error']}**", "", "```", rec["baseline"]["output"], "```"]
    else:
        rows = rec["mutants"]
        lines += [
            f"{sum(r['caught'] for r in rows)} of {len(rows)} mutants caught by a failed assertion.",
            "",
            "| mutant | file | caught | by | seconds |",
            "|---|---|---|---|---|",
        ]
        for r in rows:
            by = r.get("error") or (
                r["assertion_failures"][0].split(":")[0]
                + "::"
                + r["assertion_failures"][0].split("::")[-1].split(":")[0]
                if r["assertion_failures"]
                else "; ".join(r.get("other_failures", [])[:1]) or "no test failed"
            )
            lines.append(
                f"| {r['name']} | {r['path']} | {'yes' if r['caught'] else '**no**'} | "
                f"{by} | {r.get('seconds', 0):.0f} |"
            )
    path.write_text("\n".join(lines) + "\n")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(ROOT / "build" / "mutants"))
    parser.add_argument("--only", nargs="*", help="names of the mutants to run")
    parser.add_argument("--list", action="store_true", help="list the mutants and exit")
    parser.add_argument("--jobs", type=int, default=1, help="mutants tried at a time (>= 1)")
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error(f"--jobs = {args.jobs}: allowed range >= 1")
    if args.list:
        for m in load_mutants():
            print(f"{m.name}  [{m.path}]  -> {', '.join(m.tests)}")
        return 0
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rec = run_mutants(out, args.only, jobs=args.jobs)
    (out / "mutants.json").write_text(json.dumps(rec, indent=1) + "\n")
    write_markdown(rec, out / "mutants.md")
    print((out / "mutants.md").read_text())
    return 0 if not rec.get("error") and all(r["caught"] for r in rec["mutants"]) else 1


if __name__ == "__main__":
    sys.exit(main())
