#include <lspi/lspi.hpp>  // CMake: find_package(lspi) and target_link_libraries(app PRIVATE lspi::lspi)

int main() {
  lspi::LearningParameters learning;  // gamma, beta, k_theta, seed, solver (the paper's names)
  learning.gamma = 0.99;
  lspi::Vector sigma(2), state(2), next_state(2);
  sigma << 0.2, 50.0;                 // diag(Sigma) of the kernel (34)
  lspi::Aolspi agent(2, std::make_unique<lspi::ChebyshevActions>(-3.0, 3.0, /*M=*/2), sigma, learning,
                     lspi::DictionaryParameters{/*rule=*/"coherence", /*mu0=*/0.5, /*p_e=*/1.0});
  state << 3.14, 0.0;
  // Every sampling period of the control loop:
  const double u = agent.act(state, /*epsilon=*/0.5);  // or agent.greedy(state)
  next_state << 3.13, -0.4;                            // ... apply u, measure the plant ...
  agent.update(state, u, /*reward=*/-5 * 3.14 * 3.14 - u * u, next_state, /*terminal=*/false);
}
