# Warnings are set per target (style.md, rule 13), never globally.
function(grasp_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-missing-field-initializers)
endfunction()
