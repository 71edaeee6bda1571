#!/usr/bin/env python3
"""The table of bench/gpu.sh: GL frame times of the ray caster (adf-gl) and its peers from
adf_bench_vdb --gl-only's Google Benchmark JSON, as gpu.md (Markdown), gpu.csv and gpu.json.

    gpu_table.py --raw frames.json --out DIR [--command ...] [--seconds S] [--commit C]
    gpu_table.py --check DIR/gpu.json     exit 1 unless the table is sane (the CTest test)

ms is the median of the timed frames' GL_TIME_ELAPSED timer queries (warm-up frames excluded);
wall ms the median wall-clock time of a frame from draw to read-back of its targets. Each ratio
is a peer's time over adf-gl's on the same input, view and size, measured in the same run.
"""
import argparse
import csv
import datetime
import json
import math
import os
import sys

PEER_ORDER = ["adf-gl", "dense-gl", "pnanovdb-gl", "pnanovdb-extended-gl"]
FIELDS = ["input", "view", "size", "method", "gpu_ms", "gpu_hz", "wall_ms", "wall_hz",
          "gpu_ratio", "wall_ratio", "hit_fraction", "agree_with_adf", "gpu_mib", "frames"]


def is_software(renderer):
    r = renderer.lower()
    return any(s in r for s in ("llvmpipe", "softpipe", "swrast", "lavapipe"))


def rows_of(bench):
    rows = []
    for b in bench.get("benchmarks", []):
        parts = b["name"].split("/")
        if parts[0] != "BM_Frame" or len(parts) < 5 or b.get("run_type") == "aggregate":
            continue
        gpu, wall = b.get("gpu_timer_ms", float("nan")), b.get("wall_ms_median", float("nan"))
        rows.append(dict(input=parts[1], view=parts[2], method=parts[3], size=parts[4],
                         gpu_ms=gpu, gpu_hz=1e3 / gpu if gpu > 0 else float("nan"),
                         wall_ms=wall, wall_hz=1e3 / wall if wall > 0 else float("nan"),
                         hit_fraction=b.get("hit_fraction"),
                         agree_with_adf=b.get("agree_with_adf"),
                         gpu_mib=b.get("gpu_bytes", 0) / 2**20, frames=b.get("iterations")))
    adf = {(r["input"], r["view"], r["size"]): r for r in rows if r["method"] == "adf-gl"}
    for r in rows:
        a = adf.get((r["input"], r["view"], r["size"]))
        r["gpu_ratio"] = r["gpu_ms"] / a["gpu_ms"] if a and a["gpu_ms"] > 0 else float("nan")
        r["wall_ratio"] = r["wall_ms"] / a["wall_ms"] if a and a["wall_ms"] > 0 else float("nan")

    def size_key(s):
        w, h = s.split("x")
        return int(w) * int(h)

    def res_key(inp):
        name, _, res = inp.rpartition("@")
        return name, int(res) if res.isdigit() else 0

    rows.sort(key=lambda r: (size_key(r["size"]), res_key(r["input"]), r["view"],
                             PEER_ORDER.index(r["method"]) if r["method"] in PEER_ORDER else 99))
    return rows


def fmt(v, digits=2):
    return "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{digits}f}"


def hz(v):
    return fmt(v, 0 if v is not None and v >= 100 else 1)


def markdown(ctx, rows, a):
    gl = ctx["gl"]
    soft = is_software(gl["renderer"])
    md = ["# GL frame rates: the ray caster and its peers\n",
          f"Produced by `{a.command}` in {a.seconds / 60:.1f} minutes (commit `{a.commit}`, "
          f"{ctx['date']}).\n",
          f"- GL renderer: **{gl['renderer']}**",
          f"- GL vendor: {gl['vendor']}",
          f"- GL version / driver: {gl['version']}",
          f"- CPU: {ctx['cpu']} ({ctx['cores']} logical cores)\n"]
    if soft:
        md.append("**Software rasteriser (no GPU):** these figures are Mesa's llvmpipe on the CPU, "
                  "not a GPU's. llvmpipe's GL_TIME_ELAPSED covers only part of its work (its "
                  "rasteriser runs after the query is timed), so the wall column is the honest "
                  "frame time here.\n")
    md.append("ms: median GL_TIME_ELAPSED timer query over the timed frames (warm-up frames "
              "excluded); Hz = 1000 / ms. wall ms: median wall-clock time from draw to read-back "
              "of the frame's targets (adf-gl reads back 32 bytes a pixel, the peers 12). "
              "× adf: the peer's time over adf-gl's on the same input, view and size (above 1: "
              "adf-gl is faster). The paper reports 68–108 Hz at 512² on a GeForce 8800 GTX; the "
              "goal on a current datacentre GPU is ≥ 2000 Hz at 512².\n")
    md.append("| size | input | view | method | ms | Hz | × adf | wall ms | wall Hz | wall × adf "
              "| hits | agree | GPU MiB | frames |")
    md.append("|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        md.append(f"| {r['size']} | {r['input']} | {r['view']} | {r['method']} | "
                  f"{fmt(r['gpu_ms'], 3)} | {hz(r['gpu_hz'])} | {fmt(r['gpu_ratio'])} | "
                  f"{fmt(r['wall_ms'], 3)} | {hz(r['wall_hz'])} | {fmt(r['wall_ratio'])} | "
                  f"{fmt(r['hit_fraction'], 3)} | {fmt(r['agree_with_adf'], 4)} | "
                  f"{fmt(r['gpu_mib'], 1)} | {r['frames']} |")
    return "\n".join(md) + "\n"


def write(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def make(a):
    try:
        with open(a.raw) as f:
            bench = json.load(f)
    except (OSError, ValueError) as e:
        print(f"gpu_table.py: error: {a.raw} is not adf_bench_vdb's JSON ({e})", file=sys.stderr)
        sys.exit(3)
    c = bench.get("context", {})
    gl = dict(renderer=c.get("gl_renderer", ""), vendor=c.get("gl_vendor", ""),
              version=c.get("gl_version", ""))
    if not gl["renderer"]:
        sys.exit("gpu_table.py: error: no OpenGL context in the run (no gl_renderer in "
                 f"{a.raw}); see adf_bench_vdb's messages above")
    rows = rows_of(bench)
    if not rows:
        sys.exit(f"gpu_table.py: error: no BM_Frame results in {a.raw}")
    ctx = dict(gl=gl, cpu=c.get("cpu_model", "?"), cores=c.get("num_cpus", "?"),
               date=c.get("date") or datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M UTC"),
               software=is_software(gl["renderer"]), command=a.command, seconds=a.seconds,
               commit=a.commit)
    write(os.path.join(a.out, "gpu.md"), markdown(ctx, rows, a))
    with open(os.path.join(a.out, "gpu.csv.tmp"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["gl_renderer", "gl_vendor", "gl_version"] + FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow(dict(gl_renderer=gl["renderer"], gl_vendor=gl["vendor"],
                            gl_version=gl["version"], **{k: r[k] for k in FIELDS}))
    os.replace(os.path.join(a.out, "gpu.csv.tmp"), os.path.join(a.out, "gpu.csv"))
    finite = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v)
               for k, v in r.items()} for r in rows]
    write(os.path.join(a.out, "gpu.json"), json.dumps(dict(context=ctx, rows=finite), indent=1))


def check(path):
    """The table a reader relies on: the GL renderer named, adf-gl and at least one peer at every
    size, every time finite and positive, every Hz matching its time."""
    with open(path) as f:
        t = json.load(f)
    problems = []
    gl = t["context"]["gl"]
    for k in ("renderer", "vendor", "version"):
        if not gl.get(k) or gl[k] == "?":
            problems.append(f"no GL {k}")
    rows = t["rows"]
    sizes = {r["size"] for r in rows}
    for s in sizes:
        methods = {r["method"] for r in rows if r["size"] == s}
        if "adf-gl" not in methods or len(methods) < 2:
            problems.append(f"{s}: methods {sorted(methods)} (want adf-gl and a peer)")
    for r in rows:
        what = f"{r['size']} {r['input']} {r['method']}"
        for ms, hz in (("gpu_ms", "gpu_hz"), ("wall_ms", "wall_hz")):
            v, h = r.get(ms), r.get(hz)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                problems.append(f"{what}: {ms} = {v}")
            elif not (isinstance(h, (int, float)) and abs(h * v - 1e3) < 1e-6 * 1e3):
                problems.append(f"{what}: {hz} = {h} for {ms} = {v}")
        if not r.get("frames"):
            problems.append(f"{what}: no timed frames")
    if not rows:
        problems.append("no rows")
    for p in problems:
        print(f"gpu_table.py: {path}: {p}", file=sys.stderr)
    if problems:
        sys.exit(1)
    print(f"gpu_table.py: {path}: {len(rows)} rows, renderer {gl['renderer']}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--raw")
    ap.add_argument("--out")
    ap.add_argument("--check")
    ap.add_argument("--command", default="bench/gpu.sh")
    ap.add_argument("--seconds", type=float, default=0)
    ap.add_argument("--commit", default="unknown")
    a = ap.parse_args()
    if a.check:
        check(a.check)
    elif a.raw and a.out:
        make(a)
    else:
        ap.error("--raw and --out, or --check")


if __name__ == "__main__":
    main()
