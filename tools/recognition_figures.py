#!/usr/bin/env python3
"""Pre-grasp types through observe (issue 5's "Done when"): synthetic demonstrations of all nine
types, with seeds and object poses the database was not seeded with, go through
`grasp-studio observe REC --db DB`; the recognised type is compared with truth.json's.

Prints one row per demonstration, the accuracy per type and over all, and writes nothing but the
recordings and observations under --work (default: a temporary folder).

  tools/recognition_figures.py --exe build/grasp-studio --db projects/demo/hand_poses.sqlite --per-type 6 [--left]
  tools/recognition_figures.py --db projects/demo/hand_poses.sqlite --per-case 4 --seed 91000 --work W [--left]

Object poses are drawn uniformly in the area where an operator demonstrates each type (the same
areas as synth::demonstrationArea in engine/synth/demonstration.cpp), yaw within +-25 degrees.
"""
import argparse
import concurrent.futures
import json
import os
import random
import subprocess
import sys
import tempfile

# The objects the paper demonstrates each type on (synth::paperCases).
OBJECTS = {1: ["bottle"], 2: ["dish"], 3: ["dish"], 4: ["bottle", "mug"], 5: ["dish"], 6: ["dish"],
           7: ["box", "kettle"], 8: ["box"], 9: ["box"]}


def area(human_type):
    # From above the operator shows the grasp further out, beyond the Kinect's minimum range.
    return (0.48, 0.56, -0.08, 0.08) if human_type >= 7 else (0.32, 0.40, -0.08, 0.08)


def run_case(exe, db, work, case, left=False):
    name = "%s_%d_s%d%s" % (case["object"], case["type"], case["seed"], "_left" if left else "")
    rec = os.path.join(work, name)
    obs = os.path.join(work, name + ".observation.json")
    if not os.path.exists(os.path.join(rec, "truth.json")):
        pose = "%.4f,%.4f,%.1f" % case["pose"]
        p = subprocess.run([exe, "synth", "--object", case["object"], "--grasp", str(case["type"]), "--seed",
                            str(case["seed"]), "--object-pose", pose, "--out", rec] + (["--left"] if left else []),
                           capture_output=True, text=True)
        if p.returncode != 0:
            return name, case, None, "synth failed: " + (p.stderr.strip().splitlines() or ["?"])[-1]
    p = subprocess.run([exe, "observe", rec, "--db", db, "--out", obs], capture_output=True, text=True)
    if p.returncode != 0:
        return name, case, None, (p.stderr.strip().splitlines() or p.stdout.strip().splitlines() or ["?"])[-1]
    o = json.load(open(obs))
    r = o.get("recognition") or {}
    truth = json.load(open(os.path.join(rec, "truth.json")))
    end, true_end = o.get("approach_end_frame"), truth.get("approach_end_frame")
    off = "-" if end is None or true_end is None else "%+d" % (end - true_end)
    return name, case, r.get("human_type"), "group %s, approach end %s" % (o.get("approach_group"), off)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--exe", default="build/grasp-studio")
    ap.add_argument("--db", required=True, help="the hand-pose database to recognise with")
    ap.add_argument("--per-type", type=int, default=4)
    ap.add_argument("--per-case", type=int, help="instead of --per-type: this many demonstrations of each of the "
                                                 "paper's eleven object/type cases (Table I)")
    ap.add_argument("--seed", type=int, default=90000, help="first demonstration seed (keep clear of the database's)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work", help="folder for the recordings (default: a temporary one)")
    ap.add_argument("--left", action="store_true", help="demonstrate with the left hand (synth --left)")
    a = ap.parse_args()
    if not os.path.exists(a.db):
        sys.exit(a.db + ": no such database (./setup.sh demo seeds projects/demo/hand_poses.sqlite)")
    work = a.work or tempfile.mkdtemp(prefix="recognition-figures-")
    os.makedirs(work, exist_ok=True)
    rng = random.Random(a.seed)
    cases = []
    for t in range(1, 10):
        x0, x1, y0, y1 = area(t)
        if a.per_case:
            # Each object the type is demonstrated on, at its own seeds (10 apart per object).
            for k, obj in enumerate(OBJECTS[t]):
                for n in range(a.per_case):
                    cases.append({"type": t, "object": obj, "seed": a.seed + 100 * t + 10 * k + n,
                                  "pose": (rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-25, 25))})
            continue
        for n in range(a.per_type):
            cases.append({"type": t, "object": OBJECTS[t][n % len(OBJECTS[t])], "seed": a.seed + 100 * t + n,
                          "pose": (rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(-25, 25))})
    results = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        futures = [pool.submit(run_case, a.exe, a.db, work, c, a.left) for c in cases]
        for i, f in enumerate(concurrent.futures.as_completed(futures)):
            results.append(f.result())
            print("\r%d/%d demonstrations" % (i + 1, len(cases)), end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    results.sort(key=lambda r: (r[1]["type"], r[1]["seed"]))
    print("| demonstration | pose (x, y, yaw) | truth | recognised | note |")
    print("|---|---|---|---|---|")
    per_type = {t: [0, 0] for t in range(1, 10)}
    for name, case, got, note in results:
        per_type[case["type"]][1] += 1
        per_type[case["type"]][0] += got == case["type"]
        print("| %s | %.3f, %.3f, %.0f | %d | %s | %s |" % (name, *case["pose"], case["type"], got if got else "-", note))
    right = sum(v[0] for v in per_type.values())
    print()
    print("per type: " + ", ".join("%d: %d/%d" % (t, v[0], v[1]) for t, v in per_type.items()))
    print("accuracy through observe: %d/%d = %.3f (recordings in %s)" % (right, len(results), right / len(results), work))
    ends = [n for *_, n in results if "approach end " in n and n.split("approach end ")[1] != "-"]
    within = sum(1 for n in ends if abs(int(n.split("approach end ")[1])) <= 2)
    print("approach ends within +-2 frames of the truth: %d/%d" % (within, len(results)))


if __name__ == "__main__":
    main()
