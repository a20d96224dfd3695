#!/usr/bin/env python3
"""Issue 6's figures on a larger set: the paper's eleven object/type cases, demonstrated with new
seeds at new poses and reproduced with each object moved and turned, through `grasp-studio teach`.

Each round is a project of its own under --work: the eleven demonstrations (seed, pose drawn in
the type's demonstration area as synth::demonstrationArea has it, yaw within +-20 degrees) and one
hand-free scene per object at the demo project's moved pose jittered by up to +-3 cm and +-10
degrees (a pose drawn anywhere on the table is often beyond HIRO's reach for the demonstrated
grasp). All rounds recognise with one hand-pose database (default: the demo project's). Prints one
row per case, then the issue's figures over all rounds:

  tools/teach_figures.py --exe build/grasp-studio --rounds 3
  tools/teach_figures.py --rounds 6 --spread 0.25,0.40,-0.15,0.15   # execution poses over the area

Exit status 0 whatever the figures; 2 when a round could not be prepared.
"""
import argparse
import concurrent.futures
import json
import os
import random
import shutil
import statistics
import subprocess
import sys
import tempfile

from recognition_figures import area  # the demonstration areas, as synth::demonstrationArea has them

HERE = os.path.dirname(os.path.abspath(__file__))
DEMO = os.path.join(HERE, "..", "projects", "demo")
CASES = [("box", 7), ("box", 8), ("box", 9), ("dish", 2), ("dish", 3), ("dish", 5), ("dish", 6),
         ("bottle", 1), ("bottle", 4), ("kettle", 7), ("mug", 4)]


def moved_poses():
    demo = json.load(open(os.path.join(DEMO, "project.json")))
    out = {}
    for r in demo["recordings"]:
        g = r["generator"]
        if not g.get("with_hand", True):
            out[g["object"]] = g["object_pose"]
    return out


def draw_pose(rng, human_type):
    x0, x1, y0, y1 = area(human_type)
    return [round(rng.uniform(x0, x1), 4), round(rng.uniform(y0, y1), 4), round(rng.uniform(-20, 20), 1)]


def spread_pose(rng, area):
    """An execution pose drawn uniformly over the area (x0, x1, y0, y1), yaw within +-20 degrees."""
    x0, x1, y0, y1 = area
    return [round(rng.uniform(x0, x1), 4), round(rng.uniform(y0, y1), 4), round(rng.uniform(-20, 20), 1)]


def write_round(exe, work, index, rng, database, moved, spread=None):
    """The round's project; its demonstrations rendered here, a pose the synthetic hand cannot
    demonstrate at drawn again."""
    folder = os.path.join(work, "round_%02d" % index)
    os.makedirs(os.path.join(folder, "recordings"), exist_ok=True)
    recordings = []
    for n, (obj, t) in enumerate(CASES):
        name = "%s_%d" % (obj, t)
        generator = {"kind": "virtual-kinect", "object": obj, "grasp": t, "seed": 50000 + 100 * index + n,
                     "object_pose": draw_pose(rng, t), "frames": 90}
        rec = os.path.join(folder, "recordings", name)
        for attempt in range(5):
            if os.path.exists(os.path.join(rec, "truth.json")):
                break
            p = subprocess.run([exe, "synth", "--object", obj, "--grasp", str(t), "--seed", str(generator["seed"]),
                                "--object-pose", "%.4f,%.4f,%.1f" % tuple(generator["object_pose"]), "--out", rec],
                               capture_output=True, text=True)
            if p.returncode == 0:
                break
            print("%s %s at %s: %s; another pose" % (os.path.basename(folder), name, generator["object_pose"],
                                                     (p.stderr.strip().splitlines() or ["?"])[-1]), file=sys.stderr)
            generator["object_pose"] = draw_pose(rng, t)
        recordings.append({"name": name, "path": "recordings/" + name, "generator": generator})
    for n, (obj, p) in enumerate(sorted(moved.items())):
        pose = [round(p[0] + rng.uniform(-0.03, 0.03), 4), round(p[1] + rng.uniform(-0.03, 0.03), 4),
                round(p[2] + rng.uniform(-10, 10), 1)]
        if spread:
            pose = spread_pose(rng, spread)
        name = obj + "_moved"
        recordings.append({"name": name, "path": "recordings/" + name,
                           "generator": {"kind": "virtual-kinect", "object": obj, "with_hand": False,
                                         "seed": 60000 + 100 * index + n, "object_pose": pose, "frames": 10}})
    project = {"format": "grasp-studio-project", "version": 1, "name": "round_%02d" % index,
               "description": "teach_figures.py round %d" % index, "database": "hand_poses.sqlite",
               "settings": {"work_area_W": {"min": [0.15, -0.4, -0.13], "max": [0.7, 0.4, 0.35]}},
               "recordings": recordings}
    with open(os.path.join(folder, "project.json"), "w") as f:
        json.dump(project, f, indent=2)
    # A project's paths stay inside its folder: each round reads its own copy of the database.
    if not os.path.exists(os.path.join(folder, "hand_poses.sqlite")):
        shutil.copyfile(database, os.path.join(folder, "hand_poses.sqlite"))
    return folder


def run_round(exe, folder):
    for args in (["prepare", folder], ["teach", folder, "--out", os.path.join(folder, "teach")]):
        p = subprocess.run([exe] + args, capture_output=True, text=True)
        if p.returncode != 0:
            return folder, None, (p.stderr.strip().splitlines() or ["?"])[-1]
    return folder, json.load(open(os.path.join(folder, "teach", "report.json"))), ""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", default="build/grasp-studio")
    ap.add_argument("--db", default=os.path.join(DEMO, "hand_poses.sqlite"), help="hand-pose database")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--seed", type=int, default=7, help="seeds the poses")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work", help="folder for the rounds (default: a temporary one)")
    ap.add_argument("--spread", help="X0,X1,Y0,Y1: draw each object's execution pose uniformly over this area "
                                     "(metres in W, yaw within +-20 degrees) instead of near the demo's moved pose; "
                                     "docs/robot.md gives the area HIRO reproduces the eleven cases in")
    a = ap.parse_args()
    spread = [float(v) for v in a.spread.split(",")] if a.spread else None
    if spread is not None and len(spread) != 4:
        sys.exit("--spread takes X0,X1,Y0,Y1")
    if not os.path.exists(a.db):
        sys.exit(a.db + ": no such database (./setup.sh demo seeds projects/demo/hand_poses.sqlite)")
    work = a.work or tempfile.mkdtemp(prefix="teach-figures-")
    moved = moved_poses()
    reports = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        # Poses are drawn in order (the same --seed gives the same rounds); rendering runs in parallel.
        rngs = [random.Random(a.seed * 1000 + i) for i in range(a.rounds)]
        folders = list(pool.map(lambda i: write_round(a.exe, work, i, rngs[i], a.db, moved, spread), range(a.rounds)))
        for i, (folder, report, why) in enumerate(pool.map(lambda f: run_round(a.exe, f), folders)):
            if report is None:
                print("%s: %s" % (folder, why), file=sys.stderr)
                sys.exit(2)
            reports.append((folder, report))
            print("\r%d/%d rounds" % (i + 1, len(folders)), end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)

    print("| round | case | executed at (x, y, yaw) | type (truth) | direction error (deg) | target error (mm) | width error (mm) | sim |")
    print("|---|---|---|---|---|---|---|---|")
    rows = []
    for folder, report in reports:
        poses = {r["name"]: r["generator"]["object_pose"] for r in json.load(open(os.path.join(folder, "project.json")))["recordings"]}
        for c in report["cases"]:
            rows.append(c)
            at = poses.get(c.get("scene") or "")
            at = "-" if at is None else "%.3f, %.3f, %.0f" % tuple(at)
            fmt = lambda v, k: "-" if v is None else "%.1f" % (k * v)
            sim = "held" if c["sim_ok"] else (c.get("stopped_at") or "?") + ": " + (c.get("reason") or "")[:80]
            print("| %s | %s | %s | %s (%s) | %s | %s | %s | %s |" % (
                os.path.basename(folder), c["demonstration"], at, c.get("human_type"), c.get("human_type_truth"),
                fmt(c.get("direction_error_deg"), 1), fmt(c.get("target_error_m"), 1000),
                fmt(c.get("width_error_m"), 1000), sim))
    n = len(rows)
    directions = [c["direction_error_deg"] for c in rows if c.get("direction_error_deg") is not None]
    target_ok = sum(1 for c in rows if c.get("target_error_m") is not None and c["target_error_m"] <= 0.01)
    width_ok = sum(1 for c in rows if c.get("width_error_m") is not None and c["width_error_m"] <= 0.003)
    held = sum(1 for c in rows if c["sim_ok"])
    seconds = [r["seconds"] for _, r in reports]
    print()
    print("%d cases in %d rounds (%s)" % (n, len(reports), work))
    if directions:
        print("approach direction error: median %.2f deg over %d mapped" % (statistics.median(directions), len(directions)))
    print("target error <= 1 cm: %d/%d; width error <= 3 mm: %d/%d; held in sim: %d/%d (%.0f %%)" % (
        target_ok, n, width_ok, n, held, n, 100.0 * held / n))
    print("teach time per round: median %.1f s" % statistics.median(seconds))
    reasons = {}
    for c in rows:
        if not c["sim_ok"]:
            key = (c.get("stopped_at") or "?") + ": " + (c.get("reason") or "").split(" (")[0][:60]
            reasons.setdefault(key, []).append(c["demonstration"])
    for key, names in sorted(reasons.items(), key=lambda kv: -len(kv[1])):
        print("not held, %d: %s (%s)" % (len(names), key, ", ".join(names)))


if __name__ == "__main__":
    main()
