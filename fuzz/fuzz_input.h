// What every harness shares: the fuzzer's bytes as a file in a folder of this process's own (the
// readers take paths, as the studio gives them), and the one rule the harnesses check beyond
// memory safety: bad input ends in InputError, never in another exception, a crash or a hang.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "core/errors.h"

namespace grasp::fuzz {

/// This process's scratch folder (removed at exit by tools/fuzz.sh's temp root).
inline const std::filesystem::path& scratchFolder() {
    static const std::filesystem::path dir = [] {
        const char* root = std::getenv("GRASP_FUZZ_TMP");
        std::filesystem::path d = std::filesystem::path(root ? root : "/tmp") /
                                  ("grasp-fuzz-" + std::to_string(getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}

/// Writes `size` bytes to `relative` inside the scratch folder and returns its path.
inline std::filesystem::path writeInput(const std::string& relative, const std::uint8_t* data, std::size_t size) {
    const std::filesystem::path path = scratchFolder() / relative;
    std::filesystem::create_directories(path.parent_path());
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    return path;
}

/// Runs `read`; an InputError is the answer bad input should get. Anything else escapes to
/// libFuzzer, which reports it as a crash.
template <class Read>
void expectCleanAnswer(Read read) {
    try {
        read();
    } catch (const InputError&) {
    }
}

}  // namespace grasp::fuzz
