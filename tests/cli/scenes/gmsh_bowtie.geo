// A bow tie: the curve loop crosses itself, which gmsh accepts and hpmseis refuses.
Point(1)={0,0,0};Point(2)={10,0,0};Point(3)={10,10,0};Point(4)={0,10,0};
Line(1)={1,3};Line(2)={3,2};Line(3)={2,4};Line(4)={4,1};
Curve Loop(1)={1,2,3,4};Plane Surface(1)={1};
Physical Curve("free_surface")={1,2,3,4};Physical Surface("rock")={1};
