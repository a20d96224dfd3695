// observation.json, grasp.json and plan.json as the mapping, plan and dispatch commands read them:
// the JSON parsed as readJsonFile does, then each reader on the document. GRASP_FUZZ_READER picks
// the reader at build time, so each is its own harness with its own corpus.
#include <nlohmann/json.hpp>

#include "core/json_fields.h"
#include "fuzz_input.h"
#include "grasp/mapping.h"
#include "robot/plan.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = grasp::fuzz::writeInput(GRASP_FUZZ_FILE, data, size);
    grasp::fuzz::expectCleanAnswer([&] {
        const nlohmann::json doc = grasp::readJsonFile(path);
#if GRASP_FUZZ_READER == 1
        (void)grasp::grasping::mappingInputFromObservation(doc, path.string());
#elif GRASP_FUZZ_READER == 2
        (void)grasp::grasping::graspFromJson(doc, path.string());
#else
        (void)grasp::robot::planFromJson(doc, path.string());
#endif
    });
    return 0;
}
