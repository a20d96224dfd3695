// Replays files through the fuzz harnesses without libFuzzer, in the normal build and under the
// sanitizers: the seeds and every finding kept in tests/data/fuzz (ctest: fuzz_replay_NAME).
//   fuzz_replay NAME DIR...   (each file in each DIR is one input; a missing DIR is skipped)
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

using Entry = int (*)(const std::uint8_t*, std::size_t);
#define GRASP_HARNESS(name) extern "C" int fuzz_entry_##name(const std::uint8_t*, std::size_t);
#include "fuzz_harnesses.inc"
#undef GRASP_HARNESS

int main(int argc, char** argv) {
    const std::map<std::string, Entry> entries = {
#define GRASP_HARNESS(name) {#name, fuzz_entry_##name},
#include "fuzz_harnesses.inc"
#undef GRASP_HARNESS
    };
    if (argc < 2 || !entries.count(argv[1])) {
        std::fprintf(stderr, "usage: fuzz_replay NAME DIR...; NAME one of:");
        for (const auto& [name, entry] : entries) std::fprintf(stderr, " %s", name.c_str());
        std::fprintf(stderr, "\n");
        return 2;
    }
    const Entry entry = entries.at(argv[1]);
    int replayed = 0;
    for (int i = 2; i < argc; ++i) {
        if (!std::filesystem::is_directory(argv[i])) continue;
        for (const auto& file : std::filesystem::directory_iterator(argv[i])) {
            std::ifstream in(file.path(), std::ios::binary);
            const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                                  std::istreambuf_iterator<char>());
            std::printf("%s: %s (%zu bytes)\n", argv[1], file.path().c_str(), bytes.size());
            std::fflush(stdout);
            entry(bytes.data(), bytes.size());  // a crash or a stray exception ends the test here
            ++replayed;
        }
    }
    std::printf("%s: %d inputs answered cleanly\n", argv[1], replayed);
    return replayed > 0 ? 0 : 1;
}
