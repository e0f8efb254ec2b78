// Hybrid background for the demo: a 3 x 1 x 1 channel in three blocks,
//   x in [0,1]: prisms   (triangulated base extruded in z)
//   x in [1,2]: hexahedra (recombined base extruded in z)
//   x in [2,3]: tetrahedra, with pyramids where they meet the hexahedra's quads
// Boundary patches are physical surfaces: inlet, outlet, walls, bottom, top.
h = 0.125;
nz = 8;
Point(1) = {0, 0, 0, h}; Point(2) = {1, 0, 0, h}; Point(3) = {2, 0, 0, h}; Point(4) = {3, 0, 0, h};
Point(5) = {0, 1, 0, h}; Point(6) = {1, 1, 0, h}; Point(7) = {2, 1, 0, h}; Point(8) = {3, 1, 0, h};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4};
Line(4) = {5, 6}; Line(5) = {6, 7}; Line(6) = {7, 8};
Line(7) = {1, 5}; Line(8) = {2, 6}; Line(9) = {3, 7}; Line(10) = {4, 8};
Curve Loop(1) = {1, 8, -4, -7}; Plane Surface(1) = {1};
Curve Loop(2) = {2, 9, -5, -8}; Plane Surface(2) = {2};
Curve Loop(3) = {3, 10, -6, -9}; Plane Surface(3) = {3};
Transfinite Curve{2, 5} = 9; Transfinite Curve{8, 9} = 9;
Transfinite Surface{2}; Recombine Surface{2};
pr[] = Extrude {0, 0, 1} { Surface{1}; Layers{nz}; Recombine; };
hx[] = Extrude {0, 0, 1} { Surface{2}; Layers{nz}; Recombine; };
tt[] = Extrude {0, 0, 1} { Surface{3}; };
// Extrude returns: [0] top, [1] volume, [2..] lateral surfaces in curve-loop order.
Physical Surface("inlet", 1) = {pr[5]};
Physical Surface("outlet", 2) = {tt[3]};
Physical Surface("walls", 3) = {pr[2], pr[4], hx[2], hx[4], tt[2], tt[4]};
Physical Surface("bottom", 4) = {1, 2, 3};
Physical Surface("top", 5) = {pr[0], hx[0], tt[0]};
Physical Volume("fluid", 10) = {pr[1], hx[1], tt[1]};
Mesh.MshFileVersion = 4.1;
