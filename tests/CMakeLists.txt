find_package(GTest REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# The paper and its notes live beside the repository (../shared); the table
# tests read the child lists from them rather than from a copy.
set(IMMERSE_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "shared/ with the paper")

add_library(immerse_test_support STATIC support/fixtures.cpp support/invariants.cpp)
target_link_libraries(immerse_test_support PUBLIC immerse_core GTest::gtest)
target_include_directories(immerse_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(immerse_test_support PUBLIC
  IMMERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  IMMERSE_SHARED_DIR="${IMMERSE_SHARED_DIR}")

set(UNIT_TESTS
  test_split_tables
  test_split
  test_refine_invariants
  test_body_levels
  test_inputs
  test_stl
  test_native_h5
  test_cgns
  test_msh
  test_mask
  test_bodies
  test_extruded
)
foreach(t ${UNIT_TESTS})
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE immerse_test_support GTest::gtest_main)
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# End-to-end: the command line on bad inputs, and the output read back by
# an independent reader (h5py). Debian's python3, which has h5py.
set(SYSTEM_PYTHON /usr/bin/python3)
add_test(NAME cli_bad_inputs
  COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_bad_inputs.py $<TARGET_FILE:immerse>
          ${CMAKE_CURRENT_SOURCE_DIR}/bad)
add_test(NAME cli_h5py_readback
  COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_h5py_readback.py $<TARGET_FILE:immerse>
          ${PROJECT_SOURCE_DIR}/examples/hybrid)
add_test(NAME cli_flags
  COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_flags.py $<TARGET_FILE:immerse>
          ${PROJECT_SOURCE_DIR}/examples/hybrid)

# Outputs read back by independent tools: cgnscheck (CGNS), h5py (FSDM),
# OpenFOAM's checkMesh (polyMesh).
add_test(NAME cli_cgnscheck
  COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cgnscheck.py $<TARGET_FILE:immerse>
          ${PROJECT_SOURCE_DIR}/examples/hybrid)
add_test(NAME cli_fsdm_h5py
  COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_fsdm.py $<TARGET_FILE:immerse>
          ${PROJECT_SOURCE_DIR}/examples/hybrid)
add_test(NAME cli_polymesh_checkmesh
  COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_polymesh.py $<TARGET_FILE:immerse>
          ${PROJECT_SOURCE_DIR}/examples/hybrid)
add_test(NAME cli_paraview_vtkhdf
  COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_paraview.py $<TARGET_FILE:immerse>
          ${PROJECT_SOURCE_DIR}/examples/hybrid)
