// OpenGL contexts behind one small interface: a GLFW window, or EGL with no display at all.
// Only gl_context.cpp includes the platform headers.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace grasp::render {

struct ContextOptions {
    int width = 1280;  ///< window size, pixels (a headless context has no size of its own)
    int height = 800;
    std::string title = "Grasp Studio";
    bool vsync = true;
};

class GlContext {
public:
    virtual ~GlContext() = default;
    /// "egl" or "glfw".
    virtual std::string kind() const = 0;
    /// A line describing the GL implementation (vendor, renderer, version).
    std::string describe() const;
    virtual void makeCurrent() = 0;
    /// Shows the back buffer (windows only; a no-op headless).
    virtual void swapBuffers() {}
    /// The GLFWwindow* of a window context, nullptr otherwise.
    virtual void* nativeWindow() const { return nullptr; }
    virtual bool shouldClose() const { return false; }
};

/// The context kinds this build knows: "egl", "glfw".
std::vector<std::string> contextKinds();

/// Creates and makes current a GL 3.3+ core context of `kind`: "egl" (headless: Mesa surfaceless,
/// then an EGL device, then the default display), "glfw" (a window), or "auto" (a window when a display
/// is there, else EGL). Throws UnavailableError naming the kinds that do work here when `kind` does not.
std::unique_ptr<GlContext> createGlContext(const std::string& kind, const ContextOptions& options = {});

}  // namespace grasp::render
