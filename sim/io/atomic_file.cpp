#include "sim/io/atomic_file.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace granular::io {
void write_text_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error("cannot write '" + path + "'");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write '" + path + "'");
  }
  std::filesystem::rename(tmp, path);
}
void remove_stale_temp_files(const std::string& dir) {
  for (const char* n : {"checkpoint.h5.tmp", "summary.json.tmp"})
    std::filesystem::remove(std::filesystem::path(dir) / n);
}
}  // namespace granular::io
