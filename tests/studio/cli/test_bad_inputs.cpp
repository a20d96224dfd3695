// The catalogue of bad inputs (reliability): each case builds a broken file or folder in a fresh
// temporary folder, runs one command on it, and checks what an operator must be able to rely on:
//  - exit code 1 and one line starting "error: " that names the file, frame or field (the line is
//    a line of its own, never glued to a progress line);
//  - nothing was written or changed anywhere in the folder (no half-written output, the project,
//    the database and a neighbour's folder exactly as they were).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "rgbd/recording.h"
#include "support/cli_runner.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;
using grasp::test::CliResult;
using grasp::test::runCli;

namespace {

const fs::path kFixtures = fs::path(GRASP_SOURCE_DIR) / "tests" / "data" / "bad_inputs";

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

std::string readBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void writeBytes(const fs::path& p, const std::string& bytes) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

nlohmann::json readJson(const fs::path& p) { return nlohmann::json::parse(readBytes(p)); }
void writeJson(const fs::path& p, const nlohmann::json& j) { writeBytes(p, j.dump(2)); }

// Every file and link under `root` with its contents (a link's target): compared before and after.
std::map<std::string, std::string> snapshot(const fs::path& root) {
    std::map<std::string, std::string> files;
    for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
        const std::string rel = fs::relative(it->path(), root).string();
        if (it->is_symlink()) files[rel] = "-> " + fs::read_symlink(it->path()).string();
        else if (it->is_regular_file()) files[rel] = readBytes(it->path());
        else files[rel + "/"] = "";
    }
    return files;
}

// A small valid recording: 64x48, `frames` frames of a colour gradient and a plane at 0.8 m.
fs::path writeRecording(const fs::path& dir, int frames = 6) {
    grasp::rgbd::RecordingInfo info;
    info.intrinsics = {64, 48, 52.5, 52.5, 31.5, 23.5};
    info.fps = 30.0;
    info.source = "test";
    grasp::rgbd::RecordingWriter writer(dir, info);
    for (int i = 0; i < frames; ++i) {
        grasp::rgbd::RgbdFrame f;
        f.index = i;
        f.color = cv::Mat(48, 64, CV_8UC3);
        for (int y = 0; y < 48; ++y)
            for (int x = 0; x < 64; ++x) f.color.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 4, y * 5, (i * 20) % 256);
        f.depth_mm = cv::Mat(48, 64, CV_16UC1, cv::Scalar(800));
        writer.writeFrame(f);
    }
    return writer.commit();
}

fs::path frameFile(const fs::path& rec, const std::string& kind, int i) { return grasp::rgbd::framePath(rec, kind, i); }

void editJson(const fs::path& p, const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = readJson(p);
    edit(j);
    writeJson(p, j);
}

// A project folder with one recording entry and an optional generator.
fs::path writeProject(const fs::path& dir, const nlohmann::json& recordings,
                      const std::function<void(nlohmann::json&)>& edit = {}) {
    nlohmann::json p = {
        {"format", "grasp-studio-project"}, {"version", 1}, {"name", "bad"}, {"recordings", recordings}};
    if (edit) edit(p);
    writeJson(dir / "project.json", p);
    return dir;
}

const nlohmann::json kGenerator = {{"kind", "tabletop-demo"}, {"frames", 4}};

struct BadInput {
    std::string name;
    /// Builds the broken input under the case's folder; returns the command's arguments.
    std::function<std::string(const fs::path& dir)> setup;
    /// What the error line must contain (the file, frame or field, and what is wrong).
    std::vector<std::string> expect;
    /// The file-size limit the command runs under (a disk that fills), bytes; -1 for none.
    long max_file_bytes = -1;
    /// The case's folder and everything in it made read-only before the command runs (as root, the
    /// command runs as nobody: root writes whatever the permissions say).
    bool read_only = false;
};

// Makes `root` and everything under it read-only (writable = false) or gives the owner write again.
void setWritable(const fs::path& root, bool writable) {
    const auto change = [&](const fs::path& p) {
        fs::permissions(p, fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                        writable ? fs::perm_options::add : fs::perm_options::remove);
        if (writable) fs::permissions(p, fs::perms::group_write | fs::perms::others_write, fs::perm_options::remove);
    };
    change(root);
    for (const auto& e : fs::recursive_directory_iterator(root)) change(e.path());
}

std::string validateOf(const fs::path& rec) { return "validate " + quoted(rec); }

std::vector<BadInput> catalogue() {
    std::vector<BadInput> c;
    auto recordingCase = [&](std::string name, std::function<fs::path(const fs::path& rec)> spoil,
                             std::vector<std::string> expect) {
        c.push_back({std::move(name),
                     [spoil](const fs::path& dir) {
                         const fs::path rec = writeRecording(dir / "rec");
                         return validateOf(spoil(rec));
                     },
                     std::move(expect)});
    };
    auto infoCase = [&](std::string name, std::function<void(nlohmann::json&)> edit, std::vector<std::string> expect) {
        recordingCase(
            std::move(name),
            [edit](const fs::path& rec) {
                editJson(rec / "recording.json", edit);
                return rec;
            },
            std::move(expect));
    };

    // Frames.
    recordingCase("truncated_colour_png",
                  [](const fs::path& rec) {
                      const fs::path f = frameFile(rec, "color", 2);
                      writeBytes(f, readBytes(f).substr(0, 60));
                      return rec;
                  },
                  {"color/000002.png"});
    recordingCase("corrupt_depth_png",
                  [](const fs::path& rec) {
                      writeBytes(frameFile(rec, "depth", 3), std::string(400, '\x5a'));
                      return rec;
                  },
                  {"depth/000003.png", "not a PNG"});
    recordingCase("png_header_then_garbage",
                  [](const fs::path& rec) {
                      const fs::path f = frameFile(rec, "color", 1);
                      std::string bytes = readBytes(f);
                      for (size_t i = 40; i < bytes.size(); ++i) bytes[i] = static_cast<char>(bytes[i] ^ 0x55);
                      writeBytes(f, bytes);
                      return rec;
                  },
                  {"color/000001.png"});
    recordingCase("depth_8_bit",
                  [](const fs::path& rec) {
                      cv::imwrite(frameFile(rec, "depth", 1).string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(80)));
                      return rec;
                  },
                  {"depth/000001.png", "expected"});
    recordingCase("colour_16_bit",
                  [](const fs::path& rec) {
                      cv::imwrite(frameFile(rec, "color", 0).string(), cv::Mat(48, 64, CV_16UC3, cv::Scalar(1, 2, 3)));
                      return rec;
                  },
                  {"color/000000.png", "expected"});
    recordingCase("depth_wrong_size",
                  [](const fs::path& rec) {
                      cv::imwrite(frameFile(rec, "depth", 4).string(), cv::Mat(24, 32, CV_16UC1, cv::Scalar(800)));
                      return rec;
                  },
                  {"depth/000004.png", "32x24"});
    recordingCase("colour_wrong_size",
                  [](const fs::path& rec) {
                      cv::imwrite(frameFile(rec, "color", 5).string(), cv::Mat(48, 65, CV_8UC3, cv::Scalar(1, 2, 3)));
                      return rec;
                  },
                  {"color/000005.png", "65x48"});
    recordingCase("frame_missing_in_the_middle",
                  [](const fs::path& rec) {
                      fs::remove(frameFile(rec, "color", 3));
                      return rec;
                  },
                  {"color/000003.png", "missing"});
    recordingCase("depth_frame_missing",
                  [](const fs::path& rec) {
                      fs::remove(frameFile(rec, "depth", 0));
                      return rec;
                  },
                  {"depth/000000.png", "missing"});
    recordingCase("stray_frame_beyond_the_count",
                  [](const fs::path& rec) {
                      fs::copy_file(frameFile(rec, "color", 0), frameFile(rec, "color", 9));
                      return rec;
                  },
                  {"000009.png"});
    recordingCase("colour_folder_is_a_file",
                  [](const fs::path& rec) {
                      fs::remove_all(rec / "color");
                      writeBytes(rec / "color", "not a folder");
                      return rec;
                  },
                  {"color"});
    recordingCase("recording_json_missing",
                  [](const fs::path& rec) {
                      fs::remove(rec / "recording.json");
                      return rec;
                  },
                  {"recording.json"});
    recordingCase("recording_json_not_json",
                  [](const fs::path& rec) {
                      writeBytes(rec / "recording.json", "{\"format\": \"grasp-studio-recording\", ");
                      return rec;
                  },
                  {"recording.json"});
    recordingCase("recording_json_nan",
                  [](const fs::path& rec) {
                      std::string text = readJson(rec / "recording.json").dump();
                      const auto at = text.find("\"fx\":");
                      text.replace(at, text.find(',', at) - at, "\"fx\":NaN");
                      writeBytes(rec / "recording.json", text);
                      return rec;
                  },
                  {"recording.json"});
    recordingCase("recording_json_infinite_focal_length",
                  [](const fs::path& rec) {
                      std::string text = readJson(rec / "recording.json").dump();
                      const auto at = text.find("\"fx\":");
                      text.replace(at, text.find(',', at) - at, "\"fx\":1e999");
                      writeBytes(rec / "recording.json", text);
                      return rec;
                  },
                  {"recording.json", "1e999"});
    recordingCase("not_a_folder",
                  [](const fs::path& rec) {
                      fs::remove_all(rec);
                      writeBytes(rec, "a file, not a recording");
                      return rec;
                  },
                  {"rec"});
    infoCase("negative_focal_length", [](nlohmann::json& j) { j["intrinsics"]["fx"] = -525.0; },
             {"recording.json", "fx"});
    infoCase("missing_focal_length", [](nlohmann::json& j) { j["intrinsics"].erase("fy"); }, {"recording.json", "fy"});
    infoCase("missing_intrinsics", [](nlohmann::json& j) { j.erase("intrinsics"); }, {"recording.json", "intrinsics"});
    infoCase("principal_point_outside", [](nlohmann::json& j) { j["intrinsics"]["cx"] = 500.0; },
             {"recording.json", "cx"});
    infoCase("focal_length_a_string", [](nlohmann::json& j) { j["intrinsics"]["fx"] = "525"; },
             {"recording.json", "fx"});
    infoCase("wrong_depth_unit", [](nlohmann::json& j) { j["depth_unit_m"] = 0.0001; },
             {"recording.json", "depth_unit"});
    infoCase("zero_frame_rate", [](nlohmann::json& j) { j["fps"] = 0; }, {"recording.json", "fps"});
    infoCase("negative_frame_count", [](nlohmann::json& j) { j["frame_count"] = -3; },
             {"recording.json", "frame_count"});
    infoCase("more_frames_than_files", [](nlohmann::json& j) { j["frame_count"] = 9; }, {"000006.png"});
    infoCase("image_size_disagrees", [](nlohmann::json& j) { j["intrinsics"]["width"] = 640; }, {"000000.png"});
    infoCase("camera_pose_not_rigid",
             [](nlohmann::json& j) {
                 j["X_WC"]["rotation"] = {3.0, 0.0, 0.0, 0.0};
             },
             {"recording.json", "X_WC"});
    infoCase("wrong_format", [](nlohmann::json& j) { j["format"] = "something-else"; }, {"recording.json", "format"});
    infoCase("newer_version", [](nlohmann::json& j) { j["version"] = 99; }, {"recording.json", "version"});

    // A recording read by another command: observe stops at the same fault, writing nothing.
    c.push_back({"observe_truncated_frame",
                 [](const fs::path& dir) {
                     const fs::path rec = writeRecording(dir / "rec");
                     const fs::path f = frameFile(rec, "depth", 0);
                     writeBytes(f, readBytes(f).substr(0, 30));
                     return "observe " + quoted(rec);
                 },
                 {"depth/000000.png"}});

    // Files the pipeline writes and reads back (fixtures from a demo run, then spoiled).
    auto jsonCase = [&](std::string name, std::string fixture, std::string command,
                        std::function<void(std::string&)> spoil, std::vector<std::string> expect) {
        c.push_back({std::move(name),
                     [=](const fs::path& dir) {
                         std::string text = readBytes(kFixtures / fixture);
                         spoil(text);
                         writeBytes(dir / fixture, text);
                         return command + " " + quoted(dir / fixture) + " --out " + quoted(dir / "out.json");
                     },
                     std::move(expect)});
    };
    auto replaceField = [](const std::string& field, const std::string& value) {
        return [=](std::string& text) {
            nlohmann::json j = nlohmann::json::parse(text);
            nlohmann::json* at = &j;
            std::stringstream path(field);
            std::string part, last;
            std::vector<std::string> parts;
            while (std::getline(path, part, '.')) parts.push_back(part);
            for (size_t i = 0; i + 1 < parts.size(); ++i) at = &(*at)[parts[i]];
            (*at)[parts.back()] = nlohmann::json::parse(value);
            text = j.dump(1);
        };
    };
    auto eraseField = [](const std::string& field) {
        return [=](std::string& text) {
            nlohmann::json j = nlohmann::json::parse(text);
            j.erase(field);
            text = j.dump(1);
        };
    };
    jsonCase("observation_truncated", "observation.json", "map", [](std::string& t) { t = t.substr(0, t.size() / 2); },
             {"observation.json"});
    jsonCase("observation_missing_track", "observation.json", "map", eraseField("hand_track_W"),
             {"observation.json", "hand_track_W"});
    jsonCase("observation_newer_version", "observation.json", "map", replaceField("version", "99"),
             {"observation.json", "version"});
    jsonCase("observation_type_out_of_range", "observation.json", "map", replaceField("recognition.human_type", "12"),
             {"observation.json", "human_type"});
    jsonCase("grasp_not_json", "grasp.json", "plan", [](std::string& t) { t = "grasp: yes\n"; }, {"grasp.json"});
    jsonCase("grasp_width_a_string", "grasp.json", "plan", replaceField("width_m", "\"wide\""),
             {"grasp.json", "width_m"});
    jsonCase("grasp_width_infinite", "grasp.json", "plan",
             [](std::string& t) {
                 nlohmann::json j = nlohmann::json::parse(t);
                 j["width_m"] = 1.0;
                 t = j.dump(1);
                 const auto at = t.find("\"width_m\": 1.0");
                 t.replace(at, std::string("\"width_m\": 1.0").size(), "\"width_m\": 1e999");
             },
             {"grasp.json", "1e999"});
    jsonCase("grasp_wrong_format", "grasp.json", "plan", replaceField("format", "\"grasp-studio-plan\""),
             {"grasp.json", "format"});
    c.push_back({"plan_truncated",
                 [](const fs::path& dir) {
                     const std::string text = readBytes(kFixtures / "plan.json");
                     writeBytes(dir / "plan.json", text.substr(0, text.size() - 10));
                     return "dispatch " + quoted(dir / "plan.json") + " --to file:" + (dir / "sent").string();
                 },
                 {"plan.json"}});
    c.push_back({"plan_joint_count_wrong",
                 [](const fs::path& dir) {
                     nlohmann::json j = nlohmann::json::parse(readBytes(kFixtures / "plan.json"));
                     j["waypoints"][1]["positions_rad"].erase(0);
                     writeJson(dir / "plan.json", j);
                     return "dispatch " + quoted(dir / "plan.json") + " --to file:" + (dir / "sent").string();
                 },
                 {"plan.json", "waypoints[1]"}});

    // Projects: every path a project file names stays inside the project folder.
    c.push_back({"project_recording_climbs_out",
                 [](const fs::path& dir) {
                     fs::create_directories(dir / "mine");
                     writeBytes(dir / "mine" / "precious.txt", "keep me");
                     writeProject(dir / "project", {{{"name", "r"}, {"path", "../mine"}, {"generator", kGenerator}}});
                     return "prepare " + quoted(dir / "project") + " --force";
                 },
                 {"project.json", "recordings[0].path", "outside the project folder"}});
    c.push_back({"project_recording_absolute",
                 [](const fs::path& dir) {
                     fs::create_directories(dir / "mine");
                     writeProject(dir / "project",
                                  {{{"name", "r"}, {"path", (dir / "mine").string()}, {"generator", kGenerator}}});
                     return "prepare " + quoted(dir / "project") + " --force";
                 },
                 {"project.json", "recordings[0].path", "absolute"}});
    c.push_back(
        {"project_recording_through_a_link",
         [](const fs::path& dir) {
             fs::create_directories(dir / "mine" / "r");
             writeBytes(dir / "mine" / "r" / "precious.txt", "keep me");
             fs::create_directories(dir / "project");
             fs::create_directory_symlink(dir / "mine", dir / "project" / "recordings");
             writeProject(dir / "project", {{{"name", "r"}, {"path", "recordings/r"}, {"generator", kGenerator}}});
             return "prepare " + quoted(dir / "project") + " --force";
         },
         {"project.json", "recordings[0].path", "through a link"}});
    c.push_back({"project_database_climbs_out",
                 [](const fs::path& dir) {
                     writeProject(dir / "project", nlohmann::json::array(),
                                  [](nlohmann::json& p) { p["database"] = "../hand_poses.sqlite"; });
                     return "prepare " + quoted(dir / "project");
                 },
                 {"project.json", "database", "outside the project folder"}});
    c.push_back({"project_name_is_a_path",
                 [](const fs::path& dir) {
                     writeProject(dir / "project", nlohmann::json::array(),
                                  [](nlohmann::json& p) { p["name"] = "../../elsewhere"; });
                     return "teach " + quoted(dir / "project");
                 },
                 {"project.json", "name", "plain name"}});
    c.push_back({"project_not_json",
                 [](const fs::path& dir) {
                     writeBytes(dir / "project" / "project.json", "{\"format\": \"grasp-studio-project\",,}");
                     return "prepare " + quoted(dir / "project");
                 },
                 {"project.json"}});
    c.push_back({"project_newer_version",
                 [](const fs::path& dir) {
                     writeProject(dir / "project", nlohmann::json::array(),
                                  [](nlohmann::json& p) { p["version"] = 7; });
                     return "prepare " + quoted(dir / "project");
                 },
                 {"project.json", "version"}});
    c.push_back({"project_work_area_inverted",
                 [](const fs::path& dir) {
                     writeProject(dir / "project", nlohmann::json::array(), [](nlohmann::json& p) {
                         p["settings"]["work_area_W"] = {{"min", {0, 0, 0}}, {"max", {1, -1, 1}}};
                     });
                     return "prepare " + quoted(dir / "project");
                 },
                 {"project.json", "work_area_W.max"}});
    c.push_back({"project_recordings_not_a_list",
                 [](const fs::path& dir) {
                     writeProject(dir / "project", nlohmann::json::object());
                     return "prepare " + quoted(dir / "project");
                 },
                 {"project.json", "recordings"}});

    // Headless scripts: what they open stays in their folder, what they write in --out.
    c.push_back({"script_screenshot_climbs_out",
                 [](const fs::path& dir) {
                     fs::create_directories(dir / "out");
                     writeJson(dir / "script.json", {{"format", "grasp-studio-script"},
                                                     {"version", 1},
                                                     {"actions", {{{"do", "screenshot"}, {"path", "../../x.png"}}}}});
                     return "headless --script " + quoted(dir / "script.json") + " --out " + quoted(dir / "out");
                 },
                 {"script.json", "actions[0].path", "outside"}});
    c.push_back({"script_opens_a_project_elsewhere",
                 [](const fs::path& dir) {
                     writeJson(dir / "s" / "script.json",
                               {{"format", "grasp-studio-script"},
                                {"version", 1},
                                {"actions", {{{"do", "open_project"}, {"path", "../../../"}}}}});
                     return "headless --script " + quoted(dir / "s" / "script.json") + " --out " + quoted(dir / "out");
                 },
                 {"script.json", "actions[0].path", "outside"}});

    // The hand-pose database.
    c.push_back({"database_not_sqlite",
                 [](const fs::path& dir) {
                     writeBytes(dir / "hand_poses.sqlite", "these are notes, not a database\n");
                     return "db list " + quoted(dir / "hand_poses.sqlite");
                 },
                 {"hand_poses.sqlite"}});
    c.push_back({"database_newer_schema",
                 [](const fs::path& dir) {
                     const fs::path db = dir / "hand_poses.sqlite";
                     EXPECT_EQ(runCli("db init " + quoted(db)).exit_code, 0);
                     EXPECT_EQ(std::system(("sqlite3 " + quoted(db) + " 'PRAGMA user_version = 99'").c_str()), 0);
                     return "db list " + quoted(db);
                 },
                 {"hand_poses.sqlite", "schema version 99"}});
    c.push_back({"csv_import_names_a_missing_image",
                 [](const fs::path& dir) {
                     const fs::path db = dir / "hand_poses.sqlite";
                     EXPECT_EQ(runCli("db init " + quoted(db)).exit_code, 0);
                     cv::imwrite((dir / "a.png").string(), cv::Mat(32, 32, CV_8UC1, cv::Scalar(255)));
                     writeBytes(dir / "samples.csv", "path,label\na.png,1\nnot_there.png,2\n");
                     return "db import " + quoted(db) + " --csv " + quoted(dir / "samples.csv");
                 },
                 {"not_there.png"}});
    c.push_back({"csv_import_corrupt_image",
                 [](const fs::path& dir) {
                     const fs::path db = dir / "hand_poses.sqlite";
                     EXPECT_EQ(runCli("db init " + quoted(db)).exit_code, 0);
                     cv::imwrite((dir / "a.png").string(), cv::Mat(32, 32, CV_8UC1, cv::Scalar(255)));
                     writeBytes(dir / "b.png", readBytes(dir / "a.png").substr(0, 20));
                     writeBytes(dir / "samples.csv", "path,label\na.png,1\nb.png,2\n");
                     return "db import " + quoted(db) + " --csv " + quoted(dir / "samples.csv");
                 },
                 {"b.png"}});
    c.push_back({"csv_import_row_without_label",
                 [](const fs::path& dir) {
                     const fs::path db = dir / "hand_poses.sqlite";
                     EXPECT_EQ(runCli("db init " + quoted(db)).exit_code, 0);
                     cv::imwrite((dir / "a.png").string(), cv::Mat(32, 32, CV_8UC1, cv::Scalar(255)));
                     writeBytes(dir / "samples.csv", "path,label\na.png,1\na.png\n");
                     return "db import " + quoted(db) + " --csv " + quoted(dir / "samples.csv");
                 },
                 {"samples.csv", "3"}});
    // A disk that fills: the file-size limit makes every write past 64 KiB fail (EFBIG).
    c.push_back({"disk_fills_during_csv_import",
                 [](const fs::path& dir) {
                     const fs::path db = dir / "hand_poses.sqlite";
                     EXPECT_EQ(runCli("db init " + quoted(db)).exit_code, 0);
                     std::string csv = "path,label\n";
                     for (int i = 0; i < 60; ++i) {
                         cv::Mat noise(128, 128, CV_8UC1);
                         cv::randu(noise, 0, 2);
                         const std::string name = "s" + std::to_string(i) + ".png";
                         cv::imwrite((dir / name).string(), noise * 255);
                         csv += name + "," + std::to_string(1 + i % 9) + "\n";
                     }
                     writeBytes(dir / "samples.csv", csv);
                     return "db import " + quoted(db) + " --csv " + quoted(dir / "samples.csv");
                 },
                 {"hand_poses.sqlite"},
                 64 * 1024});
    c.push_back({"disk_fills_writing_grasp_json",
                 [](const fs::path& dir) {
                     writeBytes(dir / "observation.json", readBytes(kFixtures / "observation.json"));
                     return "map " + quoted(dir / "observation.json") + " --out " + quoted(dir / "grasp.json");
                 },
                 {"grasp.json"},
                 0});

    // A read-only project folder: whatever would write there says which file it could not write.
    c.push_back({"assets_into_a_read_only_folder",
                 [](const fs::path& dir) { return "assets --out " + quoted(dir / "assets"); },
                 {"assets: cannot create directories"},
                 -1,
                 true});
    c.push_back({"map_into_a_read_only_folder",
                 [](const fs::path& dir) {
                     writeBytes(dir / "observation.json", readBytes(kFixtures / "observation.json"));
                     return "map " + quoted(dir / "observation.json") + " --out " + quoted(dir / "grasp.json");
                 },
                 {"grasp.json"},
                 -1,
                 true});
    c.push_back({"db_init_in_a_read_only_folder",
                 [](const fs::path& dir) {
                     fs::create_directories(dir / "project");
                     return "db init " + quoted(dir / "project" / "hand_poses.sqlite");
                 },
                 {"hand_poses.sqlite"},
                 -1,
                 true});

    // Importing and recording: the target is written only when whole, and never replaced unasked.
    c.push_back({"import_a_folder_of_something_else",
                 [](const fs::path& dir) {
                     writeBytes(dir / "notes" / "readme.txt", "holiday photos");
                     return "import " + quoted(dir / "notes") + " --out " + quoted(dir / "rec");
                 },
                 {"notes", "not a source this build reads"}});
    c.push_back({"import_tum_without_depth",
                 [](const fs::path& dir) {
                     fs::create_directories(dir / "tum" / "rgb");
                     cv::imwrite((dir / "tum" / "rgb" / "1.0.png").string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(9)));
                     writeBytes(dir / "tum" / "rgb.txt", "1.0 rgb/1.0.png\n");
                     writeBytes(dir / "tum" / "depth.txt", "# no depth was recorded\n");
                     return "import " + quoted(dir / "tum") + " --out " + quoted(dir / "rec");
                 },
                 {"depth.txt", "no depth"}});
    c.push_back({"import_pcd_not_organised",
                 [](const fs::path& dir) {
                     writeBytes(dir / "clouds" / "a.pcd",
                                "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 2\n"
                                "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n0 0 1 0\n0.1 0 1 0\n");
                     return "import " + quoted(dir / "clouds") + " --out " + quoted(dir / "rec");
                 },
                 {"a.pcd", "not organised"}});
    c.push_back({"import_over_an_existing_recording",
                 [](const fs::path& dir) {
                     writeRecording(dir / "src");
                     writeRecording(dir / "rec", 3);
                     return "import " + quoted(dir / "src") + " --out " + quoted(dir / "rec");
                 },
                 {"rec", "--force"}});
    c.push_back({"import_with_a_camera_pose_of_six_numbers",
                 [](const fs::path& dir) {
                     writeRecording(dir / "src");
                     return "import " + quoted(dir / "src") + " --out " + quoted(dir / "rec") +
                            " --camera-pose 0,0,1,1,0,0";
                 },
                 {"--camera-pose", "seven numbers"}});
    c.push_back({"observe_without_a_camera_pose",
                 [](const fs::path& dir) {
                     const fs::path rec = writeRecording(dir / "rec");
                     editJson(rec / "recording.json", [](nlohmann::json& j) { j["X_WC"] = nullptr; });
                     return "observe " + quoted(rec);
                 },
                 {"recording.json", "X_WC", "--camera-pose"}});
    return c;
}

class BadInputTest : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputTest, OneLineNamingTheFaultAndNothingChanged) {
    const BadInput& bad = GetParam();
    if (!fs::exists(kFixtures / "observation.json")) FAIL() << kFixtures << " is missing";
    grasp::test::TempDir tmp("bad-input");
    const std::string args = bad.setup(tmp.path());
    const auto before = snapshot(tmp.path());

    std::string prefix;
    if (bad.max_file_bytes >= 0) prefix = "prlimit --fsize=" + std::to_string(bad.max_file_bytes) + " ";
    if (bad.read_only) {
        setWritable(tmp.path(), false);
        if (geteuid() == 0) prefix += "setpriv --reuid=65534 --regid=65534 --clear-groups ";
    }
    const CliResult r = runCli(args, prefix);
    if (bad.read_only) setWritable(tmp.path(), true);
    EXPECT_EQ(r.exit_code, 1) << args << "\n" << r.output;
    std::vector<std::string> errors;
    std::istringstream lines(r.output);
    for (std::string line; std::getline(lines, line);) {
        if (line.rfind("error: ", 0) == 0) errors.push_back(line);
        else EXPECT_EQ(line.find("error:"), std::string::npos) << "an error glued to other output: " << line;
    }
    ASSERT_EQ(errors.size(), 1u) << "one error line, from: " << args << "\n" << r.output;
    for (const std::string& part : bad.expect)
        EXPECT_NE(errors.front().find(part), std::string::npos) << "'" << part << "' missing from " << errors.front();

    const auto after = snapshot(tmp.path());
    for (const auto& [file, contents] : after)
        if (!before.count(file)) ADD_FAILURE() << file << " was written by a command that failed";
    for (const auto& [file, contents] : before) {
        const auto it = after.find(file);
        if (it == after.end()) ADD_FAILURE() << file << " was removed by a command that failed";
        else EXPECT_TRUE(it->second == contents) << file << " was changed by a command that failed";
    }
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadInputTest, ::testing::ValuesIn(catalogue()),
                         [](const ::testing::TestParamInfo<BadInput>& info) { return info.param.name; });

TEST(BadInputCatalogue, HasAtLeastFortyCases) { EXPECT_GE(catalogue().size(), 40u); }

}  // namespace
