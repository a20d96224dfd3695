#include "db/csv.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "core/errors.h"

namespace grasp::db {

std::optional<std::size_t> CsvTable::column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) return std::nullopt;
    return static_cast<std::size_t>(it - header.begin());
}

std::string CsvTable::where(const CsvRow& row) const { return file.string() + ":" + std::to_string(row.line); }

CsvTable readCsv(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw InputError(file.string() + ": cannot open the CSV file");
    std::stringstream buffer;
    buffer << in.rdbuf();
    std::string text = buffer.str();
    if (text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // UTF-8 BOM

    CsvTable table;
    table.file = file;
    std::vector<CsvRow> rows;
    CsvRow row;
    std::string field;
    bool quoted = false, field_started = false, row_has_content = false;
    int line = 1;
    row.line = 1;
    const auto endField = [&] {
        row.fields.push_back(field);
        field.clear();
        field_started = false;
    };
    const auto endRow = [&] {
        endField();
        if (row_has_content) rows.push_back(row);
        row = CsvRow{};
        row_has_content = false;
    };
    int quote_line = 0;
    for (std::size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (quoted) {
            if (c == '"') {
                if (i + 1 < text.size() && text[i + 1] == '"') {
                    field += '"';
                    ++i;
                } else {
                    quoted = false;
                }
            } else {
                if (c == '\n') ++line;
                field += c;
            }
            continue;
        }
        switch (c) {
            case '"':
                if (field_started) {
                    throw InputError(file.string() + ":" + std::to_string(line) + ": a quote inside an unquoted field");
                }
                quoted = field_started = row_has_content = true;
                quote_line = line;
                break;
            case ',':
                row_has_content = true;
                endField();
                break;
            case '\r': break;
            case '\n':
                endRow();
                ++line;
                row.line = line;
                break;
            default: field += c; field_started = row_has_content = true;
        }
    }
    if (quoted) throw InputError(file.string() + ":" + std::to_string(quote_line) + ": unterminated quoted field");
    endRow();
    if (rows.empty()) throw InputError(file.string() + ": the CSV file is empty (a header row is needed)");
    table.header = rows.front().fields;
    for (auto& h : table.header) {
        while (!h.empty() && (h.back() == ' ' || h.back() == '\t')) h.pop_back();
        while (!h.empty() && (h.front() == ' ' || h.front() == '\t')) h.erase(0, 1);
    }
    table.rows.assign(rows.begin() + 1, rows.end());
    return table;
}

std::string csvField(const std::string& value) {
    if (value.find_first_of(",\"\r\n") == std::string::npos &&
        (value.empty() || (value.front() != ' ' && value.back() != ' ')))
        return value;
    std::string out = "\"";
    for (const char c : value) {
        if (c == '"') out += '"';
        out += c;
    }
    return out + "\"";
}

}  // namespace grasp::db
