# Soft-disk packings near jamming: the pipeline of Saitoh, Magnanimo & Luding (2012) as Make
# targets.  `make help` lists targets and variables.  Every parameter is an overridable Make
# variable; named presets live in inputs/presets/<name>.mk.  All output goes to $(BUILD)/.
#
#   make                 default campaign (preset quick, RHO of the preset), prints the report
#   make rho-1.8         the report of one size ratio
#   make test            the test suite
#   make rho-1.4 N=2048 SEED=7 GR=1e-3 PHIS="0.84 0.85 0.86"

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DELETE_ON_ERROR:
# run and result files are products, not intermediates: never delete them
.SECONDARY:
.SUFFIXES:
.SECONDEXPANSION:
.DEFAULT_GOAL := all
MAKEFLAGS += --no-builtin-rules

# ---- preset ----------------------------------------------------------------------------------
PRESET ?= quick
PRESET_FILE := inputs/presets/$(PRESET).mk
ifeq ($(wildcard $(PRESET_FILE)),)
$(error PRESET=$(PRESET): no preset file $(PRESET_FILE); available: $(basename $(notdir $(wildcard inputs/presets/*.mk))))
endif
include $(PRESET_FILE)

# ---- parameters ------------------------------------------------------------------------------
# Every banner variable of the template (`variable name index default`) is a Make variable of
# the same name in capitals, defaulting to the template's value; the preset and the command
# line override it.  workflow/params.py declares the same parameters with their ranges.
TEMPLATE := inputs/jamming2d.lmp
TEMPLATE_PARAMS := $(shell awk '/^\# =+ parameters/{f=1;next} /^\# =+ derived/{f=0} \
  f && $$1=="variable" && $$3=="index" {print toupper($$2) "=" $$4}' $(TEMPLATE))
$(foreach kv,$(TEMPLATE_PARAMS),$(eval $(firstword $(subst =, ,$(kv))) ?= $(word 2,$(subst =, ,$(kv)))))
PHIS ?= $(PHI)
GBIN ?= 1e-3
NP ?= 1
JOBS ?= 2
ALL_RHOS := 1.2 1.4 1.6 1.8 2.0 2.2 2.4
RHOS ?= $(ALL_RHOS)
SEEDS ?= $(SEED)
BUILD ?= build
MAKEFLAGS += -j$(JOBS)

# simulation parameters that key a campaign; rho, phi and seed name the run folders, and
# branch_phis and restart_in follow from the layout (BRANCH), resume_k and resume_grow are the runner's,
# plugin is the library below (its source, not its path, keys the campaign)
SIM_VARS := $(filter-out RHO PHI SEED BRANCH_PHIS RESTART_IN RESUME_K RESUME_GROW PLUGIN,$(foreach kv,$(TEMPLATE_PARAMS),$(firstword $(subst =, ,$(kv)))))
# a campaign folder is keyed by every simulation parameter except rho, phi and the seed (which
# name the run folders inside it) and by the template's content: a changed parameter or an
# edited template never overwrites or mixes with earlier results
SIM_CONFIG := $(foreach v,$(SIM_VARS),$(v)=$($(v)))
# BRANCH=yes: one growth per size ratio and seed writes a restart at each target phi, and
# every relaxation starts from one of them (rescaled to sigma_L = 1, m_L = 1); BRANCH=no: one
# growth per run, as in the paper
BRANCH ?= no
# KEEP_GOING=yes (default): a failed LAMMPS run is recorded as failed and the campaign goes on
KEEP_GOING ?= yes
KEEP_GOING_FLAG := $(if $(filter yes,$(KEEP_GOING)),--keep-going)
# VERBOSE=yes: progress bars over the frames of every analysis (MDAnalysis' verbose mode)
VERBOSE ?= no
VERBOSE_FLAG := $(if $(filter yes,$(VERBOSE)),--verbose)
# PAIR=disk (default): the contact law is the project's pair_style disk/hooke, a LAMMPS plugin
# compiled from inputs/pair_disk_hooke/ into $(BUILD)/plugins/ under a key of its source and the
# pinned LAMMPS version (workflow/plugin.py); PAIR=granular: LAMMPS' pair_style granular, the
# reference it is tested against.  PAIR is a campaign parameter, so the two never mix.
PLUGIN_SRC := $(wildcard inputs/pair_disk_hooke/*.cpp inputs/pair_disk_hooke/*.h)
PLUGIN_LIB := $(shell python3 -m workflow.plugin path --build $(BUILD))
PLUGIN_KEY := $(if $(filter disk,$(PAIR)),$(shell python3 -m workflow.plugin key))
# what a run needs of the plugin: its path as a parameter, the library as a prerequisite
PLUGIN_ARG := $(if $(PLUGIN_KEY),plugin=$(abspath $(PLUGIN_LIB)))
PLUGIN_DEP := $(if $(PLUGIN_KEY),$(PLUGIN_LIB))
SIM_KEY := $(shell { printf '%s\n' $(SIM_CONFIG) $(if $(filter yes scan,$(BRANCH)),BRANCH=$(BRANCH)) $(PLUGIN_KEY); cat $(TEMPLATE); } | md5sum | cut -c1-10)
CAMPAIGN := $(BUILD)/$(PRESET)-$(SIM_KEY)

VENV := .venv
PY := $(VENV)/bin/python
VENV_STAMP := $(VENV)/.installed
RUN_ANALYSIS_SRC := $(addprefix analysis/,__init__.py dumps.py contacts.py rdf.py relaxation.py \
  physics.py pictures.py run_analysis.py) workflow/provenance.py
REPORT_SRC := analysis/report.py analysis/critical.py
PAPER_SRC := $(addprefix analysis/,fitting.py critical.py reproduction.py compare.py table1.py \
  table2.py figures.py paper_report.py) $(wildcard inputs/reference/*.csv)

# BRANCH=scan: one growth per size ratio and seed writes a restart at every phi of a grid
# (SCAN_<rho> = "lo hi" in steps of SCAN_STEP, plus hi + each of SCAN_FAR); a bisection over
# these branches finds the jamming point of that packing history, and the branches SCAN_OFFSETS
# grid steps above it and the far ones are relaxed (workflow/scan.py)
SCAN_STEP ?= 2.5e-4
SCAN_FAR ?= 0.01 0.02 0.04
SCAN_OFFSETS ?= 1 3 7 15
scan_far = $(shell awk -v hi=$(word 2,$(SCAN_$(1))) 'BEGIN{n=split("$(SCAN_FAR)",f," "); \
  for(k=1;k<=n;k++) printf "%.5g ", hi+f[k]}')
scan_grid = $(shell awk -v lo=$(word 1,$(SCAN_$(1))) -v hi=$(word 2,$(SCAN_$(1))) -v h=$(SCAN_STEP) \
  'BEGIN{n=int((hi-lo)/h+0.5); for(k=0;k<=n;k++) printf "%.5g ", lo+k*h}') $(call scan_far,$(1))
ifeq ($(BRANCH),scan)
$(foreach r,$(ALL_RHOS),$(if $(SCAN_$(r)),$(eval PHIS_$(r) := $(call scan_grid,$(r)))))
endif
# the area fractions of size ratio R: PHIS_R if the preset sets it, else PHIS; its seeds:
# SEEDS_R, else SEEDS
phis_for = $(or $(PHIS_$(1)),$(PHIS))
seeds_for = $(or $(SEEDS_$(1)),$(SEEDS))
ifeq ($(BRANCH),scan)
phis_key = $(shell printf '%s\n' $(sort $(call phis_for,$(1))) | md5sum | cut -c1-8)
run_dir = $(CAMPAIGN)/rho-$(1)/scan-$(call phis_key,$(1))/phi-$(2)/seed-$(3)
scan_of = $(CAMPAIGN)/rho-$(1)/scan-$(call phis_key,$(1))/seed-$(2)/scan.json
else ifeq ($(BRANCH),yes)
# branched runs are keyed by the phi list their growth stopped at
phis_key = $(shell printf '%s\n' $(sort $(call phis_for,$(1))) | md5sum | cut -c1-8)
run_dir = $(CAMPAIGN)/rho-$(1)/branch-$(call phis_key,$(1))/phi-$(2)/seed-$(3)
else ifeq ($(BRANCH),no)
run_dir = $(CAMPAIGN)/rho-$(1)/phi-$(2)/seed-$(3)
else
$(error BRANCH=$(BRANCH): allowed values are yes, no and scan)
endif
# the growth a branched relaxation starts from ("" for other runs)
growth_of = $(if $(filter yes,$(BRANCH)),$(CAMPAIGN)/rho-$(call path_word,$(1),rho)/branch-$(call path_word,$(1),branch)/seed-$(call path_word,$(1),seed)/growth/run.json)
# the run's own parameters from its folder name
run_args = rho=$(call path_word,$(1),rho) seed=$(call path_word,$(1),seed) phi=$(call path_word,$(1),phi) \
  $(if $(call growth_of,$(1)),restart_in=$(abspath $(dir $(call growth_of,$(1))))/restart.phi-$(call path_word,$(1),phi).bin)
growth_args = rho=$(call path_word,$(1),rho) seed=$(call path_word,$(1),seed) \
  phi=$(lastword $(sort $(call phis_for,$(call path_word,$(1),rho)))) \
  "branch_phis=$(sort $(call phis_for,$(call path_word,$(1),rho)))"
ifeq ($(BRANCH),scan)
# a scan's result is its scan.json, which lists the result.json of every run it made
results_of = $(foreach s,$(call seeds_for,$(1)),$(call scan_of,$(1),$(s)))
else
results_of = $(foreach p,$(call phis_for,$(1)),$(foreach s,$(call seeds_for,$(1)),$(call run_dir,$(1),$(p),$(s))/result.json))
endif
report_of = $(CAMPAIGN)/rho-$(1)/report/report.md
PAPER := $(CAMPAIGN)/paper
CAMPAIGN_RESULTS = $(foreach r,$(RHOS),$(call results_of,$(r)))
FIGURES := fig1_phi_c fig2_scaling fig3_relaxation fig4_tau_beta
RESULTS ?= results
RESULTS_DIR := $(RESULTS)/$(PRESET)
# "rho-1.4/phi-0.85/seed-1" -> 1.4, 0.85, 1
path_word = $(patsubst $(2)-%,%,$(filter $(2)-%,$(subst /, ,$(1))))

.PHONY: all help venv test test-fast clean-campaign rhos $(addprefix rho-,$(ALL_RHOS)) FORCE \
  campaign table1 table2 figures report status bench estimate slurm print-campaign plugin mutants

# the size ratios this invocation will run (for the up-front check)
RUN_RHOS := $(or $(patsubst rho-%,%,$(filter rho-%,$(MAKECMDGOALS))),$(if $(filter rhos campaign table1 table2 figures report,$(MAKECMDGOALS)),$(RHOS)),$(RHO))

all: rho-$(RHO)

## rho-R: simulate, analyse and report size ratio R (1.2 ... 2.4) over PHIS
$(addprefix rho-,$(ALL_RHOS)): rho-%: $$(call report_of,$$*)
	@echo "report: $(call report_of,$*)"

rho-%:
	@echo "error: no target rho-$*: the size ratios are $(ALL_RHOS) (make rho-1.4, ...)" >&2; exit 2

## rhos: the per-size-ratio reports of all RHOS
rhos: $(addprefix rho-,$(RHOS))

## campaign: every run of RHOS x PHIS (or PHIS_<rho>) x SEEDS, simulated and analysed
campaign: $$(CAMPAIGN_RESULTS)
## table1, table2, figures: the paper's Tables 1, 2 and Figures 1-4 from the campaign
table1: $(PAPER)/table1.md
	@cat $<
table2: $(PAPER)/table2.md
	@cat $<
figures: $(addprefix $(PAPER)/,$(addsuffix .png,$(FIGURES)))
## report: the reproduction report, also copied to results/<preset>/ (committed)
report: $(RESULTS_DIR)/report.md
	@echo "report: $(RESULTS_DIR)/report.md (made in $(PAPER))"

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

## test: the test suite (small systems; a few minutes on 2 cores)
test: $(VENV_STAMP) $(PLUGIN_LIB)
	$(PY) -m pytest -q

## mutants: the mutation check of the tests: every physics mutant of tests/mutants.py must make
##          one of its tests fail by an assertion (a few minutes); build/mutants/mutants.md
mutants: $(VENV_STAMP) $(PLUGIN_LIB)
	$(PY) -m workflow.mutants --out $(BUILD)/mutants

## test-fast: the tests that do not run LAMMPS
test-fast: $(VENV_STAMP)
	$(PY) -m pytest -q -m "not lammps and not slow"

## help: targets and variables
help:
	@echo "Targets:"
	@grep -hE '^## ' $(MAKEFILE_LIST) | sed 's/^## /  /'
	@echo
	@echo "Variables (preset $(PRESET) from $(PRESET_FILE); override on the command line):"
	@python3 -m workflow.params --make-help $(SIM_CONFIG)
	@printf '  %-12s %s\n' "PHIS" "target area fractions [$(PHIS)]" "RHO" "size ratio of 'make' [$(RHO)]" \
	  "SEED" "insertion seed [$(SEED)]" "GBIN" "bin width of g(xi) [$(GBIN)]" \
	  "NP" "MPI ranks per LAMMPS run [$(NP)]" "JOBS" "runs at once [$(JOBS)]" \
	  "BRANCH" "no, yes (branches of one growth) or scan (phi_c per packing) [$(BRANCH)]" \
	  "SEEDS" "insertion seeds of a campaign (SEEDS_<rho> per size ratio) [$(SEEDS)]" \
	  "VERBOSE" "yes: progress bars over the frames of each analysis [$(VERBOSE)]" \
	  "KEEP_GOING" "yes: a failed run is recorded and the campaign goes on [$(KEEP_GOING)]" \
	  "PRESET" "preset file inputs/presets/<name>.mk [$(PRESET)]" "BUILD" "output folder [$(BUILD)]"
	@echo
	@echo "Current campaign folder: $(CAMPAIGN)"

# ---- bookkeeping -----------------------------------------------------------------------------
# replace $@ by the shell's $tmp only if the content changed (a unique name per shell: several
# makes, e.g. cluster jobs, may share one campaign folder)
PUBLISH = if cmp -s $$tmp $@; then rm $$tmp; else mv $$tmp $@; fi
# the configuration a campaign was made with, rewritten only when it changes
# (every campaign parameter is validated here, before any run starts)
$(CAMPAIGN)/config.txt: FORCE
	@python3 -m workflow.params --check $(SIM_CONFIG) "RHO=$(RUN_RHOS)" "PHIS=$(PHIS)" \
	  $(foreach r,$(RUN_RHOS),"PHIS_$(r)=$(call phis_for,$(r))" "SEEDS_$(r)=$(call seeds_for,$(r))") "SEEDS=$(SEEDS)"
	@mkdir -p $(@D)
	@tmp=$@.$$$$.tmp; printf '%s\n' "PRESET=$(PRESET)" $(SIM_CONFIG) $(if $(filter yes scan,$(BRANCH)),BRANCH=$(BRANCH)) \
	  $(if $(PLUGIN_KEY),PLUGIN_KEY=$(PLUGIN_KEY)) > $$tmp; $(PUBLISH)
# the settings of the scans (the grid itself keys the scan-<key> folders; the offsets and far
# points decide which branches a scan relaxes)
$(CAMPAIGN)/scan.txt: FORCE | $(CAMPAIGN)/config.txt
	@tmp=$@.$$$$.tmp; printf '%s\n' "SCAN_STEP=$(SCAN_STEP)" "SCAN_FAR=$(SCAN_FAR)" "SCAN_OFFSETS=$(SCAN_OFFSETS)" \
	  $(foreach r,$(ALL_RHOS),"SCAN_$(r)=$(SCAN_$(r))") > $$tmp; $(PUBLISH)
$(CAMPAIGN)/analysis.txt: FORCE | $(CAMPAIGN)/config.txt
	@mkdir -p $(@D)
	@tmp=$@.$$$$.tmp; printf '%s\n' "GBIN=$(GBIN)" > $$tmp; $(PUBLISH)

# ---- one run: simulate, then analyse ---------------------------------------------------------
$(CAMPAIGN)/%/run.json: $(TEMPLATE) $(CAMPAIGN)/config.txt $$(call growth_of,$$*) | $(VENV_STAMP) $(PLUGIN_DEP)
	$(PY) -m workflow.run --out $(@D) --np $(NP) $(KEEP_GOING_FLAG) $(call run_args,$*) \
	  $(foreach v,$(SIM_VARS),$(v)=$($(v))) $(PLUGIN_ARG)

# the growth of a branched campaign: one per size ratio and seed, restarts at every phi
$(CAMPAIGN)/%/growth/run.json: $(TEMPLATE) $(CAMPAIGN)/config.txt | $(VENV_STAMP) $(PLUGIN_DEP)
	$(PY) -m workflow.run --out $(@D) --np $(NP) $(call growth_args,$*) \
	  $(foreach v,$(SIM_VARS),$(v)=$($(v))) $(PLUGIN_ARG)

# the scan of one growth: bisection for its jamming point, then the points above it
$(CAMPAIGN)/%/scan.json: $(CAMPAIGN)/%/growth/run.json $(RUN_ANALYSIS_SRC) workflow/scan.py \
  analysis/critical.py $(CAMPAIGN)/analysis.txt $(CAMPAIGN)/scan.txt | $(VENV_STAMP) $(PLUGIN_DEP)
	$(PY) -m workflow.scan --growth $(<D) --runs $(CAMPAIGN)/$(patsubst %/,%,$(dir $*)) \
	  --out $@ --np $(NP) $(KEEP_GOING_FLAG) --gbin $(GBIN) $(VERBOSE_FLAG) --offsets "$(SCAN_OFFSETS)" \
	  --analysis-code "$(RUN_ANALYSIS_SRC)" \
	  --always "$(call scan_far,$(call path_word,$*,rho))" \
	  rho=$(call path_word,$*,rho) seed=$(call path_word,$*,seed) $(foreach v,$(SIM_VARS),$(v)=$($(v))) \
	  $(PLUGIN_ARG)

$(CAMPAIGN)/%/result.json: $(CAMPAIGN)/%/run.json $(RUN_ANALYSIS_SRC) $(CAMPAIGN)/analysis.txt
	$(PY) -m analysis.run_analysis $(@D) --gbin $(GBIN) $(VERBOSE_FLAG)

# ---- report per size ratio -------------------------------------------------------------------
$(CAMPAIGN)/rho-%/report/report.md: $$(call results_of,$$*) $(REPORT_SRC)
	$(PY) -m analysis.report --out $(@D) --rho $* --campaign "$(CAMPAIGN)" \
	  $(call results_of,$*)

# ---- the paper's tables and figures over the whole campaign ---------------------------------
$(PAPER)/fits.json: $$(CAMPAIGN_RESULTS) $(PAPER_SRC)
	@mkdir -p $(@D)
	$(PY) -m analysis.reproduction --out $@ $(CAMPAIGN_RESULTS)
$(PAPER)/table%.md: $(PAPER)/fits.json
	$(PY) -m analysis.table$* $< $(@D)
$(PAPER)/fig%.png: $(PAPER)/fits.json
	$(PY) -m analysis.figures $< $(@D) fig$(firstword $(subst _, ,$*))
$(PAPER)/report.md: $(PAPER)/table1.md $(PAPER)/table2.md \
  $(addprefix $(PAPER)/,$(addsuffix .png,$(FIGURES))) $(CAMPAIGN)/config.txt
	$(PY) -m analysis.paper_report $(PAPER)/fits.json $(PAPER) $@ --settings $(CAMPAIGN)/config.txt
$(RESULTS_DIR)/report.md: $(PAPER)/report.md
	@mkdir -p $(@D)
	cp $(PAPER)/table1.md $(PAPER)/table1.csv $(PAPER)/table2.md $(PAPER)/table2.csv \
	  $(addprefix $(PAPER)/,$(addsuffix .png,$(FIGURES))) $(@D)/
	cp $< $@

## status: what has run, what is pending, what failed (for the goals' runs: RHOS x PHIS x SEEDS)
status:
	@python3 -m workflow.status $(CAMPAIGN) $(patsubst %/result.json,%,$(CAMPAIGN_RESULTS))

# ---- benchmarks and the cluster --------------------------------------------------------------
BENCH := $(BUILD)/bench
# the measured throughput that estimate and slurm use: the last make bench, else the committed one
BENCH_JSON ?= $(firstword $(wildcard $(BENCH)/bench.json) $(wildcard results/bench/bench.json))
# a finished scan or branched campaign whose cost bench accounts (BENCH_CAMPAIGN=build/quick-...)
BENCH_CAMPAIGN ?= $(shell MAKEFLAGS= $(MAKE) -s --no-print-directory print-campaign PRESET=quick BUILD=$(BUILD))
# the same campaign made with LAMMPS' pair_style granular, for the wall time of both (section 6;
# make campaign PRESET=quick PAIR=granular makes it)
BENCH_REFERENCE_CAMPAIGN ?= $(shell MAKEFLAGS= $(MAKE) -s --no-print-directory print-campaign PRESET=quick PAIR=granular BUILD=$(BUILD))
## bench: benchmarks, project against naive baselines side by side (about 15 min on an idle
##        2-core machine); results in $(BUILD)/bench/bench.md and bench.json
bench: $(VENV_STAMP) $(PLUGIN_LIB)
	rm -rf $(BENCH).tmp
	$(PY) -m workflow.bench --out $(BENCH).tmp --jobs $(JOBS) \
	  $(if $(wildcard $(BENCH_CAMPAIGN)/rho-*),--campaign $(BENCH_CAMPAIGN)) \
	  $(if $(wildcard $(BENCH_REFERENCE_CAMPAIGN)/rho-*),--reference-campaign $(BENCH_REFERENCE_CAMPAIGN))
	rm -rf $(BENCH) && mv $(BENCH).tmp $(BENCH)

# relaxation length assumed per run by estimate and slurm [t_u]; cores of one cluster node
RELAX_T ?= 1000
CORES_PER_NODE ?= 32
MAX_WALL_HOURS ?= 48
PARTITION ?=
CLUSTER_ARGS = --bench "$(BENCH_JSON)" --targets $(CAMPAIGN)/targets.txt --relax-t $(RELAX_T) \
  --cores-per-node $(CORES_PER_NODE) $(if $(filter scan,$(BRANCH)),--scan-phi $(lastword $(sort $(foreach r,$(RHOS),$(call phis_for,$(r))))))
$(CAMPAIGN)/targets.txt: FORCE | $(CAMPAIGN)/config.txt
	@tmp=$@.$$$$.tmp; printf '%s\n' $(CAMPAIGN_RESULTS) > $$tmp; $(PUBLISH)
## estimate: compute the campaign needs (core-hours, jobs, ranks) from measured throughput
estimate: $(CAMPAIGN)/targets.txt
	@test -n "$(BENCH_JSON)" || { echo "error: no bench.json: run make bench (or BENCH_JSON=...)" >&2; exit 2; }
	@$(PY) -m workflow.cluster estimate $(CLUSTER_ARGS) $(SIM_CONFIG)
## slurm: SLURM array job scripts for the campaign in $(CAMPAIGN)/slurm/ (submit.sh submits
##        them; make report with the same variables collects the results)
slurm: $(CAMPAIGN)/targets.txt
	@test "$(BRANCH)" != yes || { echo "error: BRANCH=yes shares one growth between jobs: use BRANCH=scan or BRANCH=no on a cluster" >&2; exit 2; }
	@test -n "$(BENCH_JSON)" || { echo "error: no bench.json: run make bench (or BENCH_JSON=...)" >&2; exit 2; }
	$(PY) -m workflow.cluster slurm $(CLUSTER_ARGS) --out $(CAMPAIGN)/slurm \
	  --max-wall-hours $(MAX_WALL_HOURS) $(if $(PARTITION),--partition $(PARTITION)) \
	  --make-args "$(MAKE_ARGS)" $(SIM_CONFIG)
# the variables a job passes to make to land in this very campaign folder
MAKE_ARGS := PRESET=$(PRESET) $(filter-out PRESET=% BENCH_JSON=% PARTITION=% MAX_WALL_HOURS=%,$(MAKEOVERRIDES))
## print-campaign: the campaign folder of these variables
print-campaign:
	@echo $(CAMPAIGN)

## clean-campaign: delete the current campaign folder (other campaigns are kept)
clean-campaign:
	rm -rf $(CAMPAIGN)

FORCE:
