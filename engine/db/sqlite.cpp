#include "db/sqlite.h"

#include <chrono>
#include <random>
#include <thread>

#include <sqlite3.h>

#include "core/errors.h"

namespace grasp::db {

namespace {

bool isBusy(int code) {
    const int primary = code & 0xff;
    return primary == SQLITE_BUSY || primary == SQLITE_LOCKED;
}

}  // namespace

Connection::Connection(const std::filesystem::path& path, bool create, SqliteOptions options)
    : path_(path), options_(options) {
    const int flags = SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0) | SQLITE_OPEN_NOMUTEX;
    const int rc = sqlite3_open_v2(path.string().c_str(), &db_, flags, nullptr);
    if (rc != SQLITE_OK) {
        const std::string message = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
        sqlite3_close_v2(db_);
        db_ = nullptr;
        throw InputError(path.string() + ": cannot open database (" + message + ")");
    }
    sqlite3_extended_result_codes(db_, 1);
    sqlite3_busy_timeout(db_, options_.busy_timeout_ms);
}

Connection::~Connection() {
    if (db_) sqlite3_close_v2(db_);
}

Connection::Connection(Connection&& other) noexcept
    : db_(other.db_), path_(std::move(other.path_)), options_(other.options_) {
    other.db_ = nullptr;
}

Connection& Connection::operator=(Connection&& other) noexcept {
    if (this != &other) {
        if (db_) sqlite3_close_v2(db_);
        db_ = other.db_;
        path_ = std::move(other.path_);
        options_ = other.options_;
        other.db_ = nullptr;
    }
    return *this;
}

void Connection::fail(const std::string& what, int code) const {
    const std::string message = path_.string() + ": " + what + " (" + sqlite3_errstr(code) +
                                (db_ ? std::string(": ") + sqlite3_errmsg(db_) : std::string()) + ")";
    if (isBusy(code)) throw BusyError(message);
    throw InputError(message);
}

void Connection::exec(const std::string& sql) {
    char* err = nullptr;
    const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
    if (rc != SQLITE_OK) {
        const std::string message = err ? err : sqlite3_errstr(rc);
        sqlite3_free(err);
        const std::string text = path_.string() + ": " + message + " (in: " + sql.substr(0, 60) + ")";
        if (isBusy(rc)) throw BusyError(text);
        throw InputError(text);
    }
}

Statement Connection::prepare(const std::string& sql) { return Statement(*this, sql); }

std::int64_t Connection::lastInsertRowid() const { return sqlite3_last_insert_rowid(db_); }
int Connection::changes() const { return sqlite3_changes(db_); }

void Connection::writeTransaction(const std::function<void()>& body) { transaction("BEGIN IMMEDIATE", body); }
void Connection::readTransaction(const std::function<void()>& body) { transaction("BEGIN DEFERRED", body); }

void Connection::transaction(const char* begin, const std::function<void()>& body) {
    using Clock = std::chrono::steady_clock;
    const auto deadline = Clock::now() + std::chrono::milliseconds(options_.retry_for_ms);
    std::minstd_rand jitter(static_cast<unsigned>(
        reinterpret_cast<std::uintptr_t>(this) ^ static_cast<std::uintptr_t>(Clock::now().time_since_epoch().count())));
    for (int attempt = 0;; ++attempt) {
        try {
            exec(begin);
            try {
                body();
                exec("COMMIT");
                return;
            } catch (...) {
                if (!sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
                throw;
            }
        } catch (const BusyError&) {
            if (Clock::now() >= deadline) {
                throw InputError(path_.string() + ": the database stayed busy for " +
                                 std::to_string(options_.retry_for_ms / 1000) +
                                 " s (another process holds a long write); try again");
            }
            // Back off a little, with jitter, so two writers do not retry in lock-step.
            const int ms = std::min(50, 1 + attempt) + static_cast<int>(jitter() % 10);
            std::this_thread::sleep_for(std::chrono::milliseconds(ms));
        }
    }
}

// ---------------------------------------------------------------------------------------------------

Statement::Statement(Connection& connection, const std::string& sql) : connection_(&connection), sql_(sql) {
    const int rc = sqlite3_prepare_v2(connection.handle(), sql.c_str(), -1, &stmt_, nullptr);
    if (rc != SQLITE_OK) connection.fail("cannot prepare '" + sql.substr(0, 60) + "'", rc);
}

Statement::~Statement() {
    if (stmt_) sqlite3_finalize(stmt_);
}

Statement::Statement(Statement&& other) noexcept
    : connection_(other.connection_), stmt_(other.stmt_), sql_(std::move(other.sql_)) {
    other.stmt_ = nullptr;
}

Statement& Statement::bind(int i, std::int64_t value) {
    const int rc = sqlite3_bind_int64(stmt_, i, value);
    if (rc != SQLITE_OK) connection_->fail("bind", rc);
    return *this;
}

Statement& Statement::bind(int i, double value) {
    const int rc = sqlite3_bind_double(stmt_, i, value);
    if (rc != SQLITE_OK) connection_->fail("bind", rc);
    return *this;
}

Statement& Statement::bind(int i, const std::string& value) {
    const int rc = sqlite3_bind_text(stmt_, i, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT);
    if (rc != SQLITE_OK) connection_->fail("bind", rc);
    return *this;
}

Statement& Statement::bindBlob(int i, const void* data, std::size_t bytes) {
    const int rc = sqlite3_bind_blob64(stmt_, i, data, bytes, SQLITE_TRANSIENT);
    if (rc != SQLITE_OK) connection_->fail("bind", rc);
    return *this;
}

Statement& Statement::bindNull(int i) {
    const int rc = sqlite3_bind_null(stmt_, i);
    if (rc != SQLITE_OK) connection_->fail("bind", rc);
    return *this;
}

bool Statement::step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    sqlite3_reset(stmt_);
    connection_->fail("'" + sql_.substr(0, 60) + "' failed", rc);
}

void Statement::reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
}

bool Statement::isNull(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }
std::int64_t Statement::integer(int col) const { return sqlite3_column_int64(stmt_, col); }
double Statement::real(int col) const { return sqlite3_column_double(stmt_, col); }

std::string Statement::text(int col) const {
    const auto* p = sqlite3_column_text(stmt_, col);
    return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)))
             : std::string();
}

std::vector<unsigned char> Statement::blob(int col) const {
    const auto* p = static_cast<const unsigned char*>(sqlite3_column_blob(stmt_, col));
    const int n = sqlite3_column_bytes(stmt_, col);
    return p ? std::vector<unsigned char>(p, p + n) : std::vector<unsigned char>();
}

std::optional<std::int64_t> Statement::optionalInteger(int col) const {
    if (isNull(col)) return std::nullopt;
    return integer(col);
}

std::optional<std::string> Statement::optionalText(int col) const {
    if (isNull(col)) return std::nullopt;
    return text(col);
}

}  // namespace grasp::db
