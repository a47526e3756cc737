#!/usr/bin/env python3
"""Compares two `radiosity solve` outputs surface by surface (the second is the reference):

    python3 scenes/compare-solutions.py hier.json dense.json [--top 8]

Per surface the radiosity is the sum of the three channels (front, plus back for two-sided
surfaces, area-weighted). Prints the area-weighted mean of |relative error| over all surfaces,
the worst surface holding at least 0.5 % of the scene's area, the total power ratio, the
same per group (a name up to its first '_' followed by a digit: sphere_3_7 -> sphere), and the
surfaces with the largest errors. Relative errors are taken against the larger of the
reference and a hundredth of the scene's mean radiosity (a face the reference leaves dark would
otherwise dominate), and the worst surface is sought among lit ones (reference B at least a
tenth of the mean).
"""

import json
import re
import sys


def load(path):
    with open(path) as f:
        doc = json.load(f)
    out = {}
    for s in doc["surfaces"]:
        b = sum(s["radiosity"])
        if "back_radiosity" in s:
            b = 0.5 * (b + sum(s["back_radiosity"]))
        out[s["name"]] = (s["area"], b)
    return out, doc.get("report", {})


def group(name):
    m = re.match(r"^(.*?)_\d", name)
    return m.group(1) if m else name


def summary(h, d, label):
    total = sum(a for a, _ in d.values())
    # Relative to the scene's mean radiosity where a surface is darker than a hundredth of
    # it (a face hidden against another, B ~ 0, would otherwise dominate).
    floor = 0.01 * sum(a * b for a, b in d.values()) / total
    err_sum = 0.0
    worst = (0.0, None)
    rows = []
    for name, (a, bd) in d.items():
        bh = h[name][1]
        rel = (bh - bd) / max(bd, floor)
        err_sum += a * abs(rel)
        rows.append((abs(rel), rel, name, a / total))
        if a >= 0.005 * total and bd >= 10 * floor and abs(rel) > abs(worst[0]):
            worst = (rel, name)
    ph = sum(a * h[n][1] for n, (a, _) in d.items())
    pd = sum(a * b for a, b in d.values())
    print(
        f"{label}: area-weighted |error| {100 * err_sum / total:.2f} %, "
        f"worst lit >=0.5 % surface {100 * worst[0]:+.2f} % ({worst[1]}), power {100 * (ph / pd - 1):+.2f} %"
    )
    return sorted(rows, reverse=True)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    top = 8
    if "--top" in sys.argv:
        top = int(sys.argv[sys.argv.index("--top") + 1])
        args = [a for a in args if a != str(top)]
    h, hr = load(args[0])
    d, dr = load(args[1])
    rows = summary(h, d, "surfaces")
    for _, rel, name, frac in rows[:top]:
        print(f"   {name:24s} {100 * rel:+7.2f} %  ({100 * frac:.2f} % of area)")
    gh, gd = {}, {}
    for src, dst in ((h, gh), (d, gd)):
        for name, (a, b) in src.items():
            g = group(name)
            ag, pg = dst.get(g, (0.0, 0.0))
            dst[g] = (ag + a, pg + a * b)
    gh = {k: (a, p / a) for k, (a, p) in gh.items()}
    gd = {k: (a, p / a) for k, (a, p) in gd.items()}
    if len(gd) < len(d):
        rows = summary(gh, gd, "groups")
        for _, rel, name, frac in rows[:top]:
            print(f"   {name:24s} {100 * rel:+7.2f} %  ({100 * frac:.2f} % of area)")


if __name__ == "__main__":
    main()
