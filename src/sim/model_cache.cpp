// The compiled-model cache and the mjData pool that every World draws from.
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <utility>
#include <vector>

#include "world_internal.hpp"

namespace clearbag::sim::detail {

int require_id(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("clearbag sim model: missing element '" + name + "'");
  return id;
}

namespace {

// Spare mjData by model (the MJCF's hash): mj_makeData of this world's data (a ~250 MB buffer
// for njmax 4000, nconmax 1500) costs ~1.5 s, mostly the first touch of its pages; mj_resetData
// on a spare (what mj_makeData itself ends with) gives the same fresh data in ~20 ms. Shared by
// all threads; at most kMaxSpares kept (a sweep worker holds two at a time: its World's and
// solve_ik's scratch).
class DataPool {
 public:
  static DataPool& instance() {
    static DataPool pool;
    return pool;
  }
  mjData* take(std::size_t key, const mjModel* m) {
    mjData* d = nullptr;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (auto it = spares_.begin(); it != spares_.end(); ++it)
        if (it->first == key) {
          d = it->second;
          spares_.erase(it);
          break;
        }
    }
    if (!d) return mj_makeData(m);
    mj_resetData(m, d);
    return d;
  }
  void give(std::size_t key, mjData* d) {
    if (!d) return;
    std::lock_guard<std::mutex> lock(mu_);
    spares_.emplace_back(key, d);
    if (spares_.size() > kMaxSpares) {
      mj_deleteData(spares_.front().second);
      spares_.erase(spares_.begin());
    }
  }
  ~DataPool() {
    for (auto& [key, d] : spares_) mj_deleteData(d);
  }

 private:
  static constexpr std::size_t kMaxSpares = 4;
  std::mutex mu_;
  std::vector<std::pair<std::size_t, mjData*>> spares_;
};

}  // namespace

// Compiling the MJCF takes a second or two; worlds with the same text share one compiled model
// (each World edits its own copy).
mjModel* compiled_model_copy(const std::string& xml) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<mjModel, void (*)(mjModel*)>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(xml);
  if (it == cache.end()) {
    char err[1000] = "";
    mjVFS vfs;
    mj_defaultVFS(&vfs);
    if (mj_makeEmptyFileVFS(&vfs, "world.xml", static_cast<int>(xml.size())) != 0)
      throw std::runtime_error("clearbag sim: could not allocate the model's virtual file");
    const int f = mj_findFileVFS(&vfs, "world.xml");
    std::memcpy(vfs.filedata[f], xml.data(), xml.size());
    mjModel* m = mj_loadXML("world.xml", &vfs, err, sizeof(err));
    mj_deleteVFS(&vfs);
    if (!m)
      throw std::runtime_error(std::string("clearbag sim: MuJoCo rejected the world model: ") +
                               err);
    if (cache.size() > 8) cache.clear();
    it = cache.emplace(xml, std::unique_ptr<mjModel, void (*)(mjModel*)>(m, mj_deleteModel)).first;
  }
  return mj_copyModel(nullptr, it->second.get());
}

mjData* take_data(std::size_t key, const mjModel* m) { return DataPool::instance().take(key, m); }
void give_data(std::size_t key, mjData* d) { DataPool::instance().give(key, d); }

}  // namespace clearbag::sim::detail
