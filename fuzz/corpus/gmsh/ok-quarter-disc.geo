Point(1)={0,0,0};Point(2)={10,0,0};Point(3)={0,10,0};
Circle(1)={2,1,3};Line(2)={3,1};Line(3)={1,2};Curve Loop(1)={1,2,3};Plane Surface(1)={1};
Physical Curve("free_surface")={1};Physical Curve("absorbing")={2,3};Physical Surface("rock")={1};
