# Compile options shared by every target of the project: strict warnings as
# errors for our own code, the sanitizers when FLUXEL_SANITIZE (address and
# undefined behaviour) or FLUXEL_SANITIZE_THREAD is on.
function(fluxel_target_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion -Werror)
  if(FLUXEL_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      # GCC 12 with the sanitizers' instrumentation warns falsely that values
      # may be used uninitialized (an std::optional<std::string> assigned, in
      # the library's own code); the build without sanitizers keeps the
      # warning as an error.
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    endif()
  endif()
  if(FLUXEL_SANITIZE_THREAD)
    target_compile_options(${target} PRIVATE -fsanitize=thread)
    target_link_options(${target} PRIVATE -fsanitize=thread)
  endif()
endfunction()

# Edge coverage and comparison tracing for libFuzzer (FLUXEL_FUZZ) in the
# libraries that parse files, so that the fuzz targets (tests/fuzz) are
# guided through them. Only there: in the ray casters' and voxelizer's hot
# loops the tracing would slow the sanitized tests several times over.
function(fluxel_fuzz_instrument target)
  if(FLUXEL_FUZZ)
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()
