// Mapping on the paper's eleven object/type cases, from observation-like inputs made of each
// synthetic demonstration's truth.json (the hand centroids of the approach stage, the box of what
// the hand hides, the demonstrated type), against the same truth: approach direction within 3 deg,
// target within 1 cm, width within 3 mm. Uses projects/demo/recordings when they are there, else
// renders a few cases with the virtual Kinect (EGL).
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>

#include "core/json_fields.h"
#include "grasp/mapping.h"
#include "support/egl_fixture.h"
#include "support/temp_dir.h"
#include "synth/demonstration.h"

using namespace grasp;
using namespace grasp::grasping;
namespace fs = std::filesystem;

namespace {

const char* kCases[] = {"box_7",  "box_8",    "box_9",    "dish_2",   "dish_3", "dish_5",
                        "dish_6", "bottle_1", "bottle_4", "kettle_7", "mug_4"};

struct Errors {
    double angle_deg, target_m, width_m;
    double raw_line_deg;  ///< the fitted line itself against the truth (for the record)
};

Errors mapAgainstTruth(const fs::path& truth_file, MappingMode mode) {
    const nlohmann::json truth = readJsonFile(truth_file);
    const MappingInput in = mappingInputFromTruth(truth, truth_file.string());
    MappingOptions options;
    options.mode = mode;
    const MappingResult r = mapGrasp(in, options);
    EXPECT_TRUE(r) << r.reason();
    if (!r) return {180, 1, 1, 180};
    const GraspMapping& g = *r;
    const JsonReader t(truth, truth_file.string());
    EXPECT_EQ(g.robot_type, t.integer("robot_type"));
    const Eigen::Vector3d a = g.X_WA.linear().col(0), a_true = t.vector3("approach_direction_W").normalized();
    return {std::acos(std::min(1.0, a.dot(a_true))) * 180.0 / M_PI,
            (g.X_WT.translation() - t.vector3("target_position_W")).norm(),
            std::abs(g.width_m - t.number("grasp_width_m")),
            std::acos(std::min(1.0, g.line.direction_W.dot(a_true))) * 180.0 / M_PI};
}

void checkCases(const std::vector<std::pair<std::string, fs::path>>& cases) {
    std::vector<double> angles;
    for (const auto& [name, truth] : cases) {
        const Errors e = mapAgainstTruth(truth, MappingMode::Paper);
        std::printf("%-9s approach %5.2f deg  target %5.1f mm  width %4.1f mm  (fitted line %5.2f deg)\n", name.c_str(),
                    e.angle_deg, 1000 * e.target_m, 1000 * e.width_m, e.raw_line_deg);
        EXPECT_LE(e.raw_line_deg, 45.0) << name;  // paper mode's agreement bound
        angles.push_back(e.angle_deg);
        EXPECT_LE(e.angle_deg, 3.0) << name;
        EXPECT_LE(e.target_m, 0.01) << name;
        EXPECT_LE(e.width_m, 0.003) << name;
    }
    std::sort(angles.begin(), angles.end());
    if (!angles.empty())
        std::printf("median approach error %.2f deg over %zu cases\n", angles[angles.size() / 2], angles.size());
}

class MappingDemo : public test::EglTest {};

}  // namespace

TEST(MappingDemoRecordings, ElevenPaperCasesAgainstTruth) {
    const fs::path dir = fs::path(GRASP_SOURCE_DIR) / "projects" / "demo" / "recordings";
    std::vector<std::pair<std::string, fs::path>> cases;
    for (const char* c : kCases)
        if (fs::exists(dir / c / "truth.json")) cases.emplace_back(c, dir / c / "truth.json");
    if (cases.size() < std::size(kCases))
        GTEST_SKIP() << "the demo project's recordings are not rendered (./setup.sh demo); "
                        "MappingDemo.RenderedCasesAgainstTruth renders a few instead";
    checkCases(cases);
}

TEST_F(MappingDemo, RenderedCasesAgainstTruth) {
    // Three cases with the demo project's settings but other seeds: a z, an x and a y approach.
    const fs::path dir = fs::path(GRASP_SOURCE_DIR) / "projects" / "demo" / "recordings";
    if (fs::exists(dir / "box_7" / "truth.json"))
        GTEST_SKIP() << "the demo recordings are there; MappingDemoRecordings covers all eleven";
    test::TempDir tmp("mapping-demo");
    std::vector<std::pair<std::string, fs::path>> cases;
    const std::tuple<const char*, int, int> specs[] = {{"box", 7, 201}, {"bottle", 1, 202}, {"dish", 5, 203}};
    for (const auto& [object, type, seed] : specs) {
        synth::DemoOptions o;
        o.object = object;
        o.human_type = type;
        o.seed = seed;
        o.frames = 60;
        const std::string name = std::string(object) + "_" + std::to_string(type);
        synth::generateDemonstration(o, tmp / name);
        cases.emplace_back(name, tmp / name / "truth.json");
    }
    checkCases(cases);
}
