// teach's report: report.json (the figures of every case) and report.html (a table of them and the
// pictures of each stage).
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/format.h"
#include "core/json_fields.h"
#include "pipeline/teach.h"

namespace fs = std::filesystem;

namespace grasp::pipeline {

int TeachReport::succeeded() const {
    int n = 0;
    for (const TeachCase& c : cases) n += c.stopped_at.empty() && c.sim_ok;
    return n;
}

nlohmann::json teachReportToJson(const TeachReport& report) {
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    nlohmann::json cases = nlohmann::json::array();
    for (const TeachCase& c : report.cases)
        cases.push_back({{"demonstration", c.demonstration},
                         {"scene", c.scene},
                         {"object", c.object},
                         {"stopped_at", c.stopped_at.empty() ? nlohmann::json() : nlohmann::json(c.stopped_at)},
                         {"reason", c.reason},
                         {"approach_end_frame", c.approach_end_frame},
                         {"approach_end_truth", c.approach_end_truth},
                         {"human_type", c.human_type},
                         {"human_type_truth", c.human_type_truth},
                         {"robot_type", c.robot_type},
                         {"direction_error_deg", num(c.direction_error_deg)},
                         {"target_error_m", num(c.target_error_m)},
                         {"width_error_m", num(c.width_error_m)},
                         {"arm", c.arm},
                         {"plan_duration_s", num(c.plan_duration_s)},
                         {"tilt_deg", c.tilt_deg},
                         {"plan_safe", c.plan_safe},
                         {"sim_ok", c.sim_ok},
                         {"sim_summary", c.sim_summary},
                         {"reach_held", c.reach_held >= 0 ? nlohmann::json(c.reach_held) : nlohmann::json()},
                         {"reach_poses", c.reach_poses},
                         {"notes", c.notes},
                         {"images", c.images},
                         {"files", c.files},
                         {"seconds", c.seconds}});
    return {{"format", "grasp-studio-teach-report"},
            {"version", 1},
            {"project", report.project},
            {"seconds", report.seconds},
            {"scenes", report.scenes},
            {"succeeded", report.succeeded()},
            {"cases", cases}};
}

void writeTeachReport(const TeachReport& report, const fs::path& out_dir) {
    writeJsonFileAtomic(out_dir / "report.json", teachReportToJson(report));
    auto esc = [](const std::string& s) {
        std::string o;
        for (char ch : s) o += ch == '<' ? "&lt;" : ch == '>' ? "&gt;" : ch == '&' ? "&amp;" : std::string(1, ch);
        return o;
    };
    std::ostringstream h;
    h << "<!doctype html><html><head><meta charset=\"utf-8\"><title>Grasp Studio: teach " << esc(report.project)
      << "</title><style>body{font-family:sans-serif;margin:1.5em}table{border-collapse:collapse}"
         "td,th{border:1px solid #bbb;padding:3px 6px;font-size:13px}th{background:#eee}.ok{background:#d8f5d0}"
         ".bad{background:#f8d4d0}img{width:320px;margin:2px}</style></head><body>\n";
    h << "<h1>Teach: " << esc(report.project) << "</h1>\n<p>" << report.succeeded() << " of " << report.cases.size()
      << " demonstrations taught and held in simulation, in " << formatFigure(report.seconds, "%.1f") << " s. Scenes: ";
    for (const auto& s : report.scenes) h << esc(s) << " ";
    h << "</p>\n<table><tr><th>demonstration</th><th>scene</th><th>approach end (truth)</th><th>type (truth)</th>"
         "<th>robot type</th><th>direction error</th><th>target error</th><th>width error</th><th>arm</th>"
         "<th>plan</th><th>result</th><th>reachable</th></tr>\n";
    for (const TeachCase& c : report.cases) {
        const bool ok = c.stopped_at.empty() && c.sim_ok;
        h << "<tr class=\"" << (ok ? "ok" : "bad") << "\"><td>" << esc(c.demonstration) << "</td><td>" << esc(c.scene)
          << "</td><td>" << c.approach_end_frame << " (" << c.approach_end_truth << ")</td><td>" << c.human_type << " ("
          << c.human_type_truth << ")</td><td>" << c.robot_type << "</td><td>"
          << formatFigure(c.direction_error_deg, "%.1f&deg;") << "</td><td>"
          << formatFigure(1000.0 * c.target_error_m, "%.1f mm") << "</td><td>"
          << formatFigure(1000.0 * c.width_error_m, "%.1f mm") << "</td><td>" << esc(c.arm) << "</td><td>"
          << formatFigure(c.plan_duration_s, "%.1f s")
          << (c.tilt_deg != 0.0 ? formatFigure(c.tilt_deg, ", tilt %.0f&deg;") : "") << "</td><td>"
          << (ok ? "held: " + esc(c.sim_summary) : esc(c.stopped_at) + ": " + esc(c.reason)) << "</td><td>"
          << (c.reach_held >= 0 ? std::to_string(c.reach_held) + " of " + std::to_string(c.reach_poses) + " poses"
                                : std::string("-"))
          << "</td></tr>\n";
    }
    h << "</table>\n";
    for (const TeachCase& c : report.cases) {
        h << "<h3>" << esc(c.demonstration) << "</h3>";
        for (const char* stage : {"observe", "map", "plan", "reach"})
            if (auto it = c.images.find(stage); it != c.images.end())
                h << "<a href=\"" << it->second << "\"><img src=\"" << it->second << "\" alt=\"" << stage << "\"></a>";
        for (const auto& n : c.notes) h << "<br><small>note: " << esc(n) << "</small>";
        h << "\n";
    }
    h << "</body></html>\n";
    writeFileAtomic(out_dir / "report.html", h.str());
}

}  // namespace grasp::pipeline
