#!/usr/bin/env bash
# Regenerates every figure in figures/ with its data file (about 7 minutes on two
# cores, most of it the bistable Fig. 3, the grids table and the Monte Carlo run of the
# multi-element figure):
#
#   bash tools/figures.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
b=target/release/bifur
$b diagram --ramp --out figures/fig2.svg --json figures/fig2.json
$b curve --param k6 --from 2.1674e6 --to 3.2526e6 --at 2.5e6,2.71e6,3e6 --json figures/curve_k6.json --out figures/curve_k6.svg
$b curve --param D2 --from 23348.4 --to 35051.6 --at 26000,29200,32000 --json figures/curve_D2.json --out figures/curve_D2.svg
$b curve --param lambda --from 0.03 --to 0.25 --points 45 --json figures/curve_lambda.json --out figures/curve_lambda.svg
$b simulate --v 70 --t-end 30 --dt 0.01 --x0 0.001,0,0,0 --out figures/simulate_v70.svg --csv figures/simulate_v70.csv
$b table1 --out-dir figures
$b uq-figures --out-dir figures
$b gpc --out figures/fig3.svg --json figures/fig3.json
$b gpc --v 64 --x0 0.008,0,0,0 --t-end 20 --dt-out 0.02 --out figures/fig3_bistable_v64.svg --json figures/fig3_bistable_v64.json
$b risk --risk 1e-3 --json figures/risk.json --out figures/risk.svg
$b reliability --speeds 56:62:0.5 --risk 1e-6 --compare --json figures/reliability.json --out figures/reliability.svg
$b sensitivity --json figures/sensitivity.json --out figures/sensitivity.svg
$b grids --out-dir figures
# The multi-element study of a wide conicity against 20,000 direct Monte Carlo samples
# (the Monte Carlo run takes about 3 minutes of the total).
$b uq --method mc --samples 20000 --uncertain lambda --inputs examples/inputs/conicity.toml --json target/conicity_mc.json
$b uq --method multi-element --uncertain lambda --inputs examples/inputs/conicity.toml --tolerance 1e-4 --json target/conicity_me.json --out figures/multi_element.svg --compare target/conicity_mc.json
