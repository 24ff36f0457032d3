#include "in_use.hpp"

#include <mutex>
#include <string>
#include <unordered_map>

namespace lspi::bindings {

namespace {
// Object -> the loop using it. The GIL already serialises every access; the mutex keeps the
// registry correct on its own terms (free-threaded Python builds have no GIL).
std::mutex g_mutex;
std::unordered_map<const void*, const char*> g_in_use;

[[noreturn]] void refuse(const char* loop) {
  throw InUseError(std::string("object in use: ") + loop +
                   "() is running on it (on another thread, or this call comes from inside that "
                   "loop); an agent or environment serves one loop at a time: wait for it to return, or "
                   "use another object");
}
}  // namespace

InUse::InUse(const std::vector<const void*>& objects, const char* loop) {
  objects_.reserve(objects.size());  // before marking: no bad_alloc can come between mark and record
  std::lock_guard<std::mutex> lock(g_mutex);
  for (const void* object : objects)
    if (const auto found = g_in_use.find(object); object != nullptr && found != g_in_use.end()) refuse(found->second);
  try {
    for (const void* object : objects)
      if (object != nullptr && g_in_use.emplace(object, loop).second) objects_.push_back(object);  // once each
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
  if (const auto found = g_in_use.find(object); found != g_in_use.end()) refuse(found->second);
}

}  // namespace lspi::bindings
