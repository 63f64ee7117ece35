// Files are written to a temporary name beside the target and renamed into place on commit(), so a
// run killed at any moment never leaves a truncated file under the real name.
#pragma once

#include <fstream>
#include <string>

namespace dem2d {

class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();  // discards the temporary file unless committed
  std::ostream& stream() { return out_; }
  void commit();  // flush, close, rename; throws std::runtime_error on failure

 private:
  std::string path_;
  std::string temp_path_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace dem2d
