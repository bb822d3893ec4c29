# Warnings are errors for the project's own targets (not for generated
# code). The one place the flags are spelled out.
set(DRIFTFLOW_WARNING_FLAGS -Wall -Wextra -Wpedantic -Werror)
function(driftflow_warnings target)
  target_compile_options(${target} PRIVATE ${DRIFTFLOW_WARNING_FLAGS})
endfunction()
