# Stress tests: representative points of the stability map (docs/stability.md), each run at the
# default dt (0.8 of the start-up estimate). Label `stress`; about a second each on 2 threads.
include(GoogleTest)
add_executable(test_stability_map test_stability_map.cpp)
target_link_libraries(test_stability_map PRIVATE hpmseis_stability_cases GTest::gtest_main
                      hpmseis_warnings)
target_include_directories(test_stability_map PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(test_stability_map DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS stress ENVIRONMENT OMP_WAIT_POLICY=passive TIMEOUT 300)
