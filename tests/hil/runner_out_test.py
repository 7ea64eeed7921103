#!/usr/bin/python3
"""Issue 16, item 6: the runners never delete what they did not make.

tools/hil --out and tools/faults/run --out on a non-empty directory that is not one of
their earlier output directories (no marker file) exit 2 with one line, before anything
else, and leave every file as it was; --out a file: exit 2, one line, no traceback; a
directory with the tool's marker is accepted. No CAN or User-Mode Linux is needed: the
refusal comes first.

usage: runner_out_test.py --build DIR --work DIR [--numbers]

--numbers instead (issue 16, item 7): the runners' numeric options refuse NaN, infinities
and out-of-range values with one line and exit 2, before anything runs.

--build is a real build (so that nothing but the --out check can stop the runner) and
--native-only keeps a runner that got past it from booting User-Mode Linux (exit 77):
before this check, tools/hil deleted DIR/plant and DIR/controller and then exited 77.
"""
import argparse
import hashlib
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tools" / "lib"))
import runner  # noqa: E402

ERRORS = []


def check(cond, what):
    print(("ok    " if cond else "FAIL  ") + what)
    if not cond:
        ERRORS.append(what)


def snapshot(d):
    """Every path below d with a hash of its content (directories: None)."""
    return {str(p.relative_to(d)): (hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else None)
            for p in sorted(d.rglob("*"))}


def foreign_tree(d):
    """A directory someone else owns, with the sub-directories the runners write."""
    for sub in ("plant", "controller", "baseline", "loss-1%"):
        (d / sub).mkdir(parents=True)
        (d / sub / "source.cpp").write_text(f"// {sub}: not a run output\n")
    (d / "README").write_text("mine\n")


def run(cmd):
    r = subprocess.run([str(c) for c in cmd], cwd=ROOT, capture_output=True, text=True, timeout=60)
    print(f"$ {' '.join(str(c) for c in cmd)}\n  -> {r.returncode}: {r.stderr.strip()}")
    return r


def numbers(a, work):
    hil = [ROOT / "tools" / "hil", "--scenario", ROOT / "gains" / "sim2.toml", "--build", a.build, "--native-only"]
    faults = ["/usr/bin/python3", ROOT / "tools" / "faults" / "run", "--build", a.build, "--native-only",
              "--only", "baseline"]
    cases = [(hil, "--duration", v) for v in ("nan", "inf", "-1", "0", "1e13")] + [
        (hil, "--watchdog-s", "nan"), (hil, "--feedback-timeout-s", "-inf"), (hil, "--deadline-tolerance-s", "nan"),
        (hil, "--time-scale", "0"), (hil, "--timeout", "nan"),
        (faults, "--duration", "nan"), (faults, "--duration", "-5"), (faults, "--timeout", "inf")]
    for i, (cmd, opt, val) in enumerate(cases):
        out = work / f"out{i}"
        r = run(cmd + ["--out", out, opt, val])
        name = "tools/hil" if cmd is hil else "tools/faults/run"
        check(r.returncode == 2 and r.stderr.count("\n") == 1 and opt in r.stderr and not out.exists(),
              f"{name} {opt} {val}: exit 2, one line naming {opt}, no --out made")
    print(f"{len(ERRORS)} failure(s)")
    return 1 if ERRORS else 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--numbers", action="store_true")
    a = ap.parse_args()
    work = Path(a.work)
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    if a.numbers:
        return numbers(a, work)
    tools = {
        "tools/hil": lambda out: [ROOT / "tools" / "hil", "--scenario", ROOT / "gains" / "sim2.toml", "--out", out,
                                  "--duration", "1", "--build", a.build, "--native-only"],
        "tools/faults/run": lambda out: ["/usr/bin/python3", ROOT / "tools" / "faults" / "run", "--out", out,
                                         "--only", "baseline", "--build", a.build, "--native-only"],
    }
    for name, cmd in tools.items():
        tag = name.replace("/", "_")
        d = work / f"{tag}-foreign"
        foreign_tree(d)
        before = snapshot(d)
        r = run(cmd(d))
        check(r.returncode == 2, f"{name} --out a foreign non-empty directory: exit 2 (got {r.returncode})")
        check(r.stderr.count("\n") == 1 and "not empty" in r.stderr and str(d) in r.stderr,
              f"{name}: one line naming the directory")
        check(snapshot(d) == before, f"{name}: every file of the foreign directory kept, nothing added")

        f = work / f"{tag}-file"
        f.write_text("a file\n")
        r = run(cmd(f))
        check(r.returncode == 2, f"{name} --out a file: exit 2 (got {r.returncode})")
        check(r.stderr.count("\n") == 1 and "Traceback" not in r.stderr and "not a directory" in r.stderr,
              f"{name} --out a file: one line, no traceback")
        check(f.read_text() == "a file\n", f"{name} --out a file: the file kept")

    # The marker makes a directory the tool's own: accepted (and kept marked).
    d = work / "marked"
    d.mkdir()
    (d / "plant").mkdir()
    (d / ".repetita-hil").write_text("x\n")
    check(runner.claim_out_dir(d, "tools/hil", "hil") == d.resolve(), "a directory with the marker is accepted")
    check((d / ".repetita-hil").is_file(), "and keeps its marker")
    e = work / "new" / "sub"
    runner.claim_out_dir(e, "tools/hil", "hil")
    check((e / ".repetita-hil").is_file(), "a new directory is made and marked")
    print(f"{len(ERRORS)} failure(s)")
    return 1 if ERRORS else 0


if __name__ == "__main__":
    sys.exit(main())
