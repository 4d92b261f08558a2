"""The template is a driver that includes one file per stage (inputs/jamming2d/*.lmp);
rendering inlines them into one self-contained input.  Inlined, ``jump SELF label`` refers to
the rendered file, so labels must be unique and every jump must stay inside its stage."""

import math
import re
import shutil

import pytest

from analysis.core.params import validate
from workflow.render import TEMPLATE, TemplateError, commands, render_file, template_files
from workflow.run import read_status, run_simulation

STAGES = ["system.lmp", "hot_start.lmp", "contact_law.lmp", "growth.lmp", "rescale.lmp", "relaxation.lmp", "status.lmp"]
JUMP = re.compile(r"\bjump\s+SELF\s+(\w+)")
#: Keys of status.txt, the same for a growth-only run and a relaxation (workflow.run.read_status).
STATUS_KEYS = {
    "stop_reason",
    "t_end",
    "steps_relax",
    "K_end",
    "U_end",
    "K_over_U_end",
    "dt",
    "t_grow",
    "n_grow",
    "L",
    "n_inserted",
}


def _labels(text):
    return [c.split()[1] for _first, _last, c in commands(text) if c.split()[0] == "label"]


def test_template_files_are_the_driver_and_its_stages():
    files = template_files()
    assert files[0] == TEMPLATE
    assert [p.name for p in files[1:]] == STAGES
    assert all(p.parent == TEMPLATE.parent / "jamming2d" for p in files[1:])
    assert set(files[1:]) == set((TEMPLATE.parent / "jamming2d").glob("*.lmp"))  # none unused
    for path in files[1:]:  # each stage says what it does, reads, and when it is skipped
        lines = path.read_text().splitlines()
        header = "\n".join(lines[: next(i for i, l in enumerate(lines) if not l.startswith("#"))])
        assert header.startswith(f"# {path.name} -- ")
        assert "reads:" in header and ("skipped:" in header or "never skipped" in header)


def test_rendered_input_is_one_file_with_every_stage_inlined():
    text = render_file(TEMPLATE, validate({"phi": 0.86}))
    for _first, _last, command in commands(text):
        assert not re.search(r"(^|[\s\"'])include\s", command), command
    markers = [l for l in text.splitlines() if l.startswith("# ---- ")]
    assert markers == [f"# ---- {end} inputs/jamming2d/{s} ----" for s in STAGES for end in ("begin", "end")]
    assert "variable phi        index 0.86" in text
    for path in template_files()[1:]:
        assert path.read_text() in text


def test_labels_are_unique_and_jumps_stay_in_their_stage():
    seen = {}
    for path in template_files():
        text = path.read_text()
        labels = _labels(text)
        for label in labels:
            assert label not in seen, f"label {label} in {path.name} and {seen[label]}"
            seen[label] = path.name
        targets = {t for _f, _l, c in commands(text) for t in JUMP.findall(c)}
        assert targets <= set(labels), f"{path.name} jumps to {targets - set(labels)} elsewhere"
    rendered = render_file(TEMPLATE, validate({}))
    assert sorted(_labels(rendered)) == sorted(seen)


def _copy_driver(tmp_path, stages):
    inputs = tmp_path / "inputs"
    (inputs / "jamming2d").mkdir(parents=True)
    shutil.copy(TEMPLATE, inputs / "jamming2d.lmp")
    for name in stages:
        shutil.copy(TEMPLATE.parent / "jamming2d" / name, inputs / "jamming2d" / name)
    return inputs / "jamming2d.lmp"


def test_a_missing_stage_file_is_a_template_error(tmp_path):
    driver = _copy_driver(tmp_path, [s for s in STAGES if s != "growth.lmp"])
    with pytest.raises(TemplateError, match="inputs/jamming2d/growth.lmp"):
        render_file(driver, validate({}))
    with pytest.raises(TemplateError, match="growth.lmp"):
        template_files(driver)
    assert [p.name for p in template_files(_copy_driver(tmp_path / "all", STAGES))[1:]] == STAGES


def test_an_include_that_cannot_be_inlined_is_refused(tmp_path):
    driver = _copy_driver(tmp_path, STAGES)
    text = driver.read_text()
    driver.write_text(text + 'if "1 > 0" then "include inputs/jamming2d/status.lmp"\n')
    with pytest.raises(TemplateError, match="inside an if"):
        render_file(driver, validate({}))
    driver.write_text(text + "include inputs/${stage}.lmp\n")
    with pytest.raises(TemplateError, match="variable"):
        render_file(driver, validate({}))


@pytest.mark.lammps
def test_growth_only_and_relaxation_write_the_same_status_keys(tmp_path):
    """One status writer: a growth with branches and the relaxation of one of its branches."""
    small = {
        "rho": 1.4,
        "N": 32,
        "phi0": 0.40,
        "gr": 0.1,
        "dtfactor": 30,
        "adapt_every": 10,
        "t_first": 0.01,
        "ppd": 4,
        "tmax": 0.1,
    }
    grow = run_simulation(tmp_path / "grow", small | {"phi": 0.86, "branch_phis": "0.84 0.86"}, quiet=True)
    relax = run_simulation(
        tmp_path / "relax",
        small | {"phi": 0.84, "restart_in": str(tmp_path / "grow" / "restart.phi-0.84.bin")},
        quiet=True,
    )
    grown, relaxed = (read_status(tmp_path / r / "status.txt") for r in ("grow", "relax"))
    assert set(grown) == set(relaxed) == STATUS_KEYS
    assert grown["stop_reason"] == "growth_only" and grown["t_end"] == grown["steps_relax"] == 0
    assert all(math.isnan(grown[k]) for k in ("K_end", "U_end", "K_over_U_end"))
    assert grown["n_grow"] > 0 and relaxed["n_grow"] == 0  # a branch grows nothing itself
    assert relaxed["stop_reason"] == "tmax" and relaxed["steps_relax"] > 0
    assert set(grow["status"]) == set(relax["status"]) == STATUS_KEYS  # run.json too


def test_the_log_prints_every_parameter_of_the_table():
    """The PARAMETERS print block of the template names every template parameter of
    analysis.core.params once, each as name=${name}: the log shows every value a run used."""
    from analysis.core.params import PARAMS

    text = TEMPLATE.read_text()
    printed = re.findall(r"(\w+)=\$\{(\w+)\}", "\n".join(l for l in text.splitlines() if l.startswith("PARAMETERS ")))
    assert all(a == b for a, b in printed)
    names = [a for a, _ in printed]
    assert len(names) == len(set(names))
    assert sorted(names) == sorted(PARAMS)
