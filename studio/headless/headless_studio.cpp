#include "headless/headless_studio.h"

#include <cctype>

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include "core/errors.h"
#include "imgui_setup.h"
#include "render/framebuffer.h"
#include "render/gl.h"
#include "render/gl_context.h"
#include "studio_ui.h"

namespace grasp::studio {

HeadlessStudio::HeadlessStudio(const HeadlessOptions& options)
    : options_(options), context_(render::createGlContext("egl")) {
    window_fb_ = std::make_unique<render::Framebuffer>(options_.width, options_.height, false);
    createImGuiContext();
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(static_cast<float>(options_.width), static_cast<float>(options_.height));
    io.DisplayFramebufferScale = ImVec2(1, 1);
    io.DeltaTime = static_cast<float>(options_.frame_time_s);
    // No platform backend: map ImGui's named keys onto themselves so pressKey can set them.
    for (int k = 0; k < ImGuiKey_COUNT; ++k) io.KeyMap[k] = k;
    ImGui_ImplOpenGL3_Init("#version 330");
    doc_.log.setEcho(false);
    ui_ = std::make_unique<StudioUi>(doc_);
}

HeadlessStudio::~HeadlessStudio() {
    ui_.reset();
    ImGui_ImplOpenGL3_Shutdown();
    destroyImGuiContext();
    window_fb_.reset();
}

std::string HeadlessStudio::glDescription() const { return context_->describe(); }

void HeadlessStudio::renderFrames(int n) {
    ImGuiIO& io = ImGui::GetIO();
    for (int i = 0; i < n; ++i) {
        io.DeltaTime = static_cast<float>(options_.frame_time_s);
        ImGui_ImplOpenGL3_NewFrame();
        ImGui::NewFrame();
        ui_->drawFrame();
        ImGui::Render();
        window_fb_->clear(0.08f, 0.08f, 0.09f);
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        glFinish();
    }
}

void HeadlessStudio::pressKey(const std::string& key_in) {
    // "ctrl+z": hold Ctrl with the key. Digits and letters index io.KeysDown by their upper-case
    // ASCII code, as the GLFW backend's key codes do.
    std::string key = key_in;
    const bool ctrl = key.rfind("ctrl+", 0) == 0;
    if (ctrl) key = key.substr(5);
    int k;
    if (key.size() == 1 && std::isalnum(static_cast<unsigned char>(key[0])))
        k = std::toupper(static_cast<unsigned char>(key[0]));
    else if (key == "space") k = ImGuiKey_Space;
    else if (key == "left") k = ImGuiKey_LeftArrow;
    else if (key == "right") k = ImGuiKey_RightArrow;
    else if (key == "home") k = ImGuiKey_Home;
    else if (key == "end") k = ImGuiKey_End;
    else if (key == "[" || key == "]") k = key[0];
    else if (key == "f1") k = 290;  // GLFW_KEY_F1, as the GLFW backend indexes io.KeysDown
    else if (key == "escape") k = ImGuiKey_Escape;
    else
        throw InputError("unknown key '" + key_in +
                         "' (known: space, left, right, home, end, [, ], f1, escape, 0-9, a-z, ctrl+KEY)");
    ImGuiIO& io = ImGui::GetIO();
    io.KeyCtrl = ctrl;
    io.KeysDown[k] = true;
    renderFrames(1);
    io.KeysDown[k] = false;
    io.KeyCtrl = false;
    renderFrames(1);
}

void HeadlessStudio::click(float x, float y) {
    ImGuiIO& io = ImGui::GetIO();
    io.MousePos = ImVec2(x, y);
    renderFrames(1);  // hover first, as a real pointer would
    io.MouseDown[0] = true;
    renderFrames(1);
    io.MouseDown[0] = false;
    renderFrames(1);
}

cv::Mat HeadlessStudio::screenshotWindow() const { return window_fb_->readColor(); }

cv::Mat HeadlessStudio::screenshotView() const { return ui_->sceneView().renderer().readColor(); }

}  // namespace grasp::studio
