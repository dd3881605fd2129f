# Warnings on for our own targets only; third-party headers come in as SYSTEM.
function(emotune_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
endfunction()
