#pragma once

#include <cstdint>
#include <string>

#include "app/database_session.h"
#include "app/observation_session.h"
#include "app/playback_session.h"
#include "panels/panel.h"
#include "render/texture.h"

namespace grasp::studio {

/// The observation of the open recording: run it (with an automatic or chosen reference frame, and
/// the distance rule's or the operator's approach end), its stages and contact candidates, a plot
/// of the hand-object distance per frame against the threshold (with the truth's for a synthetic
/// recording; a click goes to that frame), and the ROI strip: the colour ROI, its binary hand
/// image and the nearest database samples with their distances; one click adds the ROI to the
/// database.
class ObservationPanel : public Panel {
public:
    std::string id() const override { return "observation"; }
    std::string title() const override { return "Observation"; }
    ObservationPanel(ObservationSession& observation, PlaybackSession& playback, DatabaseSession& database)
        : observation_(observation), playback_(playback), database_(database) {}
    void drawContents() override;

private:
    ObservationSession& observation_;
    PlaybackSession& playback_;
    DatabaseSession& database_;
    std::string shown_key_;  ///< recording, frame, ROI, database revision and neighbours the textures show
    render::Texture2D roi_color_, roi_binary_;
    std::vector<render::Texture2D> neighbours_;
    int reference_frame_ = -1;
    int approach_end_ = -1;   ///< the operator's approach end, -1: the distance rule's
    std::string chosen_for_;  ///< the recording the two frames above were chosen for
    int add_label_ = 1;
};

}  // namespace grasp::studio
