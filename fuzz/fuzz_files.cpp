// The file readers that take one file: recording.json (a recording folder's header), project.json,
// PCD clouds, the database's CSV import, PNG frames as our reader takes them, and calibration boards. GRASP_FUZZ_READER
// picks the reader at build time.
#include "core/image_file.h"
#include "db/csv.h"
#include "fuzz_input.h"
#include "perception/camera_calibration.h"
#include "perception/pcd_io.h"
#include "project/project.h"
#include "rgbd/recording.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const auto path = grasp::fuzz::writeInput(GRASP_FUZZ_FILE, data, size);
    grasp::fuzz::expectCleanAnswer([&] {
#if GRASP_FUZZ_READER == 1
        (void)grasp::rgbd::readRecordingInfo(path.parent_path());
#elif GRASP_FUZZ_READER == 2
        (void)grasp::project::Project::load(path);
#elif GRASP_FUZZ_READER == 3
        (void)grasp::perception::readPcd(path);
#elif GRASP_FUZZ_READER == 4
        (void)grasp::db::readCsv(path);
#elif GRASP_FUZZ_READER == 6
        (void)grasp::perception::loadCalibrationBoard(path);
#else
        (void)grasp::readImageFile(path);
#endif
    });
    return 0;
}
