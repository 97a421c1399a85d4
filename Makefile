# triple-gail: two commands matter, `make demo` and `make test`. Every target installs what it
# needs on a fresh machine (scripts/setup.sh) and is safe to run again.
SHELL := /bin/bash
.DEFAULT_GOAL := demo
PORT ?= 8080

.PHONY: setup-wasm setup-browser pkg site demo test lint test-native test-gpu test-wasm test-js bench fuzz stress fmt

setup-wasm:
	@scripts/setup.sh wasm

setup-browser:
	@scripts/setup.sh browser

## pkg: the wasm package (wasm-pack, --target web, release) into pkg/
pkg: setup-wasm
	wasm-pack build --target web --release --out-dir pkg

## demo: build pkg/, then serve www/ and pkg/ on http://127.0.0.1:$(PORT)/
demo: pkg
	node scripts/serve.mjs $(PORT)

## test: every test: lints, native, the gpu feature, wasm under Node, the npm import and its types,
## the page in Chromium; each stage's time at the end
test:
	@scripts/test.sh lint test-native test-gpu test-wasm test-js

## lint: formatting, clippy natively and for wasm32, rustdoc, all with warnings as errors. The
## wasm32 clippy has the gpu feature on: that checks the gpu build for wasm32 (make test-gpu
## builds and runs it natively), and wasm32 has no code of its own without the feature (the
## featureless code is linted natively and built for wasm32 by test-wasm and pkg)
lint: setup-wasm
	cargo fmt --check
	cargo clippy --all-targets -- -D warnings
	cargo clippy --target wasm32-unknown-unknown --all-targets --features gpu,ndarray -- -D warnings
	RUSTDOCFLAGS="-D warnings" cargo doc --no-deps

test-native:
	cargo test --release

## test-gpu: the gpu feature (burn's wgpu backend) natively: the CPU stays the default in it (no
## GPU here: a GPU request is an error that says why); lint checks it for wasm32. Its own
## unoptimised profile on purpose: running the native tests once with the features instead took
## 18 minutes to build here (wgpu, cubecl and its kernels at opt-level 3), against about 4 for
## this profile beside the featureless release build; with the wgpu stack at opt-level 0 in
## that one build it was still compiling after 21 minutes (burn-dispatch instantiates every
## backend's ops in itself, at the CPU path's opt-level)
test-gpu:
	cargo test --profile gpu-test --features gpu,ndarray --lib nn::compute

test-wasm: setup-wasm
	MIN_WASM_TESTS=12 scripts/wasm-test.sh

## site: a self-contained static site in target/site (page, package, pretrained model; relative paths)
site: pkg
	rm -rf target/site
	mkdir -p target/site/pkg
	cp -r www target/site/www
	cp pkg/triple_gail.js pkg/triple_gail_bg.wasm pkg/triple_gail.d.ts pkg/package.json target/site/pkg/
	cp LICENSE* target/site/ 2>/dev/null || true
	printf '<!doctype html><meta charset="utf-8"><link rel="icon" href="data:,"><meta http-equiv="refresh" content="0; url=www/"><a href="www/">triple-gail</a>\n' > target/site/index.html

test-js: site setup-browser
	node --test tests/js/
	tests/js/node_modules/.bin/tsc -p tests/js

## fuzz: 150,000 seeded native cases (25,000 each of NGSIM text, model files, re-sealed model
## records, demonstration-set bytes, configs, actions), then 2,000 re-sealed model files and
## demonstration sets each in the wasm build (where a panic aborts); zero panics
fuzz: setup-wasm
	FUZZ_CASES=25000 cargo test --release --test fuzz -- --nocapture
	FUZZ_CASES=2000 MIN_WASM_TESTS=12 scripts/wasm-test.sh

## stress: 10,000 reactive episodes across densities 5-80 and resets from every demonstration
stress:
	STRESS_EPISODES=10000 cargo test --release --test stress -- --nocapture

## bench: simulator and training throughput, natively and in wasm under Node, with ratios
bench: pkg setup-browser
	@cargo build --release --quiet
	@echo "simulator, native:"; target/release/triple-gail bench sim --json | tee target/bench-native.json
	@echo "simulator, wasm (node):"; node scripts/bench-wasm.mjs sim | tee target/bench-wasm.json
	@bash scripts/setup.sh highway-env
	@echo "simulator baseline, highway-env (python):"; target/highway-env/bin/python scripts/bench-highway-env/bench.py 10 | tee target/bench-highway-env.json
	@echo "mini-rts, native:"; target/release/triple-gail bench rts --json | tee target/bench-rts.json
	@echo "mini-rts, wasm (node):"; node scripts/bench-wasm.mjs rts 200 | tee target/bench-rts-wasm.json
	@echo "training (web preset), native:"; target/release/triple-gail bench train --preset web --json | tee target/bench-train-native.json
	@echo "training (web preset), wasm (node):"; node scripts/bench-wasm.mjs train web 3 | tee target/bench-train-wasm.json
	@echo "training (web preset): flex against ndarray in one run (a build with the ndarray feature):"; cargo run --release --quiet --features ndarray -- bench train --preset web --against ndarray --json | tee target/bench-train-ndarray.json
	@echo "training (web preset), mini-rts, native:"; target/release/triple-gail bench train --task rts --preset web --json | tee target/bench-train-rts.json
	@npm ci --prefix scripts/bench-tfjs --no-audit --no-fund --silent
	@echo "the web policy's training steps, ours (wasm) against TensorFlow.js's wasm backend (node):"; node scripts/bench-tfjs/bench.mjs | tee target/bench-tfjs.json
	@echo "long run, wasm (node): 300 web-preset iterations"; node scripts/bench-wasm.mjs memory 300 | tee target/bench-memory.json
	@echo "long run, the page's Worker in Chromium: 300 web-preset iterations"; node scripts/bench-page-memory.mjs 300 | tee target/bench-page-memory.json
	@node scripts/bench-summary.mjs

fmt:
	cargo fmt
