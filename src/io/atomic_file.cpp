#include "atomic_file.hpp"

#include <unistd.h>

#include <cstdio>
#include <stdexcept>

namespace dem2d {

AtomicFile::AtomicFile(const std::string& path)
    : path_(path), temp_path_(path + ".tmp." + std::to_string(::getpid())), out_(temp_path_) {
  if (!out_) throw std::runtime_error("cannot create '" + temp_path_ + "'");
  out_.precision(17);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::remove(temp_path_.c_str());
  }
}

void AtomicFile::commit() {
  out_.flush();
  if (!out_) throw std::runtime_error("cannot write '" + temp_path_ + "'");
  out_.close();
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error("cannot rename '" + temp_path_ + "' to '" + path_ + "'");
  committed_ = true;
}

}  // namespace dem2d
