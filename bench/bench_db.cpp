// The hand-pose database's figures: exact nearest-neighbour queries as the database grows (1k to 1M
// entries) and importing 10k images into a fresh database. BENCHMARK_MAIN lives in grasp_bench.cpp.
//
// NN data: rows are real HLAC-25 vectors of the stes-gestures silhouettes (when ../shared/data is
// there; otherwise ellipse silhouettes), each scaled by a random factor in [0.8, 1.2] and jittered
// by 3 % noise, so that a 1M-entry database looks like many takes of a few hundred hand shapes.
// Queries are other real vectors, jittered the same way. The "isotropic" variants use Gaussian noise
// rows, the worst case for the pruning, as a bound.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "db/csv.h"
#include "db/database.h"
#include "db/import_export.h"
#include "handpose/feature_set.h"
#include "handpose/hlac.h"
#include "handpose/nn_index.h"

namespace fs = std::filesystem;
using namespace grasp;

namespace {

fs::path sharedData() {
    if (const char* env = std::getenv("GRASP_SHARED_DATA"); env != nullptr && *env != '\0') return env;
#ifdef GRASP_SHARED_DATA_DIR
    return GRASP_SHARED_DATA_DIR;
#else
    return {};
#endif
}

// Binary images to draw rows and queries from: the real silhouettes, or synthetic ones.
struct ImagePool {
    std::vector<fs::path> files;  // on disk, for the import benchmark
    std::vector<std::vector<float>> hlac25;

    static ImagePool& get() {
        static ImagePool pool;
        return pool;
    }

private:
    ImagePool() {
        const fs::path stes = sharedData() / "stes-gestures";
        if (fs::exists(stes / "labels.csv")) {
            const db::CsvTable labels = db::readCsv(stes / "labels.csv");
            const auto col = labels.column("pgm_file");
            for (const auto& row : labels.rows) files.push_back(stes / row.fields.at(*col));
        } else {
            dir_ = fs::temp_directory_path() / ("grasp-bench-images-" + std::to_string(std::random_device{}()));
            fs::create_directories(dir_);
            std::mt19937 rng(1);
            for (int i = 0; i < 700; ++i) {
                cv::Mat img = cv::Mat::zeros(64, 64, CV_8UC1);
                cv::ellipse(img, {32, 30}, {8 + static_cast<int>(rng() % 14), 10 + static_cast<int>(rng() % 16)},
                            static_cast<double>(rng() % 180), 0, 360, cv::Scalar(255), cv::FILLED);
                files.push_back(dir_ / (std::to_string(i) + ".png"));
                cv::imwrite(files.back().string(), img);
            }
        }
        const handpose::FeatureSet set;  // HLAC-25, r = 1, valid
        for (const auto& f : files) hlac25.push_back(set.compute(handpose::loadBinaryImage(f.string())));
    }
    ~ImagePool() {
        std::error_code ec;
        if (!dir_.empty()) fs::remove_all(dir_, ec);
    }
    fs::path dir_;
};

std::vector<float> jittered(const std::vector<float>& v, std::mt19937& rng) {
    std::uniform_real_distribution<float> scale(0.8f, 1.2f);
    std::normal_distribution<float> noise(0.0f, 0.03f);
    const float s = scale(rng);
    std::vector<float> out(v.size());
    for (std::size_t j = 0; j < v.size(); ++j) out[j] = v[j] * s * (1.0f + noise(rng));
    return out;
}

// Built once per size and kind, kept for the process (1M x 25 floats = 100 MB).
const handpose::NnIndex& indexOf(std::int64_t n, bool isotropic) {
    static std::map<std::pair<std::int64_t, bool>, std::unique_ptr<handpose::NnIndex>> cache;
    auto& slot = cache[{n, isotropic}];
    if (!slot) {
        const auto& pool = ImagePool::get().hlac25;
        std::mt19937 rng(static_cast<unsigned>(n));
        std::normal_distribution<float> gauss(0.0f, 1.0f);
        slot = std::make_unique<handpose::NnIndex>(handpose::kHlac25Size);
        slot->reserve(static_cast<std::size_t>(n));
        std::vector<float> row(handpose::kHlac25Size);
        for (std::int64_t i = 0; i < n; ++i) {
            if (isotropic) {
                for (float& x : row) x = gauss(rng);
            } else {
                row = jittered(pool[static_cast<std::size_t>(rng() % (pool.size() / 2))],
                               rng);  // first half of the pool
            }
            slot->add(i, row.data());
        }
        slot->build();
    }
    return *slot;
}

std::vector<std::vector<float>> queries(bool isotropic) {
    const auto& pool = ImagePool::get().hlac25;
    std::mt19937 rng(99);
    std::normal_distribution<float> gauss(0.0f, 1.0f);
    std::vector<std::vector<float>> out;
    for (int i = 0; i < 256; ++i) {
        if (isotropic) {
            std::vector<float> q(handpose::kHlac25Size);
            for (float& x : q) x = gauss(rng);
            out.push_back(q);
        } else {
            out.push_back(jittered(pool[pool.size() / 2 + rng() % (pool.size() / 2)], rng));  // unseen shapes
        }
    }
    return out;
}

void runQueries(benchmark::State& state, bool isotropic, bool brute_force) {
    const handpose::NnIndex& index = indexOf(state.range(0), isotropic);
    const auto qs = queries(isotropic);
    std::size_t i = 0, visited = 0, count = 0;
    for (auto _ : state) {
        const auto& q = qs[i++ % qs.size()];
        auto hits = brute_force ? index.searchBruteForce(q.data(), {}) : index.search(q.data(), {});
        benchmark::DoNotOptimize(hits.data());
        visited += brute_force ? index.size() : index.lastVisited();
        ++count;
    }
    state.counters["rows_visited"] = static_cast<double>(visited) /
                                     static_cast<double>(std::max<std::size_t>(count, 1));
}

void BM_NnQuery_Hlac25(benchmark::State& state) { runQueries(state, false, false); }
void BM_NnQuery_Hlac25_BruteForce(benchmark::State& state) { runQueries(state, false, true); }
void BM_NnQuery_Isotropic25(benchmark::State& state) { runQueries(state, true, false); }

BENCHMARK(BM_NnQuery_Hlac25)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NnQuery_Hlac25_BruteForce)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NnQuery_Isotropic25)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMicrosecond);

// `db import --csv` of 10k rows (the pool's images, repeated) into a new database: reading and
// checking the images, HLAC for the default feature sets, PNG encoding, one transaction.
void BM_DbImport10k(benchmark::State& state) {
    const auto& pool = ImagePool::get();
    const fs::path dir = fs::temp_directory_path() / ("grasp-bench-import-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir);
    {
        std::ofstream csv(dir / "import.csv");
        csv << "path,label\n";
        for (int i = 0; i < 10000; ++i)
            csv << pool.files[static_cast<std::size_t>(i) % pool.files.size()].string() << ",l" << i % 7 << "\n";
    }
    int run = 0;
    for (auto _ : state) {
        const fs::path db_path = dir / ("db" + std::to_string(run++) + ".sqlite");
        db::Database db = db::Database::create(db_path);
        const auto result = db::importCsv(db, dir / "import.csv");
        benchmark::DoNotOptimize(result.count);
    }
    state.SetItemsProcessed(state.iterations() * 10000);
    std::error_code ec;
    fs::remove_all(dir, ec);
}
BENCHMARK(BM_DbImport10k)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
