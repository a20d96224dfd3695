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
