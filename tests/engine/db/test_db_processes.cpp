// The database across processes: a child killed with SIGKILL in the middle of an import or of a
// stream of relabels leaves a file that passes PRAGMA integrity_check with every committed label
// intact, and two processes relabelling one file at once lose no update and never fail with
// "database is locked".
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "db/database.h"
#include "db/import_export.h"
#include "engine/db/db_test_support.h"
#include "support/temp_dir.h"

namespace grasp::db {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

void writeAll(int fd, const std::string& s) {
    const char* p = s.data();
    std::size_t left = s.size();
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n <= 0) return;
        p += n;
        left -= static_cast<std::size_t>(n);
    }
}

// Reads one '\n'-terminated line from fd; false at end of file.
bool readLine(int fd, std::string& line) {
    line.clear();
    char c;
    while (true) {
        const ssize_t n = ::read(fd, &c, 1);
        if (n <= 0) return false;
        if (c == '\n') return true;
        line += c;
    }
}

std::string labelAt(int step) { return "L" + std::to_string(step); }

// Makes a database with `n` committed samples and a few committed relabels; returns their labels.
std::map<std::int64_t, std::string> makeCommittedState(const fs::path& dir, const fs::path& db_path, int n) {
    Database db = Database::create(db_path);
    importCsv(db, test::writeSyntheticImportCsv(dir, n, 3, false, "base.csv"));
    for (std::int64_t id = 1; id <= n; id += 3) db.relabel(id, "committed-" + std::to_string(id), "setup");
    std::map<std::int64_t, std::string> labels;
    for (const auto& s : db.samples()) labels[s.id] = s.label;
    return labels;
}

void expectIntactAfterKill(const fs::path& db_path, const std::map<std::int64_t, std::string>& committed) {
    Database db = Database::open(db_path);
    EXPECT_EQ(db.integrityCheck(), "ok");
    for (const auto& [id, label] : committed) {
        const auto s = db.sample(id);
        ASSERT_TRUE(s) << "committed sample " << id << " lost";
        EXPECT_EQ(s->label, label) << "sample " << id;
    }
}

TEST(DbCrash, SigkillDuringImportLeavesAllOrNothing) {
    TempDir tmp("grasp-db-crash");
    const fs::path db_path = tmp / "a.sqlite";
    const auto committed = makeCommittedState(tmp.path(), db_path, 12);
    const fs::path big = test::writeSyntheticImportCsv(tmp.path(), 1500, 4, true, "big.csv");
    std::mt19937 rng(std::random_device{}());

    int killed_while_writing = 0;
    std::size_t expected_rows = committed.size();
    for (int trial = 0; trial < 6; ++trial) {
        int fds[2];
        ASSERT_EQ(::pipe(fds), 0);
        // Trials alternate: kill while images are read, or after a random number of rows written.
        const bool during_write = trial % 2 == 0;
        const int kill_after = std::uniform_int_distribution<int>(1, 1400)(rng);
        const pid_t child = ::fork();
        ASSERT_GE(child, 0);
        if (child == 0) {
            ::close(fds[0]);
            try {
                Database db = Database::open(db_path);
                importCsv(
                    db, big,
                    [&](int done, int) {
                        if (!during_write && done == 1) writeAll(fds[1], "r\n");
                        return true;
                    },
                    [&](int done, int) {
                        if (during_write) writeAll(fds[1], std::to_string(done) + "\n");
                        return true;
                    });
                writeAll(fds[1], "committed\n");
            } catch (const std::exception& e) {
                writeAll(fds[1], std::string("error ") + e.what() + "\n");
                ::_exit(1);
            }
            ::_exit(0);
        }
        ::close(fds[1]);
        std::string line;
        bool finished = false;
        if (during_write) {
            while (readLine(fds[0], line)) {
                if (line == "committed" || line.rfind("error", 0) == 0) {
                    finished = true;
                    break;
                }
                if (std::stoi(line) >= kill_after) break;
            }
        } else {
            readLine(fds[0], line);
            std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 30)(rng)));
        }
        ::kill(child, SIGKILL);
        int status = 0;
        ::waitpid(child, &status, 0);
        while (readLine(fds[0], line)) {
            if (line == "committed") finished = true;
            ASSERT_NE(line.rfind("error", 0), 0u) << line;
        }
        ::close(fds[0]);
        if (during_write && !finished) ++killed_while_writing;

        // All or nothing: either the whole CSV is in, or none of it.
        Database db = Database::open(db_path);
        const std::size_t rows = db.samples().size();
        if (finished) expected_rows += 1500;
        EXPECT_TRUE(rows == expected_rows || (!finished && rows == expected_rows + 1500))
            << "trial " << trial << ": " << rows << " rows, expected " << expected_rows << " (or +1500)";
        expected_rows = rows;
        expectIntactAfterKill(db_path, committed);
    }
    EXPECT_GT(killed_while_writing, 0) << "no trial killed the child inside the write transaction";
}

TEST(DbCrash, SigkillDuringRelabelsKeepsEveryCommittedLabel) {
    TempDir tmp("grasp-db-crash");
    const fs::path db_path = tmp / "a.sqlite";
    const int n = 30;
    const auto initial = makeCommittedState(tmp.path(), db_path, n);
    std::mt19937 rng(std::random_device{}());

    for (int trial = 0; trial < 4; ++trial) {
        const int first_step = trial * 100000;  // labels unique across trials
        int fds[2];
        ASSERT_EQ(::pipe(fds), 0);
        const pid_t child = ::fork();
        ASSERT_GE(child, 0);
        if (child == 0) {
            ::close(fds[0]);
            try {
                Database db = Database::open(db_path);
                for (int step = first_step;; ++step) {
                    db.relabel(1 + step % n, labelAt(step), "child");
                    writeAll(fds[1], std::to_string(step) + "\n");  // after the commit returned
                }
            } catch (const std::exception& e) {
                writeAll(fds[1], std::string("error ") + e.what() + "\n");
                ::_exit(1);
            }
        }
        ::close(fds[1]);
        const int kill_after = std::uniform_int_distribution<int>(5, 120)(rng);
        std::string line;
        int last = first_step - 1;
        while (readLine(fds[0], line)) {
            ASSERT_NE(line.rfind("error", 0), 0u) << line;
            last = std::stoi(line);
            if (last - first_step + 1 >= kill_after) break;
        }
        ::kill(child, SIGKILL);
        ::waitpid(child, nullptr, 0);
        while (readLine(fds[0], line)) last = std::stoi(line);  // reported before the kill landed
        ::close(fds[0]);

        // Every reported step is committed; the one after may be too (killed between commit and report).
        Database db = Database::open(db_path);
        ASSERT_EQ(db.integrityCheck(), "ok");
        for (std::int64_t id = 1; id <= n; ++id) {
            int latest = -1;
            for (int step = first_step; step <= last; ++step)
                if (1 + step % n == id) latest = step;
            const std::string got = db.sample(id)->label;
            const int next = last + 1;
            std::string want = latest >= 0 ? labelAt(latest) : "";
            if (want.empty()) {
                // Not relabelled in this trial: what the previous trial left (checked there).
                continue;
            }
            if (1 + next % n == id && got == labelAt(next)) continue;
            EXPECT_EQ(got, want) << "trial " << trial << " sample " << id << " (last reported step " << last << ")";
        }
        // The history chain is unbroken: each change starts from the previous one's label.
        std::map<std::int64_t, std::string> label = initial;
        for (const auto& c : db.history()) {
            if (c.who != "child") continue;
            EXPECT_EQ(c.old_label, label[c.sample_id]) << "change " << c.history_id;
            label[c.sample_id] = c.new_label;
        }
    }
}

TEST(DbConcurrency, TwoProcessesRelabellingLoseNoUpdateAndNeverReportLocked) {
    TempDir tmp("grasp-db-conc");
    const fs::path db_path = tmp / "a.sqlite";
    const int n = 10, per_child = 150;
    const auto initial = makeCommittedState(tmp.path(), db_path, n);

    pid_t children[2];
    for (int c = 0; c < 2; ++c) {
        children[c] = ::fork();
        ASSERT_GE(children[c], 0);
        if (children[c] == 0) {
            // A 1 ms busy timeout makes SQLite give up at once, so the retry loop does the waiting.
            SqliteOptions options;
            options.busy_timeout_ms = 1;
            try {
                Database db = Database::open(db_path, options);
                for (int j = 0; j < per_child; ++j) {
                    db.relabel(1 + (j + c) % n, "p" + std::to_string(c) + "-" + std::to_string(j),
                               "p" + std::to_string(c));
                    if (j % 25 == 24) db.samples();  // readers interleave too
                }
            } catch (const std::exception& e) {
                std::fprintf(stderr, "child %d: %s\n", c, e.what());
                ::_exit(1);
            }
            ::_exit(0);
        }
    }
    for (const pid_t pid : children) {
        int status = 0;
        ASSERT_EQ(::waitpid(pid, &status, 0), pid);
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "a child failed (its error is on stderr above)";
    }

    Database db = Database::open(db_path);
    EXPECT_EQ(db.integrityCheck(), "ok");
    std::map<std::string, int> per_writer;
    std::map<std::int64_t, std::string> label = initial;
    for (const auto& c : db.history()) {
        if (c.who == "setup") continue;
        ++per_writer[c.who];
        EXPECT_EQ(c.old_label, label[c.sample_id]) << "change " << c.history_id << " lost the update before it";
        label[c.sample_id] = c.new_label;
    }
    EXPECT_EQ(per_writer["p0"], per_child);
    EXPECT_EQ(per_writer["p1"], per_child);
    for (const auto& s : db.samples()) EXPECT_EQ(s.label, label[s.id]) << "sample " << s.id;
}

}  // namespace
}  // namespace grasp::db
