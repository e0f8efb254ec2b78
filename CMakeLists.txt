cmake_minimum_required(VERSION 3.22)
project(immerse VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(IMMERSE_TESTS "Build the tests" ON)

# Sanitizers for every target, e.g. -DIMMERSE_SANITIZE=address,undefined
# (scripts/test-sanitize.sh). UB aborts instead of printing and going on.
set(IMMERSE_SANITIZE "" CACHE STRING "comma-separated -fsanitize= list for every target")
if(IMMERSE_SANITIZE)
  add_compile_options(-fsanitize=${IMMERSE_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${IMMERSE_SANITIZE})
  if(IMMERSE_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize-recover=undefined)
  endif()
endif()
# libFuzzer targets in fuzz/ (clang only; scripts/fuzz.sh): the core gets the
# fuzzer's coverage instrumentation, the fuzz_* executables its main().
option(IMMERSE_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(IMMERSE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "IMMERSE_FUZZ needs clang: configure with CC=clang CXX=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  # toml++ 3.3 asserts on some malformed table headers ("[@a]", upstream
  # tomlplusplus#301) where a release build reports a parse error; fuzz
  # what ships (gcc, NDEBUG: the assertion compiles to nothing).
  add_compile_options("-DTOML_ASSERT(expr)=static_cast<void>(0)")
  # toml++ 3.3 also reaches __builtin_unreachable on some non-ASCII code
  # points (upstream #190/#295); immerse itself has none, and the check is
  # always fatal, so it is off for fuzzing (docs/fuzzing.md).
  add_compile_options(-fno-sanitize=unreachable)
endif()

find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CGAL REQUIRED)
find_package(TBB REQUIRED)
find_library(GMSH_LIBRARY NAMES gmsh REQUIRED)
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_path(TOMLPP_INCLUDE_DIR toml++/toml.h REQUIRED)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
find_library(CGNS_LIBRARY NAMES cgns REQUIRED)
find_path(CGNS_INCLUDE_DIR cgnslib.h REQUIRED)

# The core: mesh data, refinement, geometry and I/O, without the command line.
add_library(immerse_core STATIC
  src/core/big_blocks.cpp
  src/core/memory.cpp
  src/mesh/measures.cpp
  src/mesh/face_match.cpp
  src/refine/split.cpp
  src/refine/balance.cpp
  src/refine/interfaces.cpp
  src/refine/adjacency.cpp
  src/refine/pipeline.cpp
  src/refine/triangle_lists.cpp
  src/refine/extruded.cpp
  src/geometry/stl_reader.cpp
  src/geometry/body_index.cpp
  src/geometry/triangle_tetra.cpp
  src/geometry/distance_tree.cpp
  src/geometry/face_overlap.cpp
  src/geometry/winding_number.cpp
  src/geometry/closed_surface.cpp
  src/geometry/mask.cpp
  src/geometry/placement.cpp
  src/io/cartesian.cpp
  src/io/mesh_check.cpp
  src/io/gmsh_module.cpp
  src/io/atomic_file.cpp
  src/io/h5_util.cpp
  src/io/native_h5.cpp
  src/io/formats.cpp
  src/io/fsdm_writer.cpp
  src/io/cgns_writer.cpp
  src/io/polymesh_writer.cpp
  src/app/config.cpp
)
target_include_directories(immerse_core PUBLIC src ${TOMLPP_INCLUDE_DIR}
  ${HDF5_C_INCLUDE_DIRS} ${CGNS_INCLUDE_DIR})
target_link_libraries(immerse_core PUBLIC ${HDF5_C_LIBRARIES} ${CGNS_LIBRARY}
  CGAL::CGAL TBB::tbb ${CMAKE_DL_LIBS})
target_compile_options(immerse_core PRIVATE -Wall -Wextra)
target_compile_definitions(immerse_core PUBLIC IMMERSE_VERSION="${PROJECT_VERSION}")
target_compile_definitions(immerse_core PRIVATE IMMERSE_GMSH_MODULE_PATH="$<TARGET_FILE:immerse_gmsh>")

# The Gmsh SDK, loaded by the core on first use (src/io/gmsh_module.hpp): it
# costs every start about 150 ms of dynamic loading when linked in.
add_library(immerse_gmsh MODULE src/io/gmsh_reader.cpp src/io/msh_writer.cpp src/io/gmsh_module_entry.cpp)
target_include_directories(immerse_gmsh PRIVATE src ${GMSH_INCLUDE_DIR})
target_link_libraries(immerse_gmsh PRIVATE ${GMSH_LIBRARY})
target_compile_options(immerse_gmsh PRIVATE -Wall -Wextra)
set_target_properties(immerse_gmsh PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
add_dependencies(immerse_core immerse_gmsh)

add_executable(immerse src/app/main.cpp src/app/report.cpp src/app/malloc_tuning.cpp)
target_include_directories(immerse PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(immerse PRIVATE immerse_core)
target_compile_options(immerse PRIVATE -Wall -Wextra)

if(IMMERSE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IMMERSE_TESTS OR IMMERSE_FUZZ)
  add_subdirectory(fuzz)
endif()
# Micro-benchmarks (Google Benchmark) in bench/; the suite is bench/run_suite.sh.
option(IMMERSE_BENCH "Build the micro-benchmarks" OFF)
if(IMMERSE_BENCH)
  add_subdirectory(bench)
endif()
