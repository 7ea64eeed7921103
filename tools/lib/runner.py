"""What the Python runners share:

check_out_dir, claim_out_dir (tools/hil, tools/faults/run): an output directory is the
    tool's own or new. A non-empty directory without the tool's marker file is refused
    (exit 2, nothing touched): the runners clear sub-directories of earlier runs, and
    `tools/hil --out` a source tree once deleted its plant/ and controller/ folders.
ArgumentParser, finite: usage errors on one line with exit 2; numbers finite and in range.
Children: child processes that end with the runner (tools/hil, tools/faults/run,
    tools/reproduce, tools/realistic). SIGTERM, SIGINT or SIGHUP to the runner is
    passed on to every child still running (with-vcan then stops its guest and removes
    its temporaries); the runner waits for them and exits 128 + signal.
SCHED_BATCH, CandumpLog (tools/hil, tools/faults/run): the independent bus logger,
    `candump -l` under SCHED_BATCH, its log renamed to the runner's file at the end.
"""
import argparse
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

MARKER_PREFIX = ".repetita-"


def fail(prog, msg, code=2):
    print(f"{prog}: {msg}", file=sys.stderr)
    sys.exit(code)


class ArgumentParser(argparse.ArgumentParser):
    """argparse with the project's usage error: one line "prog: message (see --help)",
    exit 2 (argparse prints the whole usage first)."""

    def error(self, message):
        fail(self.prog, f"{message} (see --help)")


def finite(lo, hi, lo_open=False):
    """An argparse type: a finite number in [lo, hi] ((lo, hi] with lo_open). float()
    alone takes 'nan' and 'inf'."""
    what = f"a finite number in {'(' if lo_open else '['}{lo:g}, {hi:g}]"

    def parse(text):
        try:
            v = float(text)
        except ValueError:
            v = math.nan
        if not math.isfinite(v) or v < lo or v > hi or (lo_open and v == lo):
            raise argparse.ArgumentTypeError(f"expected {what}, got '{text}'")
        return v

    parse.__name__ = what  # argparse names the type in its message
    return parse


# The C++ tools' limits (tools/cli/include/repetita/cli/cli.hpp).
MAX_DURATION_S = 1000.0
MAX_WAIT_S = 3600.0


def check_out_dir(path, prog, tool):
    """Exits 2 with one line when `path` exists and is not a directory, or is a non-empty
    directory that no earlier run of `tool` made (no marker). Touches nothing."""
    out = Path(path)
    marker = MARKER_PREFIX + tool
    if out.exists() or out.is_symlink():
        if not out.is_dir():
            fail(prog, f"--out {path}: exists and is not a directory")
        try:
            entries = [e.name for e in os.scandir(out)]
        except OSError as e:
            fail(prog, f"--out {path}: cannot list: {e.strerror}")
        if entries and marker not in entries:
            fail(prog, f"--out {path}: not empty and not an output directory of {prog} (no {marker} file); "
                       "give a new or empty directory")


def claim_out_dir(path, prog, tool):
    """check_out_dir, then returns the resolved directory `path`, made if missing, with the
    marker file of `tool` in it."""
    check_out_dir(path, prog, tool)
    out = Path(path)
    marker = MARKER_PREFIX + tool
    try:
        out.mkdir(parents=True, exist_ok=True)
        (out / marker).write_text(f"written by {prog}: this directory holds its outputs; a new run may replace them\n")
    except OSError as e:
        fail(prog, f"--out {path}: {e.strerror}")
    return out.resolve()


class Children:
    """Starts child processes and ends them with the runner (see the module text).

        kids = Children()
        rc = kids.run(cmd, cwd=ROOT)          # like subprocess.run(...).returncode
    """

    def __init__(self, grace_s=30.0):
        self.procs = []
        self.grace_s = grace_s
        for s in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
            signal.signal(s, self._on_signal)

    def popen(self, cmd, **kw):
        p = subprocess.Popen(cmd, **kw)
        self.procs.append(p)
        return p

    def run(self, cmd, **kw):
        p = self.popen(cmd, **kw)
        rc = p.wait()
        self.procs.remove(p)
        return rc

    @staticmethod
    def _reaped(p):
        try:
            return os.waitpid(p.pid, os.WNOHANG)[0] != 0
        except ChildProcessError:  # reaped already
            return True

    def run_completed(self, cmd, capture_output=False, **kw):
        """Like subprocess.run(cmd, capture_output=..., text=...): a CompletedProcess."""
        if capture_output:
            kw.update(stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        p = self.popen(cmd, **kw)
        out, err = p.communicate()
        self.procs.remove(p)
        return subprocess.CompletedProcess(cmd, p.returncode, out, err)

    def _on_signal(self, signum, _frame):
        for s in (signal.SIGTERM, signal.SIGINT, signal.SIGHUP):
            signal.signal(s, signal.SIG_IGN)  # one clean-up, not one per signal
        live = [p for p in self.procs if p.returncode is None]
        for p in live:
            try:
                p.send_signal(signal.SIGTERM)
            except OSError:
                pass
        # os.waitpid, not Popen.wait: the main code may be inside p.wait(), which holds
        # the Popen's wait lock while this handler runs (a second wait would deadlock).
        deadline = time.monotonic() + self.grace_s
        for p in live:
            while not self._reaped(p) and time.monotonic() < deadline:
                time.sleep(0.05)
            if not self._reaped(p):
                p.kill()
                try:
                    os.waitpid(p.pid, 0)
                except ChildProcessError:
                    pass
        print(f"{Path(sys.argv[0]).name}: stopped by signal {signum}; "
              f"{len(live)} child process(es) ended", file=sys.stderr)
        os._exit(128 + signum)


# util-linux chrt: run a command under SCHED_BATCH (no privilege needed). A woken batch
# task does not preempt the running one: it runs once the running task waits or its
# slice ends, and then finds everything queued for it meanwhile.
SCHED_BATCH = ["chrt", "--batch", "0"]


class CandumpLog:
    """`candump -l -s 2 -r RCVBUF IFACE` (can-utils), the independent bus logger, writing
    the whole bus to `path` in candump's log format (as `-L`).

    -l writes candump's own log file through stdio's buffer, one write(2) per ~4 KB;
    `-L` into a redirected stdout flushes after every frame: a third of candump's
    syscalls, in a UML guest where each costs tens of us (docs/protocol.md "Measured
    here"). -l names its file by the clock in the working directory, so candump runs in
    a fresh directory of its own next to `path` (.candump-*), and stop() renames the file
    to `path`. `live` is the file while candump writes it. candump runs under SCHED_BATCH:
    it never preempts the nodes it records (the large receive buffer holds what they
    send meanwhile; with the default one candump dropped ~140 of 70,000 frames in a
    loaded guest)."""

    def __init__(self, kids, iface, path, rcvbuf=16777216, start_timeout_s=10.0):
        self.path = Path(path)
        self.dir = Path(tempfile.mkdtemp(prefix=".candump-", dir=self.path.parent))
        self.proc = kids.popen([*SCHED_BATCH, "candump", "-l", "-s", "2", "-r", str(rcvbuf), iface],
                               cwd=self.dir, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        t_end = time.monotonic() + start_timeout_s
        while not list(self.dir.glob("candump-*.log")) and self.proc.poll() is None and time.monotonic() < t_end:
            time.sleep(0.02)
        logs = list(self.dir.glob("candump-*.log"))
        if len(logs) != 1:
            if self.proc.poll() is None:
                self.proc.kill()
            self.proc.wait()
            raise RuntimeError(f"candump -l {iface}: expected one log file in {self.dir} within {start_timeout_s:g} s, "
                               f"found {len(logs)} (candump exit status {self.proc.returncode})")
        self.live = logs[0]

    def stop(self):
        """SIGINT (candump flushes its file and exits), then the file becomes `path`."""
        self.proc.send_signal(signal.SIGINT)
        self.proc.wait()
        os.replace(self.live, self.path)
        self.dir.rmdir()
        self.live = self.path
