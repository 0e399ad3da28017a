// Cost of the lumped model against n: assembly, the dense modal solve, and classification,
// for Timoshenko and quasi-rigid counter-shafts. Run: build/bench/bench_modes
#include <benchmark/benchmark.h>

#include "gearvib/lumped/classify.hpp"
#include "gearvib/lumped/gear_train.hpp"
#include "gearvib/lumped/modes.hpp"
#include "gearvib/lumped/system.hpp"
#include "test_scenes.hpp"

namespace {

using namespace gearvib;

lumped::Scene scene_for(const benchmark::State& state) {
  test::SceneOptions o;
  o.shaft_model = state.range(1) ? lumped::ShaftModel::rigid : lumped::ShaftModel::timoshenko;
  o.helix_angle = 20.0;
  return test::generic_scene(static_cast<int>(state.range(0)), o);
}

void label(benchmark::State& state, int dofs) {
  state.counters["dofs"] = dofs;
  state.SetLabel(state.range(1) ? "rigid" : "timoshenko");
}

void BM_Assemble(benchmark::State& state) {
  const lumped::Scene scene = scene_for(state);
  int dofs = 0;
  for (auto _ : state) {
    const lumped::System system = lumped::assemble(lumped::make_gear_train(scene));
    dofs = system.n_dofs();
    benchmark::DoNotOptimize(system.stiffness.data());
  }
  label(state, dofs);
}

void BM_AssembleAndSolve(benchmark::State& state) {
  const lumped::Scene scene = scene_for(state);
  int dofs = 0;
  for (auto _ : state) {
    const lumped::System system = lumped::assemble(lumped::make_gear_train(scene));
    const lumped::ModalResult modes = lumped::solve_modes(system);
    dofs = system.n_dofs();
    benchmark::DoNotOptimize(modes.frequencies_hz.data());
  }
  label(state, dofs);
}

void BM_Classify(benchmark::State& state) {
  const lumped::Scene scene = scene_for(state);
  const lumped::System system = lumped::assemble(lumped::make_gear_train(scene));
  const lumped::ModalResult modes = lumped::solve_modes(system);
  for (auto _ : state) {
    const auto classes = lumped::classify_modes(system, modes);
    benchmark::DoNotOptimize(classes.data());
  }
  label(state, system.n_dofs());
}

void sizes(benchmark::internal::Benchmark* b) {
  for (int rigid : {0, 1})
    for (int n : {1, 2, 3, 5, 10, 20, 30, 40, 50}) b->Args({n, rigid});
  b->Unit(benchmark::kMillisecond);
}

BENCHMARK(BM_Assemble)->Apply(sizes);
BENCHMARK(BM_AssembleAndSolve)->Apply(sizes);
BENCHMARK(BM_Classify)->Apply(sizes);

}  // namespace

BENCHMARK_MAIN();
