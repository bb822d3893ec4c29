// ${VAR} and ${VAR:-default} in network endpoints (docs/network.md): a
// default may itself be ${OTHER:-...}, braces are matched, and a malformed
// reference is refused with the text it was found in, never bound as a
// literal endpoint.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <stdexcept>
#include <string>

#include "net/stream_binding.hpp"

namespace driftflow::net {
namespace {

std::string refusal(const std::string& text) {
  try {
    expand_environment(text, "endpoint");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(EnvironmentExpansion, NestedDefaultsExpandInsideOut) {
  ::unsetenv("DRIFTFLOW_TEST_A");
  ::unsetenv("DRIFTFLOW_TEST_B");
  ::unsetenv("DRIFTFLOW_TEST_UNSET");
  EXPECT_EQ(expand_environment("tcp://h:${DRIFTFLOW_TEST_A:-${DRIFTFLOW_TEST_B:-5599}}", "e"),
            "tcp://h:5599");
  ::setenv("DRIFTFLOW_TEST_B", "6000", 1);
  EXPECT_EQ(expand_environment("tcp://h:${DRIFTFLOW_TEST_A:-${DRIFTFLOW_TEST_B:-5599}}", "e"),
            "tcp://h:6000");
  ::setenv("DRIFTFLOW_TEST_A", "7000", 1);
  EXPECT_EQ(expand_environment("tcp://h:${DRIFTFLOW_TEST_A:-${DRIFTFLOW_TEST_B:-5599}}/x", "e"),
            "tcp://h:7000/x");
  EXPECT_EQ(expand_environment("${DRIFTFLOW_TEST_A}${DRIFTFLOW_TEST_B}", "e"), "70006000");
  // A default that is not used is not expanded: its variable need not be set.
  EXPECT_EQ(expand_environment("${DRIFTFLOW_TEST_A:-${DRIFTFLOW_TEST_UNSET}}", "e"), "7000");
  ::unsetenv("DRIFTFLOW_TEST_A");
  ::unsetenv("DRIFTFLOW_TEST_B");
}

TEST(EnvironmentExpansion, MalformedReferencesAreRefusedWithTheirText) {
  ::unsetenv("DRIFTFLOW_TEST_A");
  EXPECT_EQ(refusal("tcp://h:${DRIFTFLOW_TEST_A:-${X:-1}"),
            "endpoint: unterminated ${ in 'tcp://h:${DRIFTFLOW_TEST_A:-${X:-1}'");
  EXPECT_EQ(refusal("tcp://h:${}"),
            "endpoint: '' in 'tcp://h:${}' is not an environment variable name (letters, digits, "
            "_)");
  EXPECT_EQ(refusal("tcp://${HOST NAME:-h}:1"),
            "endpoint: 'HOST NAME' in 'tcp://${HOST NAME:-h}:1' is not an environment variable "
            "name (letters, digits, _)");
  EXPECT_EQ(refusal("tcp://h:${DRIFTFLOW_TEST_A}"),
            "endpoint: environment variable DRIFTFLOW_TEST_A is not set (write "
            "${DRIFTFLOW_TEST_A:-default} for a default)");
}

// A receiver saves one line per peer id in its state file: an id that
// line could not hold is refused where the graph gives it.
TEST(PeerIds, AnIdAStateFileCouldNotHoldIsRefusedAtValidation) {
  for (const std::string id : {"#lab", "a\tb", "a\nb"}) {
    graph::StreamBinding binding;
    binding.set_stream("raw");
    binding.set_endpoint("tcp://127.0.0.1:5599");
    binding.set_insecure(true);
    binding.set_peer_id(id);
    try {
      resolve_binding(binding, false, "g");
      ADD_FAILURE() << "accepted peer id " << id;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(
                    "cannot be used: a peer id is not empty, has no tab or line break and does not "
                    "start with '#' (a receiver's state file keeps one line per peer id)"),
                std::string::npos)
          << e.what();
    }
  }
  graph::StreamBinding good;
  good.set_stream("raw");
  good.set_endpoint("tcp://127.0.0.1:5599");
  good.set_insecure(true);
  good.set_peer_id("lab/host-1");
  EXPECT_EQ(resolve_binding(good, false, "g").peer_id, "lab/host-1");
}

}  // namespace
}  // namespace driftflow::net
