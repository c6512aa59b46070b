#!/usr/bin/env python3
"""woven_farm.py: render a woven scene in parts on a Dask cluster and merge them bit for bit.

    python scripts/woven_farm.py SCENE -o OUT.exr --parts-dir DIR
        [--crops NXxNY] [--ranges K] [--local-workers N | --scheduler ADDRESS]
        [--woven PATH] [--resolution WxH] [--spp N] [--seed S] [--aov LIST]
        [--threads T] [--retries R]

The image is cut into NX x NY crops and the samples of every pixel into K ranges; each part is
one `woven render --crop x0,y0,x1,y1 --samples A..B` job on the cluster. A job runs woven in its
own process group and session; on Linux the kernel kills it (SIGKILL) when the worker process
that started it dies, and Dask reschedules the job on another worker. When all jobs are done
the driver reads every part's EXR header (scene hash, settings, build, sample range, crop,
stopped early) and renders again any part that is missing or wrong, then runs `woven merge`.
Parts already in DIR with a good header are kept, so a driver run that was stopped resumes.

Paths (the scene, its files, DIR, the woven executable) must be the same on every worker:
shared storage on a real cluster, see docs/distributed.md.
"""

import argparse
import ctypes
import os
import re
import signal
import struct
import subprocess
import sys
import time


def set_parent_death_signal():
    """In the child before exec: SIGKILL this process when the thread that forked it exits
    (Linux prctl PR_SET_PDEATHSIG); elsewhere nothing."""
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)


def run_part(woven, args, out, cwd):
    """The cluster job: `woven render ARGS -o OUT` in its own session and process group. On any
    exception (the job is cancelled, the worker is shutting down) the whole group is killed;
    a non-zero exit raises so that Dask retries the job."""
    cmd = [woven, "render"] + list(args) + ["-o", out, "--no-png", "-q"]
    proc = subprocess.Popen(
        cmd,
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
        preexec_fn=set_parent_death_signal,
    )
    try:
        stdout, stderr = proc.communicate()
    except BaseException:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        raise
    if proc.returncode != 0:
        raise RuntimeError(
            f"woven render for {out} exited with {proc.returncode}: {stderr.decode(errors='replace')}"
        )
    return {"out": out, "pid": proc.pid, "host": os.uname().nodename}


def exr_header(path):
    """The attributes of an EXR's (first) header that woven writes and reads: the data and
    display windows as (x0, y0, x1, y1) with inclusive ends, and the `woven` text attribute as
    a dict. Raises ValueError on anything that is not a readable EXR."""
    with open(path, "rb") as f:
        data = f.read(1 << 20)
    if data[:4] != b"\x76\x2f\x31\x01":
        raise ValueError("not an OpenEXR file")
    pos, attrs = 8, {}
    while True:
        end = data.index(b"\0", pos)
        name = data[pos:end].decode()
        pos = end + 1
        if not name:
            break
        end = data.index(b"\0", pos)
        kind = data[pos:end].decode()
        pos = end + 1
        (size,) = struct.unpack_from("<i", data, pos)
        pos += 4
        value = data[pos : pos + size]
        pos += size
        if kind == "box2i":
            attrs[name] = struct.unpack("<4i", value)
        elif kind == "string":
            attrs[name] = value.decode(errors="replace")
    meta = {}
    for line in attrs.get("woven", "").splitlines():
        k, sep, v = line.partition(" = ")
        if sep:
            meta[k] = v
    return attrs.get("dataWindow"), attrs.get("displayWindow"), meta


def split(n, k):
    """`k` near-equal consecutive ranges of 0..n, as (start, end) pairs (empty ones dropped)."""
    cuts = [n * i // k for i in range(k + 1)]
    return [(a, b) for a, b in zip(cuts, cuts[1:]) if a < b]


def scene_size(woven, scene, cwd):
    """(width, height, spp) from `woven validate`."""
    r = subprocess.run([woven, "validate", scene], cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"woven validate {scene} failed:\n{r.stderr}")
    m = re.search(r"valid \((\d+)x(\d+), (\d+) spp", r.stdout)
    if not m:
        sys.exit(f"cannot read the image size from `woven validate`: {r.stdout}")
    return int(m[1]), int(m[2]), int(m[3])


class Part:
    def __init__(self, crop, samples, path, common):
        self.crop, self.samples, self.path = crop, samples, path
        x0, y0, x1, y1 = crop
        self.args = ["--crop", f"{x0},{y0},{x1},{y1}", "--samples", f"{samples[0]}..{samples[1]}"]
        self.args += common

    def header(self):
        """The part's EXR header, or why it cannot be read."""
        if not os.path.exists(self.path):
            return "missing"
        try:
            return exr_header(self.path)
        except (OSError, ValueError, IndexError, struct.error) as e:
            return f"unreadable ({e})"

    def problem(self, header, reference):
        """Why the part file cannot be merged (None if it can); `reference` holds the header
        values (scene, settings, build) the parts must share."""
        if isinstance(header, str):
            return header
        data_window, display_window, meta = header
        x0, y0, x1, y1 = self.crop
        if data_window != (x0, y0, x1 - 1, y1 - 1):
            return f"data window {data_window}, expected the crop {self.crop}"
        if meta.get("woven.stopped_early") != "false":
            return f"stopped early (woven.stopped_early = {meta.get('woven.stopped_early')})"
        want = f"{self.samples[0]}..{self.samples[1]}"
        if meta.get("woven.part.samples") != want:
            return f"samples {meta.get('woven.part.samples')}, expected {want}"
        for key in SHARED_KEYS:
            if key not in meta:
                return f"no {key} in its header"
            if reference.get(key) != meta[key]:
                return f"{key} = {meta[key]}, the other parts have {reference.get(key)}"
        return None


SHARED_KEYS = ("woven.scene_sha256", "woven.settings", "woven.build")


def shared_reference(headers):
    """For each key all parts must share, the value most parts have."""
    reference = {}
    for key in SHARED_KEYS:
        counts = {}
        for hd in headers:
            if not isinstance(hd, str) and key in hd[2]:
                counts[hd[2][key]] = counts.get(hd[2][key], 0) + 1
        if counts:
            reference[key] = max(counts, key=counts.get)
    return reference


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scene")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--parts-dir", required=True)
    ap.add_argument("--crops", default="2x2", help="NXxNY crops (default 2x2)")
    ap.add_argument("--ranges", type=int, default=2, help="sample ranges per crop (default 2)")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--local-workers", type=int, default=2,
                   help="start a local cluster of N worker processes (default 2)")
    g.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://host:8786)")
    ap.add_argument("--woven", default="woven", help="the woven executable (same path on every worker)")
    ap.add_argument("--resolution")
    ap.add_argument("--spp", type=int)
    ap.add_argument("--seed", type=int)
    ap.add_argument("--aov")
    ap.add_argument("--threads", type=int, default=1, help="threads per woven render (default 1)")
    ap.add_argument("--retries", type=int, default=3, help="rounds of re-rendering bad parts")
    a = ap.parse_args(argv)

    from dask.distributed import Client, LocalCluster, as_completed

    cwd = os.getcwd()
    woven = os.path.abspath(a.woven) if os.sep in a.woven else a.woven
    scene = os.path.abspath(a.scene)
    parts_dir = os.path.abspath(a.parts_dir)
    os.makedirs(parts_dir, exist_ok=True)
    w, h, spp = scene_size(woven, scene, cwd)
    common = ["--threads", str(a.threads)]
    if a.resolution:
        w, h = (int(v) for v in a.resolution.lower().split("x"))
        common += ["--resolution", a.resolution]
    if a.spp:
        spp = a.spp
        common += ["--spp", str(spp)]
    if a.seed is not None:
        common += ["--seed", str(a.seed)]
    if a.aov is not None:
        common += ["--aov", a.aov]
    nx, ny = (int(v) for v in a.crops.lower().split("x"))
    parts = []
    for (y0, y1) in split(h, ny):
        for (x0, x1) in split(w, nx):
            for (s0, s1) in split(spp, a.ranges):
                name = f"part-{x0}-{y0}-{x1}-{y1}-s{s0}-{s1}.exr"
                parts.append(Part((x0, y0, x1, y1), (s0, s1), os.path.join(parts_dir, name), [scene] + common))

    if a.scheduler:
        cluster, client = None, Client(a.scheduler)
    else:
        cluster = LocalCluster(n_workers=a.local_workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        for round_ in range(a.retries + 1):
            headers = [p.header() for p in parts]
            reference = shared_reference(headers)
            bad = [(p, p.problem(hd, reference)) for p, hd in zip(parts, headers)]
            bad = [(p, why) for p, why in bad if why]
            if not bad:
                break
            if round_ == a.retries:
                for p, why in bad:
                    print(f"{p.path}: {why}", file=sys.stderr)
                sys.exit(f"{len(bad)} parts still bad after {a.retries} rounds")
            print(f"round {round_ + 1}: rendering {len(bad)} of {len(parts)} parts", flush=True)
            for p, why in bad:
                if why != "missing":
                    print(f"  {os.path.basename(p.path)}: {why}; rendering it again", flush=True)
                    os.remove(p.path)
            futures = [
                client.submit(run_part, woven, p.args, p.path, cwd, key=f"woven-{os.path.basename(p.path)}-{round_}",
                              pure=False, retries=2)
                for p, _ in bad
            ]
            for f in as_completed(futures):
                try:
                    r = f.result()
                    print(f"  done {os.path.basename(r['out'])} on {r['host']}", flush=True)
                except Exception as e:
                    # The header check of the next round renders it again.
                    print(f"  failed {f.key}: {e}", file=sys.stderr, flush=True)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()

    r = subprocess.run([woven, "merge"] + [p.path for p in parts] + ["-o", os.path.abspath(a.output)],
                       cwd=cwd, capture_output=True, text=True)
    sys.stdout.write(r.stdout)
    sys.stderr.write(r.stderr)
    return r.returncode


if __name__ == "__main__":
    sys.exit(main())
