// Action spaces and their bases psi(a) (the action half of the product features (6), (24)).
#pragma once

#include "lspi/types.hpp"

#include <memory>
#include <vector>

namespace lspi {

class ActionSpace {
 public:
  virtual ~ActionSpace() = default;
  virtual std::unique_ptr<ActionSpace> clone() const = 0;

  // Number P of action basis functions.
  virtual Index basis_size() const noexcept = 0;
  // out = psi(a), P entries. `a` must be valid (see validate()).
  virtual void basis(double a, VectorRef out) const noexcept = 0;
  // The action maximising sum_j coefficients[j] psi_j(a), the greedy step (1).
  virtual double greedy(ConstVectorRef coefficients) const noexcept = 0;
  // A uniformly random action (exploration, Tables 2-3 line 6).
  virtual double sample(Rng& rng) const noexcept = 0;
  // Throws InvalidArgument naming `argument` unless `a` is an action of this space.
  virtual void validate(double a, const char* argument) const = 0;

  virtual bool is_discrete() const noexcept = 0;
  virtual double low() const noexcept = 0;
  virtual double high() const noexcept = 0;
};

// Continuous interval [lo, hi] with the Chebyshev basis of degree M (6): psi_j(a) = T_j(abar),
// abar = 2 (a - lo) / (hi - lo) - 1. The greedy action is exact (chebyshev_argmax).
class ChebyshevActions final : public ActionSpace {
 public:
  ChebyshevActions(double lo, double hi, int degree);
  std::unique_ptr<ActionSpace> clone() const override;

  Index basis_size() const noexcept override { return degree_ + 1; }
  void basis(double a, VectorRef out) const noexcept override;
  double greedy(ConstVectorRef coefficients) const noexcept override;
  double sample(Rng& rng) const noexcept override { return rng.uniform(lo_, hi_); }
  void validate(double a, const char* argument) const override;
  bool is_discrete() const noexcept override { return false; }
  double low() const noexcept override { return lo_; }
  double high() const noexcept override { return hi_; }

  int degree() const noexcept { return degree_; }
  double scale(double a) const noexcept { return 2.0 * (a - lo_) / (hi_ - lo_) - 1.0; }
  double unscale(double abar) const noexcept { return lo_ + 0.5 * (abar + 1.0) * (hi_ - lo_); }

 private:
  double lo_, hi_;
  int degree_;
};

// A finite set of action values with the one-hot basis: psi_j(a) = 1 if a == u_j.
class DiscreteActions final : public ActionSpace {
 public:
  explicit DiscreteActions(std::vector<double> values);
  std::unique_ptr<ActionSpace> clone() const override;

  Index basis_size() const noexcept override { return static_cast<Index>(values_.size()); }
  void basis(double a, VectorRef out) const noexcept override;
  // Index of the largest coefficient (first on ties) mapped to its value.
  double greedy(ConstVectorRef coefficients) const noexcept override;
  double sample(Rng& rng) const noexcept override;
  void validate(double a, const char* argument) const override;
  bool is_discrete() const noexcept override { return true; }
  double low() const noexcept override { return low_; }
  double high() const noexcept override { return high_; }

  const std::vector<double>& values() const noexcept { return values_; }
  // Position of `a` in the set, or -1.
  Index index_of(double a) const noexcept;

 private:
  std::vector<double> values_;
  double low_, high_;
};

}  // namespace lspi
