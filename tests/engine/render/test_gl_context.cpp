// Contexts: EGL works with no display at all, and asking for one that is not there names the ones
// that are.
#include <cstdlib>

#include <gtest/gtest.h>

#include "core/errors.h"
#include "render/gl_context.h"

using namespace grasp;
using namespace grasp::render;

TEST(GlContext, EglWorksWithDisplayUnset) {
    unsetenv("DISPLAY");
    unsetenv("WAYLAND_DISPLAY");
    std::unique_ptr<GlContext> context;
    try {
        context = createGlContext("egl");
    } catch (const UnavailableError& e) {
        // CI has Mesa, so there this runs; only a machine with no EGL at all skips.
        GTEST_SKIP() << "no EGL device: " << e.what();
    }
    EXPECT_EQ(context->kind(), "egl");
    const std::string description = context->describe();
    EXPECT_NE(description.find("OpenGL"), std::string::npos) << description;
    // "auto" with no display means EGL.
    context.reset();
    EXPECT_EQ(createGlContext("auto")->kind(), "egl");
}

TEST(GlContext, UnavailableWindowNamesTheKindsThatWork) {
    unsetenv("DISPLAY");
    unsetenv("WAYLAND_DISPLAY");
    try {
        createGlContext("glfw");
        FAIL() << "a window opened with no display";
    } catch (const UnavailableError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("GL context 'glfw' is not available here"), std::string::npos) << msg;
        EXPECT_NE(msg.find("available: egl"), std::string::npos) << msg;
    }
}

TEST(GlContext, UnknownKindIsRefused) {
    try {
        createGlContext("vulkan");
        FAIL();
    } catch (const UnavailableError& e) {
        EXPECT_NE(std::string(e.what()).find("known: auto, egl, glfw"), std::string::npos) << e.what();
    }
}
