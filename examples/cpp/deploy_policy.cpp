// From Python to the controller: loads a policy learnt and saved in Python (agent.save("x.lspi"))
// and runs it greedily on the DC-motor pendulum FMU through the native FMI host, printing the
// score (37) that Python's lspi.tasks.score printed for the same agent, then closes the loop for
// a long run (10^5 sampling periods, a start from S_0 every 150) and reports the latency of the
// controller's computation (the greedy action) per period: median, 99th percentile and maximum.
//
//   deploy_policy POLICY.lspi EXTRACTED_FMU_DIR
#include <lspi/lspi.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <vector>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s POLICY.lspi EXTRACTED_FMU_DIR\n", argv[0]);
    return 2;
  }
  try {
    const std::unique_ptr<lspi::OnlineAgent> agent = lspi::load(argv[1]);
    lspi::FmuSimulator plant(argv[2], "u", {"alpha", "alpha_dot"}, {"alpha0", "alpha_dot0"});
    const lspi::PendulumSwingup task;
    lspi::TaskEnvironment env(task, plant);
    std::printf("%s, %ld basis functions, %lld steps learnt\n", agent->name().c_str(),
                static_cast<long>(agent->dictionary_size()), agent->steps());
    std::printf("score (37): %.12g\n", lspi::score(*agent, env, task));

    // The control loop itself: one greedy action per sampling period, u = agent->greedy(state).
    constexpr int kPeriods = 100000;
    const lspi::Matrix starts = task.score_states();
    lspi::Vector state(2), next(2);
    std::vector<double> micros;
    micros.reserve(kPeriods);
    for (int k = 0; k < kPeriods; ++k) {
      if (k % 150 == 0) env.reset_to(starts.row((k / 150) % starts.rows()).transpose(), state);
      const auto t0 = std::chrono::steady_clock::now();
      const double u = agent->greedy(state);
      const auto t1 = std::chrono::steady_clock::now();
      micros.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      env.step(u, next);
      state = next;
    }
    std::sort(micros.begin(), micros.end());
    std::printf("greedy action over %d periods: median %.3f us, p99 %.3f us, max %.3f us\n", kPeriods,
                micros[micros.size() / 2], micros[micros.size() * 99 / 100], micros.back());
  } catch (const std::exception& error) {
    std::fprintf(stderr, "deploy_policy: %s\n", error.what());
    return 1;
  }
  return 0;
}
