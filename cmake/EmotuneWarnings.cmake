# Warnings on for our own targets only; third-party headers come in as SYSTEM.
function(emotune_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
endfunction()

if(EMOTUNE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
