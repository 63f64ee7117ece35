// Replays every input under tests/fuzz/corpus/ (seeds and the crashers `make fuzz` found, once fixed)
// through the parsers the fuzz targets drive: each must parse or be refused with InputError, and
// the suite's sanitizer build (make sanitize) checks that no input touches memory it should not.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "bodies_csv.hpp"
#include "config.hpp"
#include "input_error.hpp"

namespace {

namespace fs = std::filesystem;

template <typename Parse>
std::size_t replay(const std::string& target, Parse parse) {
  const fs::path dir = fs::path(DEM2D_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / target;
  std::size_t n = 0;
  if (!fs::exists(dir)) return n;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    try {
      parse(s.str());
    } catch (const dem2d::InputError&) {
    } catch (const std::exception& e) {
      ADD_FAILURE() << entry.path() << ": not an InputError: " << e.what();
    }
    ++n;
  }
  return n;
}

TEST(FuzzRegressions, ConfigCorpusParsesOrIsRefused) {
  EXPECT_GT(replay("fuzz_config", [](const std::string& t) { dem2d::parse_config_text(t); }), 0u);
}

TEST(FuzzRegressions, BodiesCorpusParsesOrIsRefused) {
  EXPECT_GT(replay("fuzz_bodies",
                   [](const std::string& t) { dem2d::parse_bodies_csv(t, dem2d::Material{}, "corpus"); }),
            0u);
}

}  // namespace
