#include "render/gl_context.h"

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "core/errors.h"
#include "render/gl.h"

namespace grasp::render {
namespace {

std::string eglErrorName(EGLint e) {
    std::ostringstream s;
    s << "EGL error 0x" << std::hex << e;
    return s.str();
}

class EglContext : public GlContext {
public:
    EglContext() {
        std::string why;
        if (!tryDisplays(why)) throw UnavailableError("EGL: " + why);
    }
    ~EglContext() override {
        if (display_ != EGL_NO_DISPLAY) {
            eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
            if (surface_ != EGL_NO_SURFACE) eglDestroySurface(display_, surface_);
            eglTerminate(display_);
        }
    }
    std::string kind() const override { return "egl"; }
    void makeCurrent() override { eglMakeCurrent(display_, surface_, surface_, context_); }

private:
    // Surfaceless Mesa needs no display server and no GPU (llvmpipe); an EGL device is what a
    // headless GPU machine offers; the default display is the last resort.
    bool tryDisplays(std::string& why) {
        auto getPlatformDisplay = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
            eglGetProcAddress("eglGetPlatformDisplayEXT"));
        if (getPlatformDisplay) {
            if (tryDisplay(getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr), false, why))
                return true;
            auto queryDevices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
            if (queryDevices) {
                EGLDeviceEXT devices[8];
                EGLint count = 0;
                if (queryDevices(8, devices, &count)) {
                    for (EGLint i = 0; i < count; ++i)
                        if (tryDisplay(getPlatformDisplay(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr), false, why))
                            return true;
                }
            }
        }
        return tryDisplay(eglGetDisplay(EGL_DEFAULT_DISPLAY), true, why);
    }

    bool tryDisplay(EGLDisplay display, bool needs_pbuffer, std::string& why) {
        if (display == EGL_NO_DISPLAY) {
            why = "no display";
            return false;
        }
        EGLint major = 0, minor = 0;
        if (!eglInitialize(display, &major, &minor)) {
            why = "eglInitialize failed (" + eglErrorName(eglGetError()) + ")";
            return false;
        }
        const EGLint config_attribs[] = {EGL_SURFACE_TYPE,
                                         needs_pbuffer ? EGL_PBUFFER_BIT : 0,
                                         EGL_RENDERABLE_TYPE,
                                         EGL_OPENGL_BIT,
                                         EGL_RED_SIZE,
                                         8,
                                         EGL_GREEN_SIZE,
                                         8,
                                         EGL_BLUE_SIZE,
                                         8,
                                         EGL_NONE};
        EGLConfig config;
        EGLint num = 0;
        if (!eglBindAPI(EGL_OPENGL_API) || !eglChooseConfig(display, config_attribs, &config, 1, &num) || num < 1) {
            why = "no OpenGL-capable EGL config";
            eglTerminate(display);
            return false;
        }
        const EGLint context_attribs[] = {
            EGL_CONTEXT_MAJOR_VERSION,           3,       EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
            EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
        EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
        if (context == EGL_NO_CONTEXT) {
            why = "cannot create a GL 3.3 core context (" + eglErrorName(eglGetError()) + ")";
            eglTerminate(display);
            return false;
        }
        EGLSurface surface = EGL_NO_SURFACE;
        if (needs_pbuffer) {
            const EGLint pbuffer_attribs[] = {EGL_WIDTH, 16, EGL_HEIGHT, 16, EGL_NONE};
            surface = eglCreatePbufferSurface(display, config, pbuffer_attribs);
        }
        if (!eglMakeCurrent(display, surface, surface, context)) {
            why = "eglMakeCurrent failed (" + eglErrorName(eglGetError()) + ")";
            eglDestroyContext(display, context);
            eglTerminate(display);
            return false;
        }
        display_ = display;
        context_ = context;
        surface_ = surface;
        return true;
    }

    EGLDisplay display_ = EGL_NO_DISPLAY;
    EGLContext context_ = EGL_NO_CONTEXT;
    EGLSurface surface_ = EGL_NO_SURFACE;
};

std::string& glfwLastError() {
    static std::string last;  // GLFW reports errors through a C callback with no user pointer.
    return last;
}

class GlfwContext : public GlContext {
public:
    explicit GlfwContext(const ContextOptions& options) {
        glfwSetErrorCallback([](int, const char* description) { glfwLastError() = description; });
        if (!glfwInit()) throw UnavailableError("GLFW: " + glfwLastError());
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        window_ = glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
        if (!window_) {
            const std::string why = glfwLastError();
            glfwTerminate();
            throw UnavailableError("GLFW: cannot open a window (" + why + ")");
        }
        glfwMakeContextCurrent(window_);
        glfwSwapInterval(options.vsync ? 1 : 0);
    }
    ~GlfwContext() override {
        glfwDestroyWindow(window_);
        glfwTerminate();
    }
    std::string kind() const override { return "glfw"; }
    void makeCurrent() override { glfwMakeContextCurrent(window_); }
    void swapBuffers() override { glfwSwapBuffers(window_); }
    void* nativeWindow() const override { return window_; }
    bool shouldClose() const override { return glfwWindowShouldClose(window_); }

private:
    GLFWwindow* window_ = nullptr;
};

std::unique_ptr<GlContext> tryCreate(const std::string& kind, const ContextOptions& options) {
    if (kind == "egl") return std::make_unique<EglContext>();
    if (kind == "glfw") return std::make_unique<GlfwContext>(options);
    return nullptr;
}

}  // namespace

std::string GlContext::describe() const {
    auto str = [](GLenum e) {
        const GLubyte* s = glGetString(e);
        return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
    };
    return kind() + ": " + str(GL_VENDOR) + ", " + str(GL_RENDERER) + ", OpenGL " + str(GL_VERSION);
}

std::vector<std::string> contextKinds() { return {"egl", "glfw"}; }

std::unique_ptr<GlContext> createGlContext(const std::string& kind, const ContextOptions& options) {
    std::vector<std::string> order;
    if (kind == "auto") {
        const char* display = std::getenv("DISPLAY");
        const char* wayland = std::getenv("WAYLAND_DISPLAY");
        const bool has_display = (display && *display) || (wayland && *wayland);
        order = has_display ? std::vector<std::string>{"glfw", "egl"} : std::vector<std::string>{"egl"};
    } else if (kind == "egl" || kind == "glfw") {
        order = {kind};
    } else {
        throw UnavailableError("unknown GL context '" + kind + "'; known: auto, egl, glfw");
    }
    std::string failures;
    for (const auto& k : order) {
        try {
            return tryCreate(k, options);
        } catch (const UnavailableError& e) {
            failures += (failures.empty() ? "" : "; ") + std::string(e.what());
        }
    }
    // Name the kinds that do work here, so the user knows what to ask for instead.
    std::string working;
    for (const auto& k : contextKinds()) {
        if (std::find(order.begin(), order.end(), k) != order.end()) continue;
        try {
            tryCreate(k, options);
            working += (working.empty() ? "" : ", ") + k;
        } catch (const UnavailableError&) {
        }
    }
    throw UnavailableError("GL context '" + kind + "' is not available here (" + failures +
                           "); available: " + (working.empty() ? std::string("none") : working));
}

}  // namespace grasp::render
