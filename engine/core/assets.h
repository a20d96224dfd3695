// Where the studio's assets are: $GRASP_ASSETS when set (an installed or moved tree), else the
// source tree's assets/ folder.
#pragma once

#include <filesystem>

namespace grasp {

/// $GRASP_ASSETS/`kind`, else the source tree's assets/`kind` ("objects", "robots", ...).
std::filesystem::path assetsDir(const char* kind);

/// assetsDir("objects"): object meshes, markers and grasp regions.
inline std::filesystem::path objectAssetsDir() { return assetsDir("objects"); }

}  // namespace grasp
