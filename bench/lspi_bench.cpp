// lspi_bench: per-call latency of the lspi core's per-step paths (issue #5).
//
// For each dictionary size |D| (n = (M+1)|D| features, M = 2) an AOLSPI agent on the DC-motor
// pendulum is built with a dictionary of |D| states on a regular grid over the state box, restored
// directly (KernelAgent::restore_dictionary) together with A = I (restore_system). The kernel
// variances are chosen from the grid spacing so that every state inside the box has a similarity
// of at least exp(-1/4) = 0.78 > mu0 = 0.5 to its nearest grid point: the coherence test never
// admits a point, the dictionary has stopped growing, and the timed learning steps run exactly the
// per-step path of a long learning run (sparsification test, features, greedy next action, TD
// update, policy improvement every K_theta = 5 steps). Transitions come from the pendulum model
// (pendulum_model.hpp) from random states and actions, drawn before timing.
//
// After the per-size measurements, the wall time of whole pendulum "study runs" (section 4.2):
// AOLSPI with the Sherman-Morrison solver learning 300 trials x 150 steps through lspi::learn, with
// the score (37) (lspi::score: 35 states x 50 greedy steps) after every trial, on the real FMU
// through the native host (lspi::FmuSimulator) when the built FMU is available, else on the C++
// model of pendulum_model.hpp (the JSON says which, and why).
//
// Only the library is measured: nothing here reimplements a code path of the core.
//
// Each operation is warmed up, then timed call by call with std::chrono::steady_clock; latencies
// go into a preallocated vector; min / p50 / p99 / max / mean are reported in microseconds. The
// program writes JSON to stdout, or to --out FILE.
//
// Usage: lspi_bench [--sizes 40,80,121,242,484] [--budget SECONDS] [--repeats MAX] [--quick]
//                   [--study-runs R] [--study-trials T] [--study-steps S] [--study-seed SEED]
//                   [--study-plant auto|fmu|model] [--fmu DIR] [--study-only | --no-study]
//                   [--out FILE]

#include "bench_timing.hpp"
#include "pendulum_model.hpp"

#include "lspi/lspi.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#ifndef LSPI_BENCH_CXX_FLAGS
#define LSPI_BENCH_CXX_FLAGS "unknown"
#endif
// The extracted dc_motor_pendulum FMU in the build tree (bench/CMakeLists.txt), when the plants
// were built.
#ifndef LSPI_BENCH_FMU_DIR
#define LSPI_BENCH_FMU_DIR ""
#endif

namespace {

using lspi::Index;
using lspi::Matrix;
using lspi::Solver;
using lspi::Vector;
using lspi_bench::Plan;
using lspi_bench::Summary;
using lspi_bench::Timer;

constexpr double kPi = lspi_bench::PendulumModel::kPi;
constexpr int kDegree = 2;  // M
constexpr Index kBlock = kDegree + 1;
constexpr int kTheta = 5;  // K_theta
constexpr double kGamma = 0.98;
constexpr double kMu0 = 0.5;
constexpr Index kPool = 4096;  // transitions cycled through by the learning step

// --------------------------------------------------------------------------------- the set-up

// The bench's own pool keeps one state per column: a column of a column-major matrix is
// contiguous, so each timed call gets its state as a ConstVectorRef without a copy (a row would be
// copied into a temporary inside the timed call). The core's point sets are one per row.
struct Transitions {
  Matrix s, s2;  // 2 x kPool
  Vector a, r;
};

struct SizeSetup {
  Index entries = 0, n = 0;
  int grid_alpha = 0, grid_omega = 0;
  Matrix grid;  // entries x 2, one point per row (lspi::rbf_grid)
  Vector sigma;
  Vector theta0;
  Transitions pool;
  Vector far_state, far_next;  // a state the coherence test admits (for the growth)
};

SizeSetup make_setup(Index entries, std::uint64_t seed) {
  SizeSetup z;
  z.entries = entries;
  z.n = kBlock * entries;
  // The most nearly square factorisation entries = na * nw, na <= nw.
  int na = 1;
  for (int f = 1; static_cast<Index>(f) * f <= entries; ++f)
    if (entries % f == 0) na = f;
  const int nw = static_cast<int>(entries / na);
  z.grid_alpha = na;
  z.grid_omega = nw;
  const double lo[2] = {-kPi, -15 * kPi}, hi[2] = {kPi, 15 * kPi};
  // Row i * nw + j = (alpha_i, omega_j), linspace in each coordinate (as numpy_reference.py).
  z.grid = lspi::rbf_grid(Eigen::Vector2d(lo[0], lo[1]), Eigen::Vector2d(hi[0], hi[1]), {na, nw});
  // sigma_d = h_d^2 (h_d the grid spacing): half a spacing in both coordinates gives
  // exp(-0.5 (1/4 + 1/4)) = 0.78 > mu0. A single line of points gets sigma_d = (hi - lo)^2.
  z.sigma.resize(2);
  const int counts[2] = {na, nw};
  for (int d = 0; d < 2; ++d) {
    const double h = counts[d] == 1 ? hi[d] - lo[d] : (hi[d] - lo[d]) / (counts[d] - 1);
    z.sigma[d] = h * h;
  }
  lspi::Rng rng(seed);
  z.theta0.resize(z.n);
  for (Index k = 0; k < z.n; ++k) z.theta0[k] = rng.uniform(-1.0, 1.0);
  z.pool.s.resize(2, kPool);
  z.pool.s2.resize(2, kPool);
  z.pool.a.resize(kPool);
  z.pool.r.resize(kPool);
  const lspi::PendulumSwingup task;
  for (Index t = 0; t < kPool; ++t) {
    double alpha = rng.uniform(-kPi, kPi), omega = rng.uniform(-15 * kPi, 15 * kPi);
    const double a = rng.uniform(-3.0, 3.0);
    z.pool.s.col(t) << alpha, omega;
    z.pool.a[t] = a;
    z.pool.r[t] = task.outcome(z.pool.s.col(t), a, z.pool.s.col(t)).reward;
    lspi_bench::PendulumModel::advance(alpha, omega, a);
    z.pool.s2.col(t) << alpha, omega;
  }
  // Outside the box by 1.5 spacings in alpha: similarity to every entry <= exp(-1.125) < mu0.
  z.far_state.resize(2);
  z.far_state << kPi + 1.5 * std::sqrt(z.sigma[0]), 0.0;
  z.far_next = z.far_state;
  return z;
}

std::unique_ptr<lspi::Aolspi> make_agent(const SizeSetup& z, Solver solver) {
  lspi::LearningParameters p;
  p.gamma = kGamma;
  p.beta = 1.0;
  p.k_theta = kTheta;
  p.seed = 7;
  p.solver = solver;
  lspi::DictionaryParameters d;
  d.rule = "coherence";
  d.threshold = kMu0;
  d.trust_radius = 1.0;
  auto agent = std::make_unique<lspi::Aolspi>(2, std::make_unique<lspi::ChebyshevActions>(-3.0, 3.0, kDegree),
                                              z.sigma, p, d);
  agent->restore_dictionary(z.grid);
  const Matrix identity = Matrix::Identity(z.n, z.n);
  const Vector b = Vector::Zero(z.n);
  if (solver == Solver::Direct)
    agent->restore_system(identity, b, z.theta0, 0);
  else
    agent->restore_system(identity, b, z.theta0, 0, /*is_inverse=*/true, Vector::Ones(z.n));
  return agent;
}

// phi(s, a) exactly as Aolspi::features computes it, from the public pieces.
void features_of(const lspi::Aolspi& agent, lspi::ConstVectorRef s, double a, Vector& k, Vector& psi,
                 lspi::VectorRef out) {
  agent.kernel().similarities(agent.dictionary().points(), s, k);
  agent.actions().basis(a, psi);
  lspi::product_features(k, psi, out);
}

// ------------------------------------------------------------------------------------ results

struct Result {
  std::string op, solver, impl = "cpp";
  Index entries = 0, n = 0;
  Summary s;
  std::map<std::string, double> extra;
};

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '\n') {
      o += "\\n";
      continue;
    }
    o += c;
  }
  return o + "\"";
}

void write_result(std::ostream& o, const Result& r) {
  o << "{\"op\": " << json_string(r.op) << ", \"solver\": " << json_string(r.solver)
    << ", \"impl\": " << json_string(r.impl) << ", \"entries\": " << r.entries << ", \"n\": " << r.n
    << ", \"reps\": " << r.s.reps << ", \"min_us\": " << json_number(r.s.min_us)
    << ", \"p50_us\": " << json_number(r.s.p50_us) << ", \"p99_us\": " << json_number(r.s.p99_us)
    << ", \"max_us\": " << json_number(r.s.max_us) << ", \"mean_us\": " << json_number(r.s.mean_us);
  for (const auto& [key, value] : r.extra) o << ", " << json_string(key) << ": " << json_number(value);
  o << "}";
}

// ------------------------------------------------------------------------------ the plant

// The pendulum the study run and the FMU evaluation step use: the built FMU on the native host, or
// the C++ model. `kind` is "fmu" or "model"; `detail` says which FMU, or why the model.
struct Plant {
  std::unique_ptr<lspi::Simulator> simulator;
  std::string kind, detail;
  double max_abs_diff_vs_model = -1;  // FMU against pendulum_model.hpp over a test trajectory
};

// The score's initial states, one per column, for the bench's own loops. Task::score_states() (and
// lspi::evaluate) give one state per row (K x state_dim) since commit 7a89e48, one per column
// before; the two are told apart by the shape (K = 35 for the pendulum), so the bench builds
// against either. lspi::score() itself needs no help.
Matrix score_states_by_column(const lspi::Task& task) {
  Matrix s = task.score_states();
  const Index d = task.state_dim();
  if (s.rows() == d && s.cols() != d) return s;
  if (s.cols() == d) return s.transpose();
  throw std::runtime_error("Task::score_states(): neither state_dim x K nor K x state_dim");
}

// The FMU's trajectory against the C++ model's: 35 episodes of 50 steps from S_0 with a
// bang-bang input. They integrate the same equations with the same RK4 step.
double compare_with_model(lspi::Simulator& fmu) {
  lspi_bench::PendulumModel model;
  const Matrix starts = score_states_by_column(lspi::PendulumSwingup());
  Vector a(2), b(2);
  double diff = 0;
  for (Index e = 0; e < starts.cols(); ++e) {
    fmu.set_state(starts.col(e));
    model.set_state(starts.col(e));
    for (int t = 0; t < 50; ++t) {
      const double u = ((t / 7 + e) % 2) ? 3.0 : -2.5;
      fmu.step(u, a);
      model.step(u, b);
      diff = std::max(diff, (a - b).cwiseAbs().maxCoeff());
    }
  }
  return diff;
}

// choice: "auto" (the FMU if it is there and opens, else the model), "fmu" (or fail), "model".
Plant open_plant(const std::string& choice, const std::string& fmu_dir) {
  Plant plant;
  auto model = [&](const std::string& why) {
    plant.simulator = std::make_unique<lspi_bench::PendulumModel>();
    plant.kind = "model";
    plant.detail = "C++ model bench/pendulum_model.hpp (" + why + ")";
  };
  if (choice == "model") {
    model("--study-plant model");
    return plant;
  }
  std::string why;
  if (fmu_dir.empty()) {
    why = "no built FMU: configure with -DLSPI_BUILD_PLANTS=ON (needs fmpy's FMI headers) or pass --fmu DIR";
  } else if (!std::filesystem::exists(std::filesystem::path(fmu_dir) / "modelDescription.xml")) {
    why = "no extracted FMU at " + fmu_dir;
  } else {
    try {
      plant.simulator = std::make_unique<lspi::FmuSimulator>(fmu_dir, "u", std::vector<std::string>{"alpha", "alpha_dot"},
                                                             std::vector<std::string>{"alpha0", "alpha_dot0"});
      plant.kind = "fmu";
      plant.detail = "dc_motor_pendulum FMU on the native host (lspi::FmuSimulator), " + fmu_dir;
    } catch (const std::exception& e) {
      why = std::string("the FMU did not open: ") + e.what();
    }
    if (plant.kind == "fmu") {
      plant.max_abs_diff_vs_model = compare_with_model(*plant.simulator);
      return plant;
    }
  }
  if (choice == "fmu") throw std::runtime_error("--study-plant fmu: " + why);
  model(why);
  return plant;
}

// ------------------------------------------------------------------------------- study runs

// One run of the pendulum study (section 4.2, Table 5) for AOLSPI with Sherman-Morrison: the
// public loop lspi::learn, one trial at a time, and the score (37) after every trial.
struct StudyConfig {
  bool enabled = true, only = false;
  int runs = 1;
  long long trials = 300, steps = 150;
  std::uint64_t seed = 1;
  std::string plant = "auto", fmu_dir = LSPI_BENCH_FMU_DIR;
};

// CPU time of this process: with wall time, shows whether the run had a core to itself.
double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct StudyRun {
  std::uint64_t seed = 0;
  double cpu_s = 0;
  double wall_s = 0, learn_s = 0, score_s = 0, learn_s_second_half = 0, score_s_second_half = 0;
  long long learning_steps = 0, learning_steps_second_half = 0, eval_steps = 0, failed_solves = 0;
  Index dictionary_size = 0, capacity = 0;
  double final_score = 0, best_score = -1e300;
};

StudyRun study_run(lspi::Simulator& simulator, std::uint64_t seed, long long trials, long long steps) {
  using lspi_bench::Clock;
  const lspi::PendulumSwingup task;
  lspi::TaskEnvironment env(task, simulator);
  lspi::LearningParameters p;  // Table 5 (python/lspi/studies/presets/pendulum.toml)
  p.gamma = 0.99;
  p.beta = 1e-3;
  p.k_theta = 5;
  p.seed = seed;
  p.solver = Solver::ShermanMorrison;
  lspi::DictionaryParameters d;
  d.rule = "coherence";
  d.threshold = 0.5;
  d.trust_radius = 1.0;
  const Vector sigma = Eigen::Vector2d(0.2, 50.0);
  const auto wall_start = Clock::now();
  const double cpu_start = process_cpu_s();
  lspi::Aolspi agent(2, std::make_unique<lspi::ChebyshevActions>(-3.0, 3.0, 2), sigma, p, d);
  const lspi::ExplorationSchedule schedule(0.95, 0.05, steps, lspi::ExplorationSchedule::Clock::PerTrial);
  const Index eval_states = score_states_by_column(task).cols();
  StudyRun r;
  r.seed = seed;
  for (long long trial = 0; trial < trials; ++trial) {
    const auto t0 = Clock::now();
    const auto records = lspi::learn(agent, env, 1, steps, schedule);
    const auto t1 = Clock::now();
    const double score = lspi::score(agent, env, task);
    const auto t2 = Clock::now();
    const double learn = std::chrono::duration<double>(t1 - t0).count();
    const double scoring = std::chrono::duration<double>(t2 - t1).count();
    r.learn_s += learn;
    r.score_s += scoring;
    r.learning_steps += records.front().steps;
    r.eval_steps += eval_states * task.score_steps();  // never terminal or truncated
    if (2 * trial >= trials) {
      r.learn_s_second_half += learn;
      r.score_s_second_half += scoring;
      r.learning_steps_second_half += records.front().steps;
    }
    r.final_score = score;
    r.best_score = std::max(r.best_score, score);
  }
  r.wall_s = std::chrono::duration<double>(Clock::now() - wall_start).count();
  r.cpu_s = process_cpu_s() - cpu_start;
  r.dictionary_size = agent.dictionary().size();
  r.capacity = agent.td().capacity();
  r.failed_solves = agent.failed_solves();
  return r;
}

// ------------------------------------------------------------------------------- measurements

struct Bench {
  Plan plan;
  std::vector<Result> results;
  std::vector<std::string> problems;
  double sink = 0;
  Plant plant;  // for greedy_eval_step[fmu] and the study runs
  StudyConfig study;
  std::vector<StudyRun> study_runs;
  double study_wall_s = 0;

  Result& add(const std::string& op, const std::string& solver, const SizeSetup& z, const Summary& s) {
    Result r;
    r.op = op;
    r.solver = solver;
    r.entries = z.entries;
    r.n = z.n;
    r.s = s;
    results.push_back(r);
    std::fprintf(stderr, "  %-22s %-17s n=%5ld  p50 %10.3f us  p99 %10.3f us  (%zu reps)\n", op.c_str(),
                 solver.c_str(), static_cast<long>(z.n), s.p50_us, s.p99_us, s.reps);
    return results.back();
  }

  void run_size(Index entries);
  void run_study();
};

void Bench::run_study() {
  std::fprintf(stderr, "study runs: AOLSPI (Sherman-Morrison), %lld trials x %lld steps + score after each trial, %s\n",
               study.trials, study.steps, plant.detail.c_str());
  const auto start = lspi_bench::Clock::now();
  for (int k = 0; k < study.runs; ++k) {
    const StudyRun r = study_run(*plant.simulator, study.seed + static_cast<std::uint64_t>(k), study.trials, study.steps);
    std::fprintf(stderr,
                 "  run %d (seed %llu): %.3f s wall, %.3f s CPU (learn %.3f s = %.2f us/step, score %.3f s = %.3f us/step), |D| = %ld, "
                 "final score %.1f\n",
                 k + 1, static_cast<unsigned long long>(r.seed), r.wall_s, r.cpu_s, r.learn_s,
                 r.learn_s / std::max<long long>(1, r.learning_steps) * 1e6, r.score_s,
                 r.score_s / std::max<long long>(1, r.eval_steps) * 1e6, static_cast<long>(r.dictionary_size),
                 r.final_score);
    if (!std::isfinite(r.final_score)) problems.push_back("a study run ended with a non-finite score");
    study_runs.push_back(r);
  }
  study_wall_s = std::chrono::duration<double>(lspi_bench::Clock::now() - start).count();
}

void Bench::run_size(Index entries) {
  const SizeSetup z = make_setup(entries, 1234 + static_cast<std::uint64_t>(entries));
  const Index n = z.n;
  std::fprintf(stderr, "|D| = %ld (grid %d x %d), n = %ld\n", static_cast<long>(entries), z.grid_alpha,
               z.grid_omega, static_cast<long>(n));
  Timer timer(plan);

  // --- The physical line: one pass that reads and writes an n x n matrix of doubles.
  {
    lspi::Rng rng(99);
    Matrix m(n, n);
    for (Index j = 0; j < n; ++j)
      for (Index i = 0; i < n; ++i) m(i, j) = rng.uniform(-1.0, 1.0);
    const double c = 1.0000001, ci = 1.0 / c;
    auto s = timer.run([&](std::size_t i) {
      m *= (i & 1) ? ci : c;
      lspi_bench::keep(m.data());
      lspi_bench::clobber();
    });
    add("memory_pass", "-", z, s).extra["bytes"] = 16.0 * static_cast<double>(n) * n;
    Vector x = Vector::Constant(n, 1e-9), y = Vector::Constant(n, 1e-9);
    auto s2 = timer.run([&](std::size_t i) {
      y[0] = (i & 1) ? 1e-9 : -1e-9;
      m.noalias() += x * y.transpose();
      lspi_bench::keep(m.data());
      lspi_bench::clobber();
    });
    add("memory_pass_rank1", "-", z, s2).extra["bytes"] = 16.0 * static_cast<double>(n) * n;
  }

  auto direct = make_agent(z, Solver::Direct);
  auto sm = make_agent(z, Solver::ShermanMorrison);
  Vector k(entries), psi(kBlock), phi(n), phi2(n);

  // --- Components of a step.
  {
    auto s = timer.run([&](std::size_t i) {
      direct->kernel().similarities(direct->dictionary().points(), z.pool.s.col(i % kPool), k);
      lspi_bench::keep(k.data());
      lspi_bench::clobber();
    });
    const std::size_t kernel_row = results.size();
    add("kernel_vector", "-", z, s);
    auto s2 = timer.run([&](std::size_t i) {
      features_of(*direct, z.pool.s.col(i % kPool), z.pool.a[i % kPool], k, psi, phi);
      lspi_bench::keep(phi.data());
      lspi_bench::clobber();
    });
    add("features", "-", z, s2);
    auto s3 = timer.run([&](std::size_t i) {
      const double a = direct->greedy(z.pool.s.col(i % kPool));
      lspi_bench::keep(a);
      sink += a;
    });
    add("greedy", "-", z, s3);


    // Layout check (untimed): the dictionary holds the grid one point per row, and the kernel
    // vector of similarities() is kappa(points.row(i), s) computed pair by pair.
    const auto points = direct->dictionary().points();
    double kernel_diff = (points.rows() == entries && points.cols() == 2) ? (points - z.grid).cwiseAbs().maxCoeff()
                                                                          : 1.0;
    for (Index t = 0; t < kPool; t += 97) {
      direct->kernel().similarities(points, z.pool.s.col(t), k);
      for (Index i = 0; i < entries; ++i)
        kernel_diff = std::max(kernel_diff, std::abs(k[i] - direct->kernel()(points.row(i).transpose(), z.pool.s.col(t))));
    }
    results[kernel_row].extra["max_abs_diff_vs_pairwise"] = kernel_diff;
    if (!(kernel_diff <= 1e-12))
      problems.push_back("the kernel vector differs from the pairwise kernel (|D| = " + std::to_string(entries) +
                         ", max abs diff " + std::to_string(kernel_diff) + ")");
  }

  // --- The rank-one update and the two policy improvements, on bare TD systems with the agent's
  // layout (capacity grown by 1.5 from empty, as in a learning run).
  {
    constexpr int kPairs = 16;
    Matrix us(n, kPairs), vs(n, kPairs);
    Vector rs(kPairs);
    for (int p = 0; p < kPairs; ++p) {
      const Index t = p * 37;
      features_of(*direct, z.pool.s.col(t), z.pool.a[t], k, psi, phi);
      const double a2 = direct->greedy(z.pool.s2.col(t));
      features_of(*direct, z.pool.s2.col(t), a2, k, psi, phi2);
      us.col(p) = phi;
      vs.col(p) = phi - kGamma * phi2;
      rs[p] = z.pool.r[t];
    }
    lspi::TdSystem td_direct(kBlock, 1.0, Solver::Direct), td_sm(kBlock, 1.0, Solver::ShermanMorrison);
    td_direct.reset_identity(n);
    td_sm.reset_identity(n);
    auto s = timer.run([&](std::size_t i) {
      td_direct.update(us.col(i % kPairs), vs.col(i % kPairs), rs[i % kPairs]);
      lspi_bench::clobber();
    });
    add("rank_one_update", "direct", z, s).extra["capacity"] = static_cast<double>(td_direct.capacity());
    auto s2 = timer.run([&](std::size_t i) {
      td_sm.update(us.col(i % kPairs), vs.col(i % kPairs), rs[i % kPairs]);
      lspi_bench::clobber();
    });
    auto& r2 = add("rank_one_update", "sherman-morrison", z, s2);
    r2.extra["capacity"] = static_cast<double>(td_sm.capacity());
    r2.extra["failed_updates"] = static_cast<double>(td_sm.failed_solves());
    auto s3 = timer.run([&](std::size_t) {
      sink += td_direct.solve() ? 1.0 : 0.0;
      lspi_bench::clobber();
    });
    add("policy_improvement", "direct", z, s3).extra["failed_solves"] = static_cast<double>(td_direct.failed_solves());
    auto s4 = timer.run([&](std::size_t) {
      sink += td_sm.solve() ? 1.0 : 0.0;
      lspi_bench::clobber();
    });
    add("policy_improvement", "sherman-morrison", z, s4).extra["failed_solves"] =
        static_cast<double>(td_sm.failed_solves());
  }

  // --- The whole learning step (OnlineAgent::update), policy improvement every K_theta steps.
  for (auto* agent : {direct.get(), sm.get()}) {
    const std::string solver = lspi::solver_name(agent->parameters().solver);
    const Index start = agent->steps();
    std::vector<char> solved;
    solved.reserve(plan.max_reps + 200000);
    auto s = timer.run(
        [&](std::size_t) {},
        [&](std::size_t i) {
          const Index t = static_cast<Index>((start + i) % kPool);
          agent->update(z.pool.s.col(t), z.pool.a[t], z.pool.r[t], z.pool.s2.col(t), false);
          lspi_bench::clobber();
          if (solved.size() < solved.capacity()) solved.push_back(agent->steps() % kTheta == 0);
        },
        kTheta);
    auto& r = add("learning_step", solver, z, s);
    r.extra["capacity"] = static_cast<double>(agent->td().capacity());
    r.extra["failed_solves"] = static_cast<double>(agent->failed_solves());
    r.extra["dictionary_size_after"] = static_cast<double>(agent->dictionary().size());
    r.extra["theta_finite"] = agent->td().theta().allFinite() ? 1.0 : 0.0;
    if (agent->dictionary().size() != entries)
      problems.push_back("the dictionary grew during the timed learning steps (|D| = " +
                         std::to_string(entries) + ")");
    if (!agent->td().theta().allFinite()) problems.push_back("theta is not finite after the learning steps");
    // The same samples split into the steps with and without the policy improvement.
    const auto& raw = timer.last();
    const std::size_t offset = timer.warmup_calls();
    std::vector<double> with, without;
    for (std::size_t q = 0; q < raw.size(); ++q) {
      if (offset + q >= solved.size()) break;
      (solved[offset + q] ? with : without).push_back(raw[q]);
    }
    add("learning_step[solve]", solver, z, lspi_bench::summarise(with));
    // p50 of the steps k = 1..K-1 after a policy improvement (cache effects of the solve).
    std::vector<std::vector<double>> by_phase(kTheta);
    for (std::size_t q = 0; q < raw.size() && offset + q < solved.size(); ++q) {
      // phase = number of steps since the last solve, read off the flags behind this step
      std::size_t back = 0;
      while (back < offset + q && back < static_cast<std::size_t>(kTheta) && !solved[offset + q - back - 1]) ++back;
      if (!solved[offset + q] && offset + q >= static_cast<std::size_t>(kTheta)) by_phase[back].push_back(raw[q]);
    }
    auto& nr = add("learning_step[no solve]", solver, z, lspi_bench::summarise(without));
    for (int phase = 0; phase < kTheta - 1; ++phase)
      if (!by_phase[phase].empty())
        nr.extra["p50_us_step" + std::to_string(phase + 1) + "_after_solve"] =
            lspi_bench::summarise(by_phase[phase]).p50_us;
  }

  // --- A whole greedy evaluation step: greedy action, plant step, reward; 50-step episodes from
  // the 35 initial states of S_0 (the score (37)). On the C++ model (RK4 inline), and on the FMU
  // through the native host when it is available (the episode's reset is untimed in both).
  {
    const lspi::PendulumSwingup task;
    lspi_bench::PendulumModel model;
    const Matrix starts = score_states_by_column(task);
    Vector state(2), next(2);
    auto time_eval_step = [&](lspi::Simulator& simulator) {
      lspi::TaskEnvironment env(task, simulator);
      return timer.run(
          [&](std::size_t i) {
            if (i % 50 == 0) env.reset_to(starts.col(static_cast<Index>((i / 50) % 35)), state);
          },
          [&](std::size_t) {
            const lspi::StepOutcome outcome = env.step(direct->greedy(state), next);
            sink += outcome.reward;
            state.swap(next);
          });
    };
    add("greedy_eval_step", "-", z, time_eval_step(model));
    if (plant.kind == "fmu") add("greedy_eval_step[fmu]", "-", z, time_eval_step(*plant.simulator));
  }

  // --- One dictionary growth of the TD system (TdSystem::grow, capacity reserved: in place). Under
  // Sherman-Morrison it first flushes the pending rank-one term of the previous update (one pass).
  {
    Vector w(entries);
    direct->kernel().similarities(direct->dictionary().points(), z.far_state, w);
    features_of(*direct, z.pool.s.col(0), z.pool.a[0], k, psi, phi);
    const Vector u = phi;
    features_of(*direct, z.pool.s2.col(0), 0.0, k, psi, phi2);
    const Vector v = phi - kGamma * phi2;
    for (Solver solver : {Solver::Direct, Solver::ShermanMorrison}) {
      lspi::TdSystem g(kBlock, 1.0, solver);
      g.reserve(n + kBlock);
      auto s = timer.run(
          [&](std::size_t) {
            g.reset_identity(n);
            g.update(u, v, -1.0);
          },
          [&](std::size_t) {
            g.grow(w, 1.0);
            lspi_bench::clobber();
          },
          1, 400);
      add("grow", lspi::solver_name(solver), z, s).extra["capacity"] = static_cast<double>(g.capacity());
    }
  }

  // --- A whole learning step that admits a new point: coherence test, growth (reallocating the
  // matrix if the capacity is full, as a learning run would at this size), update. A fresh agent
  // per call (untimed), after one ordinary step.
  for (Solver solver : {Solver::Direct, Solver::ShermanMorrison}) {
    std::unique_ptr<lspi::Aolspi> agent;
    Index capacity_before = 0, capacity_after = 0;
    auto s = timer.run(
        [&](std::size_t) {
          agent.reset();
          agent = make_agent(z, solver);
          agent->update(z.pool.s.col(1), z.pool.a[1], z.pool.r[1], z.pool.s2.col(1), false);
          capacity_before = agent->td().capacity();
        },
        [&](std::size_t) {
          agent->update(z.far_state, 0.5, -1.0, z.far_next, false);
          lspi_bench::clobber();
        },
        1, 60);
    capacity_after = agent->td().capacity();
    if (agent->dictionary().size() != entries + 1)
      problems.push_back("the growth step did not add exactly one entry (|D| = " + std::to_string(entries) + ")");
    auto& r = add("growth_step", lspi::solver_name(solver), z, s);
    r.extra["capacity_before"] = static_cast<double>(capacity_before);
    r.extra["capacity_after"] = static_cast<double>(capacity_after);
    r.extra["reallocated"] = capacity_after != capacity_before ? 1.0 : 0.0;
  }
}

std::vector<Index> parse_sizes(const std::string& text) {
  std::vector<Index> sizes;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const long v = std::stol(item);
    if (v < 1) throw std::invalid_argument("--sizes: dictionary sizes must be positive");
    sizes.push_back(v);
  }
  if (sizes.empty()) throw std::invalid_argument("--sizes: give at least one size");
  return sizes;
}

void usage() {
  std::fprintf(stderr,
               "usage: lspi_bench [--sizes 40,80,121,242,484] [--budget SECONDS] [--repeats MAX]\n"
               "                  [--min-repeats N] [--quick] [--out FILE]\n"
               "                  [--study-runs R] [--study-trials T] [--study-steps S] [--study-seed SEED]\n"
               "                  [--study-plant auto|fmu|model] [--fmu DIR] [--study-only | --no-study]\n"
               "sizes are dictionary sizes |D|; n = 3 |D| (M = 2). The study runs (AOLSPI, Sherman-Morrison,\n"
               "default 1 run of 300 trials x 150 steps with the score after every trial) use the extracted\n"
               "FMU DIR (default: the one in the build tree, if the plants were built), else the C++ model.\n");
}

}  // namespace

int main(int argc, char** argv) {
  Bench bench;
  std::vector<Index> sizes = {40, 80, 121, 242, 484};
  std::string out;
  bool quick = false;
  bool budget_set = false, repeats_set = false, trials_set = false;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(arg + ": missing value");
        return argv[++i];
      };
      if (arg == "--sizes") {
        sizes = parse_sizes(value());
      } else if (arg == "--budget") {
        bench.plan.budget_s = std::stod(value());
        budget_set = true;
      } else if (arg == "--repeats") {
        bench.plan.max_reps = static_cast<std::size_t>(std::stoul(value()));
        repeats_set = true;
      } else if (arg == "--min-repeats") {
        bench.plan.min_reps = static_cast<std::size_t>(std::stoul(value()));
      } else if (arg == "--quick") {
        quick = true;
      } else if (arg == "--study-runs") {
        bench.study.runs = std::stoi(value());
        if (bench.study.runs < 0) throw std::invalid_argument("--study-runs: a non-negative count");
      } else if (arg == "--study-trials") {
        bench.study.trials = std::stoll(value());
        trials_set = true;
      } else if (arg == "--study-steps") {
        bench.study.steps = std::stoll(value());
      } else if (arg == "--study-seed") {
        bench.study.seed = std::stoull(value());
      } else if (arg == "--study-plant") {
        bench.study.plant = value();
        if (bench.study.plant != "auto" && bench.study.plant != "fmu" && bench.study.plant != "model")
          throw std::invalid_argument("--study-plant: auto, fmu or model");
      } else if (arg == "--fmu") {
        bench.study.fmu_dir = value();
      } else if (arg == "--study-only") {
        bench.study.only = true;
      } else if (arg == "--no-study") {
        bench.study.enabled = false;
      } else if (arg == "--out") {
        out = value();
      } else if (arg == "-h" || arg == "--help") {
        usage();
        return 0;
      } else {
        throw std::invalid_argument("unknown argument " + arg);
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lspi_bench: %s\n", e.what());
    usage();
    return 2;
  }
  if (quick) {
    if (!budget_set) bench.plan.budget_s = 0.01;
    if (!repeats_set) bench.plan.max_reps = 500;
    bench.plan.min_reps = std::min<std::size_t>(bench.plan.min_reps, 10);
    bench.plan.warmup_s = 0.005;
    if (!trials_set) bench.study.trials = 20;
  }
  if (bench.plan.max_reps < 1) bench.plan.max_reps = 1;
  if (bench.study.only && !bench.study.enabled) {
    std::fprintf(stderr, "lspi_bench: --study-only and --no-study exclude each other\n");
    return 2;
  }
  if (bench.study.trials < 1 || bench.study.steps < 1) {
    std::fprintf(stderr, "lspi_bench: --study-trials and --study-steps must be positive\n");
    return 2;
  }
  try {
    bench.plant = open_plant(bench.study.plant, bench.study.fmu_dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lspi_bench: %s\n", e.what());
    return 2;
  }
  std::fprintf(stderr, "plant for the FMU evaluation step and the study runs: %s\n", bench.plant.detail.c_str());
  if (bench.plant.kind == "fmu" && !(bench.plant.max_abs_diff_vs_model >= 0 && bench.plant.max_abs_diff_vs_model < 1e-6))
    bench.problems.push_back("the FMU and bench/pendulum_model.hpp disagree (max abs diff " +
                             std::to_string(bench.plant.max_abs_diff_vs_model) + ")");

  const auto overhead = lspi_bench::timer_overhead();
  const auto wall_start = lspi_bench::Clock::now();
  try {
    if (!bench.study.only)
      for (Index entries : sizes) bench.run_size(entries);
    if (bench.study.enabled && bench.study.runs > 0) bench.run_study();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lspi_bench: %s\n", e.what());
    return 1;
  }
  const double wall_s = std::chrono::duration<double>(lspi_bench::Clock::now() - wall_start).count();

  std::ostringstream o;
  o << "{\n  \"program\": \"lspi_bench\",\n  \"lspi_version\": " << json_string(LSPI_VERSION_STRING)
    << ",\n  \"compiler\": " << json_string(__VERSION__)
    << ",\n  \"cxx_flags\": " << json_string(LSPI_BENCH_CXX_FLAGS)
    << ",\n  \"eigen_version\": \"" << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "."
    << EIGEN_MINOR_VERSION << "\",\n  \"eigen_simd\": " << json_string(Eigen::SimdInstructionSetsInUse())
    << ",\n  \"config\": {\"M\": " << kDegree << ", \"k_theta\": " << kTheta << ", \"gamma\": " << kGamma
    << ", \"mu0\": " << kMu0 << ", \"budget_s\": " << bench.plan.budget_s
    << ", \"max_reps\": " << bench.plan.max_reps << ", \"min_reps\": " << bench.plan.min_reps
    << ", \"quick\": " << (quick ? "true" : "false") << "},\n  \"timer_overhead_ns\": {\"p50\": "
    << json_number(overhead.p50_us * 1e3) << ", \"min\": " << json_number(overhead.min_us * 1e3)
    << "},\n  \"wall_s\": " << json_number(wall_s) << ",\n  \"plant\": {\"kind\": " << json_string(bench.plant.kind)
    << ", \"detail\": " << json_string(bench.plant.detail)
    << ", \"max_abs_diff_vs_model\": " << json_number(bench.plant.kind == "fmu" ? bench.plant.max_abs_diff_vs_model : std::numeric_limits<double>::quiet_NaN())
    << "},\n  \"study\": ";
  if (!bench.study.enabled || bench.study.runs == 0) {
    o << "null";
  } else {
    const auto& c = bench.study;
    o << "{\"agent\": \"aolspi\", \"solver\": \"sherman-morrison\", \"plant\": " << json_string(bench.plant.kind)
      << ", \"plant_detail\": " << json_string(bench.plant.detail) << ", \"trials\": " << c.trials
      << ", \"steps_per_trial\": " << c.steps << ", \"eval_states\": 35, \"eval_steps\": 50"
      << ", \"base_seed\": " << c.seed << ", \"wall_s\": " << json_number(bench.study_wall_s) << ", \"runs\": [";
    for (std::size_t k = 0; k < bench.study_runs.size(); ++k) {
      const StudyRun& r = bench.study_runs[k];
      o << (k ? ", " : "") << "\n    {\"seed\": " << r.seed << ", \"wall_s\": " << json_number(r.wall_s)
        << ", \"cpu_s\": " << json_number(r.cpu_s) << ", \"learn_s\": " << json_number(r.learn_s) << ", \"score_s\": " << json_number(r.score_s)
        << ", \"learn_s_second_half\": " << json_number(r.learn_s_second_half)
        << ", \"score_s_second_half\": " << json_number(r.score_s_second_half)
        << ", \"learning_steps\": " << r.learning_steps
        << ", \"learning_steps_second_half\": " << r.learning_steps_second_half << ", \"eval_steps\": " << r.eval_steps
        << ", \"dictionary_size\": " << r.dictionary_size << ", \"capacity\": " << r.capacity
        << ", \"failed_solves\": " << r.failed_solves << ", \"final_score\": " << json_number(r.final_score)
        << ", \"best_score\": " << json_number(r.best_score) << "}";
    }
    o << "]}";
  }
  o << ",\n  \"problems\": [";
  for (std::size_t i = 0; i < bench.problems.size(); ++i)
    o << (i ? ", " : "") << json_string(bench.problems[i]);
  o << "],\n  \"sink\": " << json_number(bench.sink) << ",\n  \"results\": [\n";
  for (std::size_t i = 0; i < bench.results.size(); ++i) {
    o << "    ";
    write_result(o, bench.results[i]);
    o << (i + 1 < bench.results.size() ? ",\n" : "\n");
  }
  o << "  ]\n}\n";
  if (out.empty()) {
    std::cout << o.str();
  } else {
    std::ofstream f(out);
    if (!f) {
      std::fprintf(stderr, "lspi_bench: cannot write %s\n", out.c_str());
      return 1;
    }
    f << o.str();
  }
  for (const auto& p : bench.problems) std::fprintf(stderr, "lspi_bench: PROBLEM: %s\n", p.c_str());
  return bench.problems.empty() ? 0 : 3;
}
