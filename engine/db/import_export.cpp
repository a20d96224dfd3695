#include "db/import_export.h"

#include <sstream>


#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/image_file.h"
#include "db/csv.h"
#include "handpose/hlac.h"

namespace grasp::db {

namespace fs = std::filesystem;

std::vector<handpose::FeatureSet> defaultFeatureSets() {
    std::vector<handpose::FeatureSet> sets = {handpose::RecogniserOptions::paper().features};
    const handpose::FeatureSet best = handpose::RecogniserOptions::best().features;
    if (!(best == sets.front())) sets.push_back(best);
    return sets;
}

std::vector<LabelledImage> readImageCsv(const fs::path& csv, const ProgressFn& progress) {
    const CsvTable table = readCsv(csv);
    const auto path_col = table.column("path");
    const auto label_col = table.column("label");
    auto group_col = table.column("group");
    if (!group_col) group_col = table.column("approach_group");
    if (!path_col || !label_col) {
        throw InputError(csv.string() + ":1: the header must name the columns path and label (and optionally group)");
    }
    const fs::path base = fs::absolute(csv).parent_path();
    std::vector<LabelledImage> out;
    out.reserve(table.rows.size());
    int done = 0;
    for (const CsvRow& row : table.rows) {
        const std::string where = table.where(row);
        const auto field = [&](std::size_t col) -> std::string {
            return col < row.fields.size() ? row.fields[col] : std::string();
        };
        LabelledImage item;
        item.where = where;
        const std::string path = field(*path_col);
        if (path.empty()) throw InputError(where + ": the path is empty");
        item.label = field(*label_col);
        if (item.label.empty()) throw InputError(where + ": the label is empty");
        try {
            if (group_col) item.group = handpose::parseApproachGroup(field(*group_col));
            const fs::path p = fs::path(path).is_absolute() ? fs::path(path) : base / path;
            item.path = p.lexically_normal().string();
            item.binary = handpose::loadBinaryImage(item.path);
        } catch (const InputError& e) {
            throw InputError(where + ": " + e.what());
        }
        out.push_back(std::move(item));
        if (progress) progress(++done, static_cast<int>(table.rows.size()));
    }
    return out;
}

ImportResult importCsv(Database& db, const fs::path& csv, const ProgressFn& reading, const ProgressFn& writing) {
    std::vector<LabelledImage> images = readImageCsv(csv, reading);
    std::vector<NewSample> samples;
    samples.reserve(images.size());
    for (auto& image : images) {
        NewSample s;
        s.label = image.label;
        s.group = image.group;
        s.source = SampleSource::fromFile(image.path);
        s.binary = std::move(image.binary);
        samples.push_back(std::move(s));
    }
    ImportResult result;
    const std::vector<std::int64_t> ids = db.addSamples(samples, defaultFeatureSets(), writing);
    result.count = static_cast<int>(ids.size());
    if (!ids.empty()) {
        result.first_id = ids.front();
        result.last_id = ids.back();
    }
    return result;
}

ExportResult exportDatabase(Database& db, const fs::path& dir, bool include_rejected, const ProgressFn& progress) {
    std::error_code ec;
    if (fs::exists(dir, ec) && !(fs::is_directory(dir, ec) && fs::is_empty(dir, ec))) {
        throw InputError(dir.string() + ": exists and is not an empty folder; export needs a new or empty one");
    }
    fs::create_directories(dir / "images", ec);
    if (ec) throw InputError(dir.string() + ": cannot create the folder (" + ec.message() + ")");

    SampleFilter filter;
    if (!include_rejected) filter.status = SampleStatus::Active;
    const std::vector<Sample> samples = db.samples(filter);
    ExportResult result;
    result.csv = dir / "samples.csv";
    // The table goes last and whole: an export cut short has images but no samples.csv to import.
    std::ostringstream out;
    out << "path,label,group,id,status,source\n";
    for (const Sample& s : samples) {
        const std::string name = "images/" + std::to_string(s.id) + ".png";
        writeImageFileAtomic(dir / name, db.image(s.id));
        out << csvField(name) << ',' << csvField(s.label) << ',' << handpose::groupName(s.group) << ',' << s.id << ','
            << statusName(s.status) << ',' << csvField(s.source.describe()) << '\n';
        ++result.count;
        if (progress) progress(result.count, static_cast<int>(samples.size()));
    }
    writeFileAtomic(result.csv, out.str());
    return result;
}

}  // namespace grasp::db
