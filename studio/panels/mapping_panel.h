#pragma once

#include "app/grasp_session.h"
#include "app/observation_session.h"
#include "panels/panel.h"

namespace grasp::studio {

/// The mapped grasp (paper IV.A): the human and robot types, the width, the approach and target
/// frames, C1 and C2, and the line fit's figures. The operator overrides the type (buttons, or keys
/// 1-9 while the panel has focus), nudges the target in millimetre steps along its own axes and
/// switches paper / oriented mode; every change is an undoable edit (Ctrl+Z, Ctrl+Y).
class MappingPanel : public Panel {
public:
    std::string id() const override { return "mapping"; }
    std::string title() const override { return "Mapping"; }
    MappingPanel(GraspSession& grasp, const ObservationSession& observation)
        : grasp_(grasp), observation_(observation) {}
    void drawContents() override;

private:
    GraspSession& grasp_;
    const ObservationSession& observation_;
    int step_mm_ = 5;  ///< the nudge step
};

}  // namespace grasp::studio
