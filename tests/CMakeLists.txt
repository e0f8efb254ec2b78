find_package(GTest REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# The paper and its notes live beside the repository (../shared); the table
# tests read the child lists from them rather than from a copy.
set(IMMERSE_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "shared/ with the paper")

add_library(immerse_test_support STATIC support/fixtures.cpp support/invariants.cpp support/cell_location.cpp)
# The fixtures mesh .geo files with the Gmsh SDK directly.
target_link_libraries(immerse_test_support PUBLIC immerse_core GTest::gtest ${GMSH_LIBRARY})
target_include_directories(immerse_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${GMSH_INCLUDE_DIR})
target_compile_definitions(immerse_test_support PUBLIC
  IMMERSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  IMMERSE_SHARED_DIR="${IMMERSE_SHARED_DIR}")

set(UNIT_TESTS
  test_split_tables
  test_split
  test_key_map
  test_big_blocks
  test_refine_invariants
  test_body_levels
  test_inputs
  test_stl
  test_native_h5
  test_cgns
  test_msh
  test_mask
  test_bodies
  test_distance_tree
  test_median_tree
  test_crossing
  test_extruded
)
foreach(t ${UNIT_TESTS})
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE immerse_test_support GTest::gtest_main)
  gtest_discover_tests(${t} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# Randomized cases (docs/testing.md). Each background is meshed by a child
# process, mesh_geo: the Gmsh 4.8 SDK aborts when meshing twice in a process.
add_executable(mesh_geo support/mesh_geo.cpp)
target_include_directories(mesh_geo PRIVATE ${GMSH_INCLUDE_DIR})
target_link_libraries(mesh_geo PRIVATE ${GMSH_LIBRARY})
add_executable(test_random_cases test_random_cases.cpp support/random_meshes.cpp support/random_cases.cpp
  support/analytic_bodies.cpp support/case_check.cpp)
target_link_libraries(test_random_cases PRIVATE immerse_test_support GTest::gtest_main)
target_compile_definitions(test_random_cases PRIVATE IMMERSE_MESH_GEO="$<TARGET_FILE:mesh_geo>")
add_dependencies(test_random_cases mesh_geo)
gtest_discover_tests(test_random_cases DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# End-to-end: the command line on bad inputs, and the outputs read back by
# independent tools: h5py, cgnscheck (CGNS), OpenFOAM's checkMesh (polyMesh),
# ParaView. Debian's python3, which has h5py.
set(SYSTEM_PYTHON /usr/bin/python3)
function(add_cli_test name script data)
  add_test(NAME ${name}
    COMMAND ${SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/cli/${script} $<TARGET_FILE:immerse> ${data})
endfunction()
set(DEMO ${PROJECT_SOURCE_DIR}/examples/hybrid)
add_cli_test(cli_bad_inputs test_bad_inputs.py ${CMAKE_CURRENT_SOURCE_DIR}/bad)
add_cli_test(cli_h5py_readback test_h5py_readback.py ${DEMO})
add_cli_test(cli_flags test_flags.py ${DEMO})
add_cli_test(cli_cgnscheck test_cgnscheck.py ${DEMO})
add_cli_test(cli_fsdm_h5py test_fsdm.py ${DEMO})
add_cli_test(cli_polymesh_checkmesh test_polymesh.py ${DEMO})
add_cli_test(cli_paraview_vtkhdf test_paraview.py ${DEMO})
add_cli_test(cli_sigkill test_sigkill.py ${DEMO})
