// Hybrid background of the benchmark's cylinder case, the same domain as the
// hexahedral one ([-10,10]^2 x [0,1], cylinder along z at the origin):
//   |x|,|y| <= 4: prisms, an unstructured triangulation of size h_in
//                 extruded in nz layers (the cylinder and the box lie here);
//   outside:      tetrahedra growing to h_out, pyramids on the prisms' sides.
// h_in = 0.125 = the hexahedral background's size, so level L gives the same
// finest cells in both. Patches as the built-in box: xmin..zmax.
h_in = 0.125;
h_out = 0.5;   // 0.35, 0.4, 0.42, 0.45, 0.48, 0.55 and 0.6 give a flat pyramid, a face of three tetrahedra or tangled tetrahedra with Gmsh 4.8
nz = 8;
a = 4; b = 10;
Point(1) = {-a, -a, 0, h_in}; Point(2) = {a, -a, 0, h_in};
Point(3) = {a, a, 0, h_in};   Point(4) = {-a, a, 0, h_in};
Point(5) = {-b, -b, 0, h_out}; Point(6) = {b, -b, 0, h_out};
Point(7) = {b, b, 0, h_out};   Point(8) = {-b, b, 0, h_out};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 5};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Curve Loop(2) = {5, 6, 7, 8};
pr[] = Extrude {0, 0, 1} { Surface{1}; Layers{nz}; Recombine; };
// pr[]: [0] top, [1] volume, [2..5] sides along lines 1..4.
// The outer block (tags from 101, clear of those the extrusion makes): its
// own bottom, top and sides, and the prisms' sides inside.
Plane Surface(2) = {2, 1};
Point(109) = {-b, -b, 1, h_out}; Point(110) = {b, -b, 1, h_out};
Point(111) = {b, b, 1, h_out};  Point(112) = {-b, b, 1, h_out};
Line(109) = {109, 110}; Line(110) = {110, 111}; Line(111) = {111, 112}; Line(112) = {112, 109};
Line(113) = {5, 109}; Line(114) = {6, 110}; Line(115) = {7, 111}; Line(116) = {8, 112};
Curve Loop(103) = {109, 110, 111, 112};
tb[] = Boundary{ Surface{pr[0]}; };
Curve Loop(104) = {tb[]};
Plane Surface(103) = {103, 104};
Curve Loop(105) = {5, 114, -109, -113};  Plane Surface(104) = {105};   // y = -b
Curve Loop(106) = {6, 115, -110, -114}; Plane Surface(105) = {106};   // x = +b
Curve Loop(107) = {7, 116, -111, -115}; Plane Surface(106) = {107};   // y = +b
Curve Loop(108) = {8, 113, -112, -116}; Plane Surface(107) = {108};   // x = -b
Surface Loop(101) = {2, 103, 104, 105, 106, 107, pr[2], pr[3], pr[4], pr[5]};
Volume(102) = {101};
Physical Surface("xmin", 1) = {107};
Physical Surface("xmax", 2) = {105};
Physical Surface("ymin", 3) = {104};
Physical Surface("ymax", 4) = {106};
Physical Surface("zmin", 5) = {1, 2};
Physical Surface("zmax", 6) = {pr[0], 103};
Physical Volume("fluid", 10) = {pr[1], 102};
Mesh.MshFileVersion = 4.1;
