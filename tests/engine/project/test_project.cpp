#include <fstream>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "project/project.h"
#include "support/temp_dir.h"

using namespace grasp;

TEST(Project, TheDemoProjectLoads) {
    const project::Project p = project::Project::load(GRASP_SOURCE_DIR "/projects/demo");
    EXPECT_EQ(p.name, "demo");
    ASSERT_FALSE(p.recordings.empty());
    // The paper's eleven cases and each object moved for reproduction.
    EXPECT_EQ(p.recordings.size(), 16u);
    const auto* mug = p.find("mug_4");
    ASSERT_NE(mug, nullptr);
    EXPECT_TRUE(mug->path.is_absolute());
    EXPECT_EQ(mug->generator.value("kind", ""), "virtual-kinect");
    EXPECT_EQ(mug->generator.value("grasp", 0), 4);
    ASSERT_NE(p.find("kettle_moved"), nullptr);
    EXPECT_LT(p.work_area.min_W.x(), p.work_area.max_W.x());
}

TEST(Project, ErrorsNameFileAndField) {
    test::TempDir tmp;
    std::ofstream(tmp / "project.json") << R"({"format": "grasp-studio-project", "version": 1, "name": "x",
        "recordings": [{"name": "a", "path": "a"}, {"name": "a", "path": "b"}]})";
    try {
        project::Project::load(tmp.path());
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("field 'recordings[1].name' 'a' is listed twice"), std::string::npos)
            << e.what();
    }
    std::ofstream(tmp / "project.json", std::ios::trunc)
        << R"({"format": "grasp-studio-project", "version": 1, "name": "x",
        "recordings": [], "settings": {"work_area_W": {"min": [0, 0, 0], "max": [1, -1, 1]}}})";
    EXPECT_THROW(project::Project::load(tmp.path()), InputError);
}

// Every path a project file names resolves inside the project folder, or the project is refused
// with the file and field named: a project received from someone else cannot reach elsewhere.
TEST(Project, PathsThatLeadOutOfTheFolderAreRefused) {
    test::TempDir tmp;
    const std::filesystem::path dir = tmp / "p";
    std::filesystem::create_directories(dir / "inside");
    std::filesystem::create_directories(tmp / "elsewhere");
    std::filesystem::create_directory_symlink(tmp / "elsewhere", dir / "link_out");
    std::filesystem::create_directory_symlink(dir / "inside", dir / "link_in");
    auto refusal = [&](const std::string& fields) -> std::string {
        std::ofstream(dir / "project.json", std::ios::trunc)
            << R"({"format": "grasp-studio-project", "version": 1, )" << fields << "}";
        try {
            project::Project::load(dir);
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    };
    auto contains = [](const std::string& text, const std::string& part) {
        return text.find(part) != std::string::npos;
    };
    const std::string recording = R"("name": "x", "recordings": [{"name": "r", "path": ")";
    EXPECT_TRUE(contains(refusal(recording + R"(../elsewhere"}])"),
                         "recordings[0].path '../elsewhere' leads outside the project folder"));
    EXPECT_TRUE(contains(refusal(recording + R"(inside/../../elsewhere"}])"), "leads outside"));
    EXPECT_TRUE(contains(refusal(recording + R"(/tmp"}])"), "is absolute"));
    EXPECT_TRUE(contains(refusal(recording + R"(link_out/r"}])"), "through a link"));
    EXPECT_TRUE(contains(refusal(recording + R"("}])"), "is empty"));
    EXPECT_TRUE(contains(refusal(R"("name": "x", "recordings": [], "database": "../db.sqlite")"),
                         "database '../db.sqlite' leads outside"));
    EXPECT_TRUE(contains(refusal(R"("name": "../x", "recordings": [])"), "field 'name'"));
    EXPECT_TRUE(contains(refusal(R"("name": "a/b", "recordings": [])"), "plain name"));
    // Inside stays allowed, through a link that stays inside too, and '..' that comes back in.
    EXPECT_EQ(refusal(recording + R"(link_in/r"}, {"name": "s", "path": "inside/../inside/s"}])"), "");
    const project::Project p = project::Project::load(dir);
    EXPECT_EQ(p.recordings[1].path, (std::filesystem::absolute(dir) / "inside" / "s").lexically_normal());

    // Adding a recording checks the same, and leaves project.json as it was when it refuses.
    project::Project loaded = project::Project::load(dir);
    const std::string before = loaded.document.dump();
    EXPECT_THROW(loaded.addRecording("y", "../y", nullptr), InputError);
    EXPECT_EQ(project::Project::load(dir).document.dump(), before);
}
