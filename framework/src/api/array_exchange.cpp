#include "driftflow/array_exchange.hpp"

#include <map>
#include <mutex>

namespace driftflow::arrays {
namespace {

struct Table {
  std::mutex mutex;
  std::map<std::string, SourceArray> sources;
  std::map<std::string, CollectedStream> sinks;
  std::map<std::string, BatchCallback> callbacks;
};

Table& table() {
  static Table t;
  return t;
}

template <class T>
std::optional<T> take_from(std::map<std::string, T>& map, const std::string& key) {
  const auto it = map.find(key);
  if (it == map.end()) return std::nullopt;
  T value = std::move(it->second);
  map.erase(it);
  return value;
}

}  // namespace

void offer(const std::string& key, SourceArray array) {
  const std::lock_guard lock(table().mutex);
  table().sources[key] = std::move(array);
}

std::optional<SourceArray> take(const std::string& key) {
  const std::lock_guard lock(table().mutex);
  return take_from(table().sources, key);
}

void deposit(const std::string& key, CollectedStream stream) {
  const std::lock_guard lock(table().mutex);
  table().sinks[key] = std::move(stream);
}

std::optional<CollectedStream> collect(const std::string& key) {
  const std::lock_guard lock(table().mutex);
  return take_from(table().sinks, key);
}

void set_callback(const std::string& key, BatchCallback callback) {
  const std::lock_guard lock(table().mutex);
  table().callbacks[key] = std::move(callback);
}

void remove_callback(const std::string& key) {
  const std::lock_guard lock(table().mutex);
  table().callbacks.erase(key);
}

BatchCallback callback(const std::string& key) {
  const std::lock_guard lock(table().mutex);
  const auto it = table().callbacks.find(key);
  return it == table().callbacks.end() ? BatchCallback() : it->second;
}

}  // namespace driftflow::arrays
