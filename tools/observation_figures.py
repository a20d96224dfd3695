#!/usr/bin/env python3
"""Observation figures against the synthetic ground truth (issue 4's "Done when").

For each recording folder (with truth.json), runs `grasp-studio observe REC --out OUT/NAME.json`
(with --db DB: `observe --db DB`, which recognises the pre-grasp type and lets its hand model end
the approach where the hand's nearest part is hidden; or reads an existing observation with
--no-run) and prints, per case:
  approach end error (observed - truth, frames), the true hand-object distance at the observed end
  (where truth.json has it per frame), hand track RMS against hand_centroids_W (cm, over
  the frames both have), how far the worst true contact point lies outside the candidates' box (cm),
  and how far the hand's point nearest the object lay behind what the camera sees at truth's approach
  end (cm; 0 = in sight, a thumb under the hand is several cm),
and the pass counts: |error| <= 2 frames, RMS <= 1 cm, contacts within 1 cm of the box, and the
approach end's count split by whether that nearest point was in sight.

  tools/observation_figures.py --exe build/grasp-studio --db projects/demo/hand_poses.sqlite projects/demo/recordings/{box,dish,bottle,kettle,mug}_[0-9]
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time


# The hand's nearest point counts as in sight when it lies less than a finger's thickness behind the
# surface the camera sees at its pixel: that surface is then the near side of the same finger.
SEEN_WITHIN_M = 0.025


def outside(p, lo, hi):
    return math.sqrt(sum(max(lo[k] - p[k], p[k] - hi[k], 0.0) ** 2 for k in range(3)))


def figures(obs, truth):
    f = {"status": obs.get("status", "?"), "approach_end_by": obs.get("approach_end_by")}
    end = obs.get("approach_end_frame")
    f["approach_error"] = None if end is None else end - truth["approach_end_frame"]
    # How far the hand truly was from the object at the frame we end the approach on (truth 2 cm):
    # a frame off where the hand moves fast is a few mm, where it creeps, less.
    true_d = {int(d[0]): d[1] for d in truth.get("hand_object_distance_m", [])}
    f["true_distance_at_end_m"] = None if end is None else true_d.get(int(end))
    # Whether the camera could see the hand's point nearest the object when truth's approach ends:
    # how far it lay behind the surface seen at its pixel (truth.json's closest_hand_point_W).
    behind = {int(c[0]): c[4] for c in truth.get("closest_hand_point_W", [])}
    f["closest_behind_m"] = behind.get(int(truth["approach_end_frame"]))
    true_c = {int(c[0]): c[1:4] for c in truth["hand_centroids_W"]}
    sq, n = 0.0, 0
    for t in obs.get("hand_track_W", []):
        c = true_c.get(int(t[0]))
        if c is None:
            continue
        sq += sum((t[1 + k] - c[k]) ** 2 for k in range(3))
        n += 1
    f["rms_m"] = math.sqrt(sq / n) if n else None
    f["matched"], f["truth_frames"] = n, len(true_c)
    cc = obs.get("contact_candidates") or {}
    if cc.get("min_W") is None:
        f["outside_m"] = None
    else:
        f["outside_m"] = max(outside(p, cc["min_W"], cc["max_W"]) for p in truth["contact_points_W"])
    return f


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("recordings", nargs="+", help="recording folders with truth.json")
    ap.add_argument("--exe", default="build/grasp-studio", help="grasp-studio binary")
    ap.add_argument("--out", help="folder for the observations (default: a temporary one)")
    ap.add_argument("--no-run", action="store_true", help="read OUT/NAME.json (or REC/observation.json) instead")
    ap.add_argument("--json", help="also write the figures here")
    ap.add_argument("--db", help="hand-pose database: observe --db, so the recognised type's hand model can end the "
                                 "approach where the hand's nearest part is hidden")
    a = ap.parse_args()
    out = a.out or tempfile.mkdtemp(prefix="obs-figures-")
    os.makedirs(out, exist_ok=True)

    rows = []
    for rec in a.recordings:
        rec = rec.rstrip("/")
        name = os.path.basename(rec)
        truth = json.load(open(os.path.join(rec, "truth.json")))
        if truth.get("approach_end_frame") is None:
            continue  # an object-only recording
        path = os.path.join(out, name + ".json")
        seconds = None
        if not a.no_run:
            t0 = time.time()
            p = subprocess.run([a.exe, "observe", rec, "--out", path] + (["--db", a.db] if a.db else []),
                               capture_output=True, text=True)
            seconds = time.time() - t0
            if p.returncode != 0:
                rows.append((name, {"status": p.stderr.strip().splitlines()[-1] if p.stderr.strip() else "exit %d" % p.returncode,
                                    "approach_error": None, "rms_m": None, "outside_m": None, "matched": 0,
                                    "truth_frames": len(truth["hand_centroids_W"])}, seconds))
                continue
        elif not os.path.exists(path):
            path = os.path.join(rec, "observation.json")
        rows.append((name, figures(json.load(open(path)), truth), seconds))

    fmt = lambda v, s="%.2f": "-" if v is None else s % v
    print("| case | approach end error (frames) | by | true distance there (cm) | nearest point hidden by (cm) | track RMS (cm) | frames | contacts outside box (cm) | status |")
    print("|---|---|---|---|---|---|---|---|---|")
    ok_end = ok_rms = ok_box = 0
    seen_cases = seen_ok = 0
    for name, f, _ in rows:
        end_ok = f["approach_error"] is not None and abs(f["approach_error"]) <= 2
        ok_end += end_ok
        ok_rms += f["rms_m"] is not None and f["rms_m"] <= 0.01
        ok_box += f["outside_m"] is not None and f["outside_m"] <= 0.01
        b = f.get("closest_behind_m")
        if b is not None and b < SEEN_WITHIN_M:
            seen_cases += 1
            seen_ok += end_ok
        d = f.get("true_distance_at_end_m")
        print("| %s | %s | %s | %s | %s | %s | %d/%d | %s | %s |" % (
            name, fmt(f["approach_error"], "%+d"), f.get("approach_end_by") or "-", fmt(None if d is None else 100 * d), fmt(None if b is None else 100 * b),
            fmt(None if f["rms_m"] is None else 100 * f["rms_m"]),
            f["matched"], f["truth_frames"], fmt(None if f["outside_m"] is None else 100 * f["outside_m"]), f["status"]))
    n = len(rows)
    print("\n%d cases: approach end within +-2 frames %d (%.0f %%), track RMS <= 1 cm %d, contacts within 1 cm of the box %d"
          % (n, ok_end, 100.0 * ok_end / max(n, 1), ok_rms, ok_box))
    print("approach end within +-2 frames where the camera sees the hand's nearest point at truth's end (hidden by < %.0f mm): "
          "%d of %d; where it is hidden: %d of %d" % (1000 * SEEN_WITHIN_M, seen_ok, seen_cases, ok_end - seen_ok, n - seen_cases))
    if a.json:
        json.dump([{"case": name, **f} for name, f, _ in rows], open(a.json, "w"), indent=1)
    return 0 if n and ok_end == n and ok_rms == n and ok_box == n else 1


if __name__ == "__main__":
    sys.exit(main())
