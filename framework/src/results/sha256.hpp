#pragma once
// SHA-256 (FIPS 180-4) of a file or a text, as 64 lowercase hex digits,
// through OpenSSL's EVP interface (hardware SHA where the CPU has it).
#include <filesystem>
#include <string>
#include <string_view>

namespace driftflow::results {

// Reads the file in chunks; throws std::runtime_error naming it when it
// cannot be read.
std::string sha256_of_file(const std::filesystem::path& file);
std::string sha256_of_text(std::string_view text);

}  // namespace driftflow::results
