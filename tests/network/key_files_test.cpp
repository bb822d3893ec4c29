// Key files of secure network streams (docs/network.md): a secret key that
// other users can read or write is not used, a secret .key file given as a
// trusted (public) key is refused, and keygen needs a file name.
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
