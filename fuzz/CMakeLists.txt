# Fuzz targets (docs/fuzzing.md). Each target is one LLVMFuzzerTestOneInput:
#  - fuzz_<name>: libFuzzer, with IMMERSE_FUZZ=ON under clang
#    (scripts/fuzz.sh); the core is then instrumented too (top-level file);
#  - replay_<name>: a plain main() that runs the seed corpus once, built in
#    every test build and run by CTest, so the corpus keeps passing under gcc.
set(FUZZ_TARGETS stl config native_h5)
set(FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

foreach(t ${FUZZ_TARGETS})
  if(IMMERSE_TESTS)
    add_executable(replay_${t} fuzz_${t}.cpp replay_main.cpp)
    target_link_libraries(replay_${t} PRIVATE immerse_core)
    add_test(NAME fuzz_replay_${t} COMMAND replay_${t} ${FUZZ_CORPUS}/${t})
    set_tests_properties(fuzz_replay_${t} PROPERTIES TIMEOUT 300)
  endif()
  if(IMMERSE_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.cpp)
    target_link_libraries(fuzz_${t} PRIVATE immerse_core)
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
