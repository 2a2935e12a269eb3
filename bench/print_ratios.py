#!/usr/bin/python3
"""Reads alternating JSON lines (ours, PyTorch) from stdin and prints figures and ratios."""
import json
import sys

rows = [json.loads(line) for line in sys.stdin if line.strip()]
print("torch BLAS:", rows[1]["blas"] if len(rows) > 1 else "?")
head = ("preset", "compute", "thr", "infer ours", "torch", "ratio", "train ours", "torch", "ratio",
        "GFLOP/s inf", "train", "SGEMM peak ours/torch")
print("{:10s} {:7s} {:>3s} | {:>11s} {:>9s} {:>6s} | {:>10s} {:>9s} {:>6s} | {:>11s} {:>6s} {:>22s}".format(*head))
for ours, th in zip(rows[0::2], rows[1::2]):
    ri = ours["infer_agent_steps_per_s"] / th["infer_agent_steps_per_s"]
    rt = ours["train_samples_per_s"] / th["train_samples_per_s"]
    print("{:10s} {:7s} {:3d} | {:11.0f} {:9.0f} {:5.2f}x | {:10.0f} {:9.0f} {:5.2f}x | {:11.1f} {:6.1f} {:>10.1f}/{:<11.1f}".format(
        ours["preset"], ours.get("compute", "fp32"), ours["threads"], ours["infer_agent_steps_per_s"], th["infer_agent_steps_per_s"], ri,
        ours["train_samples_per_s"], th["train_samples_per_s"], rt, ours["infer_gflops"], ours["train_gflops"],
        ours["matmul_peak_gflops"], th["matmul_peak_gflops"]))

print("per CPU second of each process (robust to a busy machine; with 2 threads it measures")
print("efficiency, not speed):")
print("{:10s} {:7s} {:>3s} | {:>11s} {:>9s} {:>6s} | {:>10s} {:>9s} {:>6s}".format(*head[:9]))
for ours, th in zip(rows[0::2], rows[1::2]):
    ri = ours["infer_agent_steps_per_cpu_s"] / th["infer_agent_steps_per_cpu_s"]
    rt = ours["train_samples_per_cpu_s"] / th["train_samples_per_cpu_s"]
    print("{:10s} {:7s} {:3d} | {:11.0f} {:9.0f} {:5.2f}x | {:10.0f} {:9.0f} {:5.2f}x".format(
        ours["preset"], ours.get("compute", "fp32"), ours["threads"], ours["infer_agent_steps_per_cpu_s"], th["infer_agent_steps_per_cpu_s"], ri,
        ours["train_samples_per_cpu_s"], th["train_samples_per_cpu_s"], rt))
