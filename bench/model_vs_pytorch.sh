#!/usr/bin/env bash
# Side-by-side speed of our SRMT model (srmt_model bench) and the same model in PyTorch
# (bench/pytorch_model_bench.py), same machine, same thread count (1 and 2), both presets.
# Prints each figure and the ratio ours/PyTorch, and the GFLOP/s against the measured SGEMM
# peak. Usage: bench/model_vs_pytorch.sh [path/to/srmt_model] [seconds per figure]
# Environment: OMP_WAIT_POLICY (default PASSIVE), SRMT_TORCH_UNTUNED=1 (PyTorch with glibc's
# malloc defaults, for comparison with older figures), SRMT_BENCH_PRESETS (default "bottleneck lifelong"), SRMT_BENCH_THREADS
# (default "1 2"), SRMT_BENCH_CORE (default srmt), SRMT_BENCH_COMPUTE (default "fp32 bf16": our
# model's arithmetic for the encoder's Winograd products, one row each against the same
# PyTorch figure; PyTorch runs fp32), SRMT_TORCH_BLAS_DIR (a folder holding an
# optimised libblas.so.3, e.g. OpenBLAS's, put first on torch's LD_LIBRARY_PATH; by default
# Debian's openblas-pthread folder when libopenblas0-pthread is installed).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
exe=${1:-$root/build/release/common/model/cli/srmt_model}
secs=${2:-3}
presets=${SRMT_BENCH_PRESETS:-bottleneck lifelong}
threads=${SRMT_BENCH_THREADS:-1 2}
core=${SRMT_BENCH_CORE:-srmt}
computes=${SRMT_BENCH_COMPUTE:-fp32 bf16}
blas_dir=${SRMT_TORCH_BLAS_DIR:-/usr/lib/x86_64-linux-gnu/openblas-pthread}
# Idle OpenMP threads sleep instead of spinning (both sides), so a busy machine does not
# turn every barrier into a lost time slice.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
# PyTorch as a user who tunes it runs it: an optimised BLAS, and glibc's malloc told to keep
# its buffers (no mmap for big blocks, no trimming). Without the two malloc variables every
# call returns the large activation buffers to the kernel and pays their page faults again:
# measured side by side, that alone made PyTorch 2.5x slower in lifelong inference and 2.3x
# in training on 1 thread (docs/srmt-model.md). SRMT_TORCH_UNTUNED=1 measures PyTorch with glibc's defaults instead.
torch_env=(env)
if [[ "${SRMT_TORCH_UNTUNED:-0}" != 1 ]]; then
  torch_env+=(MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=68719476736)
fi
if [[ -e "$blas_dir/libblas.so.3" ]]; then
  torch_env+=("LD_LIBRARY_PATH=$blas_dir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}")
fi
echo "PyTorch side: $(/usr/bin/python3 -c 'import torch; print("torch", torch.__version__)' 2>/dev/null)," \
  "BLAS $([[ -e "$blas_dir/libblas.so.3" ]] && echo "$blas_dir/libblas.so.3" || echo "Debian's default")," \
  "malloc $([[ "${SRMT_TORCH_UNTUNED:-0}" != 1 ]] && echo "keeping its buffers (MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=64 GiB)" || echo "glibc defaults")," \
  "OMP_WAIT_POLICY=$OMP_WAIT_POLICY"

results=()
for p in $presets; do
  for t in $threads; do
    theirs=$(OMP_NUM_THREADS=$t OPENBLAS_NUM_THREADS=$t "${torch_env[@]}" /usr/bin/python3 \
      "$root/bench/pytorch_model_bench.py" --preset "$p" --core "$core" --threads "$t" \
      --seconds "$secs")
    for c in $computes; do
      ours=$("$exe" bench --preset "$p" --core "$core" --compute "$c" --threads "$t" \
        --seconds "$secs" --json)
      results+=("$ours" "$theirs")
    done
  done
done

printf '%s\n' "${results[@]}" | /usr/bin/python3 "$root/bench/print_ratios.py"
