// The engine's error policy (style.md, rule 4):
//  - a broken invariant is a bug: assert();
//  - bad input or data throws one of the types below, with a message that names the
//    file, frame or field that was wrong;
//  - an expected "no result" (no hand seen, out of reach) is a returned value, not an exception:
//    an Outcome (outcome.h) with the reason. Reports that carry data either way (IkResult with its
//    closest attempt, ArmAttempt) keep their own fields.
#pragma once

#include <stdexcept>
#include <string>

namespace grasp {

/// Bad input or data: a file that is missing or malformed, a field out of range.
/// The CLI maps it to exit code 1.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A request the environment cannot serve (e.g. a GL context kind that is not available here).
/// The CLI maps it to exit code 1 as well; it is kept apart so callers can fall back.
class UnavailableError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// The renderer could not draw: a shader that does not compile or link on this GL, a framebuffer
/// the driver will not complete, an image it cannot take as a texture. The message names the GL
/// object and says what the driver said; the CLI maps it to exit code 1.
class RenderError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace grasp
