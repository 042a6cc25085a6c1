Point(1) = {0, -50, 0};
Point(2) = {100, -50, 0};
Point(3) = {100, 0, 0};
Point(4) = {0, 0, 0};
Line(.) = {1, 2};
Line(2) = {2, 3};
Line(3hysical Curve("fre10} { Surface{1}; }
