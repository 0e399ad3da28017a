// The layout map's cost against the number of layouts and against n (the coordinates), with
// each point's modes by rank-one updates and by dense solves: one CSV line per run, and the CPU
// and the response kernel's path first. docs/benchmarks.md has the figures and how to read them.
//
//   build/bench/map_scaling [SCENE]     (SCENE: the n = 3 map's scene, default scenes/n3_trihelical.toml)
#include <cstdio>
#include <fstream>
#include <string>
#include <thread>

#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/read_scene.hpp"
#include "gearvib/lumped/sweep.hpp"
#include "gearvib/lumped/system.hpp"
#include "test_scenes.hpp"

namespace {

using namespace gearvib;

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

// peak_force:i and power:i of every mesh over 1-3 kHz at 2 Hz, unit errors of harmonic 1
lumped::SweepOptions map_options(int n_meshes, std::vector<lumped::SweepParameter> parameters) {
  lumped::SweepOptions o;
  o.parameters = std::move(parameters);
  for (int i = 1; i <= n_meshes; ++i) {
    o.measures.push_back("peak_force:" + std::to_string(i));
    o.measures.push_back("power:" + std::to_string(i));
  }
  o.unit_error = true;
  o.harmonics = {1};
  return o;
}

void run(const char* study, const lumped::Scene& scene, lumped::SweepOptions o, int dofs) {
  for (bool updates : {true, false}) {
    o.rank_one_updates = updates;
    const lumped::SweepResult r = lumped::sweep(scene, o);
    if (r.n_failed) std::fprintf(stderr, "%s n = %d: %d failed, first: %s\n", study, scene.n_meshes(), r.n_failed, r.first_failure.c_str());
    std::printf("%s,%d,%d,%ld,%s,%.3f,%.3f,%.3f,%.3f,%.3f,%ld,%d\n", study, scene.n_meshes(), dofs,
                static_cast<long>(r.table.rows()), updates ? "rank-one" : "dense", r.wall_seconds, r.timing.model,
                r.timing.eigen, r.timing.response, r.timing.reduction, r.modal_updates, r.n_failed);
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : "scenes/n3_trihelical.toml";
  const lumped::Scene n3 = io::read_scene(path);
  lumped::SweepOptions probe = map_options(3, {{"mesh[3].position_angle", {0.0}}});
  const lumped::SweepResult kernel = lumped::sweep(n3, probe);
  std::printf("# cpu: %s; %u hardware threads; response kernel %s\n", cpu_model().c_str(),
              std::thread::hardware_concurrency(), kernel.kernel.c_str());
  std::printf("study,n,dofs,layouts,modes,wall_s,model_s,eigen_s,response_s,reduction_s,modal_updates,failed\n");
  // the paper's beta2 x beta3 map of the n = 3 example at 4, 2 and 1 degree
  for (double step : {4.0, 2.0, 1.0}) {
    const std::vector<double> angles = lumped::parse_range("0:360:" + std::to_string(step));
    run("layouts", n3, map_options(3, {{"mesh[2].position_angle", angles}, {"mesh[3].position_angle", angles}}), 30);
  }
  // n = 1 ... 6 generated helical meshes with quasi-rigid counter-shafts: 91 pressure angles of
  // mesh 1 by 361 position angles of mesh n (32,851 layouts)
  for (int n = 1; n <= 6; ++n) {
    test::SceneOptions so;
    so.shaft_model = lumped::ShaftModel::rigid;
    so.helix_angle = 20.0;
    lumped::Scene scene = test::generic_scene(n, so);
    scene.modal_ratio = 0.02;
    const int dofs = lumped::assemble(lumped::make_gear_train(scene)).n_dofs();
    // (n = 1 has no position angle to turn: mesh 1's defines the axes; 361 helix angles instead)
    const lumped::SweepParameter inner =
        n > 1 ? lumped::SweepParameter{"mesh[" + std::to_string(n) + "].position_angle", lumped::parse_range("0:360:1")}
              : lumped::SweepParameter{"mesh[1].helix_angle", lumped::parse_range("0:36:0.1")};
    run("coordinates", scene, map_options(n, {{"mesh[1].pressure_angle", lumped::parse_range("15:24:0.1")}, inner}), dofs);
  }
}
