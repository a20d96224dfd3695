#include "window_app.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include "app/document.h"
#include "core/errors.h"
#include "imgui_setup.h"
#include "render/gl.h"
#include "render/gl_context.h"
#include "studio_ui.h"

namespace grasp::studio {

int runStudioWindow(const std::optional<std::filesystem::path>& project_dir) {
    auto context = render::createGlContext("glfw", {1280, 800, "Grasp Studio", true});
    auto* window = static_cast<GLFWwindow*>(context->nativeWindow());
    createImGuiContext();
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 330");
    {
        Document doc;
        doc.log.info(context->describe());
        if (project_dir) {
            try {
                doc.openProject(*project_dir);
            } catch (const InputError& e) {
                doc.log.error(e.what());
            }
        }
        StudioUi ui(doc);
        while (!context->shouldClose()) {
            glfwPollEvents();
            ImGui_ImplOpenGL3_NewFrame();
            ImGui_ImplGlfw_NewFrame();
            ImGui::NewFrame();
            ui.drawFrame();
            ImGui::Render();
            int w = 0, h = 0;
            glfwGetFramebufferSize(window, &w, &h);
            glBindFramebuffer(GL_FRAMEBUFFER, 0);
            glViewport(0, 0, w, h);
            glClearColor(0.08f, 0.08f, 0.09f, 1.0f);
            glClear(GL_COLOR_BUFFER_BIT);
            ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
            context->swapBuffers();
        }
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    destroyImGuiContext();
    return 0;
}

}  // namespace grasp::studio
