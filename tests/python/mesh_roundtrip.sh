#!/bin/sh
# The documented conversion path for meshes in any format meshio reads: a gmsh mesh of
# samples/gmsh/two_layers.geo is written as .vtu by meshio, converted back to a .geo with
# scripts/mesh_to_geo.py, and particlized; its area and material split must match the original.
set -eu
python=$1; exe=$2; src=$3; work=$4
rm -rf "$work"; mkdir -p "$work"
gmsh -2 "$src/samples/gmsh/two_layers.geo" -o "$work/mesh.msh" -clmax 10 -v 0
"$python" -c "import meshio; m = meshio.read('$work/mesh.msh'); m.cell_sets = {}; meshio.write('$work/mesh.vtu', m)"
"$python" "$src/scripts/mesh_to_geo.py" "$work/mesh.vtu" "$work/converted.geo" --material 3=rock 4=sediment --free 1 --absorbing 2
sed "s|file = \"two_layers.geo\"|file = \"$work/converted.geo\"|" "$src/samples/gmsh/two_layers.toml" > "$work/converted.toml"
"$exe" particlize "$src/samples/gmsh/two_layers.toml" --out "$work/original" -q
"$exe" particlize "$work/converted.toml" --out "$work/converted" -q
"$python" - "$work" <<'PY'
import json, sys
w = sys.argv[1]
a = json.load(open(f"{w}/original/particlize.json")); b = json.load(open(f"{w}/converted/particlize.json"))
rel = abs(a["domain_area"] - b["domain_area"]) / a["domain_area"]
print(f"area: original {a['domain_area']:.3f} m^2, converted {b['domain_area']:.3f} m^2 ({rel:.2e})")
assert rel < 1e-3, rel
for m in a["particles_per_material"]:
    x, y = a["particles_per_material"][m], b["particles_per_material"][m]
    print(f"{m}: {x} vs {y} particles")
    assert abs(x - y) <= 1e-2 * x, (m, x, y)
PY

# Regions that touch at a single vertex (a 2 x 2 checkerboard of two materials).
"$python" - "$work" <<'PY'
import sys, meshio, numpy as np
w = sys.argv[1]
pts = np.array([[x * 10.0, y * 10.0, 0.0] for y in range(3) for x in range(3)])
i = lambda x, y: 3 * y + x
quads = np.array([[i(0,0), i(1,0), i(1,1), i(0,1)], [i(1,0), i(2,0), i(2,1), i(1,1)],
                  [i(0,1), i(1,1), i(1,2), i(0,2)], [i(1,1), i(2,1), i(2,2), i(1,2)]])
meshio.write(f"{w}/checker.vtu", meshio.Mesh(pts, [("quad", quads)], cell_data={"gmsh:physical": [np.array([1, 2, 2, 1])]}))
PY
"$python" "$src/scripts/mesh_to_geo.py" "$work/checker.vtu" "$work/checker.geo" --material 1=rock 2=sediment --default-boundary free
sed "s|file = \"two_layers.geo\"|file = \"$work/checker.geo\"|; s|position = \[600.0, 0.0\]|position = [5.0, 5.0]|; s|position = \[450.0, 0.0\]|position = [15.0, 5.0]|; s|position = \[850.0, 0.0\]|position = [5.0, 15.0]|; s|width = 120.0|# no sponge|; s|^\[boundary\]||; s|on_surface = true|on_surface = false|; s|f0 = 15.0|f0 = 100.0|; s|spacing = 1.0|spacing = 0.5|" \
  "$src/samples/gmsh/two_layers.toml" > "$work/checker.toml"
"$exe" particlize "$work/checker.toml" --out "$work/checker" -q --set particles.surface=staircase
"$python" -c "import json; j = json.load(open('$work/checker/particlize.json')); m = j['particles_per_material']; print('checkerboard:', m); assert m['rock'] == m['sediment'] == 800, m; assert abs(j['domain_area'] - 400) < 1e-9"
