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

}  // namespace
}  // namespace driftflow::net
