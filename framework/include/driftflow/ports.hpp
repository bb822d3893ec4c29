#pragma once
// Ports, declared once as typed handles and used both in a plugin's
// description and when it emits or receives:
//
//   constexpr driftflow::Input<driftflow::Samples> kIn{"in"};
//   constexpr driftflow::Input<driftflow::Model> kModel{"model", 1, driftflow::kOptional};
//   constexpr driftflow::Output<driftflow::Samples> kOut{"out"};
//
// `index` is the port's position among the plugin's inputs (or outputs),
// in the order the description lists them (the registry checks it), so
// the engine reaches a port by index, never by name.
#include <cstdint>
#include <string_view>

namespace driftflow {

// What a port carries.
struct Samples {};  // driftflow::Batch
struct Model {};    // driftflow::msg::ModelUpdate

enum class MessageKind { kBatch, kModel };
template <class M>
constexpr MessageKind kind_of();
template <>
constexpr MessageKind kind_of<Samples>() {
  return MessageKind::kBatch;
}
template <>
constexpr MessageKind kind_of<Model>() {
  return MessageKind::kModel;
}

using PortIndex = std::uint32_t;
inline constexpr bool kOptional = true;

template <class M>
struct Input {
  std::string_view name;
  PortIndex index = 0;
  bool optional = false;
};

template <class M>
struct Output {
  std::string_view name;
  PortIndex index = 0;
  bool optional = false;
};

template <class M>
constexpr bool operator==(PortIndex index, const Input<M>& port) {
  return index == port.index;
}

}  // namespace driftflow
