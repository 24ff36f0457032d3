// Learns to bring a point mass to rest with AOLSPI, online, from a C++ control loop.
// Prints the greedy score before and after learning; exits non-zero if learning did not help.
#include <lspi/lspi.hpp>

#include <algorithm>
#include <cstdio>

int main() {
  lspi::LearningParameters learning;  // gamma, beta, K_theta, seed, solver
  learning.gamma = 0.95;
  lspi::Vector sigma(2);
  sigma << 0.1, 0.1;  // diag(Sigma) of the kernel (34)
  lspi::Aolspi agent(2, std::make_unique<lspi::ChebyshevActions>(-1.0, 1.0, /*M=*/2), sigma, learning,
                     lspi::DictionaryParameters{"coherence", /*mu0=*/0.5, /*p_e=*/1.0});

  lspi::Vector x(2), next(2);
  auto plant = [&](double u) {  // x'' = u, sampled at 0.1 s
    next << std::clamp(x[0] + 0.1 * x[1], -2.0, 2.0), std::clamp(x[1] + 0.1 * u, -2.0, 2.0);
    return -(next[0] * next[0] + 0.1 * next[1] * next[1]);
  };
  auto score = [&] {
    double total = 0.0;
    for (double x0 : {-0.8, -0.4, 0.4, 0.8}) {
      x << x0, 0.0;
      for (int t = 0; t < 60; ++t) { total += plant(agent.greedy(x)); x = next; }
    }
    return total / 4;
  };

  const double before = score();
  lspi::Rng rng(7);
  for (int trial = 0; trial < 80; ++trial) {
    x << rng.uniform(-1, 1), rng.uniform(-1, 1);
    for (int t = 0; t < 60; ++t) {
      const double u = agent.act(x, std::max(0.95 * (1 - t / 45.0), 0.05));  // schedule (33)
      const double r = plant(u);
      agent.update(x, u, r, next, /*terminal=*/false);
      x = next;
    }
  }
  const double after = score();
  std::printf("lspi %s: |D| = %ld, score before %.3f, after %.3f\n", lspi::version(),
              static_cast<long>(agent.dictionary().size()), before, after);
  return after > before ? 0 : 1;
}
