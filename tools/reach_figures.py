#!/usr/bin/env python3
"""Reproduction inside the promised area (issue 28, item 5): unseen demonstrations of the paper's
eleven cases, each grasp carried to object poses drawn inside the area its case's reachability map
promises, planned and run in the sim.

The promise is docs/robot.md's: a case's map (`grasp-studio reach` of the demo project's grasp,
default grid, the object turned -20, 0, +20 degrees) marks the cells where every turn held. Each
unseen grasp (GRASP files from other seeds and demonstration poses, e.g. the rounds of
tools/teach_figures.py) is tried at --per-case poses: a green cell of its case's map drawn at random,
a point drawn within that cell, and the object's yaw drawn within the map's turns about its
demonstrated yaw (absolute in W, so an unseen demonstration with another yaw is turned to match).
Each pose goes through `grasp-studio reach GRASP --x X X --y Y Y --yaw OFFSET`. Prints one row per
pose and the held share, with the failures grouped by outcome.

  tools/reach_figures.py --maps MAPS --grasps /tmp/tf/round_*/teach --per-case 2 [--margin 1]

--maps holds CASE/reach.json (teach --reach writes them) and --grasps folders holding CASE/grasp.json.
"""
import argparse
import glob
import json
import os
import random
import subprocess
import sys
import tempfile


def green_cells(m, margin=0):
    """(x, y) of the positions where every turn held, and, with a margin, at every position within
    `margin` cells along x and y too: the promise kept back from the area's edge, where another
    demonstration's grasp (its contacts a few centimetres elsewhere) may already fall outside."""
    cells = {}
    for p in m["poses"]:
        cells.setdefault((round(p["x"], 6), round(p["y"], 6)), []).append(p["held"])
    green = {k for k, v in cells.items() if all(v)}
    step = m["grid"]["step"]
    def inside(k):
        for dx in range(-margin, margin + 1):
            for dy in range(-margin, margin + 1):
                n = (round(k[0] + dx * step, 6), round(k[1] + dy * step, 6))
                if n not in green:
                    return False
        return True
    return sorted(k for k in green if inside(k))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", default="build/grasp-studio")
    ap.add_argument("--maps", required=True, help="folder with CASE/reach.json (the promise)")
    ap.add_argument("--grasps", nargs="+", required=True, help="folders with CASE/grasp.json (the unseen grasps)")
    ap.add_argument("--per-case", type=int, default=2, help="poses per unseen grasp")
    ap.add_argument("--seed", type=int, default=28)
    ap.add_argument("--margin", type=int, default=0, help="keep the poses this many cells inside the promised area "
                                                          "(its neighbours within the margin held at every turn too)")
    a = ap.parse_args()
    rng = random.Random(a.seed)
    work = tempfile.mkdtemp(prefix="reach-figures-")
    rows, missing = [], []
    for folder in a.grasps:
        for grasp in sorted(glob.glob(os.path.join(folder, "*", "grasp.json"))):
            case = os.path.basename(os.path.dirname(grasp))
            promise = os.path.join(a.maps, case, "reach.json")
            if not os.path.exists(promise):
                missing.append(case)
                continue
            m = json.load(open(promise))
            cells = green_cells(m, a.margin)
            if not cells:
                rows.append((folder, case, None, "no promised cell"))
                continue
            g = json.load(open(grasp))
            step = m["grid"]["step"]
            turns = m["grid"]["yaw_offsets_deg"]
            own_yaw = g_yaw(g)
            for k in range(a.per_case):
                cx, cy = rng.choice(cells)
                x = cx + rng.uniform(-0.5, 0.5) * step
                y = cy + rng.uniform(-0.5, 0.5) * step
                yaw = m["demonstrated_at"]["yaw_deg"] + rng.uniform(min(turns), max(turns))
                offset = (yaw - own_yaw + 180.0) % 360.0 - 180.0
                out = os.path.join(work, "%s_%d_%d" % (case, len(rows), k))
                p = subprocess.run([a.exe, "reach", grasp, "--x", "%.4f" % x, "%.4f" % x, "--y", "%.4f" % y,
                                    "%.4f" % y, "--yaw", "%.2f" % offset, "--out", out], capture_output=True, text=True)
                if p.returncode != 0:
                    rows.append((folder, case, (x, y, yaw), "reach failed: " + (p.stderr.strip().splitlines() or ["?"])[-1]))
                    continue
                pose = json.load(open(os.path.join(out, "reach.json")))["poses"][0]
                rows.append((folder, case, (x, y, yaw), pose["outcome"] if pose["held"] else
                             pose["outcome"] + ": " + pose["detail"][:100]))
    print("| grasp | case | object at (x, y, yaw) | outcome |")
    print("|---|---|---|---|")
    for folder, case, at, outcome in rows:
        print("| %s | %s | %s | %s |" % (os.path.basename(os.path.dirname(folder.rstrip("/"))) or folder, case,
                                         "-" if at is None else "%.3f, %.3f, %.0f" % at, outcome))
    held = sum(1 for r in rows if r[3] == "held")
    tried = [r for r in rows if r[2] is not None]
    print("\nheld at %d of %d poses inside the promised areas (%.1f %%)" % (held, len(tried), 100.0 * held / max(1, len(tried))))
    unpromised = sorted({r[1] for r in rows if r[2] is None})
    if unpromised:
        print("no promised area (no cell held at every turn%s): %s" % (" with the margin" if a.margin else "",
                                                                      ", ".join(unpromised)))
    failures = {}
    for r in tried:
        if r[3] != "held":
            failures.setdefault(r[3].split(":")[0], []).append(r[1])
    for outcome, cases in sorted(failures.items(), key=lambda kv: -len(kv[1])):
        print("not held, %d: %s (%s)" % (len(cases), outcome, ", ".join(cases)))
    if missing:
        print("no map for: " + ", ".join(sorted(set(missing))), file=sys.stderr)
    return 0


def g_yaw(grasp_json):
    """The grasp's demonstrated object yaw about z_W, degrees (from its X_WO quaternion w, x, y, z)."""
    import math
    q = grasp_json["X_WO"]["rotation"]
    w, x, y, z = q
    return math.degrees(math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)))


if __name__ == "__main__":
    sys.exit(main())
