// Key files of secure network streams (docs/network.md): a secret key that
// other users can read or write is not used, a secret .key file given as a
// trusted (public) key is refused, `validate` reads them as the run will,
// and keygen needs a file name.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>

#include "net/security.hpp"
#include "test_support.hpp"

namespace driftflow::net {
namespace {

namespace fs = std::filesystem;

std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(KeyFiles, ASecretKeyOpenToOtherUsersIsRefused) {
  const testing::ScratchDir dir("key_files_mode");
  const auto [secret, pub] = write_key_pair(dir / "host");
  EXPECT_EQ(read_secret_key_file(secret).public_key, read_public_key_file(pub));
  for (const auto mode : {fs::perms::others_write, fs::perms::group_read}) {
    fs::permissions(secret, fs::perms::owner_read | fs::perms::owner_write | mode);
    const char* text = mode == fs::perms::others_write ? "0602" : "0640";
    EXPECT_EQ(refusal([&] { read_secret_key_file(secret); }),
              secret.string() + ": the secret key is open to other users (mode " + text +
                  "); make it private with: chmod 600 " + secret.string());
  }
}

TEST(KeyFiles, ASecretKeyFileGivenAsTrustedIsRefused) {
  const testing::ScratchDir dir("key_files_trusted");
  const auto [secret, pub] = write_key_pair(dir / "host");
  EXPECT_EQ(refusal([&] { read_public_key_file(secret); }),
            secret.string() +
                " holds a secret key: a trusted_key_file is the peer's public key (its .pub "
                "file); the .key file stays with its owner");
  EXPECT_NO_THROW(read_public_key_file(pub));
}

// The other way round: a .pub file given as the secret key is said to be
// one, whatever its mode (before: "open to other users ... chmod 600" for a
// file that is public on purpose, then "no secret-key line").
TEST(KeyFiles, APublicKeyFileGivenAsTheSecretOneIsRefused) {
  const testing::ScratchDir dir("key_files_public");
  const auto [secret, pub] = write_key_pair(dir / "host");
  for (const auto mode : {fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read,
                          fs::perms::owner_read | fs::perms::owner_write}) {
    fs::permissions(pub, mode);
    EXPECT_EQ(refusal([&] { read_secret_key_file(pub); }),
              pub.string() +
                  " holds only a public key: a secret_key_file is this host's own .key file "
                  "(driftflow keygen writes both); its .pub goes to the peers");
  }
}

// validate reads the key files the run will read: one of the wrong kind
// or open to others is refused at the binding's line (exit 2; before:
// found only when the links were made, exit 1), one absent on this host is
// said and allowed (a graph is often checked away from its host).
TEST(KeyFiles, ValidateReadsTheKeyFilesTheRunWillRead) {
  const testing::ScratchDir dir("key_files_validate");
  const auto [secret, pub] = write_key_pair(dir / "host");
  const auto graph = [&](const fs::path& secret_file, const fs::path& trusted_file) {
    testing::write_text(
        dir / "g.pbtxt",
        "name: \"g\"\nnode { name: \"source\" plugin: \"mems_sim_source\" output_stream: "
        "\"raw\" }\nnetwork { stream: \"raw\" endpoint: \"tcp://127.0.0.1:5555\" mode: BIND "
        "secret_key_file: \"" +
            secret_file.string() + "\" trusted_key_file: \"" + trusted_file.string() + "\" }\n");
    return testing::run_cli({"validate", (dir / "g.pbtxt").string()});
  };
  const std::string at = (dir / "g.pbtxt").string() + ":3:1: network stream 'raw': ";
  const auto good = graph(secret, pub);
  EXPECT_EQ(good.exit_code, 0) << good.out;
  EXPECT_EQ(good.out.find("warning"), std::string::npos) << good.out;

  const auto swapped = graph(pub, secret);
  EXPECT_EQ(swapped.exit_code, 2) << swapped.out;
  EXPECT_NE(swapped.out.find(at + pub.string() + " holds only a public key"), std::string::npos)
      << swapped.out;
  EXPECT_NE(swapped.out.find(at + secret.string() + " holds a secret key"), std::string::npos)
      << swapped.out;

  fs::permissions(secret, fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  const auto open = graph(secret, pub);
  EXPECT_EQ(open.exit_code, 2) << open.out;
  EXPECT_NE(open.out.find(at + secret.string() + ": the secret key is open to other users"),
            std::string::npos)
      << open.out;

  const auto absent = graph(dir / "elsewhere.key", pub);
  EXPECT_EQ(absent.exit_code, 0) << absent.out;
  EXPECT_NE(
      absent.out.find("driftflow: warning: " + at + "key file " + (dir / "elsewhere.key").string() +
                      " does not exist here; the run needs it"),
      std::string::npos)
      << absent.out;
  // Where the graph is to run, it is a problem (before: the run failed
  // when it made its links, exit 1).
  const auto ran =
      testing::run_cli({"run", (dir / "g.pbtxt").string(), "--out", (dir / "out").string()});
  EXPECT_EQ(ran.exit_code, 2) << ran.out;
  EXPECT_NE(ran.out.find(at + "key file " + (dir / "elsewhere.key").string() +
                         " does not exist here\n(driftflow keygen NAME writes NAME.key and "
                         "NAME.pub)"),
            std::string::npos)
      << ran.out;
  EXPECT_FALSE(fs::exists(dir / "out")) << "a refused run wrote its output folder";

  // A folder where a key file belongs is said to be one (before: "the
  // secret key is open to other users (mode 0755)").
  fs::create_directory(dir / "keys");
  const auto folder = graph(dir / "keys", pub);
  EXPECT_EQ(folder.exit_code, 2) << folder.out;
  EXPECT_NE(folder.out.find(at + (dir / "keys").string() + " is a folder, not a key file"),
            std::string::npos)
      << folder.out;
}

TEST(KeyFiles, KeygenNeedsAFileName) {
  const testing::ScratchDir dir("key_files_keygen");
  for (const std::string& name : {std::string(), dir.string() + "/", dir.string()}) {
    const auto r = testing::run_cli({"keygen", name});
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.out;
    EXPECT_NE(r.out.find("is not a file name; give a stem such as keys/sensor"), std::string::npos)
        << r.out;
  }
  EXPECT_TRUE(fs::is_empty(dir.path())) << "keygen wrote something for a bad name";
}

}  // namespace
}  // namespace driftflow::net
