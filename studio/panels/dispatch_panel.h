#pragma once

#include <array>
#include <string>

#include "app/grasp_session.h"
#include "app/log_buffer.h"
#include "app/playback_session.h"
#include "panels/panel.h"

namespace grasp::studio {

/// Planning and dispatch (paper IV.B): the plan button (arm auto, left or right), the plan's checks
/// with their figures in green or red, what each arm's attempt found, HIRO's playback along the plan
/// (play, pause, scrub; separate from the recording's timeline), the targets (sim, file folder, ros;
/// anything but sim asks for confirmation in a modal), the log of what was sent, and the sweep of the
/// grasp over the table with its map (where HIRO can reproduce it).
class DispatchPanel : public Panel {
public:
    std::string id() const override { return "dispatch"; }
    std::string title() const override { return "Dispatch"; }
    DispatchPanel(GraspSession& grasp, const PlaybackSession& playback, LogBuffer& log)
        : grasp_(grasp), playback_(playback), log_(log) {}
    void drawContents() override;

private:
    void drawPlan();
    void drawSend();
    void drawReach();

    GraspSession& grasp_;
    const PlaybackSession& playback_;
    LogBuffer& log_;

    int arm_ = 0;                     ///< 0 auto, 1 left, 2 right
    std::array<char, 512> folder_{};  ///< file: target folder
    std::string folder_for_;          ///< the recording the folder was defaulted for
    std::string pending_target_;      ///< awaiting confirmation in the modal
};

}  // namespace grasp::studio
