// The open hand-pose database: label edits through its history (which undo and redo walk), adding
// samples, and the leave-one-out evaluation off the UI thread with progress and cancel.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <utility>

#include "app/background_task.h"
#include "app/log_buffer.h"
#include "db/database.h"
#include "db/evaluation.h"

namespace grasp::studio {

class DatabaseSession {
public:
    explicit DatabaseSession(LogBuffer& log);
    ~DatabaseSession();

    /// Opens the database file. Throws InputError when the file is not one of ours.
    void open(const std::filesystem::path& path);
    db::Database* database() { return database_ ? &*database_ : nullptr; }
    const db::Database* database() const { return database_ ? &*database_ : nullptr; }
    /// Changes whenever the samples or labels change, so views know when to reload.
    std::uint64_t revision() const { return revision_; }

    void relabel(std::int64_t id, const std::string& label);
    void setStatus(std::int64_t id, db::SampleStatus status);
    void undo();
    void redo();
    /// Adds one sample with the default feature sets; returns its id.
    std::int64_t add(const db::NewSample& sample);

    /// Starts a leave-one-out evaluation with `options` over the active samples as they are now (read
    /// here; the work runs on its own thread). pollEvaluation() takes the report.
    void startEvaluation(const db::EvalOptions& options);
    bool evaluating() const { return evaluating_ != nullptr; }
    std::pair<int, int> evaluationProgress() const;  ///< folds done, of all; {0, 0} when idle
    void cancelEvaluation();
    /// Takes a finished evaluation's report; the UI calls it every frame. Returns whether a new one came.
    bool pollEvaluation();
    /// Waits for a running evaluation, then polls.
    void waitForEvaluation();
    /// startEvaluation, then waits (headless scripts, tests).
    void evaluate(const db::EvalOptions& options);
    const std::optional<db::EvalReport>& evaluation() const { return evaluation_; }
    /// Changes whenever a new evaluation report lands.
    std::uint64_t evaluationRevision() const { return evaluation_revision_; }

private:
    LogBuffer& log_;
    std::optional<db::Database> database_;
    std::uint64_t revision_ = 0;
    std::unique_ptr<BackgroundTask<db::EvalReport>> evaluating_;
    std::optional<db::EvalReport> evaluation_;
    std::uint64_t evaluation_revision_ = 0;
};

}  // namespace grasp::studio
