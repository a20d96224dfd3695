// Dispatch (engine/dispatch, `grasp-studio dispatch`): the ros target against a real roscore on a
// free loopback port with a roscpp subscriber in this process, the file target's trajectory.json
// and its hironx script run with --dry-run under python3, refusal of unsafe plans, and clear errors
// when there is no master. The ROS tests skip with the reason where roscore is not installed.
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <regex>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <netinet/in.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <trajectory_msgs/JointTrajectory.h>

#include "core/errors.h"
#include "core/json_fields.h"
#include "dispatch/dispatch.h"
#include "dispatch/file_dispatch.h"
#include "dispatch/ros_dispatch.h"
#include "robot/hiro_model.h"
#include "robot/plan.h"
#include "support/cli_runner.h"
#include "support/roscore.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

constexpr double kLeadIn = 2.0;  // DispatchOptions' default, which the CLI uses

// A plan built by hand inside the joint limits (from the init pose): reach, close, lift.
robot::Plan handPlan(robot::Arm arm, bool safe = true) {
    robot::Plan plan;
    plan.arm = arm;
    plan.joint_names = dispatch::robotJointNames(arm);
    const robot::ArmJoints q0 = robot::initPose(arm);
    auto at = [&](double d0, double d1, double d2, double d3, double d4, double d5) {
        robot::ArmJoints d;
        d << d0, d1, d2, d3, d4, d5;
        return robot::ArmJoints(q0 + d);
    };
    plan.waypoints = {
        {"start", 0.0, q0, 0.100},
        {"approach", 1.8, at(0.10, -0.20, 0.30, 0.05, -0.10, 0.20), 0.100},
        {"target", 3.1, at(0.15, -0.30, 0.35, 0.05, -0.15, 0.25), 0.100},
        {"close", 4.1, at(0.15, -0.30, 0.35, 0.05, -0.15, 0.25), 0.045},
        {"lift", 5.4, at(0.15, -0.35, 0.30, 0.05, -0.10, 0.25), 0.045},
    };
    plan.close_width_m = 0.045;
    plan.hand_angles_rad = {0.1, -0.1, -0.1, 0.1};
    plan.goal.width_m = 0.050;
    plan.checks = {{"joint_limits", true, 0.3, 0.0, "rad", "smallest margin"},
                   {"speed_limits", true, 0.4, 0.5, "fraction", "LARM_JOINT2"}};
    if (!safe) plan.checks.push_back({"finger_table_clearance", false, -0.004, 0.003, "m", "target: finger A"});
    return plan;
}

fs::path writePlan(const robot::Plan& plan, const fs::path& file) {
    writeJsonFileAtomic(file, robot::planToJson(plan));
    return file;
}

// Runs a shell command line (stdout + stderr).
test::CliResult runShell(const std::string& cmd) {
    FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
    std::string out;
    std::array<char, 512> buf;
    while (pipe && fgets(buf.data(), buf.size(), pipe)) out += buf.data();
    const int status = pipe ? pclose(pipe) : -1;
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string exe() { return GRASP_STUDIO_EXE; }

std::string readText(const fs::path& p) { return test::roscoreReadText(p); }

bool onPath(const std::string& program) {
    const char* path = std::getenv("PATH");
    std::stringstream dirs(path ? path : "");
    for (std::string d; std::getline(dirs, d, ':');)
        if (!d.empty() && ::access((fs::path(d) / program).c_str(), X_OK) == 0) return true;
    return false;
}

// What a roscpp subscriber in this process received on one topic.
class TrajectoryInbox {
public:
    explicit TrajectoryInbox(const std::string& topic) {
        ros::NodeHandle nh;
        sub_ = nh.subscribe<trajectory_msgs::JointTrajectory>(
            topic, 10, [this](const trajectory_msgs::JointTrajectory::ConstPtr& m) {
                std::lock_guard<std::mutex> lock(mutex_);
                messages_.push_back(*m);
            });
    }
    std::vector<trajectory_msgs::JointTrajectory> waitFor(std::size_t n, double seconds) {
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
        while (std::chrono::steady_clock::now() < deadline) {
            {
                std::lock_guard<std::mutex> lock(mutex_);
                if (messages_.size() >= n) break;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        std::lock_guard<std::mutex> lock(mutex_);
        return messages_;
    }

private:
    ros::Subscriber sub_;
    std::mutex mutex_;
    std::vector<trajectory_msgs::JointTrajectory> messages_;
};

// One roscore per test process (ctest runs each test in a process of its own; ros::init runs once).
class RosDispatch : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        if (!onPath("roscore")) {
            skip_ = "roscore is not installed (Debian: apt-get install ros-core); the ros target is not tested";
            return;
        }
        roscore_ = new test::Roscore;
        error_ = roscore_->start();
        if (!error_.empty()) return;
        ros::init(ros::M_string{{"__master", roscore_->uri()}}, "test_dispatch",
                  ros::init_options::NoSigintHandler | ros::init_options::AnonymousName | ros::init_options::NoRosout);
        ros::master::setRetryTimeout(ros::WallDuration(2.0));
        spinner_ = new ros::AsyncSpinner(1);
        spinner_->start();
    }
    static void TearDownTestSuite() {
        // Even after a failed test: stop our node, then roscore's whole group.
        if (spinner_) spinner_->stop();
        delete spinner_;
        spinner_ = nullptr;
        if (ros::isStarted()) ros::shutdown();
        delete roscore_;
        roscore_ = nullptr;
    }
    void SetUp() override {
        if (!skip_.empty()) GTEST_SKIP() << skip_;
        ASSERT_TRUE(error_.empty()) << "roscore did not start: " << error_;
    }

    static std::string skip_, error_;
    static test::Roscore* roscore_;
    static ros::AsyncSpinner* spinner_;
    test::TempDir tmp_{"grasp-dispatch"};
};
std::string RosDispatch::skip_, RosDispatch::error_;
test::Roscore* RosDispatch::roscore_ = nullptr;
ros::AsyncSpinner* RosDispatch::spinner_ = nullptr;

void expectMessageIsPlan(const trajectory_msgs::JointTrajectory& m, const robot::Plan& plan) {
    const std::string p = robot::armPrefix(plan.arm);
    ASSERT_EQ(m.joint_names.size(), 6u);
    for (int j = 0; j < 6; ++j) EXPECT_EQ(m.joint_names[j], p + "_JOINT" + std::to_string(j));
    ASSERT_EQ(m.points.size(), plan.waypoints.size());
    for (std::size_t i = 0; i < plan.waypoints.size(); ++i) {
        const auto& pt = m.points[i];
        const auto& w = plan.waypoints[i];
        ASSERT_EQ(pt.positions.size(), 6u) << w.name;
        for (int j = 0; j < 6; ++j) EXPECT_DOUBLE_EQ(pt.positions[j], w.q[j]) << w.name << " joint " << j;
        EXPECT_NEAR(pt.time_from_start.toSec(), kLeadIn + w.time_from_start_s, 1e-9) << w.name;
    }
    EXPECT_EQ(m.header.stamp.toSec(), 0.0);
}

}  // namespace

TEST_F(RosDispatch, PublishesTheLeftArmsTrajectoryToItsController) {
    const robot::Plan plan = handPlan(robot::Arm::Left);
    const fs::path file = writePlan(plan, tmp_ / "plan.json");
    TrajectoryInbox inbox("/larm_controller/command");
    const auto r = runShell(exe() + " dispatch " + file.string() + " --to ros --timeout 20");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("/larm_controller/command on " + roscore_->uri()), std::string::npos) << r.output;
    // The hand's widths are in the log, not on ROS.
    EXPECT_NE(r.output.find("hand: not sent"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("100.0 mm at start"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("45.0 mm at close"), std::string::npos) << r.output;
    const auto got = inbox.waitFor(1, 5.0);
    ASSERT_EQ(got.size(), 1u) << "the trajectory did not arrive; dispatch said:\n" << r.output;
    expectMessageIsPlan(got[0], plan);
}

TEST_F(RosDispatch, TheRightArmGoesToTheRightController) {
    const robot::Plan plan = handPlan(robot::Arm::Right);
    const fs::path file = writePlan(plan, tmp_ / "plan.json");
    TrajectoryInbox left("/larm_controller/command"), right("/rarm_controller/command");
    const auto r = runShell(exe() + " dispatch " + file.string() + " --to ros --timeout 20");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto got = right.waitFor(1, 5.0);
    ASSERT_EQ(got.size(), 1u) << r.output;
    expectMessageIsPlan(got[0], plan);
    EXPECT_TRUE(left.waitFor(1, 0.2).empty());
}

TEST_F(RosDispatch, AnUnsafePlanExits3WithTheReasonAndPublishesNothing) {
    const robot::Plan plan = handPlan(robot::Arm::Left, /*safe=*/false);
    ASSERT_FALSE(plan.safe());
    const fs::path file = writePlan(plan, tmp_ / "plan.json");
    TrajectoryInbox inbox("/larm_controller/command");
    const auto r = runShell(exe() + " dispatch " + file.string() + " --to ros");
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_NE(r.output.find(plan.refusal()), std::string::npos) << "reason '" << plan.refusal() << "' in:\n"
                                                                << r.output;
    EXPECT_TRUE(inbox.waitFor(1, 2.0).empty()) << "a refused plan reached the controller";
}

TEST_F(RosDispatch, NoSubscriberIsAClearErrorAndNothingIsLatched) {
    const fs::path file = writePlan(handPlan(robot::Arm::Left), tmp_ / "plan.json");
    const auto r = runShell(exe() + " dispatch " + file.string() + " --to ros --timeout 0.5");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("no subscriber on /larm_controller/command"), std::string::npos) << r.output;
}

TEST(DispatchRosErrors, MasterUriUnsetOrDeadIsAClearErrorExit1) {
    test::TempDir tmp("grasp-dispatch");
    const fs::path file = writePlan(handPlan(robot::Arm::Left), tmp / "plan.json");
    const std::string env = "env -u ROS_MASTER_URI ROS_HOME=" + tmp.path().string() +
                            " ROS_LOG_DIR=" + tmp.path().string() + " ";
    auto unset = runShell(env + exe() + " dispatch " + file.string() + " --to ros");
    EXPECT_EQ(unset.exit_code, 1) << unset.output;
    EXPECT_NE(unset.output.find("ROS_MASTER_URI is not set"), std::string::npos) << unset.output;

    const std::string dead = "http://127.0.0.1:" + std::to_string(test::roscoreFreePort());
    const auto t0 = std::chrono::steady_clock::now();
    auto r = runShell(env + "ROS_MASTER_URI=" + dead + " " + exe() + " dispatch " + file.string() + " --to ros");
    const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("the ROS master at " + dead + " does not answer"), std::string::npos) << r.output;
    EXPECT_LT(took_s, 15.0);

    auto bad = runShell(env + "ROS_MASTER_URI=localhost:11311 " + exe() + " dispatch " + file.string() + " --to ros");
    EXPECT_EQ(bad.exit_code, 1) << bad.output;
    EXPECT_NE(bad.output.find("not of the form http://HOST:PORT"), std::string::npos) << bad.output;
}

// --- file:DIR ---

namespace {

std::vector<double> numbersIn(const std::string& list) {
    std::vector<double> v;
    std::stringstream ss(list);
    for (std::string item; std::getline(ss, item, ',');) v.push_back(std::stod(item));
    return v;
}

}  // namespace

TEST(DispatchFile, WritesTheTrajectoryAndAHironxScriptWhoseDryRunMatchesThePlan) {
    test::TempDir tmp("grasp-dispatch");
    const robot::Plan plan = handPlan(robot::Arm::Left);
    const fs::path file = writePlan(plan, tmp / "plan.json");
    const fs::path dir = tmp / "out" / "left";
    const auto r = test::runCli("dispatch " + file.string() + " --to file:" + dir.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;

    // trajectory.json: the plan's joints, as sent (times after the lead-in), the robot's joint names.
    const nlohmann::json t = readJsonFile(dir / "trajectory.json");
    EXPECT_EQ(t["format"], "grasp-studio-trajectory");
    EXPECT_EQ(t["version"], 1);
    EXPECT_EQ(t["arm"], "left");
    EXPECT_EQ(t["controller"], "/larm_controller/command");
    EXPECT_EQ(t["joint_names"], nlohmann::json(dispatch::robotJointNames(robot::Arm::Left)));
    ASSERT_EQ(t["points"].size(), plan.waypoints.size());
    for (std::size_t i = 0; i < plan.waypoints.size(); ++i) {
        const auto& p = t["points"][i];
        const auto& w = plan.waypoints[i];
        EXPECT_EQ(p["name"], w.name);
        EXPECT_NEAR(p["time_from_start_s"].get<double>(), kLeadIn + w.time_from_start_s, 1e-12);
        for (int j = 0; j < 6; ++j) EXPECT_DOUBLE_EQ(p["positions_rad"][j].get<double>(), w.q[j]);
        EXPECT_DOUBLE_EQ(p["gripper_width_m"].get<double>(), w.gripper_width_m);
    }

    if (!onPath("python3")) GTEST_SKIP() << "python3 is not installed; the script is not run";
    const fs::path script = dir / "hironx_grasp.py";
    EXPECT_TRUE((fs::status(script).permissions() & fs::perms::owner_exec) != fs::perms::none);
    const auto parsed = runShell("python3 -c 'import ast,sys; ast.parse(open(sys.argv[1]).read())' " + script.string());
    ASSERT_EQ(parsed.exit_code, 0) << parsed.output;

    const auto dry = runShell("python3 " + script.string() + " --dry-run");
    ASSERT_EQ(dry.exit_code, 0) << dry.output;
    const std::regex arm_call(R"(^setJointAnglesOfGroup\('larm', \[([^\]]*)\], ([0-9.]+), wait=True\)$)");
    const std::regex hand_call(R"(^setHandWidth\('lhand', ([0-9.]+), tm=([0-9.]+)\)$)");
    std::vector<std::vector<double>> angles;
    std::vector<double> tms, widths;
    std::stringstream lines(dry.output);
    for (std::string line; std::getline(lines, line);) {
        std::smatch m;
        if (std::regex_match(line, m, arm_call)) angles.push_back(numbersIn(m[1])), tms.push_back(std::stod(m[2]));
        else if (std::regex_match(line, m, hand_call)) widths.push_back(std::stod(m[1]));
        else EXPECT_EQ(line.rfind("# ", 0), 0u) << "unexpected line: " << line;
    }
    ASSERT_EQ(angles.size(), plan.waypoints.size()) << dry.output;
    for (std::size_t i = 0; i < plan.waypoints.size(); ++i) {
        const auto& w = plan.waypoints[i];
        ASSERT_EQ(angles[i].size(), 6u);
        for (int j = 0; j < 6; ++j) EXPECT_NEAR(angles[i][j], w.q[j] * 180.0 / M_PI, 1e-5) << w.name << " J" << j;
        const double segment = i == 0 ? kLeadIn : w.time_from_start_s - plan.waypoints[i - 1].time_from_start_s;
        EXPECT_NEAR(tms[i], segment, 1e-6) << w.name;
    }
    // The hand: open at the start, the plan's close width at the close waypoint, in mm.
    ASSERT_EQ(widths.size(), 2u) << dry.output;
    EXPECT_NEAR(widths[0], 100.0, 1e-3);
    EXPECT_NEAR(widths[1], 1000.0 * plan.close_width_m, 1e-3);

    // Without --dry-run and without a host, the script asks for one rather than connecting.
    const auto no_host = runShell("python3 " + script.string());
    EXPECT_EQ(no_host.exit_code, 2) << no_host.output;
}

TEST(DispatchFile, ReplacesAPreviousDispatchWholeAndNeverAForeignFolder) {
    test::TempDir tmp("grasp-dispatch");
    const fs::path dir = tmp / "out";
    const fs::path left = writePlan(handPlan(robot::Arm::Left), tmp / "left.json");
    const fs::path right = writePlan(handPlan(robot::Arm::Right), tmp / "right.json");
    ASSERT_EQ(test::runCli("dispatch " + left.string() + " --to file:" + dir.string()).exit_code, 0);
    const auto r = test::runCli("dispatch " + right.string() + " --to file:" + dir.string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(readJsonFile(dir / "trajectory.json")["arm"], "right");
    EXPECT_NE(readText(dir / "hironx_grasp.py").find("GROUP = \"rarm\""), std::string::npos);
    for (const auto& e : fs::directory_iterator(tmp.path()))  // no temporary or old folder left
        EXPECT_EQ(e.path().filename().string().rfind('.', 0), std::string::npos) << e.path();

    const fs::path foreign = tmp / "mine";
    fs::create_directories(foreign);
    std::ofstream(foreign / "keep.txt") << "not a dispatch";
    const auto refused = test::runCli("dispatch " + left.string() + " --to file:" + foreign.string());
    EXPECT_EQ(refused.exit_code, 1) << refused.output;
    EXPECT_NE(refused.output.find("not a dispatch folder"), std::string::npos) << refused.output;
    EXPECT_TRUE(fs::exists(foreign / "keep.txt"));
    EXPECT_FALSE(fs::exists(foreign / "trajectory.json"));
}

TEST(DispatchFile, AnUnsafePlanExits3AndWritesNothing) {
    test::TempDir tmp("grasp-dispatch");
    const robot::Plan plan = handPlan(robot::Arm::Left, false);
    const fs::path file = writePlan(plan, tmp / "plan.json");
    const auto r = test::runCli("dispatch " + file.string() + " --to file:" + (tmp / "out").string());
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_NE(r.output.find(plan.refusal()), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(tmp / "out"));
}

// --- the CLI's usage and the shared checks ---

TEST(DispatchCli, BadTargetIsUsageBadPlanIsInput) {
    test::TempDir tmp("grasp-dispatch");
    const fs::path file = writePlan(handPlan(robot::Arm::Left), tmp / "plan.json");
    EXPECT_EQ(test::runCli("dispatch " + file.string() + " --to ftp:x").exit_code, 2);
    EXPECT_EQ(test::runCli("dispatch " + file.string()).exit_code, 2);
    std::ofstream(tmp / "broken.json") << "{\"format\": \"grasp-studio-plan\", \"version\": 1}";
    const auto bad = test::runCli("dispatch " + (tmp / "broken.json").string() + " --to file:" + (tmp / "o").string());
    EXPECT_EQ(bad.exit_code, 1) << bad.output;
    EXPECT_NE(bad.output.find("broken.json"), std::string::npos) << bad.output;
}

TEST(DispatchChecks, TargetsAndPlansThatCannotBeSent) {
    EXPECT_EQ(dispatch::parseDispatchTarget("ros").kind, dispatch::TargetKind::Ros);
    EXPECT_EQ(dispatch::parseDispatchTarget("file:a/b").dir, "a/b");
    EXPECT_THROW(dispatch::parseDispatchTarget("file:"), InputError);
    EXPECT_THROW(dispatch::parseDispatchTarget("moveit"), InputError);

    EXPECT_NO_THROW(dispatch::checkDispatchable(handPlan(robot::Arm::Left)));
    EXPECT_THROW(dispatch::checkDispatchable(handPlan(robot::Arm::Left, false)), dispatch::PlanRefusedError);
    robot::Plan unchecked = handPlan(robot::Arm::Left);
    unchecked.checks.clear();  // safe() holds vacuously; dispatch does not trust it
    EXPECT_THROW(dispatch::checkDispatchable(unchecked), dispatch::PlanRefusedError);

    robot::Plan p = handPlan(robot::Arm::Left);
    p.waypoints[2].time_from_start_s = p.waypoints[1].time_from_start_s;
    try {
        dispatch::checkDispatchable(p, {}, "plan.json");
        ADD_FAILURE() << "equal times accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("plan.json: waypoints[2] (target).time_from_start_s"), std::string::npos)
            << e.what();
    }
    p = handPlan(robot::Arm::Left);
    p.joint_names = dispatch::robotJointNames(robot::Arm::Right);
    EXPECT_THROW(dispatch::checkDispatchable(p), InputError);
    p = handPlan(robot::Arm::Left);
    p.waypoints[3].gripper_width_m = 0.2;
    EXPECT_THROW(dispatch::checkDispatchable(p), InputError);
}
