#!/usr/bin/env python3
"""Cross-check woven-render against Mitsuba 3 (not part of CI).

Setup (once):  python3 -m venv /tmp/mi && /tmp/mi/bin/pip install mitsuba numpy
               apt-get install libllvm19      # for the llvm_ad_rgb variant
Run:           /tmp/mi/bin/python scripts/mitsuba_crosscheck.py [OUT_DIR] [--width 512 --spp 64 --threads 2]

woven renders first (cargo example `mitsuba_crosscheck`, 2 threads); the example writes each
scene's meshes as OBJ and prints the scene as JSON; this script rebuilds the same scene in Mitsuba
(same OBJ files, camera, lights, constant environment, box filter), renders it warm (the first
render compiles/loads; the second is timed) in `scalar_rgb` and `llvm_ad_rgb`, and prints the mean
per channel, the relative difference and the time ratio.
"""
import argparse, json, os, subprocess, sys, time
import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("out", nargs="?", default="target/crosscheck")
ap.add_argument("--width", type=int, default=512)
ap.add_argument("--spp", type=int, default=64)
ap.add_argument("--threads", type=int, default=2)
ap.add_argument("--variants", default="scalar_rgb,llvm_ad_rgb")
args = ap.parse_args()
out = os.path.abspath(args.out)
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
res = subprocess.run(["cargo", "run", "--release", "--quiet", "-p", "woven-render", "--example", "mitsuba_crosscheck", "--",
                      out, str(args.width), str(args.spp), str(args.threads)],
                     cwd=root, check=True, capture_output=True, text=True)
scenes = [json.loads(l) for l in res.stdout.splitlines() if l.startswith("{")]

import mitsuba as mi

def scene_dict(s):
    d = {"type": "scene",
         "integrator": {"type": "path", "max_depth": s["max_depth"] + 1},
         "sensor": {"type": "perspective", "fov": s["fov_y"], "fov_axis": "y",
                    "to_world": mi.ScalarTransform4f().look_at(origin=s["eye"], target=s["target"], up=[0, 0, 1]),
                    "sampler": {"type": "independent", "sample_count": s["spp"]},
                    "film": {"type": "hdrfilm", "width": s["width"], "height": s["width"],
                             "rfilter": {"type": "box"}, "pixel_format": "rgb"}}}
    for i, m in enumerate(s["meshes"]):
        mat = m["material"]
        if mat["type"] == "diffuse":
            bsdf = {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": mat["rgb"]}}}
        else:
            bsdf = {"type": "roughconductor", "distribution": "ggx", "alpha": mat["alpha"],
                    "eta": {"type": "rgb", "value": mat["eta"]}, "k": {"type": "rgb", "value": mat["k"]}}
        d[f"mesh{i}"] = {"type": "obj", "filename": os.path.join(out, m["obj"]), "bsdf": bsdf, "face_normals": False}
    for i, l in enumerate(s["lights"]):
        d[f"light{i}"] = {"type": "point", "position": l[:3], "intensity": {"type": "rgb", "value": l[3:]}}
    if s["env"] is not None:
        d["env"] = {"type": "constant", "radiance": {"type": "rgb", "value": s["env"]}}
    return d

rows = []
for variant in args.variants.split(","):
    mi.set_variant(variant)
    import drjit as dr
    for s in scenes:
        sc = mi.load_dict(scene_dict(s))
        img = np.array(mi.render(sc, spp=s["spp"], seed=1))  # warm-up (JIT, caches)
        t0, c0 = time.perf_counter(), time.process_time()
        img = np.array(mi.render(sc, spp=s["spp"], seed=2))
        dr.eval(img) if hasattr(dr, "eval") else None
        secs, cpu = time.perf_counter() - t0, time.process_time() - c0
        mm = img.reshape(-1, img.shape[-1])[:, :3].mean(axis=0)
        ours = np.array(s["mean"])
        rel = (ours - mm) / np.maximum(mm, 1e-12)
        rows.append((s["name"], variant, ours, mm, rel, s["seconds"], secs, s.get("cpu_seconds", float("nan")), cpu))

# Wall seconds, and CPU seconds (all threads of the process during the render): on a shared
# machine the CPU ratio is the steadier one.
print(f"{'scene':16} {'variant':12} {'woven mean (R,G,B)':>30} {'mitsuba mean':>30} {'rel diff %':>22} {'woven s':>8} {'mitsuba s':>9} {'speed-up':>8} {'woven cpu':>9} {'mitsuba cpu':>11} {'cpu speed-up':>12}")
for name, variant, ours, mm, rel, ts, tm, cs, cm in rows:
    f3 = lambda v: ",".join(f"{x:.4f}" for x in v)
    print(f"{name:16} {variant:12} {f3(ours):>30} {f3(mm):>30} {','.join(f'{100*x:+.2f}' for x in rel):>22} {ts:8.2f} {tm:9.2f} {tm/ts:8.2f}x {cs:9.2f} {cm:11.2f} {cm/cs:11.2f}x")
