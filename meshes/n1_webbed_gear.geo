// A user mesh for scenes/n1_spur_pair.toml in which the 45-tooth gear is a webbed blank (rim,
// thin web, hub) instead of the generated solid disc: the FE path must not assume the
// generated shapes. Same body centres as the scene (MODEL.md): pinion 1 at the origin, gear 1
// at y = r_p + r_g = 0.1125 m, both discs in the plane x = 0, face width 0.02 m.
// Regenerate: gmsh -3 n1_webbed_gear.geo -format msh41 -o n1_webbed_gear.msh
SetFactory("OpenCASCADE");
b = 0.02;        // face width
rp = 0.045;      // pinion pitch radius (solid disc)
rg = 0.0675;     // gear pitch radius
rim = 0.0575;    // inner radius of the gear's rim
web = 0.006;     // web thickness
hub = 0.02;      // hub outer radius
yc = rp + rg;

Cylinder(1) = {-b/2, 0, 0, b, 0, 0, rp};
// Gear: rim ring + web + hub, fused into one volume.
Cylinder(2) = {-b/2, yc, 0, b, 0, 0, rg};
Cylinder(3) = {-b/2, yc, 0, b, 0, 0, rim};
BooleanDifference(4) = { Volume{2}; Delete; }{ Volume{3}; Delete; };
Cylinder(5) = {-web/2, yc, 0, web, 0, 0, rim};
Cylinder(6) = {-b/2, yc, 0, b, 0, 0, hub};
BooleanUnion(7) = { Volume{4}; Delete; }{ Volume{5}; Volume{6}; Delete; };

Physical Volume("pinion_1", 1) = {1};
Physical Volume("gear_1", 2) = {7};
Mesh.MeshSizeMax = 0.008;
Mesh.MeshSizeFromCurvature = 16;
Mesh.MshFileVersion = 4.1;
