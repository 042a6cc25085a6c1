# Steep terrain the user brings (included by CMakeLists.txt): slopes up to 80 degrees, a
# profile that ends on its steepest slope or on a cliff, a one-particle peak and a spike
# thinner than the spacing run to the end at the default dt in every surface mode, with a
# warning that says how much ground the particles do not represent and where
# (steep_terrain.py); a model that cannot be represented (a layer that holds no particle) gets
# one error. Energy bounds: the largest total energy is at most 1.05 times the source's work
# (measured 0.91-0.998) and the balance drifts by at most 0.025 of it (measured 0.0004-0.018).
function(steep_test name scene surface place)
  add_test(NAME cli.steep_${name}_${surface}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/steep_terrain.py ${HPMSEIS}
                   ${SCENES}/${scene} ${surface} ${WORK}/steep/${name}_${surface} "${place}"
                   1.05 0.025)
  set_tests_properties(cli.steep_${name}_${surface} PROPERTIES LABELS cli TIMEOUT 300
                       ENVIRONMENT OMP_WAIT_POLICY=passive)
endfunction()
foreach(surface staircase fitted conforming)
  # The model's right corner, where the profile ends on its steepest slope (a 25-degree wedge).
  steep_test(wavy65 steep_wavy65.toml ${surface} "at x = 11[678][.0-9]*\\.\\.120 m, y = -[0-9.]+\\.\\.0 m")
  steep_test(wavy80 steep_wavy80.toml ${surface} "at x = 11[78][.0-9]*\\.\\.120 m, y = -[0-9.]+\\.\\.0 m")
  steep_test(cliff_ends steep_cliff_ends.toml ${surface}
             "at x = 119.5\\.\\.120 m, y = [0-9.]+\\.\\.40 m .*; at x = 0\\.\\.0.5 m, y = [0-9.]+\\.\\.40 m")
endforeach()
# The spike (no lattice point in it) and the one-particle peak, whose particles above the
# base have singular A_i and are removed (staircase and fitted; the conforming surface puts
# particles on both flanks, its cells take the peak's ground).
foreach(surface staircase fitted)
  steep_test(peaks steep_peaks.toml ${surface}
             "at x = 79.5\\.\\.80.5 m, y = [0-9.]+\\.\\.30 m .*; at x = 50.25\\.\\.51.75 m, y = [0-9.]+\\.\\.10 m .*4 particle\\(s\\) at the tips of features one particle wide were removed .*at \\(51, 3\\), \\(51, 5\\), \\(51, 7\\), \\(51, 9\\) m")
endforeach()
steep_test(peaks steep_peaks.toml conforming "at x = 79.75\\.\\.80.25 m, y = [0-9.]+\\.\\.30 m")
# What cannot be represented: one error, nothing written.
add_test(NAME cli.steep_layer_thinner_than_spacing
         COMMAND ${EXPECT} 2 "steep_thin_layer.toml:[0-9]+:[0-9]+: particles.spacing = 2 m: the top layer \\(above every interface: the first material\\) is at most 0.5 m thick \\(at x = 0 m\\) and holds no particle: it would vanish from the model; use a spacing of at most 0.25 m"
         --absent ${WORK}/steep/thin_layer -- ${HPMSEIS} run ${SCENES}/steep_thin_layer.toml --out ${WORK}/steep/thin_layer)
set_tests_properties(cli.steep_layer_thinner_than_spacing PROPERTIES LABELS cli TIMEOUT 120
                     ENVIRONMENT OMP_WAIT_POLICY=passive)
