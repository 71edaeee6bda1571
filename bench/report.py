#!/usr/bin/python3
"""Write docs/BENCHMARKS.md and its plots from the raw figures of scripts/bench.sh.

Inputs (under --raw): sweep.csv, memory.csv, scaling.csv (adf_sweep_vdb), vdb_<mesh>_<res>.json
(adf_bench_vdb, Google Benchmark JSON with median aggregates) and sweep_analytic.md
(adf_sweep_analytic). Plots are PNG, drawn with Debian's matplotlib (Agg backend).
"""

import argparse
import csv
import datetime
import glob
import json
import math
import os
import platform
import re
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MIB = 1024.0 * 1024.0


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k, v in list(r.items()):
            try:
                r[k] = float(v) if re.fullmatch(r"[-+0-9.eE]+|nan|inf", v or "") else v
            except ValueError:
                pass
    return rows


def read_bench(raw):
    """Every median (or single-run) result of the adf_bench_vdb JSON files, by run name."""
    results, context = {}, {}
    for path in sorted(glob.glob(os.path.join(raw, "vdb_*.json"))):
        with open(path) as f:
            data = json.load(f)
        context = data.get("context", context)
        entries = data.get("benchmarks", [])
        medians = [e for e in entries if e.get("aggregate_name") == "median"]
        for e in medians or [e for e in entries if e.get("run_type") == "iteration"]:
            results[e.get("run_name", e["name"])] = e
    return results, context


def ms(entry):
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[entry.get("time_unit", "ms")]
    return entry["real_time"] * scale


def fmt_bytes(b):
    b = float(b)
    return f"{b / MIB:.2f} MiB" if b >= 0.1 * MIB else f"{b / 1024:.1f} KiB"


def fmt(x, digits=3):
    if x is None or x == "":
        return "–"
    x = float(x)
    if x == 0:
        return "0"
    if abs(x) >= 1000 or abs(x) < 0.01:
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}g}"


def gl_timer_note(sweep):
    pairs = [(r["gl_frame_ms"], r["gl_wall_ms"]) for r in sweep if r.get("gl_wall_ms")]
    if not pairs:
        return "no GL frames in this run"
    t = [p[0] for p in pairs]
    w = [p[1] for p in pairs]
    return (f"it reports {fmt(min(t))}–{fmt(max(t))} ms for frames whose wall-clock time is "
            f"{fmt(min(w))}–{fmt(max(w))} ms")


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


def machine(context, sweep_mem):
    cpu = context.get("cpu_model") or (sweep_mem[0]["cpu"] if sweep_mem else platform.processor())
    cores = context.get("num_cpus") or os.cpu_count()
    compiler = context.get("compiler", "unknown")
    return cpu, cores, compiler


# --------------------------------------------------------------------------------------------
# Plots


def plot_sweep(sweep, out_dir, memory=()):
    files = {}
    specs = [
        ("error_vs_build_time", "build_s", "build time (s, median)", "log"),
        ("error_vs_bytes", "total_bytes", "ADF size (MiB)", "log"),
        ("error_vs_frame_time", "cpu_frame_ms", "CPU tracer frame time (ms, 512², median)", "log"),
        ("error_vs_gl_frame_time", "gl_wall_ms", "GL frame time on llvmpipe (ms, wall clock, 512²)", "log"),
    ]
    groups = defaultdict(list)
    for r in sweep:
        groups[(r["mesh"], int(r["res"]), r["mode"])].append(r)
    resolutions = sorted({res for _, res, _ in groups})
    meshes = sorted({mesh for mesh, _, _ in groups})
    for name, col, label, scale in specs:
        if not any(float(r.get(col) or 0) > 0 for r in sweep):
            continue
        # One panel per resolution, a colour per mesh: complete solid, superficial dashed.
        fig, axes = plt.subplots(1, len(resolutions), figsize=(4.2 * len(resolutions) + 1, 4.6),
                                 sharey=True, squeeze=False)
        for ax, res in zip(axes[0], resolutions):
            for (mesh, r_, mode), rs in sorted(groups.items()):
                if r_ != res:
                    continue
                rs = sorted(rs, key=lambda r: r["max_error_vox"])
                xs = [float(r[col]) / (MIB if col == "total_bytes" else 1) for r in rs]
                ys = [max(float(r["band_max_vox"]), 1e-4) for r in rs]
                ax.plot(xs, ys, "o-" if mode == "complete" else "s--",
                        color=plt.cm.tab10(meshes.index(mesh) % 10), label=f"{mesh} {mode}")
            if col == "total_bytes":
                for r in memory:
                    if int(r["res"]) != res:
                        continue
                    x = r["vdb_band_bytes"] / MIB
                    ax.axvline(x, color=plt.cm.tab10(meshes.index(r["mesh"]) % 10), ls=":", lw=1)
                    ax.text(x, 0.98, f" VDB {r['mesh']}", rotation=90, va="top", fontsize=6,
                            color="0.4", transform=ax.get_xaxis_transform())
            ax.set_title(f"{res} voxels", fontsize=9)
            ax.set_xscale(scale)
            ax.set_yscale("log")
            ax.set_xlabel(label, fontsize=8)
            ax.grid(True, which="both", alpha=0.3)
        axes[0][0].set_ylabel("max error in the band (source voxels, 10⁶ points)")
        axes[0][0].legend(fontsize=6)
        fig.tight_layout()
        path = os.path.join(out_dir, name + ".png")
        fig.savefig(path, dpi=110)
        plt.close(fig)
        files[name] = os.path.basename(path)
    return files


def plot_queries(query_rows, out_dir):
    if not query_rows:
        return None
    inputs = sorted({q["input"] for q in query_rows})
    methods = ["adf", "adf-naive", "openvdb-band", "openvdb-extended", "nanovdb-band",
               "nanovdb-extended"]
    by = {(q["input"], q["set"], q["threads"], q["method"]): q["mqps"] for q in query_rows}
    fig, axes = plt.subplots(len(inputs), 1, figsize=(9, 2.6 * len(inputs)), squeeze=False)
    width = 0.8 / len(methods)
    for ax, inp in zip(axes[:, 0], inputs):
        groups = sorted({(q["set"], q["threads"]) for q in query_rows if q["input"] == inp})
        for k, m in enumerate(methods):
            xs = [i + k * width for i in range(len(groups))]
            ys = [by.get((inp, s, t, m), 0) for s, t in groups]
            ax.bar(xs, ys, width, label=m)
        ax.set_xticks([i + 0.4 - width / 2 for i in range(len(groups))])
        ax.set_xticklabels([f"{s}, {t} thr" for s, t in groups], fontsize=8)
        ax.set_ylabel("Mqueries/s")
        ax.set_title(inp, fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0, 0].legend(fontsize=7, ncol=3)
    fig.tight_layout()
    path = os.path.join(out_dir, "queries.png")
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return os.path.basename(path)


def save_log_panels(fig, panels, xlabel, out_dir, name, rect=(0, 0, 1, 1)):
    """Log-log axes (x in powers of two) with their labels; saves out_dir/name.png (the axes
    laid out within rect, figure fractions)."""
    for a, ylabel in panels:
        a.set_xscale("log", base=2)
        a.set_yscale("log")
        a.set_xlabel(xlabel)
        a.set_ylabel(ylabel)
        a.grid(True, which="both", alpha=0.3)
    fig.tight_layout(rect=rect)
    path = os.path.join(out_dir, name + ".png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return os.path.basename(path)


def plot_scaling(scaling, out_dir):
    if not scaling:
        return None
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4.2))
    groups = defaultdict(list)
    for r in scaling:
        groups[(r["mesh"], r["mode"], int(r["threads"]))].append(r)
    for (mesh, mode, t), rs in sorted(groups.items()):
        rs = sorted(rs, key=lambda r: r["res"])
        xs = [int(r["res"]) for r in rs]
        a1.plot(xs, [r["build_s"] for r in rs], "o-", label=f"{mesh} {mode} {t} thr")
        if t == 1:
            a2.plot(xs, [r["total_bytes"] / MIB for r in rs], "o-", label=f"{mesh} {mode}")
    a1.legend(fontsize=7)
    a2.legend(fontsize=7)
    return save_log_panels(fig, ((a1, "build time (s, median)"), (a2, "ADF size (MiB)")),
                           "resolution (voxels along the longest side)", out_dir, "scaling")


def with_full_depth(depth_rows, sweep):
    """The capped-depth rows, each input and mode with its sweep row at the same error (the
    default depth), deepest first, and each row's finest cell in source voxels."""
    default = {(r["mesh"], r["res"]): int(r["max_depth"]) for r in sweep}
    key = lambda r: (r["mesh"], r["res"], r["mode"], r["max_error_vox"])  # noqa: E731
    wanted = {key(r) for r in depth_rows}
    rows = depth_rows + [r for r in sweep if key(r) in wanted]
    return [dict(r, finest_vox=2 ** (default.get((r["mesh"], r["res"]), int(r["max_depth"])) -
                                     int(r["max_depth"])))
            for r in sorted(rows, key=lambda r: (key(r), -r["max_depth"]))]


def plot_depth(depth_rows, out_dir):
    if not depth_rows:
        return None
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 6))
    groups = defaultdict(list)
    for r in depth_rows:
        groups[(r["mesh"], int(r["res"]), r["mode"])].append(r)
    inputs = sorted({(m, r) for m, r, _ in groups})
    for (mesh, res, mode), rs in sorted(groups.items()):
        xs = [r["finest_vox"] for r in rs]
        color = plt.cm.tab20(inputs.index((mesh, res)) % 20)
        style = "o-" if mode == "complete" else "s--"
        label = f"{mesh}@{res} {mode} {fmt(rs[0]['max_error_vox'])} vox"
        a1.plot(xs, [max(r["band_max_vox"], 1e-4) for r in rs], style, color=color, label=label)
        a2.plot(xs, [r["cells"] for r in rs], style, color=color, label=label)
    fig.legend(*a1.get_legend_handles_labels(), loc="lower center", ncol=4, fontsize=6)
    return save_log_panels(fig, ((a1, "max error in the band (source voxels)"), (a2, "cells")),
                           "finest cell allowed by the max depth (source voxels)", out_dir, "depth",
                           rect=(0, 0.2, 1, 1))


# --------------------------------------------------------------------------------------------
# Sections


def parse_name(name):
    # BM_Query/<input>/<set>/<method>/threads:<t>/... ; BM_Rays/<input>/<view>/<method>/threads:<t>
    # BM_Frame/<input>/<view>/<method>/... (adf-gl, dense-gl, pnanovdb-gl, pnanovdb-extended-gl)
    parts = name.split("/")
    m = re.search(r"/threads:(\d+)", name)
    return parts[0], parts[1], parts[2], parts[3], int(m.group(1)) if m else 0


def bench_rows(bench):
    """The adf_bench_vdb results by kind: point queries, CPU ray casts and GL frames."""
    query_rows, ray_rows, frame_rows = [], [], []
    for run, e in bench.items():
        kind, inp, s, method, t = parse_name(run)
        if kind == "BM_Query":
            query_rows.append(dict(input=inp, set=s, method=method, threads=t,
                                   mqps=e.get("items_per_second", 0) / 1e6, ms=ms(e),
                                   dev=e.get("max_dev_vox"), probes=e.get("probes_per_query"),
                                   points=e.get("points")))
        elif kind == "BM_Rays":
            ray_rows.append(dict(input=inp, view=s, method=method, threads=t, ms=ms(e),
                                 mrays=e.get("items_per_second", 0) / 1e6,
                                 hit=e.get("hit_fraction"), agree=e.get("agree_with_adf"),
                                 dt=e.get("depth_diff_med_vox")))
        elif kind == "BM_Frame":
            frame_rows.append(dict(input=inp, view=s, method=method, ms=ms(e),
                                   gpu=e.get("gpu_timer_ms"), hit=e.get("hit_fraction"),
                                   agree=e.get("agree_with_adf"), dt=e.get("depth_diff_med_vox"),
                                   steps=e.get("steps_per_hit"), bytes=e.get("gpu_bytes")))
    return query_rows, ray_rows, frame_rows


def intro_section(a, rel, stamp):
    """The title, the command that made the file, and how to read its figures."""
    md = []
    md.append("# Benchmarks\n")
    md.append(
        "What accuracy costs in time and memory, and adf head to head with OpenVDB and NanoVDB "
        "on the same level sets. Everything below was produced by one command:\n")
    md.append(f"    {a.command}\n")
    md.append(
        f"which ran every program and wrote this file, its plots and the "
        f"raw figures in [`{rel}/`]({rel}/) in {a.seconds / 60:.1f} minutes. {stamp} "
        f"Timings are medians of repeated runs (the count is given with each table); ratios are "
        f"against the peer measured in the same process, minutes apart at most. The machine is "
        f"shared and noisy: trust ratios more than absolute times. (Debian's Google Benchmark "
        f"warns that it was built as DEBUG; each iteration here is a whole pass of points or a "
        f"whole frame, so its own overhead does not show.)\n")
    return md


def inputs_section(memory):
    """The meshes, their level sets and extensions."""
    md = []
    md.append("## Inputs\n")
    md.append(
        "Meshes from Debian's `libcgal-demo` (`data/meshes/*.off`) made into narrow-band level "
        "sets (half width 3 voxels) by OpenVDB's `meshToLevelSet` at the resolution given "
        "(voxels along the mesh's longest side): that grid is **the source** users hold and the "
        "one the peers read (`band` below). The OpenVDB plugin makes of it the sparse source "
        "field the ADF is built from, and its error bound proven against: the band, and "
        "beyond it sparse lattices of distances to the band's surface points, finer near the "
        "surface, interpolated trilinearly (plugins/openvdb/README.md; *extension s* below). "
        "For the peers that must hold distances as far as the ADF does, the bench samples "
        "that field at every voxel of the ADF's domain cube into an OpenVDB grid (`extended` "
        "below; the ADF pipeline never holds one). The domain cube's side is a power of two voxels (so "
        "leaf corners land on source voxels), e.g. 256 voxels for resolution 128, 512 for 256 "
        "and 1024 for 512.\n")
    if memory:
        rows = []
        for r in memory:
            rows.append([r["mesh"], int(r["res"]), fmt(r["voxel"]), f"{int(r['band_active']):,}",
                         f"{int(r['extended_active']):,}", fmt(r["mesh_s"]), fmt(r["extend_s"])])
        md.append(table(["mesh", "res", "voxel (world)", "band voxels", "extended voxels",
                         "level set s", "extension s (1 run)"], rows) + "\n")
    return md


def accuracy_section(sweep, measured, depth_rows, figs, rel, gl):
    """Section 1: error against build time, bytes and frame time."""
    md = []
    # ---- 1. Accuracy vs cost
    md.append("## 1. Accuracy against cost\n")
    if sweep:
        runs = int(sweep[0]["runs"])
        thr = int(sweep[0]["threads"])
        md.append(
            f"Max error swept over {', '.join(fmt(e) for e in sorted({r['max_error_vox'] for r in sweep}, reverse=True))} "
            f"source voxels, complete and superficial (10% rule) ADFs, max depth so that the "
            f"finest cell is one voxel. Build time is the median of {runs} builds with {thr} "
            f"threads, split by stage (the extension is done once per input, column above). "
            f"Error is |ADF − extended source| at 10⁶ random points in the band (a random band "
            f"voxel, jittered) and 10⁶ uniform points in the domain cube, in source voxels; "
            f"*worst/bound* is the largest error divided by the bound the ADF claims at that "
            f"point (≤ 1 means the claim held at every point). A superficial ADF promises the "
            f"absolute bound only in cells that meet the surface and 10% of the distance "
            f"elsewhere, so its *band max* can exceed the requested error (band points up to 3 "
            f"voxels from the surface in cells that miss it), and its *domain max* is large. "
            f"Query speed: one thread, coherent "
            f"`Query::distance` over the band points. *steps/ray*: sphere-tracing steps per pixel of the CPU frame, misses included. Frame: the CPU reference tracer "
            f"(`adf::render::CpuTracer`, {thr} threads) and the GL ray caster "
            f"(`adf::render::GlRenderer::render` on {gl}), 512² front view, median of 3 frames "
            f"each (GL after one untimed frame for shader JIT). The GL column is wall-clock time "
            f"of a whole frame including the read-back of its AOVs; the `GL_TIME_ELAPSED` timer "
            f"query is in the CSV (`gl_frame_ms`) but on llvmpipe it covers only a small part of "
            f"the work ({gl_timer_note(sweep)}), so it is not used.\n")
        header = ["mesh@res", "mode", "err (vox)", "depth", "cells", "texture", "voxels",
                  "normals", "cells+hash", "total", "build s", "subdiv", "normals", "pack",
                  "hash", "band max", "band RMS", "domain max", "domain RMS", "worst/bound",
                  "Mq/s 1t", "CPU frame ms", "steps/ray", "GL frame ms"]
        rows = []
        for r in sweep:
            rows.append([f"{r['mesh']}@{int(r['res'])}", r["mode"], fmt(r["max_error_vox"]),
                         int(r["depth"]), f"{int(r['cells']):,}",
                         f"{int(r['tex_x'])}×{int(r['tex_y'])}×{int(r['tex_z'])}",
                         fmt_bytes(r["voxel_bytes"]), fmt_bytes(r["normal_bytes"]),
                         fmt_bytes(r["cell_bytes"] + r["hash_bytes"]), fmt_bytes(r["total_bytes"]),
                         fmt(r["build_s"]), fmt(r["subdivide_s"]), fmt(r["normals_s"]),
                         fmt(r["pack_s"]), fmt(r["hash_s"]), fmt(r["band_max_vox"]),
                         fmt(r["band_rms_vox"]), fmt(r["domain_max_vox"]), fmt(r["domain_rms_vox"]),
                         fmt(r["worst_ratio"]), fmt(r["query_mqps_1t"]), fmt(r["cpu_frame_ms"]),
                         fmt(r["mean_iter"]),
                         fmt(r["gl_wall_ms"]) if r["gl_wall_ms"] else "–"])
        md.append(table(header, rows) + "\n")
        viol = sum(int(r["violations"]) for r in measured)
        md.append(
            f"Points where the error exceeded the claimed bound: **{viol}** of "
            f"{int(2 * sum(r['error_points'] for r in measured)):,} checked"
            + (" (these ADFs and those of the max-depth table below)" if depth_rows else "")
            + ".\n")
        for key, title in (("error_vs_build_time", "Error against build time"),
                           ("error_vs_bytes", "Error against size"),
                           ("error_vs_frame_time", "Error against CPU frame time"),
                           ("error_vs_gl_frame_time", "Error against GL frame time (llvmpipe)")):
            if key in figs:
                md.append(f"![{title}]({rel}/{figs[key]})\n")
    return md


def depth_section(depth_rows, dfig, rel):
    """Section 1, max depth: the same builds with the max depth capped."""
    md = []
    md.append("### Max depth\n")
    below = sorted({int(math.log2(r["finest_vox"])) for r in depth_rows} - {0})
    md.append(
        f"The same builds and measurements with the max depth capped "
        f"{', '.join(map(str, below))} level(s) below "
        "the default, at the tightest error swept for each mode (the default-depth row, from "
        "the table above, is included). Leaves at the cap that miss the requested error are "
        "kept: the ADF then claims the worst error it measured in them (*bound*, source "
        "voxels), and *worst/bound* checks that claim at the same 2×10⁶ points. *finest*: "
        "the side of the deepest cells allowed, in source voxels.\n")
    rows = []
    for r in depth_rows:
        rows.append([f"{r['mesh']}@{int(r['res'])}", r["mode"], fmt(r["max_error_vox"]),
                     int(r["max_depth"]), int(r["finest_vox"]), f"{int(r['cells']):,}",
                     fmt_bytes(r["total_bytes"]), fmt(r["build_s"]), fmt(r["bound_abs_vox"]),
                     fmt(r["band_max_vox"]), fmt(r["band_rms_vox"]), fmt(r["domain_max_vox"]),
                     fmt(r["worst_ratio"]), fmt(r["cpu_frame_ms"]),
                     fmt(r["gl_wall_ms"]) if r["gl_wall_ms"] else "–"])
    md.append(table(["mesh@res", "mode", "err (vox)", "max depth", "finest (vox)", "cells",
                     "total", "build s", "bound", "band max", "band RMS", "domain max",
                     "worst/bound", "CPU frame ms", "GL frame ms"], rows) + "\n")
    if dfig:
        md.append(f"![Error and cells against max depth]({rel}/{dfig})\n")
    return md


def paper_section(sweep, cores):
    """Section 1, against the paper's Table 1."""
    md = []
    # Paper comparison
    arm = [r for r in sweep if r["mesh"] == "armadillo"]
    md.append("### Against the paper's Table 1\n")
    md.append(
        "Bastos & Celes report (Table 1, as far as the extracted text can be read) for the "
        "Armadillo a depth-8 ADF with max error 3×10⁻⁴ of the unit domain: about 489,000 "
        "cells, generation 562 s (ADF generation from the mesh, smooth normals, packing and "
        "perfect hash together) on a 2008 PC, and 76 Hz at 512² on a GeForce 8800 GTX; their "
        "ten ADFs hold 187k–741k cells with voxel textures of about 170–273 texels a side, "
        "made in 428–21,442 s. Their error is relative to the unit cube: 3×10⁻⁴ of our "
        "512-voxel domain (resolution 256) is 0.15 source voxels, 1×10⁻⁴ is 0.05.\n")
    if arm:
        best = min(arm, key=lambda r: abs(r["max_error_vox"] * r["voxel"] /
                                          (r["voxel"] * 2 ** int(r["max_depth"])) - 3e-4))
        rel_err = best["max_error_vox"] / 2 ** int(best["max_depth"])
        md.append(
            f"Our closest point: armadillo@{int(best['res'])} {best['mode']} at "
            f"{fmt(best['max_error_vox'])} voxels ({rel_err:.1e} of the domain), depth "
            f"{int(best['depth'])}: {int(best['cells']):,} cells, texture "
            f"{int(best['tex_x'])}×{int(best['tex_y'])}×{int(best['tex_z'])}, built in "
            f"{fmt(best['build_s'])} s (plus {fmt(best['extend_s'])} s of band extension) on "
            f"{cores} shared cores. The paper's time includes computing distances from the "
            f"mesh, which here is OpenVDB's meshToLevelSet and the extension (see Inputs); "
            f"our builder checks every source voxel of a cell (exact bound) rather than a "
            f"few samples. Frame rates are not comparable: we have no GPU here (llvmpipe "
            f"runs the shader on the CPU).\n")
    return md


def memory_section(memory, sweep):
    """Section 2: ADF bytes against the VDB, NanoVDB and dense grids."""
    md = []
    # ---- 2. Memory
    md.append("## 2. Memory\n")
    if memory and sweep:
        md.append(
            "ADF bytes (voxel texture + normal texture + cell table + offset table) against the "
            "source VDB (`memUsage()` of the band grid users hold, and of the extended grid the "
            "ADF reproduces), the NanoVDB buffers of both (`openToNanoVDB`) and a dense float "
            "grid of the band's bounding box and of the ADF's domain cube. The ADF is superficial with max error 0.5 and 1 "
            "voxel (what `adf convert` builds by default is 0.5) and complete at 0.5. The VDB "
            "grids are exact with respect to themselves; the ADF is within its bound of the "
            "extended grid, so these are sizes at matched accuracy to within that bound. "
            "A superficial ADF (like the narrow band) is accurate near the surface only; a "
            "complete one, like the extended grid, everywhere.\n")
        rows = []
        for r in memory:
            key = (r["mesh"], int(r["res"]))
            pick = {}
            for s in sweep:
                if (s["mesh"], int(s["res"])) == key:
                    pick[(s["mode"], s["max_error_vox"])] = s["total_bytes"]
            sup05 = pick.get(("superficial", 0.5))
            sup1 = pick.get(("superficial", 1.0))
            com05 = pick.get(("complete", 0.5))
            vb = r["vdb_band_bytes"]
            cells = [f"{key[0]}@{key[1]}"]
            cells += [fmt_bytes(x) if x else "–" for x in (sup05, sup1, com05)]
            cells += [fmt_bytes(vb), fmt_bytes(r["vdb_extended_bytes"]), fmt_bytes(r["nano_band_bytes"]),
                      fmt_bytes(r["nano_extended_bytes"]), fmt_bytes(r["dense_bbox_bytes"]),
                      fmt_bytes(r["dense_cube_bytes"])]
            cells += [f"{sup05 / vb:.2f}×" if sup05 else "–",
                      f"{sup05 / r['nano_band_bytes']:.2f}×" if sup05 else "–",
                      f"{com05 / r['vdb_extended_bytes']:.3f}×" if com05 else "–"]
            rows.append(cells)
        md.append(table(["input", "ADF sup 0.5", "ADF sup 1", "ADF compl 0.5", "VDB band",
                         "VDB extended", "NanoVDB band", "NanoVDB extended", "dense bbox",
                         "dense domain",
                         "ADF sup 0.5 / VDB band", "ADF sup 0.5 / NanoVDB band",
                         "ADF compl 0.5 / VDB extended"], rows) + "\n")
    return md


def queries_section(query_rows, qfig, rel):
    """Section 3: point queries against OpenVDB and NanoVDB."""
    md = []
    # ---- 3. Point queries
    md.append("## 3. Point queries\n")
    if query_rows:
        pts = int(max(q["points"] or 0 for q in query_rows))
        md.append(
            f"{pts:,} world points per pass, one pass per repetition, median of the repetitions "
            f"(`--benchmark_repetitions` in the command above). Sets: *band*, random points "
            f"in the narrow band; *box*, uniform in the band's bounding box (mostly outside the "
            f"band, where the band grid answers its clamped background from a tile, cheaply but "
            f"not a distance); *path*, 256 evenly spaced points along random segments of the "
            f"box, in order (what a ray marcher asks). All methods run the same TBB loop "
            f"(chunks of 1024 points, one accessor or `Query` per chunk, every result written "
            f"out) under `tbb::global_control` with 1 or 2 threads. adf = `adf::queryBatch` "
            f"(coherent linear search, paper §3.4) on the default superficial ADF (max error 0.5 "
            f"voxel); adf-naive restarts every search at level 1; OpenVDB = "
            f"`tools::BoxSampler` through a `ConstAccessor`; NanoVDB = `SampleFromVoxels<…,1>` "
            f"through its `ReadAccessor`. *max dev* is the largest |answer − extended source| "
            f"in voxels; *probes* the hash probes per query of one sequential pass.\n")
        by = {(q["input"], q["set"], q["threads"], q["method"]): q for q in query_rows}
        rows = []
        for (inp, s, t) in sorted({(q["input"], q["set"], q["threads"]) for q in query_rows}):
            g = lambda m: by.get((inp, s, t, m))  # noqa: E731
            adf = g("adf")
            if not adf:
                continue
            cells = [inp, s, t]
            for m in ("adf", "adf-naive", "openvdb-band", "openvdb-extended", "nanovdb-band",
                      "nanovdb-extended"):
                cells.append(fmt(g(m)["mqps"]) if g(m) else "–")
            for m in ("openvdb-band", "openvdb-extended", "nanovdb-band", "nanovdb-extended"):
                cells.append(f"{adf['mqps'] / g(m)['mqps']:.2f}×" if g(m) else "–")
            cells.append(fmt(adf["dev"]))
            cells.append(fmt(by[(inp, s, t, "openvdb-band")]["dev"]) if g("openvdb-band") else "–")
            cells.append(fmt(adf["probes"]))
            cells.append(fmt(g("adf-naive")["probes"]) if g("adf-naive") else "–")
            rows.append(cells)
        md.append(table(["input", "set", "threads", "adf Mq/s", "adf-naive", "OpenVDB band",
                         "OpenVDB ext", "NanoVDB band", "NanoVDB ext", "adf / OpenVDB band",
                         "adf / OpenVDB ext", "adf / NanoVDB band", "adf / NanoVDB ext",
                         "adf max dev (vox)", "OpenVDB band max dev", "probes", "naive probes"],
                        rows) + "\n")
        if qfig:
            md.append(f"![Point queries]({rel}/{qfig})\n")
    return md


def rays_section(ray_rows, frame_rows, gl, context):
    """Section 4: ray casting on the CPU against OpenVDB and NanoVDB, and GL frames."""
    md = []
    # ---- 4. Ray casting
    md.append("## 4. Ray casting\n")
    if ray_rows:
        frame = context.get("frame", "512")
        md.append(
            f"{frame}×{frame} primary rays per frame from the renderer's preset cameras (front, "
            f"iso) framing the ADF's surface; every method traces the same rays (the CPU "
            f"tracer's `traceSetup` carried to world space). adf-cpu = the project's CPU "
            f"tracer (`CpuTracer::render`: the certified cell walk with exact hits, coherent "
            f"queries, float arithmetic, smooth "
            f"normals and every AOV) on the default superficial ADF; openvdb-lsri = "
            f"`tools::LevelSetRayIntersector::intersectsWS` (hit point and normal) on the band "
            f"grid; nanovdb-zc = `nanovdb::ZeroCrossing` (HDDA) on the band grid's NanoVDB, with "
            f"a central-difference normal. *agree* is the fraction of pixels whose hit/miss "
            f"matches adf-cpu; *Δdepth* the median |t − t_adf| of pixels both hit, in voxels. The adf "
            f"tracer's hits are the zero crossings of its reconstruction (within its bound, 0.5 "
            f"voxel, of the level set); LevelSetRayIntersector refines its crossing too, while "
            f"ZeroCrossing returns the voxel where the sign changes, which is what its Δdepth "
            f"shows.\n")
        by = {(r["input"], r["view"], r["threads"], r["method"]): r for r in ray_rows}
        rows = []
        for (inp, v, t) in sorted({(r["input"], r["view"], r["threads"]) for r in ray_rows}):
            adf = by.get((inp, v, t, "adf-cpu"))
            vdb = by.get((inp, v, t, "openvdb-lsri"))
            nano = by.get((inp, v, t, "nanovdb-zc"))
            if not adf:
                continue
            rows.append([inp, v, t, fmt(adf["ms"]), fmt(vdb["ms"]) if vdb else "–",
                         fmt(nano["ms"]) if nano else "–", fmt(adf["mrays"]),
                         f"{vdb['ms'] / adf['ms']:.2f}×" if vdb else "–",
                         f"{nano['ms'] / adf['ms']:.2f}×" if nano else "–",
                         fmt(adf["hit"]), fmt(vdb["agree"]) if vdb else "–",
                         fmt(nano["agree"]) if nano else "–", fmt(vdb["dt"]) if vdb else "–",
                         fmt(nano["dt"]) if nano else "–"])
        md.append(table(["input", "view", "threads", "adf-cpu ms", "OpenVDB ms", "NanoVDB ms",
                         "adf Mrays/s", "adf speed-up vs OpenVDB", "adf speed-up vs NanoVDB",
                         "adf hit fraction", "agree OpenVDB", "agree NanoVDB", "Δdepth OpenVDB",
                         "Δdepth NanoVDB"], rows) + "\n")
    else:
        md.append("Not measured in this run (the renderer's CPU tracer was not built).\n")
    if frame_rows:
        md.append(gl_frames(frame_rows, gl, context.get("frame", "512")))
    return md


def coherence_section(query_rows, ray_rows):
    """Section 4, coherence: the resumed cell search against a search from the root."""
    md = []
    # ---- Coherence
    coh = [(q, by2) for q in query_rows if q["method"] == "adf" and q["set"] == "path"
           for by2 in [next((x for x in query_rows if x["method"] == "adf-naive" and
                             x["input"] == q["input"] and x["set"] == "path" and
                             x["threads"] == q["threads"]), None)] if by2]
    md.append("### Coherence (resume level)\n")
    if coh:
        rows = [[q["input"], q["threads"], fmt(q["probes"]), fmt(n["probes"]),
                 fmt(q["mqps"]), fmt(n["mqps"]), f"{(q['mqps'] / n['mqps'] - 1) * 100:.0f}%"]
                for q, n in coh]
        md.append(
            "The paper reports ~30% faster ray casting with the coherent linear search. Here: "
            "the *path* set (ordered points along segments), coherent against naive search:\n")
        md.append(table(["input", "threads", "probes/query coherent", "naive",
                         "Mq/s coherent", "naive", "speed-up"], rows) + "\n")
    ray_by = {(r["input"], r["view"], r["threads"], r["method"]): r for r in ray_rows}
    ray_coh = [(k, r, ray_by[k[:3] + ("adf-cpu-naive",)]) for k, r in sorted(ray_by.items())
               if k[3] == "adf-cpu" and k[:3] + ("adf-cpu-naive",) in ray_by]
    if ray_coh:
        md.append(
            "On rays: the CPU tracer's frames (section 4) with coherence on (adf-cpu) and off "
            "(adf-cpu-naive: `CpuTracer::setCoherent(false)`, every cell search starts at the "
            "root); same rays, same hits (*agree* is the naive frame's hit mask against the "
            "coherent one):\n")
        rows = [[k[0], k[1], k[2], fmt(r["ms"]), fmt(n["ms"]),
                 f"{(n['ms'] / r['ms'] - 1) * 100:.0f}%", fmt(n["agree"])]
                for k, r, n in ray_coh]
        md.append(table(["input", "view", "threads", "coherent ms", "naive ms",
                         "speed-up from coherence", "agree"], rows) + "\n")
    return md


def scaling_section(scaling, cores, sfig, rel):
    """Section 5: build time and bytes as the resolution doubles."""
    md = []
    # ---- 5. Scaling
    md.append("## 5. Scaling\n")
    if scaling:
        md.append(
            f"Build time (median of {int(scaling[0]['runs'])}; extension excluded) and bytes as "
            f"the resolution doubles, max error 0.5 voxel, with 1 and {cores} threads.\n")
        groups = defaultdict(dict)
        for r in scaling:
            groups[(r["mesh"], r["mode"], int(r["res"]))][int(r["threads"])] = r
        rows = []
        for (mesh, mode, res), d in sorted(groups.items()):
            ts = sorted(d)
            r1, rn = d[ts[0]], d[ts[-1]]
            rows.append([mesh, mode, res, f"{int(r1['cells']):,}", fmt_bytes(r1["total_bytes"]),
                         fmt(r1["extend_s"]), fmt(r1["build_s"]), fmt(rn["build_s"]),
                         f"{r1['build_s'] / rn['build_s']:.2f}×"])
        md.append(table(["mesh", "mode", "res", "cells", "bytes", "extension s", "build s 1 thr",
                         f"build s {cores} thr", "speed-up"], rows) + "\n")
        if sfig:
            md.append(f"![Scaling]({rel}/{sfig})\n")
    return md


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--raw", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--mode", default="quick")
    ap.add_argument("--command", default="scripts/bench.sh")
    ap.add_argument("--seconds", type=float, default=0)
    ap.add_argument("--commit", default="unknown")
    a = ap.parse_args()

    raw = a.raw
    measured = read_csv(os.path.join(raw, "sweep.csv"))
    sweep = [r for r in measured if r["tag"] == "sweep"]
    depth_rows = with_full_depth([r for r in measured if r["tag"] == "depth"], sweep)
    memory = read_csv(os.path.join(raw, "memory.csv"))
    scaling = read_csv(os.path.join(raw, "scaling.csv"))
    bench, context = read_bench(raw)
    cpu, cores, compiler = machine(context, memory)
    gl = context.get("gl", "no OpenGL context")
    date = context.get("date") or datetime.datetime.utcnow().strftime("%Y-%m-%d %H:%M UTC")
    rel = os.path.relpath(raw, os.path.dirname(os.path.abspath(a.out)))
    stamp = (f"Machine: {cpu}, {cores} logical cores; compiler {compiler}; commit `{a.commit}`; "
             f"{date}.")

    query_rows, ray_rows, frame_rows = bench_rows(bench)

    figs = plot_sweep(sweep, raw, memory)
    qfig = plot_queries(query_rows, raw)
    sfig = plot_scaling(scaling, raw)
    dfig = plot_depth(depth_rows, raw)

    md = intro_section(a, rel, stamp)
    md += inputs_section(memory)
    md += accuracy_section(sweep, measured, depth_rows, figs, rel, gl)
    if depth_rows:
        md += depth_section(depth_rows, dfig, rel)
        md += paper_section(sweep, cores)
    md += memory_section(memory, sweep)
    md += queries_section(query_rows, qfig, rel)
    md += rays_section(ray_rows, frame_rows, gl, context)
    md += coherence_section(query_rows, ray_rows)
    md += scaling_section(scaling, cores, sfig, rel)

    # ---- Analytic
    ana = os.path.join(raw, "sweep_analytic.md")
    if os.path.exists(ana):
        md.append("## Analytic torus (core only)\n")
        md.append("`adf_sweep_analytic torus` (no OpenVDB: the exact torus distance is the "
                  "source; error is estimated from samples):\n")
        md.append(open(ana).read().strip() + "\n")

    # ---- 6. Conversion cost against resolution (bench/growth.py writes it; kept across runs)
    growth = os.path.join(os.path.dirname(a.out), "bench", "growth.md")
    if os.path.exists(growth):
        md.append(open(growth).read().strip() + "\n")

    # ---- 7. GL frame rates on a GPU (bench/gpu.sh writes its table; kept across runs)
    md.append(gpu_section(os.path.join(os.path.dirname(a.out), "bench", "gpu", "gpu.md")))

    # ---- Findings
    md.append("## Where adf wins and where it loses\n")
    md.append(findings(sweep, memory, query_rows, ray_rows, frame_rows) + "\n")
    md.append("## Not measured\n")
    md.append(not_measured(a.mode, memory, frame_rows, os.path.exists(ana)) + "\n")

    # ---- 8 and after: written from the scripts of bench/ that scripts/bench.sh does not run
    # (tet meshes, crack-free, rays, corpora, surface meshes, open meshes); kept as they are in
    # the file being replaced.
    md.extend(kept_sections(a.out, first=8))

    with open(a.out, "w") as f:
        f.write("\n".join(md))


def kept_sections(path, first):
    """The sections of the existing file at @p path numbered @p first or more ("## 8. ...")."""
    if not os.path.exists(path):
        return []
    text = open(path).read()
    parts = ["## " + p for p in text.split("\n## ")[1:]]
    numbered = [(re.match(r"## (\d+)\. ", p), p) for p in parts]
    return [p.rstrip() + "\n" for m, p in numbered if m and int(m.group(1)) >= first]


def gpu_section(table):
    """How to measure GL frame rates on a GPU machine, and bench/gpu.sh's last table if any."""
    md = ["## 7. GL frame rates on a GPU (bench/gpu.sh)\n",
          "On a machine with a GPU (NVIDIA: its EGL device; `src/render/gl/include/adf/gl/gl_context.h` prefers a "
          "hardware EGL device to Mesa's llvmpipe, `ADF_EGL_DEVICE=<index>` or `=surfaceless` "
          "picks one), run\n",
          "    bench/gpu.sh                # builds build/ first if adf_bench_vdb is missing\n",
          "It traces armadillo, fandisk, knot1 and ChineseDragon-10kv at 256 and 512 voxels, at "
          "512×512 and 1920×1080, with adf-gl and its peers of §4 on the same rays "
          "(`adf_bench_vdb --gl-only`), times each frame with a `GL_TIME_ELAPSED` timer query "
          "(5 warm-up frames excluded, median of 50) and writes "
          "[`bench/gpu/gpu.md`](bench/gpu/gpu.md) (with `gpu.csv`, `gpu.json`): the GL renderer, "
          "vendor and driver, ms and Hz for each method and each peer's time over adf-gl's. The "
          "paper reports 68–108 Hz at 512² on a GeForce 8800 GTX; the goal on a current "
          "datacentre GPU is ≥ 2000 Hz at 512². `bench/gpu.sh --quick` (one tiny input, 64×64, "
          "on llvmpipe) is the CTest test `bench_gpu_quick` (label `gl`), so the script is run "
          "in CI.\n"]
    if not os.path.exists(table):
        md.append("No table yet: bench/gpu.sh has not been run.\n")
        return "\n".join(md)
    body = open(table).read().split("\n", 1)[1].strip()  # its own title off
    md.append("The last table it wrote:\n")
    md.append(body.replace("\n# ", "\n### ") + "\n")
    return "\n".join(md)


GL_PEERS = (("dense-gl", "dense"), ("pnanovdb-gl", "NanoVDB band"),
            ("pnanovdb-extended-gl", "NanoVDB ext"))


def gl_frames(frame_rows, gl, frame):
    """The GL frame table: the ray caster against its peers, same rays and budget."""
    by = {(f["input"], f["view"], f["method"]): f for f in frame_rows}
    out = [
        f"GL frames ({gl}), {frame}×{frame}, same cameras as above: adf-gl is the project's ray "
        f"caster (`GlRenderer::render`, every AOV read back) on the default superficial ADF; its "
        f"peers (`bench/gl_peers.cpp`, `bench/shaders/`) run sphere tracing (adf-gl walks "
        f"cells instead, docs/RENDERING.md) in a "
        f"fragment shader over a full-screen triangle, on the same rays, hit tolerance (1.5 × "
        f"the ADF's error bound) and iteration cap (128), entering at the ADF's domain cube and "
        f"stepping by the field's value, with the same Phong shading and a central-difference "
        f"normal: *dense* = the extended grid resampled at the domain cube's voxel nodes into a "
        f"dense `GL_R32F` 3D texture filtered by the texture unit (`GL_LINEAR`); *NanoVDB band* "
        f"= the band grid users hold, `openToNanoVDB`, in a shader storage buffer read through "
        f"`PNanoVDB.h` (GLSL mode; one read accessor per ray, 8 `pnanovdb_read_float` lookups "
        f"per trilinear sample), so beyond the band it reads the clamped background and steps "
        f"3 voxels at a time (a long way across a large domain, within the same 128-step cap: "
        f"across a 1024-voxel cube many rays run out of steps before the surface, which is why "
        f"its hit mask agrees least at 512 voxels); "
        f"*NanoVDB ext* = the same on the extended grid (the field the ADF "
        f"reproduces). Time: wall clock of one frame (draw, then read-back of the targets, which "
        f"waits for the frame), median of the repetitions of 3 frames each after one untimed "
        f"frame for shader JIT and upload; the `GL_TIME_ELAPSED` query is in the JSON "
        f"(`gpu_timer_ms`; see §1 for why it is not used). The superficial ADF steps by (1 − its "
        f"relative bound) × the distance (paper §4.2, about 0.9), the peers by the full value. "
        f"**adf time / peer time**: above "
        f"1 the ADF is slower than that peer, below 1 faster. *agree* = share of pixels whose "
        f"hit/miss matches adf-gl's (the others are silhouette pixels, where the ADF's "
        f"reconstruction, within its 0.5-voxel bound of the field, decides a grazing ray the "
        f"other way: with a complete ADF at 0.1 voxel the masks agree on 99.98%, knot1@64, "
        f"256²); *steps/hit* = "
        f"sphere-tracing steps per hit pixel.\n"]
    rows = []
    for (inp, v) in sorted({(f["input"], f["view"]) for f in frame_rows}):
        adf = by.get((inp, v, "adf-gl"))
        if not adf:
            continue
        peers = [by.get((inp, v, m)) for m, _ in GL_PEERS]
        cells = [inp, v, fmt(adf["ms"])]
        cells += [fmt(p["ms"]) if p else "–" for p in peers]
        cells += [f"{fmt(adf['ms'] / p['ms'])}×" if p else "–" for p in peers]
        cells += [f"{p['agree'] * 100:.2f}%" if p else "–" for p in peers]
        cells += [fmt(f["steps"]) if f else "–" for f in [adf] + peers]
        rows.append(cells)
    names = [n for _, n in GL_PEERS]
    out.append(table(["input", "view", "adf-gl ms"] + [f"{n} ms" for n in names] +
                     [f"adf time / {n} time" for n in names] +
                     [f"agree {n}" for n in names] +
                     ["steps/hit adf"] + [f"steps/hit {n}" for n in names], rows) + "\n")
    sizes = {}
    for f in frame_rows:
        if f.get("bytes"):
            sizes.setdefault(f["input"], {})[f["method"]] = f["bytes"]
    if sizes:
        out.append("What each GL tracer holds on the GPU (the ADF's textures and tables; the "
                   "dense texture; the NanoVDB buffers):\n")
        rows = [[inp] + [fmt_bytes(d[m]) if m in d else "–"
                         for m in ["adf-gl"] + [m for m, _ in GL_PEERS]]
                for inp, d in sorted(sizes.items())]
        out.append(table(["input", "adf-gl"] + names, rows) + "\n")
    return "\n".join(out)


def span(values, digits=2, unit="×", show=None):
    """'lo–hi' of values (one figure when both read the same), each shown by show (default: a
    fixed number of digits), followed by unit."""
    show = show or (lambda x: f"{x:.{digits}f}")
    a, b = show(min(values)), show(max(values))
    return f"{a}{unit}" if a == b else f"{a}–{b}{unit}"


def findings(sweep, memory, query_rows, ray_rows, frame_rows):
    out = []
    if memory and sweep:
        sup, com = [], []
        for r in memory:
            for x in sweep:
                if (x["mesh"], x["res"]) != (r["mesh"], r["res"]) or x["max_error_vox"] != 0.5:
                    continue
                if x["mode"] == "superficial":
                    sup.append(x["total_bytes"] / r["vdb_band_bytes"])
                else:
                    com.append(x["total_bytes"] / r["vdb_extended_bytes"])
        normals = [x["normal_bytes"] / x["total_bytes"] for x in sweep
                   if x["mode"] == "superficial" and x["max_error_vox"] == 0.5 and x["total_bytes"]]
        if sup:
            verdict = ("smaller" if max(sup) < 1 else
                       "larger" if min(sup) > 1 else "sometimes smaller, sometimes larger")
            who = "adf wins" if max(sup) < 1 else "adf loses" if min(sup) > 1 else "mixed"
            out.append(
                f"- **Bytes vs the source VDB ({who})**: the default superficial ADF (0.5 "
                f"voxel) is {span(sup)} the band grid's `memUsage()` and its NanoVDB buffer "
                f"({verdict}); "
                + (f"{span([100 * n for n in normals], digits=0, unit='%')} of it is the normal "
                   f"texture, and " if normals else "")
                + "its 3×3×3 blocks replicate shared corners." + (
                    f" A complete ADF at 0.5 voxel, which holds distances over the whole domain "
                    f"like the extended grid, is {span(com, 3)} the extended grid's `memUsage()`."
                    if com else ""))
    if query_rows:
        by = {(q["input"], q["set"], q["threads"], q["method"]): q for q in query_rows}
        for peer in ("openvdb-band", "nanovdb-band", "openvdb-extended", "nanovdb-extended"):
            rs = [by[k]["mqps"] / by[k[:3] + (peer,)]["mqps"] for k in by
                  if k[3] == "adf" and k[:3] + (peer,) in by]
            if rs:
                out.append(f"- **Queries vs {peer}**: adf answers {span(rs)} as many queries "
                           f"per second (all sets, inputs and thread counts; per set in §3).")

        def ratio_in(set_name, peer):
            return [by[k]["mqps"] / by[k[:3] + (peer,)]["mqps"] for k in by
                    if k[3] == "adf" and k[1] == set_name and k[:3] + (peer,) in by]
        nb = ratio_in("band", "nanovdb-band")
        npth = ratio_in("path", "nanovdb-band")
        nbox = ratio_in("box", "nanovdb-band")
        if nb and npth and nbox:
            out.append(
                f"  Against NanoVDB on the band grid adf is {span(nb)} as fast on random band "
                f"points, {span(nbox)} on uniform box points and {span(npth)} on coherent paths. "
                f"Where adf loses the cause is its search: every adf query builds a cell key and "
                f"probes the hash once per level it walks (*probes* ≈ 1 along paths with "
                f"coherence, 1–2.5 on random points), in double precision, then filters 8 "
                f"voxels of a 3×3×3 block; a VDB accessor that still holds the leaf node of the "
                f"previous point needs no search at all, which is the common case along a path, "
                f"and outside the band it returns the background from a tile in a few loads (a "
                f"clamped value, not a distance: see *OpenVDB band max dev*). Where adf wins "
                f"(random band points, mostly at 256 voxels) the cause is size: its cell table and "
                f"voxels (a few MiB) stay in cache while random points scatter over the band "
                f"grid's leaves; and against the extended grids, which hold distances as far as "
                f"the ADF does, adf is faster on box and path points because it stores far less.")
    if ray_rows:
        by = {(r["input"], r["view"], r["threads"], r["method"]): r for r in ray_rows}
        for peer in ("openvdb-lsri", "nanovdb-zc"):
            rs = [by[k[:3] + (peer,)]["ms"] / by[k]["ms"] for k in by
                  if k[3] == "adf-cpu" and k[:3] + (peer,) in by]
            if rs:
                who = "adf wins" if min(rs) > 1 else "adf loses" if max(rs) < 1 else "mixed"
                out.append(f"- **Rays vs {peer} ({who})**: the adf CPU tracer is {span(rs)} "
                           f"as fast (time of {peer} / time of adf, same rays, same cores).")
        steps = [r["mean_iter"] for r in sweep if r["mode"] == "superficial" and
                 r["max_error_vox"] == 0.5]
        st = f"{min(steps):.1f}–{max(steps):.1f}" if steps else "several"
        out.append(
            f"  The cell walk pays one hash search and 8 corner reads per cell it visits ({st} "
            f"cells per pixel on average here), and the CPU tracer also reads the normal "
            f"texture and fills every AOV; the VDB intersectors skip empty space by a "
            f"hierarchical DDA over tiles and internal nodes and read voxel values only inside "
            f"the band.")
    if frame_rows:
        gl = [f["ms"] for f in frame_rows if f["method"] == "adf-gl"]
        out.append(
            f"- **GL ray caster**: on llvmpipe (no GPU here) a frame (size as in §4) takes "
            f"{fmt(min(gl))}–{fmt(max(gl))} ms ({fmt(1e3 / max(gl))}–{fmt(1e3 / min(gl))} Hz) "
            f"on the same 2 cores; no figure for a GPU was measured.")
        by = {(f["input"], f["view"], f["method"]): f for f in frame_rows}
        for m, name in GL_PEERS:
            rs = [by[k]["ms"] / by[k[:2] + (m,)]["ms"] for k in by
                  if k[2] == "adf-gl" and k[:2] + (m,) in by]
            ag = [by[k[:2] + (m,)]["agree"] for k in by
                  if k[2] == "adf-gl" and k[:2] + (m,) in by]
            if rs:
                verdict = ("adf slower" if min(rs) > 1 else "adf faster" if max(rs) < 1 else
                           "adf sometimes faster, sometimes slower")
                out.append(
                    f"  Against the {name} peer (`{m}`, same rays and budget) adf-gl's frame "
                    f"time is {span(rs)} its time ({verdict}); their hit masks agree on "
                    f"{min(ag) * 100:.1f}–{max(ag) * 100:.1f}% of the pixels.")
        out.append(
            "  The dense texture is one filtered fetch a step, as cheap as a field gets on a GPU, "
            "but its size grows with the cube of the domain; the ADF pays a hash search per step "
            "for its small size. PNanoVDB pays a tree walk (or an accessor hit) for each of 8 "
            "voxels a step, and on the band grid also short steps outside the band.")
    if sweep:
        by_res = defaultdict(lambda: ([], []))
        for r in sweep:
            by_res[int(r["res"])][0].append(r["extend_s"])
            by_res[int(r["res"])][1].append(r["build_s"])
        parts = [f"{res} voxels (a {2 * res}³ cube): extension {span(e, unit='', show=fmt)} s, "
                 f"builds {span(b, unit='', show=fmt)} s" for res, (e, b) in sorted(by_res.items())]
        out.append(
            "- **Build time**: " + "; ".join(parts) + " (a build: subdivision, normals, "
            "packing, hash, over every error and mode of §1; the extension is the sparse field "
            "of the band, once per input). Whole `adf convert` processes against OpenVDB's own "
            "level-set time are in §6.")
    return "\n".join(out) if out else "No comparison was run."


def missing_peers(frame_rows):
    """A line naming the GL peers left out of some inputs (adf_bench_vdb's log says why)."""
    have = defaultdict(set)
    for f in frame_rows:
        have[f["input"]].add(f["method"])
    gaps = [f"{m} at {inp}" for inp, ms_ in sorted(have.items()) if "adf-gl" in ms_
            for m, _ in GL_PEERS if m not in ms_]
    if not gaps:
        return ""
    return (f"- GL peers missing from this run's figures: {', '.join(gaps)}. adf_bench_vdb "
            f"leaves out a peer whose data exceed the context's limits (llvmpipe's "
            f"`GL_MAX_SHADER_STORAGE_BLOCK_SIZE`, 128 MiB, for a NanoVDB buffer: the extended "
            f"grid's from resolution 256 up; `GL_MAX_3D_TEXTURE_SIZE` for the dense texture), and the "
            f"dense texture above 2 GiB (a 1025³ float texture and its staging copy would not fit "
            f"beside the extended grids in this machine's 23 GB), and says so in its log.")


def not_measured(mode, memory, frame_rows, analytic):
    res = sorted({int(r["res"]) for r in memory}) if memory else []
    items = [
        f"- Resolutions: this run used {', '.join(map(str, res)) or '–'} voxels. 1024 voxels is "
        "not run here: the peers' extended grid holds every voxel of the 2048³ domain cube (34 "
        "GB of floats). adf itself converts up to 2048 voxels (§6).",
        "" if analytic else "- The core's analytic sweep (`adf_sweep_analytic torus`, quoted in "
        "the README) runs only with `--full`: it takes minutes, sampling 10⁶ points near the "
        "surface by rejection.",
        "- Quick mode: 10⁶ query points per set (`--full` runs 10⁷), 3 "
        "repetitions, and no complete ADF at 0.1 voxel from resolution 256 up (millions of cells, "
        "about a minute a build on this machine; `--full` builds it)." if mode == "quick" else "",
        "- GPU frame times: no GPU on the machine that ran this; the GL figures are Mesa llvmpipe (the shader "
        "on the CPU) and say nothing about a GPU." if frame_rows else
        "- GL frame times: no OpenGL context was available.",
        missing_peers(frame_rows),
        "- `vdb_render` was not timed (its output includes shading and file writing; the "
        "intersector it uses, `LevelSetRayIntersector`, is timed directly in §4).",
    ]
    return "\n".join(i for i in items if i)


if __name__ == "__main__":
    main()
