// The local learning step of issue 13, measured: a 4-D state, M = 2 (P = 3), a Wendland kernel
// whose radius is set so that about 30 dictionary entries are active per state, at |D| = 10^3,
// 3 x 10^3 and 10^4. Times separately: the kernel vectors (neighbour index vs a full scan), the TD
// update (4)-(5) with the greedy next action, theta = A^{-1} b by SparseLU, a growth step; and the
// dense system's update and solve where they fit (|D| = 10^3), projected where they do not.
// bench/sparse.py builds and runs this and adds the NumPy reference; the binary also runs alone:
//   build/bench/bench/lspi_sparse_bench [--sizes 1000,3000,10000] [--out FILE]
#include "bench_timing.hpp"

#include "lspi/action_space.hpp"
#include "lspi/compact_kernel.hpp"
#include "lspi/neighbour_index.hpp"
#include "lspi/sparse_agents.hpp"
#include "lspi/sparse_td_system.hpp"
#include "lspi/sparse_theta.hpp"
#include "lspi/td_system.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using lspi::Index;
using lspi::Matrix;
using lspi::SparseBlockVector;
using lspi::Vector;
using lspi_bench::Summary;

namespace {
constexpr Index kDim = 4, kP = 3;
constexpr double kPi = 3.141592653589793;
constexpr double kGamma = 0.98;
constexpr int kTheta = 5;

std::string json(const Summary& s) {
  std::ostringstream o;
  o << "{\"reps\": " << s.reps << ", \"min_us\": " << s.min_us << ", \"p50_us\": " << s.p50_us
    << ", \"p99_us\": " << s.p99_us << ", \"max_us\": " << s.max_us << ", \"mean_us\": " << s.mean_us << "}";
  return o.str();
}

// States uniform in [-1, 1]^4 (scaled units, sigma = 1): with |D| points there, a ball of radius R
// holds |D| (pi^2 / 2) R^4 / 16 of them on average; R is chosen for 30.
double radius_for(Index entries, double active) {
  return std::pow(active * 16.0 / (static_cast<double>(entries) * kPi * kPi / 2.0), 0.25);
}

struct Local {
  Local(Index entries, double radius)
      : sigma(Vector::Ones(kDim)), kernel(sigma, radius), index(sigma, radius), system(kP, 1e-3), actions(-1.0, 1.0, 2),
        near(static_cast<std::size_t>(entries)), near2(static_cast<std::size_t>(entries)),
        union_entries(static_cast<std::size_t>(2 * entries)), u(static_cast<std::size_t>(kP * entries)),
        next(static_cast<std::size_t>(kP * entries)), v(static_cast<std::size_t>(2 * kP * entries)),
        k1(static_cast<std::size_t>(entries)), k2(static_cast<std::size_t>(entries)), psi(kP), coefficients(kP) {
    index.reserve(entries);
    system.reserve(entries, entries * 250);  // A's blocks: room for the pattern the stream fills in
  }

  // The sparse kernel vector of x: the index's entries and the kernel's values at them.
  SparseBlockVector kernel_vector(const Vector& x, std::vector<Index>& at, std::vector<double>& values) const {
    return SparseBlockVector{at.data(), values.data(), lspi::local_similarities(kernel, index, x, at.data(), values.data())};
  }

  void grow(const Vector& x) {
    const SparseBlockVector w = kernel_vector(x, near, k1);
    system.grow(w, 1.0);
    index.insert(x);
  }

  // One TD step (lines 13-14): k(s), k(s'), the greedy a' (7), u, v, A += u v^T, b += r u.
  void td_step(const Vector& s, double a, double r, const Vector& s2) {
    const SparseBlockVector ks = kernel_vector(s, near, k1);
    const SparseBlockVector ks2 = kernel_vector(s2, near2, k2);
    lspi::sparse_action_coefficients(ks2, system.theta(), coefficients);
    const double a2 = actions.greedy(coefficients);
    actions.basis(a, psi);
    for (Index i = 0; i < ks.count; ++i)
      for (Index j = 0; j < kP; ++j) u[static_cast<std::size_t>(i * kP + j)] = ks.values[i] * psi[j];
    actions.basis(a2, psi);
    for (Index i = 0; i < ks2.count; ++i)
      for (Index j = 0; j < kP; ++j) next[static_cast<std::size_t>(i * kP + j)] = ks2.values[i] * psi[j];
    const SparseBlockVector uu{ks.entries, u.data(), ks.count}, nn{ks2.entries, next.data(), ks2.count};
    const Index count = lspi::td_difference(uu, nn, kGamma, kP, union_entries.data(), v.data());
    last_u = uu;
    last_v = SparseBlockVector{union_entries.data(), v.data(), count};
    last_r = r;
    system.update(uu, last_v, r);
    active_sum += static_cast<double>(ks.count);
    ++active_steps;
  }

  Vector sigma;
  lspi::WendlandKernel kernel;
  lspi::NeighbourIndex index;
  lspi::SparseTdSystem system;
  lspi::ChebyshevActions actions;
  std::vector<Index> near, near2;
  std::vector<Index> union_entries;
  std::vector<double> u, next, v, k1, k2;
  Vector psi, coefficients;
  double active_sum = 0.0;
  long long active_steps = 0;
  SparseBlockVector last_u, last_v;  // the last TD update's vectors, for iLSTD's residual update
  double last_r = 0.0;
};

struct Transition {
  Vector s, s2;
  double a, r;
};

std::vector<Transition> stream(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> box(-0.9, 0.9), action(-1.0, 1.0);
  std::normal_distribution<double> step(0.0, 0.02);
  std::vector<Transition> out(n);
  for (auto& t : out) {
    t.s = Vector(kDim);
    for (Index k = 0; k < kDim; ++k) t.s[k] = box(gen);
    t.s2 = t.s;
    for (Index k = 0; k < kDim; ++k) t.s2[k] += step(gen);
    t.a = action(gen);
    t.r = -t.s.squaredNorm() - 0.1 * t.a * t.a;
  }
  return out;
}

// One trajectory, as a running plant gives it (the online case): each transition starts where
// the last one ended, s_{t+1} = s'_t, with the same steps of 0.02 per coordinate, reflected at
// the box's faces. Consecutive steps then share most of their active entries, and so most of
// the blocks of A they touch: the memory a step reads is mostly in cache from the step before,
// where the independent draws of stream() touch a fresh part of A every step (the worst case).
std::vector<Transition> trajectory(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> box(-0.9, 0.9), action(-1.0, 1.0);
  std::normal_distribution<double> step(0.0, 0.02);
  std::vector<Transition> out(n);
  Vector s(kDim);
  for (Index k = 0; k < kDim; ++k) s[k] = box(gen);
  for (auto& t : out) {
    t.s = s;
    t.s2 = s;
    for (Index k = 0; k < kDim; ++k) {
      double x = t.s2[k] + step(gen);
      if (x > 0.9) x = 1.8 - x;
      if (x < -0.9) x = -1.8 - x;
      t.s2[k] = x;
    }
    t.a = action(gen);
    t.r = -t.s.squaredNorm() - 0.1 * t.a * t.a;
    s = t.s2;
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<Index> sizes = {1000, 3000, 10000};
  std::string out_path, stream_kind = "random";
  Index solve_max = 3000;
  int ilstd_updates = 2, bicgstab_iterations = 50;
  double bicgstab_tolerance = 1e-6;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--sizes" && i + 1 < argc) {
      sizes.clear();
      std::stringstream list(argv[++i]);
      for (std::string item; std::getline(list, item, ',');) sizes.push_back(std::stol(item));
    } else if (arg == "--solve-max" && i + 1 < argc) {
      solve_max = std::stol(argv[++i]);
    } else if (arg == "--ilstd-updates" && i + 1 < argc) {
      ilstd_updates = std::stoi(argv[++i]);
    } else if (arg == "--stream" && i + 1 < argc) {
      stream_kind = argv[++i];
      if (stream_kind != "random" && stream_kind != "trajectory") {
        std::fprintf(stderr, "--stream: expected random or trajectory, got %s\n", stream_kind.c_str());
        return 2;
      }
    } else if (arg == "--out" && i + 1 < argc) {
      out_path = argv[++i];
    } else {
      std::fprintf(stderr, "usage: lspi_sparse_bench [--sizes 1000,3000,10000] [--solve-max 3000] [--ilstd-updates 2] [--stream random|trajectory] [--out FILE]\n");
      return 2;
    }
  }
  lspi_bench::Plan plan;
  plan.budget_s = 0.5;
  lspi_bench::Timer timer(plan);
  const auto no_setup = [](std::size_t) {};
  std::ostringstream rows;
  std::printf("%7s %6s %6s | %-21s | %-21s | %-21s | %-21s | %-21s | %9s | %s\n", "|D|", "R", "k", "kernel vec: index",
              "kernel vec: full scan", "TD update (+greedy)", "theta: SparseLU (1 call)", "growth step", "memory MB",
              "dense (measured or projected)");
  double dense_update_us_1000 = 0.0, dense_solve_us_1000 = 0.0;
  Index dense_n_1000 = 0;
  for (std::size_t si = 0; si < sizes.size(); ++si) {
    const Index entries = sizes[si];
    // 38 in the formula gives about 30 active: near the box's faces part of the ball is empty.
    const double radius = radius_for(entries, 38.0);
    Local local(entries, radius);
    std::mt19937_64 gen(entries);
    std::uniform_real_distribution<double> box(-1.0, 1.0);
    Matrix points(entries, kDim);
    for (Index i = 0; i < entries; ++i)
      for (Index k = 0; k < kDim; ++k) points(i, k) = box(gen);
    // The dictionary (a designed one: growth through the index, no sparsification rule), the last
    // 5 % of the growth steps timed.
    const Index untimed = entries - std::max<Index>(entries / 20, 20);
    std::vector<double> growth_ns;
    for (Index i = 0; i < entries; ++i) {
      const Vector x = points.row(i).transpose();
      const auto t0 = lspi_bench::Clock::now();
      local.grow(x);
      const auto t1 = lspi_bench::Clock::now();
      if (i >= untimed) growth_ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    }
    const Summary growth = lspi_bench::summarise(growth_ns);
    // Warm-up: A's pattern fills in as the stream visits the box (3 |D| transitions).
    const auto warm = stream(static_cast<std::size_t>(3 * entries), 1);
    for (const auto& t : warm) local.td_step(t.s, t.a, t.r, t.s2);
    // theta stays 0 here: the greedy action costs the same whatever its values.
    const auto timed = stream_kind == "trajectory" ? trajectory(20000, 2) : stream(20000, 2);
    local.active_sum = 0.0;
    local.active_steps = 0;
    const Summary td = timer.run([&](std::size_t i) {
      const auto& t = timed[i % timed.size()];
      local.td_step(t.s, t.a, t.r, t.s2);
    });
    const double active = local.active_sum / static_cast<double>(std::max<long long>(local.active_steps, 1));
    // iLSTD (sparse_theta.hpp, deviates from the paper): its theta update alone (the residual's
    // update and `updates` coordinate updates), and the learning step with it (TD + theta), on a
    // system whose residual mu = b - A theta is set up first.
    // Each step timed in its two parts with clock reads between them (the TD update, then the theta
    // update), so that the parts and their sum come from the same steps.
    lspi::IlstdTheta ilstd(ilstd_updates);
    ilstd.reset(local.system);
    lspi::ThetaReport ilstd_report;
    std::vector<double> td_part, theta_part, both;
    const std::size_t ilstd_steps = 5000;
    for (std::size_t i = 0; i < ilstd_steps; ++i) {
      const auto& t = timed[i % timed.size()];
      const auto t0 = lspi_bench::Clock::now();
      local.td_step(t.s, t.a, t.r, t.s2);
      const auto t1 = lspi_bench::Clock::now();
      ilstd.updated(local.last_u, local.last_v, local.last_r, local.system);
      ilstd.iterate(local.system, ilstd_report);
      const auto t2 = lspi_bench::Clock::now();
      td_part.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
      theta_part.push_back(std::chrono::duration<double, std::nano>(t2 - t1).count());
      both.push_back(std::chrono::duration<double, std::nano>(t2 - t0).count());
    }
    const Summary ilstd_td = lspi_bench::summarise(td_part);
    const Summary ilstd_theta = lspi_bench::summarise(theta_part);
    const Summary ilstd_step = lspi_bench::summarise(both);
    const double ilstd_residual = ilstd.residual().norm() / std::max(local.system.b().norm(), 1e-300);
    // The agent itself (sparse_agents.hpp), the online loop's learning step: a = act(s, 0.1), then
    // update(s, a, r, s') with iLSTD, on the same designed dictionary (restored) after the same
    // warm-up. Beside the parts above it adds the checks of every argument, the exploration, the
    // greedy action for act(), and it keeps k(s') for act(s') and the next update
    // (carried_kernel_vector.hpp). A coherence threshold of 1e-9 admits a point only where no
    // entry is active: the steps timed grow the dictionary rarely (counted).
    Summary agent_step;
    Index agent_growths = 0;
    {
      lspi::LearningParameters learning;
      learning.gamma = kGamma;
      learning.beta = 1e-3;
      learning.seed = 1;
      lspi::ThetaOptions theta;
      theta.solver = lspi::ThetaSolver::Ilstd;
      theta.updates = ilstd_updates;
      const lspi::DictionaryParameters dictionary{"coherence", 1e-9, 1.0, "wendland", radius};
      lspi::SparseAolspi agent(kDim, std::make_unique<lspi::ChebyshevActions>(-1.0, 1.0, 2), local.sigma, learning,
                               dictionary, theta);
      agent.reserve(entries + 64, entries * 300);
      agent.restore_dictionary(points);
      for (const auto& t : warm) agent.update(t.s, t.a, t.r, t.s2, false);
      const Index before = agent.dictionary_size();
      std::vector<double> step_ns;
      for (std::size_t i = 0; i < ilstd_steps; ++i) {
        const auto& t = timed[i % timed.size()];
        const auto t0 = lspi_bench::Clock::now();
        const double a = agent.act(t.s, 0.1);
        agent.update(t.s, a, t.r, t.s2, false);
        step_ns.push_back(std::chrono::duration<double, std::nano>(lspi_bench::Clock::now() - t0).count());
      }
      agent_step = lspi_bench::summarise(step_ns);
      agent_growths = agent.dictionary_size() - before;
    }
    // BiCGSTAB + incomplete LU (deviates from the paper): one warm-started call per size (it builds
    // the matrix and the preconditioner, as the exact solve does), timed once; up to --solve-max.
    double bicgstab_us = -1.0;
    lspi::ThetaReport bicgstab_report;
    if (entries <= solve_max) {
      lspi::BiCgStabTheta bicgstab(bicgstab_tolerance, bicgstab_iterations);
      const auto t0 = lspi_bench::Clock::now();
      bicgstab.solve(local.system, bicgstab_report);
      bicgstab_us = std::chrono::duration<double, std::micro>(lspi_bench::Clock::now() - t0).count();
    }
    // theta by SparseLU: one timed call (a factorisation takes seconds here), only up to
    // --solve-max entries; the learning step with the exact solve every K_theta steps is derived:
    // mean = TD mean + solve / K_theta, and its p99 is a solve step (1 step in K_theta solves).
    double solve_us = -1.0;
    if (entries <= solve_max) {
      const auto t0 = lspi_bench::Clock::now();
      const bool solved = local.system.solve();
      solve_us = std::chrono::duration<double, std::micro>(lspi_bench::Clock::now() - t0).count();
      if (!solved) std::printf("SparseLU failed at |D| = %ld\n", static_cast<long>(entries));
    }
    // Kernel vectors alone: through the index, and by a full scan of the dictionary.
    Vector full(entries);
    const Summary by_index = timer.run([&](std::size_t i) {
      const SparseBlockVector k = local.kernel_vector(timed[i % timed.size()].s, local.near, local.k1);
      lspi_bench::keep(k.count);
    });
    const Summary by_scan = timer.run([&](std::size_t i) {
      local.kernel.similarities(points, timed[i % timed.size()].s, full);
      lspi_bench::keep(full[0]);
    });
    const double memory_mb = (local.system.bytes() + 8.0 * static_cast<double>(points.size()) * 2.0 +
                              static_cast<double>(entries) * (4.0 * kDim + 16.0)) / 1e6;

    // The dense system: measured at the first size, projected (n^2 per update, n^3 per LU) beyond.
    const Index n = kP * entries;
    std::string dense_text;
    double dense_update_us = 0.0, dense_solve_us = 0.0;
    bool measured = false;
    if (si == 0 && entries <= 1000) {
      lspi::TdSystem dense(kP, 1e-3);
      dense.reserve(n);
      Vector w(entries);
      for (Index i = 0; i < entries; ++i) {
        local.kernel.similarities(points.topRows(i), points.row(i).transpose(), w.head(i));
        dense.grow(w.head(i), 1.0);
      }
      Vector du = Vector::Random(n) * 0.01, dv = Vector::Random(n) * 0.01;
      const Summary dupdate = timer.run(no_setup, [&](std::size_t) { dense.update(du, dv, 0.1); }, 1, 200);
      const Summary dsolve = timer.run(no_setup, [&](std::size_t) { dense.solve(); }, 1, 3);
      dense_update_us = dense_update_us_1000 = dupdate.p50_us;
      dense_solve_us = dense_solve_us_1000 = dsolve.p50_us;
      dense_n_1000 = n;
      measured = true;
    } else if (dense_n_1000 > 0) {
      const double ratio = static_cast<double>(n) / static_cast<double>(dense_n_1000);
      dense_update_us = dense_update_us_1000 * ratio * ratio;
      dense_solve_us = dense_solve_us_1000 * ratio * ratio * ratio;
    }
    const double dense_gb = 8.0 * static_cast<double>(n) * static_cast<double>(n) / 1e9;
    char dense_buffer[160];
    std::snprintf(dense_buffer, sizeof dense_buffer, "%s: update %.0f us, LU %.2f s, A %.2f GB",
                  measured ? "measured" : "projected", dense_update_us, dense_solve_us * 1e-6, dense_gb);
    dense_text = dense_update_us > 0 ? dense_buffer : "not measured";
    char solve_text[64];
    if (solve_us >= 0) std::snprintf(solve_text, sizeof solve_text, "%14.2f s", solve_us * 1e-6);
    else std::snprintf(solve_text, sizeof solve_text, "%16s", "not run");
    std::printf("%7ld %6.3f %6.1f | p50 %6.2f p99 %7.2f | p50 %6.2f p99 %7.2f | p50 %6.2f p99 %7.2f | %s | p50 %6.2f p99 %7.2f | %9.1f | %s\n",
                static_cast<long>(entries), radius, active, by_index.p50_us, by_index.p99_us, by_scan.p50_us,
                by_scan.p99_us, td.p50_us, td.p99_us, solve_text, growth.p50_us, growth.p99_us,
                memory_mb, dense_text.c_str());
    std::printf("%7s %6s %6s   A: %ld blocks (%.1f per entry), %.1f M non-zeros; learning step with the exact solve every %d steps (derived): mean %s\n",
                "", "", "", static_cast<long>(local.system.blocks()),
                static_cast<double>(local.system.blocks()) / static_cast<double>(entries),
                static_cast<double>(local.system.nonzeros()) * 1e-6, kTheta,
                solve_us >= 0 ? (std::to_string(static_cast<long long>(td.mean_us + solve_us / kTheta)) + " us").c_str() : "-");
    std::printf("%7s %6s %6s   theta options (deviating from the paper): iLSTD (%d updates/step): TD p50 %.2f p99 %.2f, "
                "theta p50 %.2f p99 %.2f, together p50 %.2f p99 %.2f us (residual %.3g, %lld skipped); BiCGSTAB+ILUT "
                "(tol %.0e, <= %d it.) 1 call %s (%d it., residual %.2g, %s)\n",
                "", "", "", ilstd_updates, ilstd_td.p50_us, ilstd_td.p99_us, ilstd_theta.p50_us, ilstd_theta.p99_us,
                ilstd_step.p50_us, ilstd_step.p99_us,
                ilstd_residual, ilstd_report.failures, bicgstab_tolerance, bicgstab_iterations,
                bicgstab_us >= 0 ? (std::to_string(bicgstab_us * 1e-6).substr(0, 6) + " s").c_str() : "not run",
                bicgstab_report.last_iterations, bicgstab_report.last_residual,
                bicgstab_us < 0 ? "not run" : bicgstab_report.failures == 0 ? "converged" : "NOT converged");
    std::printf("%7s %6s %6s   the agent's step (SparseAolspi, act + update, iLSTD): p50 %.2f p99 %.2f us (%ld growths in %zu steps)\n",
                "", "", "", agent_step.p50_us, agent_step.p99_us, static_cast<long>(agent_growths), ilstd_steps);
    if (si > 0) rows << ",\n";
    rows << "  {\"entries\": " << entries << ", \"features\": " << n << ", \"radius\": " << radius
         << ", \"active_mean\": " << active << ", \"blocks\": " << local.system.blocks()
         << ",\n   \"kernel_vector_index\": " << json(by_index) << ",\n   \"kernel_vector_full_scan\": " << json(by_scan)
         << ",\n   \"td_update\": " << json(td) << ",\n   \"theta_sparse_lu_us\": " << solve_us
         << ",\n   \"ilstd\": {\"updates\": " << ilstd_updates << ", \"td_update\": " << json(ilstd_td)
         << ", \"theta_update\": " << json(ilstd_theta)
         << ", \"learning_step\": " << json(ilstd_step) << ", \"relative_residual\": " << ilstd_residual
         << ", \"skipped\": " << ilstd_report.failures << "}"
         << ",\n   \"agent_step\": {\"act_and_update\": " << json(agent_step) << ", \"growths\": " << agent_growths
         << ", \"steps\": " << ilstd_steps << "}"
         << ",\n   \"bicgstab\": {\"tolerance\": " << bicgstab_tolerance << ", \"max_iterations\": " << bicgstab_iterations
         << ", \"call_us\": " << bicgstab_us << ", \"iterations\": " << bicgstab_report.last_iterations
         << ", \"relative_residual\": " << bicgstab_report.last_residual << ", \"converged\": "
         << (bicgstab_report.failures == 0 && bicgstab_us >= 0 ? "true" : "false") << "}"
         << ",\n   \"growth\": " << json(growth)
         << ",\n   \"memory_mb\": " << memory_mb << ", \"dense\": {\"measured\": " << (measured ? "true" : "false")
         << ", \"update_us\": " << dense_update_us << ", \"lu_us\": " << dense_solve_us << ", \"A_gb\": " << dense_gb
         << "}}";
    std::fflush(stdout);
  }
  if (!out_path.empty()) {
    std::ofstream out(out_path);
    out << "{\"compiler_flags\": \"" <<
#ifdef LSPI_BENCH_CXX_FLAGS
        LSPI_BENCH_CXX_FLAGS
#else
        "unknown"
#endif
        << "\", \"state_dim\": " << kDim << ", \"P\": " << kP << ", \"k_theta\": " << kTheta
        << ", \"kernel\": \"wendland\", \"stream\": \"" << stream_kind << "\", \"rows\": [\n" << rows.str() << "\n]}\n";
  }
  return 0;
}
