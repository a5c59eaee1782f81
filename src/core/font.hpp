// The built-in bitmap font behind draw_text(): 5x7 glyphs in 6x8 cells.
#pragma once

namespace lucent::font {

constexpr int kGlyphWidth = 5, kGlyphHeight = 7;
constexpr int kCellWidth = 6, kCellHeight = 8;

/// The 7 row bytes of `c` (bit 4 = leftmost pixel); '?' for bytes outside ASCII 32-126.
const unsigned char* glyph(char c);

}  // namespace lucent::font
