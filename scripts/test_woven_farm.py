#!/usr/bin/env python3
"""Test of woven_farm.py on a local Dask cluster of 3 worker processes.

1. The default woven scene (a twill cloth) is rendered in 2x2 crops x 2 sample ranges through
   the driver; while a part renders, its worker process is killed with SIGKILL. The woven
   process of that part must die with it (it is in its own process group, killed by the
   kernel when its worker dies), Dask reschedules the job, and the merged image must equal the
   single-process render bit for bit: `woven merge` of the one-part whole image gives the same
   file, byte for byte (every channel and the header), and every channel of the plain single
   render is equal.
2. The driver run again over the same parts directory after one part is deleted and another is
   replaced by a part of another seed renders exactly those two again and merges the same
   bytes.

Usage: test_woven_farm.py WOVEN_BINARY (run with the Python that has dask installed).
Prints `N passed, M failed`; exits non-zero on a failure.
"""

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
SCENE = os.path.join(REPO, "assets", "scenes", "default.toml")
SIZE = ["--resolution", "48x36", "--spp", "96", "--aov", "albedo,normal,depth,tau"]


def woven_children(woven):
    """(pid, ppid, cmdline) of every running `woven render` of this binary."""
    out = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().split(b"\0")
            with open(f"/proc/{pid}/stat") as f:
                stat = f.read()
        except OSError:
            continue
        if len(cmd) > 1 and cmd[0].decode(errors="replace") == woven and cmd[1] == b"render":
            fields = stat[stat.rindex(")") + 2 :].split()
            if fields[0] not in ("Z", "X"):
                out.append((int(pid), int(fields[1]), b" ".join(cmd).decode(errors="replace")))
    return out


def alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            stat = f.read()
        return stat[stat.rindex(")") + 2] not in "ZX"
    except OSError:
        return False


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} exited with {r.returncode}:\n{r.stdout}\n{r.stderr}")
    return r


def test_kill_a_worker_mid_job(woven, tmp):
    parts = os.path.join(tmp, "parts")
    merged = os.path.join(tmp, "merged.exr")
    driver = subprocess.Popen(
        [sys.executable, os.path.join(HERE, "woven_farm.py"), SCENE, "-o", merged, "--parts-dir", parts,
         "--crops", "2x2", "--ranges", "2", "--local-workers", "3", "--woven", woven] + SIZE,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=tmp,
    )
    log = []
    reader = threading.Thread(target=lambda: log.extend(driver.stdout), daemon=True)
    reader.start()
    # Wait for a part whose woven process has run for a moment, then SIGKILL its worker.
    victim = None
    deadline = time.time() + 120
    while victim is None and time.time() < deadline and driver.poll() is None:
        kids = woven_children(woven)
        if kids:
            time.sleep(0.3)
            for pid, ppid, cmd in kids:
                if alive(pid):
                    victim = (pid, ppid, cmd)
                    break
        else:
            time.sleep(0.05)
    assert victim is not None, "no woven render job seen running:\n" + "".join(log)
    pid, worker, cmd = victim
    print(f"  killing worker {worker} (SIGKILL) while its woven {pid} runs: {cmd}", flush=True)
    os.kill(worker, signal.SIGKILL)
    t = time.time()
    while alive(pid) and time.time() - t < 10:
        time.sleep(0.05)
    assert not alive(pid), f"woven process {pid} outlived its killed worker {worker}"
    print(f"  woven {pid} died with its worker", flush=True)
    code = driver.wait(timeout=600)
    reader.join(timeout=10)
    out = "".join(log)
    assert code == 0, f"driver exited with {code}:\n{out}"
    print("".join("  | " + line for line in log if "done" in line or "killed" in line.lower()), end="")
    # The killed part was rendered again on a worker.
    name = os.path.basename(cmd.split(" -o ")[1].split()[0])
    assert any(f"done {name}" in line for line in out.splitlines()), out
    # Bit for bit: the whole image as one part, merged, is the same file.
    whole = os.path.join(tmp, "whole.exr")
    run([woven, "render", SCENE, "-o", whole, "--no-png", "-q", "--threads", "2", "--crop", "0,0,48,36"] + SIZE)
    ref = os.path.join(tmp, "ref.exr")
    run([woven, "merge", whole, "-o", ref])
    with open(ref, "rb") as f, open(merged, "rb") as g:
        assert f.read() == g.read(), "the merged image differs from the single render"
    return out


def test_bad_parts_are_rendered_again(woven, tmp):
    parts = os.path.join(tmp, "parts")
    merged = os.path.join(tmp, "merged.exr")
    names = sorted(os.listdir(parts))
    names = [n for n in names if n.endswith(".exr")]
    assert len(names) == 8, names
    os.remove(os.path.join(parts, names[0]))
    # Replace another part by one of another seed (same crop and samples).
    n = names[1]
    x0, y0, x1, y1 = n.split("-")[1:5]
    s0, s1 = n.split("-s")[1].split(".exr")[0].split("-")
    run([woven, "render", SCENE, "-o", os.path.join(parts, n), "--no-png", "-q", "--seed", "5",
         "--crop", f"{x0},{y0},{x1},{y1}", "--samples", f"{s0}..{s1}"] + SIZE)
    before = open(merged, "rb").read()
    os.remove(merged)
    r = run([sys.executable, os.path.join(HERE, "woven_farm.py"), SCENE, "-o", merged, "--parts-dir", parts,
             "--crops", "2x2", "--ranges", "2", "--local-workers", "2", "--woven", woven] + SIZE, cwd=tmp)
    assert "rendering 2 of 8 parts" in r.stdout, r.stdout
    assert f"{n}: woven.settings" in r.stdout, r.stdout
    assert open(merged, "rb").read() == before


def main():
    woven = os.path.abspath(sys.argv[1])
    tmp = tempfile.mkdtemp(prefix="woven-farm-test-")
    passed, failed = 0, 0
    try:
        for test in (test_kill_a_worker_mid_job, test_bad_parts_are_rendered_again):
            t = time.time()
            try:
                test(woven, tmp)
                passed += 1
                print(f"ok {test.__name__} ({time.time() - t:.1f} s)", flush=True)
            except Exception as e:  # a failed check or a crashed step both fail the test
                failed += 1
                print(f"FAILED {test.__name__}: {e}", flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
