#pragma once
/// @file atomic_file.hpp
/// Checked, atomic writes of small output files (placeholder until the I/O layer's version).
#include <string>

namespace granular::io {
void write_text_file_atomically(const std::string& path, const std::string& text);
void remove_stale_temp_files(const std::string& dir);
}  // namespace granular::io
