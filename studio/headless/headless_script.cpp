#include "headless/headless_script.h"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"
#include "core/json_fields.h"
#include "grasp/mapping.h"
#include "project/project.h"
#include "robot/ik.h"
#include "headless/headless_studio.h"
#include "studio_ui.h"

namespace fs = std::filesystem;

namespace grasp::studio {
namespace {

// Frames run after every action so the layout and the 3D view have settled before a screenshot.
constexpr int kSettleFrames = 3;

void savePng(const cv::Mat& image, const fs::path& path) {
    if (path.has_parent_path()) fs::create_directories(path.parent_path());
    if (!cv::imwrite(path.string(), image)) throw InputError(path.string() + ": cannot write screenshot");
}

}  // namespace

ScriptResult runHeadlessScript(const fs::path& script, const fs::path& out_dir) {
    const nlohmann::json doc = readJsonFile(script);
    const std::string file = script.string();
    const JsonReader r(doc, file);
    r.expectFormat(kScriptFormat, kScriptVersion);
    HeadlessOptions options;
    if (r.has("window")) {
        const JsonReader w = r.child("window");
        options.width = w.integer("width");
        options.height = w.integer("height");
        if (options.width < 64 || options.height < 64 || options.width > 8192 || options.height > 8192)
            w.fail("width", "and height must be within 64..8192 pixels");
    }
    if (r.has("frame_time_s")) {
        options.frame_time_s = r.number("frame_time_s");
        if (options.frame_time_s <= 0) r.fail("frame_time_s", "must be positive");
    }
    const bool keep_going = r.has("keep_going") && r.field("keep_going") == true;
    const auto& actions = r.field("actions");
    if (!actions.is_array()) r.fail("actions", "must be an array");

    const fs::path base = fs::absolute(script).parent_path();
    HeadlessStudio studio(options);
    Document& d = studio.document();
    d.log.info(studio.glDescription());
    studio.renderFrames(kSettleFrames);

    ScriptResult result;
    for (size_t i = 0; i < actions.size(); ++i) {
        const JsonReader a(actions[i], file, "actions[" + std::to_string(i) + "]");
        const std::string what = a.string("do");
        const std::string field = "actions[" + std::to_string(i) + "].path";
        // Paths the script names stay inside its folder (reading) and the output folder (writing).
        auto inScriptFolder = [&] { return project::resolveInProject(base, a.string("path"), file, field); };
        try {
            if (what == "open_project") {
                d.openProject(inScriptFolder());
            } else if (what == "open_recording") {
                if (a.has("name")) d.openRecording(a.string("name"));
                else d.openRecording(inScriptFolder().string());
            } else if (what == "go_to_frame") {
                d.playback.goToFrame(a.integer("frame"));
            } else if (what == "set_orbit_camera") {
                if (a.has("target")) d.camera.target_W = a.vector3("target");
                if (a.has("distance")) d.camera.distance_m = a.number("distance");
                if (a.has("yaw_deg")) d.camera.yaw_deg = a.number("yaw_deg");
                if (a.has("pitch_deg")) d.camera.pitch_deg = a.number("pitch_deg");
                if (a.has("fov_y_deg")) d.camera.fov_y_deg = a.number("fov_y_deg");
            } else if (what == "select_panel") {
                const std::string id = a.string("panel");
                const auto ids = studio.ui().panelIds();
                if (std::find(ids.begin(), ids.end(), id) == ids.end()) {
                    std::string known;
                    for (const auto& k : ids) known += (known.empty() ? "" : ", ") + k;
                    a.fail("panel", "'" + id + "' is not a panel (" + known + ")");
                }
                d.focus_request = id;
            } else if (what == "generate") {
                // As the Generate panel does: render a demonstration into the open project, frame
                // by frame (wait_until_done: false leaves it running, e.g. to screenshot progress).
                d.startGeneration(a.string("name"), a.field("generator"));
                const bool wait = !a.has("wait_until_done") || a.field("wait_until_done").get<bool>();
                while (wait && d.generating()) studio.renderFrames(1);
            } else if (what == "record" || what == "import") {
                // As the Record panel's Start and Import: into the open project, off the UI thread,
                // the window drawing meanwhile, until the recording is whole and opened.
                const std::string key = what == "record" ? "source" : "path";
                const std::string key_field = "actions[" + std::to_string(i) + "]." + key;
                std::string source = a.string(key);
                if (source.rfind("replay:", 0) == 0)
                    source = "replay:" + project::resolveInProject(base, source.substr(7), file, key_field).string();
                else if (what == "import") source = project::resolveInProject(base, source, file, key_field).string();
                const std::string name = a.has("name") ? a.string("name") : "demonstration";
                if (what == "record") d.startRecording(source, name, a.has("frames") ? a.integer("frames") : -1);
                else d.startImport(source, name);
                while (d.capture.running()) studio.renderFrames(1);
            } else if (what == "show_help") {
                // As F1: the shortcut overlay; "visible": false closes it.
                if (a.has("visible") && !a.field("visible").is_boolean()) a.fail("visible", "must be true or false");
                d.show_help = !a.has("visible") || a.field("visible").get<bool>();
            } else if (what == "jump_to_mark") {
                d.jumpToMark(a.string("mark"));
            } else if (what == "calibrate") {
                // As the Record panel's Calibrate: off the UI thread, the window drawing meanwhile.
                d.startCalibration(a.string("board"));
                while (d.capture.calibrating()) studio.renderFrames(1);
                if (!d.capture.calibrationError().empty()) throw InputError(d.capture.calibrationError());
            } else if (what == "click") {
                studio.click(static_cast<float>(a.number("x")), static_cast<float>(a.number("y")));
            } else if (what == "observe") {
                // As the Observation tab's button: off the UI thread, the window drawing meanwhile
                // (wait_until_done: false leaves it running, e.g. to screenshot its progress).
                d.startObservation(a.has("reference_frame") ? a.integer("reference_frame") : -1,
                                   a.has("approach_end") ? a.integer("approach_end") : -1);
                const bool wait = !a.has("wait_until_done") || a.field("wait_until_done").get<bool>();
                while (wait && d.observation.running()) studio.renderFrames(1);
            } else if (what == "map") {
                // As the Mapping panel does; "type" and "mode" are edits made first (undoable).
                if (a.has("type")) {
                    const int t = a.integer("type");
                    if (t < 0 || t > 9) a.fail("type", "must be within 1..9 (0: the recognised type)");
                    d.grasp.setHumanTypeOverride(t);
                }
                if (a.has("mode")) d.grasp.setMappingMode(grasping::parseMode(a.string("mode"), "mode"));
                d.grasp.mapObservation();
            } else if (what == "nudge_target") {
                const std::string axis = a.string("axis");
                if (axis != "x" && axis != "y" && axis != "z")
                    a.fail("axis", "must be \"x\", \"y\" or \"z\" (of the target frame)");
                d.grasp.nudgeTarget(axis[0] - 'x', a.number("mm"));
            } else if (what == "plan") {
                d.grasp.planMapped(robot::parseArmChoice(a.has("arm") ? a.string("arm") : "auto", "arm"));
            } else if (what == "plan_time") {
                d.grasp.setPlanPlaying(false);
                d.grasp.setPlanTime(a.number("t"));
            } else if (what == "play_plan") {
                d.grasp.setPlanTime(0.0);
                d.grasp.setPlanPlaying(true);
            } else if (what == "dispatch") {
                // The script stands for the operator who confirmed: no modal.
                std::string to = a.string("to");
                if (to.rfind("file:", 0) == 0)
                    to = "file:" +
                         project::resolveInProject(out_dir, to.substr(5), file, "actions[" + std::to_string(i) + "].to")
                             .string();
                d.grasp.dispatchPlan(to);
                while (d.grasp.dispatching()) studio.renderFrames(1);  // ros: until it is sent or refused
            } else if (what == "sweep") {
                // As the Dispatch panel's "Sweep the table"; the grid's fields are optional.
                pipeline::ReachabilityOptions o;
                auto range = [&](const char* key, double& lo, double& hi) {
                    if (!a.has(key)) return;
                    const auto v = a.field(key);
                    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
                        a.fail(key, "must be [min, max] in metres");
                    lo = v[0].get<double>(), hi = v[1].get<double>();
                };
                range("x_range", o.x_min_m, o.x_max_m);
                range("y_range", o.y_min_m, o.y_max_m);
                if (a.has("step")) o.step_m = a.number("step");
                if (!(o.step_m >= 0.005) || o.x_max_m < o.x_min_m || o.y_max_m < o.y_min_m)
                    a.fail("step", "the grid is empty (step at least 0.005 m, each range's min no more than its max)");
                if (a.has("yaw")) {
                    const auto v = a.field("yaw");
                    if (!v.is_array() || v.empty()) a.fail("yaw", "must be a list of degrees");
                    o.yaw_offsets_deg.clear();
                    for (const auto& y : v) {
                        if (!y.is_number()) a.fail("yaw", "must be a list of degrees");
                        o.yaw_offsets_deg.push_back(y.get<double>());
                    }
                }
                d.grasp.sweepTable(o);
                while (d.grasp.sweeping()) studio.renderFrames(1);
                d.grasp.pollSweep();
            } else if (what == "open_database") {
                d.openDatabase(inScriptFolder());
            } else if (what == "press_key") {
                studio.pressKey(a.string("key"));
            } else if (what == "wait_frames") {
                const int n = a.integer("frames");
                if (n < 0 || n > 100000) a.fail("frames", "must be within 0..100000");
                studio.renderFrames(n);
            } else if (what == "screenshot") {
                const std::string region = a.has("region") ? a.string("region") : "window";
                if (region != "window" && region != "3d_view") a.fail("region", "must be \"window\" or \"3d_view\"");
                studio.renderFrames(kSettleFrames);
                const fs::path path = project::resolveInProject(out_dir, a.string("path"), file, field);
                savePng(region == "window" ? studio.screenshotWindow() : studio.screenshotView(), path);
                result.screenshots.push_back(path);
                continue;
            } else {
                a.fail(
                    "do",
                    "'" + what +
                        "' is not an action (open_project, open_recording, go_to_frame, "
                        "set_orbit_camera, select_panel, press_key, click, open_database, observe, map, nudge_target, plan, "
                        "plan_time, play_plan, dispatch, sweep, wait_frames, generate, record, import, calibrate, jump_to_mark, show_help, screenshot)");
            }
        } catch (const InputError& e) {
            const std::string msg = e.what();
            const std::string named = msg.rfind(file, 0) == 0  // already names the script
                                          ? msg
                                          : file + ": actions[" + std::to_string(i) + "] (" + what + "): " + msg;
            if (!keep_going) throw InputError(named);
            d.log.error(named);
            ++result.failed_actions;
        }
        studio.renderFrames(kSettleFrames);
    }
    return result;
}

}  // namespace grasp::studio
