// Reading a whole text file, with an error that names the file.
#pragma once

#include <filesystem>
#include <string>

namespace srmt::env {

// Throws std::invalid_argument naming the path if the file is missing or unreadable.
std::string ReadTextFile(const std::filesystem::path& path);

}  // namespace srmt::env
