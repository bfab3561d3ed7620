#!/usr/bin/env python3
"""Detection quality on the labelled dev set: a benchmark, not a test.

Runs `facetrack detect IMAGES --json --detector D` for each detector over the dev set's photos
(fetched by `scripts/fetch-data --devset` into $FACETRACK_DATA/devset, never committed) and scores
the boxes against the hand labels in bench/devset/labels.json, as one would from outside:

- a detection matches a label at IoU >= 0.4 (each label and each detection at most once, best
  IoU first); one that matches an "ignore" face (mostly hidden, tiny) counts neither way;
- recall by face size (the label's longer side, px), and for faces of 40 px or more;
- false faces per photo with faces, and per photo without any;
- the median IoU of the matched faces; the mean time per photo.

Usage: bench/detect_quality.py [--detectors blazeface,haar,lbp] [--facetrack BIN] [--data DIR]
                               [--labels FILE --photos DIR] [--show]
  --show: every photo's misses and false faces. The rendered variants (large, dim, turned):
  build/bench/facetrack_bench_devset_variants bench/devset/labels.json DATA/devset OUT, then
  --labels OUT/labels.json --photos OUT.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SIZES = [(0, 40, "< 40 px"), (40, 100, "40-99 px"), (100, 200, "100-199 px"), (200, 1 << 30, ">= 200 px")]
MATCH_IOU = 0.4


def iou(a, b):
    x0, y0 = max(a[0], b[0]), max(a[1], b[1])
    x1, y1 = min(a[0] + a[2], b[0] + b[2]), min(a[1] + a[3], b[1] + b[3])
    inter = max(0.0, x1 - x0) * max(0.0, y1 - y0)
    union = a[2] * a[3] + b[2] * b[3] - inter
    return inter / union if union > 0 else 0.0


def match(labels, found):
    """Pairs (label index, detection index, IoU), best IoU first, each used once."""
    pairs = sorted(((iou(l, d), i, j) for i, l in enumerate(labels) for j, d in enumerate(found)), reverse=True)
    used_l, used_d, out = set(), set(), []
    for v, i, j in pairs:
        if v < MATCH_IOU or i in used_l or j in used_d:
            continue
        used_l.add(i)
        used_d.add(j)
        out.append((i, j, v))
    return out


def run_detector(binary, detector, paths):
    cmd = [binary, "detect", ",".join(paths), "--json", "--detector", detector]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    frames = [json.loads(line) for line in out.splitlines() if line.startswith('{"frame"')]
    if len(frames) != len(paths):
        sys.exit(f"detect_quality: {detector} gave {len(frames)} frames for {len(paths)} photos")
    return frames


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--detectors", default="blazeface,haar,lbp")
    p.add_argument("--facetrack", default=os.path.join(ROOT, "build", "apps", "facetrack", "facetrack"))
    p.add_argument("--data", default=os.environ.get("FACETRACK_DATA", os.path.join(ROOT, ".cache", "data")))
    p.add_argument("--labels", default=os.path.join(ROOT, "bench", "devset", "labels.json"))
    p.add_argument("--photos", help="the photos' folder (default: DATA/devset)")
    p.add_argument("--show", action="store_true")
    a = p.parse_args()
    with open(a.labels) as f:
        photos = json.load(f)["photos"]
    folder = a.photos or os.path.join(a.data, "devset")
    paths = [os.path.join(folder, ph["file"]) for ph in photos]
    missing = [x for x in paths if not os.path.isfile(x)]
    if missing:
        sys.exit(f"detect_quality: {missing[0]} is missing (run scripts/fetch-data --devset)")
    labelled = sum(len(ph["faces"]) for ph in photos)
    empty = sum(1 for ph in photos if not ph["faces"])
    print(f"dev set: {len(photos)} photos, {labelled} faces, {empty} photos without a face\n")
    print("| detector | recall | recall >= 40 px | " + " | ".join(s[2] for s in SIZES) +
          " | false / photo | false / photo without a face | median IoU | ms per photo |")
    print("|---|" + "---:|" * (len(SIZES) + 7))
    for detector in a.detectors.split(","):
        frames = run_detector(a.facetrack, detector, paths)
        hit = {s[2]: [0, 0] for s in SIZES}
        ious, false_with, false_without, ms = [], 0, 0, []
        for ph, fr in zip(photos, frames):
            labels = ph["faces"]
            found = [[d["left"], d["top"], d["width"], d["height"]] for d in fr["faces"]]
            pairs = match(labels, found)
            matched = {i for i, _, _ in pairs}
            # A detection on an "ignore" face (mostly hidden, behind a visor, tiny) is neither.
            rest = [d for j, d in enumerate(found) if j not in {jj for _, jj, _ in pairs}]
            neutral = len(match(ph.get("ignore", []), rest))
            for i, l in enumerate(labels):
                side = max(l[2], l[3])
                for lo, hi, name in SIZES:
                    if lo <= side < hi:
                        hit[name][1] += 1
                        hit[name][0] += i in matched
            ious += [v for _, _, v in pairs]
            false = len(found) - len(pairs) - neutral
            if labels:
                false_with += false
            else:
                false_without += false
            ms.append(fr["ms"])
            if a.show and (false or len(matched) < len(labels)):
                miss = [l for i, l in enumerate(labels) if i not in matched]
                extra = [d for j, d in enumerate(found) if j not in {jj for _, jj, _ in pairs}]
                print(f"  {detector} {ph['file']}: missed {miss} false {[[round(v) for v in d] for d in extra]}")
        total_hit = sum(h[0] for h in hit.values())
        big = [hit[s[2]] for s in SIZES if s[0] >= 40]
        big_hit, big_n = sum(h[0] for h in big), sum(h[1] for h in big)
        with_faces = len(photos) - empty
        pct = lambda h, n: f"{100.0 * h / n:.1f}%" if n else "-"
        print(f"| {detector} | {pct(total_hit, labelled)} | {pct(big_hit, big_n)} | " +
              " | ".join(f"{pct(*hit[s[2]])} ({hit[s[2]][1]})" for s in SIZES) +
              f" | {false_with / max(1, with_faces):.2f} | {false_without / max(1, empty):.2f} | "
              f"{statistics.median(ious) if ious else 0:.3f} | {statistics.mean(ms):.1f} |")


if __name__ == "__main__":
    main()
