// The vector-action agents (issue 14, cpp/include/lspi/vector_agents.hpp) at |D| = 121 (an 11 x 11
// RBF grid over a 2-D state: the kernel vector, coefficients and argmax of AOLSPI at that size):
// the greedy action for d_a = 2, M = 2 with the total-degree and the tensor basis, and the learning
// step (TD update with the greedy next action, theta = A^{-1} b every K_theta = 5 steps) beside
// d_a = 1. bench/vector_agents.py builds and runs it beside its NumPy reference. JSON on stdout.
//
// Usage: lspi_vector_agents_bench [--budget S]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "bench_timing.hpp"
#include "lspi/vector_agents.hpp"

using namespace lspi;

namespace {
Vector vec(std::initializer_list<double> values) {
  Vector v(static_cast<Index>(values.size()));
  Index i = 0;
  for (double x : values) v[i++] = x;
  return v;
}

struct Case {
  const char* name;
  int dims;
  ActionBasisKind kind;
};
}  // namespace

int main(int argc, char** argv) {
  lspi_bench::Plan plan;
  for (int i = 1; i + 1 < argc; i += 2)
    if (!std::strcmp(argv[i], "--budget")) plan.budget_s = std::atof(argv[i + 1]);
  const Case cases[] = {{"d_a=1", 1, ActionBasisKind::TotalDegree},
                        {"d_a=2 total_degree", 2, ActionBasisKind::TotalDegree},
                        {"d_a=2 tensor", 2, ActionBasisKind::Tensor}};
  const RbfFeatures basis(rbf_grid(vec({-3.14, -47.0}), vec({3.14, 47.0}), {11, 11}), vec({0.2, 50.0}));
  std::printf("{\"entries\": %ld, \"flags\": \"%s\", \"rows\": [", static_cast<long>(basis.size()),
#ifdef LSPI_BENCH_CXX_FLAGS
              LSPI_BENCH_CXX_FLAGS
#else
              ""
#endif
  );
  bool first = true;
  for (const Case& c : cases) {
    for (const Solver solver : {Solver::Direct, Solver::ShermanMorrison}) {
      const Vector low = Vector::Constant(c.dims, -3.0), high = Vector::Constant(c.dims, 3.0);
      const VectorActions actions(low, high, 2, c.kind);
      LearningParameters p;
      p.gamma = 0.98;
      p.solver = solver;
      VectorOlspi agent(basis, actions, p);
      const Index n = agent.feature_count();
      // A learnt-looking theta (random, with A = beta I kept): the greedy step's cost does not
      // depend on the values, only on the coefficients' shape.
      Rng rng(3);
      Vector theta(n);
      for (Index k = 0; k < n; ++k) theta[k] = rng.uniform(-1.0, 1.0);
      agent.restore_system(Matrix::Identity(n, n) * p.beta, Vector::Zero(n), theta, 0);
      std::vector<Vector> states(256, Vector(2)), next_states(256, Vector(2));
      for (std::size_t i = 0; i < states.size(); ++i) {
        states[i] << rng.uniform(-3.1, 3.1), rng.uniform(-47.0, 47.0);
        next_states[i] = states[i];
        next_states[i][0] += 0.01;
      }
      Vector greedy(c.dims), action(c.dims);
      lspi_bench::Timer timer(plan);
      lspi_bench::Summary g{};
      if (solver == Solver::Direct) {
        g = timer.run([&](std::size_t i) {
          agent.greedy(states[i % states.size()], greedy);
          lspi_bench::keep(greedy[0]);
        });
      }
      // The learning step on a stream of nearby states, whole K_theta cycles.
      const lspi_bench::Summary step = timer.run(
          [](std::size_t) {},
          [&](std::size_t i) {
            const Vector& s = states[i % states.size()];
            for (int d = 0; d < c.dims; ++d) action[d] = rng.uniform(-3.0, 3.0);
            agent.update(s, action, -s.squaredNorm(), next_states[i % states.size()], false);
          },
          5);
      std::printf("%s\n  {\"case\": \"%s\", \"dims\": %d, \"basis\": \"%s\", \"terms\": %ld, \"features\": %ld, "
                  "\"solver\": \"%s\", \"greedy_p50_us\": %.4f, \"greedy_mean_us\": %.4f, \"greedy_p99_us\": %.4f, "
                  "\"step_p50_us\": %.3f, \"step_mean_us\": %.3f, \"step_p99_us\": %.3f, \"reps\": %zu}",
                  first ? "" : ",", c.name, c.dims, c.kind == ActionBasisKind::Tensor ? "tensor" : "total_degree",
                  static_cast<long>(actions.basis_size()), static_cast<long>(n),
                  solver == Solver::Direct ? "direct" : "sherman-morrison", g.p50_us, g.mean_us, g.p99_us,
                  step.p50_us, step.mean_us, step.p99_us, step.reps);
      first = false;
    }
  }
  std::printf("\n]}\n");
  return 0;
}
