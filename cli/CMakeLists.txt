# The scene parser on its own (the fuzz targets in fuzz/ link it without the solvers).
add_library(hpmseis_scene scene.cpp scene_keys.cpp)
target_link_libraries(hpmseis_scene PUBLIC hpmseis_solver_common hpmseis_geometry hpmseis_core
                      PRIVATE hpmseis_hpm hpmseis_warnings)
if(HPMSEIS_FUZZ)
  # toml++ from its headers, so that libFuzzer's coverage sees inside the TOML parser too.
  get_target_property(TOMLPP_INCLUDE tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(hpmseis_scene SYSTEM PUBLIC ${TOMLPP_INCLUDE})
  target_compile_definitions(hpmseis_scene PUBLIC TOML_HEADER_ONLY=1)
else()
  target_link_libraries(hpmseis_scene PUBLIC tomlplusplus::tomlplusplus)
endif()

# The hpmseis executable: scene parsing and the commands wire the stages together; main is thin.
add_library(hpmseis_app
  output_paths.cpp
  pipeline.cpp
  run_log.cpp
  run_command.cpp
  run_checks.cpp
  time_dispersion_output.cpp
  checkpoint.cpp
  method_hpm.cpp
  method_fdm.cpp
  method_fem.cpp
  particlize_command.cpp
  exact_command.cpp
  compare_command.cpp
  profile_command.cpp)
# Plots render through VTK; without it `hpmseis plot` says so (plot_unavailable.cpp).
if(HPMSEIS_WITH_VTK)
  target_sources(hpmseis_app PRIVATE plot_command.cpp)
else()
  target_sources(hpmseis_app PRIVATE plot_unavailable.cpp)
endif()
target_link_libraries(hpmseis_app
  PUBLIC hpmseis_hpm hpmseis_fdm hpmseis_fem hpmseis_mesher hpmseis_postproc hpmseis_particlizer hpmseis_geometry hpmseis_core
         hpmseis_scene
  PRIVATE hpmseis_warnings)

add_executable(hpmseis main.cpp)
target_link_libraries(hpmseis PRIVATE hpmseis_app CLI11::CLI11 hpmseis_warnings)

# cmake --install: the program, its manual page, the bash completion, the samples and the docs
# (tests/cli: cli.install_tree installs into a scratch prefix and uses what it installed).
include(GNUInstallDirs)
install(TARGETS hpmseis RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/docs/hpmseis.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES completion/hpmseis.bash DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
        RENAME hpmseis)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/samples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hpmseis/samples
        USE_SOURCE_PERMISSIONS)
file(GLOB HPMSEIS_DOCS ${PROJECT_SOURCE_DIR}/docs/*.md)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${HPMSEIS_DOCS} DESTINATION ${CMAKE_INSTALL_DOCDIR})
