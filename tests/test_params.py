"""Bad input is refused before any compute, with the parameter and its allowed range named."""

import os
import subprocess
import sys

import pytest

from analysis.core.params import PARAMS, ParameterError, validate
from workflow.plan import read_preset
from workflow.render import TemplateError, banner_variables, render
from workflow.run import TEMPLATE, main as run_main

ROOT = TEMPLATE.parents[1]


@pytest.mark.parametrize(
    "name,value,expect",
    [
        ("rho", 0.9, "RHO (rho) = 0.9 is outside the allowed range [1, 10]"),
        ("rho", 50, "[1, 10]"),
        ("phi", 1.0, "PHI (phi) = 1.0 is outside the allowed range (0, 1)"),
        ("phi", 0.0, "(0, 1)"),
        ("phi", 0.3, "must exceed the insertion area fraction PHI0"),
        ("N", 33, "N = 33 must be even"),
        ("N", 8, "N (N) = 8 is outside the allowed range [16,"),
        ("N", 64.5, "must be an integer"),
        ("gr", 0.0, "GR (gr) = 0.0 is outside the allowed range (0, 0.1]"),
        ("gr", -1e-3, "(0, 0.1]"),
        ("phi0", 0.6, "PHI0 (phi0) = 0.6 is outside the allowed range (0, 0.45]"),
        ("kn", 0, "KN (kn) = 0 is outside"),
        ("etan", -1, "ETAN (etan) = -1 is outside"),
        ("dtfactor", 0, "DTFACTOR (dtfactor) = 0 is outside the allowed range [5, 10000]"),
        ("seed", 0, "SEED (seed) = 0 is outside"),
        ("rho", "abc", "RHO (rho) = 'abc' is not a number"),
        ("neigh_check", "sometimes", "NEIGH_CHECK (neigh_check) = 'sometimes': one of yes, no"),
        ("grow_ckpt", -5, "GROW_CKPT (grow_ckpt) = -5 is outside"),
        ("ku_fluid", -1, "KU_FLUID (ku_fluid) = -1 is outside"),
        ("T_start", -0.1, "T_START (T_start) = -0.1 is outside the allowed range [0, 1e+06]"),
        ("grow_damping", -1, "GROW_DAMPING (grow_damping) = -1 is outside the allowed range [0, 1000]"),
        ("t_equil", -2, "T_EQUIL (t_equil) = -2 is outside the allowed range [0, 1e+06]"),
        ("t_equil", 5.0, "T_EQUIL (t_equil) = 5.0 needs T_START > 0"),
    ],
)
def test_bad_value_is_named_with_its_range(name, value, expect):
    values = {p: p_.default for p, p_ in PARAMS.items()} | {name: value}
    with pytest.raises(ParameterError) as err:
        validate(values)
    assert expect in str(err.value)


def test_overdamped_contact_is_refused():
    with pytest.raises(ParameterError, match="overdamped"):
        validate({"kn": 1.0, "etan": 10.0})


def test_overdamped_growth_is_refused_at_the_insertion_masses():
    # m_S(0) = m_S(t0) phi0/phi: at rho = 1.4, phi0 = 0.3, phi = 0.85 the small-small contact
    # at insertion is critically damped at eta = sqrt(2 m_S(0) k_n) (k_n = 4e5): 336.3 eta_n
    m_s0 = (1 / 1.4) ** 2 * 0.3 / 0.85
    critical = (2 * m_s0 * 4e5) ** 0.5
    validate({"grow_damping": 0.99 * critical})
    with pytest.raises(ParameterError, match="GROW_DAMPING = .* overdamped .* at insertion"):
        validate({"grow_damping": 1.01 * critical})


def test_unknown_parameter_is_refused():
    with pytest.raises(ParameterError, match="unknown parameter 'phi_target'"):
        validate({"phi_target": 0.8})


def test_defaults_are_valid_and_typed():
    values = validate({})
    assert isinstance(values["N"], int) and isinstance(values["phi"], float)


def test_template_banner_matches_workflow_parameters():
    declared = banner_variables(TEMPLATE.read_text())
    assert list(declared) == list(PARAMS)
    for name, text in declared.items():  # the template's defaults are the workflow's
        default = PARAMS[name].default
        assert (text == default) if isinstance(default, str) else float(text) == float(default), name


def test_render_replaces_banner_values_only():
    values = validate({"phi": 0.8612, "N": 128})
    text = render(TEMPLATE.read_text(), values)
    assert "variable phi        index 0.8612" in text
    assert "variable N          index 128 " in text
    assert banner_variables(text)["phi"] == "0.8612"


def test_template_with_an_undefined_variable_is_refused():
    text = TEMPLATE.read_text().replace(
        "variable seed", "variable bogus     index 3   # not a workflow parameter\nvariable seed", 1
    )
    with pytest.raises(TemplateError, match="bogus"):
        render(text, validate({}))


def test_presets_are_valid():
    presets = sorted((ROOT / "inputs" / "presets").glob("*.mk"))
    assert {p.stem for p in presets} >= {"smoke", "quick", "survey", "paper"}
    for preset in presets:
        assert read_preset(preset)  # every key known, every value valid


@pytest.mark.parametrize(
    "args,expect",
    [
        (["rho=0.5"], "RHO (rho) = 0.5"),
        (["N=31"], "N = 31 must be even"),
        (["phi=1.2"], "PHI (phi) = 1.2"),
        (["GR=0"], "GR (gr) = 0"),
        (["PHI0=0.5"], "PHI0 (phi0) = 0.5"),
    ],
)
def test_cli_refuses_before_lammps_starts(tmp_path, capsys, args, expect):
    out = tmp_path / "run"
    assert run_main(["--out", str(out), *args]) == 2
    assert expect in capsys.readouterr().err
    assert not out.exists() and not out.with_name("run.tmp").exists()


def test_cli_entry_point_exit_status(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "workflow.run", "--out", str(tmp_path / "r"), "N=7"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert proc.returncode == 2 and "N (N) = 7 is outside the allowed range" in proc.stderr


def test_progress_estimates_time_left_from_growth_lines():
    from workflow.run import Progress

    clock = [0.0]
    progress = Progress(tmax=50.0, clock=lambda: clock[0])
    clock[0] = 2.0
    assert progress.estimate("GROWTH step 1000/11000 (9.1%) phi=0.5") == " [0:00:02]"
    clock[0] = 12.0  # 1000 steps in 10 s, 9000 to go
    assert "growth about 0:01:30 left" in progress.estimate("GROWTH step 2000/11000 (18%)")
    assert "t = 50" in progress.estimate("RELAXATION t=1 K=2 U=3")
    assert progress.estimate("something else") == ""


def test_np_ranks_launch_lammps_through_mpirun():
    """NP=4 (make) -> --np 4 (runner) -> mpirun -np 4 of the MPICH beside this Python."""
    from workflow.run import mpi_launcher

    assert mpi_launcher(1) == []
    launcher = mpi_launcher(4)
    assert launcher[0].endswith("mpirun") and launcher[1:] == ["-np", "4"]


def test_a_box_too_small_for_the_analysis_is_refused():
    from analysis.core.params import ParameterError, validate

    # 16 + 16 spheres of diameters 1 and 1/1.4 fill (pi/6)(16 + 16/1.4^3) = 11.43 at phi =
    # 0.84 in a box of side (11.43/0.84)^(1/3) = 2.387, below 2 x 1.5 x 1 = 3 that g(xi) needs
    with pytest.raises(ParameterError, match=r"the box side 2.39 must exceed .*allowed N >= 64"):
        validate({"dim": 3, "phi0": 0.3, "phi": 0.84, "N": 32})
    # N = 64: side 2.387 x 2^(1/3) = 3.007
    validate({"dim": 3, "phi0": 0.3, "phi": 0.84, "N": 64})
    # disks: 16 + 16 of area (pi/4)(16 + 16/1.4^2) = 18.98 / 0.84: side 4.75 > 3
    validate({"phi": 0.84, "N": 32})


def test_one_table_of_variables_owns_every_default_the_makefile_uses():
    """Template parameters and campaign settings are one table (VARIABLES, one Make name
    each); the Makefile restates none of its own defaults but reads them from the table, and
    Make ends up with the table's values."""
    import re
    import subprocess

    from analysis.core.params import BEFORE_PLAN, PARAMS, SETTINGS, VARIABLES

    assert set(VARIABLES) == {p.make for p in PARAMS.values()} | set(SETTINGS)
    assert not set(SETTINGS) & {p.make for p in PARAMS.values()}
    makefile = (ROOT / "Makefile").read_text()
    for name in BEFORE_PLAN:
        assert not re.search(rf"^{name}\s*[?:]?=", makefile, re.M), f"the Makefile sets {name}"
    probe = " ".join(f"{n}=$({n})" for n in BEFORE_PLAN)
    out = subprocess.run(
        [
            "make",
            "-s",
            "--no-print-directory",
            "-f",
            "Makefile",
            "--eval",
            f"probe-defaults: ; @echo '{probe}'",
            "probe-defaults",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={k: v for k, v in os.environ.items() if k not in BEFORE_PLAN and not k.startswith("MAKE")},
    )
    assert out.stdout.strip().splitlines()[-1] == " ".join(f"{n}={SETTINGS[n].default}" for n in BEFORE_PLAN), (
        out.stderr
    )
