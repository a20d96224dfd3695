#include "db/evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include <opencv2/imgproc.hpp>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/image_file.h"
#include "db/csv.h"
#include "db/import_export.h"

namespace grasp::db {

namespace fs = std::filesystem;
using handpose::Example;
using handpose::Recognition;

namespace {

std::optional<long long> asInteger(const std::string& s) {
    if (s.empty() || s.size() > 18) return std::nullopt;
    std::size_t i = s[0] == '-' ? 1 : 0;
    if (i == s.size()) return std::nullopt;
    for (std::size_t j = i; j < s.size(); ++j)
        if (s[j] < '0' || s[j] > '9') return std::nullopt;
    return std::stoll(s);
}

std::string fixed3(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3f", v);
    return buf;
}

std::string fixed6(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

void findSuspectsAndDuplicates(const std::vector<Example>& examples, const EvalOptions& options, EvalReport& report) {
    if (examples.size() < 2) return;
    const handpose::Recogniser recogniser(options.recogniser, examples);
    const int k = std::max(options.suspect_k, 1);
    std::vector<std::vector<handpose::Neighbour>> nbs(examples.size());
    std::vector<double> nearest;
    for (std::size_t i = 0; i < examples.size(); ++i) {
        nbs[i] = recogniser.neighbours(examples[i].features, examples[i].group, k, examples[i].id);
        if (!nbs[i].empty()) nearest.push_back(nbs[i].front().distance);
    }
    if (nearest.empty()) return;
    std::nth_element(nearest.begin(), nearest.begin() + static_cast<std::ptrdiff_t>(nearest.size() / 2), nearest.end());
    report.median_nn_distance = nearest[nearest.size() / 2];
    const double dup_limit = options.duplicate_ratio * report.median_nn_distance;

    std::set<std::pair<std::int64_t, std::int64_t>> seen;
    std::map<std::int64_t, std::string> label_of;
    for (const auto& e : examples) label_of[e.id] = e.label;
    for (std::size_t i = 0; i < examples.size(); ++i) {
        const Example& e = examples[i];
        std::map<std::string, int> count;
        for (const auto& nb : nbs[i]) ++count[nb.label];
        Suspect s;
        for (const auto& nb : nbs[i]) {  // nearest first: ties go to the nearer label
            if (nb.label != e.label && count[nb.label] > s.agree) {
                s.agree = count[nb.label];
                s.suggested = nb.label;
            }
        }
        if (s.agree >= options.suspect_min_agree && static_cast<int>(nbs[i].size()) >= options.suspect_min_agree) {
            s.id = e.id;
            s.label = e.label;
            s.neighbours = nbs[i];
            report.suspects.push_back(s);
        }
        for (const auto& nb : nbs[i]) {
            if (nb.distance > dup_limit && nb.distance > 0.0) break;
            const auto key = std::minmax(e.id, nb.id);
            if (!seen.insert(key).second) continue;
            report.duplicates.push_back(
                {key.first, key.second, label_of[key.first], label_of[key.second], nb.distance});
        }
    }
    std::stable_sort(report.suspects.begin(), report.suspects.end(), [](const Suspect& a, const Suspect& b) {
        if (a.agree != b.agree) return a.agree > b.agree;
        return a.neighbours.front().distance < b.neighbours.front().distance;
    });
    std::stable_sort(report.duplicates.begin(), report.duplicates.end(),
                     [](const DuplicatePair& a, const DuplicatePair& b) { return a.distance < b.distance; });
}

void tally(EvalReport& report) {
    std::set<std::string, decltype(&naturalLess)> labels(&naturalLess);
    for (const auto& p : report.predictions) {
        labels.insert(p.truth);
        if (p.recognition) labels.insert(p.recognition->label);
    }
    report.labels.assign(labels.begin(), labels.end());
    std::map<std::string, std::size_t> index;
    for (std::size_t i = 0; i < report.labels.size(); ++i) index[report.labels[i]] = i;
    report.confusion.assign(report.labels.size(), std::vector<int>(report.labels.size() + 1, 0));
    for (const auto& p : report.predictions) {
        const std::size_t t = index[p.truth];
        ++report.total;
        if (!p.recognition) {
            ++report.no_result;
            ++report.confusion[t].back();
            continue;
        }
        ++report.confusion[t][index[p.recognition->label]];
        if (p.recognition->label == p.truth) ++report.correct;
    }
}

void writeText(const fs::path& path, const std::string& text) { writeFileAtomic(path, text); }

// One prediction per example, its query named "sample ID" and `suffix`.
void addSamplePredictions(const std::vector<Example>& examples, const std::vector<std::optional<Recognition>>& results,
                          const std::string& suffix, EvalReport& report) {
    for (std::size_t i = 0; i < examples.size(); ++i) {
        EvalPrediction p;
        p.query = "sample " + std::to_string(examples[i].id) + suffix;
        p.sample_id = examples[i].id;
        p.truth = examples[i].label;
        p.recognition = results[i];
        report.predictions.push_back(std::move(p));
    }
}

// Each label's examples (in id order) cut into `blocks` consecutive runs: the fold of each example.
std::vector<int> blockFolds(const std::vector<Example>& examples, int blocks) {
    std::vector<int> fold(examples.size());
    std::map<std::string, int> size, seen;
    for (const auto& e : examples) ++size[e.label];
    for (std::size_t i = 0; i < examples.size(); ++i) {
        const int rank = seen[examples[i].label]++;
        fold[i] = rank * blocks / size[examples[i].label];
    }
    return fold;
}

}  // namespace

bool naturalLess(const std::string& a, const std::string& b) {
    const auto ia = asInteger(a), ib = asInteger(b);
    if (ia && ib) return *ia != *ib ? *ia < *ib : a < b;
    if (ia != ib && (ia || ib)) return static_cast<bool>(ia);  // numbers first
    return a < b;
}

EvalReport evaluate(Database& db, const EvalOptions& options, const ProgressFn& progress) {
    std::vector<Example> examples = db.examples(options.recogniser.features);
    if (!options.perturb) return evaluateExamples(examples, options, progress);
    std::vector<cv::Mat> images;
    images.reserve(examples.size());
    for (const Example& e : examples) images.push_back(db.image(e.id));
    return evaluateDamaged(examples, images, options, progress);
}

EvalReport evaluateDamaged(const std::vector<Example>& examples, const std::vector<cv::Mat>& images,
                           const EvalOptions& options, const ProgressFn& progress) {
    if (images.size() != examples.size()) throw std::logic_error("evaluateDamaged: one image per example");
    EvalReport report;
    report.method = options.recogniser.describe();
    const int blocks = std::max(options.blocks, 2);
    report.mode = "blocks(" + std::to_string(blocks) + ") damaged (seed " + std::to_string(options.perturb_seed) + ")";
    const std::vector<int> fold = blockFolds(examples, blocks);
    std::vector<std::optional<Recognition>> results(examples.size());
    for (int f = 0; f < blocks; ++f) {
        std::vector<Example> fitted;
        for (std::size_t i = 0; i < examples.size(); ++i)
            if (fold[i] != f) fitted.push_back(examples[i]);
        const handpose::Recogniser recogniser(options.recogniser, std::move(fitted));
        for (std::size_t i = 0; i < examples.size(); ++i) {
            if (fold[i] != f) continue;
            const std::uint64_t seed = options.perturb_seed * 0x9E3779B97F4A7C15ull +
                                       static_cast<std::uint64_t>(examples[i].id);
            const cv::Mat damaged = handpose::damageSilhouette(images[i], seed, options.damage);
            results[i] = recogniser.recognise(options.recogniser.features.compute(damaged), examples[i].group);
        }
        if (progress) progress(f + 1, blocks);
    }
    addSamplePredictions(examples, results, " damaged", report);
    tally(report);
    findSuspectsAndDuplicates(examples, options, report);
    return report;
}

EvalReport evaluateExamples(const std::vector<Example>& examples, const EvalOptions& options,
                            const ProgressFn& progress) {
    EvalReport report;
    report.method = options.recogniser.describe();

    if (options.mode == EvalOptions::Mode::Queries) {
        report.mode = "queries " + options.queries_csv.string();
        const std::vector<LabelledImage> queries = readImageCsv(options.queries_csv);
        const handpose::Recogniser recogniser(options.recogniser, examples);
        int done = 0;
        for (const auto& q : queries) {
            EvalPrediction p;
            p.query = q.where;
            p.truth = q.label;
            p.recognition = recogniser.recognise(options.recogniser.features.compute(q.binary), q.group);
            report.predictions.push_back(std::move(p));
            if (progress) progress(++done, static_cast<int>(queries.size()));
        }
    } else {
        std::vector<int> fold(examples.size());
        if (options.mode == EvalOptions::Mode::LeaveOneOut) {
            report.mode = "leave-one-out";
            for (std::size_t i = 0; i < fold.size(); ++i) fold[i] = static_cast<int>(i);
        } else {
            const int blocks = std::max(options.blocks, 2);
            report.mode = "blocks(" + std::to_string(blocks) + ")";
            fold = blockFolds(examples, blocks);
        }
        addSamplePredictions(examples, handpose::crossValidate(options.recogniser, examples, fold, progress), "",
                             report);
    }
    tally(report);
    findSuspectsAndDuplicates(examples, options, report);
    return report;
}

cv::Mat drawConfusionMatrix(const EvalReport& report) {
    const int n = static_cast<int>(report.labels.size());
    const bool none_column = report.no_result > 0;
    const int cols = n + (none_column ? 1 : 0);
    const int font = cv::FONT_HERSHEY_SIMPLEX;
    const double label_scale = 0.5, count_scale = 0.45;
    int baseline = 0;
    int label_w = cv::getTextSize("true", font, label_scale, 1, &baseline).width;
    std::vector<std::string> col_labels = report.labels;
    if (none_column) col_labels.push_back("(none)");
    for (const auto& l : col_labels)
        label_w = std::max(label_w, cv::getTextSize(l, font, label_scale, 1, &baseline).width);
    label_w = std::min(label_w, 220) + 12;
    const int cell = 44, title_h = 52, caption_h = 22;
    const int left = label_w, top = title_h + caption_h + label_w;
    const int width = std::max(left + cols * cell + 10, 380), height = top + std::max(n, 1) * cell + 10;
    cv::Mat img(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
    const cv::Scalar black(0, 0, 0), grey(120, 120, 120);

    const std::string title = "accuracy " + fixed3(report.accuracy()) + " (" + std::to_string(report.correct) + "/" +
                              std::to_string(report.total) + "), " + report.mode;
    cv::putText(img, title, {8, 22}, font, 0.5, black, 1, cv::LINE_AA);
    cv::putText(img, report.method, {8, 42}, font, 0.42, grey, 1, cv::LINE_AA);
    cv::putText(img, "predicted ->", {left, title_h + 16}, font, 0.45, grey, 1, cv::LINE_AA);
    cv::putText(img, "true", {8, top - 8}, font, 0.45, grey, 1, cv::LINE_AA);

    // Column labels, written bottom-up: render horizontally, then rotate 90 degrees.
    for (int c = 0; c < cols; ++c) {
        cv::Mat strip(cell, label_w, CV_8UC3, cv::Scalar(255, 255, 255));
        cv::putText(strip, col_labels[static_cast<std::size_t>(c)], {6, cell / 2 + 5}, font, label_scale, black, 1,
                    cv::LINE_AA);
        cv::Mat rotated;
        cv::rotate(strip, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
        rotated.copyTo(img(cv::Rect(left + c * cell, title_h + caption_h, cell, label_w)));
    }
    for (int r = 0; r < n; ++r) {
        const auto& row = report.confusion[static_cast<std::size_t>(r)];
        int row_total = 0;
        for (const int v : row) row_total += v;
        cv::putText(img, report.labels[static_cast<std::size_t>(r)], {6, top + r * cell + cell / 2 + 5}, font,
                    label_scale, black, 1, cv::LINE_AA);
        for (int c = 0; c < cols; ++c) {
            const int count = c < n ? row[static_cast<std::size_t>(c)] : row.back();
            const double f = row_total > 0 ? static_cast<double>(count) / row_total : 0.0;
            // White to a dark blue (BGR), by the cell's share of its row; the diagonal in green.
            const cv::Scalar full = c == r ? cv::Scalar(40, 120, 20) : cv::Scalar(150, 50, 10);
            const cv::Scalar colour(255 - f * (255 - full[0]), 255 - f * (255 - full[1]), 255 - f * (255 - full[2]));
            const cv::Rect box(left + c * cell, top + r * cell, cell, cell);
            cv::rectangle(img, box, colour, cv::FILLED);
            cv::rectangle(img, box, cv::Scalar(200, 200, 200), 1);
            if (count == 0) continue;
            const std::string text = std::to_string(count);
            const cv::Size size = cv::getTextSize(text, font, count_scale, 1, &baseline);
            cv::putText(img, text, {box.x + (cell - size.width) / 2, box.y + (cell + size.height) / 2}, font,
                        count_scale, f > 0.5 ? cv::Scalar(255, 255, 255) : black, 1, cv::LINE_AA);
        }
    }
    return img;
}

std::vector<fs::path> writeEvalReport(const EvalReport& report, const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw InputError(dir.string() + ": cannot create the folder (" + ec.message() + ")");
    std::vector<fs::path> written;
    const bool none_column = report.no_result > 0;

    std::string text = "truth\\predicted";
    for (const auto& l : report.labels) text += "," + csvField(l);
    if (none_column) text += ",(none)";
    text += "\n";
    for (std::size_t r = 0; r < report.labels.size(); ++r) {
        text += csvField(report.labels[r]);
        const auto& row = report.confusion[r];
        for (std::size_t c = 0; c + 1 < row.size(); ++c) text += "," + std::to_string(row[c]);
        if (none_column) text += "," + std::to_string(row.back());
        text += "\n";
    }
    written.push_back(dir / "confusion.csv");
    writeText(written.back(), text);

    written.push_back(dir / "confusion.png");
    writeImageFileAtomic(written.back(), drawConfusionMatrix(report));

    text = "label,support,predicted,correct,precision,recall,f1\n";
    for (std::size_t i = 0; i < report.labels.size(); ++i) {
        int support = 0, predicted = 0;
        for (std::size_t c = 0; c < report.confusion[i].size(); ++c) support += report.confusion[i][c];
        for (std::size_t r = 0; r < report.labels.size(); ++r) predicted += report.confusion[r][i];
        const int correct = report.confusion[i][i];
        const double precision = predicted > 0 ? static_cast<double>(correct) / predicted : 0.0;
        const double recall = support > 0 ? static_cast<double>(correct) / support : 0.0;
        const double f1 = precision + recall > 0 ? 2 * precision * recall / (precision + recall) : 0.0;
        text += csvField(report.labels[i]) + "," + std::to_string(support) + "," + std::to_string(predicted) + "," +
                std::to_string(correct) + "," + fixed3(precision) + "," + fixed3(recall) + "," + fixed3(f1) + "\n";
    }
    written.push_back(dir / "per_class.csv");
    writeText(written.back(), text);

    text = "query,truth,predicted,votes,neighbour_id,distance\n";
    for (const auto& p : report.predictions) {
        text += csvField(p.query) + "," + csvField(p.truth) + ",";
        if (p.recognition) {
            const auto& nb = p.recognition->neighbours.front();
            text += csvField(p.recognition->label) + "," + std::to_string(p.recognition->votes) + "," +
                    std::to_string(nb.id) + "," + fixed6(nb.distance) + "\n";
        } else {
            text += ",0,,\n";
        }
    }
    written.push_back(dir / "predictions.csv");
    writeText(written.back(), text);

    text = "id,label,suggested,agree,of,neighbour_ids,neighbour_labels,nearest_distance\n";
    for (const auto& s : report.suspects) {
        std::string ids, labels;
        for (std::size_t i = 0; i < s.neighbours.size(); ++i) {
            ids += (i ? " " : "") + std::to_string(s.neighbours[i].id);
            labels += (i ? " " : "") + s.neighbours[i].label;
        }
        text += std::to_string(s.id) + "," + csvField(s.label) + "," + csvField(s.suggested) + "," +
                std::to_string(s.agree) + "," + std::to_string(s.neighbours.size()) + "," + ids + "," +
                csvField(labels) + "," + fixed6(s.neighbours.front().distance) + "\n";
    }
    written.push_back(dir / "mislabelled.csv");
    writeText(written.back(), text);

    text = "id_a,id_b,label_a,label_b,same_label,distance,median_nn_distance\n";
    for (const auto& d : report.duplicates) {
        text += std::to_string(d.a) + "," + std::to_string(d.b) + "," + csvField(d.label_a) + "," +
                csvField(d.label_b) + "," + (d.label_a == d.label_b ? "yes" : "no") + "," + fixed6(d.distance) + "," +
                fixed6(report.median_nn_distance) + "\n";
    }
    written.push_back(dir / "duplicates.csv");
    writeText(written.back(), text);
    return written;
}

}  // namespace grasp::db
