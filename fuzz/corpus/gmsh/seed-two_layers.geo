// A two-layer ground model for hpmseis (gmsh 4.8 .geo), and the naming convention:
//   Physical Curve("free_surface") = traction-free boundary curves
//   Physical Curve("absorbing")    = boundary curves that get a sponge
//   Physical Surface("<material>") = surfaces filled with the scene's [[material]] of that name
// Every boundary curve must be in one of the two curve groups, every surface in one material
// group; curves between two surfaces belong to no curve group. Straight lines keep their end
// points, splines are sampled at a quarter of the particle spacing.
//
// 1200 m wide, a soft sediment layer (30 m thick under the flanks, 10 m under the hill) over
// rock, a smooth hill of 40 m in the middle; the bottom at -400 m.
Point(1) = {0, -400, 0};
Point(2) = {1200, -400, 0};
Point(3) = {1200, -30, 0};
Point(4) = {1200, 0, 0};
Point(5) = {700, 0, 0};
Point(6) = {600, 40, 0};
Point(7) = {500, 0, 0};
Point(8) = {0, 0, 0};
Point(9) = {0, -30, 0};
Point(10) = {600, -10, 0};

Line(1) = {1, 2};            // bottom
Line(2) = {2, 3};            // right side, rock
Line(3) = {3, 4};            // right side, sediment
Line(4) = {4, 5};            // surface, flat right part
Spline(5) = {5, 6, 7};       // surface, the hill
Line(6) = {7, 8};            // surface, flat left part
Line(7) = {8, 9};            // left side, sediment
Line(8) = {9, 1};            // left side, rock
Spline(9) = {9, 10, 3};      // the sediment-rock interface

Curve Loop(1) = {1, 2, -9, 8};
Plane Surface(1) = {1};      // rock
Curve Loop(2) = {9, 3, 4, 5, 6, 7};
Plane Surface(2) = {2};      // sediment

Physical Curve("free_surface") = {4, 5, 6};
Physical Curve("absorbing") = {1, 2, 3, 7, 8};
Physical Surface("rock") = {1};
Physical Surface("sediment") = {2};
