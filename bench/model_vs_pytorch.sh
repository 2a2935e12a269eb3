#!/usr/bin/env bash
# Side-by-side speed of our SRMT model (srmt_model bench) and the same model in PyTorch
# (bench/pytorch_model_bench.py), same machine, same thread count (1 and 2), both presets.
# Prints each figure and the ratio ours/PyTorch, and the GFLOP/s against the measured SGEMM
# peak. Usage: bench/model_vs_pytorch.sh [path/to/srmt_model] [seconds per figure]
# Environment: OMP_WAIT_POLICY (default PASSIVE), SRMT_BENCH_PRESETS (default "bottleneck lifelong"), SRMT_BENCH_THREADS
# (default "1 2"), SRMT_BENCH_CORE (default srmt), SRMT_TORCH_BLAS_DIR (a folder holding an
# optimised libblas.so.3, e.g. OpenBLAS's, put first on torch's LD_LIBRARY_PATH; by default
# Debian's openblas-pthread folder when libopenblas0-pthread is installed).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
exe=${1:-$root/build/release/common/srmt/cli/srmt_model}
secs=${2:-3}
presets=${SRMT_BENCH_PRESETS:-bottleneck lifelong}
threads=${SRMT_BENCH_THREADS:-1 2}
core=${SRMT_BENCH_CORE:-srmt}
blas_dir=${SRMT_TORCH_BLAS_DIR:-/usr/lib/x86_64-linux-gnu/openblas-pthread}
# Idle OpenMP threads sleep instead of spinning (both sides), so a busy machine does not
# turn every barrier into a lost time slice.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
torch_env=()
if [[ -e "$blas_dir/libblas.so.3" ]]; then
  torch_env=(env "LD_LIBRARY_PATH=$blas_dir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}")
fi

results=()
for p in $presets; do
  for t in $threads; do
    ours=$("$exe" bench --preset "$p" --core "$core" --threads "$t" --seconds "$secs" --json)
    theirs=$(OMP_NUM_THREADS=$t OPENBLAS_NUM_THREADS=$t "${torch_env[@]}" /usr/bin/python3 \
      "$root/bench/pytorch_model_bench.py" --preset "$p" --core "$core" --threads "$t" \
      --seconds "$secs")
    results+=("$ours" "$theirs")
  done
done

printf '%s\n' "${results[@]}" | /usr/bin/python3 "$root/bench/print_ratios.py"
