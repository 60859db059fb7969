#!/usr/bin/python3
"""Markdown tables from ../shared/eval/realmesh.py --json files.

usage: realmesh_table.py BEFORE.json AFTER.json   per-condition pass counts and medians, before vs after
       realmesh_table.py RUN.json                 one run: pass counts and median figures per condition
       realmesh_table.py --cases RUN.json         every case with the reason it failed
"""
import json
import statistics
import sys

ORDER = ["clean", "noise", "onesided", "holes", "outliers", "sparse", "combo"]


def load(path):
    return json.load(open(path))


def per_condition(rows):
    out = {}
    for v in ORDER + sorted({r["variant"] for r in rows} - set(ORDER)):
        rs = [r for r in rows if r["variant"] == v]
        if not rs:
            continue
        med = lambda key: statistics.median([r[key] for r in rs if key in r]) if any(key in r for r in rs) else float("nan")
        out[v] = dict(n=len(rs), passed=sum(r["pass"] for r in rs), recall=med("recall"),
                      precision=med("precision"), inside=med("inside"),
                      loops_ok=sum(1 for r in rs if r.get("cycles") == r.get("genus")))
    return out


def main():
    args = sys.argv[1:]
    if args and args[0] == "--cases":
        for r in load(args[1]):
            print(f"| {r['mesh']} | {r['variant']} | {r['points']} | {'pass' if r['pass'] else 'fail'} | {r.get('why', '')} |")
        return
    runs = [per_condition(load(p)) for p in args]
    if len(runs) == 1:
        print("| condition | passed | loops = genus | median recall | median precision | median inside |")
        print("|---|--:|--:|--:|--:|--:|")
        for v, s in runs[0].items():
            print(f"| {v} | {s['passed']}/{s['n']} | {s['loops_ok']}/{s['n']} | {s['recall']:.2f} | {s['precision']:.2f} | {s['inside']:.2f} |")
    else:
        b, a = runs
        print("| condition | passed before | passed after | recall before / after | precision before / after | inside before / after |")
        print("|---|--:|--:|--:|--:|--:|")
        for v in a:
            x, y = b.get(v), a[v]
            print(f"| {v} | {x['passed']}/{x['n']} | {y['passed']}/{y['n']} | {x['recall']:.2f} / {y['recall']:.2f} | "
                  f"{x['precision']:.2f} / {y['precision']:.2f} | {x['inside']:.2f} / {y['inside']:.2f} |")
    for run in runs:
        print(f"\nTotal: {sum(s['passed'] for s in run.values())}/{sum(s['n'] for s in run.values())}")


if __name__ == "__main__":
    main()
