#!/usr/bin/env bash
# When data-parallel training pays, for one experiment config (default the paper's lifelong
# model, deploy/configs/lifelong-mazes.yaml): measures on this machine
#   - one rank's training samples per CPU second (srmt_model bench, 1 thread, the config's
#     model, fp32), and
#   - per rank, the CPU seconds and wall time of a minibatch's ordered gradient sum and of a
#     minibatch's share of the experience broadcast, between 2 ranks on 2 network-namespace
#     hosts over TCP (bench_data_parallel under mpirun; a veth link, so the wall time is this
#     machine's TCP stack, not a wire),
# then prints, for ranks of C cores on links of 1, 10 and 100 Gb/s, the minibatch time alone
# and on N ranks (compute / N plus the transfers at the link's speed: the chain's N-1 hops and
# a broadcast tree of log2 N hops for the gradients, the tree for the experience) and the
# speedup. Needs root (ip netns) and OpenMPI.
# Usage: bench/data_parallel.sh [BUILD_DIR] [CONFIG] [CORES_PER_RANK,...]   (default 2,16)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/release}
config=${2:-$root/deploy/configs/lifelong-mazes.yaml}
cores=${3:-2,16}
[[ $(id -u) -eq 0 ]] || { echo "data_parallel.sh: needs root (ip netns)" >&2; exit 2; }
command -v mpirun > /dev/null || { echo "data_parallel.sh: no mpirun (deploy/install-deps.sh)" >&2; exit 2; }
preset=$(sed -n 's/^ *preset: *\([a-z_]*\).*/\1/p' "$config" | head -1)
work=$(mktemp -d /tmp/srmt-dpbench.XXXXXX)
tag=$$
prefix="10.$((100 + tag % 100)).$((tag / 100 % 250 + 1))"
source "$root/tests/multihost/netns_hosts.sh"
trap 'netns_delete_all; rm -rf "$work"' EXIT
sw="srmt${tag}bsw" h0="srmt${tag}b0" h1="srmt${tag}b1"
netns_switch "$sw"
netns_join "$sw" "$h0" "$prefix.1"
netns_join "$sw" "$h1" "$prefix.2"
cat > "$work/agent" << EOF
#!/bin/sh
host=\$1; shift
case "\$host" in $prefix.2) exec ip netns exec $h1 /bin/sh -c "\$*" ;; esac
exec /bin/sh -c "\$*"
EOF
chmod +x "$work/agent"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
echo "CPU: $(sed -n 's/^model name\s*: //p' /proc/cpuinfo | head -1), $(nproc) cores"
echo "model: preset $preset of $config"
"$build/common/model/cli/srmt_model" bench --preset "$preset" --threads 1 --no-infer --json \
  --seconds 20 > "$work/model.json"
ip netns exec "$h0" mpirun -n 2 --host "$prefix.1:1,$prefix.2:1" --mca plm_rsh_agent "$work/agent" \
  --mca btl tcp,self --mca btl_tcp_if_include "$prefix.0/24" --mca oob_tcp_if_include "$prefix.0/24" \
  -x PATH "$build/bench/bench_data_parallel" --config "$config" --repeat 7 \
  > "$work/comm.json"
python3 - "$work/model.json" "$work/comm.json" "$cores" << 'EOF'
import json, math, sys
model = json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])
ranks = [json.loads(l) for l in open(sys.argv[2]) if l.startswith("{")]
core_counts = [int(c) for c in sys.argv[3].split(",")]
r0 = next(r for r in ranks if r["rank"] == 0)
per_cpu = model["train_samples_per_cpu_s"]
mb = r0["minibatch_samples"]
g, e = r0["gradient_bytes"], r0["minibatch_experience_bytes"]
sum_cpu = max(r["sum_cpu_s"] for r in ranks)
exp_cpu = max(r["minibatch_experience_cpu_s"] for r in ranks)
compute_cpu = mb / per_cpu
print(f"one rank: {per_cpu:.1f} training samples per CPU second (srmt_model bench, 1 thread)")
print(f"minibatch of {mb} samples: {compute_cpu:.1f} CPU s of training")
print(f"per rank and minibatch, 2 ranks over TCP between namespaces: gradient sum "
      f"({g/1e6:.1f} MB) {sum_cpu:.3f} CPU s, {r0['sum_wall_s']:.3f} s wall; experience share "
      f"({e/1e6:.1f} MB) {exp_cpu:.3f} CPU s, {r0['minibatch_experience_wall_s']:.3f} s wall")
print(f"communication per CPU second of training: {(sum_cpu + exp_cpu) / compute_cpu:.4f} CPU s")
for cores in core_counts:
    print(f"\nranks of {cores} cores ({cores * per_cpu:.0f} samples/s each, assuming linear "
          f"scaling over cores); seconds per minibatch on N ranks (speedup over one rank):")
    alone = mb / (cores * per_cpu)
    print(f"{'link':>10} | " + " | ".join(f"N={n:<17}" for n in (2, 4, 8, 16)))
    for gbps in (1, 10, 100):
        bw = gbps * 1e9 / 8
        cells = []
        for n in (2, 4, 8, 16):
            hops_tree = math.ceil(math.log2(n))
            comm = ((n - 1) + hops_tree) * g / bw + hops_tree * e / bw + sum_cpu + exp_cpu
            t = alone / n + comm
            cells.append(f"{t:7.2f} s ({alone / t:4.1f}x)")
        print(f"{gbps:>5} Gb/s | " + " | ".join(f"{c:<19}" for c in cells))
    print(f"(one rank alone: {alone:.2f} s per minibatch)")
EOF
