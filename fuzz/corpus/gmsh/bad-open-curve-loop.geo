Point(1)={0,0,0};Point(2)={10,0,0};Point(3)={10,10,0};
Line(1)={1,2};Line(2)={2,3};
Curve Loop(1)={1,2};Plane Surface(1)={1};
Physical Surface("rock")={1};
