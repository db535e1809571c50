"""The Markdown tables of a runs.sh results.jsonl: one row a run, then per
objective and budget the mean and the spread (min to max) over seeds.

    python3 app/docs/experiments/ablation_table.py OUT/results.jsonl
"""

import json
import sys
from collections import defaultdict

ORDER = ["protonet", "mpti", "supervised", "proxy", "traverse-no-reinit", "traverse"]


def key(r):
    return (r["run"].rsplit("-", 2)[0].replace(r["objective"], ""),
            ORDER.index(r["objective"]), r["budget"], r["seed"])


def health_cells(h):
    if not h:
        return ["", "", ""]
    p, n = h["positive"], h["negative"]
    return [
        f"{p['distinct']} / {n['distinct']}",
        f"{p['occupied']} / {n['occupied']}",
        f"{h['cross_pairs_above_0_9']} ({h['closest_cross_cosine']:.3f})",
    ]


def fmt(score):
    tpe = score.get("tpe")
    return f"{score['miou']:.3f}" + (f" / {tpe:.3f}" if tpe is not None else "")


def main(path):
    runs = [json.loads(line) for line in open(path) if line.strip()]
    runs.sort(key=key)
    sets = list(runs[0]["scores"]) if runs else []
    head = ["run", "network steps"] + [f"{s} mIoU / TPE" for s in sets] + [
        "distinct pos / neg", "occupied pos / neg", "pairs above 0.9 (closest)"]
    print("| " + " | ".join(head) + " |")
    print("| --- |" + " ---: |" * (len(head) - 1))
    for r in runs:
        cells = [f"`{r['run']}`", str(r["network_steps"])]
        cells += [fmt(r["scores"][s]) for s in sets]
        print("| " + " | ".join(cells + health_cells(r["health"])) + " |")
    print()
    groups = defaultdict(list)
    for r in runs:
        groups[key(r)[:3]].append(r)
    head = ["objective", "budget", "runs", "network steps"] + [
        f"{s} mIoU, mean (min to max)" for s in sets] + ["distinct pos / neg, mean"]
    print("| " + " | ".join(head) + " |")
    print("| --- | --- |" + " ---: |" * (len(head) - 2))
    for (prefix, _, budget), rs in sorted(groups.items()):
        def stat(s):
            xs = [r["scores"][s]["miou"] for r in rs]
            return f"{sum(xs) / len(xs):.3f} ({min(xs):.3f} to {max(xs):.3f})"

        hs = [r["health"] for r in rs if r["health"]]
        distinct = (
            f"{sum(h['positive']['distinct'] for h in hs) / len(hs):.0f} / "
            f"{sum(h['negative']['distinct'] for h in hs) / len(hs):.0f}"
            if hs else ""
        )
        steps = sorted({r["network_steps"] for r in rs})
        name = f"{prefix}`{rs[0]['objective']}`"
        print("| " + " | ".join([name, budget, str(len(rs)), ", ".join(map(str, steps))]
                                + [stat(s) for s in sets] + [distinct]) + " |")


if __name__ == "__main__":
    main(sys.argv[1])
