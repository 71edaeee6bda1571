// Google Benchmark programs of the core: build, pack and point queries on analytic shapes.

#include <adf/adf.h>

#include <benchmark/benchmark.h>

#include <random>

using namespace adf;

namespace {

Adf makeAdf(Mode mode, double maxError) {
    const auto field = makeShape("torus");
    BuildOptions o;
    o.mode = mode;
    o.maxError = maxError;
    o.maxDepth = 12;
    return buildAdf(*field, o);
}

void BM_BuildTorus(benchmark::State& state) {
    const auto field = makeShape("torus");
    BuildOptions o;
    o.mode = state.range(1) ? Mode::Complete : Mode::Superficial;
    o.maxError = 1e-3 / double(state.range(0));
    o.maxDepth = 12;
    for (auto _ : state) benchmark::DoNotOptimize(buildAdf(*field, o));
}
BENCHMARK(BM_BuildTorus)->Args({1, 0})->Args({4, 0})->Args({1, 1})->Unit(benchmark::kMillisecond);

void BM_QueryUniform(benchmark::State& state) {
    const Adf adf = makeAdf(Mode::Superficial, 1e-3);
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Vec3> pts(1 << 16);
    for (auto& p : pts) p = adf.frame.toWorld(Vec3(u(rng), u(rng), u(rng)));
    Query q(adf);
    std::size_t i = 0;
    for (auto _ : state) benchmark::DoNotOptimize(q.distance(pts[i++ & (pts.size() - 1)]));
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_QueryUniform);

void BM_QueryAlongRays(benchmark::State& state) {
    const Adf adf = makeAdf(Mode::Superficial, 1e-3);
    Query q(adf);
    q.setCoherent(state.range(0) != 0);
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(0, 1);
    Vec3 a = adf.frame.toWorld(Vec3(u(rng), u(rng), u(rng))), b = a;
    int step = 0;
    for (auto _ : state) {
        if (step++ % 256 == 0)
            a = adf.frame.toWorld(Vec3(u(rng), u(rng), u(rng))),
            b = adf.frame.toWorld(Vec3(u(rng), u(rng), u(rng)));
        benchmark::DoNotOptimize(q.distance(a + (b - a) * ((step % 256) / 256.0)));
    }
    state.SetItemsProcessed(state.iterations());
    state.counters["probes/query"] = double(q.probes()) / double(state.iterations());
}
BENCHMARK(BM_QueryAlongRays)->Arg(0)->Arg(1);

} // namespace

BENCHMARK_MAIN();
