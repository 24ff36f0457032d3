// The same policy file in C++ and Python: loads POLICY (saved by Python), writes the greedy actions
// of the states in STATES (raw little-endian doubles, one state per row), then learns from the
// transitions in TRANSITIONS (rows of s, a, r, s', terminal: 2 d + 3 doubles) and appends theta.
// examples/python/deploy_check.py does the same in Python and compares the bits.
//
//   policy_check POLICY STATES TRANSITIONS OUT
#include <lspi/lspi.hpp>

#include <cstdio>
#include <exception>
#include <fstream>
#include <iterator>
#include <vector>

namespace {
std::vector<double> read_doubles(const char* path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<double> values(bytes.size() / sizeof(double));
  std::copy(bytes.data(), bytes.data() + values.size() * sizeof(double), reinterpret_cast<char*>(values.data()));
  return values;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s POLICY STATES TRANSITIONS OUT\n", argv[0]);
    return 2;
  }
  try {
    const std::unique_ptr<lspi::OnlineAgent> agent = lspi::load(argv[1]);
    const auto d = static_cast<std::size_t>(agent->state_dim());
    const std::vector<double> states = read_doubles(argv[2]);
    const std::vector<double> transitions = read_doubles(argv[3]);
    std::vector<double> out;
    for (std::size_t i = 0; i + d <= states.size(); i += d)
      out.push_back(agent->greedy(Eigen::Map<const lspi::Vector>(&states[i], static_cast<lspi::Index>(d))));
    const std::size_t row = 2 * d + 3;
    for (std::size_t i = 0; i + row <= transitions.size(); i += row) {
      const double* t = &transitions[i];
      agent->update(Eigen::Map<const lspi::Vector>(t, static_cast<lspi::Index>(d)), t[d], t[d + 1],
                    Eigen::Map<const lspi::Vector>(t + d + 2, static_cast<lspi::Index>(d)), t[2 * d + 2] != 0.0);
    }
    const lspi::Vector theta = agent->td().theta();
    out.insert(out.end(), theta.data(), theta.data() + theta.size());
    std::ofstream file(argv[4], std::ios::binary);
    file.write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(out.size() * sizeof(double)));
    std::printf("%zu greedy actions, %zu transitions learnt, %ld features\n", states.size() / d,
                transitions.size() / row, static_cast<long>(theta.size()));
  } catch (const std::exception& error) {
    std::fprintf(stderr, "policy_check: %s\n", error.what());
    return 1;
  }
  return 0;
}
