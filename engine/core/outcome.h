// An expected "no result" (errors.h: not an exception) has one shape across the engine: an Outcome
// holds the value, or the reason a person can act on why there is none.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>

namespace grasp {

template <class T>
class Outcome {
public:
    Outcome(T value) : value_(std::move(value)) {}  // NOLINT: a value converts, as for std::optional

    /// No result; `reason` says why, as a sentence for the log.
    static Outcome none(std::string reason) {
        assert(!reason.empty() && "a missing result always says why");
        Outcome o;
        o.reason_ = std::move(reason);
        return o;
    }

    bool has_value() const { return value_.has_value(); }
    explicit operator bool() const { return has_value(); }

    const T& operator*() const { return *value_; }
    T& operator*() { return *value_; }
    const T* operator->() const { return &*value_; }
    T* operator->() { return &*value_; }

    /// Why there is no result; empty when there is one.
    const std::string& reason() const { return reason_; }
    /// The value as an optional, for code that keeps it without the reason.
    const std::optional<T>& optional() const { return value_; }

private:
    Outcome() = default;
    std::optional<T> value_;
    std::string reason_;
};

}  // namespace grasp
