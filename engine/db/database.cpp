#include "db/database.h"

#include <cstring>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "core/errors.h"

namespace grasp::db {
namespace {

namespace fs = std::filesystem;
using handpose::ApproachGroup;
using handpose::FeatureSet;

// ISO 8601 UTC with milliseconds, evaluated by SQLite.
#define GRASP_DB_NOW "strftime('%Y-%m-%dT%H:%M:%fZ','now')"

// Version 1: the schema of docs/database.md. Keep both in step; a test compares them.
void migrateTo1(Connection& c) {
    c.exec(R"sql(
CREATE TABLE samples (
  id               INTEGER PRIMARY KEY,
  label            TEXT    NOT NULL CHECK (length(label) > 0),
  approach_group   TEXT    NOT NULL DEFAULT 'none' CHECK (approach_group IN ('x', 'y', 'z', 'none')),
  status           TEXT    NOT NULL DEFAULT 'active' CHECK (status IN ('active', 'rejected')),
  source_kind      TEXT    NOT NULL CHECK (source_kind IN ('file', 'recording')),
  source_file      TEXT,
  source_recording TEXT,
  source_frame     INTEGER,
  roi_x            INTEGER,
  roi_y            INTEGER,
  roi_w            INTEGER,
  roi_h            INTEGER,
  image_width      INTEGER NOT NULL CHECK (image_width > 0),
  image_height     INTEGER NOT NULL CHECK (image_height > 0),
  image_png        BLOB    NOT NULL,
  created_at       TEXT    NOT NULL DEFAULT ()sql" GRASP_DB_NOW R"sql(),
  updated_at       TEXT    NOT NULL DEFAULT ()sql" GRASP_DB_NOW R"sql(),
  CHECK (source_kind <> 'file' OR source_file IS NOT NULL),
  CHECK (source_kind <> 'recording' OR (source_recording IS NOT NULL AND source_frame >= 0
                                        AND roi_w > 0 AND roi_h > 0))
);
CREATE INDEX samples_by_label ON samples (label);
CREATE TABLE feature_sets (
  name              TEXT    PRIMARY KEY,
  dims              INTEGER NOT NULL CHECK (dims > 0),
  widths            TEXT    NOT NULL,
  border            TEXT    NOT NULL CHECK (border IN ('valid', 'pad')),
  algorithm_version INTEGER NOT NULL
);
CREATE TABLE features (
  sample_id   INTEGER NOT NULL REFERENCES samples (id) ON DELETE CASCADE,
  feature_set TEXT    NOT NULL REFERENCES feature_sets (name) ON DELETE CASCADE,
  vector      BLOB    NOT NULL,
  computed_at TEXT    NOT NULL DEFAULT ()sql" GRASP_DB_NOW R"sql(),
  PRIMARY KEY (sample_id, feature_set)
) WITHOUT ROWID;
CREATE TABLE label_history (
  id        INTEGER PRIMARY KEY,
  sample_id INTEGER NOT NULL REFERENCES samples (id) ON DELETE CASCADE,
  who       TEXT    NOT NULL,
  at        TEXT    NOT NULL DEFAULT ()sql" GRASP_DB_NOW R"sql(),
  old_label TEXT    NOT NULL,
  new_label TEXT    NOT NULL,
  state     TEXT    NOT NULL DEFAULT 'done' CHECK (state IN ('done', 'undone', 'dropped'))
);
CREATE INDEX label_history_by_sample ON label_history (sample_id);
CREATE INDEX label_history_by_state ON label_history (state, id);
)sql");
}

int pragmaInt(Connection& c, const std::string& name) {
    Statement s = c.prepare("PRAGMA " + name);
    return s.step() ? static_cast<int>(s.integer(0)) : 0;
}

std::string widthsText(const FeatureSet& set) {
    std::string t;
    for (std::size_t i = 0; i < set.widths.size(); ++i) t += (i ? "," : "") + std::to_string(set.widths[i]);
    return t;
}

std::vector<unsigned char> vectorBlob(const std::vector<float>& v) {
    // float32, little-endian (the byte order of every machine we build for; docs/database.md).
    std::vector<unsigned char> blob(v.size() * sizeof(float));
    if (!v.empty()) std::memcpy(blob.data(), v.data(), blob.size());
    return blob;
}

std::vector<float> blobVector(const std::vector<unsigned char>& blob) {
    std::vector<float> v(blob.size() / sizeof(float));
    if (!v.empty()) std::memcpy(v.data(), blob.data(), v.size() * sizeof(float));
    return v;
}

// Makes sure the feature_sets row of `set` is current; a row from another algorithm version drops
// that set's stored vectors (ensureFeatures recomputes them). Call inside a write transaction.
void registerFeatureSet(Connection& c, const FeatureSet& set) {
    Statement q = c.prepare("SELECT algorithm_version, dims FROM feature_sets WHERE name = ?");
    q.bind(1, set.name());
    if (q.step()) {
        if (q.integer(0) == handpose::kHlacAlgorithmVersion && q.integer(1) == set.dims()) return;
        c.prepare("DELETE FROM features WHERE feature_set = ?").bind(1, set.name()).run();
        c.prepare("UPDATE feature_sets SET algorithm_version = ?, dims = ? WHERE name = ?")
            .bind(1, handpose::kHlacAlgorithmVersion)
            .bind(2, set.dims())
            .bind(3, set.name())
            .run();
        return;
    }
    c.prepare("INSERT INTO feature_sets (name, dims, widths, border, algorithm_version) VALUES (?, ?, ?, ?, ?)")
        .bind(1, set.name())
        .bind(2, set.dims())
        .bind(3, widthsText(set))
        .bind(4, handpose::borderName(set.border))
        .bind(5, handpose::kHlacAlgorithmVersion)
        .run();
}

const char* kSampleColumns =
    "id, label, approach_group, status, source_kind, source_file, source_recording, source_frame, roi_x, roi_y, "
    "roi_w, roi_h, image_width, image_height, created_at, updated_at";

Sample readSample(const Statement& s) {
    Sample out;
    out.id = s.integer(0);
    out.label = s.text(1);
    out.group = handpose::parseApproachGroup(s.text(2));
    out.status = parseStatus(s.text(3));
    if (s.text(4) == "recording") {
        out.source = SampleSource::fromRecording(
            s.text(6), static_cast<int>(s.integer(7)),
            cv::Rect(static_cast<int>(s.integer(8)), static_cast<int>(s.integer(9)), static_cast<int>(s.integer(10)),
                     static_cast<int>(s.integer(11))));
    } else {
        out.source = SampleSource::fromFile(s.text(5));
    }
    out.width = static_cast<int>(s.integer(12));
    out.height = static_cast<int>(s.integer(13));
    out.created_at = s.text(14);
    out.updated_at = s.text(15);
    return out;
}

LabelChange readChange(const Statement& s) {
    LabelChange c;
    c.history_id = s.integer(0);
    c.sample_id = s.integer(1);
    c.old_label = s.text(2);
    c.new_label = s.text(3);
    c.who = s.text(4);
    c.at = s.text(5);
    c.state = s.text(6);
    return c;
}

const char* kChangeColumns = "id, sample_id, old_label, new_label, who, at, state";

std::string currentLabel(Connection& c, std::int64_t id) {
    Statement q = c.prepare("SELECT label FROM samples WHERE id = ?");
    q.bind(1, id);
    if (!q.step()) throw InputError(c.path().string() + ": there is no sample " + std::to_string(id));
    return q.text(0);
}

void checkLabel(const std::string& label, const std::string& where) {
    if (label.empty()) throw InputError(where + ": the label is empty");
    if (label.find_first_of("\r\n") != std::string::npos) throw InputError(where + ": the label holds a line break");
}

}  // namespace

// ---------------------------------------------------------------------------------------------------

std::string statusName(SampleStatus status) { return status == SampleStatus::Active ? "active" : "rejected"; }

SampleStatus parseStatus(const std::string& text) {
    if (text == "active") return SampleStatus::Active;
    if (text == "rejected") return SampleStatus::Rejected;
    throw InputError("status '" + text + "' is not one of active, rejected");
}

SampleSource SampleSource::fromFile(const std::string& path) {
    SampleSource s;
    s.kind = Kind::File;
    s.file = path;
    return s;
}

SampleSource SampleSource::fromRecording(const std::string& recording, int frame, const cv::Rect& roi) {
    SampleSource s;
    s.kind = Kind::Recording;
    s.recording = recording;
    s.frame = frame;
    s.roi = roi;
    return s;
}

std::string SampleSource::describe() const {
    if (kind == Kind::File) return file;
    return recording + "#" + std::to_string(frame) + "@" + std::to_string(roi.x) + "," + std::to_string(roi.y) + "," +
           std::to_string(roi.width) + "x" + std::to_string(roi.height);
}

std::vector<unsigned char> encodeBinaryPng(const cv::Mat& binary) {
    cv::Mat mask;
    cv::compare(binary, 0, mask, cv::CMP_NE);
    std::vector<unsigned char> png;
    if (!cv::imencode(".png", mask, png, {cv::IMWRITE_PNG_BILEVEL, 1})) throw InputError("cannot encode a PNG");
    return png;
}

cv::Mat decodeBinaryPng(const std::vector<unsigned char>& png, const std::string& where) {
    const cv::Mat img = cv::imdecode(png, cv::IMREAD_GRAYSCALE);
    if (img.empty()) throw InputError(where + ": the stored image is not a readable PNG");
    cv::Mat mask;
    cv::compare(img, 0, mask, cv::CMP_NE);
    return mask;
}

const std::vector<Migration>& migrations() {
    static const std::vector<Migration> table = {
        {1, "samples, feature_sets, features, label_history", &migrateTo1},
    };
    return table;
}

// ---------------------------------------------------------------------------------------------------

Database Database::create(const fs::path& path, SqliteOptions options) {
    std::error_code ec;
    if (fs::exists(path, ec)) throw InputError(path.string() + ": exists already; not overwriting it");
    if (!path.parent_path().empty() && !fs::is_directory(path.parent_path(), ec)) {
        throw InputError(path.string() + ": the folder " + path.parent_path().string() + " does not exist");
    }
    Database db(Connection(path, true, options));
    db.connection_.exec("PRAGMA application_id = " + std::to_string(kApplicationId));
    db.configure();
    db.migrate();
    return db;
}

Database Database::open(const fs::path& path, SqliteOptions options) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
        throw InputError(path.string() + ": no such database (make one with: grasp-studio db init " + path.string() +
                         ")");
    }
    Database db(Connection(path, false, options));
    int app = 0;
    db.connection_.readTransaction([&] { app = pragmaInt(db.connection_, "application_id"); });  // retried if busy
    if (app != kApplicationId) {
        throw InputError(path.string() + ": not a Grasp Studio database (application_id " + std::to_string(app) + ")");
    }
    db.configure();
    db.migrate();
    return db;
}

void Database::configure() {
    connection_.exec("PRAGMA foreign_keys = ON");
    connection_.exec("PRAGMA synchronous = FULL");
    // WAL is persistent in the file; set once by create(), re-set only if someone changed it. Changing
    // the mode needs the file to ourselves, so it is retried like a transaction.
    std::string current;
    {
        Statement mode = connection_.prepare("PRAGMA journal_mode");  // finalised before the change below
        current = mode.step() ? mode.text(0) : "";
    }
    if (current != "wal") {
        for (int attempt = 0;; ++attempt) {
            try {
                Statement set = connection_.prepare("PRAGMA journal_mode = WAL");
                if (set.step() && set.text(0) == "wal") break;
                throw InputError(path().string() + ": cannot switch to WAL journal mode");
            } catch (const BusyError&) {
                if (attempt > 200) throw;
                connection_.readTransaction([] {});  // waits with the busy timeout
            }
        }
    }
}

void Database::migrate() {
    const auto& table = migrations();
    const int latest = static_cast<int>(table.size());
    if (latest != kSchemaVersion) throw std::logic_error("migrations() and kSchemaVersion disagree");
    int found = 0;
    connection_.readTransaction([&] { found = pragmaInt(connection_, "user_version"); });
    if (found > latest) {
        throw InputError(path().string() + ": schema version " + std::to_string(found) +
                         " is newer than this grasp-studio knows (" + std::to_string(latest) +
                         "); update grasp-studio");
    }
    if (found == latest) return;
    // Each step in its own transaction; the version is re-read inside it, so two processes opening
    // an old file at once migrate it once.
    for (const Migration& m : table) {
        connection_.writeTransaction([&] {
            if (pragmaInt(connection_, "user_version") >= m.to_version) return;
            m.apply(connection_);
            connection_.exec("PRAGMA user_version = " + std::to_string(m.to_version));
        });
    }
}

int Database::schemaVersion() { return pragmaInt(connection_, "user_version"); }

std::vector<std::int64_t> Database::addSamples(const std::vector<NewSample>& samples,
                                               const std::vector<FeatureSet>& feature_sets,
                                               const ProgressFn& progress) {
    // Everything that can fail on the data is done before the transaction, which then only writes.
    struct Prepared {
        std::vector<unsigned char> png;
        std::vector<std::vector<unsigned char>> vectors;
    };
    std::vector<Prepared> prepared(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
        const NewSample& s = samples[i];
        const std::string where = "sample " + std::to_string(i + 1) + " (" + s.source.describe() + ")";
        checkLabel(s.label, where);
        if (s.binary.empty() || s.binary.type() != CV_8UC1)
            throw InputError(where + ": the image is empty or not CV_8UC1");
        prepared[i].png = encodeBinaryPng(s.binary);
        for (const FeatureSet& set : feature_sets) prepared[i].vectors.push_back(vectorBlob(set.compute(s.binary)));
    }

    std::vector<std::int64_t> ids;
    connection_.writeTransaction([&] {
        ids.clear();
        for (const FeatureSet& set : feature_sets) registerFeatureSet(connection_, set);
        Statement insert = connection_.prepare(
            "INSERT INTO samples (label, approach_group, status, source_kind, source_file, source_recording, "
            "source_frame, roi_x, roi_y, roi_w, roi_h, image_width, image_height, image_png) "
            "VALUES (?, ?, 'active', ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
        Statement feature = connection_.prepare(
            "INSERT INTO features (sample_id, feature_set, vector) VALUES (?, ?, ?)");
        for (std::size_t i = 0; i < samples.size(); ++i) {
            const NewSample& s = samples[i];
            insert.reset();
            insert.bind(1, s.label).bind(2, handpose::groupName(s.group));
            if (s.source.kind == SampleSource::Kind::File) {
                insert.bind(3, "file").bind(4, s.source.file);
                for (int col = 5; col <= 10; ++col) insert.bindNull(col);
            } else {
                insert.bind(3, "recording").bindNull(4).bind(5, s.source.recording).bind(6, s.source.frame);
                insert.bind(7, s.source.roi.x)
                    .bind(8, s.source.roi.y)
                    .bind(9, s.source.roi.width)
                    .bind(10, s.source.roi.height);
            }
            insert.bind(11, s.binary.cols).bind(12, s.binary.rows);
            insert.bindBlob(13, prepared[i].png.data(), prepared[i].png.size());
            insert.run();
            const std::int64_t id = connection_.lastInsertRowid();
            ids.push_back(id);
            for (std::size_t f = 0; f < feature_sets.size(); ++f) {
                const auto& blob = prepared[i].vectors[f];
                feature.reset();
                feature.bind(1, id).bind(2, feature_sets[f].name()).bindBlob(3, blob.data(), blob.size()).run();
            }
            if (progress) progress(static_cast<int>(i + 1), static_cast<int>(samples.size()));
        }
    });
    return ids;
}

std::vector<Sample> Database::samples(const SampleFilter& filter) {
    std::string sql = std::string("SELECT ") + kSampleColumns + " FROM samples WHERE 1";
    if (filter.label) sql += " AND label = :label";
    if (filter.status) sql += " AND status = :status";
    if (filter.group) sql += " AND approach_group = :grp";
    sql += " ORDER BY id";
    std::vector<Sample> out;
    connection_.readTransaction([&] {
        out.clear();
        Statement q = connection_.prepare(sql);
        int i = 1;
        if (filter.label) q.bind(i++, *filter.label);
        if (filter.status) q.bind(i++, statusName(*filter.status));
        if (filter.group) q.bind(i++, handpose::groupName(*filter.group));
        while (q.step()) out.push_back(readSample(q));
    });
    return out;
}

std::optional<Sample> Database::sample(std::int64_t id) {
    std::optional<Sample> out;
    connection_.readTransaction([&] {
        out.reset();
        Statement q = connection_.prepare(std::string("SELECT ") + kSampleColumns + " FROM samples WHERE id = ?");
        q.bind(1, id);
        if (q.step()) out = readSample(q);
    });
    return out;
}

cv::Mat Database::image(std::int64_t id) {
    std::vector<unsigned char> png;
    connection_.readTransaction([&] {
        Statement q = connection_.prepare("SELECT image_png FROM samples WHERE id = ?");
        q.bind(1, id);
        if (!q.step()) throw InputError(path().string() + ": there is no sample " + std::to_string(id));
        png = q.blob(0);
    });
    return decodeBinaryPng(png, path().string() + ": sample " + std::to_string(id));
}

LabelChange Database::relabel(std::int64_t id, const std::string& label, const std::string& who) {
    checkLabel(label, path().string() + ": sample " + std::to_string(id));
    LabelChange change;
    connection_.writeTransaction([&] {
        change = LabelChange{};
        change.sample_id = id;
        change.old_label = currentLabel(connection_, id);
        change.new_label = label;
        change.who = who;
        if (change.old_label == label) return;
        connection_.prepare("UPDATE samples SET label = ?, updated_at = " GRASP_DB_NOW " WHERE id = ?")
            .bind(1, label)
            .bind(2, id)
            .run();
        connection_.exec("UPDATE label_history SET state = 'dropped' WHERE state = 'undone'");
        connection_.prepare("INSERT INTO label_history (sample_id, who, old_label, new_label) VALUES (?, ?, ?, ?)")
            .bind(1, id)
            .bind(2, who)
            .bind(3, change.old_label)
            .bind(4, label)
            .run();
        change.history_id = connection_.lastInsertRowid();
        Statement at = connection_.prepare("SELECT at, state FROM label_history WHERE id = ?");
        at.bind(1, change.history_id);
        if (at.step()) {
            change.at = at.text(0);
            change.state = at.text(1);
        }
    });
    return change;
}

bool Database::setStatus(std::int64_t id, SampleStatus status) {
    bool changed = false;
    connection_.writeTransaction([&] {
        currentLabel(connection_, id);  // throws for an unknown id
        connection_.prepare("UPDATE samples SET status = ?, updated_at = " GRASP_DB_NOW " WHERE id = ? AND status <> ?")
            .bind(1, statusName(status))
            .bind(2, id)
            .bind(3, statusName(status))
            .run();
        changed = connection_.changes() > 0;
    });
    return changed;
}

std::optional<LabelChange> Database::undo() {
    std::optional<LabelChange> out;
    connection_.writeTransaction([&] {
        out.reset();
        Statement q = connection_.prepare(std::string("SELECT ") + kChangeColumns +
                                          " FROM label_history WHERE state = 'done' ORDER BY id DESC LIMIT 1");
        if (!q.step()) return;
        LabelChange c = readChange(q);
        const std::string now = currentLabel(connection_, c.sample_id);
        if (now != c.new_label) {
            throw InputError(path().string() + ": cannot undo change " + std::to_string(c.history_id) + ": sample " +
                             std::to_string(c.sample_id) + " is labelled '" + now + "', not '" + c.new_label +
                             "' as the history says (edited outside grasp-studio?)");
        }
        connection_.prepare("UPDATE samples SET label = ?, updated_at = " GRASP_DB_NOW " WHERE id = ?")
            .bind(1, c.old_label)
            .bind(2, c.sample_id)
            .run();
        connection_.prepare("UPDATE label_history SET state = 'undone' WHERE id = ?").bind(1, c.history_id).run();
        c.state = "undone";
        out = c;
    });
    return out;
}

std::optional<LabelChange> Database::redo() {
    std::optional<LabelChange> out;
    connection_.writeTransaction([&] {
        out.reset();
        Statement q = connection_.prepare(std::string("SELECT ") + kChangeColumns +
                                          " FROM label_history WHERE state = 'undone' ORDER BY id ASC LIMIT 1");
        if (!q.step()) return;
        LabelChange c = readChange(q);
        const std::string now = currentLabel(connection_, c.sample_id);
        if (now != c.old_label) {
            throw InputError(path().string() + ": cannot redo change " + std::to_string(c.history_id) + ": sample " +
                             std::to_string(c.sample_id) + " is labelled '" + now + "', not '" + c.old_label + "'");
        }
        connection_.prepare("UPDATE samples SET label = ?, updated_at = " GRASP_DB_NOW " WHERE id = ?")
            .bind(1, c.new_label)
            .bind(2, c.sample_id)
            .run();
        connection_.prepare("UPDATE label_history SET state = 'done' WHERE id = ?").bind(1, c.history_id).run();
        c.state = "done";
        out = c;
    });
    return out;
}

std::vector<LabelChange> Database::history(std::optional<std::int64_t> sample_id) {
    std::vector<LabelChange> out;
    connection_.readTransaction([&] {
        out.clear();
        Statement q = connection_.prepare(std::string("SELECT ") + kChangeColumns + " FROM label_history" +
                                          (sample_id ? " WHERE sample_id = ?" : "") + " ORDER BY id");
        if (sample_id) q.bind(1, *sample_id);
        while (q.step()) out.push_back(readChange(q));
    });
    return out;
}

int Database::ensureFeatures(const FeatureSet& set, const ProgressFn& progress) {
    int computed = 0;
    connection_.writeTransaction([&] {
        computed = 0;
        registerFeatureSet(connection_, set);
        Statement missing = connection_.prepare(
            "SELECT s.id, s.image_png FROM samples s LEFT JOIN features f ON f.sample_id = s.id AND "
            "f.feature_set = ? WHERE f.sample_id IS NULL ORDER BY s.id");
        missing.bind(1, set.name());
        std::vector<std::pair<std::int64_t, std::vector<unsigned char>>> todo;
        while (missing.step()) todo.emplace_back(missing.integer(0), missing.blob(1));
        Statement insert = connection_.prepare(
            "INSERT INTO features (sample_id, feature_set, vector) VALUES (?, ?, ?)");
        for (const auto& [id, png] : todo) {
            const cv::Mat img = decodeBinaryPng(png, path().string() + ": sample " + std::to_string(id));
            const auto blob = vectorBlob(set.compute(img));
            insert.reset();
            insert.bind(1, id).bind(2, set.name()).bindBlob(3, blob.data(), blob.size()).run();
            ++computed;
            if (progress) progress(computed, static_cast<int>(todo.size()));
        }
    });
    return computed;
}

std::vector<handpose::Example> Database::examples(const FeatureSet& set, SampleStatus status) {
    ensureFeatures(set);
    std::vector<handpose::Example> out;
    connection_.readTransaction([&] {
        out.clear();
        Statement q = connection_.prepare(
            "SELECT s.id, s.label, s.approach_group, f.vector FROM samples s JOIN features f ON f.sample_id = s.id "
            "AND f.feature_set = ? WHERE s.status = ? ORDER BY s.id");
        q.bind(1, set.name()).bind(2, statusName(status));
        while (q.step()) {
            handpose::Example e;
            e.id = q.integer(0);
            e.label = q.text(1);
            e.group = handpose::parseApproachGroup(q.text(2));
            e.features = blobVector(q.blob(3));
            if (e.features.size() != static_cast<std::size_t>(set.dims())) {
                throw InputError(path().string() + ": sample " + std::to_string(e.id) + " has a " + set.name() +
                                 " vector of " + std::to_string(e.features.size()) + " values, expected " +
                                 std::to_string(set.dims()));
            }
            out.push_back(std::move(e));
        }
    });
    return out;
}

std::string Database::integrityCheck() {
    std::string out;
    Statement q = connection_.prepare("PRAGMA integrity_check");
    while (q.step()) out += (out.empty() ? "" : "\n") + q.text(0);
    return out;
}

void Database::requireSample(std::int64_t id) { currentLabel(connection_, id); }

}  // namespace grasp::db
