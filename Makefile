# Soft-disk packings near jamming: the pipeline of Saitoh, Magnanimo & Luding (2012) as Make
# targets.  `make help` lists targets and variables.  Every parameter is a Make variable (command
# line > preset inputs/presets/<name>.mk > default; workflow/plan.py).  All output goes to $(BUILD)/.
#
#   make                 default campaign (preset quick, RHO of the preset), prints the report
#   make rho-1.8         the report of one size ratio
#   make test            the test suite
#   make rho-1.4 BRANCH=no N=2048 SEED=7 GR=1e-3 PHIS="0.84 0.85 0.86"
#   make sweep PRESET=smoke SWEEP="N=32,64"

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
# run and result files are products, not intermediates: never delete them
.SECONDARY:
.SUFFIXES:
.SECONDEXPANSION:
.DEFAULT_GOAL := all
MAKEFLAGS += --no-builtin-rules

# ---- the plan -------------------------------------------------------------------------------
# workflow/plan.py owns the campaign: it reads the preset and the variables given on the command
# line (each one used or refused, every value validated, before anything runs), and writes the
# campaign's rules (its folder, the target lists, one rule per growth, run, scan and report) as
# a Make file that is included below.  `make help` lists the variables and their values.
# The defaults of the variables Make needs before it plans (PRESET, BUILD, JOBS, RESULTS, VENV)
# come from the one table of variables, analysis/core/params.py; the command line's and the
# environment's values win.
$(foreach d,$(shell python3 -m analysis.core.params make-defaults),$(eval $(subst =, ?= ,$(d))))
ifeq ($(and $(PRESET),$(BUILD),$(JOBS),$(RESULTS),$(VENV)),)
$(error python3 -m analysis.core.params make-defaults gave no defaults for PRESET BUILD JOBS RESULTS VENV)
endif
PY := $(VENV)/bin/python
VENV_STAMP := $(VENV)/.installed
# the code each product is made by: the entry module and every project module it imports,
# read from the import statements (workflow/deps.py), so that editing any of them remakes it
# (one start of Python for every list: NAME=file words, workflow.deps --make)
DEPS_WORDS := $(shell python3 -m workflow.deps --make RUN_ANALYSIS_SRC=analysis.run.run_analysis \
  REPORT_SRC=analysis.reports.size_ratio \
  PAPER_SRC=analysis.campaign.reproduction,analysis.reports.table1,analysis.reports.table2,analysis.reports.figures,analysis.reports.paper \
  SWEEP_SRC=analysis.reports.sweep DISAGREEMENTS_SRC=analysis.reports.disagreements \
  SCAN_SRC=workflow.scan RELAX_LENGTHS_SRC=analysis.campaign.relaxation_lengths)
ifeq ($(DEPS_WORDS),)
$(error python3 -m workflow.deps --make gave no source files (see its message above))
endif
RUN_ANALYSIS_SRC :=
REPORT_SRC :=
PAPER_SRC := $(wildcard inputs/reference/*.csv)
SWEEP_SRC := $(wildcard inputs/reference/*.csv)
DISAGREEMENTS_SRC := $(wildcard inputs/reference/*.csv)
SCAN_SRC :=
RELAX_LENGTHS_SRC :=
$(foreach w,$(DEPS_WORDS),$(eval $(firstword $(subst =, ,$(w))) += $(word 2,$(subst =, ,$(w)))))
# what a run's quench is (its cap of iterations): a result is re-made when it changes
DECIDE_SRC := workflow/decide.py inputs/minimise.lmp
# the protocol study's findings (committed, one per campaign: N = 256 and its larger-N
# confirmations), the causes in every reproduction report's table of disagreements with the paper
FINDINGS := $(wildcard $(RESULTS)/protocol/findings.json $(RESULTS)/protocol/*/findings.json)
# the scaling campaign's committed report and sweep (N = 256 ... 4096): the finite-size
# evidence of the disagreements
SCALING_EVIDENCE := $(wildcard $(RESULTS)/scaling/report.md $(RESULTS)/scaling/sweep.csv)
# PAIR=disk (default): the contact law is the project's pair_style disk/hooke, a LAMMPS plugin
# compiled from inputs/pair_disk_hooke/ into $(BUILD)/plugins/ under a key of its source and the
# pinned LAMMPS version (workflow/plugin.py); PAIR=granular: LAMMPS' pair_style granular, the
# reference it is tested against.  PAIR is a campaign parameter, so the two never mix.
PLUGIN_SRC := $(wildcard inputs/pair_disk_hooke/*.cpp inputs/pair_disk_hooke/*.h)
# the command line's variables, passed on to the planner (single-quoted for the shell, a quote
# inside a value escaped)
PLAN_GIVEN := $(foreach v,$(.VARIABLES),$(if $(filter command,$(firstword $(origin $(v)))),'$(v)=$(subst ','"'"',$(value $(v)))'))
# (make help alone plans nothing: it prints what it can, and the planner's errors)
ifneq ($(MAKECMDGOALS),help)
PLAN_MK := $(shell python3 -m workflow.plan mk --build '$(BUILD)' --preset '$(PRESET)' --goals '$(MAKECMDGOALS)' 'JOBS=$(JOBS)' $(PLAN_GIVEN))
ifeq ($(PLAN_MK),)
$(error refused: nothing was run (see the messages above))
endif
# CAMPAIGN, the lists of products, PLUGIN_LIB/PLUGIN_ARG/PLUGIN_DEP and each product's own
# prerequisites and arguments (the recipes are below)
include $(PLAN_MK)
endif
MAKEFLAGS += -j$(JOBS)
RESULTS_DIR := $(RESULTS)/$(PRESET)
PAPER := $(firstword $(PAPER_DIRS))

.PHONY: all help venv test test-fast lint analyse relaxation-lengths clean-campaign rhos FORCE campaign table1 table2 figures \
  report sweep report-so-far status bench estimate estimate-check slurm print-campaign plugin mutants $(addprefix rho-,$(PLAN_RHOS))

## all (plain make): the per-size-ratio report of RHO (the preset's; of its first FIRST_SEEDS
##      seeds, a first report in minutes)
all: $(addprefix rho-,$(PLAN_RHOS))
	@$(if $(FIRST_REPORT_NOTE),echo "make: $(FIRST_REPORT_NOTE)",:)

## rho-R: simulate, analyse and report size ratio R (1.2 ... 2.4): one report per sweep point
## rhos: the per-size-ratio reports of all RHOS
rhos: $(addprefix rho-,$(PLAN_RHOS))

## campaign: every run of RHOS x PHIS (or the scans' grids) x SEEDS (x SWEEP), simulated and analysed
campaign: $(CAMPAIGN_RESULTS)
## table1, table2, figures: the paper's Tables 1, 2 and Figures 1-4 (per sweep point)
table1: $(addsuffix /table1.md,$(PAPER_DIRS))
	@cat $^
table2: $(addsuffix /table2.md,$(PAPER_DIRS))
	@cat $^
figures: $(foreach d,$(PAPER_DIRS),$(addprefix $(d)/,$(addsuffix .png,$(FIGURES))))
## report: the reproduction report, also copied to results/<preset>/ (committed); with SWEEP,
##         the report of every sweep point and the sweep report
##         (copied only for the preset's own campaign, or when RESULTS is given)
ifeq ($(SWEEPING),)
REPORT_MADE := $(PAPER)/report.md
else
REPORT_MADE := $(SWEEP_REPORT)
endif
ifeq ($(COPY_RESULTS),)
report: $(addsuffix /report.md,$(PAPER_DIRS)) $(SWEEP_REPORT)
	@printf 'report: %s\n' $^
	@echo "(not copied to $(RESULTS_DIR)/: this is not the preset's own campaign; give RESULTS=... to copy)"
else
report: $(RESULTS_DIR)/report.md
	@echo "report: $(RESULTS_DIR)/report.md (made in $(dir $(REPORT_MADE)))"
endif
## sweep: the sweep report (make sweep SWEEP="N=256,1024 GR=1e-2,1e-3"): phi_c, the amplitudes
##        and exponents of Tables 1-2 and the relaxation exponents against the swept values
sweep: $(SWEEP_REPORT)
	@echo "report: $(SWEEP_REPORT)"
## report-so-far: the sweep report of the runs finished so far, nothing simulated (a campaign
##                still running, or one cut short): per sweep point the fits of its finished
##                scans and runs, then CAMPAIGN/sweep-so-far/report.md
report-so-far: $(SWEEP_SRC) $(PAPER_SRC) | $(VENV_STAMP)
	@test -n "$(SWEEPING)" || { echo "error: make report-so-far needs a SWEEP (the sweep report)" >&2; exit 2; }
	$(PY) -m workflow.so_far --out $(SO_FAR) --settings $(CONFIG_TXT) --sweep '$(SWEEP_NAMES)' $(PAPER_DIRS)

## venv: create .venv from pyproject.toml (done automatically by every target that needs it)
venv: $(VENV_STAMP)
$(VENV_STAMP): pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -e .
	touch $@

## plugin: compile pair_style disk/hooke (done automatically by every target that needs it)
plugin: $(PLUGIN_LIB)
$(PLUGIN_LIB): $(PLUGIN_SRC) workflow/plugin.py pyproject.toml | $(VENV_STAMP)
	$(PY) -m workflow.plugin build --out $@

## test: the test suite (small systems) on JOBS processes, each test in its own temporary folder;
##       the 15 slowest named at the end
##       (docs/development.md gives the time measured)
test: $(VENV_STAMP) $(PLUGIN_LIB)
	$(PY) -m pytest -q -n $(JOBS) --dist worksteal --durations=15

## mutants: the mutation check of the tests: every physics mutant of tests/mutants.py must make
##          one of its tests fail by an assertion, JOBS at a time; BUILD/mutants/mutants.md
mutants: $(VENV_STAMP) $(PLUGIN_LIB)
	$(PY) -m tests.tools.mutants --out $(BUILD)/mutants --jobs $(JOBS)

## lint: ruff's check and format check of analysis, workflow and tests (pyproject.toml [tool.ruff]; in CI before the tests)
lint: $(VENV_STAMP)
	$(PY) -m ruff check analysis workflow tests
	$(PY) -m ruff format --check analysis workflow tests

## test-fast: the tests that do not run LAMMPS, on JOBS processes
test-fast: $(VENV_STAMP)
	$(PY) -m pytest -q -n $(JOBS) -m "not lammps and not slow"

## help: targets and variables
help:
	@echo "Targets:"
	@grep -hE '^## ' $(MAKEFILE_LIST) | sed 's/^## /  /'
	@echo
	@echo "Variables (preset $(PRESET); command line > preset > default):"
	@python3 -m workflow.plan help --build '$(BUILD)' --preset '$(PRESET)' 'JOBS=$(JOBS)' $(PLAN_GIVEN)

# ---- bookkeeping -----------------------------------------------------------------------------
# replace $@ by the shell's $tmp only if the content changed (a unique name per host and shell:
# several makes, e.g. cluster jobs on several nodes, may share one campaign folder)
PUBLISH = if cmp -s $$tmp $@; then rm $$tmp; else mv $$tmp $@; fi
# the settings of the scans (the grid itself keys the scan-<key> folders; the offsets and far
# points decide which branches a scan relaxes) and of the analysis, rewritten when they change
$(SCAN_TXT): FORCE | $(CONFIG_TXT)
	@tmp=$@.$$(uname -n).$$$$.tmp; printf '%s\n' $(SCAN_SETTINGS) > $$tmp; $(PUBLISH)
$(ANALYSIS_TXT): FORCE | $(CONFIG_TXT)
	@tmp=$@.$$(uname -n).$$$$.tmp; printf '%s\n' "GBIN=$(GBIN)" > $$tmp; $(PUBLISH)

# ---- the campaign's products ------------------------------------------------------------------
# The plan (workflow/plan.py) gives the lists of products and, per product, its own
# prerequisites and arguments (RUN_ARGS, SCAN_ARGS, ...); every recipe is here.
# the configuration a campaign was made with (its key's parameters, as given)
$(CONFIG_TXT):
	@mkdir -p $(@D)
	@tmp=$@.$$(uname -n).$$$$.tmp; printf '%s\n' $(CONFIG_LINES) > $$tmp && mv $$tmp $@

# a growth (BRANCH = yes or scan: its restarts are the branches) or a run: one LAMMPS run
$(PLAN_GROWTHS) $(PLAN_RUNS): %/run.json: | $(CONFIG_TXT) $(VENV_STAMP) $(PLUGIN_DEP)
	$(PY) -m workflow.run --out $(@D) --np $(NP) $(KEEP_GOING_FLAG) $(RUN_ARGS) $(PLUGIN_ARG)

# the analysis of one run (its quench made again first if it ran out below today's cap)
$(CAMPAIGN)/%/result.json: $(CAMPAIGN)/%/run.json $(RUN_ANALYSIS_SRC) $(ANALYSIS_TXT) $(DECIDE_SRC)
	$(PY) -m workflow.decide $(@D) --if-outdated
	$(PY) -m analysis.run.run_analysis $(@D) --gbin $(GBIN) $(VERBOSE_FLAG)

# a scan: the bisection over one growth's restarts (it runs and analyses its relaxations)
$(PLAN_SCANS): %/scan.json: $(RUN_ANALYSIS_SRC) $(SCAN_SRC) $(ANALYSIS_TXT) \
  $(SCAN_TXT) | $(VENV_STAMP) $(PLUGIN_DEP)
	$(PY) -m workflow.scan --growth $(SCAN_GROWTH) --runs $(SCAN_RUNS) --out $@ \
	  --np $(NP) $(KEEP_GOING_FLAG) --gbin $(GBIN) $(VERBOSE_FLAG) $(SCAN_ARGS) \
	  --analysis-code "$(RUN_ANALYSIS_SRC)" $(SCAN_POINT) $(PLUGIN_ARG)

# the report of one size ratio (and sweep point)
$(PLAN_RHO_REPORTS): %/report.md: $(REPORT_SRC)
	$(PY) -m analysis.reports.size_ratio --out $(@D) $(REPORT_ARGS) $(filter %.json,$^)

# the paper's fits, tables, figures, disagreements and report (per sweep point)
$(addsuffix /fits.json,$(PAPER_DIRS)): %/fits.json: $(PAPER_SRC)
	@mkdir -p $(@D)
	$(PY) -m analysis.campaign.reproduction --out $@ $(filter %.json,$^)
$(addsuffix /table1.md,$(PAPER_DIRS)): %/table1.md: %/fits.json
	$(PY) -m analysis.reports.table1 $< $(@D)
$(addsuffix /table2.md,$(PAPER_DIRS)): %/table2.md: %/fits.json
	$(PY) -m analysis.reports.table2 $< $(@D)
$(foreach f,$(FIGURES),$(addsuffix /$(f).png,$(PAPER_DIRS))): %.png: $$(@D)/fits.json
	$(PY) -m analysis.reports.figures $< $(@D) $(firstword $(subst _, ,$(notdir $*)))
$(addsuffix /disagreements.md,$(PAPERS_AGAINST_PAPER)): %/disagreements.md: %/table1.md \
  %/table2.md %/fits.json $(DISAGREEMENTS_SRC) $(FINDINGS) $(SCALING_EVIDENCE)
	$(PY) -m analysis.reports.disagreements --tables $* --fits $*/fits.json \
	  $(if $(FINDINGS),--findings $(FINDINGS)) \
	  $(if $(SCALING_EVIDENCE),--scaling $(RESULTS)/scaling) --out $@
$(addsuffix /report.md,$(PAPERS_AGAINST_PAPER)): %/report.md: %/disagreements.md
$(addsuffix /report.md,$(PAPER_DIRS)): %/report.md: %/table1.md %/table2.md \
  $$(addprefix $$(@D)/,$$(addsuffix .png,$$(FIGURES))) $(CONFIG_TXT)
	$(PY) -m analysis.reports.paper $*/fits.json $* $@ --settings $(CONFIG_TXT) \
	  $(if $(filter $*,$(PAPERS_AGAINST_PAPER)),--disagreements $*/disagreements.md)

# the sweep report: every sweep point's fits against the swept values
ifneq ($(SWEEPING),)
$(SWEEP_REPORT): $(addsuffix /fits.json,$(PAPER_DIRS)) $(SWEEP_SRC) $(CONFIG_TXT)
	$(PY) -m analysis.reports.sweep --out $(@D) --settings $(CONFIG_TXT) \
	  --sweep $(SWEEP_NAMES_WORD) $(addsuffix /fits.json,$(PAPER_DIRS))
endif

# plain make and make rho-R: the reports of one size ratio
$(addprefix rho-,$(PLAN_RHOS)):
	@printf 'report: %s\n' $^

# the committed copy: the paper's tables and figures, or with SWEEP the sweep report (its
# points' tables stay in the campaign)
$(RESULTS_DIR)/report.md: $(REPORT_MADE)
	$(PY) -m workflow.publish $< --to $@ $(if $(SWEEPING),--sweep)

## analyse: the analysis of any LAMMPS text dump (make analyse DUMP=path [FRAME=-1 | FRAMES=all]
##          [DIM=2|3] [KN=...] [ETAN=...] [DT=...]): contacts, rattlers, z, overlaps, pressure,
##          g(xi), psi_6 and the packing's picture, of a trajectory a table per frame and chi(t),
##          in DUMP.analysis/ (analysis/run/any_dump.py, docs/analysis.md)
analyse: | $(VENV_STAMP)
	@test -n "$(DUMP)" || { echo "error: make analyse needs DUMP=<a LAMMPS text dump>" >&2; exit 2; }
	$(PY) -m analysis $(DUMP) $(if $(FRAMES),--frames $(FRAMES),$(if $(FRAME),--frame $(FRAME))) \
	  $(if $(DIM),--dim $(DIM)) $(if $(KN),--kn $(KN)) $(if $(ETAN),--etan $(ETAN)) \
	  $(if $(DT),--dt $(DT)) --gbin $(GBIN)

## relaxation-lengths: the time to K/U < 1e-6 of every scan's relaxations against delta phi and
##                     N, and its model with a held-out check (analysis/campaign/relaxation_lengths.py),
##                     in results/relaxation/ (the model make estimate and make slurm use)
relaxation-lengths: $(RELAX_LENGTHS_SRC) | $(VENV_STAMP)
	$(PY) -m analysis.campaign.relaxation_lengths --out $(RESULTS)/relaxation \
	  $(foreach rows,$(LENGTH_ROWS),--rows $(rows)) \
	  $(or $(LENGTH_CAMPAIGNS),$(patsubst %/,%,$(dir $(wildcard $(BUILD)/*/config.txt))))

## status: what has run, what is pending, what failed (for the goals' runs: RHOS x PHIS x SEEDS)
status:
	@python3 -m workflow.status $(CAMPAIGN) $(CAMPAIGN_RESULTS)

# ---- benchmarks and the cluster --------------------------------------------------------------
BENCH := $(BUILD)/bench
# the measured throughput that estimate and slurm use: the last make bench, else the committed one
BENCH_JSON := $(or $(BENCH_JSON),$(firstword $(wildcard $(BENCH)/bench.json) $(wildcard results/bench/bench.json)))
# a finished scan or branched campaign whose cost bench accounts (BENCH_CAMPAIGN=build/quick-...),
# and the same campaign made with LAMMPS' pair_style granular, for the wall time of both
# (section 6; make campaign PRESET=quick PAIR=granular makes it)
ifneq ($(filter bench,$(MAKECMDGOALS)),)
BENCH_CAMPAIGN := $(or $(BENCH_CAMPAIGN),$(shell MAKEFLAGS= $(MAKE) -s --no-print-directory print-campaign PRESET=quick BUILD=$(BUILD)))
BENCH_REFERENCE_CAMPAIGN := $(or $(BENCH_REFERENCE_CAMPAIGN),$(shell MAKEFLAGS= $(MAKE) -s --no-print-directory print-campaign PRESET=quick PAIR=granular BUILD=$(BUILD)))
endif
## bench: benchmarks, project against naive baselines side by side (sections 1-7: 13 min
##        measured on an idle 2-core machine; section 8 took 1 min, section 9 18 min with both
##        cores busy; section 11, the analysis of any dump against a cKDTree baseline up to
##        N = 1,048,576); results in BUILD/bench/bench.md and bench.json (one section alone:
##        python -m tests.tools.bench --out DIR --only mpi|pair_only|early_stop|any_dump)
bench: $(VENV_STAMP) $(PLUGIN_LIB)
	rm -rf $(BENCH).tmp
	$(PY) -m tests.tools.bench --out $(BENCH).tmp --jobs $(JOBS) \
	  $(if $(wildcard $(BENCH_CAMPAIGN)/rho-*),--campaign $(BENCH_CAMPAIGN)) \
	  $(if $(wildcard $(BENCH_REFERENCE_CAMPAIGN)/rho-*),--reference-campaign $(BENCH_REFERENCE_CAMPAIGN))
	rm -rf $(BENCH) && mv $(BENCH).tmp $(BENCH)

# RELAX_T: relaxation length assumed per run by estimate and slurm [t_u]; CORES (of the
# allocation), CORES_PER_NODE, MAX_WALL_HOURS, PARTITION, ACCOUNT, SLURM_SETUP: the cluster
# (make help)
# (the job graph, PLAN_GRAPH, is the plan's: workflow/cluster.py turns it into jobs)
# the measured relaxation lengths (analysis.campaign.relaxation_lengths) that estimate and slurm use
# instead of RELAX_T: the committed model, or RELAX_MODEL=...
RELAX_MODEL := $(or $(RELAX_MODEL),$(wildcard results/relaxation/model.json))
# the 2-rank efficiency of section 7 where BENCH_JSON has none: the committed repeats
# (BENCH_MPI=none: section 5's figure)
BENCH_MPI_FILES := $(if $(filter none,$(BENCH_MPI)),,$(or $(BENCH_MPI),$(wildcard results/bench/mpi/*.json)))
CLUSTER_ARGS = --bench "$(BENCH_JSON)" --graph $(PLAN_GRAPH) --relax-t $(RELAX_T) \
  $(foreach mpi,$(BENCH_MPI_FILES),--mpi $(mpi)) \
  $(if $(RELAX_MODEL),--relax-model $(RELAX_MODEL)) \
  --cores-per-node $(CORES_PER_NODE) --cores $(CORES)
## estimate: the campaign as cluster jobs from measured throughput: core-hours, the critical
##           path of the job graph and the wall time on CORES cores
estimate: $(VENV_STAMP) | $(CONFIG_TXT)
	@test -n "$(BENCH_JSON)" || { echo "error: no bench.json: run make bench (or BENCH_JSON=...)" >&2; exit 2; }
	@$(PY) -m workflow.cluster estimate $(CLUSTER_ARGS) $(SIM_ARGS)
## estimate-check: the estimate of the campaign against what its finished runs cost (their
##                 run.json): atom-steps of growth and relaxation within the model's error,
##                 core-hours as a ratio; in CAMPAIGN/estimate-check.json
estimate-check: $(VENV_STAMP) | $(CONFIG_TXT)
	@test -n "$(BENCH_JSON)" || { echo "error: no bench.json: run make bench (or BENCH_JSON=...)" >&2; exit 2; }
	@$(PY) -m workflow.cluster check $(CLUSTER_ARGS) --campaign $(CAMPAIGN) \
	  --out $(CAMPAIGN)/estimate-check.json $(SIM_ARGS)
## slurm: SLURM job scripts for the campaign in CAMPAIGN/slurm/ (submit.sh submits them, each
##        after the jobs it waits for; make report with the same variables collects the results)
slurm: $(VENV_STAMP) $(PLUGIN_DEP) | $(CONFIG_TXT)
	@test -n "$(BENCH_JSON)" || { echo "error: no bench.json: run make bench (or BENCH_JSON=...)" >&2; exit 2; }
	$(PY) -m workflow.cluster slurm $(CLUSTER_ARGS) --out $(SLURM_DIR) \
	  --max-wall-hours $(MAX_WALL_HOURS) $(if $(PARTITION),--partition $(PARTITION)) \
	  $(if $(ACCOUNT),--account $(ACCOUNT)) --setup $(SLURM_SETUP_WORD) \
	  --make-args $(MAKE_ARGS_WORD) $(SIM_ARGS)
## print-campaign: the campaign folder of these variables
print-campaign:
	@echo $(CAMPAIGN)

## clean-campaign: delete the current campaign folder (other campaigns are kept)
clean-campaign:
	rm -rf $(CAMPAIGN)

FORCE:
