// Accuracy against cost on an analytic shape: for each max error and mode, the median build time
// of several runs, cells, bytes, and the error measured against the exact field at 10^6 points.
// Prints a Markdown table (docs/BENCHMARKS.md and the README quote it).
//
//   adf_sweep_analytic [shape] [runs]      e.g. adf_sweep_analytic torus 5

#include <adf/adf.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

using namespace adf;

int main(int argc, char** argv) {
    const std::string shape = argc > 1 ? argv[1] : "torus";
    const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
    const auto field = makeShape(shape);
    std::printf(
        "| mode | max error | cells | depth | bytes | texture | build s (median of %d) | "
        "max error near surface (10^6 pts) | RMS | worst error / claimed bound (10^6 pts) |\n",
        runs);
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    for (Mode mode : {Mode::Complete, Mode::Superficial})
        for (double e : {1e-2, 3e-3, 1e-3, 3e-4}) {
            BuildOptions o;
            o.mode = mode;
            o.maxError = e;
            o.maxDepth = 12;
            std::vector<double> times;
            Adf adf;
            for (int r = 0; r < runs; ++r) {
                const auto t0 = std::chrono::steady_clock::now();
                adf = buildAdf(*field, o);
                times.push_back(
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
            }
            std::sort(times.begin(), times.end());
            // Error near the surface (|d| <= 10 max errors, where the claimed bound is the
            // absolute one in both modes), and the worst ratio of error to the bound claimed at
            // each point, uniform over the whole domain.
            auto s = field->sampler();
            Query q(adf);
            std::mt19937 rng(1);
            std::uniform_real_distribution<double> u(0, 1);
            double maxErr = 0, sum2 = 0, worstRatio = 0;
            std::size_t n = 0, m = 0;
            const Box box = adf.frame.box();
            while (n < 1000000 || m < 1000000) {
                const Vec3 p = box.min + Vec3(u(rng), u(rng), u(rng)) * box.size();
                const double want = s->distance(p);
                const double err = std::abs(q.distance(p) - want);
                if (m < 1000000) {
                    worstRatio =
                        std::max(worstRatio, err / std::max(adf.bound.absolute,
                                                            adf.bound.relative * std::abs(want)));
                    ++m;
                }
                if (n < 1000000 && std::abs(want) <= 10 * e) {
                    maxErr = std::max(maxErr, err), sum2 += err * err, ++n;
                }
            }
            const auto dim = adf.texDim();
            std::printf(
                "| %s | %.0e | %llu | %d | %.2f MiB | %u×%u×%u | %.3f | %.2e | %.2e | %.3f |\n",
                modeName(mode), e, (unsigned long long)adf.cellCount, adf.depth,
                double(adf.totalBytes()) / (1 << 20), dim[0], dim[1], dim[2],
                times[times.size() / 2], maxErr, std::sqrt(sum2 / double(n)), worstRatio);
        }
    std::printf("\nShape: %s. Near surface: uniform points with |d| <= 10 max errors.\n",
                field->describe().c_str());
    return 0;
}
