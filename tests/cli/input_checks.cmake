# What a new user trips over (included by CMakeLists.txt): unit slips, typos and --set mistakes
# get one error that names the likely slip; plausibility warnings reach run.log and
# summary.json; `exact` and `compare` refuse what they cannot answer; the banner's free-surface
# line; the FEM mesh of a cliff; the key listing against docs/scene.md.
function(input_test name)
  add_test(NAME cli.${name} COMMAND ${ARGN})
  set_tests_properties(cli.${name} PROPERTIES LABELS cli TIMEOUT 120
                       ENVIRONMENT OMP_WAIT_POLICY=passive)
endfunction()
set(SMALL ${SCENES}/small.toml)
set(FIG7 ${PROJECT_SOURCE_DIR}/samples/paper_fig7/paper_fig7.toml)

# Unit slips in materials: errors naming the unit.
input_test(unit_slip_density ${EXPECT} 2 "material.0.rho: rho = 2.7 kg/m\\^3 lies outside \\[100, 25000\\] kg/m\\^3.* it looks like g/cm\\^3: use 2700 kg/m\\^3"
           --absent ${WORK}/slip_rho -- ${HPMSEIS} run ${SMALL} --out ${WORK}/slip_rho --set material.0.rho=2.7)
input_test(unit_slip_vp_km_per_s ${EXPECT} 2 "material.0.vp: vp = 4 m/s is below 10 m/s.* it looks like km/s: use 4000 m/s"
           -- ${HPMSEIS} run ${SMALL} --set material.0.vp=4 --set material.0.vs=2.31)
input_test(unit_slip_vs_km_per_s ${EXPECT} 2 "material.0.vs: vs = 2.31 m/s is below 10 m/s.* it looks like km/s: use 2310 m/s"
           -- ${HPMSEIS} run ${SMALL} --set material.0.vs=2.31)
input_test(unit_slip_vp_cm_per_s ${EXPECT} 2 "material.0.vp: vp = 400000 m/s is above 20000 m/s.* it looks like cm/s: use 4000 m/s"
           -- ${HPMSEIS} run ${SMALL} --set material.0.vp=400000 --set material.0.vs=231000)
input_test(unit_slip_grid_density ${EXPECT} 2 "grid_gcc.toml:13:8: material.0.grid: .*grid_gcc.txt: the node at \\(0, -200\\) m has rho = 2.7 kg/m\\^3 lies outside.* g/cm\\^3: use 2700 kg/m\\^3"
           --absent ${WORK}/slip_grid -- ${HPMSEIS} run ${SCENES}/grid_gcc.toml --out ${WORK}/slip_grid)
# Wavelet files: in ms (refused); longer than the run, starting late, cut off at t = 0 (warned).
input_test(wavelet_file_in_ms ${EXPECT} 2 "source.1.wavelet_file: .*ms_wavelet.csv spans 24 s, 800 times the run's 0.03 s: its times look like milliseconds"
           --absent ${WORK}/wavelet_ms -- ${HPMSEIS} run ${SCENES}/moment.toml --out ${WORK}/wavelet_ms --set source.1.wavelet_file=ms_wavelet.csv)
input_test(wavelet_file_warnings sh -c "rm -rf ${WORK}/wl && \
  ${HPMSEIS} run ${SCENES}/moment.toml -q --out ${WORK}/wl/long --set time.duration=0.02 && \
  grep -q 'warning      .*source.1.wavelet_file: .*ok_wavelet.csv lasts 0.024 s, longer than the run (0.02 s)' ${WORK}/wl/long/run.log && \
  grep -q '\"text\": \".*ok_wavelet.csv lasts 0.024 s, longer than the run' ${WORK}/wl/long/summary.json && \
  ${HPMSEIS} run ${SCENES}/moment.toml -q --out ${WORK}/wl/late --set source.1.wavelet_file=late_wavelet.csv --set source.1.t0=0 && \
  grep -q 'warning      .*late_wavelet.csv starts at t = 0.01 s (33 % of the run): the source is silent until then' ${WORK}/wl/late/run.log && \
  ${HPMSEIS} run ${SCENES}/moment.toml -q --out ${WORK}/wl/early --set source.1.wavelet_file=early_wavelet.csv --set source.1.t0=0 --set time.duration=0.01 && \
  grep -q 'warning      .*source.1.t0: the wavelet reaches 1 of its peak before t = 0, where it is cut off: the run starts it abruptly. shift it with t0 = 0.012 s' ${WORK}/wl/early/run.log && \
  ${HPMSEIS} run ${SCENES}/moment.toml -q --out ${WORK}/wl/ok --set time.duration=0.03 && \
  ! grep -q 'ok_wavelet.csv lasts\\|before t = 0' ${WORK}/wl/ok/run.log")
input_test(ricker_cut_off_at_start sh -c "rm -rf ${WORK}/cut && \
  ${HPMSEIS} run ${SMALL} -q --out ${WORK}/cut/t0 --set source.0.t0=0 --set time.duration=0.005 && \
  grep -q 'warning      --set source.0.t0=0: source.0.t0: the \"ricker\" wavelet reaches 1 of its peak before t = 0 (t0 = 0 s), where it is cut off.* use t0 >= 0.012 s (1.2 / f0, the default)' ${WORK}/cut/t0/run.log && \
  grep -q '\"phase\": \"setup\"' ${WORK}/cut/t0/summary.json && \
  ${HPMSEIS} run ${SMALL} -q --out ${WORK}/cut/default --set time.duration=0.005 && \
  ! grep -q 'before t = 0' ${WORK}/cut/default/run.log")

# hpmseis exact: no exact solution for a profile or gmsh domain; a receiver it cannot be
# evaluated at is named before anything is written.
input_test(exact_refuses_profile ${EXPECT} 2 "profile.toml:3:8: domain.type = \"profile\": .hpmseis exact. computes the exact solution of an unbounded homogeneous medium"
           --absent ${WORK}/exact_profile -- ${HPMSEIS} exact ${SCENES}/profile.toml --out ${WORK}/exact_profile)
input_test(exact_refuses_gmsh ${EXPECT} 2 "domain.type = \"gmsh\": .hpmseis exact. computes the exact solution"
           --absent ${WORK}/exact_gmsh -- ${HPMSEIS} exact ${SCENES}/gmsh.toml --out ${WORK}/exact_gmsh)
input_test(exact_receiver_on_source_writes_nothing ${EXPECT} 2 "--set receiver.1.position=.*: receiver 'B' at \\(100.3, -100.6\\) m: exact full-space solution: the receiver must not sit on the source"
           --absent ${WORK}/exact_on_source -- ${HPMSEIS} exact ${SMALL} --out ${WORK}/exact_on_source "--set=receiver.1.position=[100.3, -100.6]")

# hpmseis compare: different receivers or sources, or barely overlapping times, are refused;
# without --window it says that the whole trace is compared.
input_test(compare_refuses_unrelated_traces sh -c "rm -rf ${WORK}/cmp && \
  ${HPMSEIS} run ${SMALL} -q --out ${WORK}/cmp/a --set time.duration=0.02 && \
  ${HPMSEIS} run ${SMALL} -q --out ${WORK}/cmp/b --set time.duration=0.02 '--set=source.0.position=[90.0, -100.0]' && \
  ${EXPECT} 2 'A.csv is receiver .A. at \\(130, -70\\) m, .*B.csv is receiver .B. at \\(100, -150.25\\) m: not the same receiver' -- ${HPMSEIS} compare ${WORK}/cmp/a/seismograms/A.csv ${WORK}/cmp/a/seismograms/B.csv && \
  ${EXPECT} 2 'A.csv has its source at \\(100.3, -100.6\\) m, .*A.csv at \\(90, -100\\) m: not the same source' -- ${HPMSEIS} compare ${WORK}/cmp/a/seismograms/A.csv ${WORK}/cmp/b/seismograms/A.csv && \
  ${HPMSEIS} compare ${WORK}/cmp/a/seismograms/A.csv ${WORK}/cmp/a/seismograms/B.csv --force | grep -q \"note: the receivers are named 'A' and 'B' (--force\" && \
  ${HPMSEIS} compare ${WORK}/cmp/a/seismograms/A.csv ${WORK}/cmp/a/seismograms/A.csv | grep -q '^vy ' ")
input_test(compare_refuses_barely_overlapping_times ${EXPECT} 2 "R_late.csv spans 0.0025 to 0.0055 s: they share only \\[0.0025, 0.003\\] s, 17 % of the shorter one. give the window"
           -- ${HPMSEIS} compare ${PROJECT_SOURCE_DIR}/tests/cli/reference/R.csv ${PROJECT_SOURCE_DIR}/tests/cli/reference/R_late.csv)
input_test(compare_says_what_it_compares sh -c "\
  ${HPMSEIS} compare ${PROJECT_SOURCE_DIR}/tests/cli/reference/R.csv ${PROJECT_SOURCE_DIR}/tests/cli/reference/R.csv --max-shift 0 | grep -q 'note: the whole common span of the two traces is compared: every arrival in it, reflections from the model.s sides included. give --window t1,t2' && \
  ${HPMSEIS} compare ${PROJECT_SOURCE_DIR}/tests/cli/reference/R.csv ${PROJECT_SOURCE_DIR}/tests/cli/reference/R.csv --max-shift 0 --json | grep -q '\"window_is_whole_trace\": true' && \
  ! ${HPMSEIS} compare ${PROJECT_SOURCE_DIR}/tests/cli/reference/R.csv ${PROJECT_SOURCE_DIR}/tests/cli/reference/R.csv --max-shift 0 --window 0,0.003 | grep -q 'whole common span'")

# The free surface in the banner: points per Rayleigh wavelength, and a warning when the
# surface treatment is below what docs/verification.md measured it needs (not when no source
# excites Rayleigh waves, and no line without a free surface).
input_test(surface_staircase_on_a_hill sh -c "rm -rf ${WORK}/surf_stair && \
  ${HPMSEIS} run ${FIG7} -q --out ${WORK}/surf_stair --set time.duration=0.001 --set output.snapshot_interval=0 --set source.0.f0=20 --set particles.spacing=4 --set particles.surface=staircase && \
  grep -q 'surface      10.6 points per minimum Rayleigh wavelength (c_R 2123.74 m/s at 50 Hz. h = 4 m), sloping or curved free surface. the staircase surface does not converge on it for Rayleigh waves' ${WORK}/surf_stair/run.log && \
  grep -q 'warning      the staircase surface on a sloping or curved free surface carries Rayleigh waves wrongly at any spacing (docs/verification.md, Non-flat free surface' ${WORK}/surf_stair/run.log && \
  grep -q '\"points_per_rayleigh_wavelength\": 10.6' ${WORK}/surf_stair/summary.json && \
  grep -q '\"text\": \"the staircase surface on a sloping' ${WORK}/surf_stair/summary.json")
input_test(surface_conforming_below_30 sh -c "rm -rf ${WORK}/surf_conf && \
  ${HPMSEIS} run ${FIG7} -q --out ${WORK}/surf_conf/c --set time.duration=0.001 --set output.snapshot_interval=0 --set source.0.f0=20 --set particles.spacing=2 --set particles.surface=conforming && \
  grep -q 'warning      21.2 points per minimum Rayleigh wavelength are fewer than the 30 the conforming surface needs (docs/verification.md: .*use particles.spacing <= 1.4 m or particles.surface = \"fitted\"' ${WORK}/surf_conf/c/run.log && \
  ${HPMSEIS} run ${FIG7} -q --out ${WORK}/surf_conf/f --set time.duration=0.001 --set output.snapshot_interval=0 --set source.0.f0=20 --set particles.spacing=2 --set particles.surface=fitted && \
  grep -q 'surface      21.2 points per minimum Rayleigh wavelength .* the consistent surface needs >= 15$' ${WORK}/surf_conf/f/run.log && \
  ! grep -q 'Rayleigh wavelength are fewer\\|carries Rayleigh waves' ${WORK}/surf_conf/f/run.log")
input_test(surface_rules_not_applicable sh -c "rm -rf ${WORK}/surf_na && \
  ${HPMSEIS} run ${SMALL} -q --out ${WORK}/surf_na/deep --set time.duration=0.002 && \
  grep -q 'surface      8.5 points per minimum Rayleigh wavelength .* the consistent surface needs >= 15 (no source within a Rayleigh wavelength of it, the nearest 99.4 m away: weak surface waves)' ${WORK}/surf_na/deep/run.log && \
  ! grep -q 'Rayleigh wavelength are fewer' ${WORK}/surf_na/deep/run.log && \
  ${HPMSEIS} run ${SMALL} -q --out ${WORK}/surf_na/shallow --set time.duration=0.002 '--set=source.0.position=[100.0, -10.0]' && \
  grep -q 'warning      8.5 points per minimum Rayleigh wavelength are fewer than the 15 the consistent surface needs' ${WORK}/surf_na/shallow/run.log && \
  ${HPMSEIS} run ${SMALL} -q --out ${WORK}/surf_na/none --set time.duration=0.002 '--set=boundary.absorbing=[\"left\", \"right\", \"bottom\", \"top\"]' --set boundary.width=30 && \
  ! grep -q 'surface      ' ${WORK}/surf_na/none/run.log && \
  grep -q '\"points_per_rayleigh_wavelength\": null' ${WORK}/surf_na/none/summary.json")

# Typos and --set: the closest key, the file and line, the --set named, blanks trimmed.
input_test(typo_key_case ${EXPECT} 2 "typo_vs.toml:14:1: material.0.Vs: unknown key in \\[\\[material\\]\\] 0 \\(did you mean 'vs'\\?\\)"
           -- ${HPMSEIS} run ${SCENES}/typo_vs.toml)
input_test(typo_table ${EXPECT} 2 "typo_particle.toml:17:2: particle: unknown table \\[particle\\] in the scene \\(did you mean \\[particles\\]\\?\\)"
           -- ${HPMSEIS} run ${SCENES}/typo_particle.toml)
input_test(absorbing_side_has_file_line ${EXPECT} 2 "absorbing_typo.toml:38:13: boundary.absorbing: 'Bottom' is not a side of a box domain \\(did you mean \"bottom\"\\?\\). use any of \"left\", \"right\", \"bottom\", \"top\""
           -- ${HPMSEIS} run ${SCENES}/absorbing_typo.toml)
input_test(set_names_itself_for_a_new_table ${EXPECT} 2 "^hpmseis: error: --set foo.bar=1: foo: unknown table \\[foo\\] in the scene"
           -- ${HPMSEIS} run ${SMALL} --set foo.bar=1)
input_test(set_trims_blanks sh -c "rm -rf ${WORK}/set_blanks && \
  ${HPMSEIS} particlize ${SMALL} -q --out ${WORK}/set_blanks --set ' particles.spacing = 2 ' && \
  grep -q '\"n_particles\": 10000' ${WORK}/set_blanks/particlize.json")
input_test(spacing_suggests_round_divisors ${EXPECT} 2 "particles.spacing: 3 m does not divide the box x-extent 200 m \\(66.6667 cells\\). choose a spacing that divides both sides \\(200 m x 200 m\\), e.g. 2.5 m or 4 m"
           -- ${HPMSEIS} run ${SMALL} --set particles.spacing=3)
input_test(fdm_spacing_suggests_round_divisors ${EXPECT} 2 "fdm.spacing: 3 m does not divide the box's x extent 200 m .*, e.g. 2.5 m or 4 m"
           -- ${HPMSEIS} run ${SMALL} --method fdm --set fdm.spacing=3)
input_test(snapshot_interval_below_dt sh -c "rm -rf ${WORK}/snap_dt && \
  ${HPMSEIS} run ${SMALL} -q --out ${WORK}/snap_dt --set time.duration=0.002 --set output.snapshot_interval=1e-6 && \
  grep -q 'warning      --set output.snapshot_interval=1e-6: output.snapshot_interval = 1e-06 s is shorter than the time step dt = [0-9.e-]* s: written every step, i.e. every [0-9.e-]* s' ${WORK}/snap_dt/run.log && \
  grep -q '\"text\": \".*snapshot_interval = 1e-06 s is shorter than the time step' ${WORK}/snap_dt/summary.json")

# The key listing: every key with unit and default, and the same keys as docs/scene.md.
input_test(keys_listing sh -c "${HPMSEIS} keys | grep -q '^material.N.vp \\*  *number  *m/s  *-  *P-wave speed' && \
  ${HPMSEIS} keys | grep -q '^particles.influence_radius  *number  *h  *1.9 '")
input_test(keys_match_docs ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/keys_match_docs.py ${HPMSEIS}
           ${PROJECT_SOURCE_DIR}/docs/scene.md)

# FEM on a near-vertical cliff: meshed (unstructured) at any element size.
input_test(fem_meshes_a_cliff sh -c "rm -rf ${WORK}/cliff && \
  ${HPMSEIS} run ${SCENES}/cliff.toml --method fem -q --out ${WORK}/cliff --set fem.element_size=4 && \
  grep -q 'mesh         .* unstructured recombined, 1 layer(s) .*. the structured mesh folded near (19[0-9.]*, -[0-9.]*) m, where the surface is steep' ${WORK}/cliff/run.log && \
  grep -q '\"status\": \"completed\"' ${WORK}/cliff/summary.json")
