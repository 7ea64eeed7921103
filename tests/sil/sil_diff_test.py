#!/usr/bin/python3
"""tools/sil-diff: equal runs pass, a figure moved by more than the tolerance fails and is
named, a moved trace column is reported, bad directories get exit 2 naming the file."""
import json
import subprocess
import sys
import tempfile
from pathlib import Path

TOOL = Path(__file__).resolve().parents[2] / "tools" / "sil-diff"
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print(f"FAILED: {what}", file=sys.stderr)


def write(d, summary, trace):
    d.mkdir(parents=True)
    (d / "summary.json").write_text(json.dumps(summary))
    if trace is not None:
        (d / "trace.csv").write_text(trace)


def run(*args):
    return subprocess.run([str(TOOL), *map(str, args)], capture_output=True, text=True)


summary = {"ticks": 3, "max_abs_error_rad": [2.5e-5, 1.0e-5], "riccati": "paper-forward", "faults": 0}
trace = "t_s,V_1\n0,1.5\n0.001,-2.0\n0.002,0.0\n"
with tempfile.TemporaryDirectory() as tmp:
    t = Path(tmp)
    write(t / "a", summary, trace)
    write(t / "same", summary, trace)
    r = run(t / "a", t / "same")
    check(r.returncode == 0 and "0 of 5 fields differ" in r.stdout, f"equal runs: {r.returncode} {r.stdout}")

    near = json.loads(json.dumps(summary))
    near["max_abs_error_rad"][1] *= 1 + 1e-12
    write(t / "near", near, trace.replace("-2.0", "-2.0000000001"))
    r = run(t / "a", t / "near")
    check(r.returncode == 0, f"1e-12 relative passes at 1e-9: {r.returncode} {r.stdout}")
    check("max_abs_error_rad[1]" in r.stdout, "the moved figure is listed")
    check("V_1" in r.stdout and "1 of 3" in r.stdout, f"the moved trace column is listed: {r.stdout}")
    r = run("--tolerance", "1e-13", t / "a", t / "near")
    check(r.returncode == 1, f"1e-12 relative fails at 1e-13: {r.returncode}")

    far = json.loads(json.dumps(summary))
    far["riccati"] = "periodic"
    write(t / "far", far, trace)
    r = run(t / "a", t / "far")
    check(r.returncode == 1 and "riccati" in r.stdout, f"a changed string fails: {r.returncode} {r.stdout}")

    write(t / "short", summary, "t_s,V_1\n0,1.5\n")
    r = run(t / "a", t / "short")
    check(r.returncode == 2 and "1 rows" in r.stderr, f"row count mismatch: {r.returncode} {r.stderr}")
    write(t / "bad", summary, "t_s,V_1\n0,x\n0.001,-2.0\n0.002,0.0\n")
    r = run(t / "a", t / "bad")
    check(r.returncode == 2 and "line 2, column V_1" in r.stderr, f"non-number: {r.returncode} {r.stderr}")
    r = run(t / "a", t / "missing")
    check(r.returncode == 2 and "missing/summary.json" in r.stderr, f"missing dir: {r.returncode} {r.stderr}")
    r = run("--tolerance", "nan", t / "a", t / "same")
    check(r.returncode == 2 and "tolerance" in r.stderr, f"bad tolerance: {r.returncode} {r.stderr}")

print("sil-diff: " + ("ok" if not failures else f"{len(failures)} failed"))
sys.exit(1 if failures else 0)
