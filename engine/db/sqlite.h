// A thin RAII layer over the SQLite C API: a connection, prepared statements, and transactions that
// wait out other writers (busy timeout plus a retry loop) so that "database is locked" never reaches
// the user while another process is labelling the same file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/errors.h"

struct sqlite3;
struct sqlite3_stmt;

namespace grasp::db {

/// SQLite said the database is busy or locked. The transactions below catch it and retry; it only
/// leaves them as an InputError after SqliteOptions::retry_for_ms, saying the file stayed busy.
class BusyError : public InputError {
public:
    using InputError::InputError;
};

struct SqliteOptions {
    int busy_timeout_ms = 2000;  ///< SQLite's own wait for a lock, per attempt
    int retry_for_ms = 60000;    ///< total time a transaction is retried while the file stays busy
};

class Statement;

class Connection {
public:
    /// Opens (create = true: creates) the file. Throws grasp::InputError naming the file.
    Connection(const std::filesystem::path& path, bool create, SqliteOptions options = {});
    ~Connection();
    Connection(Connection&& other) noexcept;
    Connection& operator=(Connection&& other) noexcept;
    Connection(const Connection&) = delete;
    Connection& operator=(const Connection&) = delete;

    sqlite3* handle() const { return db_; }
    const std::filesystem::path& path() const { return path_; }

    /// Runs one or more statements with no results. Throws (BusyError on busy, else InputError).
    void exec(const std::string& sql);
    Statement prepare(const std::string& sql);
    std::int64_t lastInsertRowid() const;
    int changes() const;

    /// Runs `body` in BEGIN IMMEDIATE ... COMMIT. When SQLite reports busy anywhere in it (begin, a
    /// statement, commit) the transaction is rolled back and `body` runs again from the start, until
    /// options.retry_for_ms has passed. Any other exception rolls back and propagates. `body` must
    /// therefore read what it needs inside the transaction and have no other side effects.
    void writeTransaction(const std::function<void()>& body);
    /// The same for reads (BEGIN DEFERRED): a consistent snapshot, retried on busy.
    void readTransaction(const std::function<void()>& body);

    /// An error message naming the database file.
    [[noreturn]] void fail(const std::string& what, int code) const;

private:
    void transaction(const char* begin, const std::function<void()>& body);

    sqlite3* db_ = nullptr;
    std::filesystem::path path_;
    SqliteOptions options_;
};

/// A prepared statement. bind() is 1-based like SQLite; column() is 0-based.
class Statement {
public:
    Statement(Connection& connection, const std::string& sql);
    ~Statement();
    Statement(Statement&& other) noexcept;
    Statement& operator=(Statement&&) = delete;
    Statement(const Statement&) = delete;

    Statement& bind(int i, std::int64_t value);
    Statement& bind(int i, int value) { return bind(i, static_cast<std::int64_t>(value)); }
    Statement& bind(int i, double value);
    Statement& bind(int i, const std::string& value);
    Statement& bind(int i, const char* value) { return bind(i, std::string(value)); }
    Statement& bindBlob(int i, const void* data, std::size_t bytes);
    Statement& bindNull(int i);
    template <class T>
    Statement& bind(int i, const std::optional<T>& value) {
        return value ? bind(i, *value) : bindNull(i);
    }

    /// Steps once: true while a row is available. Throws BusyError / InputError.
    bool step();
    /// Steps a statement that returns no rows.
    void run() {
        while (step()) {
        }
    }
    void reset();

    bool isNull(int col) const;
    std::int64_t integer(int col) const;
    double real(int col) const;
    std::string text(int col) const;
    std::vector<unsigned char> blob(int col) const;
    std::optional<std::int64_t> optionalInteger(int col) const;
    std::optional<std::string> optionalText(int col) const;

private:
    Connection* connection_;
    sqlite3_stmt* stmt_ = nullptr;
    std::string sql_;
};

}  // namespace grasp::db
