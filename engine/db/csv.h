// Minimal RFC 4180 CSV: comma-separated, fields in double quotes may hold commas, quotes ("") and
// line breaks. Rows remember the line they started on, so errors can name "FILE:LINE".
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace grasp::db {

struct CsvRow {
    int line = 0;  ///< 1-based line number in the file where the row starts
    std::vector<std::string> fields;
};

struct CsvTable {
    std::filesystem::path file;
    std::vector<std::string> header;
    std::vector<CsvRow> rows;  ///< data rows (empty lines skipped)

    /// Index of a header column, or no result.
    std::optional<std::size_t> column(const std::string& name) const;
    /// "FILE:LINE" of a row, for error messages.
    std::string where(const CsvRow& row) const;
};

/// Reads a CSV file with a header row. Throws grasp::InputError naming the file (and line) when it
/// cannot be read, is empty, or has an unterminated quote.
CsvTable readCsv(const std::filesystem::path& file);

/// A field quoted when it needs to be.
std::string csvField(const std::string& value);

}  // namespace grasp::db
