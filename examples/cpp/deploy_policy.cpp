// From Python to the controller: loads a policy learnt and saved in Python (agent.save("x.lspi"))
// and runs it greedily on the DC-motor pendulum FMU through the native FMI host, printing the
// score (37) that Python's lspi.tasks.score printed for the same agent.
//
//   deploy_policy POLICY.lspi EXTRACTED_FMU_DIR
#include <lspi/lspi.hpp>

#include <cstdio>
#include <exception>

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
    // The control loop itself is one call per sampling period: u = agent->greedy(state).
  } catch (const std::exception& error) {
    std::fprintf(stderr, "deploy_policy: %s\n", error.what());
    return 1;
  }
  return 0;
}
