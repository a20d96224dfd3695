// The studio and two CLI processes on one hand-pose database for a minute (GRASP_CONCURRENCY_SECONDS
// overrides): the studio's DatabaseSession, as the Database panel drives it, relabels samples and
// adds new ones; a loop of `grasp-studio db label` relabels others; a loop of `grasp-studio db import`
// imports batches. Afterwards no update is lost (each sample has the last label its writer gave it,
// every import's samples are there), nothing reported "database is locked", and the file passes
// PRAGMA integrity_check.
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "app/database_session.h"
#include "app/log_buffer.h"
#include "db/database.h"
#include "support/cli_runner.h"
#include "support/temp_dir.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

cv::Mat handShape(int k) {
    cv::Mat img = cv::Mat::zeros(48, 48, CV_8UC1);
    cv::ellipse(img, {24, 24}, {8 + k % 12, 16 - k % 7}, 15.0 * k, 0, 360, 255, -1);
    return img;
}

// A CSV of `rows` samples labelled `label`, over the shapes in tmp/images.
fs::path writeCsv(const fs::path& file, int rows, const std::string& label) {
    std::ofstream out(file);
    out << "path,label\n";
    for (int i = 0; i < rows; ++i) out << "images/" << i % 8 << ".png," << label << "\n";
    return file;
}

double seconds() {
    const char* s = std::getenv("GRASP_CONCURRENCY_SECONDS");
    return s ? std::atof(s) : 60.0;
}

}  // namespace

TEST(Concurrency, TheStudioAndTwoCliProcessesShareADatabaseForAMinute) {
    test::TempDir tmp;
    const fs::path db_file = tmp / "hand_poses.sqlite";
    fs::create_directories(tmp / "images");
    for (int i = 0; i < 8; ++i) cv::imwrite((tmp / "images" / (std::to_string(i) + ".png")).string(), handShape(i));
    ASSERT_EQ(test::runCli("db init " + db_file.string()).exit_code, 0);
    const auto first = test::runCli("db import " + db_file.string() + " --csv " +
                                    writeCsv(tmp / "first.csv", 100, "start").string());
    ASSERT_EQ(first.exit_code, 0) << first.output;

    std::atomic<bool> stop{false};
    std::mutex failures_mutex;
    std::vector<std::string> failures;
    auto fail = [&](const std::string& what) {
        std::lock_guard<std::mutex> lock(failures_mutex);
        failures.push_back(what);
    };
    // Samples 51-100 relabelled from the command line; 1-50 by the studio.
    std::map<std::int64_t, std::string> cli_labels, studio_labels;
    int cli_changes = 0, imports = 0;
    std::thread labelling([&] {
        for (int k = 0; !stop; ++k) {
            const std::int64_t id = 51 + k % 50;
            const std::string label = "cli" + std::to_string(k);
            const auto r = test::runCli("db label " + db_file.string() + " " + std::to_string(id) + " " + label);
            if (r.exit_code != 0) fail("db label: " + r.output);
            else cli_labels[id] = label, ++cli_changes;
        }
    });
    std::thread importing([&] {
        for (int k = 0; !stop; ++k) {
            const fs::path csv = writeCsv(tmp / ("batch" + std::to_string(k) + ".csv"), 5, "batch" + std::to_string(k));
            const auto r = test::runCli("db import " + db_file.string() + " --csv " + csv.string());
            if (r.exit_code != 0) fail("db import: " + r.output);
            else ++imports;
        }
    });

    studio::LogBuffer log;
    int studio_changes = 0, studio_added = 0;
    {
        studio::DatabaseSession session(log);
        session.open(db_file);
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds());
        for (int k = 0; std::chrono::steady_clock::now() < deadline; ++k) {
            try {
                const std::int64_t id = 1 + k % 50;
                const std::string label = "studio" + std::to_string(k);
                session.relabel(id, label);
                studio_labels[id] = label, ++studio_changes;
                if (k % 10 == 0) {
                    db::NewSample s;
                    s.label = "added";
                    s.binary = handShape(k);
                    session.add(s);
                    ++studio_added;
                }
            } catch (const std::exception& e) {
                fail(std::string("studio: ") + e.what());
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));  // an operator is slower still
        }
    }
    stop = true;
    labelling.join();
    importing.join();

    for (const std::string& f : failures) ADD_FAILURE() << f;
    for (const auto& line : log.lines()) EXPECT_NE(line.level, studio::LogLevel::Error) << line.text;
    std::printf("studio %d relabels and %d added, command line %d relabels and %d imports of 5 in %.0f s\n",
                studio_changes, studio_added, cli_changes, imports, seconds());
    EXPECT_GT(studio_changes, 20);
    EXPECT_GT(cli_changes, 5);
    EXPECT_GT(imports, 3);

    db::Database db = db::Database::open(db_file);
    EXPECT_EQ(db.integrityCheck(), "ok");
    std::map<std::int64_t, std::string> labels;
    const auto samples = db.samples({});
    for (const db::Sample& s : samples) labels[s.id] = s.label;
    for (const auto& [id, label] : studio_labels) EXPECT_EQ(labels[id], label) << "the studio's label of " << id;
    for (const auto& [id, label] : cli_labels) EXPECT_EQ(labels[id], label) << "the command line's label of " << id;
    EXPECT_EQ(samples.size(), static_cast<size_t>(100 + 5 * imports + studio_added)) << "no sample lost";
}
