// Shared by the loader's parts: the load context (file, options, warnings) and the one way
// to report bad input ("<file>: <JSON pointer>: <message>").
#pragma once

#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "scene/gltf/gltf_loader.h"

namespace twopass::gltf_detail {

// Each unsupported feature kind is reported once, listing every JSON path where it occurs.
class WarningCollector {
 public:
  void add(const std::string& kind, const std::string& path) {
    auto [it, inserted] = index_.try_emplace(kind, entries_.size());
    if (inserted) entries_.push_back(Entry{kind, {}, {}});
    Entry& e = entries_[it->second];
    if (!path.empty() && e.seen.insert(path).second) e.paths.push_back(path);
  }
  bool has(const std::string& kind) const { return index_.count(kind) != 0; }
  std::vector<std::string> lines() const {
    std::vector<std::string> out;
    for (const auto& e : entries_) {
      std::string line = e.kind;
      if (!e.paths.empty()) {
        line += ": ";
        for (size_t i = 0; i < e.paths.size(); ++i) line += (i ? ", " : "") + e.paths[i];
      }
      out.push_back(std::move(line));
    }
    return out;
  }

 private:
  struct Entry {
    std::string kind;
    std::vector<std::string> paths;  // in the order found
    std::set<std::string> seen;
  };
  std::vector<Entry> entries_;
  std::map<std::string, size_t> index_;
};

struct LoadContext {
  std::filesystem::path file;    // as given by the caller, for messages
  std::filesystem::path folder;  // the scene file's folder, canonical
  GltfLoadOptions options;
  WarningCollector warnings;

  [[noreturn]] void fail(const std::string& jsonPath, const std::string& message) const {
    throw InputError(file.string() + ": " + (jsonPath.empty() ? "" : jsonPath + ": ") + message);
  }
};

inline std::string jsonPath(const char* array, size_t index) {
  return std::string("/") + array + "/" + std::to_string(index);
}

// "/materials/3 (Name)": a path with the object's name, for warnings read by people.
inline std::string namedPath(const std::string& path, const std::string& name) {
  return name.empty() ? path : path + " (" + name + ")";
}

}  // namespace twopass::gltf_detail
