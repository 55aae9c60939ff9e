// One sector of the unit ball: azimuth 0 to 360/24 degrees about z, the
// whole height. Its two cut faces are meshed alike (the far one is the
// near one turned by the sector's angle), so 24 copies turned by
// 15 k degrees fit together into a conforming ball whose mesh is
// symmetric under turns of 15 degrees about z and has no other preferred
// direction. models/meshes/README.md: how it was made and how the models
// use it.
// The models use the defaults; the sectors compared in docs/scenes.md were
// made with -setnumber N 12 (8, 10, 16), -setnumber lc 0.2 and, for a
// sector of the upper half only (to be mirrored in z = 0 as well),
// -setnumber half 1.
SetFactory("OpenCASCADE");
DefineConstant[ N = 24, lc = 0.15, half = 0 ];
If (half)
  Sphere(1) = {0, 0, 0, 1, 0, Pi/2, 2*Pi/N};
  // surface 3: the cut face y = 0 (x >= 0); 4: the face at azimuth 2 Pi/N
  Periodic Surface {4} = {3} Rotate {{0, 0, 1}, {0, 0, 0}, 2*Pi/N};
Else
  Sphere(1) = {0, 0, 0, 1, -Pi/2, Pi/2, 2*Pi/N};
  // surface 2: the cut face y = 0 (x >= 0); 3: the face at azimuth 2 Pi/N
  Periodic Surface {3} = {2} Rotate {{0, 0, 1}, {0, 0, 0}, 2*Pi/N};
EndIf
Physical Volume("sector") = {1};
Mesh.CharacteristicLengthMin = lc;
Mesh.CharacteristicLengthMax = lc;
Mesh.Optimize = 1;
Mesh.MshFileVersion = 2.2;
