#pragma once
// Figures a node shows while a graph runs (a filter's current gain, the
// model it filters with), for a live view such as the monitor plugin. A
// node publishes a small JSON object now and then; the view reads the
// latest one per node at its own pace. Nothing is kept when no view
// watches: publish() then returns at once, so a node can call it freely.
// Thread-safe; one board per process, in libdriftflow, so every plugin
// library sees the same one.
#include <map>
#include <string>

namespace driftflow::live {

// True while at least one view watches (a Watch exists). A node may skip
// building its figures when false.
bool watched();
// The latest figures of `node` (a JSON object as text), replacing earlier ones.
void publish(const std::string& node, std::string figures_json);

// Held by a view while it shows figures; the board forgets every node's
// figures when the last Watch ends, so one run's figures never show in
// the next run's view.
class Watch {
 public:
  Watch();
  ~Watch();
  Watch(const Watch&) = delete;
  Watch& operator=(const Watch&) = delete;
  // The latest figures of every node that published, by node name.
  std::map<std::string, std::string> figures() const;
};

}  // namespace driftflow::live
