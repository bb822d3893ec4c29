// driftflow keygen NAME: writes a CURVE key pair for network streams,
// NAME.key (both keys, mode 0600) and NAME.pub (the public key to give to
// peers). The keys themselves are never printed.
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
  try {
    const auto [secret, pub] = net::write_key_pair(args[0]);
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
