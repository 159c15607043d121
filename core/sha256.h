#pragma once

#include <filesystem>
#include <string>

namespace csrd {

// Lower-case hex SHA-256 of a byte string / a file (OpenSSL).
std::string sha256_hex(const std::string& bytes);
std::string sha256_file_hex(const std::filesystem::path& path);

}  // namespace csrd
