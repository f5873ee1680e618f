# Dexter driver suite: set-up, tests, run, benchmarks — without a ROS install.
#
# ROS 2 Jazzy comes from its PyPI wheels into .venv, which is then also the ROS prefix the
# interface packages are built and installed into: dexter_interfaces, and the copies in
# interfaces/ of the upstream packages the wheels lack (tf2_msgs, control_msgs,
# simulation_interfaces; each only when the prefix does not provide it already). Each step
# leaves a stamp file in .venv/ so that a second `make` is a quick no-op; deleting .venv redoes
# everything.
#
#   make setup   .venv + requirements + interface packages + `pip install -e .`
#   make test    setup, then the test suite
#   make run     setup, then `dexter up`: the suite (driver, planner, controller) until Ctrl-C
#                (RUN_ARGS is passed to it, e.g. RUN_ARGS=--fast or RUN_ARGS='--ros-args -p config:=x.yaml')
#   make bench   setup + requirements-bench.txt, then every bench/bench_*.py
#   make docs    setup, then the README's pictures (docs/*.png) made by `dexter plot` and `dexter snapshot`
#   make clean   build tree, egg-info, caches, build stamps (keeps .venv's pip packages)
#   make distclean  clean + .venv
#
# With a real ROS 2 Jazzy install use colcon instead (see README).

PYTHON ?= python3.11
VENV   ?= .venv
JOBS   ?= 2

VPY      := $(VENV)/bin/python
VPIP     := $(VPY) -m pip
ABS_VENV := $(abspath $(VENV))
BUILD    := build
STAMPS   := $(VENV)/.stamps

# DDS traffic stays on loopback unless the user says otherwise (DESIGN: Networking).
ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
export ROS_AUTOMATIC_DISCOVERY_RANGE

# Interface packages, in build order (each waits for the one before: no parallel writes into
# .venv). IFACE_DIR_<pkg> is the source; IFACE_COPIES are the copies of upstream packages,
# built only where the prefix lacks the package (see iface_foreign below).
IFACE_PKGS   := tf2_msgs control_msgs simulation_interfaces dexter_interfaces
IFACE_COPIES := tf2_msgs control_msgs simulation_interfaces
IFACE_DIR_tf2_msgs              := interfaces/tf2_msgs
IFACE_DIR_control_msgs          := interfaces/control_msgs
IFACE_DIR_simulation_interfaces := interfaces/simulation_interfaces
IFACE_DIR_dexter_interfaces     := dexter_interfaces
IFACE_CMAKE  := interfaces/cmake/dexter_fix_imported_includes.cmake
IFACE_STAMPS := $(IFACE_PKGS:%=$(STAMPS)/iface-%.stamp)
# The marker that tells our copies from anybody else's: the maintainer line of their package.xml.
IFACE_MARK   := <maintainer email="maintainers@dexter-robotics.org">

# Source files whose change triggers a rebuild (directories too, so deletions count).
$(foreach p,$(IFACE_PKGS),$(eval \
  IFACE_SRCS_$(p) := $(shell find $(IFACE_DIR_$(p)) -not -path '*/__pycache__*' 2>/dev/null)))
_iface_prev :=
$(foreach p,$(IFACE_PKGS),$(eval IFACE_AFTER_$(p) := $(_iface_prev))\
  $(eval _iface_prev := $(STAMPS)/iface-$(p).stamp))
PKG_SRCS   := $(wildcard setup.py setup.cfg pyproject.toml package.xml resource/dexter config/*.yaml dexter_driver/hardware/*.c)

.DEFAULT_GOAL := setup
.PHONY: setup venv requirements interfaces install test run bench docs clean distclean help

help:
	@sed -n 's/^#   \(make .*\)/\1/p' $(firstword $(MAKEFILE_LIST))

setup: $(STAMPS)/interfaces.stamp $(STAMPS)/install.stamp

venv: $(VPY)
requirements: $(STAMPS)/requirements.stamp
interfaces: $(STAMPS)/interfaces.stamp
install: $(STAMPS)/install.stamp

$(VPY):
	@command -v $(PYTHON) >/dev/null || { \
	  echo "error: $(PYTHON) not found; install CPython 3.10-3.13 or run make PYTHON=python3.X" >&2; \
	  exit 1; }
	$(PYTHON) -m venv $(VENV)
	$(VPIP) install --upgrade pip

$(STAMPS)/requirements.stamp: requirements.txt | $(VPY)
	$(VPIP) install -r requirements.txt "setuptools>=64" wheel
	@mkdir -p $(STAMPS) && touch $@

# iface_foreign(pkg): non-empty when pkg is one of the copies and the prefix already has a
# package of that name that is not ours (an ament index entry, share/<pkg>/package.xml or an
# importable Python package, without our marker in share/<pkg>/package.xml). Evaluated when the
# recipe runs, so after the requirements are installed.
iface_foreign = $(if $(filter $(1),$(IFACE_COPIES)),$(shell \
  x=$(ABS_VENV)/share/$(1)/package.xml; \
  if [ -f $$x ] && grep -qF '$(IFACE_MARK)' $$x; then exit 0; fi; \
  if [ -e $(ABS_VENV)/share/ament_index/resource_index/packages/$(1) ] || [ -f $$x ] || \
     (cd / && env -u PYTHONPATH $(ABS_VENV)/bin/python -c \
       'import importlib.util, sys; sys.exit(importlib.util.find_spec("$(1)") is None)' \
       2>/dev/null); then echo yes; fi))

# iface_build(pkg, source dir): plain CMake against the venv as ROS prefix. A sourced ROS
# environment must not leak in. A build tree configured for another checkout or venv is thrown
# away first. The last line imports every interface kind the package has.
define iface_build
@c=$(BUILD)/$(1)/CMakeCache.txt; if [ -f $$c ] && ! { \
    grep -qxF 'CMAKE_INSTALL_PREFIX:PATH=$(ABS_VENV)' $$c && \
    grep -qxF 'CMAKE_HOME_DIRECTORY:INTERNAL=$(CURDIR)/$(2)' $$c; }; then \
  echo "removing stale $(BUILD)/$(1)"; rm -rf $(BUILD)/$(1); fi
env -u AMENT_PREFIX_PATH -u CMAKE_PREFIX_PATH -u COLCON_PREFIX_PATH \
  cmake -S $(2) -B $(BUILD)/$(1) \
    -DCMAKE_PREFIX_PATH=$(ABS_VENV) -DCMAKE_INSTALL_PREFIX=$(ABS_VENV) \
    -DPython3_EXECUTABLE=$(ABS_VENV)/bin/python -DCMAKE_BUILD_TYPE=Release \
    -DBUILD_TESTING=OFF
env -u AMENT_PREFIX_PATH -u CMAKE_PREFIX_PATH cmake --build $(BUILD)/$(1) -j$(JOBS)
cmake --install $(BUILD)/$(1) > $(BUILD)/$(1)/install.log
cd / && $(ABS_VENV)/bin/python -c 'import importlib, sys; [importlib.import_module(m) for m in sys.argv[1:]]' \
  $(foreach k,msg srv action,$(if $(wildcard $(2)/$(k)),$(1).$(k)))
endef

# One rule for every interface package; the order-only prerequisite keeps them one at a time.
.SECONDEXPANSION:
$(STAMPS)/iface-%.stamp: $(STAMPS)/requirements.stamp $(IFACE_CMAKE) $$(IFACE_SRCS_$$*) \
    | $$(IFACE_AFTER_$$*)
	$(if $(call iface_foreign,$*),\
	  @echo "$*: $(VENV) already provides it (not the copy in $(IFACE_DIR_$*)); not built",\
	  $(call iface_build,$*,$(IFACE_DIR_$*)))
	@mkdir -p $(STAMPS) && touch $@

$(STAMPS)/interfaces.stamp: $(IFACE_STAMPS)
	@mkdir -p $(STAMPS) && touch $@

# The package does not depend on the interfaces' build, only runs after it (no parallel
# writes into .venv).
$(STAMPS)/install.stamp: $(STAMPS)/requirements.stamp $(PKG_SRCS) | $(STAMPS)/interfaces.stamp
	@[ -f setup.py ] || [ -f pyproject.toml ] || { \
	  echo "error: no setup.py or pyproject.toml at the repository root" >&2; exit 1; }
	$(VPIP) install --no-build-isolation -e .
	@mkdir -p $(STAMPS) && touch $@

$(STAMPS)/bench-requirements.stamp: requirements-bench.txt $(STAMPS)/requirements.stamp
	$(VPIP) install -r requirements-bench.txt
	@mkdir -p $(STAMPS) && touch $@

test: setup
	$(VPY) -m pytest -q test

run: setup
	$(VENV)/bin/dexter up $(RUN_ARGS)

docs: setup
	$(VPY) scripts/make_docs.py --out docs

bench: setup $(STAMPS)/bench-requirements.stamp
	@set -u; failed=""; found=0; \
	for f in bench/bench_*.py; do \
	  [ -f "$$f" ] || continue; found=1; \
	  echo "=== $$f"; \
	  $(VPY) "$$f" || failed="$$failed $$f"; \
	done; \
	[ $$found = 1 ] || echo "no bench/bench_*.py found"; \
	if [ -n "$$failed" ]; then echo "failed:$$failed" >&2; exit 1; fi

clean:
	rm -rf $(BUILD) *.egg-info .pytest_cache
	rm -f $(STAMPS)/interfaces.stamp $(STAMPS)/iface-*.stamp $(STAMPS)/install.stamp
	find . -path ./$(VENV) -prune -o -name __pycache__ -type d -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV)
