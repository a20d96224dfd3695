// The recogniser measured through the database on the 700 real stes-gestures silhouettes, against
// the reference figures of their README (leave-one-out, Euclidean 1-NN, raw counts, valid border:
// 67.4 % with r = 1, 77.0 % with r = 1,2,3), and the report files a person reads.
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "db/csv.h"
#include "db/evaluation.h"
#include "db/import_export.h"
#include "engine/db/db_test_support.h"
#include "support/temp_dir.h"

namespace grasp::db {
namespace {

namespace fs = std::filesystem;

class DbEvalStes : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        std::string why;
        const auto stes = test::stesGesturesDir(why);
        if (!stes) {
            skip_reason_ = new std::string(why);
            return;
        }
        tmp_ = new test::TempDir("grasp-db-stes");
        db_ = new Database(Database::create(*tmp_ / "stes.sqlite"));
        const ImportResult r = importCsv(*db_, test::writeStesImportCsv(*stes, tmp_->path()));
        ASSERT_EQ(r.count, 700);
    }
    static void TearDownTestSuite() {
        delete db_;
        delete tmp_;
        delete skip_reason_;
        db_ = nullptr;
        tmp_ = nullptr;
        skip_reason_ = nullptr;
    }
    void SetUp() override {
        if (skip_reason_) GTEST_SKIP() << *skip_reason_;
    }

    static EvalReport run(const handpose::RecogniserOptions& options,
                          EvalOptions::Mode mode = EvalOptions::Mode::LeaveOneOut) {
        EvalOptions e;
        e.recogniser = options;
        e.mode = mode;
        EvalReport r = evaluate(*db_, e);
        std::printf("[ figure   ] %s %s: accuracy %.4f (%d/%d)\n", r.mode.c_str(), r.method.c_str(), r.accuracy(),
                    r.correct, r.total);
        return r;
    }

    static Database* db_;
    static test::TempDir* tmp_;
    static std::string* skip_reason_;
};

Database* DbEvalStes::db_ = nullptr;
test::TempDir* DbEvalStes::tmp_ = nullptr;
std::string* DbEvalStes::skip_reason_ = nullptr;

TEST_F(DbEvalStes, PaperModeLeaveOneOutReachesTheReference) {
    const EvalReport r = run(handpose::RecogniserOptions::paper());
    EXPECT_EQ(r.total, 700);
    EXPECT_EQ(r.no_result, 0);
    EXPECT_EQ(r.labels.size(), 7u);
    EXPECT_GE(r.accuracy(), 0.674);
}

TEST_F(DbEvalStes, ThreeWidthsLeaveOneOutReachesTheReference) {
    handpose::RecogniserOptions o = handpose::RecogniserOptions::paper();
    o.features.widths = {1, 2, 3};
    EXPECT_GE(run(o).accuracy(), 0.770);
}

TEST_F(DbEvalStes, BestModeLeaveOneOutBeatsThreeWidths) {
    // 0.989 when measured (0.953 before the silhouette preparation; docs/database.md); the bound
    // leaves room for harmless changes only.
    EXPECT_GE(run(handpose::RecogniserOptions::best()).accuracy(), 0.97);
}

TEST_F(DbEvalStes, BestModeBeatsPaperOnHeldOutBlocks) {
    // Blocks of 20 consecutive frames per class held out: no neighbouring frame of the same take
    // helps, closer to recognising a new demonstration.
    const double paper = run(handpose::RecogniserOptions::paper(), EvalOptions::Mode::Blocks).accuracy();
    const double best = run(handpose::RecogniserOptions::best(), EvalOptions::Mode::Blocks).accuracy();
    EXPECT_GT(best, paper);
}

// Queries damaged the way another capture session's segmentation differs (holes, speckle, ragged
// edges, rotation +-30 deg, scale +-15 %), from held-out blocks: the paper's method, near-perfect on
// its own frames' neighbours, falls apart; the best method, which cleans the mask and adds the
// moment-normalised shape, holds. Measured: paper 0.300, best 0.819 (LOO 0.989); the old best
// (no preparation) 0.273. The bounds leave room for harmless changes only.
TEST_F(DbEvalStes, DamagedQueriesShowTheSessionGapAndTheBestMethodHolds) {
    EvalOptions e;
    e.mode = EvalOptions::Mode::Blocks;
    e.perturb = true;
    e.recogniser = handpose::RecogniserOptions::paper();
    const EvalReport paper = evaluate(*db_, e);
    e.recogniser = handpose::RecogniserOptions::best();
    const EvalReport best = evaluate(*db_, e);
    std::printf("[ figure   ] %s: paper %.4f, best %.4f\n", best.mode.c_str(), paper.accuracy(), best.accuracy());
    EXPECT_EQ(best.total, 700);
    EXPECT_NE(best.mode.find("damaged"), std::string::npos) << best.mode;
    EXPECT_LT(paper.accuracy(), 0.45) << "the gap leave-one-out (0.674) does not show";
    EXPECT_GE(best.accuracy(), 0.78);
    EXPECT_GE(run(handpose::RecogniserOptions::best()).accuracy(), 0.97) << "and leave-one-out as good as before";
    // The same seed gives the same damage, hence the same figure.
    EXPECT_EQ(evaluate(*db_, e).correct, best.correct);
}

TEST_F(DbEvalStes, ReportFilesAreComplete) {
    const EvalReport r = run(handpose::RecogniserOptions::paper());
    test::TempDir out("grasp-db-report");
    const auto files = writeEvalReport(r, out.path());
    EXPECT_EQ(files.size(), 6u);

    const CsvTable confusion = readCsv(out / "confusion.csv");
    ASSERT_EQ(confusion.rows.size(), 7u);
    int sum = 0, diagonal = 0;
    for (std::size_t i = 0; i < confusion.rows.size(); ++i) {
        for (std::size_t c = 1; c < confusion.rows[i].fields.size(); ++c) sum += std::stoi(confusion.rows[i].fields[c]);
        diagonal += std::stoi(confusion.rows[i].fields[i + 1]);
    }
    EXPECT_EQ(sum, 700);
    EXPECT_EQ(diagonal, r.correct);

    const CsvTable per_class = readCsv(out / "per_class.csv");
    EXPECT_EQ(per_class.rows.size(), 7u);
    for (const auto& row : per_class.rows) EXPECT_EQ(row.fields[1], "100") << "support of " << row.fields[0];

    const cv::Mat png = cv::imread((out / "confusion.png").string());
    ASSERT_FALSE(png.empty());
    EXPECT_GT(png.cols, 7 * 40);
    EXPECT_GT(png.rows, 7 * 40);
    cv::Scalar mean, stddev;
    cv::meanStdDev(png, mean, stddev);
    EXPECT_GT(stddev[0], 20.0) << "the picture looks blank";

    EXPECT_EQ(readCsv(out / "predictions.csv").rows.size(), 700u);
    EXPECT_EQ(readCsv(out / "mislabelled.csv").header.front(), "id");
    EXPECT_EQ(readCsv(out / "duplicates.csv").header.front(), "id_a");
}

TEST_F(DbEvalStes, QueriesCsvAgainstTheDatabase) {
    // The first 10 images of each class as queries: each finds itself (distance 0) and is right.
    std::string why;
    const auto stes = test::stesGesturesDir(why);
    const CsvTable labels = readCsv(*stes / "labels.csv");
    test::TempDir tmp("grasp-db-queries");
    {
        std::ofstream q(tmp / "q.csv");
        q << "path,label\n";
        for (std::size_t i = 0; i < labels.rows.size(); ++i)
            if (i % 100 < 10)
                q << (*stes / labels.rows[i].fields[4]).string() << "," << labels.rows[i].fields[3] << "\n";
    }
    EvalOptions e;
    e.mode = EvalOptions::Mode::Queries;
    e.queries_csv = tmp / "q.csv";
    const EvalReport r = evaluate(*db_, e);
    EXPECT_EQ(r.total, 70);
    EXPECT_EQ(r.correct, 70);
    for (const auto& p : r.predictions) EXPECT_EQ(p.recognition->neighbours.front().distance, 0.0) << p.query;
}

TEST(DbEval, FindsPlantedMislabelsAndDuplicates) {
    test::TempDir tmp("grasp-db-suspects");
    Database db = Database::create(tmp / "a.sqlite");
    // Two well separated classes of blobs: small ones and large ones, 20 each.
    std::vector<NewSample> samples;
    for (int i = 0; i < 40; ++i) {
        NewSample s;
        s.label = i < 20 ? "small" : "large";
        s.source = SampleSource::fromFile("s" + std::to_string(i));
        s.binary = cv::Mat::zeros(64, 64, CV_8UC1);
        const int radius = (i < 20 ? 8 : 22) + (i % 20) / 4;
        cv::circle(s.binary, {32 + i % 3, 32}, radius, cv::Scalar(255), cv::FILLED);
        samples.push_back(s);
    }
    samples[5].label = "large";      // planted mislabel
    samples.push_back(samples[30]);  // an exact duplicate of sample 31
    const auto ids = db.addSamples(samples, defaultFeatureSets());
    EvalOptions e;
    const EvalReport r = evaluate(db, e);
    ASSERT_FALSE(r.suspects.empty());
    EXPECT_EQ(r.suspects.front().id, ids[5]);
    EXPECT_EQ(r.suspects.front().suggested, "small");
    bool found = false;
    for (const auto& d : r.duplicates) found = found || (d.a == ids[30] && d.b == ids.back() && d.distance == 0.0);
    EXPECT_TRUE(found) << "the exact duplicate was not reported";
}

}  // namespace
}  // namespace grasp::db
