#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "app/database_session.h"
#include "db/database.h"
#include "db/evaluation.h"
#include "handpose/recogniser.h"
#include "panels/panel.h"
#include "render/texture.h"

namespace grasp::studio {

/// Curating the hand-pose database: a thumbnail grid with filters (label, approach group, status,
/// source), selection, relabelling with the keys 1-9, reject (R) and restore, undo (Ctrl+Z) and redo
/// (Ctrl+Y), the selected sample's nearest neighbours, the confusion matrix of a leave-one-out
/// evaluation as a picture, and its likely-mislabelled samples one click away.
class DatabasePanel : public Panel {
public:
    std::string id() const override { return "database"; }
    std::string title() const override { return "Database"; }
    explicit DatabasePanel(DatabaseSession& database) : database_(database) {}
    void drawContents() override;

    /// The sample the keys act on, or -1.
    std::int64_t selected() const { return selected_; }

private:
    void reload(db::Database& database);
    void startEvaluation();
    void findNeighbours();
    void handleKeys();
    const render::Texture2D& thumbnail(db::Database& database, std::int64_t id);
    void drawGrid(db::Database& database);
    void drawDetails(db::Database& database);

    DatabaseSession& database_;
    // Filters: "" = any.
    std::string label_filter_, group_filter_, status_filter_ = "active";
    char source_filter_[96] = "";

    std::uint64_t loaded_revision_ = ~std::uint64_t{0};
    std::string loaded_filters_;
    std::vector<db::Sample> samples_;
    std::vector<handpose::Example> examples_;  ///< all active samples, for neighbours
    std::map<std::int64_t, render::Texture2D> thumbnails_;
    int thumbnails_loaded_this_frame_ = 0;

    std::int64_t selected_ = -1;
    std::int64_t neighbours_for_ = -1;
    std::vector<handpose::Neighbour> neighbours_;
    std::uint64_t shown_evaluation_ = 0;  ///< the evaluation report confusion_ shows
    render::Texture2D confusion_;
};

}  // namespace grasp::studio
