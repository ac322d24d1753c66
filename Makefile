# The README's commands. Everything the project needs is installed from here.
VENV   ?= .venv
PY     := $(VENV)/bin/python
export VIRTUAL_ENV := $(abspath $(VENV))

.PHONY: demo test bench build lint rust-test py-test docs clean fuzz reproduce wheel wheel-test

$(PY):
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q "maturin>=1.5,<2.0"

# One release build of the extension, installed into the venv with the test extras.
# (The module is abi3: a per-version copy left by an older build would shadow it.)
build: $(PY)
	rm -f python/iavoid/_native.cpython-*.so
	$(VENV)/bin/maturin develop --release --extras test,sim,mc,dask,env,docs -q

demo: build
	$(PY) -m iavoid demo

lint: $(PY)
	cargo fmt --all --check
	cargo clippy --workspace --all-targets -- -D warnings
	cargo clippy -p iavoid --all-targets --features python -- -D warnings
	RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps -q

# Property tests use fixed seeds here so CI cannot fail by luck of the draw;
# run `cargo test` / `pytest` directly to explore fresh random cases.
rust-test:
	PROPTEST_RNG_SEED=1788 cargo test --workspace
	# The Python boundary's own Rust unit tests (buffer pool) need the feature.
	cargo test -q -p iavoid --features python --lib python::
	# The portable (no-FMA, Dekker) interval build, in its own target dir so
	# the default build's artefacts stay valid.
	RUSTFLAGS="-C target-feature=-fma" CARGO_TARGET_DIR=target/portable \
		PROPTEST_RNG_SEED=1788 cargo test -q -p iavoid-interval

py-test: build
	$(VENV)/bin/ruff check python tests benches
	$(VENV)/bin/ruff format --check python tests benches
	$(VENV)/bin/mypy
	HYPOTHESIS_PROFILE=ci $(PY) -m pytest -q

# The release artefacts: one abi3 wheel (every CPython >= 3.9) and the sdist.
# After `make build` this reuses its release artefacts (same cargo flags): no
# second Rust build. maturin checks the wheel's glibc symbols and tags it with
# the oldest manylinux policy it meets on this host; for manylinux2014 (glibc
# 2.17) from any host: pip install ziglang, WHEEL_FLAGS="--zig --compatibility
# manylinux2014" (its own target triple: a full release build of its own).
WHEELS ?= target/wheels
WHEEL_FLAGS ?=
wheel: $(PY)
	rm -f $(WHEELS)/iavoid-*
	$(VENV)/bin/maturin build --release --out $(WHEELS) $(WHEEL_FLAGS)
	$(VENV)/bin/maturin sdist --out $(WHEELS)

# The wheel just built, installed with pip into a fresh venv: the README example verbatim.
wheel-test: wheel
	IAVOID_WHEEL="$$(ls $(WHEELS)/iavoid-*.whl)" IAVOID_SDIST="$$(ls $(WHEELS)/iavoid-*.tar.gz)" \
		$(PY) -m pytest -q tests/test_wheel.py

test: lint rust-test py-test docs wheel-test

# The documentation site, into target/site: its figures and tables come from running
# the code (docs/hooks/generate.py); --strict fails on any warning or broken link
# (not with -q, which hides the warnings that --strict counts).
docs: build
	NO_MKDOCS_2_WARNING=1 $(PY) -m mkdocs build --strict

bench: build
	cargo bench -p iavoid-benches
	$(PY) benches/compare_pyrvo.py
	RAYON_NUM_THREADS=1 $(PY) benches/python_overhead.py
	$(PY) benches/python_overhead.py
	$(PY) benches/memory.py
	$(PY) benches/compat_speed.py

# The thesis's Monte-Carlo tables beside ours: report/README.md (RUNS=50 for a quick look).
RUNS ?= 1000
reproduce: build
	$(PY) -m iavoid reproduce --runs $(RUNS) --out report

clean:
	rm -rf $(VENV) target

# Coverage-guided fuzzing (not part of `make test`: needs cargo-fuzz and the
# nightly flags that RUSTC_BOOTSTRAP unlocks on stable). FUZZ_SECONDS per target.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS := $(basename $(notdir $(wildcard fuzz/fuzz_targets/*.rs)))
fuzz:
	command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz
	cd fuzz && for t in $(FUZZ_TARGETS); do \
	  RUSTC_BOOTSTRAP=1 cargo fuzz run -O -a -s none $$t -- \
	    -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 || exit 1; \
	done

