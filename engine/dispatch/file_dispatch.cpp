#include "dispatch/file_dispatch.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/format.h"

namespace fs = std::filesystem;

namespace grasp::dispatch {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

/// A Python string literal (JSON's escaping is valid Python for ASCII output).
std::string pyString(const std::string& s) { return nlohmann::json(s).dump(-1, ' ', true); }

struct Step {
    std::string name;
    double tm_s;
    std::array<double, 6> deg;
    bool hand_changes;
    double width_mm;
};

std::vector<Step> stepsOf(const robot::Plan& plan, const DispatchOptions& options) {
    std::vector<Step> steps;
    for (std::size_t i = 0; i < plan.waypoints.size(); ++i) {
        const robot::Waypoint& w = plan.waypoints[i];
        Step s;
        s.name = w.name;
        s.tm_s = i == 0 ? options.lead_in_s + w.time_from_start_s
                        : w.time_from_start_s - plan.waypoints[i - 1].time_from_start_s;
        for (int j = 0; j < 6; ++j) s.deg[j] = w.q[j] * kRadToDeg;
        s.hand_changes = i == 0 || w.gripper_width_m != plan.waypoints[i - 1].gripper_width_m;
        s.width_mm = 1000.0 * w.gripper_width_m;
        steps.push_back(s);
    }
    return steps;
}

[[noreturn]] void ioFail(const fs::path& p, const std::string& what, int err) {
    throw InputError(p.string() + ": cannot " + what + ": " + std::strerror(err));
}


/// Writes `files` (name -> (content, mode)) into `dir` whole or not at all (see dispatchToFiles).
void writeFolderAtomically(const fs::path& dir, const std::map<std::string, std::pair<std::string, mode_t>>& files) {
    const fs::path target = fs::absolute(dir).lexically_normal();
    const fs::path parent = target.parent_path();
    std::string leaf = target.filename().string();
    if (leaf.empty() || leaf == "." || leaf == "..") throw InputError(dir.string() + ": not a folder name to write");
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (ec) throw InputError(parent.string() + ": cannot create the folder: " + ec.message());

    const bool exists = fs::exists(target);
    if (exists) {
        if (!fs::is_directory(target))
            throw InputError(dir.string() + ": exists and is not a folder; not replacing it");
        if (!fs::is_empty(target) && !fs::exists(target / "trajectory.json"))
            throw InputError(dir.string() +
                             ": exists and is not a dispatch folder (it has no trajectory.json); not replacing it");
    }

    std::string templ = (parent / ("." + leaf + ".tmp-XXXXXX")).string();
    if (!::mkdtemp(templ.data())) ioFail(parent, "create a temporary folder", errno);
    const fs::path tmp = templ;
    try {
        ::chmod(tmp.c_str(), 0755);  // mkdtemp makes it 0700
        for (const auto& [name, file] : files) writeFileSynced(tmp / name, file.first, file.second);
        if (!exists) {
            if (::rename(tmp.c_str(), target.c_str()) != 0) ioFail(target, "move the new folder in place", errno);
        } else if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
            fs::remove_all(tmp, ec);  // now the old folder
        } else {
            // A file system without RENAME_EXCHANGE: the old folder goes aside, the new one in.
            const fs::path old = parent / ("." + leaf + ".old-" + std::to_string(::getpid()));
            fs::remove_all(old, ec);
            if (::rename(target.c_str(), old.c_str()) != 0) ioFail(target, "move the old folder aside", errno);
            if (::rename(tmp.c_str(), target.c_str()) != 0) {
                const int err = errno;
                ::rename(old.c_str(), target.c_str());
                ioFail(target, "move the new folder in place", err);
            }
            fs::remove_all(old, ec);
        }
    } catch (...) {
        fs::remove_all(tmp, ec);
        throw;
    }
}

}  // namespace

nlohmann::json trajectoryToJson(const robot::Plan& plan, const FileDispatchOptions& options) {
    nlohmann::json points = nlohmann::json::array();
    for (std::size_t i = 0; i < plan.waypoints.size(); ++i) {
        const robot::Waypoint& w = plan.waypoints[i];
        points.push_back({{"name", w.name},
                          {"time_from_start_s", sentTime(plan, i, options)},
                          {"positions_rad", std::vector<double>(w.q.data(), w.q.data() + 6)},
                          {"gripper_width_m", w.gripper_width_m}});
    }
    return {{"format", "grasp-studio-trajectory"},
            {"version", 1},
            {"plan", options.plan_file},
            {"arm", robot::armName(plan.arm)},
            {"group", armGroup(plan.arm)},
            {"hand", handGroup(plan.arm)},
            {"controller", controllerTopic(plan.arm)},
            {"joint_names", robotJointNames(plan.arm)},
            {"lead_in_s", options.lead_in_s},
            {"points", points},
            {"gripper",
             {{"open_width_m", plan.waypoints.empty() ? 0.0 : plan.waypoints.front().gripper_width_m},
              {"close_width_m", plan.close_width_m},
              {"joint_angles_rad", plan.hand_angles_rad},
              {"note", "the hand has no ROS controller on HIRO; hironx_grasp.py drives it with setHandWidth"}}}};
}

std::string hironxScript(const robot::Plan& plan, const FileDispatchOptions& options) {
    const std::vector<Step> steps = stepsOf(plan, options);
    const std::string arm = robot::armName(plan.arm);
    const double total_s = plan.waypoints.empty() ? 0.0 : sentTime(plan, plan.waypoints.size() - 1, options);
    std::string s;
    s += "#!/usr/bin/env python3\n# -*- coding: utf-8 -*-\n";
    s += "\"\"\"HIRO grasp: the " + arm + " arm, " + std::to_string(steps.size()) + " waypoints over " +
         formatText("%.3f", total_s) + " s (written by grasp-studio dispatch).\n\n";
    s += "For hironx_ros_bridge's RTM client, hironx_client.HIRONX. Angles are in degrees and hand\n"
         "widths in millimetres, as HIRONX takes them.\n\n"
         "    python3 hironx_grasp.py hiro014      # the real robot: CORBA name server on hiro014:15005\n"
         "    python3 hironx_grasp.py localhost    # the hrpsys simulator\n"
         "    python3 hironx_grasp.py --dry-run    # prints each call; connects to nothing\n\n"
         "The first step takes the arm to the plan's start pose in LEAD_IN_S seconds; each later step\n"
         "takes its segment's duration (tm) and waits for it. The hand has no ROS controller on HIRO;\n"
         "it is driven here through the ServoController (setHandWidth) where its width changes.\n"
         "\"\"\"\n";
    s += "from __future__ import print_function\n\nimport argparse\nimport sys\n\n";
    s += "PLAN_FILE = " + pyString(options.plan_file) + "\n";
    s += "ARM = " + pyString(arm) + "\n";
    s += "GROUP = " + pyString(armGroup(plan.arm)) + "\n";
    s += "HAND = " + pyString(handGroup(plan.arm)) + "\n";
    s += "JOINT_NAMES = [";
    const auto names = robotJointNames(plan.arm);
    for (std::size_t j = 0; j < names.size(); ++j) s += (j ? ", " : "") + pyString(names[j]);
    s += "]\n";
    s += "LEAD_IN_S = " + formatText("%.6f", options.lead_in_s) + "\n";
    s += "# (waypoint, tm in s, J0..J5 in deg, hand width in mm or None where it does not change)\n";
    s += "STEPS = [\n";
    for (const Step& st : steps) {
        s += "    (" + pyString(st.name) + ", " + formatText("%.6f", st.tm_s) + ", [";
        for (int j = 0; j < 6; ++j) s += (j ? ", " : "") + formatText("%.6f", st.deg[j]);
        s += "], " + (st.hand_changes ? formatText("%.3f", st.width_mm) : std::string("None")) + "),\n";
    }
    s += "]\n\n\n";
    s += R"PY(class DryRun(object):
    """Stands in for HIRONX: prints each call instead of sending it."""

    def setJointAnglesOfGroup(self, gname, pose, tm, wait=True):
        print('setJointAnglesOfGroup(%r, [%s], %.6f, wait=%r)'
              % (gname, ', '.join('%.6f' % a for a in pose), tm, wait))
        return True

    def setHandWidth(self, hand, width, tm=1, effort=None):
        print('setHandWidth(%r, %.3f, tm=%.6f)' % (hand, width, tm))


def connect(host, port, robot_name, modelfile):
    """HIRONX on the CORBA name server host:port (hironx_ros_bridge's hironx.py does the same)."""
    from hrpsys import rtm
    from hironx_ros_bridge import hironx_client
    rtm.nshost = host
    rtm.nsport = port
    robot = hironx_client.HIRONX()
    robot.init(robotname=robot_name, url=modelfile)
    return robot


def run(robot):
    t = 0.0
    for name, tm, angles, width in STEPS:
        t += tm
        print('# %s: until t = %.3f s' % (name, t))
        if width is not None:
            robot.setHandWidth(HAND, width, tm=tm)
        if robot.setJointAnglesOfGroup(GROUP, angles, tm, wait=True) is False:
            raise RuntimeError('setJointAnglesOfGroup refused the %s waypoint' % name)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('host', nargs='?',
                        help="the robot's CORBA name server host (e.g. hiro014; localhost for the simulator)")
    parser.add_argument('--port', default='15005', help='name server port (default 15005)')
    parser.add_argument('--robot', help='RTC robot name (default RobotHardware0; HiroNX(Robot)0 on localhost)')
    parser.add_argument('--modelfile',
                        help='model file (default /opt/jsk/etc/HIRONX/model/main.wrl; none on localhost)')
    parser.add_argument('--dry-run', action='store_true', help='print each call instead of connecting')
    parser.add_argument('--yes', action='store_true', help='do not ask before moving the arm')
    args = parser.parse_args(argv)
    if args.dry_run:
        run(DryRun())
        return 0
    if not args.host:
        parser.error("give the robot's host (or --dry-run)")
    sim = args.host in ('localhost', '127.0.0.1')
    robot_name = args.robot or ('HiroNX(Robot)0' if sim else 'RobotHardware0')
    if args.modelfile is not None:
        modelfile = args.modelfile
    else:
        modelfile = '' if sim else '/opt/jsk/etc/HIRONX/model/main.wrl'
    if not args.yes:
        prompt = "Move HIRO's %s arm through %d waypoints (%.1f s) on %s? [y/N] " % (
            ARM, len(STEPS), sum(step[1] for step in STEPS), args.host)
        try:
            answer = raw_input(prompt)  # noqa: F821 (Python 2)
        except NameError:
            answer = input(prompt)
        if answer.strip().lower() not in ('y', 'yes'):
            print('not moved')
            return 1
    run(connect(args.host, args.port, robot_name, modelfile))
    return 0


if __name__ == '__main__':
    sys.exit(main())
)PY";
    return s;
}

DispatchReport dispatchToFiles(const robot::Plan& plan, const fs::path& dir, const FileDispatchOptions& options) {
    checkDispatchable(plan, options, options.plan_file.empty() ? "plan" : options.plan_file);
    const std::string trajectory = trajectoryToJson(plan, options).dump(2) + "\n";
    writeFolderAtomically(
        dir, {{"trajectory.json", {trajectory, 0644}}, {"hironx_grasp.py", {hironxScript(plan, options), 0755}}});

    DispatchReport report{"file:" + dir.string(), {}};
    const robot::Waypoint& last = plan.waypoints.back();
    report.lines.push_back("file: " + (dir / "trajectory.json").string() + ": " +
                           std::to_string(plan.waypoints.size()) + " points for " + robotJointNames(plan.arm)[0] +
                           "..5, " + formatText("%.3f", sentTime(plan, plan.waypoints.size() - 1, options)) +
                           " s with a lead-in of " + formatText("%.3f", options.lead_in_s) + " s (last: " + last.name +
                           ")");
    report.lines.push_back("file: " + (dir / "hironx_grasp.py").string() + ": hironx_client.HIRONX, group '" +
                           armGroup(plan.arm) + "', hand '" + handGroup(plan.arm) + "' (run it with --dry-run first)");
    report.lines.push_back("hand: open " + formatText("%.1f", 1000.0 * plan.waypoints.front().gripper_width_m) +
                           " mm at the start, close " + formatText("%.1f", 1000.0 * plan.close_width_m) +
                           " mm (setHandWidth in the script; the hand has no ROS controller on HIRO)");
    return report;
}

}  // namespace grasp::dispatch
