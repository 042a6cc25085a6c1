# Verification against exact solutions at production resolution (minutes, run alone).
cmake_language(DEFER CALL hpmseis_require_test_timeouts)
add_executable(test_verification test_fullspace.cpp test_sponge.cpp test_lamb.cpp test_hill.cpp
                                 test_sources.cpp test_initial_wave.cpp
                                 test_layers.cpp test_cpml.cpp test_time_dispersion.cpp
                                 test_rayleigh_dispersion.cpp)
target_link_libraries(test_verification PRIVATE hpmseis_app hpmseis_dispersion GTest::gtest_main
                      hpmseis_warnings)
target_include_directories(test_verification PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(test_verification PRIVATE HPMSEIS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME verification.fullspace_paper_fig2 COMMAND test_verification
         --gtest_filter=FullSpaceVerification.PaperFig2SetupConvergesToTheExactSolution)
set_tests_properties(verification.fullspace_paper_fig2 PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 900)
add_test(NAME verification.sponge_reflection COMMAND test_verification
         --gtest_filter=Sponge.*)
set_tests_properties(verification.sponge_reflection PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 600)
add_test(NAME verification.fullspace_dispersion_free COMMAND test_verification
         --gtest_filter=FullSpaceVerification.DispersionFreeStabiliserAgainstTheExactSolution)
set_tests_properties(verification.fullspace_dispersion_free PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 900)
add_test(NAME verification.fullspace_kondo_time_schemes COMMAND test_verification
         --gtest_filter=FullSpaceVerification.KondoIsMoreAccurateWithVerletThanWithTheFourthOrderScheme)
set_tests_properties(verification.fullspace_kondo_time_schemes PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 900)
add_test(NAME verification.lamb_defaults COMMAND test_verification
         --gtest_filter=LambVerification.DefaultsAgainstTheExactSolution)
set_tests_properties(verification.lamb_defaults PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 900)
add_test(NAME verification.lamb_staircase_conforming COMMAND test_verification
         --gtest_filter=LambVerification.StaircaseAndConformingSurfacesAgainstTheExactSolution)
set_tests_properties(verification.lamb_staircase_conforming PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 900)
add_test(NAME verification.hill_hpm_vs_fem COMMAND test_verification
         --gtest_filter=HillVerification.*)
set_tests_properties(verification.hill_hpm_vs_fem PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 900)
add_test(NAME verification.moment_sources_radiation COMMAND test_verification
         --gtest_filter=MomentSourceVerification.*)
set_tests_properties(verification.moment_sources_radiation PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 600)
add_test(NAME verification.initial_waves COMMAND test_verification
         --gtest_filter=InitialWaveVerification.*)
set_tests_properties(verification.initial_waves PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 600)
add_test(NAME verification.rayleigh_dispersion COMMAND test_verification
         --gtest_filter=RayleighDispersion.*)
set_tests_properties(verification.rayleigh_dispersion PROPERTIES LABELS "verification;dispersion"
                     ENVIRONMENT OMP_WAIT_POLICY=passive RUN_SERIAL TRUE TIMEOUT 600)
add_test(NAME verification.two_layers_three_methods COMMAND test_verification
         --gtest_filter=LayerVerification.*)
set_tests_properties(verification.two_layers_three_methods PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 900)
add_test(NAME verification.cpml_fdm_hpm COMMAND test_verification
         --gtest_filter=Cpml.*)
set_tests_properties(verification.cpml_fdm_hpm PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 600)
add_test(NAME verification.time_dispersion_fullspace_lamb COMMAND test_verification
         --gtest_filter=TimeDispersionVerification.*)
set_tests_properties(verification.time_dispersion_fullspace_lamb PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 900)
add_test(NAME verification.gridded_gradient_three_methods COMMAND test_verification
         --gtest_filter=GriddedVerification.*)
set_tests_properties(verification.gridded_gradient_three_methods PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 900)

# The reference solvers against the exact solutions (full space: orders of convergence; Lamb).
function(hpmseis_reference_verification name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main hpmseis_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
endfunction()
hpmseis_reference_verification(test_verification_fdm test_fdm_reference.cpp hpmseis_fdm
                               hpmseis_postproc)
add_test(NAME verification.fdm_fullspace_lamb COMMAND test_verification_fdm)
set_tests_properties(verification.fdm_fullspace_lamb PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 900)
hpmseis_reference_verification(test_verification_fem test_fem_reference.cpp hpmseis_fem
                               hpmseis_mesher hpmseis_postproc)
add_test(NAME verification.fem_fullspace_lamb COMMAND test_verification_fem)
set_tests_properties(verification.fem_fullspace_lamb PROPERTIES LABELS verification ENVIRONMENT OMP_WAIT_POLICY=passive
                     RUN_SERIAL TRUE TIMEOUT 900)
