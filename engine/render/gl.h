// The one place our GL code gets its declarations. Core-profile functions are linked straight from
// glvnd's libOpenGL, which dispatches to whichever context (EGL or GLX) is current.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>
