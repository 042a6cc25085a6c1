# Fast unit tests (seconds): one executable per area, each test case registered with ctest.
include(GoogleTest)
function(hpmseis_unit_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE hpmseis_app GTest::gtest_main hpmseis_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  # ctest -j 2 runs two 2-thread tests at a time: threads must not spin while they wait.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS unit ENVIRONMENT OMP_WAIT_POLICY=passive TIMEOUT 300)
endfunction()

hpmseis_unit_test(test_hpm_kernel test_hpm_kernel.cpp)
hpmseis_unit_test(test_stabiliser test_stabiliser.cpp)
hpmseis_unit_test(test_surface_closure test_surface_closure.cpp)
hpmseis_unit_test(test_simulation test_simulation.cpp)
hpmseis_unit_test(test_time_scheme test_time_scheme.cpp)
hpmseis_unit_test(test_point_coupling test_point_coupling.cpp)
hpmseis_unit_test(test_checkpoint test_checkpoint.cpp)
hpmseis_unit_test(test_scene test_scene.cpp)
hpmseis_unit_test(test_green2d test_green2d.cpp)
hpmseis_unit_test(test_outputs test_outputs.cpp)
target_link_libraries(test_outputs PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
hpmseis_unit_test(test_plots test_plots.cpp)
hpmseis_unit_test(test_dem_profile test_dem_profile.cpp)
target_link_libraries(test_dem_profile PRIVATE GDAL::GDAL PROJ::proj)
hpmseis_unit_test(test_geometry test_geometry.cpp)
target_link_libraries(test_geometry PRIVATE hpmseis_gmsh)
target_compile_definitions(test_geometry PRIVATE HPMSEIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hpmseis_unit_test(test_steep_terrain test_steep_terrain.cpp)
target_compile_definitions(test_steep_terrain PRIVATE HPMSEIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hpmseis_unit_test(test_lamb2d test_lamb2d.cpp)
hpmseis_unit_test(test_pipeline test_pipeline.cpp)
hpmseis_unit_test(test_time_dispersion test_time_dispersion.cpp)

# The reference solvers and the mesher, each tested on its own library.
function(hpmseis_stage_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main hpmseis_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES LABELS unit ENVIRONMENT OMP_WAIT_POLICY=passive TIMEOUT 300)
endfunction()
hpmseis_stage_test(test_fdm test_fdm.cpp hpmseis_fdm hpmseis_postproc)
hpmseis_stage_test(test_fem test_fem.cpp hpmseis_fem hpmseis_postproc)
hpmseis_stage_test(test_mesher test_mesher.cpp hpmseis_mesher hpmseis_gmsh)
target_compile_definitions(test_mesher PRIVATE HPMSEIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hpmseis_unit_test(test_seismogram_formats test_seismogram_formats.cpp)
hpmseis_unit_test(test_material_grid test_material_grid.cpp)

# Their scratch folders are removed (the fast binaries that write scratch files, once each).
cmake_language(DEFER CALL hpmseis_require_test_timeouts)
add_test(NAME unit.scratch_directories_removed
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scratch_removed.sh $<TARGET_FILE:test_scene>
                 $<TARGET_FILE:test_dem_profile> $<TARGET_FILE:test_outputs> $<TARGET_FILE:test_plots>
                 $<TARGET_FILE:test_pipeline> $<TARGET_FILE:test_seismogram_formats>
                 $<TARGET_FILE:test_material_grid>)
set_tests_properties(unit.scratch_directories_removed PROPERTIES LABELS unit TIMEOUT 300
                     ENVIRONMENT OMP_WAIT_POLICY=passive)
