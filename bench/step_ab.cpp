// Times the steps of a case in one process, alternating blocks of 8 steps that keep the pair
// forces (as a step before an output does) with blocks that do not (as the runner's other steps):
// both see the same machine at the same time, so the ratio holds on a shared host whose speed
// changes by ±30 % from one run to the next, where comparing two runs cannot see 5 %. The
// dynamics are the same either way (the pair forces are only read by outputs).
//
// usage: step_ab CASE.toml [THREADS=2] [STEPS=2000]   (after 200 steps of warm-up)
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "sinterdem/engine/simulation.hpp"
#include "sinterdem/io/case_reader.hpp"

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: step_ab CASE.toml [THREADS=2] [STEPS=2000]\n");
        return 2;
    }
    try {
        const sdem::Case c = sdem::read_case(argv[1]);
        omp_set_num_threads(argc > 2 ? std::atoi(argv[2]) : 2);
        const int steps = argc > 3 ? std::atoi(argv[3]) : 2000;
        sdem::Simulation sim(c);
        const double dt = c.simulation.time_step ? *c.simulation.time_step : sim.critical_time_step();
        for (int k = 0; k < 200; ++k) sim.advance(dt);
        double seconds[2] = {0.0, 0.0};
        int counted[2] = {0, 0};
        for (int block = 0; block * 8 < steps; ++block) {
            const int keep = block % 2 == 0 ? 1 : 0;
            const auto t0 = std::chrono::steady_clock::now();
            for (int k = 0; k < 8; ++k) sim.advance(dt, keep == 1);
            seconds[keep] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            counted[keep] += 8;
        }
        const double keep_us = 1e6 * seconds[1] / counted[1], skip_us = 1e6 * seconds[0] / counted[0];
        const double n = static_cast<double>(sim.particles().size());
        std::printf(
            "keeping pair forces: %.1f us/step (%.3g particle-steps/s); not keeping: %.1f us/step (%.3g); "
            "ratio %.3f\n",
            keep_us, 1e6 * n / keep_us, skip_us, 1e6 * n / skip_us, skip_us / keep_us);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "step_ab: %s\n", e.what());
        return 1;
    }
}
