// synth: a demonstration from the virtual Kinect; assets: the object meshes and markers;
// contact-sheet: the nine pre-grasp poses and the paper's final grasps in one picture.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "cli/commands.h"
#include "core/errors.h"
#include "core/json_fields.h"
#include "perception/camera_calibration.h"
#include "render/gl_context.h"
#include "synth/contact_sheet.h"
#include "synth/demonstration.h"
#include "synth/objects.h"

namespace fs = std::filesystem;

namespace grasp::cli {
namespace {

Eigen::Vector3d parsePose(const std::string& text) {
    std::stringstream in(text);
    Eigen::Vector3d p;
    char c1 = 0, c2 = 0;
    if (!(in >> p.x() >> c1 >> p.y() >> c2 >> p.z()) || c1 != ',' || c2 != ',' || !in.eof())
        throw InputError("--object-pose '" + text + "' must be X,Y,YAW_DEG (metres, metres, degrees)");
    return p;
}

// "YAW,PITCH" in radians: HIRO's neck (HEAD_JOINT0, HEAD_JOINT1) for the virtual Kinect.
void parseHead(const std::string& text, synth::HeadCamera& camera) {
    std::stringstream in(text);
    char comma = 0;
    if (!(in >> camera.head_yaw_rad >> comma >> camera.head_pitch_rad) || comma != ',' || !in.eof())
        throw InputError("--head '" + text + "' must be YAW,PITCH (HEAD_JOINT0, HEAD_JOINT1 in radians)");
    camera.X_WC();  // refuses angles outside the joints' limits
}

// A calibration board's markers as the virtual Kinect draws them, lying in W.
std::vector<synth::MarkerSpec> boardMarkers(const fs::path& file) {
    std::vector<synth::MarkerSpec> markers;
    for (const perception::BoardMarker& m : perception::loadCalibrationBoard(file).markers)
        markers.push_back({m.id, m.size_m, m.X_WM});
    return markers;
}

int runAssets(const fs::path& dir) {
    fs::create_directories(dir);
    for (const auto& name : synth::objectNames()) {
        const synth::ObjectModel object = synth::makeObject(name);
        geometry::writeMeshPly(object.mesh(), dir / (name + ".ply"));
        cv::imwrite((dir / (name + "_marker.png")).string(), synth::markerTexture(object.marker));
        nlohmann::json regions = nlohmann::json::array();
        for (const auto& r : object.regions)
            regions.push_back(
                {{"human_type", r.human_type}, {"center_O", {r.center_O.x(), r.center_O.y(), r.center_O.z()}}});
        const nlohmann::json doc = {{"format", "grasp-studio-object"},
                                    {"version", 1},
                                    {"name", name},
                                    {"mesh", name + ".ply"},
                                    {"frame", "O: origin on the table at the footprint, z up"},
                                    {"marker",
                                     {{"dictionary", "DICT_4X4_50"},
                                      {"id", object.marker.id},
                                      {"size_m", object.marker.size_m},
                                      {"X_OM", poseToJson(object.marker.X_OM)},
                                      {"texture", name + "_marker.png"}}},
                                    {"grasp_regions", regions}};
        writeJsonFileAtomic(dir / (name + ".json"), doc);
        std::printf("%s\n", (dir / (name + ".ply")).string().c_str());
    }
    return 0;
}

}  // namespace

CommandFamily addSynthCommands(CLI::App& app) {
    struct Options {
        synth::DemoOptions demo;
        std::string pose, head, board, out, assets_out = "assets/objects", sheet_out = "out/contact_sheet.png";
        bool no_noise = false, no_hand = false;
    };
    auto o = std::make_shared<Options>();
    auto* synth_cmd = app.add_subcommand("synth",
                                         "render a synthetic demonstration with the virtual Kinect (with truth.json)");
    synth_cmd->add_option("--object", o->demo.object, "box, dish, bottle, mug or kettle")->required();
    auto* grasp_option = synth_cmd->add_option(
        "--grasp", o->demo.human_type,
        "human pre-grasp type 1-9 (one the paper demonstrates on the object; not with --no-hand)");
    synth_cmd->add_flag("--no-hand", o->no_hand, "the object alone on the table (a scene to carry a grasp to)");
    synth_cmd->add_option("--seed", o->demo.seed, "random seed; the same seed gives the same bytes (default 1)");
    synth_cmd->add_option(
        "--object-pose", o->pose,
        "X,Y,YAW_DEG of the object on the table in W (default: the middle of the type's demonstration area, 0.36,0,0; 0.52,0,0 from above)");
    synth_cmd->add_option("--frames", o->demo.frames, "number of frames (default 90; 10 with --no-hand)");
    synth_cmd->add_option("--variation", o->demo.variation, "0 = nominal hand and path, 1 = full variation (default 1)")
        ->check(CLI::Range(0.0, 1.0));
    synth_cmd->add_flag("--no-noise", o->no_noise, "no Kinect depth or colour noise");
    synth_cmd->add_flag("--left", o->demo.left_hand, "demonstrate with the left hand");
    synth_cmd->add_option("--head", o->head,
                          "YAW,PITCH: HIRO's neck, HEAD_JOINT0 and HEAD_JOINT1 in radians (default 0,1.2)");
    synth_cmd->add_option("--board", o->board,
                          "a calibration board file (grasp-studio-board) whose markers lie in the scene");
    synth_cmd->add_option("--out", o->out, "the recording folder to write")->required();

    auto* assets_cmd = app.add_subcommand("assets", "write the objects' meshes (PLY), markers and grasp regions");
    assets_cmd->add_option("--out", o->assets_out, "folder (default assets/objects)");

    auto* sheet_cmd = app.add_subcommand("contact-sheet",
                                         "render the nine pre-grasp poses and the paper's final grasps into one image");
    sheet_cmd->add_option("--out", o->sheet_out, "PNG to write (default out/contact_sheet.png)");

    return {[=] { return synth_cmd->parsed() || assets_cmd->parsed() || sheet_cmd->parsed(); },
            [=] {
                if (assets_cmd->parsed()) return runAssets(o->assets_out);
                const auto context = render::createGlContext("egl");
                if (sheet_cmd->parsed()) {
                    const fs::path path = o->sheet_out;
                    if (path.has_parent_path()) fs::create_directories(path.parent_path());
                    if (!cv::imwrite(path.string(), synth::renderContactSheet()))
                        throw InputError(path.string() + ": cannot write image");
                    std::printf("%s\n", path.string().c_str());
                    return 0;
                }
                o->demo.with_hand = !o->no_hand;
                if (o->no_hand && (o->demo.left_hand || grasp_option->count() > 0))
                    throw InputError("--grasp and --left are for a demonstration with a hand, not --no-hand");
                if (!o->no_hand && grasp_option->count() == 0) throw InputError("--grasp is required (or --no-hand)");
                if (o->no_hand && o->demo.frames == 90) o->demo.frames = 10;
                o->demo.object_pose = !o->pose.empty() ? parsePose(o->pose)
                                      : o->no_hand
                                          ? Eigen::Vector3d(0.36, 0, 0)
                                          : Eigen::Vector3d(synth::demonstrationArea(o->demo.human_type).x_mid(), 0, 0);
                o->demo.noise = !o->no_noise;
                if (!o->head.empty()) parseHead(o->head, o->demo.camera);
                if (!o->board.empty()) o->demo.board = boardMarkers(o->board);
                const auto truth = synth::generateDemonstration(o->demo, o->out, progressLine("rendering"));
                if (o->no_hand) {
                    std::printf("%s: %s alone, %d frames\n", o->out.c_str(), o->demo.object.c_str(), o->demo.frames);
                    return 0;
                }
                std::printf("%s: %s type %d, approach ends at frame %d, grasp width %.1f mm\n", o->out.c_str(),
                            o->demo.object.c_str(), o->demo.human_type, truth["approach_end_frame"].get<int>(),
                            1000.0 * truth["grasp_width_m"].get<double>());
                return 0;
            }};
}

}  // namespace grasp::cli
