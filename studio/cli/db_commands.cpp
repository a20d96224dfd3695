// grasp-studio db ... : the hand-pose database (docs/database.md). Each subcommand is one engine call;
// errors are grasp::InputError (exit 1), "nothing to undo/redo" and "no sample to evaluate" exit 3.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "perception/observer.h"
#include "pipeline/recognise_pre_grasp.h"
#include "pipeline/seed_database.h"
#include "render/gl_context.h"
#include "core/errors.h"
#include "db/csv.h"
#include "db/database.h"
#include "db/evaluation.h"
#include "db/import_export.h"

namespace fs = std::filesystem;

namespace grasp::cli {
namespace {

using db::Database;

std::string defaultWho() {
    for (const char* var : {"GRASP_USER", "USER", "LOGNAME"}) {
        if (const char* v = std::getenv(var); v != nullptr && *v != '\0') return v;
    }
    return "unknown";
}

struct DbOptions {
    std::string db, csv, label, status, who, dir, queries, out, method = "paper";
    std::string widths, border, norm, group, prep;
    std::int64_t id = -1;
    bool include_rejected = false, loo = false, zscore = false, lda = false, all_groups = false, perturb = false;
    std::uint64_t perturb_seed = 1;
    int blocks = 0, k = 0;
    int per_type = 20, left_per_type = -1;
    std::int64_t seed = 1000;
    std::string recording;
};

int runImportRecording(const DbOptions& o) {
    Database db = Database::open(o.db);
    const rgbd::RecordingReader recording(o.recording, rgbd::FrameCaching::Keep);
    const perception::Observation obs = perception::observeRecording(recording, {}, progressLine("observing"));
    if (obs.status != perception::ObservationStatus::Ok) {
        message(obs.message);
        return 3;
    }
    const auto id = pipeline::importRecordingRoi(db, recording, obs, o.label);
    if (!id) {
        message(o.recording + ": too little skin in the hand's ROI; nothing imported");
        return 3;
    }
    const auto sample = db.sample(*id);
    std::printf("%s: sample %lld, label %s, group %s, from frame %d\n", o.db.c_str(), static_cast<long long>(*id),
                sample->label.c_str(), handpose::groupName(sample->group).c_str(), sample->source.frame);
    return 0;
}

int runSeed(const DbOptions& o) {
    Database db = Database::open(o.db);
    const auto context = render::createGlContext("egl");
    pipeline::SeedOptions options;
    options.per_type = o.per_type;
    options.left_per_type = o.left_per_type;
    options.seed = static_cast<std::uint64_t>(o.seed);
    const pipeline::SeedReport r = pipeline::seedDatabase(db, options, progressLine("rendering hands"));
    std::printf(
        "%s: added %d virtual Kinect hand(s), %d right and %d left per type asked, %d render(s) without "
        "enough skin skipped\n",
        o.db.c_str(), r.added, options.per_type, options.leftPerType(), r.skipped);
    return r.added > 0 ? 0 : 3;
}

int runInit(const DbOptions& o) {
    Database db = Database::create(o.db);
    std::printf("%s: new hand-pose database, schema version %d\n", o.db.c_str(), db.schemaVersion());
    return 0;
}

int runImport(const DbOptions& o) {
    Database db = Database::open(o.db);
    const db::ImportResult r = db::importCsv(db, o.csv, progressLine("reading"), progressLine("writing"));
    if (r.count == 0) {
        std::printf("%s: the CSV lists no images; nothing imported\n", o.csv.c_str());
        return 0;
    }
    std::printf("%s: imported %d sample(s), ids %lld..%lld\n", o.db.c_str(), r.count,
                static_cast<long long>(r.first_id), static_cast<long long>(r.last_id));
    return 0;
}

int runList(const DbOptions& o) {
    Database db = Database::open(o.db);
    db::SampleFilter filter;
    if (!o.label.empty()) filter.label = o.label;
    if (!o.status.empty()) filter.status = db::parseStatus(o.status);
    if (!o.group.empty()) filter.group = handpose::parseApproachGroup(o.group);
    std::printf("id,label,group,status,source,width,height,created_at,updated_at\n");
    for (const db::Sample& s : db.samples(filter)) {
        std::printf("%lld,%s,%s,%s,%s,%d,%d,%s,%s\n", static_cast<long long>(s.id), db::csvField(s.label).c_str(),
                    handpose::groupName(s.group).c_str(), db::statusName(s.status).c_str(),
                    db::csvField(s.source.describe()).c_str(), s.width, s.height, s.created_at.c_str(),
                    s.updated_at.c_str());
    }
    return 0;
}

int runLabel(const DbOptions& o) {
    Database db = Database::open(o.db);
    const db::LabelChange c = db.relabel(o.id, o.label, o.who.empty() ? defaultWho() : o.who);
    if (c.history_id == 0) {
        std::printf("sample %lld: already labelled '%s'\n", static_cast<long long>(o.id), o.label.c_str());
    } else {
        std::printf("sample %lld: '%s' -> '%s' (by %s)\n", static_cast<long long>(o.id), c.old_label.c_str(),
                    c.new_label.c_str(), c.who.c_str());
    }
    return 0;
}

int runStatus(const DbOptions& o, db::SampleStatus status) {
    Database db = Database::open(o.db);
    const bool changed = db.setStatus(o.id, status);
    std::printf("sample %lld: %s%s\n", static_cast<long long>(o.id), changed ? "" : "already ",
                db::statusName(status).c_str());
    return 0;
}

int runUndoRedo(const DbOptions& o, bool undo) {
    Database db = Database::open(o.db);
    const auto c = undo ? db.undo() : db.redo();
    if (!c) {
        message(o.db + ": nothing to " + (undo ? "undo" : "redo"));
        return 3;
    }
    std::printf("%s change %lld: sample %lld '%s' -> '%s'\n", undo ? "undid" : "redid",
                static_cast<long long>(c->history_id), static_cast<long long>(c->sample_id),
                (undo ? c->new_label : c->old_label).c_str(), (undo ? c->old_label : c->new_label).c_str());
    return 0;
}

int runHistory(const DbOptions& o) {
    Database db = Database::open(o.db);
    std::printf("change,sample_id,old_label,new_label,who,at,state\n");
    for (const auto& c : db.history(o.id >= 0 ? std::optional<std::int64_t>(o.id) : std::nullopt)) {
        std::printf("%lld,%lld,%s,%s,%s,%s,%s\n", static_cast<long long>(c.history_id),
                    static_cast<long long>(c.sample_id), db::csvField(c.old_label).c_str(),
                    db::csvField(c.new_label).c_str(), db::csvField(c.who).c_str(), c.at.c_str(), c.state.c_str());
    }
    return 0;
}

int runExport(const DbOptions& o) {
    Database db = Database::open(o.db);
    const db::ExportResult r = db::exportDatabase(db, o.dir, o.include_rejected, progressLine("exporting"));
    std::printf("%s: %d sample(s) exported; re-import with: grasp-studio db import NEW_DB --csv %s\n", o.dir.c_str(),
                r.count, r.csv.string().c_str());
    return 0;
}

int runCheck(const DbOptions& o) {
    Database db = Database::open(o.db);
    const std::string result = db.integrityCheck();
    std::printf("%s: schema version %d, integrity %s\n", o.db.c_str(), db.schemaVersion(), result.c_str());
    return result == "ok" ? 0 : 1;
}

// --method with the overrides given.
handpose::RecogniserOptions evalMethod(const DbOptions& o, const std::string& method) {
    handpose::RecogniserOptions r = method == "best" ? handpose::RecogniserOptions::best()
                                                     : handpose::RecogniserOptions::paper();
    if (!o.widths.empty()) r.features.widths = handpose::parseWidthList(o.widths);
    if (!o.border.empty()) r.features.border = handpose::parseBorder(o.border);
    if (!o.prep.empty()) r.features.prep = handpose::parsePrep(o.prep);
    if (o.norm == "raw") r.normalisation = handpose::HlacNormalisation::Raw;
    if (o.norm == "area") r.normalisation = handpose::HlacNormalisation::PerArea;
    if (o.norm == "l2") r.normalisation = handpose::HlacNormalisation::L2;
    if (o.zscore) r.standardise = true;
    if (o.lda) r.lda = true;
    if (o.k > 0) r.k = o.k;
    if (o.all_groups) r.restrict_to_group = false;
    return r;
}

// db eval --perturb: paper and best (and --method with overrides, where given) by leave-one-out, by
// blocks and by blocks with damaged queries, side by side; the report files are the last method's
// damaged evaluation.
int runPerturbedEval(const DbOptions& o) {
    Database db = Database::open(o.db);
    std::vector<std::pair<std::string, handpose::RecogniserOptions>> methods = {
        {"paper", handpose::RecogniserOptions::paper()}, {"best", handpose::RecogniserOptions::best()}};
    const handpose::RecogniserOptions chosen = evalMethod(o, o.method);
    if (chosen.describe() != methods[o.method == "best" ? 1 : 0].second.describe())
        methods.emplace_back(o.method + "+overrides", chosen);
    const int blocks = o.blocks > 0 ? o.blocks : 5;
    std::printf("%-16s %-44s %14s %10s %10s\n", "method", "features and classifier", "leave-one-out",
                ("blocks(" + std::to_string(blocks) + ")").c_str(), "damaged");
    db::EvalReport last;
    for (const auto& [name, recogniser] : methods) {
        db::EvalOptions e;
        e.recogniser = recogniser;
        e.blocks = blocks;
        e.perturb_seed = o.perturb_seed;
        double figure[3];
        for (int k = 0; k < 3; ++k) {
            e.mode = k == 0 ? db::EvalOptions::Mode::LeaveOneOut : db::EvalOptions::Mode::Blocks;
            e.perturb = k == 2;
            last = db::evaluate(db, e, progressLine("evaluating " + name));
            figure[k] = last.accuracy();
        }
        std::printf("%-16s %-44s %14.3f %10.3f %10.3f\n", name.c_str(), recogniser.describe().c_str(), figure[0],
                    figure[1], figure[2]);
    }
    if (last.total == 0) {
        message(o.db + ": no query to evaluate (the database has no active sample)");
        return 3;
    }
    const fs::path out = o.out.empty() ? fs::path(o.db).replace_extension(".eval") : fs::path(o.out);
    db::writeEvalReport(last, out);
    std::printf("queries: %d (%zu labels), damage seed %llu\nreport (%s, %s): %s\n", last.total, last.labels.size(),
                static_cast<unsigned long long>(o.perturb_seed), last.method.c_str(), last.mode.c_str(),
                out.string().c_str());
    return 0;
}

int runEval(const DbOptions& o) {
    if (o.perturb) return runPerturbedEval(o);
    db::EvalOptions e;
    e.recogniser = evalMethod(o, o.method);
    if (!o.queries.empty()) {
        e.mode = db::EvalOptions::Mode::Queries;
        e.queries_csv = o.queries;
    } else if (o.blocks > 0) {
        e.mode = db::EvalOptions::Mode::Blocks;
        e.blocks = o.blocks;
    }

    Database db = Database::open(o.db);
    const db::EvalReport report = db::evaluate(db, e, progressLine("evaluating"));
    if (report.total == 0) {
        message(o.db + ": no query to evaluate (the database has no active sample" +
                (e.mode == db::EvalOptions::Mode::Queries ? ", or the CSV no row)" : ")"));
        return 3;
    }
    const fs::path out = o.out.empty() ? fs::path(o.db).replace_extension(".eval") : fs::path(o.out);
    db::writeEvalReport(report, out);
    std::printf(
        "method: %s\nmode: %s\nqueries: %d (%zu labels)\naccuracy: %.3f\nno result: %d\n"
        "likely mislabelled: %zu\nnear-duplicate pairs: %zu\nreport: %s\n",
        report.method.c_str(), report.mode.c_str(), report.total, report.labels.size(), report.accuracy(),
        report.no_result, report.suspects.size(), report.duplicates.size(), out.string().c_str());
    return 0;
}

}  // namespace

CommandFamily addDbCommands(CLI::App& app) {
    auto o = std::make_shared<DbOptions>();
    auto* db = app.add_subcommand("db", "the hand-pose database (SQLite; docs/database.md)");
    db->require_subcommand(1);
    const auto addDb = [&](CLI::App* sub) { sub->add_option("DB", o->db, "database file")->required(); };

    auto* init = db->add_subcommand("init", "create a new, empty database file");
    addDb(init);

    auto* import = db->add_subcommand("import", "import labelled binary images listed in a CSV (one transaction)");
    addDb(import);
    auto* csv_option = import->add_option("--csv", o->csv,
                                          "CSV with columns path,label[,group]; paths relative to the CSV");
    auto* rec_option = import->add_option(
        "--recording", o->recording,
        "a demonstration: observe it and import its hand ROI (label from truth.json or --label)");
    import->add_option("--label", o->label, "with --recording: the label (default: truth.json's human type)");
    csv_option->excludes(rec_option);
    import->callback([csv_option, rec_option] {
        if (csv_option->count() + rec_option->count() != 1) throw CLI::ValidationError("import", "give --csv FILE or --recording REC");
});

auto* list = db->add_subcommand("list", "list samples as CSV");
addDb(list);
list->add_option("--label", o->label, "only this label");
list->add_option("--status", o->status, "only active or rejected")->check(CLI::IsMember({"active", "rejected"}));
list->add_option("--group", o->group, "only this approach group")->check(CLI::IsMember({"x", "y", "z", "none"}));

auto* label = db->add_subcommand("label", "change a sample's label (undoable)");
addDb(label);
label->add_option("ID", o->id, "sample id")->required();
label->add_option("LABEL", o->label, "new label")->required();
label->add_option("--who", o->who, "who made the change (default: $USER)");

auto* remove = db->add_subcommand("remove", "reject a sample (soft: kept, no longer used)");
addDb(remove);
remove->add_option("ID", o->id, "sample id")->required();
auto* restore = db->add_subcommand("restore", "make a rejected sample active again");
addDb(restore);
restore->add_option("ID", o->id, "sample id")->required();

auto* undo = db->add_subcommand("undo", "revert the latest label change");
addDb(undo);
auto* redo = db->add_subcommand("redo", "re-apply the most recently undone label change");
addDb(redo);
auto* history = db->add_subcommand("history", "list label changes as CSV");
addDb(history);
history->add_option("ID", o->id, "only this sample");

auto* exp = db->add_subcommand("export", "write the images and a CSV that re-imports");
addDb(exp);
exp->add_option("DIR", o->dir, "new or empty folder")->required();
exp->add_flag("--include-rejected", o->include_rejected, "also rejected samples");

auto* seed = db->add_subcommand("seed", "add hand ROIs rendered by the virtual Kinect, N per pre-grasp type 1-9");
addDb(seed);
seed->add_option("--per-type", o->per_type, "right-hand samples per type (default 20)")->check(CLI::Range(1, 100000));
seed->add_option("--left-per-type", o->left_per_type, "left-hand samples per type besides them (default: half as many)")
    ->check(CLI::Range(0, 100000));
seed->add_option("--seed", o->seed, "first demonstration seed (default 1000)");

auto* check = db->add_subcommand("check", "PRAGMA integrity_check and the schema version");
addDb(check);

auto* eval = db->add_subcommand("eval", "measure the recogniser: accuracy, confusion matrix, suspects");
addDb(eval);
auto* loo = eval->add_flag("--loo", o->loo, "leave-one-out over the active samples (default)");
auto* queries = eval->add_option("--queries", o->queries, "CSV of query images (path,label[,group])");
auto* blocks = eval->add_option("--blocks", o->blocks, "hold out N runs of consecutive samples per label in turn");
loo->excludes(queries)->excludes(blocks);
queries->excludes(blocks);
auto* perturb = eval->add_flag("--perturb", o->perturb,
                               "paper and best by leave-one-out, by blocks (default 5) and by blocks with each query "
                               "damaged as another capture session's segmentation is (holes, speckle, ragged edges, "
                               "rotation +-30 deg, scale +-15 %)");
perturb->excludes(queries)->excludes(loo);
eval->add_option("--perturb-seed", o->perturb_seed, "seeds the damage (default 1)")->needs(perturb);
eval->add_option("--method", o->method, "paper (HLAC-25 r=1 1-NN) or best (default paper)")
    ->check(CLI::IsMember({"paper", "best"}));
eval->add_option("--out", o->out, "report folder (default: DB with extension .eval)");
eval->add_option("--widths", o->widths, "override: displacement widths, e.g. 1,2,3");
eval->add_option("--border", o->border, "override: valid or pad")->check(CLI::IsMember({"valid", "pad"}));
eval->add_option("--prep", o->prep, "override: silhouette preparation none, clean, norm, both or scale")
    ->check(CLI::IsMember({"none", "clean", "norm", "both", "scale"}));
eval->add_option("--norm", o->norm, "override: raw, area or l2")->check(CLI::IsMember({"raw", "area", "l2"}));
eval->add_flag("--zscore", o->zscore, "override: standardise each dimension");
eval->add_flag("--lda", o->lda, "override: project onto the linear discriminants");
eval->add_option("--k", o->k, "override: neighbours that vote")->check(CLI::PositiveNumber);
eval->add_flag("--all-groups", o->all_groups, "override: ignore approach groups");

return {[=] { return db->parsed(); },
        [=]() -> int {
            if (init->parsed()) return runInit(*o);
            if (import->parsed()) return o->recording.empty() ? runImport(*o) : runImportRecording(*o);
            if (list->parsed()) return runList(*o);
            if (label->parsed()) return runLabel(*o);
            if (remove->parsed()) return runStatus(*o, db::SampleStatus::Rejected);
            if (restore->parsed()) return runStatus(*o, db::SampleStatus::Active);
            if (undo->parsed()) return runUndoRedo(*o, true);
            if (redo->parsed()) return runUndoRedo(*o, false);
            if (history->parsed()) return runHistory(*o);
            if (exp->parsed()) return runExport(*o);
            if (check->parsed()) return runCheck(*o);
            if (seed->parsed()) return runSeed(*o);
            if (eval->parsed()) return runEval(*o);
            return 2;
        }};
}  // namespace grasp::cli

}  // namespace grasp::cli
