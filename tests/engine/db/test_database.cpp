// The database on its own: schema and pragmas against docs/database.md, samples and images, labels
// with undo/redo, soft removal, imports that fail as a whole, export that re-imports, and features
// recomputed when the algorithm version changes.
#include "db/database.h"

#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <sqlite3.h>

#include "core/errors.h"
#include "db/import_export.h"
#include "engine/db/db_test_support.h"
#include "support/temp_dir.h"

namespace grasp::db {
namespace {

namespace fs = std::filesystem;
using handpose::ApproachGroup;
using test::TempDir;

std::string readFile(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string expectThrowMessage(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) {
        return e.what();
    }
    ADD_FAILURE() << "no grasp::InputError was thrown";
    return {};
}

TEST(DbSchema, NewDatabaseHasVersionWalForeignKeysAndApplicationId) {
    TempDir tmp("grasp-db");
    Database db = Database::create(tmp / "a.sqlite");
    EXPECT_EQ(db.schemaVersion(), kSchemaVersion);
    EXPECT_EQ(test::sqlInteger(db, "PRAGMA application_id"), kApplicationId);
    EXPECT_EQ(test::sqlText(db, "PRAGMA journal_mode"), "wal");
    EXPECT_EQ(test::sqlInteger(db, "PRAGMA foreign_keys"), 1);
    EXPECT_EQ(db.integrityCheck(), "ok");
    EXPECT_EQ(static_cast<int>(migrations().size()), kSchemaVersion);
    for (std::size_t i = 0; i < migrations().size(); ++i)
        EXPECT_EQ(migrations()[i].to_version, static_cast<int>(i) + 1);

    // Reopening keeps everything and does not migrate again.
    Database again = Database::open(tmp / "a.sqlite");
    EXPECT_EQ(again.schemaVersion(), kSchemaVersion);
    EXPECT_EQ(test::sqlInteger(again, "PRAGMA foreign_keys"), 1);
}

TEST(DbSchema, DocumentedSchemaMatchesTheDatabase) {
    const fs::path doc = fs::path(GRASP_SOURCE_DIR) / "docs" / "database.md";
    const std::string text = readFile(doc);
    ASSERT_FALSE(text.empty()) << doc << " is missing";
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(Schema version: (\d+))")))
        << doc << " states no 'Schema version: N'";
    TempDir tmp("grasp-db");
    Database db = Database::create(tmp / "a.sqlite");
    EXPECT_EQ(std::stoi(m[1]), db.schemaVersion()) << "docs/database.md and PRAGMA user_version disagree";

    // Every table and column of the real schema is named in the document as `name`.
    Statement tables = db.connection().prepare("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
    int count = 0;
    while (tables.step()) {
        const std::string table = tables.text(0);
        ++count;
        EXPECT_NE(text.find("`" + table + "`"), std::string::npos) << "table " << table << " is not documented";
        Statement cols = db.connection().prepare("PRAGMA table_info(" + table + ")");
        while (cols.step()) {
            const std::string col = cols.text(1);
            EXPECT_NE(text.find("`" + col + "`"), std::string::npos)
                << "column " << table << "." << col << " is not documented";
        }
    }
    EXPECT_EQ(count, 4);
}

TEST(DbSchema, RefusesExistingMissingForeignAndNewerFiles) {
    TempDir tmp("grasp-db");
    { Database::create(tmp / "a.sqlite"); }
    EXPECT_NE(expectThrowMessage([&] { Database::create(tmp / "a.sqlite"); }).find("exists"), std::string::npos);
    EXPECT_NE(expectThrowMessage([&] { Database::open(tmp / "missing.sqlite"); }).find("db init"), std::string::npos);

    std::ofstream(tmp / "text.sqlite") << "hello, not a database\n";
    EXPECT_NE(expectThrowMessage([&] { Database::open(tmp / "text.sqlite"); }).find("text.sqlite"), std::string::npos);

    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open((tmp / "other.sqlite").string().c_str(), &raw), SQLITE_OK);
    sqlite3_exec(raw, "CREATE TABLE t (x)", nullptr, nullptr, nullptr);
    sqlite3_close(raw);
    EXPECT_NE(expectThrowMessage([&] { Database::open(tmp / "other.sqlite"); }).find("not a Grasp Studio database"),
              std::string::npos);

    ASSERT_EQ(sqlite3_open((tmp / "a.sqlite").string().c_str(), &raw), SQLITE_OK);
    sqlite3_exec(raw, "PRAGMA user_version = 99", nullptr, nullptr, nullptr);
    sqlite3_close(raw);
    EXPECT_NE(expectThrowMessage([&] { Database::open(tmp / "a.sqlite"); }).find("newer"), std::string::npos);
}

TEST(DbSamples, StoresImagesSourcesAndFeatures) {
    TempDir tmp("grasp-db");
    Database db = Database::create(tmp / "a.sqlite");
    NewSample a;
    a.label = "3";
    a.group = ApproachGroup::Y;
    a.source = SampleSource::fromFile("/data/hand.png");
    a.binary = test::syntheticSilhouette(1);
    NewSample b;
    b.label = "7";
    b.source = SampleSource::fromRecording("/recs/demo", 41, cv::Rect(100, 80, 64, 64));
    b.binary = test::syntheticSilhouette(2, 48);
    b.binary.at<std::uint8_t>(0, 0) = 1;  // any nonzero value is hand
    const auto sets = defaultFeatureSets();
    const auto ids = db.addSamples({a, b}, sets);
    ASSERT_EQ(ids.size(), 2u);

    const auto sa = db.sample(ids[0]);
    ASSERT_TRUE(sa);
    EXPECT_EQ(sa->label, "3");
    EXPECT_EQ(sa->group, ApproachGroup::Y);
    EXPECT_EQ(sa->status, SampleStatus::Active);
    EXPECT_EQ(sa->source.kind, SampleSource::Kind::File);
    EXPECT_EQ(sa->source.file, "/data/hand.png");
    EXPECT_EQ(sa->width, 64);
    EXPECT_FALSE(sa->created_at.empty());
    const auto sb = db.sample(ids[1]);
    ASSERT_TRUE(sb);
    EXPECT_EQ(sb->source.kind, SampleSource::Kind::Recording);
    EXPECT_EQ(sb->source.recording, "/recs/demo");
    EXPECT_EQ(sb->source.frame, 41);
    EXPECT_EQ(sb->source.roi, cv::Rect(100, 80, 64, 64));
    EXPECT_FALSE(db.sample(12345));

    // Images come back exactly (as 0 / 255).
    cv::Mat expected;
    cv::compare(b.binary, 0, expected, cv::CMP_NE);
    EXPECT_EQ(cv::countNonZero(db.image(ids[1]) != expected), 0);
    EXPECT_EQ(cv::countNonZero(db.image(ids[0]) != a.binary), 0);

    // Vectors for every default set, equal to computing them now.
    const auto examples = db.examples(sets.back());
    ASSERT_EQ(examples.size(), 2u);
    EXPECT_EQ(examples[0].features, sets.back().compute(a.binary));
    EXPECT_EQ(test::sqlInteger(db, "SELECT count(*) FROM features"), static_cast<std::int64_t>(2 * sets.size()));

    // Filters.
    EXPECT_EQ(db.samples({std::string("7"), std::nullopt, std::nullopt}).size(), 1u);
    EXPECT_EQ(db.samples({std::nullopt, std::nullopt, ApproachGroup::Y}).size(), 1u);

    // Bad samples store nothing.
    NewSample empty_label = a;
    empty_label.label = "";
    EXPECT_THROW(db.addSamples({a, empty_label}, sets), InputError);
    EXPECT_EQ(db.samples().size(), 2u);
}

TEST(DbLabels, RelabelUndoRedoAndHistory) {
    TempDir tmp("grasp-db");
    Database db = Database::create(tmp / "a.sqlite");
    NewSample s;
    s.label = "1";
    s.source = SampleSource::fromFile("x.png");
    s.binary = test::syntheticSilhouette(3);
    const auto ids = db.addSamples({s, s}, {});
    const std::int64_t a = ids[0], b = ids[1];

    EXPECT_FALSE(db.undo()) << "nothing to undo in a new database";
    EXPECT_FALSE(db.redo());
    EXPECT_EQ(db.relabel(a, "1", "ann").history_id, 0) << "same label: no change";
    EXPECT_TRUE(db.history().empty());

    const LabelChange c1 = db.relabel(a, "2", "ann");
    EXPECT_GT(c1.history_id, 0);
    EXPECT_EQ(c1.old_label, "1");
    EXPECT_EQ(c1.state, "done");
    EXPECT_FALSE(c1.at.empty());
    db.relabel(b, "5", "bob");
    db.relabel(a, "3", "ann");
    EXPECT_EQ(db.sample(a)->label, "3");

    auto u = db.undo();  // a: 3 -> 2
    ASSERT_TRUE(u);
    EXPECT_EQ(u->sample_id, a);
    EXPECT_EQ(db.sample(a)->label, "2");
    u = db.undo();  // b: 5 -> 1
    ASSERT_TRUE(u);
    EXPECT_EQ(db.sample(b)->label, "1");
    auto r = db.redo();  // b: 1 -> 5
    ASSERT_TRUE(r);
    EXPECT_EQ(r->sample_id, b);
    EXPECT_EQ(db.sample(b)->label, "5");

    // A new change drops what is left to redo.
    db.relabel(b, "9", "cy");
    EXPECT_FALSE(db.redo());
    const auto h = db.history();
    ASSERT_EQ(h.size(), 4u);
    EXPECT_EQ(h[2].state, "dropped");  // a: 2 -> 3, undone then superseded
    EXPECT_EQ(h[3].who, "cy");
    EXPECT_EQ(db.history(a).size(), 2u);

    // Undo all the way back to the imported labels.
    while (db.undo()) {
    }
    EXPECT_EQ(db.sample(a)->label, "1");
    EXPECT_EQ(db.sample(b)->label, "1");
    while (db.redo()) {
    }
    EXPECT_EQ(db.sample(a)->label, "2");
    EXPECT_EQ(db.sample(b)->label, "9");

    EXPECT_THROW(db.relabel(999, "2", "ann"), InputError);
    EXPECT_THROW(db.relabel(a, "", "ann"), InputError);
}

TEST(DbLabels, RemoveIsSoftAndRestores) {
    TempDir tmp("grasp-db");
    Database db = Database::create(tmp / "a.sqlite");
    NewSample s;
    s.label = "1";
    s.source = SampleSource::fromFile("x.png");
    s.binary = test::syntheticSilhouette(4);
    const auto ids = db.addSamples({s, s, s}, defaultFeatureSets());
    EXPECT_TRUE(db.setStatus(ids[1], SampleStatus::Rejected));
    EXPECT_FALSE(db.setStatus(ids[1], SampleStatus::Rejected));
    EXPECT_EQ(db.samples().size(), 3u) << "soft removal keeps the row";
    EXPECT_EQ(db.samples({std::nullopt, SampleStatus::Active, std::nullopt}).size(), 2u);
    EXPECT_EQ(db.examples(defaultFeatureSets().front()).size(), 2u) << "rejected samples are not examples";
    EXPECT_TRUE(db.setStatus(ids[1], SampleStatus::Active));
    EXPECT_EQ(db.examples(defaultFeatureSets().front()).size(), 3u);
    EXPECT_THROW(db.setStatus(77, SampleStatus::Rejected), InputError);
}

TEST(DbImport, BadRowNamesTheLineAndLeavesTheDatabaseUnchanged) {
    TempDir tmp("grasp-db");
    Database db = Database::create(tmp / "a.sqlite");
    const fs::path good = test::writeSyntheticImportCsv(tmp.path(), 5, 2, true, "good.csv");
    ASSERT_EQ(importCsv(db, good).count, 5);
    db.relabel(1, "changed", "t");
    const auto countAll = [&] {
        return std::vector<std::int64_t>{test::sqlInteger(db, "SELECT count(*) FROM samples"),
                                         test::sqlInteger(db, "SELECT count(*) FROM features"),
                                         test::sqlInteger(db, "SELECT count(*) FROM feature_sets"),
                                         test::sqlInteger(db, "SELECT count(*) FROM label_history")};
    };
    const auto before = countAll();

    // A grey-level image on data row 4 (line 5 of the file).
    cv::Mat grey = test::syntheticSilhouette(9);
    grey.at<std::uint8_t>(3, 3) = 128;
    cv::imwrite((tmp / "images/grey.png").string(), grey);
    const fs::path bad = tmp / "bad.csv";
    std::ofstream(bad) << "path,label,group\nimages/good.csv_0.png,a,x\nimages/good.csv_1.png,b,y\n"
                          "images/good.csv_2.png,c,\nimages/grey.png,d,z\nimages/good.csv_3.png,e,none\n";
    std::string msg = expectThrowMessage([&] { importCsv(db, bad); });
    EXPECT_NE(msg.find("bad.csv:5"), std::string::npos) << msg;
    EXPECT_NE(msg.find("128"), std::string::npos) << msg;
    EXPECT_EQ(countAll(), before);

    // Other faults, each naming its line.
    const std::vector<std::pair<std::string, std::string>> cases = {
        {"path,label\nimages/good.csv_0.png,a\nimages/nope.png,b\n", ":3"},
        {"path,label,group\nimages/good.csv_0.png,a,w\n", ":2"},
        {"path,label\nimages/good.csv_0.png,\n", ":2"},
        {"path,label\n,a\n", ":2"},
        {"file,label\nimages/good.csv_0.png,a\n", ":1"},
        {"path,label\n\"images/good.csv_0.png,a\n", ":2"},
    };
    for (const auto& [content, where] : cases) {
        std::ofstream(bad) << content;
        msg = expectThrowMessage([&] { importCsv(db, bad); });
        EXPECT_NE(msg.find("bad.csv" + where), std::string::npos) << content << " -> " << msg;
        EXPECT_EQ(countAll(), before) << content;
    }
    EXPECT_EQ(db.sample(1)->label, "changed");
    EXPECT_EQ(db.integrityCheck(), "ok");
}

TEST(DbImport, ColourImagesAreRefusedClearly) {
    TempDir tmp("grasp-db");
    Database db = Database::create(tmp / "a.sqlite");
    cv::imwrite((tmp / "colour.png").string(), cv::Mat(16, 16, CV_8UC3, cv::Scalar(20, 90, 200)));
    std::ofstream(tmp / "c.csv") << "path,label\ncolour.png,1\n";
    const std::string msg = expectThrowMessage([&] { importCsv(db, tmp / "c.csv"); });
    EXPECT_NE(msg.find("c.csv:2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("colour"), std::string::npos) << msg;
    EXPECT_NE(msg.find("skin"), std::string::npos) << msg;
}

TEST(DbImport, ExportReimportsTheSameSamples) {
    TempDir tmp("grasp-db");
    Database db = Database::create(tmp / "a.sqlite");
    const fs::path csv = test::writeSyntheticImportCsv(tmp.path(), 12, 3, true);
    const ImportResult imported = importCsv(db, csv);
    ASSERT_EQ(imported.count, 12);
    db.relabel(imported.first_id, "odd, \"quoted\" label", "t");
    db.setStatus(imported.first_id + 1, SampleStatus::Rejected);

    const ExportResult exported = exportDatabase(db, tmp / "out");
    EXPECT_EQ(exported.count, 11);
    EXPECT_THROW(exportDatabase(db, tmp / "out"), InputError) << "a non-empty folder is refused";

    Database copy = Database::create(tmp / "b.sqlite");
    EXPECT_EQ(importCsv(copy, exported.csv).count, 11);
    const auto original = db.samples({std::nullopt, SampleStatus::Active, std::nullopt});
    const auto again = copy.samples();
    ASSERT_EQ(again.size(), original.size());
    for (std::size_t i = 0; i < again.size(); ++i) {
        EXPECT_EQ(again[i].label, original[i].label);
        EXPECT_EQ(again[i].group, original[i].group);
        EXPECT_EQ(cv::countNonZero(copy.image(again[i].id) != db.image(original[i].id)), 0);
    }
}

TEST(DbFeatures, RecomputedWhenTheAlgorithmVersionChanges) {
    TempDir tmp("grasp-db");
    Database db = Database::create(tmp / "a.sqlite");
    importCsv(db, test::writeSyntheticImportCsv(tmp.path(), 6));
    const handpose::FeatureSet set = defaultFeatureSets().front();
    EXPECT_EQ(db.ensureFeatures(set), 0) << "import computed them";

    // A new feature set is computed on first use.
    handpose::FeatureSet wide;
    wide.widths = {2, 4};
    wide.border = handpose::HlacBorder::ZeroPad;
    EXPECT_EQ(db.ensureFeatures(wide), 6);
    EXPECT_EQ(db.ensureFeatures(wide), 0);

    // Vectors from another algorithm version are dropped and recomputed; corrupt them to prove it.
    db.connection().exec("UPDATE feature_sets SET algorithm_version = 0 WHERE name = '" + set.name() + "'");
    db.connection().exec("UPDATE features SET vector = zeroblob(100) WHERE feature_set = '" + set.name() + "'");
    EXPECT_EQ(db.ensureFeatures(set), 6);
    const auto examples = db.examples(set);
    ASSERT_EQ(examples.size(), 6u);
    EXPECT_EQ(examples[2].features, set.compute(db.image(examples[2].id)));
}

}  // namespace
}  // namespace grasp::db
