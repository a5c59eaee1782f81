// Malformed PNG pictures (read_png, used for masks and painted F/H images): headers claiming more
// pixels than the file or the read limit can hold, non-regular files. The CLI paths that read PNG
// files (edit masks, painted textures) have their cases in test_malformed_edit.cpp.
#include <catch2/catch.hpp>
#include <filesystem>

#include "lucent/image.hpp"
#include "malformed.hpp"

using namespace lucent;
using namespace lucent::test;

TEST_CASE("malformed: PNG pictures", "[malformed]") {
  // The reader accepts a good file below the limit (else every refusal below would pass vacuously).
  {
    TempDir d;
    Image im(5, 3, 3, 0.0f);
    im.at(4, 2, 1) = 1.0f;
    write_png(d.file("ok.png"), im);
    const Image back = read_png(d.file("ok.png"));
    CHECK(back.width == 5);
    CHECK(back.height == 3);
    CHECK(back.at(4, 2, 1) == 1.0f);
    CHECK(back.at(0, 0, 1) == 0.0f);
  }
  const malformed::Reader png{"png", [](const std::string& p) { read_png(p); }, {}};
  malformed::run(png, {
                          {"a 2 x 2 PNG whose header claims 16384 x 16384 pixels",
                           [](const TempDir& d) {
                             forge::png_claiming(d.file("a.png"), 16384, 16384);
                             return d.file("a.png");
                           },
                           {"claims 16384x16384 pixels", "truncated or its header is corrupt"}},
                          {"a valid PNG above LUCENT_READ_LIMIT",
                           [](const TempDir& d) {
                             write_png(d.file("a.png"), Image(64, 64, 3, 0.25f));
                             return d.file("a.png");
                           },
                           {"64x64 PNG picture", "read limit of 16 KiB"},
                           "LUCENT_READ_LIMIT=16K"},
                          {"a FIFO given as a PNG",
                           [](const TempDir& d) { return forge::make_fifo(d.file("a.png")); },
                           {"not a regular file"}},
                      });
}
