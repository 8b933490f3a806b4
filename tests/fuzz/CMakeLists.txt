# libFuzzer targets (BALLAST_FUZZ=ON, clang only; scripts/fuzz.sh builds and runs them): one executable
# per fuzz_<name>.cpp in this folder, so a new target is one file (plus its seeds in seeds.sh).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BALLAST_FUZZ needs clang (libFuzzer): configure with CXX=clang++-14 (scripts/fuzz.sh does)")
endif()
# Coverage feedback for the code under test; the targets themselves link libFuzzer's main.
foreach(lib shape sim)
  if(TARGET ${lib})
    target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endforeach()
# The coverage counters and comparison tracing slow the libraries several times over, so the sanitizer
# test suite builds without them, in its own folder (scripts/test-all.sh --sanitize: build-asan/);
# scripts/fuzz.sh builds here only the targets (`fuzz_targets`) and the ballast executable for the seeds.
file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
add_custom_target(fuzz_targets)
foreach(src ${FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ballast::shape)
  if(TARGET ballast::sim)
    target_link_libraries(${name} PRIVATE ballast::sim)
  endif()
  ballast_target_defaults(${name})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(fuzz_targets ${name})
endforeach()
