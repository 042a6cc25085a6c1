# Outputs read by tools outside the project (Debian's python3-meshio), and the meshio
# conversion path to gmsh domains.
set(WORK ${CMAKE_CURRENT_BINARY_DIR}/work)
cmake_language(DEFER CALL hpmseis_require_test_timeouts)
add_test(NAME python.particlize_fixture
         COMMAND $<TARGET_FILE:hpmseis> particlize ${PROJECT_SOURCE_DIR}/samples/gmsh/two_layers.toml
                 --out ${WORK}/particles -q)
set_tests_properties(python.particlize_fixture PROPERTIES FIXTURES_SETUP particles LABELS python TIMEOUT 120)
add_test(NAME python.meshio_reads_particles
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_particles_meshio.py ${WORK}/particles)
set_tests_properties(python.meshio_reads_particles PROPERTIES FIXTURES_REQUIRED particles LABELS python TIMEOUT 120)
# vp, vs, rho per particle in particlize's .vtu: a gridded model's bilinear values (meshio).
add_test(NAME python.particle_media_gridded
         COMMAND sh -c "rm -rf ${WORK}/particles_basin && $<TARGET_FILE:hpmseis> particlize ${PROJECT_SOURCE_DIR}/samples/gridded/basin.toml --set particles.spacing=4 --out ${WORK}/particles_basin -q && ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_particle_media.py ${WORK}/particles_basin ${PROJECT_SOURCE_DIR}/samples/gridded/basin_model.txt")
set_tests_properties(python.particle_media_gridded PROPERTIES LABELS python TIMEOUT 120)
add_test(NAME python.mesh_to_geo_roundtrip
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mesh_roundtrip.sh ${Python3_EXECUTABLE} $<TARGET_FILE:hpmseis>
                 ${PROJECT_SOURCE_DIR} ${WORK}/roundtrip)
set_tests_properties(python.mesh_to_geo_roundtrip PROPERTIES LABELS python TIMEOUT 120)
# SU and SAC seismograms read by an independent numpy/struct reader (docs/formats.md).
add_executable(su_sac_fixture su_sac_fixture.cpp)
target_link_libraries(su_sac_fixture PRIVATE hpmseis_postproc hpmseis_warnings)
add_test(NAME python.su_sac_fixture COMMAND su_sac_fixture ${WORK}/su_sac)
set_tests_properties(python.su_sac_fixture PROPERTIES FIXTURES_SETUP su_sac LABELS python TIMEOUT 120)
add_test(NAME python.read_su_sac
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/read_su_sac.py ${WORK}/su_sac)
set_tests_properties(python.read_su_sac PROPERTIES FIXTURES_REQUIRED su_sac LABELS python TIMEOUT 120)

# ParaView series of each method (4 snapshots of the cli scene at h = 2 m, ~0.3 s per run), read
# by meshio / VTK's Python readers, and loaded in ParaView with pvbatch: steps, times, points,
# a finite vy with a peak near the measured 1.2-1.3e-3 m/s, and a screenshot of vy in ${WORK}.
# The pvbatch tests exit 77 (skipped) when ParaView is not installed (scripts/install-deps.sh).
set(SERIES_SCENE ${PROJECT_SOURCE_DIR}/tests/cli/scenes/small.toml)
foreach(case "hpm;particles;10000" "fdm;grid;10201" "fem;mesh;10201")
  list(GET case 0 method)
  list(GET case 1 name)
  list(GET case 2 points)
  set(dir ${WORK}/series_${method})
  add_test(NAME python.series_${method}_fixture
           COMMAND sh -c "rm -rf ${dir} && $<TARGET_FILE:hpmseis> run ${SERIES_SCENE} --method ${method} --out ${dir} -q --set output.snapshot_interval=0.01 --set particles.spacing=2 --set fdm.spacing=2 --set fem.element_size=2")
  set_tests_properties(python.series_${method}_fixture PROPERTIES FIXTURES_SETUP series_${method}
                       LABELS python ENVIRONMENT OMP_WAIT_POLICY=passive TIMEOUT 120)
  add_test(NAME python.meshio_reads_series_${method}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_series_meshio.py ${dir})
  set_tests_properties(python.meshio_reads_series_${method} PROPERTIES FIXTURES_REQUIRED series_${method}
                       LABELS python TIMEOUT 120)
  add_test(NAME python.pvbatch_series_${method}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_pvbatch.sh ${CMAKE_CURRENT_SOURCE_DIR}/pvbatch_series.py
                   ${dir}/snapshots/${name}.pvd --steps 4 --times 0,0.01,0.02,0.03 --time-tol 5e-4
                   --points ${points} --array velocity_m_per_s --component Y --nonzero --peak 5e-4,3e-3
                   --screenshot ${WORK}/series_${method}_vy.png --size 640x480)
  set_tests_properties(python.pvbatch_series_${method} PROPERTIES FIXTURES_REQUIRED series_${method}
                       LABELS "python;paraview" SKIP_RETURN_CODE 77 TIMEOUT 120)
endforeach()

# The P/S split of snapshots: div v in the P ring, curl v in the S ring of a full-space run,
# for each method's own derivative (900 m box at h = 2 m, one snapshot at 0.1 s).
foreach(method hpm fdm fem)
  add_test(NAME python.ps_split_${method}
           COMMAND sh -c "rm -rf ${WORK}/ps_${method} && $<TARGET_FILE:hpmseis> run ${PROJECT_SOURCE_DIR}/tests/cli/scenes/ps_split.toml --method ${method} --out ${WORK}/ps_${method} -q && ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_ps_split.py ${WORK}/ps_${method} 450 -450")
  set_tests_properties(python.ps_split_${method} PROPERTIES LABELS python ENVIRONMENT OMP_WAIT_POLICY=passive TIMEOUT 120)
endforeach()
# A run's SU and SAC files hold its CSV seismograms (independent reader layouts).
add_test(NAME python.run_writes_su_sac
         COMMAND sh -c "rm -rf ${WORK}/run_su_sac && $<TARGET_FILE:hpmseis> run ${PROJECT_SOURCE_DIR}/tests/cli/scenes/small.toml --out ${WORK}/run_su_sac -q --set 'output.seismogram_formats=[\"csv\",\"su\",\"sac\"]' && ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_run_su_sac.py ${WORK}/run_su_sac")
set_tests_properties(python.run_writes_su_sac PROPERTIES LABELS python ENVIRONMENT OMP_WAIT_POLICY=passive TIMEOUT 120)

# `hpmseis exact --half-space`: Lamb's problem at a surface receiver (Rayleigh arrival and H/V).
add_test(NAME python.exact_half_space_fixture
         COMMAND $<TARGET_FILE:hpmseis> exact ${PROJECT_SOURCE_DIR}/tests/cli/scenes/lamb_rayleigh.toml
                 --half-space --sample-interval 1e-4 --out ${WORK}/exact_half_space -q)
set_tests_properties(python.exact_half_space_fixture PROPERTIES FIXTURES_SETUP exact_half_space LABELS python TIMEOUT 120)
add_test(NAME python.exact_half_space_is_lamb
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_exact_half_space.py
                 ${WORK}/exact_half_space/exact/R250.csv)
set_tests_properties(python.exact_half_space_is_lamb PROPERTIES FIXTURES_REQUIRED exact_half_space LABELS python TIMEOUT 120)

# Receiver lines ([[receiver_line]]) and receiver quantities (acceleration, strain, pressure)
# for each method: names, places, columns with units, acceleration consistent with dv/dt,
# pressure = -K div u (every time step sampled).
foreach(method hpm fdm fem)
  add_test(NAME python.receiver_quantities_${method}
           COMMAND sh -c "rm -rf ${WORK}/rq_${method} && $<TARGET_FILE:hpmseis> run ${PROJECT_SOURCE_DIR}/tests/cli/scenes/receiver_quantities.toml --method ${method} --out ${WORK}/rq_${method} -q && ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_receiver_quantities.py ${WORK}/rq_${method}")
  set_tests_properties(python.receiver_quantities_${method} PROPERTIES LABELS python TIMEOUT 300
                       ENVIRONMENT OMP_WAIT_POLICY=passive)
endforeach()

# The pandas / numpy lines of docs/postproc.md on the receiver-quantities run's seismograms.
add_test(NAME python.python_recipes
         COMMAND sh -c "rm -rf ${WORK}/recipes && $<TARGET_FILE:hpmseis> run ${PROJECT_SOURCE_DIR}/tests/cli/scenes/receiver_quantities.toml --out ${WORK}/recipes -q --set time.duration=0.01 && ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_python_recipes.py ${WORK}/recipes")
set_tests_properties(python.python_recipes PROPERTIES LABELS python TIMEOUT 120 ENVIRONMENT OMP_WAIT_POLICY=passive)
