#include "in_use.hpp"

#include <pybind11/pybind11.h>

#include <algorithm>
#include <mutex>
#include <string>
#include <unordered_map>

namespace lspi::bindings {

namespace {
// Object -> the loop using it. The GIL already serialises every access; the mutex keeps the
// registry correct on its own terms (free-threaded Python builds have no GIL).
struct Mark {
  const char* loop;
  const void* owner;  // a companion's owner (Companion), or nullptr
};
std::mutex g_mutex;
std::unordered_map<const void*, Mark> g_in_use;
// The objects whose Python override a C++ loop is calling on this thread, innermost last.
thread_local std::vector<const void*> g_callbacks;

bool in_callback(const void* object) noexcept {
  return object != nullptr && std::find(g_callbacks.begin(), g_callbacks.end(), object) != g_callbacks.end();
}

[[noreturn]] void refuse(const char* loop) {
  throw InUseError(std::string("object in use: ") + loop +
                   "() is running on it (on another thread, or this call comes from inside that "
                   "loop); an agent or environment serves one loop at a time: wait for it to return, or "
                   "use another object");
}
}  // namespace

InUse::InUse(const std::vector<const void*>& objects, const char* loop, const Environment* env) {
  const std::vector<Companion> companions = env != nullptr ? companions_of(*env) : std::vector<Companion>{};
  objects_.reserve(objects.size() + companions.size());  // before marking: no bad_alloc between mark and record
  std::lock_guard<std::mutex> lock(g_mutex);
  // An object marked already is refused, unless this call comes from a callback of it or of its
  // owner (the loop's own work: a wrapper stepping what it wraps); it then stays marked as it is.
  const auto require_free = [](const void* object) {
    if (const auto found = g_in_use.find(object); object != nullptr && found != g_in_use.end() &&
                                                  !in_callback(object) && !in_callback(found->second.owner))
      refuse(found->second.loop);
  };
  for (const void* object : objects) require_free(object);
  for (const Companion& c : companions) require_free(c.object);
  try {
    for (const void* object : objects)
      if (object != nullptr && g_in_use.emplace(object, Mark{loop, nullptr}).second) objects_.push_back(object);
    for (const Companion& c : companions)
      if (c.object != nullptr && g_in_use.emplace(c.object, Mark{loop, c.owner}).second) objects_.push_back(c.object);
  } catch (...) {  // bad_alloc in the map: leave nothing marked
    for (const void* object : objects_) g_in_use.erase(object);
    throw;
  }
}

InUse::~InUse() {
  std::lock_guard<std::mutex> lock(g_mutex);
  for (const void* object : objects_) g_in_use.erase(object);
}

void InUse::require_idle(const void* object) {
  std::lock_guard<std::mutex> lock(g_mutex);
  const auto found = g_in_use.find(object);
  if (found == g_in_use.end() || in_callback(object) || in_callback(found->second.owner)) return;
  refuse(found->second.loop);
}

CallbackScope::CallbackScope(const void* object) { g_callbacks.push_back(object); }
CallbackScope::~CallbackScope() { g_callbacks.pop_back(); }

namespace {
void add_companions(const Environment& env, const void* owner, int depth, std::vector<Companion>& out) {
  namespace py = pybind11;
  // Wrappers of wrappers, a few deep; a wrapper that names itself (or a cycle) ends here.
  if (depth > 8) throw_invalid("_wrapped_environments", "environments wrapped at most 8 deep, without a cycle");
  const py::object self = py::cast(&env, py::return_value_policy::reference);
  if (!py::hasattr(self, "_wrapped_environments")) return;
  for (const py::handle inner : self.attr("_wrapped_environments")()) {
    if (!py::isinstance<Environment>(inner))
      throw_invalid("_wrapped_environments", "lspi._core.Environment objects (the environments this one drives)");
    const Environment& wrapped = inner.cast<const Environment&>();
    if (&wrapped == &env) continue;
    out.push_back({key(wrapped), owner});
    out.push_back({simulator_key(wrapped), owner});
    add_companions(wrapped, owner, depth + 1, out);
  }
}
}  // namespace

std::vector<Companion> companions_of(const Environment& env) {
  std::vector<Companion> out;
  add_companions(env, key(env), 0, out);
  return out;
}

}  // namespace lspi::bindings
