// A background like the paper's two-dimensional cases: a disk of radius 500
// around an inner square [-20,20]^2 of quadrilaterals (hexahedra once
// extruded), triangles (prisms) outside, one cell thick along y in [0, 1].
// The section lies in the x-z plane. Patches: front (y = 0), back (y = 1),
// farfield (the outer circle).
h_in = 1.0;     // cell size in the inner square
h_out = 50.0;   // at the far field
n_in = 41;      // points per side of the square (40 cells)
Point(1) = {-20, 0, -20, h_in}; Point(2) = {20, 0, -20, h_in};
Point(3) = {20, 0, 20, h_in};   Point(4) = {-20, 0, 20, h_in};
Point(5) = {0, 0, 0, h_out};
Point(6) = {500, 0, 0, h_out}; Point(7) = {0, 0, 500, h_out};
Point(8) = {-500, 0, 0, h_out}; Point(9) = {0, 0, -500, h_out};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Circle(5) = {6, 5, 7}; Circle(6) = {7, 5, 8}; Circle(7) = {8, 5, 9}; Circle(8) = {9, 5, 6};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Curve Loop(2) = {5, 6, 7, 8}; Plane Surface(2) = {2, 1};
Transfinite Curve{1, 2, 3, 4} = n_in;
Transfinite Surface{1}; Recombine Surface{1};
ex[] = Extrude {0, 1, 0} { Surface{1, 2}; Layers{1}; Recombine; };
// ex[]: for surface 1: top, volume, 4 laterals; then for surface 2: top, volume, 4 outer laterals, 4 inner.
Physical Surface("front", 1) = {1, 2};
Physical Surface("back", 2) = {ex[0], ex[6]};
Physical Surface("farfield", 3) = {ex[8], ex[9], ex[10], ex[11]};
Physical Volume("fluid", 10) = {ex[1], ex[7]};
