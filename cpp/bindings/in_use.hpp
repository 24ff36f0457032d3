// The objects that a loop running with the GIL released (learn, evaluate, score) is working on.
//
// The C++ agents and environments are not thread-safe, and those loops let other Python threads
// run. So the loop marks its agent and environment in use before it releases the GIL, and every
// other binding of them checks the mark while it holds the GIL: the check and the call it guards
// cannot interleave with the marking, and a second user (another thread, or a Python callback of
// the loop itself) gets a RuntimeError instead of a corrupted object.
#pragma once

#include "lspi/agents.hpp"
#include "lspi/learning.hpp"
#include "lspi/residual.hpp"
#include "lspi/running.hpp"
#include "lspi/simulator.hpp"
#include "lspi/task.hpp"
#include "lspi/vector_agents.hpp"
#include "lspi/vector_environment.hpp"

#include <initializer_list>
#include <stdexcept>
#include <utility>
#include <vector>

namespace lspi::bindings {

// What pybind11 raises as RuntimeError.
class InUseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The identity of an object in the registry: the address of its base subobject, so that a
// KernelAgent& and an OnlineAgent& of one agent are the same key.
inline const void* key(const OnlineAgent& agent) noexcept { return &agent; }
inline const void* key(const Environment& env) noexcept { return &env; }
inline const void* key(const Simulator& simulator) noexcept { return &simulator; }
inline const void* key(const VectorOnlineAgent& agent) noexcept { return &agent; }
inline const void* key(const VectorEnvironment& env) noexcept { return &env; }
inline const void* key(const VectorSimulator& simulator) noexcept { return &simulator; }
// A running learner is busy while its agent is (a run() marks the agent).
inline const void* key(const RunningLearner& learner) noexcept { return key(learner.agent()); }
// A deployed controller has state of its own (the safety layer's hysteresis and last input).
inline const void* key(const DeployedController& controller) noexcept { return &controller; }
// The simulator inside a TaskEnvironment (the loop drives it too), the plant under a
// ResidualEnvironment (its simulator, for a TaskEnvironment), or nullptr.
inline const void* simulator_key(const Environment& env) noexcept {
  if (const auto* residual = dynamic_cast<const ResidualEnvironment*>(&env)) {
    const void* inner = simulator_key(residual->plant());
    return inner != nullptr ? inner : key(residual->plant());
  }
  const auto* task_env = dynamic_cast<const TaskEnvironment*>(&env);
  return task_env != nullptr ? key(task_env->simulator()) : nullptr;
}
// The simulator inside a VectorTaskEnvironment, or nullptr.
inline const void* simulator_key(const VectorEnvironment& env) noexcept {
  const auto* task_env = dynamic_cast<const VectorTaskEnvironment*>(&env);
  return task_env != nullptr ? key(task_env->simulator()) : nullptr;
}

// An object a Python environment drives for its owner (the task environment inside an
// lspi.reward_environment.CallableRewardEnvironment, and its simulator): a loop on the owner marks
// it too, and it may then be used only from inside one of the owner's own callbacks (its step or
// reset, on the loop's thread), never from another thread.
struct Companion {
  const void* object;
  const void* owner;
};
// The companions of `env`: the objects its Python `_wrapped_environments()` returns (the
// environments it wraps) and their simulators; none for a C++ environment. Call with the GIL held.
std::vector<Companion> companions_of(const Environment& env);

// While a C++ loop calls into a Python override of `object` (PySimulator, PyEnvironment): the
// object and its companions may be used from that call (require_idle passes for them on this
// thread), as they are the loop's own work.
class CallbackScope {
 public:
  explicit CallbackScope(const void* object);
  ~CallbackScope();
  CallbackScope(const CallbackScope&) = delete;
  CallbackScope& operator=(const CallbackScope&) = delete;
};

class InUse {
 public:
  // Marks `objects` (nullptr entries are skipped) as used by `loop` ("learn", "evaluate",
  // "score"), and the companions of `env` (companions_of) with it. Call with the GIL held. Throws
  // InUseError, marking nothing, if one of them is in use already.
  InUse(std::initializer_list<const void*> objects, const char* loop, const Environment* env = nullptr)
      : InUse(std::vector<const void*>(objects), loop, env) {}
  InUse(const std::vector<const void*>& objects, const char* loop, const Environment* env = nullptr);
  ~InUse();
  InUse(const InUse&) = delete;
  InUse& operator=(const InUse&) = delete;

  // Throws InUseError if `object` is in use by a loop, unless this call comes from inside a
  // callback of that object or of its owner (CallbackScope). Call with the GIL held.
  static void require_idle(const void* object);

 private:
  std::vector<const void*> objects_;  // the ones this mark set (each once)
};

// Binding helpers: the callable (member function pointer, function pointer, or lambda taking the
// object first), with require_idle() on that object before the call.
template <typename Return, typename Class, typename... Args, bool NoExcept>
auto when_idle(Return (Class::*method)(Args...) const noexcept(NoExcept)) {
  return [method](const Class& self, Args... args) -> Return {
    InUse::require_idle(key(self));
    return (self.*method)(std::forward<Args>(args)...);
  };
}

template <typename Return, typename Class, typename... Args, bool NoExcept>
auto when_idle(Return (Class::*method)(Args...) noexcept(NoExcept)) {
  return [method](Class& self, Args... args) -> Return {
    InUse::require_idle(key(self));
    return (self.*method)(std::forward<Args>(args)...);
  };
}

template <typename Return, typename Self, typename... Args>
auto when_idle(Return (*function)(Self, Args...)) {
  return [function](Self self, Args... args) -> Return {
    InUse::require_idle(key(self));
    return function(std::forward<Self>(self), std::forward<Args>(args)...);
  };
}

namespace detail {
template <typename Call>
struct IdleWrapper;
template <typename Closure, typename Return, typename Self, typename... Args>
struct IdleWrapper<Return (Closure::*)(Self, Args...) const> {
  template <typename F>
  static auto wrap(F f) {
    return [f](Self self, Args... args) -> Return {
      InUse::require_idle(key(self));
      return f(std::forward<Self>(self), std::forward<Args>(args)...);
    };
  }
};
}  // namespace detail

template <typename F>
auto when_idle(F f) {
  return detail::IdleWrapper<decltype(&F::operator())>::wrap(std::move(f));
}

}  // namespace lspi::bindings
