// The DC-motor inverted pendulum of GUIDE section 3 (Busoniu's ipsetup) as a plain C++ Simulator,
// so that the benchmark's greedy evaluation step and its transitions need no FMU:
//   alpha'' = (m g l sin(alpha) - b alpha' - K^2/R alpha' + K/R u) / J,
// u saturated to [-3, 3], one fixed RK4 step of Ts = 0.005 s, alpha wrapped to [-pi, pi),
// alpha' clipped to [-15 pi, 15 pi].
#pragma once

#include "lspi/simulator.hpp"

#include <algorithm>
#include <cmath>

namespace lspi_bench {

class PendulumModel final : public lspi::Simulator {
 public:
  static constexpr double kPi = 3.14159265358979323846;
  static constexpr double J = 1.91e-4, m = 0.055, g = 9.81, l = 0.042, b = 3e-6, K = 0.0536, R = 9.5;
  static constexpr double Ts = 0.005;

  lspi::Index state_dim() const override { return 2; }
  void set_state(lspi::ConstVectorRef state) override {
    alpha_ = state[0];
    omega_ = state[1];
  }
  void step(double action, lspi::VectorRef next_state) override {
    advance(alpha_, omega_, action);
    next_state[0] = alpha_;
    next_state[1] = omega_;
  }

  // One sampling period from (alpha, omega) under `action`, in place.
  static void advance(double& alpha, double& omega, double action) noexcept {
    const double u = std::clamp(action, -3.0, 3.0);
    auto accel = [u](double a, double w) {
      return (m * g * l * std::sin(a) - b * w - K * K / R * w + K / R * u) / J;
    };
    const double h = Ts;
    const double k1a = omega, k1w = accel(alpha, omega);
    const double k2a = omega + 0.5 * h * k1w, k2w = accel(alpha + 0.5 * h * k1a, omega + 0.5 * h * k1w);
    const double k3a = omega + 0.5 * h * k2w, k3w = accel(alpha + 0.5 * h * k2a, omega + 0.5 * h * k2w);
    const double k4a = omega + h * k3w, k4w = accel(alpha + h * k3a, omega + h * k3w);
    alpha += h / 6.0 * (k1a + 2 * k2a + 2 * k3a + k4a);
    omega += h / 6.0 * (k1w + 2 * k2w + 2 * k3w + k4w);
    alpha = std::fmod(alpha + kPi, 2 * kPi);
    if (alpha < 0) alpha += 2 * kPi;
    alpha -= kPi;
    omega = std::clamp(omega, -15 * kPi, 15 * kPi);
  }

 private:
  double alpha_ = 0, omega_ = 0;
};

}  // namespace lspi_bench
