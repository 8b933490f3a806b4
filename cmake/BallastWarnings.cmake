# Warnings for the project's own targets, and the optional sanitizer build.
# Never -march=native: PCL and Eigen disagree on alignment and crash.
function(ballast_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wno-deprecated-declarations)
  if(BALLAST_SANITIZE)
    # No recovery: a report aborts, so that a test (or a fuzz target) with one fails.
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    # Under ASan, Eigen switches to its own aligned malloc (it tests __SANITIZE_ADDRESS__), while
    # Debian's PCL, built without ASan, uses plain malloc: a cloud allocated in libpcl_io would then be
    # freed the other way. glibc's malloc is 16-byte aligned, so keep Eigen on it.
    target_compile_definitions(${target} PRIVATE EIGEN_MALLOC_ALREADY_ALIGNED=1)
  endif()
endfunction()
