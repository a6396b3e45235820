# House style: warnings on everywhere; optional sanitizers for the whole build.
function(slipstep_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
endfunction()

if(SLIPSTEP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  if(SLIPSTEP_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    # One tree for the sanitized suite and the libFuzzer targets (tests/fuzz): every library is
    # coverage-instrumented for the fuzzer; the tests, linked without libFuzzer, get the
    # sanitizer runtime's no-op coverage hooks.
    add_compile_options(-fsanitize=fuzzer-no-link)
  endif()
  # Eigen 3.4 stops trusting malloc's 16-byte alignment when __SANITIZE_ADDRESS__ is defined and
  # switches to its own offset allocation; the system's libompl (built without ASan) frees Eigen
  # storage with plain free(). Once the executable instantiates an Eigen routine that libompl
  # also uses (the MatrixXd copy in RealVectorLinearProjectionEvaluator), the dynamic linker
  # binds libompl to our copy and the free is a bad-free. ASan's malloc is 16-byte aligned on
  # x86-64 (its redzones are multiples of 16), so keep the ABI of the non-sanitized build.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
