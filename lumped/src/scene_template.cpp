#include "gearvib/lumped/scene_template.hpp"

#include <sstream>

#include "gearvib/core/error.hpp"

namespace gearvib::lumped {

namespace {

/// One [[mesh]] table: mesh 1 carries the keys a later mesh takes from the one before.
void write_mesh(std::ostringstream& s, int i, int n) {
  s << "\n[[mesh]]                        # mesh " << i << (i == 1 ? ", the input mesh (its pinion beside the engine)" : "")
    << (i == n ? (i == 1 ? "; its gear beside the load" : ", the output mesh (its gear beside the load)") : "") << "\n";
  if (i == 1) {
    s << "rotation = \"cw\"                 # \"cw\" or \"ccw\": the pinion's mean rotation; required on mesh 1, later\n"
         "                                # meshes turn the other way unless they say (external gears)\n"
         "position_angle = 0.0            # deg, beta_i: the pinion-to-gear line about X; 0 on mesh 1 (it defines Y)\n";
  } else {
    s << "position_angle = 0.0            # deg, beta_i (0: every gear centre in one plane; try 90 for a folded layout)\n";
  }
  s << "pressure_angle = 20.0           # deg, in (0, 90): the normal pressure angle\n"
       "helix_angle = 0.0               # deg, in (-90, 90), 0 for spur gears (default 0)\n"
       "stiffness = 4.0e8               # N/m, > 0: the mean mesh stiffness along the line of action\n"
       "                                # (ISO 6336-1: about 20 N/(mm um) per mm of face width)\n"
       "\n"
       "  [mesh.pinion]                 # module 3 mm: pitch_radius = teeth x module / 2 on both bodies\n"
       "  teeth = 30                    # >= 1: mesh frequencies and orders\n"
       "  pitch_radius = 0.045          # m, > 0 (at most 10 m: lengths are metres)\n"
       "  face_width = 0.02             # m, > 0\n"
       "  # outer_radius = 0.045        # m: the disc's rim (default the pitch radius; at least the root circle)\n"
       "  # bore_radius = 0.0           # m (default: the counter-shaft's radius on a counter-shaft, else 0)\n"
       "  # mass = 0.98                 # kg, and inertia = [I_x, I_y, I_z] kg m^2 (default: the annular disc's)\n"
       "  bearing = { x = 1.0e8, y = 5.0e8, z = 5.0e8 }   # N/m at the body centre (default none);\n"
       "                                # tilt = [k_theta_y, k_theta_z] in N m/rad adds tilt stiffness\n"
       "\n"
       "  [mesh.gear]\n"
       "  teeth = 45\n"
       "  pitch_radius = 0.0675\n"
       "  face_width = 0.02\n"
       "  bearing = { x = 1.0e8, y = 5.0e8, z = 5.0e8 }\n"
       "\n"
       "  [[mesh.transmission_error]]   # optional, one table per harmonic: what excites the forced response\n"
       "  harmonic = 1                  # k in 1..1000: excites at k times the mesh frequency\n"
       "  amplitude = 1.0e-6            # m, >= 0: the peak static transmission error\n"
       "  phase = 0.0                   # deg (default 0)\n";
}

}  // namespace

std::string scene_template(int meshes) {
  constexpr int kMaxMeshes = 200;
  if (meshes < 1 || meshes > kMaxMeshes)
    throw io::InputError("meshes = " + std::to_string(meshes) + ": must lie in 1.." + std::to_string(kMaxMeshes), "meshes");
  std::ostringstream s;
  s << "# A gearvib scene of " << meshes << (meshes == 1 ? " mesh" : " meshes")
    << ", written by `gearvib init`: edit it to your transmission.\n"
       "# Every key, its unit, default and rule: docs/scene.md. Units are SI (m, kg, N, Pa), angles\n"
       "# in degrees, speeds in rpm. The bodies are numbered as in Lim & Li: pinion 1 beside the\n"
       "# engine; counter-shaft i carries gear i and pinion i + 1; gear n beside the load.\n"
       "#   gearvib modes FILE       natural frequencies and mode shapes (lumped model)\n"
       "#   gearvib response FILE    forced response to the transmission error\n"
       "#   gearvib compare FILE     the 3-D FE model of the same scene, mode by mode\n"
       "title = \"A "
    << meshes << "-mesh transmission\"        # optional, free text\n"
       "\n"
       "[material]                      # every body and counter-shaft unless it carries its own material = {...}\n"
       "youngs_modulus = 2.06e11        # Pa, > 0 (steel)\n"
       "poisson_ratio = 0.3             # in (-1, 0.5)\n"
       "density = 7850.0                # kg/m^3, > 0\n"
       "\n"
       "[engine]                        # the driver, on pinion 1's shaft\n"
       "inertia = 0.1                   # kg m^2, > 0\n"
       "torsional_stiffness = 2.0e3     # N m/rad, >= 0: the coupling from the engine to pinion 1\n"
       "\n"
       "[load]                          # the driven inertia, on gear "
    << meshes << "'s shaft\n"
       "inertia = 0.1                   # kg m^2, > 0\n"
       "torsional_stiffness = 2.0e3     # N m/rad, >= 0: the coupling from gear "
    << meshes << " to the load\n";
  for (int i = 1; i <= meshes; ++i) write_mesh(s, i, meshes);
  for (int i = 1; i < meshes; ++i)
    s << "\n[[countershaft]]                # counter-shaft " << i << ": gear " << i << " to pinion " << i + 1
      << " (exactly n - 1 of them)\n"
         "length = 0.15                   # m, > 0: from the centre of gear "
      << i << " to the centre of pinion " << i + 1
      << " along X\n"
         "diameter = 0.04                 # m, > 0 (bore_diameter = ... makes it hollow)\n"
         "model = \"timoshenko\"            # \"timoshenko\" (an elastic beam) or \"rigid\" (the paper's quasi-rigid shaft)\n"
         "elements = 1                    # 1..1000 Timoshenko elements along the shaft (the paper's 1)\n";
  s << "\n[damping]                       # optional: needed by response and sweep\n"
       "modal_ratio = 0.02              # in [0, 1): zeta of every flexible mode\n"
       "\n"
       "[operating]                     # optional: response --axis mesh and campbell\n"
       "input_speed_rpm = 1000.0        # rpm, > 0: the pinion-1 shaft speed\n"
       "\n"
       "# [fem]                         # optional: the 3-D FE model (gearvib fem, mesh, compare)\n"
       "# order = 2                     # 1 or 2: the tetrahedra's order\n"
       "# element_size = 0.005          # m: the largest element edge (default: from the thinnest part)\n"
       "# modes = 30                    # flexible modes to compute\n";
  return s.str();
}

}  // namespace gearvib::lumped
