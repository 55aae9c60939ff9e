// One sector of the unit ball: azimuth 0 to 360/24 degrees about z, the
// whole height. Its two cut faces are meshed alike (the far one is the
// near one turned by the sector's angle), so 24 copies turned by
// 15 k degrees fit together into a conforming ball whose mesh is
// symmetric under turns of 15 degrees about z and has no other preferred
// direction. models/meshes/README.md: how it was made and how the models
// use it.
SetFactory("OpenCASCADE");
N = 24;
lc = 0.15;
Sphere(1) = {0, 0, 0, 1, -Pi/2, Pi/2, 2*Pi/N};
// surface 2: the cut face y = 0 (x >= 0); 3: the face at azimuth 2 Pi/N
Periodic Surface {3} = {2} Rotate {{0, 0, 1}, {0, 0, 0}, 2*Pi/N};
Physical Volume("sector") = {1};
Mesh.CharacteristicLengthMin = lc;
Mesh.CharacteristicLengthMax = lc;
Mesh.Optimize = 1;
Mesh.MshFileVersion = 2.2;
