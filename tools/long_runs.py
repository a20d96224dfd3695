#!/usr/bin/env python3
"""Long runs with their memory measured (docs/reliability.md), one command each:

  python3 tools/long_runs.py observe [--source projects/demo/recordings/mug_4] [--frames 10000] [--short 600]
      Observes a long recording and a short one made of the same frames; the long run's peak RSS must
      stay within 20 % of the short one's. Both play the source's frames forwards and back (0, 1, ...,
      n-1, n-2, ..., 0, 1, ...), hard-linked into build/long-run/, so they cost no disk.
  python3 tools/long_runs.py monkey [--actions 20000] [--short 1000] [--seed 1]
      Runs headless scripts of random studio actions (clicks, keys, panel switches, frames, observe,
      map, plan, nudges, undo) over a copy of projects/demo; the long script's peak RSS must stay
      within 20 MB of the short one's, and neither may crash.

Both need the demo prepared (build/grasp-studio prepare projects/demo). Exit 1 on a failed limit.
"""
import argparse
import json
import os
import random
import shutil
import subprocess
import sys
import time

DEMO = "projects/demo"


def make_recording(source, dest, frames):
    info = json.load(open(os.path.join(source, "recording.json")))
    n = info["frame_count"]
    shutil.rmtree(dest, ignore_errors=True)
    for kind in ("color", "depth"):
        os.makedirs(os.path.join(dest, kind))
    period = 2 * (n - 1)
    for i in range(frames):
        f = i % period
        f = f if f < n else period - f
        for kind in ("color", "depth"):
            os.link(os.path.join(source, kind, "%06d.png" % f), os.path.join(dest, kind, "%06d.png" % i))
    info["frame_count"] = frames
    json.dump(info, open(os.path.join(dest, "recording.json"), "w"), indent=2)


def run_measured(argv):
    """Runs argv in a child of its own, its output to /dev/null; returns (peak RSS in MB, seconds, exit code)."""
    t0 = time.time()
    pid = os.fork()
    if pid == 0:
        out = os.open(os.devnull, os.O_WRONLY)
        os.dup2(out, 1)
        os.execv(argv[0], argv)
    _, status, usage = os.wait4(pid, 0)
    return usage.ru_maxrss / 1024.0, time.time() - t0, os.waitstatus_to_exitcode(status)


def long_observe(a):
    if not os.path.exists(os.path.join(a.source, "recording.json")):
        sys.exit("long_runs: %s is not a recording (run build/grasp-studio prepare projects/demo)" % a.source)
    peak = {}
    for frames in (a.short, a.frames):
        dest = os.path.join("build", "long-run", "observe_%d" % frames)
        make_recording(a.source, dest, frames)
        rss, seconds, code = run_measured([a.studio, "observe", dest, "--out", os.path.join(dest, "observation.json")])
        # Exit 3: the hand never came to rest, as a looped recording may end; memory is what is measured.
        if code not in (0, 3):
            sys.exit("long_runs: observe of %d frames failed (exit %d)" % (frames, code))
        peak[frames] = rss
        print("%6d frames: peak RSS %.1f MB, %.1f s (%.2f ms a frame), exit %d"
              % (frames, rss, seconds, 1000 * seconds / frames, code))
    growth = peak[a.frames] / peak[a.short] - 1.0
    print("the long run's peak RSS is %+.1f %% of the short one's (limit +20 %%)" % (100 * growth))
    return 0 if growth <= 0.20 else 1


PANELS = ["3d", "info", "observation", "mapping", "dispatch", "database", "record", "generate", "timeline", "log"]
KEYS = ["space", "left", "right", "home", "end", "ctrl+z", "ctrl+y", "a", "s", "1", "2"]
WINDOW = (960, 600)


def random_actions(rng, count, recordings):
    """`count` random actions, weighted roughly as an operator's session is."""
    actions = [{"do": "open_project", "path": "project"}]
    kinds = (["go_to_frame"] * 20 + ["select_panel"] * 15 + ["press_key"] * 15 + ["click"] * 15 +
             ["wait_frames"] * 12 + ["nudge_target"] * 5 + ["open_recording"] * 4 + ["map"] * 4 +
             ["plan_time"] * 4 + ["plan"] * 3 + ["observe"] * 1)
    for _ in range(count):
        kind = rng.choice(kinds)
        if kind == "go_to_frame":
            actions.append({"do": kind, "frame": rng.randrange(0, 90)})
        elif kind == "select_panel":
            actions.append({"do": kind, "panel": rng.choice(PANELS)})
        elif kind == "press_key":
            actions.append({"do": kind, "key": rng.choice(KEYS)})
        elif kind == "click":
            actions.append({"do": kind, "x": rng.uniform(0, WINDOW[0]), "y": rng.uniform(0, WINDOW[1])})
        elif kind == "wait_frames":
            actions.append({"do": kind, "frames": rng.randrange(1, 4)})
        elif kind == "nudge_target":
            actions.append({"do": kind, "axis": rng.choice("xyz"), "mm": rng.uniform(-5, 5)})
        elif kind == "open_recording":
            actions.append({"do": kind, "name": rng.choice(recordings)})
        elif kind == "plan_time":
            actions.append({"do": kind, "t": rng.uniform(0, 1)})
        else:
            actions.append({"do": kind})
    return actions


def monkey(a):
    if not os.path.exists(os.path.join(DEMO, "hand_poses.sqlite")):
        sys.exit("long_runs: the demo project is not prepared (run build/grasp-studio prepare projects/demo)")
    base = os.path.join("build", "long-run", "monkey")
    project = os.path.join(base, "project")
    shutil.rmtree(base, ignore_errors=True)
    os.makedirs(base)
    # A copy, so that whatever the clicks do stays out of the demo: recordings hard-linked, the rest copied.
    subprocess.run(["cp", "-al", DEMO, project], check=True)
    os.remove(os.path.join(project, "hand_poses.sqlite"))
    os.remove(os.path.join(project, "project.json"))
    shutil.copy(os.path.join(DEMO, "hand_poses.sqlite"), project)
    shutil.copy(os.path.join(DEMO, "project.json"), project)
    recordings = [r["name"] for r in json.load(open(os.path.join(DEMO, "project.json")))["recordings"]]
    peak = {}
    for count in (a.short, a.actions):
        script = os.path.join(base, "monkey_%d.json" % count)
        rng = random.Random(a.seed)
        json.dump({"format": "grasp-studio-script", "version": 1,
                   "window": {"width": WINDOW[0], "height": WINDOW[1]}, "keep_going": True,
                   "actions": random_actions(rng, count, recordings)}, open(script, "w"))
        rss, seconds, code = run_measured([a.studio, "headless", "--script", script, "--out",
                                           os.path.join(base, "out_%d" % count)])
        print("%6d actions: peak RSS %.1f MB, %.0f s, exit %d" % (count, rss, seconds, code))
        if code < 0:
            print("long_runs: the studio died of signal %d" % -code)
            return 1
        peak[count] = rss
    growth = peak[a.actions] - peak[a.short]
    print("the long script's peak RSS is %+.1f MB of the short one's (limit +20 MB)" % growth)
    return 0 if growth < 20.0 else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--studio", default="build/grasp-studio")
    sub = ap.add_subparsers(dest="run", required=True)
    o = sub.add_parser("observe")
    o.add_argument("--source", default=os.path.join(DEMO, "recordings", "mug_4"))
    o.add_argument("--frames", type=int, default=10000)
    o.add_argument("--short", type=int, default=600)
    m = sub.add_parser("monkey")
    m.add_argument("--actions", type=int, default=20000)
    m.add_argument("--short", type=int, default=1000)
    m.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    return long_observe(a) if a.run == "observe" else monkey(a)


if __name__ == "__main__":
    sys.exit(main())
