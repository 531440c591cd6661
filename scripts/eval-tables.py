#!/usr/bin/env python3
"""Markdown tables of docs/evaluation.md from the JSON that scripts/make-figures.sh writes.

    scripts/eval-tables.py docs/figures MODEL      (terrain or relief-sphere)

Reads MODEL-eval.json and MODEL-paper-eval.json (every method; the adaptive and the paper style)
and MODEL-levels.json, MODEL-paper-levels.json (each level alone), prints one table: a row per
measure and method, a column per distance, then the summaries of issue 14 (selectivity, rise).
"""
import json
import math
import sys


def load(path):
    with open(path) as f:
        return json.load(f)


def num(x):
    return float('nan') if x is None else float(x)


def cell(x, fmt="%.2f"):
    return "–" if not math.isfinite(x) else fmt % x


def median(v):
    v = sorted(x for x in v if math.isfinite(x))
    if not v:
        return float('nan')
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def selectivity(levels):
    """Median over the sweep of small/large enhancement, level 1 alone and the top level alone."""
    k = levels["levels"]
    def ratio(method):
        s = [num(x) for x in levels["enhancement"]["small"][method]]
        l = [num(x) for x in levels["enhancement"]["large"][method]]
        return median([a / b for a, b in zip(s, l)])
    first, top = ratio("level1"), ratio("level%d" % k)
    return first, top, k


def rise(e):
    """Large/small enhancement of aer, farthest over the nearest distance that shows large ones."""
    s = [num(x) for x in e["enhancement"]["small"]["aer"]]
    l = [num(x) for x in e["enhancement"]["large"]["aer"]]
    first = next(i for i, x in enumerate(l) if math.isfinite(x))
    return (l[-1] / s[-1]) / (l[first] / s[first]), e["distances"][first]


def main():
    folder, model = sys.argv[1], sys.argv[2]
    ad = load(f"{folder}/{model}-eval.json")
    pa = load(f"{folder}/{model}-paper-eval.json")
    distances = ad["distances"]
    cols = ["aer (adaptive)", "aer (paper)", "exaggerated", "radiance-scaling", "lambert"]
    def get(name, key, *path):
        src, method = (ad, "aer") if name == "aer (adaptive)" else (pa, "aer") if name == "aer (paper)" else (ad, name)
        v = src[key]
        for p in path:
            v = v[p]
        return [num(x) for x in v[method]]
    print("| measure | method | " + " | ".join("%g" % d for d in distances) + " |")
    print("|---|---|" + "---|" * len(distances))
    for cls in ("small", "mid", "large"):
        for name in cols[:4]:
            print(f"| {cls} enhancement | {name} | " + " | ".join(cell(x) for x in get(name, "enhancement", cls)) + " |")
    for name in cols:
        print(f"| noise | {name} | " + " | ".join(cell(x, "%.4f") for x in get(name, "noise")) + " |")
    rs = get("radiance-scaling", "noise")
    for name in cols[:3]:
        v = get(name, "noise")
        print(f"| noise ÷ radiance scaling | {name} | " + " | ".join(cell(a / b) for a, b in zip(v, rs)) + " |")
    lam = get("lambert", "mean_brightness")
    for name in cols[:4]:
        v = get(name, "mean_brightness")
        print(f"| brightness ÷ Lambert | {name} | " + " | ".join(cell(a / b) for a, b in zip(v, lam)) + " |")
    for name in cols:
        v = get(name, "black_fraction")
        print(f"| black pixels (%) | {name} | " + " | ".join(cell(100 * x) for x in v) + " |")
    for name in cols[:2]:
        src = ad if name == "aer (adaptive)" else pa
        print(f"| view light's share | {name} | " + " | ".join(cell(b["view"]) for b in src["blend"]) + " |")
        s = [num(x) for x in src["enhancement"]["small"]["aer"]]
        l = [num(x) for x in src["enhancement"]["large"]["aer"]]
        print(f"| large ÷ small enhancement | {name} | " + " | ".join(cell(b / a) for a, b in zip(s, l)) + " |")
    print()
    for name, e, lv in (("adaptive", ad, f"{folder}/{model}-levels.json"), ("paper", pa, f"{folder}/{model}-paper-levels.json")):
        first, top, k = selectivity(load(lv))
        r, d0 = rise(e)
        print(f"- {name} style: selectivity (median small/large enhancement, level 1 alone {first:.2f}, "
              f"level {k} alone {top:.2f}) **{first / top:.2f}x**; large/small enhancement rises "
              f"**{r:.2f}x** from {d0:g} to {distances[-1]:g} radii")


if __name__ == "__main__":
    main()
