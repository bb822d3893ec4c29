// driftflow keygen NAME: writes a CURVE key pair for network streams,
// NAME.key (both keys, mode 0600) and NAME.pub (the public key to give to
// peers). The keys themselves are never printed.
#include <filesystem>
#include <iostream>

#include "cli/verb.hpp"
#include "net/security.hpp"

namespace driftflow::cli {
namespace {

int keygen_verb(const std::vector<std::string>& args) {
  if (args.size() != 1 || args[0] == "--help" || args[0] == "-h") {
    std::cerr << "usage: driftflow keygen NAME   (writes NAME.key, private, and NAME.pub)\n";
    return args.size() == 1 ? kExitOk : kExitUsage;
  }
  const std::string& stem = args[0];
  if (stem.empty() || stem.back() == '/' || std::filesystem::is_directory(stem)) {
    std::cerr << "driftflow keygen: '" << stem
              << "' is not a file name; give a stem such as keys/sensor (writes keys/sensor.key "
                 "and keys/sensor.pub)\n";
    return kExitUsage;
  }
  try {
    const auto [secret, pub] = net::write_key_pair(stem);
    std::cout << "wrote " << secret.string() << " (keep private) and " << pub.string()
              << " (give to the peers that must trust this host)\n";
    return kExitOk;
  } catch (const std::exception& e) {
    std::cerr << "driftflow keygen: " << e.what() << '\n';
    return kExitFailure;
  }
}

const RegisterVerb registered{
    {"keygen", "write a CURVE key pair for network streams", keygen_verb}};

}  // namespace
}  // namespace driftflow::cli
