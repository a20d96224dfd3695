// A test fixture with one EGL context for the whole suite; tests skip, saying why, only where no
// EGL device exists (CI has Mesa, so there they run).
#pragma once

#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "render/gl_context.h"

namespace grasp::test {

class EglTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        try {
            context() = render::createGlContext("egl");
        } catch (const UnavailableError& e) {
            skipReason() = e.what();
        }
    }
    static void TearDownTestSuite() { context().reset(); }
    void SetUp() override {
        if (!context()) GTEST_SKIP() << "no EGL device here: " << skipReason();
        context()->makeCurrent();
    }

private:
    static std::unique_ptr<render::GlContext>& context() {
        static std::unique_ptr<render::GlContext> c;
        return c;
    }
    static std::string& skipReason() {
        static std::string s;
        return s;
    }
};

}  // namespace grasp::test
