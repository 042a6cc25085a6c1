# Command-line behaviour: strict input errors (one message, exit 2, no output written),
# failure handling, thread reproducibility, and every sample scene as a smoke test.
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
set(SCENES ${CMAKE_CURRENT_SOURCE_DIR}/scenes)
set(WORK ${CMAKE_CURRENT_BINARY_DIR}/work)
set(HPMSEIS $<TARGET_FILE:hpmseis>)

# Every test here needs a TIMEOUT (checked at the end of this file, see tests/CMakeLists.txt).
cmake_language(DEFER CALL hpmseis_require_test_timeouts)

# A command-line test: 120 s unless set_tests_properties gives it more.
function(cli_test name)
  add_test(NAME cli.${name} COMMAND ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli ENVIRONMENT OMP_WAIT_POLICY=passive
                       TIMEOUT 120)
endfunction()

cli_test(exact_half_space_needs_box ${EXPECT} 2 "--half-space needs a .box. domain"
         --absent ${WORK}/exact_half_space_needs_box -- ${HPMSEIS} exact ${SCENES}/profile.toml --half-space --out ${WORK}/exact_half_space_needs_box)
cli_test(exact_half_space_receiver_not_on_surface ${EXPECT} 2 "receiver 'R1' at y = -300 m is not on the surface y = 0 m"
         --absent ${WORK}/exact_half_space_off_surface -- ${HPMSEIS} exact ${PROJECT_SOURCE_DIR}/samples/paper/paper_homogeneous.toml --half-space --out ${WORK}/exact_half_space_off_surface)
cli_test(active_region_margin_too_small ${EXPECT} 2 "hpm.active_region_margin.*must be >= 2 spacings"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set hpm.active_region_margin=1)
cli_test(active_region_margin_needs_region ${EXPECT} 2 "hpm.active_region_margin.*needs active_region = true"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set hpm.active_region=false --set hpm.active_region_margin=20)
# --version prints exactly the project's version; run --help names the command and its options.
cli_test(version ${EXPECT} 0 EMPTY --stdout "^hpmseis ${PROJECT_VERSION}$" -- ${HPMSEIS} --version)
cli_test(help ${EXPECT} 0 EMPTY --stdout "Usage: .*hpmseis run" --stdout "--out" --stdout "--set"
         --stdout "--method" --stdout "--resume" --stdout "--threads" -- ${HPMSEIS} run --help)
# A mistyped command names the closest one (CLI11 alone says "A subcommand is required").
cli_test(unknown_command_suggests ${EXPECT} 2 "'rnu' is not a hpmseis command. did you mean 'run'\\? \\(commands: run, particlize"
         -- ${HPMSEIS} rnu samples/fullspace_small.toml)
cli_test(unknown_plot_kind_suggests ${EXPECT} 2 "'hodgram' is not a kind of hpmseis plot. did you mean 'hodogram'\\?"
         -- ${HPMSEIS} plot hodgram out -o x.png)
cli_test(unknown_command_lists ${EXPECT} 2 "'simulate' is not a hpmseis command \\(commands: run, "
         -- ${HPMSEIS} simulate)
# --help of every command with examples, the manual page and the bash completion agree with
# the program; cmake --install installs them with the samples, and they work from there.
cli_test(help_man_completion ${CMAKE_CURRENT_SOURCE_DIR}/help_man_completion.sh ${HPMSEIS} ${PROJECT_SOURCE_DIR})
cli_test(install_tree ${CMAKE_CURRENT_SOURCE_DIR}/install_tree.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
         ${PROJECT_SOURCE_DIR} ${WORK}/install)
cli_test(dry_run_writes_nothing ${CMAKE_CURRENT_SOURCE_DIR}/dry_run.sh ${HPMSEIS} ${SCENES}/small.toml ${WORK}/dry_run)
set_tests_properties(cli.unknown_command_suggests cli.unknown_plot_kind_suggests cli.unknown_command_lists
                     PROPERTIES TIMEOUT 30)
set_tests_properties(cli.help_man_completion cli.install_tree cli.dry_run_writes_nothing PROPERTIES TIMEOUT 300)
# OpenMP's passive waiting is the default (hpmseis restarts itself once), the user's is kept.
add_test(NAME cli.omp_wait_policy_passive
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/wait_policy.sh ${HPMSEIS} ${SCENES}/small.toml ${WORK}/wait_policy)
set_tests_properties(cli.omp_wait_policy_passive PROPERTIES LABELS cli TIMEOUT 120)
cli_test(missing_scene_file ${EXPECT} 2 "does not exist" -- ${HPMSEIS} run ${SCENES}/nope.toml)
cli_test(unknown_key ${EXPECT} 2 "--set material.0.vss=3: material.0.vss: unknown key in \\[\\[material\\]\\] 0 \\(did you mean 'vs'\\?\\)"
         --absent ${WORK}/unknown_key -- ${HPMSEIS} run ${SCENES}/small.toml --out ${WORK}/unknown_key --set material.0.vss=3)
cli_test(unknown_table ${EXPECT} 2 "--set foo.bar=1: foo: unknown table \\[foo\\] in the scene"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set foo.bar=1)
cli_test(missing_required_key ${EXPECT} 2 "missing_spacing.toml:[0-9]+:[0-9]+: \\[particles\\] lacks the required key 'spacing'"
         -- ${HPMSEIS} run ${SCENES}/missing_spacing.toml)
cli_test(wrong_type ${EXPECT} 2 "material.0.vp: expected a number, found a string"
         -- ${HPMSEIS} run ${SCENES}/small.toml "--set=material.0.vp=\"fast\"")
cli_test(vp_not_positive ${EXPECT} 2 "vp = -4000 m/s. the P-wave speed must be > 0"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set material.0.vp=-4000)
cli_test(rho_not_positive ${EXPECT} 2 "rho = 0 kg/m\\^3. the density must be > 0"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set material.0.rho=0)
cli_test(vs_negative ${EXPECT} 2 "vs = -1 m/s. the S-wave speed must be >= 0"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set material.0.vs=-1)
cli_test(vs_not_below_vp ${EXPECT} 2 "vs = 4500 m/s is not below vp = 4000 m/s"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set material.0.vs=4500)
cli_test(dt_above_limit ${EXPECT} 2 "--set time.dt=4e-4: time.dt: dt = 0.0004 s exceeds the stability limit 0.00031671. s of this particle set .* fourth-order time scheme: dt <= sqrt.12. / omega_max"
         --absent ${WORK}/dt_above_limit -- ${HPMSEIS} run ${SCENES}/small.toml --out ${WORK}/dt_above_limit --set time.dt=4e-4)
cli_test(dt_above_limit_verlet ${EXPECT} 2 "--set time.dt=3e-4: time.dt: dt = 0.0003 s exceeds the stability limit 0.00018285. s"
         --absent ${WORK}/dt_above_limit_verlet -- ${HPMSEIS} run ${SCENES}/small.toml --out ${WORK}/dt_above_limit_verlet --set time.dt=3e-4 "--set=time.scheme=\"verlet\"")
cli_test(spacing_does_not_divide ${EXPECT} 2 "--set particles.spacing=0.7: particles.spacing: 0.7 m does not divide the box x-extent 200 m"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set particles.spacing=0.7)
cli_test(source_outside ${EXPECT} 2 "source.0.position: the source at \\(300, -100.6\\) m lies outside the domain"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set "source.0.position=[300.0, -100.6]")
cli_test(direction_not_unit ${EXPECT} 2 "source.0.direction: must be a unit vector"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set "source.0.direction=[1.0, 1.0]")
cli_test(set_index_out_of_range ${EXPECT} 2 "'source' has only 1 entries"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set source.3.f0=10)
cli_test(toml_syntax_error ${EXPECT} 2 "bad_syntax.toml:3:[0-9]+: TOML syntax error"
         -- ${HPMSEIS} run ${CMAKE_CURRENT_SOURCE_DIR}/scenes/bad_syntax.toml)
cli_test(sponge_too_thin ${EXPECT} 2 "boundary.width: 3 m is less than 5 spacings \\(particles.spacing = 1 m\\)"
         -- ${HPMSEIS} run ${SCENES}/small.toml "--set=boundary.absorbing=[\"left\"]" --set boundary.width=3)
cli_test(unknown_method ${EXPECT} 2 "--method xyz: unknown method"
         -- ${HPMSEIS} run ${SCENES}/small.toml --method xyz)

# Out-of-range and overflowing values: one error, never a crash (found in review).
cli_test(huge_index ${EXPECT} 2 "'source' has only 1 entries"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set source.99999999999999999999999.f0=1)
cli_test(negative_index ${EXPECT} 2 "give an index from 0"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set source.-1.f0=1)
cli_test(replace_table ${EXPECT} 2 "'material.0' is a table. set one of its keys"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set material.0=1)
cli_test(invalid_toml_value ${EXPECT} 2 "is not a valid TOML value"
         -- ${HPMSEIS} run ${SCENES}/small.toml "--set=source.0.position=[1e400, 0]")
cli_test(too_many_threads ${EXPECT} 2 "--threads 100000: use 1 to"
         -- ${HPMSEIS} run ${SCENES}/small.toml --threads 100000)
cli_test(duration_too_long ${EXPECT} 2 "time.duration: .*(after the end|hpmseis runs at most)"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set time.duration=1e300)
cli_test(run_too_many_steps ${EXPECT} 2 "time.duration: duration = 1e\\+07 s .* hpmseis runs at most 1e\\+09 steps"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set time.duration=1e7)
cli_test(sample_interval_huge ${EXPECT} 2 "output.sample_interval: 858993 s .* puts the Nyquist frequency below"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set output.sample_interval=858993.4594)
add_test(NAME cli.snapshot_interval_longer_than_run
         COMMAND sh -c "rm -rf ${WORK}/snap_long && ${HPMSEIS} run ${SCENES}/small.toml --out ${WORK}/snap_long -q --set output.snapshot_interval=6e5 && test $(ls ${WORK}/snap_long/snapshots/*.vtu | wc -l) -eq 1")
set_tests_properties(cli.snapshot_interval_longer_than_run PROPERTIES LABELS cli TIMEOUT 120)
cli_test(factor_out_of_range ${EXPECT} 2 "hpm.artificial_force_factor: must lie in .0, 10."
         -- ${HPMSEIS} run ${SCENES}/small.toml --set hpm.artificial_force_factor=1e300)
cli_test(vp_absurd ${EXPECT} 2 "material.0.vp: vp = 1e\\+200 m/s is above"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set material.0.vp=1e200 --set material.0.vs=1e199)
cli_test(rho_tiny ${EXPECT} 2 "material.0.rho: rho = 1e-300 kg/m\\^3 lies outside"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set material.0.rho=1e-300)
cli_test(nan_in_toml ${EXPECT} 2 "material.0.vp: must be a finite number"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set material.0.vp=nan)
cli_test(t0_absurd ${EXPECT} 2 "source.0.t0: t0 = 1e\\+300 s is beyond"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set source.0.t0=1e300)
cli_test(source_unresolved ${EXPECT} 2 "source.0.f0: f0 = 20000 Hz has wavelengths down to .* shorter than two spacings \\(particles.spacing"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set source.0.f0=20000)
cli_test(dt_at_limit ${EXPECT} 2 "time.dt: dt = 0.000316 s is within 1 % of the stability limit"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set time.dt=3.16e-4)
cli_test(dt_at_limit_verlet ${EXPECT} 2 "time.dt: dt = 0.000182 s is within 1 % of the stability limit"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set time.dt=1.82e-4 "--set=time.scheme=\"verlet\"")
cli_test(safety_at_limit ${EXPECT} 2 "time.safety: must lie in .0, 0.99.: the default dt is safety x the stability limit"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set time.safety=1.0)
cli_test(safety_with_dt ${EXPECT} 2 "time.safety: has no effect when time.dt is given"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set time.dt=1e-4 --set time.safety=0.5)
cli_test(time_scheme_unknown ${EXPECT} 2 "time.scheme: 'rk4': use .auto. .the default: fourth_order for HPM where it applies."
         -- ${HPMSEIS} run ${SCENES}/small.toml "--set=time.scheme=\"rk4\"")
cli_test(time_scheme_fourth_order_fdm ${EXPECT} 2 "is implemented for HPM only .this grid steps with Stormer-Verlet."
         -- ${HPMSEIS} run ${SCENES}/small.toml --method fdm "--set=time.scheme=\"fourth_order\"")
cli_test(time_scheme_fourth_order_cpml ${EXPECT} 2 "time.scheme: .fourth_order. does not work with hpm.absorber = .cpml. yet"
         -- ${HPMSEIS} run ${SCENES}/lamb_rayleigh.toml "--set=time.scheme=\"fourth_order\"" --set hpm.absorber=cpml)
cli_test(compare_negative_shift ${EXPECT} 2 "--max-shift -1: must lie between 0"
         -- ${HPMSEIS} compare ${SCENES}/../reference/R.csv ${SCENES}/../reference/R.csv --max-shift -1)
cli_test(compare_huge_shift ${EXPECT} 2 "--max-shift 1e\\+09: must lie between 0"
         -- ${HPMSEIS} compare ${SCENES}/../reference/R.csv ${SCENES}/../reference/R.csv --max-shift 1e9)
cli_test(exact_tiny_interval ${EXPECT} 2 "--sample-interval 1e-15 s gives"
         -- ${HPMSEIS} exact ${SCENES}/small.toml --sample-interval 1e-15 --out ${WORK}/exact_tiny)
# Output paths that cannot be written are bad input (2), found before any work, not a failed run.
cli_test(exact_out_is_a_file ${EXPECT} 2 "--out .*expect.sh: a file of that name exists, so it cannot be the output directory"
         -- ${HPMSEIS} exact ${SCENES}/small.toml --out ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
cli_test(particlize_out_is_a_file ${EXPECT} 2 "--out .*expect.sh: a file of that name exists, so it cannot be the output directory"
         -- ${HPMSEIS} particlize ${SCENES}/small.toml --out ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
cli_test(run_out_is_a_file ${EXPECT} 2 "--out .*expect.sh: a file of that name exists, so it cannot be the output directory"
         -- ${HPMSEIS} run ${SCENES}/small.toml --out ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
cli_test(run_out_below_a_file ${EXPECT} 2 "--out .*expect.sh/run: cannot create the output directory: '.*expect.sh' is a file"
         -- ${HPMSEIS} run ${SCENES}/small.toml --out ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh/run)
cli_test(profile_out_dir_missing ${EXPECT} 2 "--out .*/nodir/x.csv: the directory '.*/nodir' does not exist. create it first"
         --absent ${WORK}/nodir -- ${HPMSEIS} profile ${SCENES}/tiny_dem.asc --from 500001,5000015 --to 500025,5000015 --step 5 --out ${WORK}/nodir/x.csv)
cli_test(profile_out_is_a_directory ${EXPECT} 2 "--out .*: is a directory. give a file name"
         -- ${HPMSEIS} profile ${SCENES}/tiny_dem.asc --from 500001,5000015 --to 500025,5000015 --step 5 --out ${SCENES})
cli_test(readonly_output_paths ${CMAKE_CURRENT_SOURCE_DIR}/readonly_out.sh ${HPMSEIS} ${SCENES}/small.toml
         ${SCENES}/tiny_dem.asc ${WORK}/readonly)
set_tests_properties(cli.run_out_is_a_file cli.run_out_below_a_file cli.profile_out_dir_missing
                     cli.profile_out_is_a_directory cli.readonly_output_paths
                     PROPERTIES TIMEOUT 60)

# Geometry input errors: one message naming the file and line (or gmsh entity), exit 2, no output.
foreach(cmd run particlize)
  cli_test(${cmd}_profile_nan ${EXPECT} 2 "nan_profile.csv:4: distance 200 and elevation nan must be finite"
           --absent ${WORK}/${cmd}_bad -- ${HPMSEIS} ${cmd} ${SCENES}/profile.toml --out ${WORK}/${cmd}_bad --set domain.file=nan_profile.csv)
endforeach()
cli_test(profile_duplicate_distance ${EXPECT} 2 "dup_profile.csv:4: distance 100 m is equal to the previous point's 100 m \\(line 3\\)"
         --absent ${WORK}/p_dup -- ${HPMSEIS} particlize ${SCENES}/profile.toml --out ${WORK}/p_dup --set domain.file=dup_profile.csv)
cli_test(profile_missing_file ${EXPECT} 2 "domain.file: '.*nope.csv' does not exist"
         -- ${HPMSEIS} particlize ${SCENES}/profile.toml --set domain.file=nope.csv)
cli_test(profile_bottom_above_terrain ${EXPECT} 2 "domain.bottom = 10 m is not below the terrain"
         --absent ${WORK}/p_bot -- ${HPMSEIS} particlize ${SCENES}/profile.toml --out ${WORK}/p_bot --set domain.bottom=10)
cli_test(profile_spacing_too_coarse ${EXPECT} 2 "particles.spacing = 20 m is too coarse .* <= 16.6667 m"
         -- ${HPMSEIS} particlize ${SCENES}/profile.toml --set particles.spacing=20)
cli_test(interface_crosses_surface ${EXPECT} 2 "crossing_interface.csv:2: the interface at distance 100 m is at 30 m, not below the free surface"
         --absent ${WORK}/p_if -- ${HPMSEIS} particlize ${SCENES}/profile.toml --out ${WORK}/p_if
         "--set=interface=[{file = \"crossing_interface.csv\", material = \"rock\"}]")
cli_test(gmsh_unknown_material ${EXPECT} 2 "gmsh_unnamed.geo: physical surface group 3 is named 'granite', which is not a scene material \\(rock\\)"
         --absent ${WORK}/g_mat -- ${HPMSEIS} particlize ${SCENES}/gmsh.toml --out ${WORK}/g_mat)

# Bad input found by fuzzing and its review (docs/bad_input.md): one error, never a crash or hang.
cli_test(non_ascii_outside_string ${EXPECT} 2 "--set title=.*: a non-ASCII character outside a string or comment"
         -- ${HPMSEIS} particlize ${SCENES}/small.toml "--set=title=été")
cli_test(non_ascii_after_backslash ${EXPECT} 2 "non_ascii_title.toml:4:1: a non-ASCII character right after a backslash"
         -- ${HPMSEIS} particlize ${SCENES}/non_ascii_title.toml)
cli_test(receiver_name_too_long ${EXPECT} 2 "receiver.0.name: the name has 201 characters. at most 200"
         -- ${HPMSEIS} particlize ${SCENES}/small.toml --set receiver.0.name=rrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrrr)
cli_test(profile_points_too_close ${EXPECT} 2 "close_profile.csv:4: distance 100 m is only 1e-07 m after the previous point's 100 m \\(line 3\\)"
         -- ${HPMSEIS} particlize ${SCENES}/profile.toml --set domain.file=close_profile.csv)
cli_test(profile_file_is_folder ${EXPECT} 2 "domain.file: '/' is not a regular file"
         -- ${HPMSEIS} particlize ${SCENES}/profile.toml --set "domain.file=\"/\"")
cli_test(gmsh_sleep_refused ${EXPECT} 2 "gmsh_sleep.geo: the .geo script uses 'Sleep'"
         -- ${HPMSEIS} particlize ${SCENES}/gmsh.toml --set domain.file=gmsh_sleep.geo)
# gmsh 4.8's parser dies with SIGFPE on an integer '%' by zero (fuzz finding 10): the script is
# read once in a child process first, so this is one error, not a crash.
cli_test(gmsh_crash_in_parser_is_an_error ${EXPECT} 2 "gmsh_modulo_zero.geo: gmsh 4.8 crashes while reading this script .signal 8"
         -- ${HPMSEIS} particlize ${SCENES}/gmsh.toml --set domain.file=gmsh_modulo_zero.geo)
cli_test(gmsh_curve_loop_crosses_itself ${EXPECT} 2 "gmsh_bowtie.geo: the boundary of surface 1 crosses itself \\(curve 1 crosses curve 3\\)"
         -- ${HPMSEIS} particlize ${SCENES}/gmsh.toml --set domain.file=gmsh_bowtie.geo)
# Sources and wavelets: a run with an explosion and a double couple with a file wavelet, and
# one clear error per kind of bad input.
cli_test(moment_sources_run sh -c "rm -rf ${WORK}/moment && ${HPMSEIS} run ${SCENES}/moment.toml --out ${WORK}/moment -q && grep -q 'moment tensor Mxx -4.33013e+08, Myy 4.33013e+08, Mxy 2.5e+08' ${WORK}/moment/run.log && grep -q 'wavelet file .*ok_wavelet.csv (241 samples' ${WORK}/moment/run.log")
cli_test(unknown_wavelet ${EXPECT} 2 "source.0.wavelet: unknown wavelet \"mexican_hat\". use \"ricker\", \"gaussian\", \"gaussian_derivative\" or \"file\""
         -- ${HPMSEIS} run ${SCENES}/small.toml --set source.0.wavelet=mexican_hat)
cli_test(moment_wrong_size ${EXPECT} 2 "source.0.moment: expected 3 numbers \\[Mxx, Myy, Mxy\\] in N m/m, found 2 element"
         --absent ${WORK}/moment_size -- ${HPMSEIS} run ${SCENES}/moment.toml --out ${WORK}/moment_size --set source.0.type=moment "--set=source.0.moment=[1.0e9, 2.0e9]")
cli_test(explosion_with_direction ${EXPECT} 2 "source.0.direction: source type \"explosion\" has no direction"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set source.0.type=explosion --set source.0.moment=1e9)
cli_test(double_couple_needs_angle ${EXPECT} 2 "source.. 0 lacks the required key 'fault_angle' .angle of the fault plane"
         -- ${HPMSEIS} run ${SCENES}/moment.toml --set source.0.type=double_couple)
cli_test(force_with_moment ${EXPECT} 2 "source.0.moment: source type \"force\" has a direction and an amplitude, not a moment"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set source.0.moment=1e9)
cli_test(wavelet_file_missing ${EXPECT} 2 "source.1.wavelet_file: '.*nope.csv' does not exist"
         -- ${HPMSEIS} run ${SCENES}/moment.toml --set source.1.wavelet_file=nope.csv)
cli_test(wavelet_file_times_back ${EXPECT} 2 "back_wavelet.csv:3: time 0.001 s is not after the previous 0.001 s"
         -- ${HPMSEIS} run ${SCENES}/moment.toml --set source.1.wavelet_file=back_wavelet.csv)
cli_test(wavelet_file_with_f0 ${EXPECT} 2 "source.1.f0: a wavelet file has no f0"
         -- ${HPMSEIS} run ${SCENES}/moment.toml --set source.1.f0=50)
cli_test(fdm_moment_near_edge ${EXPECT} 2 "source 0: a moment source at \\(1, -100.6\\) m must lie at least 2 grid spacings \\(2 m\\) inside the FDM grid"
         -- ${HPMSEIS} run ${SCENES}/moment.toml --method fdm "--set=source.0.position=[1.0, -100.6]")
cli_test(exact_refuses_file_wavelet ${EXPECT} 2 "source.1.wavelet: the exact solutions are implemented for the Ricker wavelet only"
         -- ${HPMSEIS} exact ${SCENES}/moment.toml --out ${WORK}/exact_file_wavelet)
# [initial_wave]: the samples run it (sample.rayleigh_over_hill); bad input gets one error.
cli_test(initial_wave_unknown_type ${EXPECT} 2 "initial_wave.type: 'love': use \"rayleigh\""
         -- ${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/sources/rayleigh_over_hill.toml --set initial_wave.type=love)
cli_test(initial_wave_not_flat ${EXPECT} 2 "the free surface is not flat under the packet"
         --absent ${WORK}/iw_flat -- ${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/sources/rayleigh_over_hill.toml --out ${WORK}/iw_flat --set initial_wave.x0=500)
cli_test(initial_wave_fdm ${EXPECT} 2 "\\[initial_wave\\] is implemented for HPM"
         -- ${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/sources/rayleigh_over_hill.toml --method fem)
cli_test(sponge_wider_than_domain ${EXPECT} 2 "boundary.width_wavelengths: the sponge is 800 m wide \\(10 dominant P wavelengths of 80 m\\), as wide as the domain is across"
         -- ${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/paper_fig7/paper_fig7.toml --set boundary.width_wavelengths=10)
cli_test(sponge_width_twice ${EXPECT} 2 "boundary.width_wavelengths: give the sponge width either in m"
         -- ${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/paper_fig7/paper_fig7.toml --set boundary.width=100 --set boundary.width_wavelengths=2)
cli_test(material_artificial_force sh -c "rm -rf ${WORK}/mat_ehat && ${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/gmsh/two_layers.toml --out ${WORK}/mat_ehat -q --set time.duration=0.005 --set material.1.artificial_force=1.0 --set hpm.stabiliser=kondo && grep -q 'E_hat per material: rock 0.5 E, sediment 1 E' ${WORK}/mat_ehat/run.log")
# stabiliser = "auto": dispersion-free for rock, Kondo's where a material's vp/vs exceeds 1.90
# (negative transverse pair stiffness) or an artificial_force is given, and the banner says why;
# an explicit "dispersion_free" on such a material warns.
cli_test(stabiliser_auto_soft_material sh -c "${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/gmsh/two_layers.toml --out ${WORK}/stab_auto --dry-run | grep -q \"stabiliser   kondo, the paper's artificial force (auto: material 'sediment' (vp/vs 3) has vp/vs above 1.90\" && ${HPMSEIS} run ${SCENES}/small.toml --out ${WORK}/stab_auto2 --dry-run | grep -q 'stabiliser   dispersion_free: .*(auto: every material has vp/vs <= 1.90)' && ${HPMSEIS} run ${SCENES}/small.toml --out ${WORK}/stab_auto3 --dry-run --set hpm.artificial_force=0.4 | grep -q 'stabiliser   kondo, the paper.s artificial force (auto: an artificial_force is given)'")
cli_test(stabiliser_dispersion_free_warns_soft sh -c "${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/gmsh/two_layers.toml --out ${WORK}/stab_df --dry-run --set hpm.stabiliser=dispersion_free | grep -q \"warning      --set hpm.stabiliser=dispersion_free: hpm.stabiliser: .dispersion_free. with material 'sediment' (vp/vs 3): above vp/vs 1.90 its transverse pair stiffness is negative\"")
cli_test(material_artificial_force_needs_kondo ${EXPECT} 2
         "material.1.artificial_force: applies to hpm.stabiliser = .kondo. only .*add stabiliser = .kondo. to \\[hpm\\]"
         -- ${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/gmsh/two_layers.toml --set material.1.artificial_force=1.0
            --set hpm.stabiliser=dispersion_free)
cli_test(material_artificial_force_range ${EXPECT} 2 "material.1.artificial_force: E_hat / E of this material must lie in .0, 10."
         -- ${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/gmsh/two_layers.toml --set material.1.artificial_force=-1)
# Gridded models ([[material]] grid): one error for a grid that misses part of the domain, in
# every method, and for vp given with a grid.
foreach(method hpm fdm fem)
  cli_test(grid_not_covering_domain_${method} ${EXPECT} 2 "material 'basin_and_bedrock': .*basin_model.txt: the gridded model covers x in .0, 1600. m and y in .-600, 0. m, but its material is needed at .1[0-9.]+, -[0-9.]+. m. extend the grid"
           --absent ${WORK}/grid_cover_${method} -- ${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/gridded/basin.toml --method ${method} --out ${WORK}/grid_cover_${method} --set domain.xmax=1700 --set fem.element_size=4)
endforeach()
cli_test(grid_with_vp ${EXPECT} 2 "material.0.vp: vp is given with grid"
         -- ${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/gridded/basin.toml --set material.0.vp=3000)
cli_test(grid_file_missing ${EXPECT} 2 "material.0.grid: '.*nope.txt' does not exist"
         -- ${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/gridded/basin.toml --set material.0.grid=nope.txt)
cli_test(grid_exact_refuses ${EXPECT} 2 "material.0.grid: the exact solution is for a homogeneous medium"
         -- ${HPMSEIS} exact ${PROJECT_SOURCE_DIR}/samples/gridded/basin.toml --out ${WORK}/grid_exact)
# FDM C-PML: one error for an unknown absorber; a run says what it absorbs with and that the
# energy balance is not checked.
cli_test(fdm_unknown_absorber ${EXPECT} 2 "fdm.absorber: 'pml': use \"sponge\" .* or \"cpml\""
         -- ${HPMSEIS} run ${SCENES}/small.toml --method fdm --set fdm.absorber=pml)
cli_test(fdm_cpml_run sh -c "rm -rf ${WORK}/fdm_cpml && ${HPMSEIS} run ${SCENES}/small.toml --method fdm --out ${WORK}/fdm_cpml -q --set fdm.absorber=cpml --set 'boundary.absorbing=[\"left\", \"right\", \"bottom\"]' --set boundary.width=30 && grep -q 'C-PML        30 m wide' ${WORK}/fdm_cpml/run.log && grep -q 'balance not checked: the C-PML' ${WORK}/fdm_cpml/run.log && grep -q '\"energy_drift\": null' ${WORK}/fdm_cpml/summary.json")
# HPM C-PML (experimental): one error for a gmsh model, the banner of a run.
cli_test(hpm_cpml_refuses_gmsh ${EXPECT} 2 "hpm.absorber = \"cpml\" needs straight absorbing sides"
         -- ${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/gmsh/two_layers.toml --set hpm.absorber=cpml)
cli_test(hpm_unknown_absorber ${EXPECT} 2 "hpm.absorber: 'pml': use \"sponge\" .default. or \"cpml\""
         -- ${HPMSEIS} run ${SCENES}/small.toml --set hpm.absorber=pml)
cli_test(hpm_cpml_run sh -c "rm -rf ${WORK}/hpm_cpml && ${HPMSEIS} run ${SCENES}/small.toml --out ${WORK}/hpm_cpml -q --set hpm.absorber=cpml --set 'boundary.absorbing=[\"left\", \"right\", \"bottom\"]' --set boundary.width=30 && grep -q 'C-PML        30 m wide' ${WORK}/hpm_cpml/run.log && grep -q 'balance not checked: the C-PML' ${WORK}/hpm_cpml/run.log")
cli_test(unknown_surface_mode ${EXPECT} 2 "particles.surface: 'smooth': use \"fitted\" .*\"staircase\" .*\"conforming\""
         --absent ${WORK}/p_surf -- ${HPMSEIS} particlize ${SCENES}/profile.toml --out ${WORK}/p_surf --set particles.surface=smooth)
cli_test(receiver_not_above_surface ${EXPECT} 2 "receiver.0.position: on_surface = true, but no free surface lies above x = 500 m"
         -- ${HPMSEIS} particlize ${SCENES}/profile.toml "--set=receiver.0.position=[500.0, 0.0]")

add_test(NAME cli.threads_bitwise_identical
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/threads_identical.sh ${HPMSEIS} ${SCENES}/small.toml ${WORK}/threads)
add_test(NAME cli.blowup_leaves_valid_outputs
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blowup_outputs_valid.sh ${HPMSEIS} ${SCENES}/unstable.toml ${WORK}/blowup)
set_tests_properties(cli.threads_bitwise_identical cli.blowup_leaves_valid_outputs PROPERTIES LABELS cli
                     TIMEOUT 300)

# The active region changes no bit: the hill of the paper's Fig. 7 (staircase, conforming and
# fitted surfaces, sponge on three sides) at h = 4 m, and the cli scene with finite strain, E_hat = 0.
cli_test(active_region_bitwise_hill ${CMAKE_CURRENT_SOURCE_DIR}/active_region_bitwise.sh ${HPMSEIS}
         ${PROJECT_SOURCE_DIR}/samples/paper_fig7/paper_fig7.toml ${WORK}/active_region_hill
         --set particles.spacing=4 --set particles.surface=staircase --set source.0.f0=20
         --set time.duration=0.12
         --set output.snapshot_interval=0.04 "--set=output.snapshot_fields=[\"velocity\",\"displacement\",\"divergence\",\"curl\"]")
cli_test(active_region_bitwise_conforming ${CMAKE_CURRENT_SOURCE_DIR}/active_region_bitwise.sh ${HPMSEIS}
         ${PROJECT_SOURCE_DIR}/samples/paper_fig7/paper_fig7.toml ${WORK}/active_region_conforming
         --set particles.spacing=4 --set particles.surface=conforming --set source.0.f0=20
         --set time.duration=0.12 --set output.snapshot_interval=0.04)
cli_test(active_region_bitwise_fitted ${CMAKE_CURRENT_SOURCE_DIR}/active_region_bitwise.sh ${HPMSEIS}
         ${PROJECT_SOURCE_DIR}/samples/paper_fig7/paper_fig7.toml ${WORK}/active_region_fitted
         --set particles.spacing=4 --set particles.surface=fitted --set source.0.f0=20
         --set time.duration=0.12 --set output.snapshot_interval=0.04)
cli_test(active_region_bitwise_finite_strain ${CMAKE_CURRENT_SOURCE_DIR}/active_region_bitwise.sh ${HPMSEIS}
         ${SCENES}/small.toml ${WORK}/active_region_small --set hpm.nonlinear=true
         --set hpm.stabiliser=kondo --set hpm.artificial_force=0 --set output.snapshot_interval=0.01)

# Every sample runs as shipped (its whole duration) and clean: exit 0, every receiver records
# motion, and no warning except those the scene documents on purpose ("# expected warning
# (METHOD): ..." comments), each of which must occur (sample_runs_clean.py).
set(SAMPLE_CHECK ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/sample_runs_clean.py ${HPMSEIS})
file(GLOB_RECURSE SAMPLES ${PROJECT_SOURCE_DIR}/samples/*.toml)
foreach(sample ${SAMPLES})
  get_filename_component(stem ${sample} NAME_WE)
  add_test(NAME sample.${stem} COMMAND ${SAMPLE_CHECK} ${sample} ${WORK}/sample_${stem})
  set_tests_properties(sample.${stem} PROPERTIES LABELS sample ENVIRONMENT OMP_WAIT_POLICY=passive
                       TIMEOUT 900)
endforeach()

add_test(NAME cli.particlize_writes_particles
         COMMAND sh -c "rm -rf ${WORK}/particlize && ${HPMSEIS} particlize ${SCENES}/small.toml --out ${WORK}/particlize -q && test -s ${WORK}/particlize/particles.vtu && ! test -e ${WORK}/particlize/particles.vtp && grep -q '\"n_particles\": 40000' ${WORK}/particlize/particlize.json && grep -q '\"n_free_surface\": 796' ${WORK}/particlize/particlize.json")
set_tests_properties(cli.particlize_writes_particles PROPERTIES LABELS cli TIMEOUT 120)
# particlize and run sent to one directory keep each other's files (its own particlize.json).
cli_test(particlize_keeps_run ${CMAKE_CURRENT_SOURCE_DIR}/particlize_keeps_run.sh ${HPMSEIS}
         ${SCENES}/small.toml ${WORK}/particlize_keeps_run)
set_tests_properties(cli.particlize_keeps_run PROPERTIES TIMEOUT 120)

# The reference solvers through the command line: their input errors, and one run of each
# method on the same scene whose outputs share one layout (compared pairwise with `compare`).
cli_test(fdm_refuses_profile ${EXPECT} 2 "domain.type = \"profile\": --method fdm models a box only"
         --absent ${WORK}/fdm_profile -- ${HPMSEIS} run ${SCENES}/profile.toml --method fdm --out ${WORK}/fdm_profile)
cli_test(fdm_spacing_not_divisor ${EXPECT} 2 "fdm.spacing: 0.7 m does not divide the box's x extent 200 m"
         -- ${HPMSEIS} run ${SCENES}/small.toml --method fdm --set fdm.spacing=0.7)
cli_test(fdm_bad_order ${EXPECT} 2 "fdm.order: 3: use 2 or 4"
         -- ${HPMSEIS} run ${SCENES}/small.toml --method fdm --set fdm.order=3)
cli_test(fdm_dt_above_limit ${EXPECT} 2 "time.dt: dt = 0.001 s exceeds the stability limit .* of this grid"
         -- ${HPMSEIS} run ${SCENES}/small.toml --method fdm --set time.dt=1e-3)
cli_test(fem_bad_element_size ${EXPECT} 2 "fem.element_size: must be > 0 m"
         -- ${HPMSEIS} run ${SCENES}/small.toml --method fem --set fem.element_size=-1)
cli_test(fem_dt_above_limit ${EXPECT} 2 "time.dt: dt = 0.001 s exceeds the stability limit .* of this mesh"
         -- ${HPMSEIS} run ${SCENES}/small.toml --method fem --set time.dt=1e-3)
add_test(NAME cli.three_methods_one_layout
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/three_methods.sh ${HPMSEIS} ${SCENES}/small.toml ${WORK}/three ${Python3_EXECUTABLE})
set_tests_properties(cli.three_methods_one_layout PROPERTIES LABELS cli ENVIRONMENT OMP_WAIT_POLICY=passive
                     TIMEOUT 300)
# Committed docs, samples and benchmark records hold no machine paths and cite no private notes.
cli_test(docs_have_no_machine_paths ${CMAKE_CURRENT_SOURCE_DIR}/docs_checks.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.docs_have_no_machine_paths PROPERTIES SKIP_RETURN_CODE 77)

# The README's DEM tour: the DEM shipped in Debian -> GeoTIFF -> hpmseis profile -> particlize
# -> run -> plot hodogram, with the README's commands (~15 s).
add_test(NAME sample.readme_dem_tour
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dem_tour.sh ${HPMSEIS} ${Python3_EXECUTABLE}
                 ${PROJECT_SOURCE_DIR} ${WORK}/dem_tour)
set_tests_properties(sample.readme_dem_tour PROPERTIES LABELS sample ENVIRONMENT OMP_WAIT_POLICY=passive
                     TIMEOUT 300)

# The samples the reference solvers apply to (FDM: boxes; FEM: every domain type), whole, as
# above. Where the sample's own resolution would make the reference run minutes (FEM on the
# hill, the gmsh model, the basin and the terrain; FDM on the basin), the test coarsens its
# grid or mesh and declares the resolution warnings that this causes (--expect-warning).
set(COARSE_S "fewer than 15 points per S wavelength")
set(COARSE_R "per minimum Rayleigh wavelength are fewer than the 30 the FEM surface")
function(sample_method_test method stem file)
  cmake_parse_arguments(PARSE_ARGV 3 arg "" "" "SET;EXPECT")
  set(extra "")
  foreach(w IN LISTS arg_EXPECT)
    list(APPEND extra --expect-warning "${w}")
  endforeach()
  list(APPEND extra --method ${method})
  foreach(kv IN LISTS arg_SET)
    list(APPEND extra --set ${kv})
  endforeach()
  add_test(NAME sample.${method}.${stem}
           COMMAND ${SAMPLE_CHECK} ${PROJECT_SOURCE_DIR}/${file} ${WORK}/sample_${method}_${stem} ${extra})
  set_tests_properties(sample.${method}.${stem} PROPERTIES LABELS sample
                       ENVIRONMENT OMP_WAIT_POLICY=passive TIMEOUT 900)
endfunction()
sample_method_test(fdm paper_fig2 samples/paper_fig2.toml)
sample_method_test(fdm fullspace_small samples/fullspace_small.toml)
sample_method_test(fdm basin samples/gridded/basin.toml SET fdm.spacing=2 EXPECT "${COARSE_S}")
sample_method_test(fem paper_fig7 samples/paper_fig7/paper_fig7.toml SET fem.element_size=2
                   EXPECT "${COARSE_S}" "${COARSE_R}")
sample_method_test(fem two_layers samples/gmsh/two_layers.toml SET fem.element_size=4
                   EXPECT "${COARSE_S}" "${COARSE_R}")
sample_method_test(fem jacksboro_crossmtn samples/terrain/jacksboro_crossmtn.toml
                   SET fem.element_size=10 EXPECT "${COARSE_R}")
sample_method_test(fem basin samples/gridded/basin.toml SET fem.element_size=4 EXPECT "${COARSE_S}")
# Every method says when the sponge covers a source or a receiver.
foreach(method hpm fdm fem)
  add_test(NAME cli.${method}_warns_source_in_sponge
           COMMAND sh -c "${HPMSEIS} run ${SCENES}/small.toml --method ${method} --out ${WORK}/sponge_warn_${method} --overwrite --set 'boundary.absorbing=[\"left\"]' --set boundary.width=30 --set 'source.0.position=[5.0, -100.0]' --set 'receiver.0.position=[10.0, -70.0]' -q && grep -q \"source 0 lies inside the sponge\" ${WORK}/sponge_warn_${method}/run.log && grep -q \"receiver 'A' lies inside the sponge\" ${WORK}/sponge_warn_${method}/run.log")
  set_tests_properties(cli.${method}_warns_source_in_sponge PROPERTIES LABELS cli ENVIRONMENT OMP_WAIT_POLICY=passive
                       TIMEOUT 120)
endforeach()
# A run killed with SIGKILL (inside a snapshot write) leaves a loadable series, seismograms and
# summary.json; each method, as they share the series writer. ~6 s each.
foreach(method hpm fdm fem)
  add_test(NAME cli.kill_${method}_leaves_valid_series
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/kill_series_valid.sh ${HPMSEIS} ${SCENES}/small.toml
                   ${WORK}/kill_${method} ${method} ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(cli.kill_${method}_leaves_valid_series PROPERTIES LABELS cli
                       ENVIRONMENT OMP_WAIT_POLICY=passive TIMEOUT 300)
endforeach()
# Checkpoints: SIGTERM and SIGKILL mid-run, then run --resume: outputs byte-identical
# to an uninterrupted run. Each method; HPM also with the C-PML, the distance-rule active region,
# finite strain and a profile domain with a fitted surface. ~10-15 s each.
set(RESUME_OUT --set time.duration=0.08 --set output.snapshot_interval=0.01
    "--set=output.seismogram_formats=[\"su\",\"sac\"]")
cli_test(resume_bitwise_hpm ${CMAKE_CURRENT_SOURCE_DIR}/resume_bitwise.sh ${HPMSEIS}
         ${SCENES}/small.toml ${WORK}/resume_hpm ${RESUME_OUT})
cli_test(resume_bitwise_hpm_cpml ${CMAKE_CURRENT_SOURCE_DIR}/resume_bitwise.sh ${HPMSEIS}
         ${SCENES}/small.toml ${WORK}/resume_hpm_cpml ${RESUME_OUT} --set hpm.absorber=cpml)
cli_test(resume_bitwise_hpm_margin_finite_strain ${CMAKE_CURRENT_SOURCE_DIR}/resume_bitwise.sh
         ${HPMSEIS} ${SCENES}/small.toml ${WORK}/resume_hpm_margin ${RESUME_OUT}
         --set hpm.active_region_margin=20 --set hpm.nonlinear=true)
cli_test(resume_bitwise_hpm_hill ${CMAKE_CURRENT_SOURCE_DIR}/resume_bitwise.sh ${HPMSEIS}
         ${PROJECT_SOURCE_DIR}/samples/paper_fig7/paper_fig7.toml ${WORK}/resume_hill
         --set particles.spacing=4 --set particles.surface=fitted --set source.0.f0=20
         --set time.duration=0.3 --set output.snapshot_interval=0.05)
cli_test(resume_bitwise_fdm_cpml ${CMAKE_CURRENT_SOURCE_DIR}/resume_bitwise.sh ${HPMSEIS}
         ${SCENES}/small.toml ${WORK}/resume_fdm ${RESUME_OUT} --method fdm --set fdm.absorber=cpml
         --set time.duration=0.12)
cli_test(resume_bitwise_fem ${CMAKE_CURRENT_SOURCE_DIR}/resume_bitwise.sh ${HPMSEIS}
         ${SCENES}/small.toml ${WORK}/resume_fem ${RESUME_OUT} --method fem --set fem.element_size=2
         --set time.duration=0.2)
cli_test(resume_bitwise_fdm_sponge_moment ${CMAKE_CURRENT_SOURCE_DIR}/resume_bitwise.sh ${HPMSEIS}
         ${SCENES}/moment.toml ${WORK}/resume_fdm_moment --method fdm --set time.duration=0.08
         "--set=boundary.absorbing=[\"left\",\"right\",\"bottom\"]")
cli_test(resume_bitwise_hpm_initial_wave ${CMAKE_CURRENT_SOURCE_DIR}/resume_bitwise.sh ${HPMSEIS}
         ${PROJECT_SOURCE_DIR}/samples/sources/rayleigh_over_hill.toml ${WORK}/resume_initial_wave
         --set particles.spacing=4 --set time.duration=0.3)
# A directory holding a run (stopped with a checkpoint, completed, failed) is never written over
# unasked: refused with exit 2 and left byte for byte; --overwrite replaces it, but not while
# a run writes it. Continuing a run to another end (--resume DIR --set time.duration=T),
# bitwise against a run of that duration from the start, for each method.
cli_test(rerun_keeps_run ${CMAKE_CURRENT_SOURCE_DIR}/rerun_keeps_run.sh ${HPMSEIS} ${SCENES}/small.toml
         ${SCENES}/unstable.toml ${WORK}/rerun)
set(EXTEND_OUT --set particles.spacing=2 --set output.snapshot_interval=0.05
    "--set=output.seismogram_formats=[\"su\",\"sac\"]")
cli_test(extend_bitwise_hpm ${CMAKE_CURRENT_SOURCE_DIR}/extend_bitwise.sh ${HPMSEIS} ${SCENES}/small.toml
         ${Python3_EXECUTABLE} ${WORK}/extend_hpm ${EXTEND_OUT})
cli_test(extend_bitwise_fdm ${CMAKE_CURRENT_SOURCE_DIR}/extend_bitwise.sh ${HPMSEIS} ${SCENES}/small.toml
         ${Python3_EXECUTABLE} ${WORK}/extend_fdm ${EXTEND_OUT} --method fdm --set fdm.spacing=2)
cli_test(extend_bitwise_fem ${CMAKE_CURRENT_SOURCE_DIR}/extend_bitwise.sh ${HPMSEIS} ${SCENES}/small.toml
         ${Python3_EXECUTABLE} ${WORK}/extend_fem ${EXTEND_OUT} --method fem --set fem.element_size=4)
set_tests_properties(cli.rerun_keeps_run cli.extend_bitwise_hpm cli.extend_bitwise_fdm
                     cli.extend_bitwise_fem PROPERTIES TIMEOUT 300)
# output.remove_time_dispersion (docs/postproc.md): NAME.tdc.csv next to every seismogram
# (receiver lines and every receiver quantity), byte-identical after a resume; what it refuses.
cli_test(time_dispersion_output ${CMAKE_CURRENT_SOURCE_DIR}/time_dispersion_output.sh ${HPMSEIS}
         ${SCENES}/receiver_quantities.toml ${WORK}/time_dispersion_output ${Python3_EXECUTABLE}
         ${PROJECT_SOURCE_DIR}/scripts)
cli_test(resume_bitwise_hpm_time_dispersion ${CMAKE_CURRENT_SOURCE_DIR}/resume_bitwise.sh ${HPMSEIS}
         ${SCENES}/small.toml ${WORK}/resume_hpm_tdc --set time.duration=0.08
         --set output.remove_time_dispersion=true)
cli_test(time_dispersion_refuses_two_wavelets ${EXPECT} 2
         "output.remove_time_dispersion: source 1 has the time function wavelet file .*ok_wavelet.csv .*, source 0 Ricker f0 100 Hz, t0 0.012 s: the time-dispersion correction is exact only when every source shares one time function"
         --absent ${WORK}/tdc_two_wavelets -- ${HPMSEIS} run ${SCENES}/moment.toml --out ${WORK}/tdc_two_wavelets
         --set output.remove_time_dispersion=true)
cli_test(time_dispersion_refuses_initial_wave ${EXPECT} 2
         "output.remove_time_dispersion: the run starts from an \\[initial_wave\\]. the time-dispersion correction needs every motion to come from \\[\\[source\\]\\] time functions"
         --absent ${WORK}/tdc_initial_wave -- ${HPMSEIS} run ${PROJECT_SOURCE_DIR}/samples/sources/rayleigh_over_hill.toml
         --out ${WORK}/tdc_initial_wave --set output.remove_time_dispersion=true)
cli_test(time_dispersion_refuses_tdc_receiver ${EXPECT} 2
         "output.remove_time_dispersion: receiver 'A.tdc' ends in .tdc, like the corrected seismograms"
         --absent ${WORK}/tdc_receiver -- ${HPMSEIS} run ${SCENES}/small.toml --out ${WORK}/tdc_receiver
         --set output.remove_time_dispersion=true --set receiver.0.name=A.tdc)
set_tests_properties(cli.time_dispersion_output cli.resume_bitwise_hpm_time_dispersion
                     cli.time_dispersion_refuses_two_wavelets cli.time_dispersion_refuses_initial_wave
                     cli.time_dispersion_refuses_tdc_receiver PROPERTIES TIMEOUT 120)
# Four runs each (~10-15 s on an idle machine): room for a machine shared with other jobs.
set_tests_properties(cli.resume_bitwise_hpm cli.resume_bitwise_hpm_cpml
                     cli.resume_bitwise_hpm_margin_finite_strain cli.resume_bitwise_hpm_hill
                     cli.resume_bitwise_fdm_cpml cli.resume_bitwise_fem
                     cli.resume_bitwise_fdm_sponge_moment cli.resume_bitwise_hpm_initial_wave
                     PROPERTIES TIMEOUT 600)
cli_test(resume_missing_directory ${EXPECT} 2 "--resume .*/nope: no such directory"
         -- ${HPMSEIS} run --resume ${WORK}/nope)
cli_test(resume_with_scene ${EXPECT} 2 "give no SCENE, --out, --method, --overwrite or --dry-run with --resume"
         -- ${HPMSEIS} run ${SCENES}/small.toml --resume ${WORK}/resume_hpm/ref)
cli_test(run_needs_scene ${EXPECT} 2 "run: give a SCENE file .or --resume DIR"
         -- ${HPMSEIS} run)
add_test(NAME cli.resume_completed_run
         COMMAND sh -c "${HPMSEIS} run ${SCENES}/small.toml -q --out ${WORK}/resume_done --overwrite --set time.duration=0.005 && ${EXPECT} 2 'the run completed .*nothing to resume; to continue it to a longer time give --set time.duration=T' -- ${HPMSEIS} run --resume ${WORK}/resume_done")
add_test(NAME cli.resume_damaged_checkpoint
         COMMAND sh -c "mkdir -p ${WORK}/resume_damaged/checkpoint && printf 'not a checkpoint at all' > ${WORK}/resume_damaged/checkpoint/state.bin && ${EXPECT} 2 'state.bin: the checkpoint is damaged' -- ${HPMSEIS} run --resume ${WORK}/resume_damaged")
set_tests_properties(cli.resume_completed_run cli.resume_damaged_checkpoint PROPERTIES LABELS cli
                     TIMEOUT 120)
cli_test(checkpoint_every_steps_negative ${EXPECT} 2 "checkpoint.every_steps: must be a whole number of time steps >= 0"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set checkpoint.every_steps=-3)
cli_test(checkpoint_every_minutes_negative ${EXPECT} 2 "checkpoint.every_minutes: must be >= 0 minutes"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set checkpoint.every_minutes=-1)
cli_test(checkpoint_unknown_key ${EXPECT} 2 "checkpoint.every: unknown key"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set checkpoint.every=3)
# hpmseis plot without a display (its own Xvfb): every kind of figure, checked by an independent
# PNG reader, and its input errors; the hodogram analysis on a real Rayleigh wave.
cli_test(plots_headless ${CMAKE_CURRENT_SOURCE_DIR}/plots_headless.sh ${HPMSEIS} ${Python3_EXECUTABLE}
         ${PROJECT_SOURCE_DIR} ${WORK}/plots)
cli_test(rayleigh_hodogram_is_retrograde ${CMAKE_CURRENT_SOURCE_DIR}/rayleigh_hodogram.sh ${HPMSEIS}
         ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR} ${WORK}/rayleigh_hodogram)
cli_test(unknown_snapshot_field ${EXPECT} 2 "output.snapshot_fields: 'strain' is not a snapshot field"
         -- ${HPMSEIS} run ${SCENES}/small.toml "--set=output.snapshot_fields=[\"strain\"]")
cli_test(unknown_seismogram_format ${EXPECT} 2 "output.seismogram_formats: 'segy' is not a seismogram format"
         -- ${HPMSEIS} run ${SCENES}/small.toml "--set=output.seismogram_formats=[\"segy\"]")
cli_test(su_too_many_samples ${EXPECT} 2 "output.seismogram_formats: SU seismograms: .* exceed the 65535 samples"
         -- ${HPMSEIS} run ${SCENES}/small.toml --set time.duration=20 "--set=output.seismogram_formats=[\"su\"]")
# The paper's experiments (samples/paper): run_all.sh --quick end to end, then every figure,
# misfit and the report checked (~1 min; 2 when the cores are busy).
add_test(NAME sample.paper_pipeline
         COMMAND sh ${PROJECT_SOURCE_DIR}/samples/paper/smoke_test.sh ${HPMSEIS} ${WORK}/paper_pipeline)
set_tests_properties(sample.paper_pipeline PROPERTIES LABELS sample TIMEOUT 600
                     ENVIRONMENT "OMP_WAIT_POLICY=passive;PYTHON=${Python3_EXECUTABLE}")

# Guards (docs/stability.md, Guards): a blow-up names the particles / grid or mesh node where it
# sits; the non-affine guard fails a run with a far too small artificial force (E_hat = 0.001 E
# lets the source excite zero-energy modes), only warns when the scene switched it off (E_hat =
# 0) and stays quiet on a normal run; the banner names a feature that
# lowers the stable dt (a sharp peak) and not a flat half-space.
cli_test(guard_blowup_names_particles ${EXPECT} 3
         "blow-up at t = .*The largest velocities .* are at particles [0-9]+, [0-9]+, [0-9]+ near .[0-9.-]+, [0-9.-]+. m .within [0-9.]+ m., in the interior .8 neighbours.. The time step 0.0004 s from the scene is above the stability limit .*reduce time.dt to at most"
         -- ${HPMSEIS} run ${SCENES}/unstable.toml --out ${WORK}/guard_blowup --overwrite --set output.snapshot_interval=0)
cli_test(guard_blowup_names_grid_node ${EXPECT} 3
         "blow-up at t = .*The largest velocity .* is at grid node .[0-9]+, [0-9]+. of 61 x 61, .30, -30. m. The time step"
         -- ${HPMSEIS} run ${SCENES}/unstable.toml --method fdm --out ${WORK}/guard_blowup_fdm --overwrite --set output.snapshot_interval=0)
cli_test(guard_blowup_names_mesh_node ${EXPECT} 3
         "blow-up at t = .*The largest velocity .* is at mesh node [0-9]+, .30, -30. m. The time step"
         -- ${HPMSEIS} run ${SCENES}/unstable.toml --method fem --out ${WORK}/guard_blowup_fem --overwrite --set output.snapshot_interval=0)
cli_test(guard_nonaffine_fails_with_tiny_artificial_force ${EXPECT} 3
         "non-affine growth at t = .*motion holds [0-9.]+ of the energy .*largest at particles [0-9]+, [0-9]+, [0-9]+ near .*To fix: raise hpm.artificial_force .E_hat/E, now 0.001., or reduce time.dt"
         -- sh -c "rm -rf ${WORK}/guard_na_bad && ${HPMSEIS} run ${SCENES}/small.toml --out ${WORK}/guard_na_bad -q --set hpm.stabiliser=kondo --set hpm.artificial_force=0.001 --set time.duration=0.1; s=$?; grep -q 'warning      t = .* s: non-affine' ${WORK}/guard_na_bad/run.log && grep -q '\"nonaffine_warned\": true' ${WORK}/guard_na_bad/summary.json && grep -q '\"run_warnings\": \\[$' ${WORK}/guard_na_bad/summary.json || exit 9; exit $s")
cli_test(guard_nonaffine_warns_without_artificial_force sh -c "rm -rf ${WORK}/guard_na_off && ${HPMSEIS} run ${SCENES}/small.toml --out ${WORK}/guard_na_off -q --set hpm.stabiliser=kondo --set hpm.artificial_force=0 && grep -q 'warning      t = .* s: non-affine .* To fix: set hpm.artificial_force = 0.5' ${WORK}/guard_na_off/run.log && grep -q '\"nonaffine_warned\": true' ${WORK}/guard_na_off/summary.json && grep -q '\"status\": \"completed\"' ${WORK}/guard_na_off/summary.json")
cli_test(guard_nonaffine_quiet_on_normal_run sh -c "rm -rf ${WORK}/guard_na_good && ${HPMSEIS} run ${SCENES}/small.toml --out ${WORK}/guard_na_good -q && grep -q 'non-affine     E_na / max H largest 0.0[0-9]* at' ${WORK}/guard_na_good/run.log && ! grep -q 'warning      t =' ${WORK}/guard_na_good/run.log && grep -q '\"nonaffine_warned\": false' ${WORK}/guard_na_good/summary.json && grep -q '\"run_warnings\": ' ${WORK}/guard_na_good/summary.json && ! grep -q '\"phase\": \"run\"' ${WORK}/guard_na_good/summary.json")
cli_test(guard_banner_names_peak sh -c "rm -rf ${WORK}/guard_peak && ${HPMSEIS} run ${SCENES}/peak.toml --out ${WORK}/guard_peak -q --set hpm.stabiliser=kondo && grep -Eq \"warning      the stable dt is [0-9]+ % of a regular particle block's .* limited at particles [0-9]+, [0-9]+, [0-9]+ near .50.[0-9]*, 3.[0-9]*. m: a corner, peak or thin feature .4 neighbours. interior particles have 9.. smoothing that feature raises dt\" ${WORK}/guard_peak/run.log && grep -q '\"dt_limit_share_of_block\": 0.7' ${WORK}/guard_peak/summary.json")
cli_test(guard_banner_quiet_on_flat sh -c "rm -rf ${WORK}/guard_flat && ${HPMSEIS} run ${SCENES}/flat.toml --out ${WORK}/guard_flat -q && grep -Eq \"dt limit     (9[0-9]|100) % of a regular particle block's .* no feature lowers dt much\" ${WORK}/guard_flat/run.log && ! grep -q 'the stable dt is' ${WORK}/guard_flat/run.log")

include(${CMAKE_CURRENT_SOURCE_DIR}/input_checks.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/steep_terrain.cmake)
