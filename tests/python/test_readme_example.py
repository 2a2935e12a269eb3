"""The README's Python example (the python block of "From Python") runs as written from the
repository root and prints what it says it prints."""
import os
import re
import subprocess
import sys


def test_readme_python_example_runs(source_dir):
    text = (source_dir / "README.md").read_text()
    section = text[text.index("### From Python"):]
    block = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    env = dict(os.environ, PYTHONPATH=os.environ.get("SRMT_PYTHON_DIR", "build/release/python"))
    run = subprocess.run([sys.executable, "-c", block], cwd=source_dir, env=env,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[0].startswith("pibt ") and float(lines[0].split()[1]) > 0
    assert lines[1].startswith("SRMT {") and "avg_throughput" in lines[1]
