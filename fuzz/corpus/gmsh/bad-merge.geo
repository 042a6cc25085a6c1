Merge "x.msh";
