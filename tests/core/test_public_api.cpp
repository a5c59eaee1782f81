// The public API is what include/lucent/ holds: the umbrella header includes every public
// header, and the shared library exports lucent's public symbols but not its internals.
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <set>
#include <string>

#include "lucent/lucent.hpp"
#include "support.hpp"

TEST_CASE("api: lucent.hpp includes every public header", "[api]") {
  const std::string dir = std::string(LUCENT_SOURCE_DIR) + "/include/lucent";
  const std::string umbrella = lucent::test::read_text(dir + "/lucent.hpp");
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name == "lucent.hpp") continue;
    INFO(name);
    CHECK(umbrella.find("#include \"lucent/" + name + "\"") != std::string::npos);
  }
  CHECK(umbrella.find("#include \"lucent/version.hpp\"") != std::string::npos);
}

TEST_CASE("api: the shared library exports the public API only", "[api]") {
  const std::string cmd = "nm -DC --defined-only '" LUCENT_SHARED_LIB "' 2>&1";
  std::FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p);
  std::string all;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p)) all += buf;
  REQUIRE(pclose(p) == 0);
  CHECK(all.find("lucent::fit_model(") != std::string::npos);
  CHECK(all.find("lucent::read_atlas(") != std::string::npos);
  CHECK(all.find("lucent::write_png(") != std::string::npos);
  for (const char* internal : {"lucent::cl::", "lucent::exr::", "lucent::io::", "lucent::OutputSet"}) {
    INFO(internal);
    CHECK(all.find(internal) == std::string::npos);
  }
}
