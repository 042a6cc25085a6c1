#pragma once
// The absorbing-boundary scenes shared by the sponge (HPM) and the C-PML (FDM) tests: a 50 Hz
// force in the paper's rock, the reflection measured against a run in a box twice as wide.

namespace hpmseis::testing {

inline const char* kScene = R"(
[domain]
type = "box"
xmin = 0.0
xmax = 800.0
ymin = -200.0
ymax = 0.0
[[material]]
vp = 4000.0
vs = 2310.0
rho = 2700.0
[hpm]
stabiliser = "kondo"
[particles]
spacing = 1.0
[time]
scheme = "verlet"
duration = 0.45
[[source]]
position = [300.0, -100.0]
direction = [1.0, 0.0]
amplitude = 1.0e6
f0 = 50.0
[[receiver]]
name = "R"
position = [500.0, -100.0]
[[receiver]]
name = "R45"
position = [500.0, -50.0]
)";

// 45 degrees: the source 150 m from the sponge's inner edge (x = 720 m) and the receiver 300 m
// above it, so the reflection off the sponge arrives at 45 degrees of incidence; 600 m deep,
// so the free top's reflections stay away from the path.
inline const char* kScene45 = R"(
[domain]
type = "box"
xmin = 0.0
xmax = 800.0
ymin = -700.0
ymax = 0.0
[[material]]
vp = 4000.0
vs = 2310.0
rho = 2700.0
[hpm]
stabiliser = "kondo"
[particles]
spacing = 1.0
[time]
scheme = "verlet"
duration = 0.3
[[source]]
position = [570.0, -500.0]
direction = [0.7071067811865476, 0.7071067811865476]
amplitude = 1.0e6
f0 = 50.0
[[receiver]]
name = "R45"
position = [570.0, -200.0]
)";

// The corner of the free top and an absorbing right side: a vertical force on the surface
// sends a Rayleigh wave (c_R = 2125 m/s) along the top into the sponge's corner; receivers on
// the surface 200 m before the sponge and at depth. Left, right and bottom absorbing.
inline const char* kSceneCorner = R"(
[domain]
type = "box"
xmin = 0.0
xmax = 800.0
ymin = -400.0
ymax = 0.0
[boundary]
absorbing = ["left", "right", "bottom"]
[[material]]
vp = 4000.0
vs = 2310.0
rho = 2700.0
[hpm]
stabiliser = "kondo"
[particles]
spacing = 1.0
[time]
scheme = "verlet"
duration = 0.4
[[source]]
position = [400.0, -0.5]
direction = [0.0, -1.0]
amplitude = 1.0e6
f0 = 50.0
[[receiver]]
name = "surface"
position = [520.0, 0.0]
on_surface = true
[[receiver]]
name = "depth"
position = [520.0, -60.0]
)";

}  // namespace hpmseis::testing
