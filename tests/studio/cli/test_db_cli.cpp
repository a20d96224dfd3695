// grasp-studio hlac and grasp-studio db, run as a user would: output formats, exit codes 0/1/2/3,
// messages naming the file and line, and the reference tables of the real silhouettes.
#include <array>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "db/csv.h"
#include "engine/db/db_test_support.h"
#include "support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using grasp::test::TempDir;

struct CliResult {
    int exit_code;
    std::string out;  ///< stdout
    std::string err;  ///< stderr
};

CliResult runCli(const std::string& args, const fs::path& scratch) {
    const fs::path err_file = scratch / "stderr.txt";
    const std::string cmd = std::string(GRASP_STUDIO_EXE) + " " + args + " 2>" + err_file.string();
    FILE* pipe = popen(cmd.c_str(), "r");
    std::string out;
    std::array<char, 4096> buf;
    while (fgets(buf.data(), buf.size(), pipe)) out += buf.data();
    const int status = pclose(pipe);
    std::ifstream in(err_file);
    std::stringstream err;
    err << in.rdbuf();
    return {WEXITSTATUS(status), out, err.str()};
}

std::vector<std::vector<std::string>> csvLines(const std::string& text) {
    std::vector<std::vector<std::string>> rows;
    std::stringstream ss(text);
    std::string line;
    while (std::getline(ss, line)) {
        std::vector<std::string> f;
        std::stringstream ls(line);
        std::string field;
        while (std::getline(ls, field, ',')) f.push_back(field);
        rows.push_back(f);
    }
    return rows;
}

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

TEST(HlacCli, EqualsTheReferenceTablesOnAll700Images) {
    std::string why;
    const auto stes = grasp::test::stesGesturesDir(why);
    if (!stes) GTEST_SKIP() << why;
    TempDir tmp("grasp-cli");
    const grasp::db::CsvTable labels = grasp::db::readCsv(*stes / "labels.csv");
    std::string args;
    std::vector<std::string> index_of_row;
    for (const auto& row : labels.rows) {
        args += " " + (*stes / row.fields[4]).string();
        index_of_row.push_back(row.fields[1]);
    }
    struct Variant {
        const char* options;
        std::vector<const char*> tables;
    };
    const std::vector<Variant> variants = {
        {"", {"hlac25_valid_r1.csv"}},
        {"--width 2", {"hlac25_valid_r2.csv"}},
        {"--width 3 --border valid", {"hlac25_valid_r3.csv"}},
        {"--border pad", {"hlac25_zeropad_r1.csv"}},
        {"--width 1,2,3", {"hlac25_valid_r1.csv", "hlac25_valid_r2.csv", "hlac25_valid_r3.csv"}},
    };
    for (const auto& v : variants) {
        const CliResult r = runCli(std::string("hlac ") + v.options + args, tmp.path());
        ASSERT_EQ(r.exit_code, 0) << v.options << ": " << r.err;
        const auto rows = csvLines(r.out);
        ASSERT_EQ(rows.size(), 701u) << v.options;
        ASSERT_EQ(rows[0].size(), 1 + 25 * v.tables.size());
        EXPECT_EQ(rows[0][0], "image");
        EXPECT_EQ(rows[0][1], v.tables.size() == 1 ? "m1" : "r1_m1");
        for (std::size_t t = 0; t < v.tables.size(); ++t) {
            const grasp::db::CsvTable ref = grasp::db::readCsv(*stes / v.tables[t]);
            std::map<std::string, std::vector<std::string>> by_index;
            for (const auto& row : ref.rows) by_index[row.fields[1]] = {row.fields.begin() + 3, row.fields.end()};
            int mismatches = 0;
            for (std::size_t i = 0; i < index_of_row.size(); ++i) {
                const auto& want = by_index[index_of_row[i]];
                ASSERT_EQ(want.size(), 25u);
                for (std::size_t m = 0; m < 25; ++m) mismatches += rows[i + 1][1 + 25 * t + m] != want[m];
            }
            EXPECT_EQ(mismatches, 0) << v.options << " vs " << v.tables[t];
        }
    }
}

TEST(HlacCli, SyntheticCasesAndErrors) {
    std::string why;
    const auto stes = grasp::test::stesGesturesDir(why);
    if (!stes) GTEST_SKIP() << why;
    TempDir tmp("grasp-cli");
    const grasp::db::CsvTable expected = grasp::db::readCsv(*stes / "synthetic" / "expected_hlac25.csv");
    for (const auto& row : expected.rows) {
        const std::string border = row.fields[1] == "valid" ? "valid" : "pad";
        const CliResult r = runCli("hlac --no-header --border " + border + " --width " + row.fields[2] + " " +
                                       (*stes / "synthetic" / (row.fields[0] + ".pgm")).string(),
                                   tmp.path());
        ASSERT_EQ(r.exit_code, 0) << r.err;
        const auto lines = csvLines(r.out);
        ASSERT_EQ(lines.size(), 1u);
        const std::vector<std::string> want(row.fields.begin() + 3, row.fields.end());
        EXPECT_EQ(std::vector<std::string>(lines[0].begin() + 1, lines[0].end()), want)
            << row.fields[0] << " " << border << " r " << row.fields[2];
    }
    const CliResult missing = runCli("hlac " + (tmp / "nope.pgm").string(), tmp.path());
    EXPECT_EQ(missing.exit_code, 1);
    EXPECT_NE(missing.err.find("nope.pgm"), std::string::npos) << missing.err;
    EXPECT_TRUE(missing.out.empty()) << "no partial table";
    EXPECT_EQ(runCli("hlac", tmp.path()).exit_code, 2);
    EXPECT_EQ(runCli("hlac --border diagonal x.pgm", tmp.path()).exit_code, 2);
    EXPECT_EQ(runCli("hlac --width 0 x.pgm", tmp.path()).exit_code, 1);
}

TEST(DbCli, CurationWorkflow) {
    TempDir tmp("grasp-cli-db");
    const fs::path db = tmp / "hands.sqlite";
    const fs::path csv = grasp::test::writeSyntheticImportCsv(tmp.path(), 9, 3, true);

    CliResult r = runCli("db init " + quote(db), tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(runCli("db init " + quote(db), tmp.path()).exit_code, 1) << "an existing file is not overwritten";
    EXPECT_EQ(runCli("db list " + quote(tmp / "none.sqlite"), tmp.path()).exit_code, 1);

    r = runCli("db import " + quote(db) + " --csv " + quote(csv), tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("imported 9 sample(s), ids 1..9"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("writing: 9/9"), std::string::npos) << "progress is shown: " << r.err;

    // A bad row: exit 1, the line named, nothing imported.
    std::ofstream(tmp / "bad.csv") << "path,label\nimages/import.csv_0.png,a\nimages/missing.png,b\n";
    r = runCli("db import " + quote(db) + " --csv " + quote(tmp / "bad.csv"), tmp.path());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("bad.csv:3"), std::string::npos) << r.err;
    EXPECT_EQ(csvLines(runCli("db list " + quote(db), tmp.path()).out).size(), 10u) << "header + 9 rows";

    r = runCli("db list " + quote(db) + " --label class1", tmp.path());
    EXPECT_EQ(csvLines(r.out).size(), 4u) << r.out;
    EXPECT_EQ(csvLines(r.out)[0][0], "id");

    EXPECT_EQ(runCli("db undo " + quote(db), tmp.path()).exit_code, 3) << "nothing to undo";
    r = runCli("db label " + quote(db) + " 2 class0 --who tester", tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("'class1' -> 'class0' (by tester)"), std::string::npos) << r.out;
    EXPECT_EQ(runCli("db label " + quote(db) + " 99 class0", tmp.path()).exit_code, 1);
    EXPECT_EQ(runCli("db label " + quote(db) + " 2", tmp.path()).exit_code, 2);
    EXPECT_EQ(csvLines(runCli("db list " + quote(db) + " --label class0", tmp.path()).out).size(), 5u);
    ASSERT_EQ(runCli("db undo " + quote(db), tmp.path()).exit_code, 0);
    EXPECT_EQ(csvLines(runCli("db list " + quote(db) + " --label class0", tmp.path()).out).size(), 4u);
    ASSERT_EQ(runCli("db redo " + quote(db), tmp.path()).exit_code, 0);
    EXPECT_EQ(runCli("db redo " + quote(db), tmp.path()).exit_code, 3);
    r = runCli("db history " + quote(db), tmp.path());
    EXPECT_EQ(csvLines(r.out).size(), 2u) << r.out;

    ASSERT_EQ(runCli("db remove " + quote(db) + " 3", tmp.path()).exit_code, 0);
    EXPECT_EQ(csvLines(runCli("db list " + quote(db) + " --status rejected", tmp.path()).out).size(), 2u);
    ASSERT_EQ(runCli("db restore " + quote(db) + " 3", tmp.path()).exit_code, 0);
    EXPECT_EQ(csvLines(runCli("db list " + quote(db) + " --status rejected", tmp.path()).out).size(), 1u);

    r = runCli("db eval " + quote(db) + " --loo --out " + quote(tmp / "report"), tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("accuracy: "), std::string::npos) << r.out;
    for (const char* f : {"confusion.csv", "confusion.png", "per_class.csv", "mislabelled.csv", "duplicates.csv"})
        EXPECT_TRUE(fs::exists(tmp / "report" / f)) << f;
    r = runCli("db eval " + quote(db) + " --method best --queries " + quote(csv) + " --out " + quote(tmp / "r2"),
               tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("queries: 9"), std::string::npos) << r.out;
    EXPECT_EQ(runCli("db eval " + quote(db) + " --loo --queries " + quote(csv), tmp.path()).exit_code, 2);

    r = runCli("db export " + quote(db) + " " + quote(tmp / "exported"), tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const fs::path copy = tmp / "copy.sqlite";
    ASSERT_EQ(runCli("db init " + quote(copy), tmp.path()).exit_code, 0);
    r = runCli("db import " + quote(copy) + " --csv " + quote(tmp / "exported" / "samples.csv"), tmp.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(csvLines(runCli("db list " + quote(copy) + " --label class0", tmp.path()).out).size(), 5u);
    r = runCli("db check " + quote(copy), tmp.path());
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("integrity ok"), std::string::npos) << r.out;

    const fs::path empty = tmp / "empty.sqlite";
    ASSERT_EQ(runCli("db init " + quote(empty), tmp.path()).exit_code, 0);
    EXPECT_EQ(runCli("db eval " + quote(empty) + " --out " + quote(tmp / "r3"), tmp.path()).exit_code, 3);
}

TEST(DbCli, HelpNamesEverySubcommand) {
    TempDir tmp("grasp-cli-db");
    const CliResult r = runCli("db --help", tmp.path());
    EXPECT_EQ(r.exit_code, 0);
    for (const char* sub : {"init", "import", "list", "label", "remove", "restore", "undo", "redo", "export", "eval"})
        EXPECT_NE(r.out.find(sub), std::string::npos) << sub;
    EXPECT_EQ(runCli("db", tmp.path()).exit_code, 2);
}

}  // namespace
