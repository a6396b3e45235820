# House style: warnings on everywhere; optional sanitizers for the whole build.
function(slipstep_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
endfunction()

if(SLIPSTEP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  # Eigen 3.4 stops trusting malloc's 16-byte alignment when __SANITIZE_ADDRESS__ is defined and
  # switches to its own offset allocation; the system's libompl (built without ASan) frees Eigen
  # storage with plain free(). Once the executable instantiates an Eigen routine that libompl
  # also uses (the MatrixXd copy in RealVectorLinearProjectionEvaluator), the dynamic linker
  # binds libompl to our copy and the free is a bad-free. ASan's malloc is 16-byte aligned on
  # x86-64 (its redzones are multiples of 16), so keep the ABI of the non-sanitized build.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

# One tree for the sanitized suite and the libFuzzer targets (tests/fuzz): the libraries that
# read and dispatch the service's input (io, app and terrain's validation) are
# coverage-instrumented for the fuzzer, so that it is guided through the parsers and rules it
# exists to test; the numerics are not (measured: the coverage hooks made the sanitized biped
# tests 60 % slower, 70 s instead of 43 s, for edges the fuzzer does not need). The tests,
# linked without libFuzzer, get the sanitizer runtime's no-op coverage hooks.
function(slipstep_fuzz_coverage target)
  if(SLIPSTEP_SANITIZE AND SLIPSTEP_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()
