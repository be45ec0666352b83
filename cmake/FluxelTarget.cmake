# Compile options shared by every target of the project: strict warnings as
# errors for our own code, and the sanitizers when FLUXEL_SANITIZE is on.
function(fluxel_target_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion -Werror)
  if(FLUXEL_SANITIZE)
    # GCC 12 with the sanitizers' instrumentation warns falsely that values
    # may be used uninitialized (an std::optional<std::string> assigned, in
    # the library's own code); the build without sanitizers keeps the
    # warning as an error.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined
                                             -Wno-maybe-uninitialized)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()
