// Fixture for the engine include check: this file must make the check fail.
#include <imgui.h>
