// An unstructured tetrahedral unit ball, no symmetry: the comparison in
// docs/scenes.md ("fig13a and fig13b kper on the 24-fold ball"), not used
// by any model. lc: element size (0.25, 0.2, 0.15, 0.12, 0.1 were tried);
// at 0.15 also alg2d 5 (Delaunay surface mesh; default 6, Frontal-Delaunay),
// alg3d 10 (HXT; default 1, Delaunay) and turn 1 (the sphere, and so its
// seam and poles, turned 0.7 radians about (1, 2, 3) before meshing).
SetFactory("OpenCASCADE");
DefineConstant[ lc = 0.15, alg2d = 6, alg3d = 1, turn = 0 ];
Sphere(1) = {0, 0, 0, 1};
If (turn)
  Rotate {{1, 2, 3}, {0, 0, 0}, 0.7} { Volume{1}; }
EndIf
Physical Volume("ball") = {1};
Mesh.CharacteristicLengthMin = lc;
Mesh.CharacteristicLengthMax = lc;
Mesh.Algorithm = alg2d;
Mesh.Algorithm3D = alg3d;
Mesh.Optimize = 1;
Mesh.MshFileVersion = 2.2;
