Point(1) = {0, -50, 0};
Point(2) = {100, -50, 0};
Point(3) = {100, 0, 0};
Point(4) = {0, 0, 0};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Physical Curve("free_surface") = {3};
Physical Curve("absorbing") = {1, 2, 4};
Physical Surface("granite") = {1};
Sleep 1e9;   // would hang the run: refused
