#include "app/database_session.h"

#include <cstdlib>

#include "core/errors.h"
#include "db/import_export.h"

namespace grasp::studio {
namespace {

std::string who() {
    for (const char* var : {"GRASP_USER", "USER", "LOGNAME"})
        if (const char* v = std::getenv(var); v && *v) return v;
    return "studio";
}

}  // namespace

DatabaseSession::DatabaseSession(LogBuffer& log) : log_(log) {}
DatabaseSession::~DatabaseSession() = default;  // the task's destructor cancels it and waits

void DatabaseSession::open(const std::filesystem::path& path) {
    evaluating_.reset();
    database_.emplace(db::Database::open(path));
    evaluation_.reset();
    ++revision_;
    ++evaluation_revision_;
    log_.info("opened hand-pose database " + path.filename().string() + " (" +
              std::to_string(database_->samples({}).size()) + " samples)");
}

void DatabaseSession::relabel(std::int64_t id, const std::string& label) {
    if (!database_) return;
    const db::LabelChange change = database_->relabel(id, label, who());
    ++revision_;
    if (change.history_id) log_.info("sample " + std::to_string(id) + ": label " + change.old_label + " -> " + label);
}

void DatabaseSession::setStatus(std::int64_t id, db::SampleStatus status) {
    if (!database_) return;
    database_->setStatus(id, status);
    ++revision_;
    log_.info("sample " + std::to_string(id) + (status == db::SampleStatus::Rejected ? " rejected" : " restored"));
}

void DatabaseSession::undo() {
    if (!database_) return;
    if (const auto change = database_->undo()) {
        ++revision_;
        log_.info("undo: sample " + std::to_string(change->sample_id) + " back to " + change->old_label);
    } else {
        log_.warning("nothing to undo");
    }
}

void DatabaseSession::redo() {
    if (!database_) return;
    if (const auto change = database_->redo()) {
        ++revision_;
        log_.info("redo: sample " + std::to_string(change->sample_id) + " to " + change->new_label);
    } else {
        log_.warning("nothing to redo");
    }
}

std::int64_t DatabaseSession::add(const db::NewSample& sample) {
    if (!database_) throw InputError("no hand-pose database is open");
    const auto ids = database_->addSamples({sample}, db::defaultFeatureSets());
    ++revision_;
    return ids.front();
}

void DatabaseSession::startEvaluation(const db::EvalOptions& options) {
    if (!database_) {
        log_.warning("open a hand-pose database to evaluate it");
        return;
    }
    if (evaluating_) {
        log_.warning("an evaluation is running already");
        return;
    }
    // The examples are read here, on the thread that owns the database; the folds run on their own.
    auto examples = database_->examples(options.recogniser.features);
    evaluating_ = std::make_unique<BackgroundTask<db::EvalReport>>(
        "evaluation",
        [examples = std::move(examples), options](const BackgroundTask<db::EvalReport>::Progress& progress) {
            return db::evaluateExamples(examples, options, progress);
        });
}

std::pair<int, int> DatabaseSession::evaluationProgress() const {
    return evaluating_ ? evaluating_->progress() : std::pair<int, int>{0, 0};
}

void DatabaseSession::cancelEvaluation() {
    if (evaluating_) evaluating_->cancel();
}

bool DatabaseSession::pollEvaluation() {
    if (!evaluating_ || !evaluating_->done()) return false;
    const auto task = std::move(evaluating_);
    try {
        db::EvalReport report = task->take();
        if (task->cancelled()) {
            log_.warning("evaluation cancelled");
            return false;
        }
        evaluation_ = std::move(report);
        ++evaluation_revision_;
        return true;
    } catch (const InputError& e) {
        log_.error(std::string("evaluation failed: ") + e.what());
        return false;
    }
}

void DatabaseSession::waitForEvaluation() {
    if (evaluating_) evaluating_->wait();
    pollEvaluation();
}

void DatabaseSession::evaluate(const db::EvalOptions& options) {
    startEvaluation(options);
    waitForEvaluation();
}

}  // namespace grasp::studio
