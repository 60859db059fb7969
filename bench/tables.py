#!/usr/bin/env python3
"""Turns bench/out/results.jsonl (from bench/run.sh) into Markdown tables.

Reads the environment run.sh exports (JSONL, GIT_REV, CPU, NPROC, MEM, REPEAT,
CLI_*); prints Markdown to stdout. Standard library only.
"""
import datetime
import json
import os

env = os.environ
rows = [json.loads(line) for line in open(env["JSONL"]) if line.strip()]
ok = [r for r in rows if "error" not in r]
failed = [r for r in rows if "error" in r]


def ms(x):
    return f"{1000 * x:.1f}"


def mib(b):
    return f"{b / 2**20:.0f}" if b >= 2**20 else f"{b / 2**20:.1f}"


def n(x):
    return f"{x:,}"


out = []
p = out.append
p(f"Generated {datetime.datetime.now().astimezone():%Y-%m-%d %H:%M %Z} by `bash bench/run.sh`, "
  f"ogskel {env.get('GIT_REV', '?')}. Machine: {env.get('NPROC')} cores, "
  f"{env.get('CPU')}, {env.get('MEM')}. Single-threaded; every time is the median of "
  f"{env.get('REPEAT')} runs in one process (`ogskel_bench`), in milliseconds. "
  f"Load average (1/5/15 min) at start {env.get('LOAD_START', '?')}, at end "
  f"{env.get('LOAD_END', '?')}: with other jobs on the 2 cores, wall times are noisy.")
p("")

SIZE = ("| case | points | K | leaves | graph V | graph E | nodes | edges | comp. | cycles "
        "| ends | junct. |")
SIZE_SEP = "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|"
TIME = ("| case | points | {src} | validate | octree | graph | reduce | refine | total "
        "| {src} + total | peak RSS MiB | B/point | core B/point |")
TIME_SEP = "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|"


def size_row(r):
    return (f"| {r['case']} | {n(r['points'])} | {r['k']} | {n(r['leaves'])} "
            f"| {n(r['graph_vertices'])} | {n(r['graph_edges'])} | {n(r['skeleton_nodes'])} "
            f"| {n(r['skeleton_edges'])} | {r['components']} | {r['cycles']} | {r['endpoints']} "
            f"| {r['junctions']} |")


def time_row(r, src):
    t0 = r["seconds_generate"] if src == "generate" else r["seconds_read"]
    return (f"| {r['case']} | {n(r['points'])} | {ms(t0)} | {ms(r['seconds_validate'])} "
            f"| {ms(r['seconds_octree'])} | {ms(r['seconds_graph'])} | {ms(r['seconds_reduce'])} "
            f"| {ms(r['seconds_refine'])} | **{ms(r['seconds_total'])}** "
            f"| {ms(r['seconds_read_plus_total'] if src == 'read' else t0 + r['seconds_total'])} "
            f"| {mib(r['peak_rss_bytes'])} | {r['peak_rss_bytes_per_point']:.1f} "
            f"| {r['core_bytes_per_point']:.1f} |")


def section(title, group, src, note):
    sel = [r for r in ok if r["group"] == group]
    if group == "real":
        sel.sort(key=lambda r: r["points"])
    if not sel:
        return
    p(f"### {title}")
    p("")
    if note:
        p(note)
        p("")
    p(SIZE)
    p(SIZE_SEP)
    for r in sel:
        p(size_row(r))
    p("")
    p(TIME.format(src=src))
    p(TIME_SEP)
    for r in sel:
        p(time_row(r, src))
    p("")


section("Synthetic scans (default K = ceil(sqrt(N)))", "synthetic", "generate",
        "Scans from `ogskel::synthetic::GenerateScan` (seed 1, no noise), generated in-process; "
        "`generate` is not part of the skeleton time.")
section("K = 10 at 1M points", "k10", "generate",
        "`generate` is 0 for the file case, whose read time is in the next column's sum.")
section("Real shapes (../shared/data, default K)", "real", "read",
        "`read` is `io::ReadPointCloud` (memory-mapped binary PLY), median of one read per "
        "repeat.")

p("Columns: graph V/E = octree-graph vertices (non-empty leaves) and edges that passed Eq. 2.2; "
  "nodes/edges/comp./cycles/ends/junct. = final skeleton (`ogskel::ComputeTopology`); "
  "peak RSS = whole process (`getrusage` ru_maxrss, input and binary included); "
  "B/point = peak RSS / points; core B/point = (peak RSS during the `skeletonize` calls - "
  "RSS with the input loaded) / points.")
p("")

if env.get("CLI_MEDIAN"):
    p("### Whole CLI run")
    p("")
    p(f"`ogskel skeletonize {env['DRAGON']} -o /tmp/x.json` (read + skeletonize + write JSON, "
      f"process start to exit), {env['CLI_TOOL']}:")
    p("")
    cpu = f"{float(env['CLI_CPU']):.3f}" if env.get("CLI_CPU") else "-"
    p("| median s (wall) | min s | max s | mean CPU s (user + sys) |")
    p("|--:|--:|--:|--:|")
    p(f"| **{float(env['CLI_MEDIAN']):.3f}** | {float(env['CLI_MIN']):.3f} "
      f"| {float(env['CLI_MAX']):.3f} | {cpu} |")
    p("")

# Targets of the issue.
p("### Targets")
p("")
p("| target | measured | result |")
p("|---|---|---|")


def verdict(good):
    return "**pass**" if good else "**FAIL**"


if env.get("CLI_MEDIAN"):
    t = float(env["CLI_MEDIAN"])
    p(f"| whole CLI run, 1M dragon <= 1.0 s (aim 0.25 s) | {t:.3f} s | {verdict(t <= 1.0)}"
      f"{' (aim met)' if t <= 0.25 else ' (aim 0.25 s not met)'} |")
else:
    p("| whole CLI run, 1M dragon <= 1.0 s | not run (file absent) | - |")
big = [r for r in ok if r["group"] == "synthetic" and r["points"] >= 10_000_000]
for r in big:
    t = r["seconds_total"]
    p(f"| {r['case']}: 10M points <= 10 s (skeletonize) | {t:.2f} s | {verdict(t <= 10)} |")
if not big:
    p("| 10M points <= 10 s | not run | - |")
for r in [r for r in ok if r["group"] == "k10"]:
    t = r["seconds_total"]
    p(f"| {r['case']}: K=10 at 1M <= 3 s (skeletonize) | {t:.2f} s | {verdict(t <= 3)} |")
for label, group in (("default K", ("synthetic", "real")), ("K = 10", ("k10",))):
    mem = [r for r in ok if r["points"] >= 1_000_000 and r["group"] in group]
    if not mem:
        continue
    worst = max(mem, key=lambda r: r["peak_rss_bytes_per_point"])
    b = worst["peak_rss_bytes_per_point"]
    over = [r["case"] for r in mem if r["peak_rss_bytes_per_point"] > 100]
    p(f"| peak memory <= 100 B/point, {label} (whole process, cases >= 1M points) "
      f"| worst {b:.1f} B/point ({worst['case']}){'; over: ' + ', '.join(over) if over else ''} "
      f"| {verdict(b <= 100)} |")
p("")

if failed:
    p("### Failed cases")
    p("")
    for r in failed:
        p(f"- {r['case']}: {r['error']} (stderr in bench/out/logs/)")
    p("")

print("\n".join(out))
