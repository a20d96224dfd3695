#include "core/assets.h"

#include <cstdlib>

namespace grasp {

std::filesystem::path assetsDir(const char* kind) {
    if (const char* env = std::getenv("GRASP_ASSETS"); env && *env) return std::filesystem::path(env) / kind;
    return std::filesystem::path(GRASP_SOURCE_ASSETS_DIR) / kind;
}

}  // namespace grasp
